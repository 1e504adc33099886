// The moving-object detector's blob step against OpenCV's in the same run:
//   build-*/modules/detection/detection_bench
// BM_ForegroundComponents/{0,1}: a 640x360 foreground mask like the detector's on the default
// scenario's lost frames (a few small blobs, a few hundred pixels), labelled by
// detail::foreground_components (0) or by cv::connectedComponentsWithStats on the whole mask (1,
// the peer). BM_Detect/{0,1}: one detect() on a pair of 640x360 textured frames with a moving square,
// with our components (0) or OpenCV's (1, use_opencv_components).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "../src/components.hpp"
#include "skytrack/core/random.hpp"
#include "skytrack/detection/motion_detector.hpp"

namespace {

cv::Mat sparse_mask() {
  skytrack::Rng rng(3, "bench mask");
  cv::Mat mask(360, 640, CV_8U, cv::Scalar(0));
  for (int b = 0; b < 7; ++b) {
    const int x = int(rng.uniform(0.0, 620.0)), y = int(rng.uniform(0.0, 340.0));
    cv::ellipse(mask, cv::Point(x, y), cv::Size(2 + int(rng.uniform(0.0, 6.0)), 2 + int(rng.uniform(0.0, 9.0))), 0.0, 0.0, 360.0,
                cv::Scalar(255), cv::FILLED);
  }
  return mask;
}

void BM_ForegroundComponents(benchmark::State& state) {
  const cv::Mat mask = sparse_mask();
  cv::setNumThreads(1);
  cv::Mat labels, stats, centroids;
  std::vector<skytrack::detection::detail::Component> out;
  int n = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      skytrack::detection::detail::foreground_components(mask, out, labels, stats, centroids);
      n = int(out.size());
    } else {
      n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S) - 1;
    }
    benchmark::DoNotOptimize(n);
  }
  state.counters["components"] = n;
  state.SetLabel(state.range(0) == 0 ? "skytrack bands" : "OpenCV whole mask (peer)");
}
BENCHMARK(BM_ForegroundComponents)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

cv::Mat ground_texture(double blur_px) {
  skytrack::Rng rng(5, "bench frames");
  cv::Mat noise(400, 700, CV_32F);
  for (int y = 0; y < noise.rows; ++y)
    for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = float(rng.normal());
  cv::GaussianBlur(noise, noise, cv::Size(), blur_px);
  cv::Mat ground;
  cv::normalize(noise, ground, 0, 255, cv::NORM_MINMAX, CV_8U);
  return ground;
}

void BM_Detect(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat ground = ground_texture(2.0);
  cv::Mat a, b;
  cv::cvtColor(ground(cv::Rect(10, 10, 640, 360)), a, cv::COLOR_GRAY2BGR);
  cv::cvtColor(ground(cv::Rect(12, 11, 640, 360)), b, cv::COLOR_GRAY2BGR);  // the camera moved
  cv::rectangle(a, cv::Rect(300, 150, 10, 24), cv::Scalar(40, 40, 200), cv::FILLED);
  cv::rectangle(b, cv::Rect(305, 150, 10, 24), cv::Scalar(40, 40, 200), cv::FILLED);  // the target moved
  skytrack::detection::MotionDetectorParams p;
  p.max_features = 200;  // kcf-onboard's
  p.lk_window_px = 15;
  p.use_opencv_components = state.range(0) != 0;
  std::size_t blobs = 0;
  for (auto _ : state) {
    skytrack::detection::MotionDetector det(p);
    if (auto st = det.remember(a); !st) {
      state.SkipWithError(st.error().describe().c_str());
      return;
    }
    auto r = det.detect(b);
    if (!r) {
      state.SkipWithError(r.error().describe().c_str());
      return;
    }
    blobs = r->blobs.size();
  }
  state.counters["blobs"] = double(blobs);
}
BENCHMARK(BM_Detect)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

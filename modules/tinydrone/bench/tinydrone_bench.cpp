// Per-frame update time at 1280x720 (seed 004 reports 21 fps for its framework; issue 4 asks for at
// least 5 times that). A small textured target crosses a panning textured background; each
// benchmark runs a tracker over the same pre-rendered frames and restarts it at the end of them.
// opencv-csrt runs in the same process as the peer: compare the ratio, not the absolute times.
//
//   build-*/modules/tinydrone/tinydrone_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <memory>
#include <string>
#include <vector>

#include "../test/synthetic_sequence.hpp"
#include "skytrack/tinydrone/tinydrone_kcf_tracker.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"

namespace {

using skytrack::tinydrone::testing::SceneParams;
using skytrack::tinydrone::testing::SyntheticScene;

struct Clip {
  std::vector<cv::Mat> frames;
  cv::Rect2d init_box;
};

const Clip& clip_720p() {
  static const Clip clip = [] {
    SceneParams p;
    p.frame_size = {1280, 720};
    p.target_start_px = {500, 360};
    p.target_velocity_px = {2.0, -0.8};
    p.background_velocity_px = {-3.0, 1.0};
    const SyntheticScene scene(p);
    Clip c;
    for (int k = 0; k < 120; ++k) c.frames.push_back(scene.frame(k));
    c.init_box = scene.truth(0);
    return c;
  }();
  return clip;
}

void run_tracker(benchmark::State& state, const std::string& name) {
  cv::setNumThreads(1);  // single-threaded, as the measurements
  skytrack::vision::TrackerRegistry registry;
  skytrack::vision::register_opencv_trackers(registry);
  skytrack::tinydrone::register_tinydrone_trackers(registry);
  skytrack::tinydrone::register_tinydrone_kcf_trackers(registry);
  auto tracker = registry.create(name);
  if (!tracker) {
    state.SkipWithError(tracker.error().message.c_str());
    return;
  }
  const Clip& clip = clip_720p();
  std::size_t k = 1;
  int64_t tick = 0;  // frames given so far, at 30 Hz: the capture times go on increasing over restarts
  const auto t = [&tick] { return skytrack::Timestamp::from_ns(tick++ * 1'000'000'000 / 30); };
  if (!(*tracker)->init(clip.frames[0], t(), clip.init_box)) {
    state.SkipWithError("init failed");
    return;
  }
  for (auto _ : state) {
    if (k == clip.frames.size()) {
      state.PauseTiming();
      if (auto st = (*tracker)->init(clip.frames[0], t(), clip.init_box); !st) {
        state.SkipWithError(st.error().describe().c_str());
        return;
      }
      k = 1;
      state.ResumeTiming();
    }
    auto out = (*tracker)->update(clip.frames[k++], t());
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());  // items/s = frames per second
}

}  // namespace

BENCHMARK_CAPTURE(run_tracker, tinydrone, std::string("tinydrone"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_tracker, tinydrone_kcf, std::string("tinydrone-kcf"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run_tracker, opencv_csrt, std::string("opencv-csrt"))->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

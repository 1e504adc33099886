// Per-frame update time of seed 003's colour-blob tracker at 640x360 (the AR.Drone 2.0 bottom
// camera's size, sec. 4.1.2; issue 14's goal: >= 2000 fps tracker-only on one core). A red rectangle
// moves over a textured floor with two smaller red distractors; the frames are rendered before the
// timing. Our kcf runs on the same frames in the same process as the peer: compare the ratio.
//
//   build/release/modules/vision/colour_blob_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <string>
#include <vector>

#include "../test/red_target_scene.hpp"
#include "skytrack/vision/colour_blob_tracker.hpp"
#include "skytrack/vision/kcf_tracker.hpp"

namespace {

namespace scene = skytrack::vision::red_target_scene;

struct Clip {
  std::vector<cv::Mat> frames;
  cv::Rect2d init_box;
};

const Clip& clip_360p() {
  static const Clip clip = [] {
    Clip c;
    for (int k = 0; k < 60; ++k) {
      const cv::Rect target(200 + 3 * k, 140 + k, 60, 40);
      c.frames.push_back(scene::frame({640, 360}, target, {{40, 40, 20, 15}, {560, 280, 25, 25}}, 100 + k).frame);
      if (k == 0) c.init_box = cv::Rect2d(target);
    }
    return c;
  }();
  return clip;
}

void run_tracker(benchmark::State& state, const std::string& name) {
  cv::setNumThreads(1);
  skytrack::vision::TrackerRegistry registry;
  skytrack::vision::register_colour_blob_tracker(registry);
  skytrack::vision::register_kcf_trackers(registry);
  auto tracker = registry.create(name);
  if (!tracker) {
    state.SkipWithError(tracker.error().message.c_str());
    return;
  }
  const Clip& clip = clip_360p();
  std::size_t k = 1;
  int64_t tick = 0;
  const auto t = [&tick] { return skytrack::Timestamp::from_ns(tick++ * 65'000'000); };
  if (!(*tracker)->init(clip.frames[0], t(), clip.init_box)) {
    state.SkipWithError("init failed");
    return;
  }
  for (auto _ : state) {
    if (k == clip.frames.size()) {
      state.PauseTiming();
      if (!(*tracker)->init(clip.frames[0], t(), clip.init_box)) {
        state.SkipWithError("init failed");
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

void BM_ColourBlob(benchmark::State& state) { run_tracker(state, "colour-blob"); }
void BM_Kcf(benchmark::State& state) { run_tracker(state, "kcf"); }
// The tracker's stages alone, to see where its time goes.
void BM_SegmentRed(benchmark::State& state) {
  cv::setNumThreads(1);
  const Clip& clip = clip_360p();
  std::size_t k = 0;
  for (auto _ : state) {
    cv::Mat mask = skytrack::vision::segment_red(clip.frames[k++ % clip.frames.size()], {});
    benchmark::DoNotOptimize(mask.data);
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_FindBlobs(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat mask = skytrack::vision::segment_red(clip_360p().frames[0], {});
  for (auto _ : state) {
    auto blobs = skytrack::vision::find_blobs(mask, 4);
    benchmark::DoNotOptimize(blobs.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SegmentRed)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FindBlobs)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ColourBlob)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Kcf)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

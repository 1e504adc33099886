// Per-frame cost of the simulator on the default scenario (640x360, llvmpipe on the calling thread,
// OpenCV single-threaded):
//   build-*/modules/sim/sim_bench --benchmark_filter=.
// BM_MotionBlurVectorVsPortable times the blur alone, its vector rows against the portable loop.
// BM_DefaultScenario runs the scenario for `range(0)` simulated seconds with the drone hovering and
// reports per rendered frame the wall time in render + effects, the wall time of the whole step and the
// CPU time of the process (all threads), and the real-time factors by wall and by CPU time.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <opencv2/core.hpp>

#include "skytrack/core/simd.hpp"
#include "skytrack/sim/camera_sensor.hpp"
#include "skytrack/sim/renderer.hpp"
#include "skytrack/sim/simulator.hpp"

namespace {

using skytrack::sim::Scenario;
using skytrack::sim::Simulator;

// CPU time of the whole process (all threads: llvmpipe rasterises on its own worker thread).
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void run(benchmark::State& state, Scenario sc) {
  sc.duration_s = static_cast<double>(state.range(0));
  double frames = 0.0, render_s = 0.0, raster_s = 0.0, wall_s = 0.0, sim_s = 0.0, cpu_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto sim = Simulator::create(sc);
    if (!sim) {
      state.SkipWithError(sim.error().describe().c_str());
      return;
    }
    state.ResumeTiming();
    const skytrack::Stopwatch sw;
    const double cpu0 = process_cpu_s();
    while (!(*sim)->finished()) {
      auto out = (*sim)->advance();
      if (!out) {
        state.SkipWithError(out.error().describe().c_str());
        return;
      }
      benchmark::DoNotOptimize(out->frames.data());
    }
    wall_s += sw.elapsed_s();
    cpu_s += process_cpu_s() - cpu0;
    sim_s += sc.duration_s;
    frames += static_cast<double>((*sim)->stats().frames_rendered);
    render_s += (*sim)->stats().render_wall_s;
    raster_s += (*sim)->stats().raster_wall_s;
    state.SetLabel((*sim)->renderer_description());
  }
  state.counters["render_ms_per_frame"] = 1e3 * render_s / frames;
  state.counters["raster_ms_per_frame"] = 1e3 * raster_s / frames;
  state.counters["effects_ms_per_frame"] = 1e3 * (render_s - raster_s) / frames;
  state.counters["step_ms_per_frame"] = 1e3 * wall_s / frames;
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu_s / frames;
  state.counters["realtime_factor"] = sim_s / wall_s;
  state.counters["realtime_factor_cpu"] = sim_s / cpu_s;
}

void BM_DefaultScenario(benchmark::State& state) { run(state, Scenario{}); }
BENCHMARK(BM_DefaultScenario)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DefaultScenarioNoBlurNoNoise(benchmark::State& state) {
  Scenario sc;
  sc.camera.motion_blur.mode = skytrack::sim::MotionBlurMode::kNone;
  sc.camera.noise.read_sigma_dn = 0.0;
  sc.camera.noise.shot_gain_dn = 0.0;
  run(state, sc);
}
BENCHMARK(BM_DefaultScenarioNoBlurNoNoise)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DefaultScenarioWithDetail(benchmark::State& state) {
  Scenario sc;
  sc.world.ground.detail_strength = 0.5;
  run(state, sc);
}
BENCHMARK(BM_DefaultScenarioWithDetail)->Arg(20)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_DefaultScenarioNoRender(benchmark::State& state) {
  Scenario sc;
  sc.camera.render = false;
  run(state, sc);
}
BENCHMARK(BM_DefaultScenarioNoRender)->Arg(180)->Unit(benchmark::kMillisecond)->Iterations(1);

// The motion blur on a 640x360 BGR frame, its AVX2 rows against the portable loop (the same bytes), for
// a motion of range(0) / 2 px along x and range(0) / 8 px along y over the exposure. The two run
// alternately, ten calls at a time, and the fastest round of each is kept: this machine's speed drifts
// by a third within minutes, so only interleaved timings compare.
void BM_MotionBlurVectorVsPortable(benchmark::State& state) {
  cv::Mat img(360, 640, CV_8UC3), out;
  cv::randu(img, 0, 256);
  const cv::Mat k = skytrack::sim::motion_blur_kernel(skytrack::Vec2(state.range(0) / 2.0, state.range(0) / 8.0));
  skytrack::sim::MotionBlurFilter f;
  double best[2] = {1e300, 1e300};
  for (auto _ : state) {
    for (int p = 0; p < 2; ++p) {
      const skytrack::Stopwatch sw;
      const skytrack::simd::ScopedIsaOverride isa(p == 0 ? skytrack::simd::best_available() : skytrack::simd::Isa::kPortable);
      for (int i = 0; i < 10; ++i) f.apply(img, k, out);
      benchmark::DoNotOptimize(out.data);
      best[p] = std::min(best[p], sw.elapsed_s() / 10.0);
    }
  }
  state.counters["taps"] = cv::countNonZero(k);
  state.counters["vector_us"] = 1e6 * best[0];
  state.counters["portable_us"] = 1e6 * best[1];
  state.counters["vector_over_portable"] = best[0] / best[1];
}
BENCHMARK(BM_MotionBlurVectorVsPortable)->Arg(3)->Arg(8)->Arg(16)->Iterations(40)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // single-core figures: OpenCV's own pool would spread the image effects
  // llvmpipe on the calling thread (RendererParams::threads = 0), unless the caller set it.
  setenv(skytrack::sim::kLlvmpipeThreadsEnv, "0", 0);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

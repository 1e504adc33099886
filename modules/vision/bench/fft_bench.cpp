// The tracker's transforms with the kept DFT plans against cv::dft in the same run:
//   build-*/modules/vision/fft_bench
// BM_Forward/{0,1}: the spectrum of one 24 x 24 feature channel (the default template: 96 px in 4 px
// cells), with the kept plans (0) or cv::dft (1, the peer; the same bytes). BM_InverseReal/{0,1}: the
// response's inverse transform of that size. BM_ScaleInverse/{0,1}: the scale filter's 1-D inverse of
// 17 scales.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "skytrack/core/random.hpp"
#include "skytrack/vision/fft.hpp"

namespace {

namespace fft = skytrack::vision::fft;

cv::Mat random_real(int rows, int cols) {
  skytrack::Rng rng(9, "fft bench");
  cv::Mat m(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<float>(r, c) = float(rng.uniform(-1.0, 1.0));
  return m;
}

fft::Plans plans(const benchmark::State& state) { return state.range(0) == 0 ? fft::Plans::kKeptPlans : fft::Plans::kCvDft; }
const char* label(const benchmark::State& state) { return state.range(0) == 0 ? "kept plans" : "cv::dft (peer)"; }

void BM_Forward(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat x = random_real(24, 24);
  cv::Mat X;
  for (auto _ : state) {
    fft::forward(x, X, false, plans(state));
    benchmark::DoNotOptimize(X.data);
  }
  state.SetLabel(label(state));
}
BENCHMARK(BM_Forward)->Arg(0)->Arg(1);

void BM_InverseReal(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat X, back;
  fft::forward(random_real(24, 24), X);
  for (auto _ : state) {
    fft::inverse_real(X, back, false, plans(state));
    benchmark::DoNotOptimize(back.data);
  }
  state.SetLabel(label(state));
}
BENCHMARK(BM_InverseReal)->Arg(0)->Arg(1);

void BM_ScaleInverse(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat X, back;
  fft::forward(random_real(1, 17), X, true);
  for (auto _ : state) {
    fft::inverse_real(X, back, true, plans(state));
    benchmark::DoNotOptimize(back.data);
  }
  state.SetLabel(label(state));
}
BENCHMARK(BM_ScaleInverse)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();

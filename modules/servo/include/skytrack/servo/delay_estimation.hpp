#pragma once
// The image delay of seed 003, sec. 4.3.1 (Figures 4.10-4.12): two signals sampled at the same period
// Ts (the inverse of the target's image area and the altitude; any two logged signals), each
// normalised to [-1, 1], cross-correlated over a range of lags; the lag of the highest coefficient
// times Ts is the delay. The thesis found 61 samples at Ts = 0.065 s; 61 x 0.065 = 3.965 s (its text
// prints 3.956 s and, later, 3.955 s).
//
// skytrack: the coefficient at each lag is Pearson's over the two signals' overlap, not Matlab's raw
// xcorr sum, which shrinks with the overlap and so favours small lags; the peak is refined to a
// fraction of a sample by a parabola through it and its neighbours.

#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::servo {

struct LagEstimate {
  int lag_samples = 0;           // b[k] best matches a[k - lag_samples]: > 0 when b lags behind a
  double lag_refined_samples = 0;// the parabola's vertex, samples
  double coefficient = 0;        // the correlation coefficient at lag_samples, [-1, 1]
  double lag_s = 0;              // lag_samples x the sample period, s
  std::vector<double> coefficients;  // at lags -max_lag .. +max_lag (Figure 4.11)
};

// Each signal scaled to [-1, 1] by its minimum and maximum (sec. 4.3.1). Error: empty or constant.
Result<std::vector<double>> normalise_to_unit_range(const std::vector<double>& signal);

// Errors: lengths differ or under 3, a constant signal, a non-finite sample, max_lag outside
// [0, size - 3], sample_period_s <= 0.
Result<LagEstimate> estimate_lag(const std::vector<double>& a, const std::vector<double>& b, int max_lag, double sample_period_s);

}  // namespace skytrack::servo

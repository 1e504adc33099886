// Sec. 4.3.1's delay measurement; see delay_estimation.hpp.
#include "skytrack/servo/delay_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace skytrack::servo {

Result<std::vector<double>> normalise_to_unit_range(const std::vector<double>& s) {
  if (s.empty()) return make_error(ErrorCode::kInvalidArgument, "delay: empty signal");
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!std::isfinite(s[i])) return make_error(ErrorCode::kInvalidArgument, "delay: sample " + std::to_string(i) + " is not finite");
  const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
  if (!(*hi > *lo)) return make_error(ErrorCode::kInvalidArgument, "delay: a constant signal has no lag");
  std::vector<double> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = 2.0 * (s[i] - *lo) / (*hi - *lo) - 1.0;
  return out;
}

Result<LagEstimate> estimate_lag(const std::vector<double>& a_in, const std::vector<double>& b_in, int max_lag, double ts) {
  if (a_in.size() != b_in.size())
    return make_error(ErrorCode::kInvalidArgument, "delay: the signals have " + std::to_string(a_in.size()) + " and " +
                                                       std::to_string(b_in.size()) + " samples");
  const int n = static_cast<int>(a_in.size());
  if (n < 3) return make_error(ErrorCode::kInvalidArgument, "delay: at least 3 samples are needed");
  if (max_lag < 0 || max_lag > n - 3)
    return make_error(ErrorCode::kInvalidArgument, "delay: max_lag " + std::to_string(max_lag) + " is outside [0, " + std::to_string(n - 3) + "]");
  if (!(ts > 0.0) || !std::isfinite(ts)) return make_error(ErrorCode::kInvalidArgument, "delay: sample_period_s must be > 0");
  auto a = normalise_to_unit_range(a_in);
  if (!a) return a.error();
  auto b = normalise_to_unit_range(b_in);
  if (!b) return b.error();
  LagEstimate out;
  out.coefficients.assign(2 * max_lag + 1, 0.0);
  double best = -2.0;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    // Pairs (a[k - lag], b[k]) over the overlap.
    const int k0 = std::max(0, lag), k1 = std::min(n, n + lag);
    const int m = k1 - k0;
    double sa = 0, sb = 0;
    for (int k = k0; k < k1; ++k) {
      sa += (*a)[k - lag];
      sb += (*b)[k];
    }
    const double ma = sa / m, mb = sb / m;
    double sab = 0, saa = 0, sbb = 0;
    for (int k = k0; k < k1; ++k) {
      const double da = (*a)[k - lag] - ma, db = (*b)[k] - mb;
      sab += da * db;
      saa += da * da;
      sbb += db * db;
    }
    const double c = saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
    out.coefficients[lag + max_lag] = c;
    if (c > best) {
      best = c;
      out.lag_samples = lag;
    }
  }
  out.coefficient = best;
  out.lag_refined_samples = out.lag_samples;
  const int i = out.lag_samples + max_lag;
  if (i > 0 && i + 1 < static_cast<int>(out.coefficients.size())) {
    const double cm = out.coefficients[i - 1], c0 = out.coefficients[i], cp = out.coefficients[i + 1];
    const double den = cm - 2.0 * c0 + cp;
    if (den < 0.0) out.lag_refined_samples += 0.5 * (cm - cp) / den;
  }
  out.lag_s = out.lag_samples * ts;
  return out;
}

}  // namespace skytrack::servo

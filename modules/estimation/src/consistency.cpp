#include "skytrack/estimation/consistency.hpp"

#include <cmath>
#include <limits>

#include "skytrack/core/check.hpp"

namespace skytrack::estimation {

double regularized_gamma_p(double a, double x) {
  SKYTRACK_CHECK(a > 0.0 && x >= 0.0, "regularized_gamma_p needs a > 0 and x >= 0");
  if (x == 0.0) return 0.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    // Series: P = e^-x x^a / Gamma(a+1) * sum x^n / ((a+1)...(a+n)).
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 10000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(log_prefactor));
  }
  // Continued fraction for Q = 1 - P (modified Lentz).
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefactor) * h);
}

double chi_square_cdf(double x, double dof) {
  SKYTRACK_CHECK(dof > 0.0, "chi_square_cdf needs dof > 0");
  return x <= 0.0 ? 0.0 : regularized_gamma_p(0.5 * dof, 0.5 * x);
}

double chi_square_quantile(double p, double dof) {
  SKYTRACK_CHECK(p > 0.0 && p < 1.0 && dof > 0.0, "chi_square_quantile needs p in (0, 1) and dof > 0");
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 10.0;
  while (chi_square_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Interval anees_interval(int dim, int runs, double confidence) {
  SKYTRACK_CHECK(dim > 0 && runs > 0 && confidence > 0.0 && confidence < 1.0,
                 "anees_interval needs dim > 0, runs > 0, confidence in (0, 1)");
  const double dof = static_cast<double>(dim) * runs;
  const double alpha = 1.0 - confidence;
  return Interval{chi_square_quantile(0.5 * alpha, dof) / runs, chi_square_quantile(1.0 - 0.5 * alpha, dof) / runs};
}

}  // namespace skytrack::estimation

#include "skytrack/estimation/consistency.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include "skytrack/core/check.hpp"

namespace skytrack::estimation {

// Boost.Math throws on a domain error by default; the checks below keep every call inside its domain,
// so a throw from it would be a bug of ours, which SKYTRACK_CHECK would have named first.

double regularized_gamma_p(double a, double x) {
  SKYTRACK_CHECK(a > 0.0 && x >= 0.0, "regularized_gamma_p needs a > 0 and x >= 0");
  return boost::math::gamma_p(a, x);
}

double chi_square_cdf(double x, double dof) {
  SKYTRACK_CHECK(dof > 0.0, "chi_square_cdf needs dof > 0");
  return x <= 0.0 ? 0.0 : boost::math::cdf(boost::math::chi_squared_distribution<double>(dof), x);
}

double chi_square_quantile(double p, double dof) {
  SKYTRACK_CHECK(p > 0.0 && p < 1.0 && dof > 0.0, "chi_square_quantile needs p in (0, 1) and dof > 0");
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}

Interval anees_interval(int dim, int runs, double confidence) {
  SKYTRACK_CHECK(dim > 0 && runs > 0 && confidence > 0.0 && confidence < 1.0,
                 "anees_interval needs dim > 0, runs > 0, confidence in (0, 1)");
  const double dof = static_cast<double>(dim) * runs;
  const double alpha = 1.0 - confidence;
  return Interval{chi_square_quantile(0.5 * alpha, dof) / runs, chi_square_quantile(1.0 - 0.5 * alpha, dof) / runs};
}

}  // namespace skytrack::estimation

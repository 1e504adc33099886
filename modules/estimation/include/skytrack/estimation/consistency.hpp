#pragma once
// Filter consistency statistics (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to
// Tracking and Navigation", 2001, section 5.4): the normalised estimation error squared (NEES) and
// the chi-square intervals its average over Monte Carlo runs must fall in.

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <limits>

namespace skytrack::estimation {

// e^T P^-1 e; returns +infinity when P is not positive definite.
template <class DerivedE, class DerivedP>
double nees(const Eigen::MatrixBase<DerivedE>& error, const Eigen::MatrixBase<DerivedP>& P) {
  const Eigen::LLT<Eigen::MatrixXd> llt(P.template cast<double>().eval());
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const Eigen::VectorXd e = error.template cast<double>();
  return e.dot(llt.solve(e));
}

// Regularised lower incomplete gamma function P(a, x), a > 0, x >= 0 (Boost.Math's gamma_p).
double regularized_gamma_p(double a, double x);
// Chi-square distribution with `dof` degrees of freedom: CDF and its inverse (p in (0, 1)), Boost.Math's.
double chi_square_cdf(double x, double dof);
double chi_square_quantile(double p, double dof);

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  [[nodiscard]] bool contains(double x) const { return x >= lo && x <= hi; }
};

// Two-sided interval for the average NEES of `runs` independent runs of a `dim`-dimensional error:
// runs * ANEES ~ chi-square(runs * dim), so the interval is quantile((1 -+ confidence) / 2) / runs.
Interval anees_interval(int dim, int runs, double confidence = 0.95);

}  // namespace skytrack::estimation

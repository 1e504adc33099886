#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/random.hpp"
#include "skytrack/estimation/consistency.hpp"

namespace skytrack::estimation {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // Values from standard chi-square tables.
  EXPECT_NEAR(chi_square_quantile(0.975, 1), 5.0239, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.025, 1), 0.000982, 1e-6);
  EXPECT_NEAR(chi_square_quantile(0.95, 2), 5.9915, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.975, 4), 11.1433, 1e-4);
  EXPECT_NEAR(chi_square_quantile(0.025, 200), 162.728, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.975, 200), 241.058, 1e-3);
  EXPECT_NEAR(chi_square_cdf(chi_square_quantile(0.3, 7.5), 7.5), 0.3, 1e-10);
  const Interval i = anees_interval(4, 50);
  EXPECT_NEAR(i.lo, 162.728 / 50, 1e-4);
  EXPECT_NEAR(i.hi, 241.058 / 50, 1e-4);
}

TEST(ChiSquare, CdfAndGammaMatchClosedFormsAndTables) {
  // P(1, x) = 1 - e^-x, P(1/2, x) = erf(sqrt(x)); chi-square CDFs at table quantiles.
  for (const double x : {0.0, 0.01, 0.5, 1.0, 3.0, 20.0}) {
    EXPECT_NEAR(regularized_gamma_p(1.0, x), 1.0 - std::exp(-x), 1e-14) << x;
    EXPECT_NEAR(regularized_gamma_p(0.5, x), std::erf(std::sqrt(x)), 1e-14) << x;
  }
  EXPECT_NEAR(chi_square_cdf(3.8415, 1), 0.95, 1e-5);
  EXPECT_NEAR(chi_square_cdf(9.4877, 4), 0.95, 1e-5);
  EXPECT_NEAR(chi_square_cdf(18.307, 10), 0.95, 1e-5);
  EXPECT_NEAR(chi_square_cdf(2.5582, 10), 0.01, 1e-5);
  EXPECT_EQ(chi_square_cdf(-1.0, 3), 0.0);
  EXPECT_THROW(chi_square_cdf(1.0, 0.0), InvariantError);
  EXPECT_THROW(chi_square_quantile(1.0, 3.0), InvariantError);
}

TEST(Nees, AveragesToTheDimensionForSamplesOfTheCovariance) {
  Eigen::Matrix3d P;
  P << 2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5;
  const Eigen::Matrix3d L = P.llt().matrixL();
  Rng rng(5, "nees");
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d e = L * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    sum += nees(e, P);
  }
  EXPECT_TRUE(anees_interval(3, n, 0.99).contains(sum / n)) << sum / n;
  EXPECT_TRUE(std::isinf(nees(Eigen::Vector2d(1, 0), Eigen::Matrix2d::Zero())));
}

}  // namespace
}  // namespace skytrack::estimation

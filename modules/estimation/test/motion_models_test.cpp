// Eq. 3-4 discretisations against their closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/core/geometry.hpp"
#include "skytrack/estimation/motion_models.hpp"

namespace skytrack::estimation {
namespace {

// Singer (1970) / Zhou & Kumar (1984) closed forms for one axis with sigma_a = 1.
struct ClosedForm {
  Eigen::Matrix3d Phi, Q;
  Eigen::Vector3d U;
};
ClosedForm closed_form(double a, double T) {
  const double e1 = std::exp(-a * T), e2 = std::exp(-2 * a * T);
  ClosedForm c;
  c.Phi << 1, T, (a * T - 1 + e1) / (a * a), 0, 1, (1 - e1) / a, 0, 0, e1;
  c.U << (-T + a * T * T / 2 + (1 - e1) / a) / a, T - (1 - e1) / a, 1 - e1;
  const double q11 = (1 - e2 + 2 * a * T + 2 * std::pow(a * T, 3) / 3 - 2 * a * a * T * T - 4 * a * T * e1) / (2 * std::pow(a, 5));
  const double q12 = (e2 + 1 - 2 * e1 + 2 * a * T * e1 - 2 * a * T + a * a * T * T) / (2 * std::pow(a, 4));
  const double q13 = (1 - e2 - 2 * a * T * e1) / (2 * std::pow(a, 3));
  const double q22 = (4 * e1 - 3 - e2 + 2 * a * T) / (2 * std::pow(a, 3));
  const double q23 = (e2 + 1 - 2 * e1) / (2 * a * a);
  const double q33 = (1 - e2) / (2 * a);
  c.Q << q11, q12, q13, q12, q22, q23, q13, q23, q33;
  c.Q *= 2 * a;  // Q = 2 alpha sigma^2 q
  return c;
}

TEST(SingerDiscretization, MatchesZhouClosedForms) {
  for (double alpha : {0.1, 0.5, 2.0})
    for (double T : {0.033, 0.1, 0.5, 1.0}) {
      const auto s = singer_discretization(alpha, T);
      const auto c = closed_form(alpha, T);
      EXPECT_NEAR((s.Phi - c.Phi).norm(), 0.0, 1e-10 * c.Phi.norm()) << alpha << " " << T;
      EXPECT_NEAR((s.U - c.U).norm(), 0.0, 1e-9 * c.U.norm()) << alpha << " " << T;
      // The closed forms cancel as (alpha T)^5 (q11); below alpha T = 0.05 they lose more than 1e-6
      // and the next test checks the limit instead.
      if (alpha * T < 0.05) continue;
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(s.Q_unit(r, k), c.Q(r, k), 1e-6 * std::abs(c.Q(r, k))) << alpha << " " << T;
    }
}

TEST(SingerDiscretization, StaysAccurateWhereTheClosedFormsCancel) {
  // alpha T -> 0: Q tends to the white-jerk limit 2 alpha [T^5/20, T^4/8, T^3/6; ., T^3/3, T^2/2; ., ., T].
  const double alpha = 1e-4, T = 0.01;
  const auto s = singer_discretization(alpha, T);
  Eigen::Matrix3d limit;
  limit << std::pow(T, 5) / 20, std::pow(T, 4) / 8, std::pow(T, 3) / 6, std::pow(T, 4) / 8, std::pow(T, 3) / 3,
      T * T / 2, std::pow(T, 3) / 6, T * T / 2, T;
  limit *= 2 * alpha;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.Q_unit(r, k), limit(r, k), 1e-3 * limit(r, k));
}

TEST(CurrentStatisticalModel, MeanFollowsConstantAccelerationAndVarianceAdapts) {
  CsModelParams p;
  StateVec x;
  x << 1, 2, 0.5, -1.0, 0.8, -0.3;
  const StateMat P = StateMat::Identity() * 0.1;
  const double T = 0.1;
  const auto pr = predict_cs(x, P, T, p);
  // With abar = a, Phi x + U abar is exactly the constant-acceleration step.
  for (int axis = 0; axis < 2; ++axis) {
    const double p0 = x[state_index(0, axis)], v0 = x[state_index(1, axis)], a0 = x[state_index(2, axis)];
    EXPECT_NEAR(pr.x[state_index(0, axis)], p0 + v0 * T + 0.5 * a0 * T * T, 1e-12);
    EXPECT_NEAR(pr.x[state_index(1, axis)], v0 + a0 * T, 1e-12);
    EXPECT_NEAR(pr.x[state_index(2, axis)], a0, 1e-12);
  }
  // sigma_a^2 = (4 - pi) / pi (a_max - |abar|)^2, floored.
  EXPECT_NEAR(cs_accel_variance(0.0, p), (4 - kPi) / kPi * 9.0, 1e-12);
  EXPECT_NEAR(cs_accel_variance(-1.0, p), (4 - kPi) / kPi * 4.0, 1e-12);
  EXPECT_NEAR(cs_accel_variance(1.0, p), cs_accel_variance(-1.0, p), 1e-15);
  EXPECT_NEAR(cs_accel_variance(5.0, p), p.min_accel_sigma_m_s2 * p.min_accel_sigma_m_s2, 1e-15);
  // The axis with the larger |abar| gets the smaller process noise.
  EXPECT_LT(pr.P(state_index(2, 0), state_index(2, 0)), pr.P(state_index(2, 1), state_index(2, 1)));
}

TEST(ConstantVelocityModel, IsEquationThree) {
  CvModelParams p;
  p.accel_sigma_m_s2 = 0.7;
  StateVec x;
  x << 1, 2, 0.5, -1.0, 0.8, -0.3;
  const double T = 0.2;
  const auto pr = predict_cv(x, StateMat::Zero(), T, p);
  EXPECT_NEAR(pr.x[state_index(0, 0)], 1 + 0.5 * T, 1e-12);
  EXPECT_NEAR(pr.x[state_index(1, 1)], -1.0, 1e-12);
  EXPECT_EQ(pr.x[state_index(2, 0)], 0.0);
  const double s2 = 0.49;
  EXPECT_NEAR(pr.P(state_index(0, 0), state_index(0, 0)), s2 * std::pow(T, 4) / 4, 1e-15);
  EXPECT_NEAR(pr.P(state_index(0, 0), state_index(1, 0)), s2 * std::pow(T, 3) / 2, 1e-15);
  EXPECT_NEAR(pr.P(state_index(1, 1), state_index(1, 1)), s2 * T * T, 1e-15);
  EXPECT_EQ(pr.P(state_index(0, 0), state_index(0, 1)), 0.0);
}

}  // namespace
}  // namespace skytrack::estimation

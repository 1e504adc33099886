#include "skytrack/sim/lti.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "step_response.hpp"

namespace skytrack::sim {
namespace {

TEST(Lti, FirstOrderZohIsExponential) {
  auto ss = to_state_space({{2.0}, {0.5, 1.0}});  // 2 / (0.5 s + 1)
  ASSERT_TRUE(ss.ok());
  const auto d = discretize_zoh(*ss, 0.1);
  ASSERT_EQ(d.Ad.rows(), 1);
  EXPECT_NEAR(d.Ad(0, 0), std::exp(-0.2), 1e-12);
  // Step response at the first sample: y = K (1 - e^{-T/tau}).
  EXPECT_NEAR(d.C.dot(d.Bd), 2.0 * (1.0 - std::exp(-0.2)), 1e-12);
}

TEST(Lti, RejectsImproperAndEmpty) {
  EXPECT_FALSE(to_state_space({{1.0, 0.0, 0.0}, {1.0, 1.0}}).ok());
  EXPECT_FALSE(to_state_space({{}, {1.0}}).ok());
  EXPECT_FALSE(to_state_space({{1.0}, {0.0}}).ok());
}

TEST(Lti, BiproperFeedthrough) {
  auto ss = to_state_space({{3.0, 1.0}, {1.0, 2.0}});  // (3 s + 1)/(s + 2) = 3 - 5/(s + 2)
  ASSERT_TRUE(ss.ok());
  EXPECT_DOUBLE_EQ(ss->D, 3.0);
  MultiOutputStateSpace m{ss->A, ss->B, ss->C, Eigen::VectorXd::Constant(1, ss->D)};
  LtiBlock b(m);
  b.set_input(1.0);
  EXPECT_NEAR(b.output(0), 3.0, 1e-12);  // y(0+) = D
  for (int k = 1; k <= 20; ++k) {
    b.advance(50'000'000);
    EXPECT_NEAR(b.output(0), 0.5 + 2.5 * std::exp(-2.0 * 0.05 * k), 1e-10);
  }
}

TEST(Lti, SeriesMatchesAnalyticStepResponse) {
  // Seed 003 eq. 3.2: tfRoll x tfRoll2V.
  const TransferFunction roll{{1.483, 3.524}, {1.0, 4.268, 12.69}};
  const TransferFunction roll2v{{4.774}, {1.0, 0.4596}};
  const test::FactoredTf ref{{1.483 * 4.774, 3.524 * 4.774}, {{1.0, 4.268, 12.69}, {1.0, 0.4596}}};
  const test::FactoredTf ref_roll{{1.483, 3.524}, {{1.0, 4.268, 12.69}}};
  LtiBlock block(series_outputs(*to_state_space(roll), *to_state_space(roll2v)));
  block.set_input(1.0);
  for (int k = 1; k <= 200; ++k) {
    block.advance(25'000'000);  // 25 ms
    const double t = 0.025 * k;
    EXPECT_NEAR(block.output(0), test::step_response(ref_roll, t), 1e-9) << t;
    EXPECT_NEAR(block.output(1), test::step_response(ref, t), 1e-9) << t;
  }
  // The product polynomial printed in eq. 3.2.
  const TransferFunction prod = roll * roll2v;
  ASSERT_EQ(prod.den.size(), 4u);
  EXPECT_NEAR(prod.den[1], 4.728, 1e-3);
  EXPECT_NEAR(prod.den[2], 14.65, 1e-2);
  EXPECT_NEAR(prod.den[3], 5.83, 1e-2);
  EXPECT_NEAR(prod.num[0], 7.081, 2e-3);  // the thesis rounds 1.483 * 4.774 = 7.0798
  EXPECT_NEAR(prod.num[1], 16.82, 1e-2);
}

TEST(Lti, DerivativeOutput) {
  // 1/(s^2 + 3 s + 2): derivative of the step response is the impulse response e^{-t} - e^{-2t}.
  LtiBlock block(with_derivative_output(*to_state_space({{1.0}, {1.0, 3.0, 2.0}})));
  block.set_input(1.0);
  for (int k = 1; k <= 50; ++k) {
    block.advance(20'000'000);
    const double t = 0.02 * k;
    EXPECT_NEAR(block.output(1), std::exp(-t) - std::exp(-2 * t), 1e-10);
  }
}

}  // namespace
}  // namespace skytrack::sim

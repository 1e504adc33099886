// Sec. 4.3.1's delay measurement against signals with a known shift.
#include "skytrack/servo/delay_estimation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skytrack/core/random.hpp"

namespace skytrack::servo {
namespace {

constexpr double kTs = 0.065;  // seed 003 sec. 3.2.2

// An altitude that goes up and down (as in Figure 4.10), m, at sample k.
double altitude_m(double k) {
  const double t = k * kTs;
  return 1.5 + 0.4 * std::sin(2 * M_PI * t / 8.0) + 0.15 * std::sin(2 * M_PI * t / 3.1 + 0.7) + 0.05 * std::sin(2 * M_PI * t / 1.3);
}

// Figure 4.10's pair: the altitude, and the inverse of the target's image area (area ~ 1 / h^2) seen
// `delay` samples late, both with seeded noise.
void make_signals(double delay, uint64_t seed, std::vector<double>& altitude, std::vector<double>& inverse_area) {
  Rng rng(seed, "delay signals");
  altitude.clear();
  inverse_area.clear();
  for (int k = 0; k < 600; ++k) {
    altitude.push_back(altitude_m(k) + rng.normal(0.0, 0.01));
    const double area_px = 5000.0 / std::pow(altitude_m(k - delay), 2) + rng.normal(0.0, 20.0);
    inverse_area.push_back(1.0 / area_px);
  }
}

TEST(DelayEstimation, FindsTheThesisLagOf61SamplesInNoisySignals) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    std::vector<double> h, inv_area;
    make_signals(61, seed, h, inv_area);
    auto lag = estimate_lag(h, inv_area, 100, kTs);
    ASSERT_TRUE(lag.ok());
    EXPECT_EQ(lag->lag_samples, 61) << seed;
    EXPECT_NEAR(lag->lag_s, 3.965, 1e-9);  // 61 x 0.065 s
    EXPECT_GT(lag->coefficient, 0.95);
    EXPECT_EQ(lag->coefficients.size(), 201u);
    // The other way round: the altitude leads, so it lags by -61.
    auto back = estimate_lag(inv_area, h, 100, kTs);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back->lag_samples, -61);
  }
}

TEST(DelayEstimation, RefinesAFractionalLag) {
  std::vector<double> h, inv_area;
  make_signals(20.4, 9, h, inv_area);
  auto lag = estimate_lag(h, inv_area, 40, kTs);
  ASSERT_TRUE(lag.ok());
  EXPECT_EQ(lag->lag_samples, 20);
  EXPECT_NEAR(lag->lag_refined_samples, 20.4, 0.15);
}

TEST(DelayEstimation, NormalisesToTheUnitRange) {
  auto n = normalise_to_unit_range({2.0, 4.0, 3.0});
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(*n, (std::vector<double>{-1.0, 1.0, 0.0}));
}

TEST(DelayEstimation, BadInputIsNamed) {
  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {1, 2, 3, 2, 1};
  EXPECT_FALSE(estimate_lag(a, {1, 2, 3}, 1, kTs).ok());
  EXPECT_FALSE(estimate_lag(a, {1, 1, 1, 1, 1}, 1, kTs).ok());
  EXPECT_FALSE(estimate_lag(a, b, 3, kTs).ok());
  EXPECT_FALSE(estimate_lag(a, b, 1, 0.0).ok());
  EXPECT_FALSE(estimate_lag(a, {1, 2, NAN, 2, 1}, 1, kTs).ok());
  auto ok = estimate_lag(a, b, 2, kTs);
  EXPECT_TRUE(ok.ok());
  auto e = estimate_lag(a, b, 7, kTs);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("max_lag"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::servo

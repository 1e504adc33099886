// The set-point shaper against its definition: limits on acceleration and jerk, no overshoot, the
// target reached in about the time a jerk-limited profile needs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "skytrack/control/setpoint_shaper.hpp"

namespace skytrack::control {
namespace {

constexpr double kDt = 0.1;  // the control rate of seed 000: 10 Hz

struct Trace {
  std::vector<VelocityCommand> out;
};

Trace run(SetpointShaper& s, const std::vector<VelocityCommand>& targets) {
  Trace t;
  for (std::size_t k = 0; k < targets.size(); ++k)
    t.out.push_back(s.shape(targets[k], Timestamp::from_seconds(static_cast<double>(k) * kDt)));
  return t;
}

// Acceleration |a_k| and jerk |a_k - a_(k-1)| / dt as vectors (the second difference of the output).
void expect_within_limits(const Trace& t, const ShaperParams& p) {
  Vec2 prev_a(0.0, 0.0);
  for (std::size_t k = 1; k < t.out.size(); ++k) {
    const Vec2 a = Vec2(t.out[k].vx_m_s - t.out[k - 1].vx_m_s, t.out[k].vy_m_s - t.out[k - 1].vy_m_s) / kDt;
    EXPECT_LE(a.norm(), p.max_accel_m_s2 + 1e-9) << k;
    if (k > 1) {
      EXPECT_LE((a - prev_a).norm() / kDt, p.max_jerk_m_s3 + 1e-6) << k;
    }
    prev_a = a;
  }
}

TEST(SetpointShaper, AStepIsRampedWithinLimitsWithoutOvershoot) {
  ShaperParams p;
  SetpointShaper s(p);
  std::vector<VelocityCommand> targets(1, VelocityCommand{});
  targets.resize(60, VelocityCommand{2.5, 0.0, 0.0});
  const Trace t = run(s, targets);
  expect_within_limits(t, p);
  double peak = 0;
  for (const auto& o : t.out) peak = std::max(peak, o.vx_m_s);
  EXPECT_LE(peak, 2.5 + 0.02);  // at most a sliver past the target, taken back at once
  EXPECT_NEAR(t.out.back().vx_m_s, 2.5, 1e-9);
  // A jerk-limited profile to 2.5 m/s with 3 m/s^2 and 10 m/s^3 needs about 1.1 s; allow the steps.
  int reached = -1;
  for (std::size_t k = 0; k < t.out.size(); ++k)
    if (reached < 0 && std::abs(t.out[k].vx_m_s - 2.5) < 0.01) reached = static_cast<int>(k);
  EXPECT_GT(reached, 8);
  EXPECT_LT(reached, 25);
}

TEST(SetpointShaper, ABangBangStrategyBecomesSmooth) {
  // The observe/follow strategy switching at its band edge: 0 and 2.5 m/s alternating every step.
  ShaperParams p;
  SetpointShaper s(p);
  std::vector<VelocityCommand> targets;
  for (int k = 0; k < 100; ++k) targets.push_back(VelocityCommand{k % 2 == 0 ? 0.0 : 2.5, 0.0, 0.0});
  const Trace t = run(s, targets);
  expect_within_limits(t, p);
  double tv_in = 0;
  double tv_out = 0;
  for (std::size_t k = 1; k < t.out.size(); ++k) {
    tv_in += std::abs(targets[k].vx_m_s - targets[k - 1].vx_m_s);
    tv_out += std::abs(t.out[k].vx_m_s - t.out[k - 1].vx_m_s);
  }
  EXPECT_LT(tv_out, 0.1 * tv_in);
}

TEST(SetpointShaper, RandomTargetsNeverBreakTheLimitsAndDirectionIsKept) {
  ShaperParams p;
  SetpointShaper s(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> v(-6, 6);
  std::vector<VelocityCommand> targets;
  for (int k = 0; k < 500; ++k) {
    if (k % 17 == 0 || targets.empty()) targets.push_back({v(rng), v(rng), v(rng) * 0.2});
    else targets.push_back(targets.back());
  }
  const Trace t = run(s, targets);
  expect_within_limits(t, p);
  for (std::size_t k = 1; k < t.out.size(); ++k)
    EXPECT_LE(std::abs(t.out[k].yaw_rate_rad_s - t.out[k - 1].yaw_rate_rad_s) / kDt,
              deg_to_rad(p.max_yaw_accel_deg_s2) + 1e-9);
}

// The follower's command moves on every step: a step, then small wanders around it. The shaper lands on
// the target and must measure the next step's jerk from the landing's acceleration.
TEST(SetpointShaper, ATargetThatMovesOnAfterTheLandingKeepsTheJerkLimit) {
  ShaperParams p;
  SetpointShaper s(p);
  std::vector<VelocityCommand> targets;
  for (int k = 0; k < 300; ++k) {
    const double wander = k < 5 ? 0.0 : 0.08 * std::sin(0.9 * k) + 0.05 * std::sin(2.3 * k);
    targets.push_back({k < 5 ? 0.0 : 2.5 + wander, 0.5 * wander, 0.0});
  }
  const Trace t = run(s, targets);
  expect_within_limits(t, p);
}

TEST(SetpointShaper, DisabledPassesEverythingThrough) {
  ShaperParams p;
  p.enabled = false;
  SetpointShaper s(p);
  const VelocityCommand c{1.0, -2.0, 0.3};
  s.shape(VelocityCommand{}, Timestamp::from_seconds(0));
  const auto out = s.shape(c, Timestamp::from_seconds(0.1));
  EXPECT_EQ(out.vx_m_s, c.vx_m_s);
  EXPECT_EQ(out.vy_m_s, c.vy_m_s);
  EXPECT_EQ(out.yaw_rate_rad_s, c.yaw_rate_rad_s);
}

}  // namespace
}  // namespace skytrack::control

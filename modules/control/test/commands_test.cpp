#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/control/commands.hpp"

namespace skytrack::control {
namespace {

TEST(Saturate, KeepsDirectionAndClampsYawRate) {
  const VehicleLimits lim;  // 6 m/s, 90 deg/s (seed 000 VI-D)
  const VelocityCommand c = saturate(VelocityCommand{8.0, -6.0, 3.0}, lim);
  EXPECT_NEAR(std::hypot(c.vx_m_s, c.vy_m_s), 6.0, 1e-12);
  EXPECT_NEAR(c.vx_m_s / c.vy_m_s, 8.0 / -6.0, 1e-12);
  EXPECT_NEAR(c.yaw_rate_rad_s, kPi / 2, 1e-12);
  const VelocityCommand small = saturate(VelocityCommand{1.0, 2.0, -0.5}, lim);
  EXPECT_EQ(small.vx_m_s, 1.0);
  EXPECT_EQ(small.vy_m_s, 2.0);
  EXPECT_EQ(small.yaw_rate_rad_s, -0.5);
}

TEST(Pid, ProportionalIntegralDerivative) {
  Pid pid(PidGains{2.0, 0.5, 0.0, 0.0});
  Timestamp t;
  EXPECT_DOUBLE_EQ(pid.update(t, 1.0, 100.0), 2.0);  // first call: P only
  for (int i = 0; i < 10; ++i) {
    t = t + from_seconds(0.1);
    pid.update(t, 1.0, 100.0);
  }
  EXPECT_NEAR(pid.integral(), 1.0, 1e-12);
  EXPECT_NEAR(pid.update(t + from_seconds(0.1), 1.0, 100.0), 2.0 + 0.5 * 1.1, 1e-12);

  Pid d(PidGains{0.0, 0.0, 1.0, 0.0});
  d.update(Timestamp{}, 0.0, 100.0);
  EXPECT_NEAR(d.update(Timestamp::from_seconds(0.5), 1.0, 100.0), 2.0, 1e-12);  // de/dt = 2
}

TEST(Pid, IntegratorDoesNotWindUpWhileSaturated) {
  Pid pid(PidGains{1.0, 1.0, 0.0, 0.0});
  Timestamp t;
  for (int i = 0; i < 100; ++i) {
    EXPECT_LE(pid.update(t, 10.0, 2.0), 2.0);
    t = t + from_seconds(0.1);
  }
  EXPECT_LT(pid.integral(), 1e-9);  // P alone saturates, so nothing accumulated
  // The error reverses: the output leaves saturation at once instead of unwinding a large integral.
  EXPECT_LT(pid.update(t, -0.5, 2.0), 0.0);
}

}  // namespace
}  // namespace skytrack::control

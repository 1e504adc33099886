#include "skytrack/sim/gimbal.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skytrack::sim {
namespace {

TEST(Gimbal, RateStepIsFirstOrderThenRateLimited) {
  GimbalParams p;
  p.initial_pitch_deg = -45.0;
  Gimbal g(p);
  GimbalCommand c;
  c.yaw_rate_rad_s = deg_to_rad(60.0);
  g.set_command(c);
  const double tau = p.rate_time_constant_s, r = deg_to_rad(60.0);
  for (int k = 1; k <= 50; ++k) {
    g.advance(Duration(10'000'000));
    const double t = 0.01 * k;
    EXPECT_NEAR(g.state().yaw_rate_rad_s, r * (1 - std::exp(-t / tau)), 1e-12);
    EXPECT_NEAR(g.state().yaw_rad, r * (t - tau * (1 - std::exp(-t / tau))), 1e-12);
  }
  c.yaw_rate_rad_s = deg_to_rad(1000.0);  // above the 180 deg/s limit
  g.set_command(c);
  g.advance(Duration(500'000'000));
  EXPECT_NEAR(g.state().yaw_rate_rad_s, deg_to_rad(p.yaw_rate_max_deg_s), 1e-6);
}

TEST(Gimbal, StopsAtAngleLimits) {
  Gimbal g(GimbalParams{});
  GimbalCommand c;
  c.pitch_rate_rad_s = -deg_to_rad(100.0);
  g.set_command(c);
  g.advance(Duration(2'000'000'000));
  EXPECT_DOUBLE_EQ(g.state().pitch_rad, deg_to_rad(-90.0));
  EXPECT_EQ(g.state().pitch_rate_rad_s, 0.0);
  c = {};
  c.pitch_rad = deg_to_rad(-30.0);
  g.set_command(c);
  g.advance(Duration(3'000'000'000));
  EXPECT_NEAR(g.state().pitch_rad, deg_to_rad(-30.0), 1e-4);
}

TEST(Gimbal, FramesLookWhereExpected) {
  GimbalParams p;
  Gimbal g(p);
  // Level body facing north, gimbal pitch -90: the optical axis points down, image right = east.
  GimbalState s;
  s.pitch_rad = deg_to_rad(-90.0);
  const Pose3 T = g.T_body_cam(Mat3::Identity(), s);
  EXPECT_TRUE((T.rotation_matrix() * Vec3::UnitZ()).isApprox(Vec3::UnitZ(), 1e-12));
  EXPECT_TRUE((T.rotation_matrix() * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  // Pitch 0, yaw +90: looking east.
  s.pitch_rad = 0.0;
  s.yaw_rad = deg_to_rad(90.0);
  EXPECT_TRUE((g.T_body_cam(Mat3::Identity(), s).rotation_matrix() * Vec3::UnitZ()).isApprox(Vec3::UnitY(), 1e-12));
  // A stabilised gimbal keeps pointing the same way in the world when the body pitches.
  const Mat3 R_wb = rotation_from_ypr(0.3, 0.2, -0.1);
  s = {};
  s.pitch_rad = -0.5;
  const Mat3 R_wc = R_wb * g.T_body_cam(R_wb, s).rotation_matrix();
  const Mat3 R_wc_level = rotation_from_ypr(0.3, 0, 0) * g.T_body_cam(rotation_from_ypr(0.3, 0, 0), s).rotation_matrix();
  EXPECT_TRUE(R_wc.isApprox(R_wc_level, 1e-12));
}

}  // namespace
}  // namespace skytrack::sim

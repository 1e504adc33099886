#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/control/target_follower.hpp"
#include "skytrack/core/params.hpp"

namespace skytrack::control {
namespace {

FollowerInput input_at(double t, double target_north, double target_east) {
  FollowerInput in;
  in.t = Timestamp::from_seconds(t);
  in.target_valid = true;
  in.altitude_m = 5.0;
  in.p_world_target_m = Vec2(target_north, target_east);
  return in;
}

TEST(TargetFollower, HoldObserveFollow) {
  TargetFollower f;
  FollowerInput in = input_at(0.0, 5.0, 2.0);
  in.target_valid = false;
  FollowerOutput out = f.update(in);
  EXPECT_EQ(out.mode, TrackingMode::kHold);
  EXPECT_EQ(out.command.vx_m_s, 0.0);
  EXPECT_EQ(out.command.yaw_rate_rad_s, 0.0);

  // Inside the band (d = 5.4 m in [1.82, 13.74]): yaw towards the target, no translation.
  out = f.update(input_at(0.1, 5.0, 2.0));
  EXPECT_EQ(out.mode, TrackingMode::kObserving);
  EXPECT_EQ(out.command.vx_m_s, 0.0);
  EXPECT_EQ(out.command.vy_m_s, 0.0);
  EXPECT_GT(out.command.yaw_rate_rad_s, 0.0);  // target to the right

  // Beyond d_max: the Lyapunov law moves towards it.
  out = f.update(input_at(0.2, 20.0, 0.0));
  EXPECT_EQ(out.mode, TrackingMode::kFollowing);
  EXPECT_NEAR(out.command.vx_m_s, LyapunovParams{}.k1_1_s * (20.0 - out.band.d_max_m), 1e-9);
  EXPECT_NEAR(out.command.vy_m_s, 0.0, 1e-12);
  EXPECT_NEAR(out.lyapunov_v, 0.5 * std::pow(20.0 - out.band.d_max_m, 2), 1e-9);

  // Far away: saturated at 6 m/s.
  out = f.update(input_at(0.3, 80.0, 0.0));
  EXPECT_NEAR(out.command.vx_m_s, 6.0, 1e-12);
}

TEST(TargetFollower, PidLawFromParameters) {
  auto p = load_params<FollowerParams>(YAML::Load("{law: pid, limits: {max_speed_m_s: 4}}"), "follower.yaml");
  ASSERT_TRUE(p.ok()) << p.error().message;
  TargetFollower f(*p);
  const FollowerOutput out = f.update(input_at(0.0, 40.0, 0.0));
  EXPECT_EQ(out.mode, TrackingMode::kFollowing);
  EXPECT_NEAR(out.command.vx_m_s, 4.0, 1e-12);  // PID saturated at the configured limit
  auto bad = load_params<FollowerParams>(YAML::Load("{law: mpc}"), "follower.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("lyapunov, pid"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::control

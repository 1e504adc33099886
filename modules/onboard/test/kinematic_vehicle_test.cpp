#include "skytrack/onboard/kinematic_vehicle.hpp"

#include <gtest/gtest.h>

namespace skytrack::onboard {
namespace {

TEST(KinematicVehicle, FliesAHeadingFrameVelocityInTheWorld) {
  SteppedTimeline tl(Timestamp::from_seconds(10));
  KinematicVehicleParams p;
  p.move = true;
  p.yaw_deg = 90.0;  // facing east
  KinematicVehicle v(p, tl);
  VelocitySetpoint s;
  s.v_m_s = Vec3(1.0, 0.5, 0.0);  // forward 1 m/s, right 0.5 m/s
  s.altitude_m = 5.0;
  ASSERT_TRUE(v.send_velocity(s));
  ASSERT_TRUE(*tl.wait_until(Timestamp::from_seconds(2.0)));
  const Telemetry t = v.poll_telemetry();
  EXPECT_EQ(t.position.size(), 101u);  // 50 Hz from t = 0 to 2 s
  EXPECT_NEAR(v.state().p_world_m.x(), -1.0, 1e-9);  // right of east is south
  EXPECT_NEAR(v.state().p_world_m.y(), 2.0, 1e-9);
  EXPECT_NEAR(v.state().p_world_m.z(), -5.0, 1e-9);
  EXPECT_NEAR(t.position.back().p_world_m.y(), 2.0, 1e-9);
  ASSERT_TRUE(t.link);
  EXPECT_TRUE(t.link->armed);
}

TEST(KinematicVehicle, ClimbsAtItsRateAndClampsTheGimbalTilt) {
  SteppedTimeline tl(Timestamp::from_seconds(10));
  KinematicVehicleParams p;
  p.move = true;
  KinematicVehicle v(p, tl);
  VelocitySetpoint s;
  s.altitude_m = 8.0;
  ASSERT_TRUE(v.send_velocity(s));
  GimbalSetpoint g;
  g.pitch_rate_rad_s = -1.0;
  ASSERT_TRUE(v.send_gimbal(g));
  ASSERT_TRUE(*tl.wait_until(Timestamp::from_seconds(2.0)));
  (void)v.poll_telemetry();
  EXPECT_NEAR(-v.state().p_world_m.z(), 7.0, 1e-6);  // 1 m/s from 5 m
  EXPECT_NEAR(v.state().gimbal_pitch_rad, deg_to_rad(-90.0), 1e-9);
}

TEST(KinematicVehicle, AFixedCameraStaysWhereItIs) {
  SteppedTimeline tl(Timestamp::from_seconds(10));
  KinematicVehicleParams p;  // move = false
  p.altitude_m = 12.0;
  KinematicVehicle v(p, tl);
  VelocitySetpoint s;
  s.v_m_s = Vec3(3, 0, 0);
  s.yaw_rate_rad_s = 1.0;
  ASSERT_TRUE(v.send_velocity(s));
  ASSERT_TRUE(*tl.wait_until(Timestamp::from_seconds(1.0)));
  const Telemetry t = v.poll_telemetry();
  ASSERT_FALSE(t.altitude.empty());
  EXPECT_DOUBLE_EQ(t.altitude.back().altitude_m, 12.0);
  EXPECT_DOUBLE_EQ(t.attitude.back().ypr_rad.x(), 0.0);
  EXPECT_EQ(v.velocity_setpoints().size(), 1u);
  EXPECT_EQ(v.info().hold_altitude_m, 12.0);
}

TEST(KinematicVehicle, GuidedNeedsArming) {
  SteppedTimeline tl(Timestamp::from_seconds(1));
  KinematicVehicle v({}, tl);
  EXPECT_EQ(v.arm(false), CommandResult::kAccepted);
  EXPECT_EQ(v.set_mode(FlightMode::kGuided), CommandResult::kDenied);
  EXPECT_EQ(v.arm(true), CommandResult::kAccepted);
  EXPECT_EQ(v.set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  EXPECT_EQ(v.set_mode(FlightMode::kHold), CommandResult::kAccepted);
  EXPECT_EQ(v.mode(), FlightMode::kHold);
}

}  // namespace
}  // namespace skytrack::onboard

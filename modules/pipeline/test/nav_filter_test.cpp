#include "skytrack/pipeline/nav_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skytrack::pipeline {
namespace {

Timestamp at(double s) { return Timestamp::from_seconds(s); }

// A vehicle flying straight at constant velocity with heading `yaw`: every sensor exact.
struct StraightFlight {
  double yaw = deg_to_rad(30.0);
  Vec2 p0{3.0, -2.0};
  double speed = 1.5;  // forward, m/s
  double altitude = 5.0;
  [[nodiscard]] Vec2 v_world() const { return speed * Vec2(std::cos(yaw), std::sin(yaw)); }
  [[nodiscard]] Vec2 p(double t) const { return p0 + t * v_world(); }

  void feed(NavFilter& f, double t_end, double baro_bias = 0.0) const {
    for (int k = 0; k * 0.01 <= t_end + 1e-9; ++k) {
      const double t = k * 0.01;
      f.add_attitude(at(t), Vec3(yaw, 0, 0), Vec3::Zero());
      if (k % 2 == 0) f.add_velocity(at(t), Vec3(speed, 0, 0));
      if (k % 5 == 0) f.add_barometer(at(t), altitude + baro_bias);
      if (k % 4 == 0) f.add_rangefinder(at(t), altitude);
      if (k % 20 == 0) {
        const Vec2 pw = p(t);
        f.add_gps(at(t), Vec3(pw.x(), pw.y(), -altitude), Vec3(v_world().x(), v_world().y(), 0));
      }
      if (k % 2 == 0) f.add_gimbal(at(t), GimbalAngles{0.1, -0.7});
    }
  }
};

TEST(NavFilter, NotReadyUntilEverySensorSpoke) {
  NavFilter f;
  EXPECT_FALSE(f.ready());
  auto s = f.state_at(at(0.0));
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(s.error().message.find("gimbal"), std::string::npos);
  f.add_attitude(at(0.0), Vec3::Zero(), Vec3::Zero());
  f.add_barometer(at(0.0), 5.0);
  f.add_gps(at(0.0), Vec3(1, 2, -5), Vec3::Zero());
  EXPECT_FALSE(f.ready());
  f.add_gimbal(at(0.0), GimbalAngles{});
  EXPECT_TRUE(f.ready());
}

TEST(NavFilter, DeadReckoningAnchoredAtGpsMatchesTruthBetweenSamples) {
  const StraightFlight fl;
  NavFilter f;
  fl.feed(f, 2.0);
  for (double t : {1.0, 1.237, 1.5, 1.999}) {
    auto s = f.state_at(at(t));
    ASSERT_TRUE(s.ok()) << s.error().describe();
    EXPECT_NEAR((s->p_world_m - fl.p(t)).norm(), 0.0, 1e-9) << "t = " << t;
    EXPECT_NEAR((s->v_world_m_s - fl.v_world()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(s->altitude_m, fl.altitude, 1e-9);
    EXPECT_NEAR(s->yaw_rad(), fl.yaw, 1e-12);
    EXPECT_NEAR(s->gimbal.pitch_rad, -0.7, 1e-12);
  }
  // Extrapolation beyond the newest sample at the last velocity, up to max_extrapolation_s.
  auto ahead = f.state_at(at(2.3));
  ASSERT_TRUE(ahead.ok());
  EXPECT_NEAR((ahead->p_world_m - fl.p(2.3)).norm(), 0.0, 1e-9);
  auto too_far = f.state_at(at(3.0));
  ASSERT_FALSE(too_far.ok());
  EXPECT_NE(too_far.error().message.find("max_extrapolation_s"), std::string::npos);
  auto too_old = f.state_at(at(-1.0));
  ASSERT_FALSE(too_old.ok());
  EXPECT_NE(too_old.error().message.find("history_s"), std::string::npos);
}

TEST(NavFilter, GpsPullsASlowlyDriftingDeadReckoningBack) {
  // The velocity sensor reads 5 % fast: dead reckoning drifts; the GPS keeps the error bounded at
  // about drift rate x time constant.
  NavFilterParams p;
  p.gps_time_constant_s = 2.0;
  p.history_s = 5.0;
  NavFilter f(p);
  const double v = 2.0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 0.01;
    f.add_attitude(at(t), Vec3::Zero(), Vec3::Zero());
    f.add_velocity(at(t), Vec3(1.05 * v, 0, 0));
    if (k % 5 == 0) f.add_barometer(at(t), 5.0);
    if (k % 20 == 0) f.add_gps(at(t), Vec3(v * t, 0, -5), Vec3(v, 0, 0));
    f.add_gimbal(at(t), GimbalAngles{});
  }
  auto s = f.state_at(at(30.0));
  ASSERT_TRUE(s.ok());
  const double error = s->p_world_m.x() - v * 30.0;
  EXPECT_GT(error, 0.0);
  EXPECT_LT(error, 0.1 * 2.0 * 1.5);  // drift 0.1 m/s times the 2 s time constant, with margin
}

TEST(NavFilter, RangefinderRemovesBarometerBiasAndIgnoresTrees) {
  const StraightFlight fl;
  NavFilter f;
  fl.feed(f, 2.0, /*baro_bias=*/0.6);
  auto s = f.state_at(at(2.0));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s->altitude_m, fl.altitude, 0.01);
  // A tree crown 3 m under the vehicle: far from the barometer's height, ignored.
  for (int k = 201; k < 260; ++k) {
    const double t = k * 0.01;
    f.add_attitude(at(t), Vec3(fl.yaw, 0, 0), Vec3::Zero());
    f.add_barometer(at(t), fl.altitude + 0.6);
    f.add_rangefinder(at(t), 2.0);
    f.add_velocity(at(t), Vec3(fl.speed, 0, 0));
    f.add_gimbal(at(t), GimbalAngles{});
  }
  auto s2 = f.state_at(at(2.5));
  ASSERT_TRUE(s2.ok());
  EXPECT_NEAR(s2->altitude_m, fl.altitude, 0.01);
}

TEST(NavFilter, BarometerAloneWhenNoRangefinderAndTiltCorrectsRange) {
  NavFilterParams p;
  p.use_rangefinder = false;
  NavFilter f(p);
  f.add_attitude(at(0.0), Vec3(0, 0.2, 0.1), Vec3::Zero());
  f.add_barometer(at(0.0), 4.2);
  f.add_rangefinder(at(0.0), 5.0);
  f.add_gps(at(0.0), Vec3::Zero(), Vec3::Zero());
  f.add_gimbal(at(0.0), GimbalAngles{});
  EXPECT_NEAR(f.state_at(at(0.0))->altitude_m, 4.2, 1e-12);

  NavFilter g;  // tilted: the range along the body's down axis is longer than the height
  const double h = 5.0, pitch = 0.2, roll = 0.1;
  g.add_attitude(at(0.0), Vec3(0, pitch, roll), Vec3::Zero());
  g.add_barometer(at(0.0), h + 0.3);
  g.add_rangefinder(at(0.0), h / (std::cos(pitch) * std::cos(roll)));
  g.add_gps(at(0.0), Vec3::Zero(), Vec3::Zero());
  g.add_gimbal(at(0.0), GimbalAngles{});
  EXPECT_NEAR(g.state_at(at(0.0))->altitude_m, h, 1e-9);
}

TEST(NavFilter, YawAndGimbalYawInterpolateAcrossTheWrap) {
  NavFilter f;
  const double a = kPi - 0.05, b = -kPi + 0.05;  // 0.1 rad apart across +-pi
  f.add_attitude(at(0.0), Vec3(a, 0, 0), Vec3::Zero());
  f.add_attitude(at(1.0), Vec3(b, 0, 0), Vec3::Zero());
  f.add_gimbal(at(0.0), GimbalAngles{a, -0.5});
  f.add_gimbal(at(1.0), GimbalAngles{b, -0.7});
  f.add_barometer(at(0.0), 5.0);
  f.add_barometer(at(1.0), 5.0);
  f.add_gps(at(0.0), Vec3::Zero(), Vec3::Zero());
  f.add_gps(at(1.0), Vec3::Zero(), Vec3::Zero());
  auto s = f.state_at(at(0.5));
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_NEAR(std::abs(s->yaw_rad()), kPi, 1e-9);
  EXPECT_NEAR(std::abs(s->gimbal.yaw_rad), kPi, 1e-9);
  EXPECT_NEAR(s->gimbal.pitch_rad, -0.6, 1e-12);
}

TEST(NavFilter, GpsVelocityIntegratedWithoutAVelocitySensor) {
  NavFilter f;
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.2 * k;
    f.add_attitude(at(t), Vec3::Zero(), Vec3::Zero());
    f.add_barometer(at(t), 5.0);
    f.add_gps(at(t), Vec3(1.0 * t, 0.5 * t, -5), Vec3(1.0, 0.5, 0));
    f.add_gimbal(at(t), GimbalAngles{});
  }
  auto s = f.state_at(at(1.9));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR((s->p_world_m - Vec2(1.9, 0.95)).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace skytrack::pipeline

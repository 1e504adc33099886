#include <gtest/gtest.h>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack {
namespace {

TEST(Pose3, ComposeAndInverseCancel) {
  const Pose3 T_a_b(rotation_from_ypr(0.3, -0.2, 0.1), Vec3(1, 2, 3));
  const Pose3 T_b_c(rotation_from_ypr(-1.0, 0.4, 0.7), Vec3(-0.5, 0.2, 4));
  const Vec3 p_c(0.3, -0.7, 2.0);
  const Vec3 p_a = (T_a_b * T_b_c) * p_c;
  EXPECT_NEAR((p_a - T_a_b * (T_b_c * p_c)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(((T_a_b.inverse() * T_a_b) * p_c - p_c).norm(), 0.0, 1e-12);
}

TEST(Geometry, YprRoundTripAndWrap) {
  const Vec3 ypr(1.2, -0.4, 0.3);
  EXPECT_NEAR((ypr_from_rotation(rotation_from_ypr(ypr[0], ypr[1], ypr[2])) - ypr).norm(), 0.0, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-12);
}

TEST(Time, NanosecondArithmetic) {
  const auto t = Timestamp::from_seconds(1.5);
  EXPECT_EQ(t.ns(), 1500000000);
  EXPECT_EQ((t + from_seconds(0.25)).ns(), 1750000000);
  FakeClock clock;
  clock.advance(std::chrono::milliseconds(100));
  EXPECT_EQ(clock.now().ns(), 100000000);
}

}  // namespace
}  // namespace skytrack

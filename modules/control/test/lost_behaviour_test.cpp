// The lost-target behaviour's stages and set-points (lost_behaviour.hpp).
#include "skytrack/control/lost_behaviour.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skytrack::control {
namespace {

LostInput at(double t_s) {
  LostInput in;
  in.lost_for_s = t_s;
  in.estimate_valid = t_s < 12.0;
  in.p_world_at_loss_m = Vec2(20, 0);
  in.v_world_at_loss_m_s = Vec2(1, 0);
  in.p_world_uav_m = Vec2(0, 0);
  in.hold_altitude_m = 5.0;
  return in;
}

TEST(LostBehaviour, HoverIsSeed000sForEverAndTheDefault) {
  LostBehaviourParams p;
  EXPECT_EQ(p.mode, LostMode::kHover);
  for (double t : {0.0, 3.0, 30.0, 1000.0}) {
    const LostOutput o = lost_behaviour(at(t), p, VehicleLimits{});
    EXPECT_EQ(o.stage, LostStage::kHover);
    EXPECT_FALSE(o.follow_prediction);
    EXPECT_EQ(o.command.vx_m_s, 0.0);
    EXPECT_EQ(o.command.yaw_rate_rad_s, 0.0);
    EXPECT_EQ(o.altitude_setpoint_m, 5.0);
    EXPECT_FALSE(o.look_at_world_m);
  }
}

TEST(LostBehaviour, SearchGoesThroughItsStagesInOrder) {
  LostBehaviourParams p;  // hover 1.5 s, predict to 10 s, search to 60 s
  p.mode = LostMode::kSearch;
  EXPECT_EQ(lost_behaviour(at(0.5), p, {}).stage, LostStage::kHover);
  const LostOutput predict = lost_behaviour(at(3.0), p, {});
  EXPECT_EQ(predict.stage, LostStage::kPredict);
  EXPECT_TRUE(predict.follow_prediction);
  EXPECT_EQ(predict.altitude_setpoint_m, 5.0);  // at the hold height while the prediction is followed
  const LostOutput search = lost_behaviour(at(20.0), p, {});
  EXPECT_EQ(search.stage, LostStage::kSearch);
  EXPECT_EQ(search.altitude_setpoint_m, 5.0 + p.climb_m);  // seed 002's climb
  ASSERT_TRUE(search.look_at_world_m);
  // The centre: the estimate at the loss carried on for predict_s; the look-at point within the reach.
  EXPECT_NEAR(search.search_centre_m.x(), 30.0, 1e-9);
  EXPECT_LE((*search.look_at_world_m - search.search_centre_m).norm(), search.search_radius_m + 1e-9);
  EXPECT_NEAR(search.search_radius_m, std::min(p.max_look_radius_m, 1.8 * 20.0), 1e-9);
  // Towards the centre (north, the vehicle faces north): forward, at the approach speed.
  EXPECT_NEAR(search.command.vx_m_s, p.approach_speed_m_s, 1e-9);
  EXPECT_NEAR(search.command.vy_m_s, 0.0, 1e-9);
  const LostOutput ask = lost_behaviour(at(61.0), p, {});
  EXPECT_EQ(ask.stage, LostStage::kAwaitOperator);
  EXPECT_EQ(ask.command.vx_m_s, 0.0);
  EXPECT_EQ(ask.altitude_setpoint_m, 10.0);
}

TEST(LostBehaviour, TheSweepCirclesTheCentreAndTheVehicleFacesIt) {
  LostBehaviourParams p;
  p.mode = LostMode::kSearch;
  double min_angle = 10, max_angle = -10;
  for (double t = p.predict_s; t < p.predict_s + p.sweep_period_s; t += 0.1) {
    const LostOutput o = lost_behaviour(at(t), p, {});
    ASSERT_TRUE(o.look_at_world_m);
    const Vec2 d = *o.look_at_world_m - o.search_centre_m;
    const double a = std::atan2(d.y(), d.x());
    min_angle = std::min(min_angle, a);
    max_angle = std::max(max_angle, a);
    EXPECT_LE(std::abs(o.command.yaw_rate_rad_s), VehicleLimits{}.max_yaw_rate_rad_s() + 1e-9);
  }
  EXPECT_LT(min_angle, -3.0);  // all the way round
  EXPECT_GT(max_angle, 3.0);
}

TEST(LostBehaviour, WithoutAnEstimateAtTheLossItAsksTheOperator) {
  LostInput in = at(12.0);
  in.p_world_at_loss_m.reset();
  LostBehaviourParams p;
  p.mode = LostMode::kSearch;
  EXPECT_EQ(lost_behaviour(in, p, {}).stage, LostStage::kAwaitOperator);
}

}  // namespace
}  // namespace skytrack::control

// The closed loop with the camera in it: rendered frames -> KCF -> pipeline -> vehicle and gimbal. Short
// runs of the default scenario and of a scenario with an early full occlusion, checked against the
// simulator's truth, and the determinism of a seeded run.
#include "skytrack/closed_loop/closed_loop.hpp"

#include <gtest/gtest.h>

#include "skytrack/vision/kcf_tracker.hpp"

namespace skytrack::closed_loop {
namespace {

std::unique_ptr<vision::Tracker> make_kcf() {
  vision::TrackerRegistry registry;
  vision::register_kcf_trackers(registry);
  auto t = registry.create("kcf-onboard");  // skytrack sim's default
  EXPECT_TRUE(t.ok()) << t.error().describe();
  return t.ok() ? std::move(*t) : nullptr;
}

sim::Scenario short_default(double duration_s) {
  sim::Scenario sc;
  sc.duration_s = duration_s;
  return sc;
}

// The target walks east through a 7 m covered passage that crosses the camera's view 8 m ahead, hidden
// for about 6 s, and comes out as far from the hovering vehicle as it went in (the same image scale).
sim::Scenario lateral_passage() {
  sim::Scenario sc;
  sc.name = "lateral_passage";
  sc.duration_s = 18.0;
  sc.world.random_trees.count = 0;
  sc.world.lighting.keyframes.clear();
  sim::OccluderParams passage = sc.world.occluders.front();  // the default scenario's passage, turned east-west
  passage.n_m = 8.0;
  passage.e_m = 0.0;
  passage.yaw_deg = 90.0;
  sc.world.occluders = {passage};
  sc.target.start_n_m = 8.0;
  sc.target.start_e_m = -6.0;
  sc.target.start_heading_deg = 90.0;
  sc.vehicle.initial.n_m = 0.0;
  sc.vehicle.initial.e_m = 0.0;
  sc.vehicle.initial.yaw_deg = -37.0;  // facing the target
  sc.gimbal.initial_pitch_deg = -24.0;
  sim::WaypointPass pass;
  pass.t_s = 0.0;
  pass.from_n_m = 8.0;
  pass.from_e_m = -4.5;
  pass.to_n_m = 8.0;
  pass.to_e_m = 6.0;
  pass.speed_m_s = 1.3;
  sc.target.random_waypoints.passes = {pass};
  return sc;
}

TEST(ClosedLoop, KcfOnboardTakesItsIntervalsInSeconds) {
  // No adaptation by name and video rate any more: the tracker applies 1/15 s at whatever rate it sees.
  vision::TrackerRegistry registry;
  vision::register_kcf_trackers(registry);
  auto t = registry.create("kcf-onboard");
  ASSERT_TRUE(t.ok()) << t.error().describe();
  EXPECT_NEAR(dynamic_cast<vision::KcfTracker*>(t->get())->params().scale_interval_s, 1.0 / 15.0, 1e-4);
}

TEST(ClosedLoop, ShortDefaultScenarioKeepsTheTargetInView) {
  auto r = run_closed_loop(short_default(12.0), 1, ClosedLoopParams{}, make_kcf());
  ASSERT_TRUE(r.ok()) << r.error().describe();
  const RunMetrics& m = r->metrics;
  EXPECT_GE(m.target_in_view_fraction, 0.98);
  EXPECT_GE(m.frames_tracked_fraction, 0.9);
  EXPECT_LT(m.following_distance_rmse_m, 0.5);
  EXPECT_LT(m.target_position_rmse_m, 2.0);
  EXPECT_GT(r->control.size(), 100u);
  EXPECT_GT(r->frames.size(), 300u);
}

TEST(ClosedLoop, TheSameSeedGivesTheSameRun) {
  auto a = run_closed_loop(short_default(5.0), 7, ClosedLoopParams{}, make_kcf());
  auto b = run_closed_loop(short_default(5.0), 7, ClosedLoopParams{}, make_kcf());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->control.size(), b->control.size());
  ASSERT_EQ(a->frames.size(), b->frames.size());
  for (std::size_t i = 0; i < a->control.size(); ++i) {
    const ControlRecord &x = a->control[i], &y = b->control[i];
    ASSERT_EQ(x.p_world_uav_m, y.p_world_uav_m) << "control step " << i;
    ASSERT_EQ(x.p_world_target_est_m, y.p_world_target_est_m) << "control step " << i;
    ASSERT_EQ(x.command.vx_m_s, y.command.vx_m_s);
    ASSERT_EQ(x.command.vy_m_s, y.command.vy_m_s);
    ASSERT_EQ(x.command.yaw_rate_rad_s, y.command.yaw_rate_rad_s);
    ASSERT_EQ(x.mode, y.mode);
  }
  for (std::size_t i = 0; i < a->frames.size(); ++i) {
    ASSERT_EQ(a->frames[i].box_px, b->frames[i].box_px) << "frame " << i;
    ASSERT_EQ(a->frames[i].confidence, b->frames[i].confidence) << "frame " << i;
  }
  EXPECT_EQ(a->metrics.command_total_variation, b->metrics.command_total_variation);
  // Another seed is another run.
  auto c = run_closed_loop(short_default(5.0), 8, ClosedLoopParams{}, make_kcf());
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->control.back().p_world_target_m, c->control.back().p_world_target_m);
}

TEST(ClosedLoop, AFullOcclusionIsBridgedAndTheTargetReacquired) {
  // Seed 000's hover (lost_behaviour.mode hover) and the default lost-target behaviour.
  for (const control::LostMode mode : {control::LostMode::kHover, control::LostMode::kSearch}) {
    ClosedLoopParams params;
    params.pipeline.lost_behaviour.mode = mode;
    auto r = run_closed_loop(lateral_passage(), 3, params, make_kcf());
    ASSERT_TRUE(r.ok()) << r.error().describe();
    const RunMetrics& m = r->metrics;
    EXPECT_GE(m.occlusions, 1);
    EXPECT_EQ(m.reacquired_occlusions, m.occlusions);
    // Hover: the vehicle hovered while the target was lost. Search: for hover_s, then it climbed.
    bool hovered = false, climbed = false;
    for (const ControlRecord& c : r->control)
      if (c.phase == pipeline::TrackPhase::kLost) {
        if (c.lost_stage == control::LostStage::kHover) {
          hovered = true;
          EXPECT_EQ(c.mode, control::TrackingMode::kHold);
          EXPECT_EQ(c.command.vx_m_s, 0.0);
          EXPECT_EQ(c.command.vy_m_s, 0.0);
        } else {
          EXPECT_EQ(mode, control::LostMode::kSearch);
          if (c.lost_stage == control::LostStage::kSearch || c.lost_stage == control::LostStage::kAwaitOperator) {
            EXPECT_GT(c.altitude_setpoint_m, 5.0 + params.pipeline.lost_behaviour.climb_m - 1e-9);
            climbed = true;
          }
        }
      }
    EXPECT_TRUE(hovered);
    if (mode == control::LostMode::kHover) {
      EXPECT_FALSE(climbed);
    }
    EXPECT_GE(m.target_in_view_fraction, 0.9);
  }
}

TEST(ClosedLoop, TheTruthTrackerRunsTheControlLoopWithoutImages) {
  sim::Scenario sc = short_default(30.0);
  sc.camera.render = false;
  auto r = run_closed_loop(sc, 2, ClosedLoopParams{}, TrackerChoice::truth());
  ASSERT_TRUE(r.ok()) << r.error().describe();
  EXPECT_GE(r->metrics.target_in_view_fraction, 0.98);
  EXPECT_GE(r->metrics.frames_tracked_fraction, 0.98);
  EXPECT_LT(r->metrics.target_position_rmse_m, 2.0);
  EXPECT_EQ(r->sim_stats.frames_rendered, 0);
  auto again = run_closed_loop(sc, 2, ClosedLoopParams{}, TrackerChoice::truth());
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(r->control.size(), again->control.size());
  for (std::size_t i = 0; i < r->control.size(); ++i)
    ASSERT_EQ(r->control[i].p_world_uav_m, again->control[i].p_world_uav_m) << "control step " << i;
}

TEST(ClosedLoop, ScenariosThatCannotRunAreErrors) {
  sim::Scenario sc = short_default(1.0);
  sc.camera.render = false;
  auto r = run_closed_loop(sc, 1, ClosedLoopParams{}, make_kcf());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("render"), std::string::npos);
  auto none = run_closed_loop(short_default(1.0), 1, ClosedLoopParams{}, nullptr);
  ASSERT_FALSE(none.ok());
}

}  // namespace
}  // namespace skytrack::closed_loop

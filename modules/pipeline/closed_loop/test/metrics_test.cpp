// The run metrics on hand-made records whose answers are known.
#include "skytrack/closed_loop/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skytrack::closed_loop {
namespace {

constexpr double kDt = 1.0 / 30.0;

// n frames at 30 Hz, target visible and tracked correctly, box centred on the truth.
std::vector<FrameRecord> tracked_frames(int n) {
  std::vector<FrameRecord> out;
  for (int i = 0; i < n; ++i) {
    FrameRecord f;
    f.index = i;
    f.t_capture_s = i * kDt;
    f.after_selection = true;
    f.processed = true;
    f.target_center_in_image = true;
    f.visible_fraction = 1.0;
    f.truth_box_px = cv::Rect2d(100, 100, 20, 40);
    f.phase = pipeline::TrackPhase::kTracking;
    f.status = vision::TrackStatus::kTracking;
    f.box_px = cv::Rect2d(101, 99, 20, 40);
    f.correct = true;
    out.push_back(f);
  }
  return out;
}

TEST(Metrics, OutputOnTargetUsesTheBoxCentreAndTheMargin) {
  EvaluationParams p;
  FrameRecord f = tracked_frames(1)[0];
  EXPECT_TRUE(output_on_target(f, p));
  f.box_px.x = 100 + 10 + 1;  // centre at x = 121: 1 px outside the truth box, inside the 2 px margin
  EXPECT_TRUE(output_on_target(f, p));
  f.box_px.x = 100 + 10 + 3;
  EXPECT_FALSE(output_on_target(f, p));
  f = tracked_frames(1)[0];
  f.phase = pipeline::TrackPhase::kLost;
  EXPECT_FALSE(output_on_target(f, p));
}

TEST(Metrics, TableIAndInViewCountOnlyAfterSelection) {
  auto frames = tracked_frames(100);
  frames[0].after_selection = false;           // before selection: ignored
  frames[0].target_center_in_image = false;
  frames[10].target_center_in_image = false;   // out of view and not present
  frames[10].visible_fraction = 0.0;
  frames[10].correct = false;
  frames[10].phase = pipeline::TrackPhase::kLost;
  frames[20].correct = false;                  // present, reported, off target: a false track
  frames[30].dropped = true;                   // dropped: in the view statistics only
  frames[30].processed = false;
  const RunMetrics m = compute_metrics(frames, {}, EvaluationParams{});
  EXPECT_EQ(m.frames_captured, 100);
  EXPECT_EQ(m.frames_dropped, 1);
  EXPECT_NEAR(m.target_in_view_fraction, 98.0 / 99.0, 1e-12);
  EXPECT_EQ(m.table_i.n_s, 98);
  EXPECT_EQ(m.table_i.n_t, 97);
  EXPECT_EQ(m.table_i.n_td, 96);
  EXPECT_EQ(m.table_i.false_tracked, 1);
  EXPECT_NEAR(m.frames_tracked_fraction, 96.0 / 97.0, 1e-12);
  EXPECT_NEAR(m.lost_fraction, 1.0 / 98.0, 1e-12);
}

TEST(Metrics, OcclusionsAreCountedAndReacquisitionTimed) {
  auto frames = tracked_frames(600);  // 20 s
  // Occlusion A: hidden 3 s from t = 2 s, re-acquired 0.5 s after it reappears.
  for (int i = 60; i < 150; ++i) {
    frames[i].visible_fraction = 0.0;
    frames[i].correct = false;
    frames[i].phase = pipeline::TrackPhase::kLost;
  }
  for (int i = 150; i < 165; ++i) frames[i].correct = false;
  // A short flicker (0.5 s): not an occlusion.
  for (int i = 250; i < 265; ++i) frames[i].visible_fraction = 0.0;
  // Occlusion B: hidden 2 s, never re-acquired (the tracker stays off target).
  for (int i = 400; i < 460; ++i) frames[i].visible_fraction = 0.0;
  for (int i = 400; i < 600; ++i) frames[i].correct = false;
  const RunMetrics m = compute_metrics(frames, {}, EvaluationParams{});
  EXPECT_EQ(m.occlusions, 2);
  EXPECT_EQ(m.reacquired_occlusions, 1);
  ASSERT_EQ(m.reacquisition_time_s.size(), 1u);
  EXPECT_NEAR(m.reacquisition_time_s[0], 15 * kDt, 1e-9);

  EvaluationParams strict;
  strict.occlusion_min_s = 2.5;  // only A is long enough
  const RunMetrics s = compute_metrics(frames, {}, strict);
  EXPECT_EQ(s.occlusions, 1);
  EXPECT_EQ(s.reacquired_occlusions, 1);
}

TEST(Metrics, AnOcclusionThatNeverEndsIsNotReacquired) {
  auto frames = tracked_frames(200);
  for (int i = 100; i < 200; ++i) {
    frames[i].visible_fraction = 0.0;
    frames[i].correct = false;
  }
  const RunMetrics m = compute_metrics(frames, {}, EvaluationParams{});
  EXPECT_EQ(m.occlusions, 1);
  EXPECT_EQ(m.reacquired_occlusions, 0);
}

TEST(Metrics, ControlErrorsAgainstTheBandAndTheTruth) {
  std::vector<ControlRecord> c;
  for (int k = 0; k < 4; ++k) {
    ControlRecord r;
    r.t_s = 0.1 * k;
    r.active = true;
    r.true_band = control::DistanceBand{2.0, 10.0};
    r.estimate_valid = true;
    r.p_world_target_m = Vec2(1.0, 2.0);
    r.p_world_target_est_m = Vec2(1.0, 2.0) + Vec2(0.3, 0.4);  // 0.5 m off
    r.p_world_uav_nav_m = Vec2(0.3, 0.4);                       // the navigation error explains all of it
    r.v_world_target_m_s = Vec2(1.0, 0.0);
    r.v_world_target_est_m_s = Vec2(1.2, 0.0);
    r.mode = k < 2 ? control::TrackingMode::kObserving : control::TrackingMode::kFollowing;
    c.push_back(r);
  }
  c[0].true_distance_m = 5.0;   // in the band: no error
  c[1].true_distance_m = 12.0;  // 2 m beyond d_max
  c[2].true_distance_m = 1.0;   // 1 m inside d_min
  c[3].true_distance_m = 10.0;
  for (auto& r : c) r.estimated_distance_m = r.true_distance_m + 0.1;
  c[0].command.vx_m_s = 0.0;
  c[1].command.vx_m_s = 3.0;
  c[2].command.vx_m_s = 3.0;
  c[2].command.vy_m_s = 4.0;
  c[3].command.yaw_rate_rad_s = -0.5;
  ControlRecord idle;  // inactive steps are ignored
  idle.t_s = 0.4;
  idle.true_distance_m = 100.0;
  c.push_back(idle);
  const RunMetrics m = compute_metrics({}, c, EvaluationParams{});
  EXPECT_NEAR(m.following_distance_rmse_m, std::sqrt((4.0 + 1.0) / 4.0), 1e-12);
  EXPECT_NEAR(m.target_position_rmse_m, 0.5, 1e-12);
  EXPECT_NEAR(m.relative_position_rmse_m, 0.0, 1e-12);
  EXPECT_NEAR(m.target_velocity_rmse_m_s, 0.2, 1e-12);
  EXPECT_NEAR(m.distance_estimate_rmse_m, 0.1, 1e-12);
  EXPECT_NEAR(m.command_total_variation, 3.0 + 4.0 + 5.0, 1e-12);  // |(3,0)| + |(0,4)| + |(-3,-4)|
  EXPECT_NEAR(m.yaw_rate_total_variation_rad_s, 0.5, 1e-12);
  EXPECT_NEAR(m.mean_distance_m, 7.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.min_distance_m, 1.0);
  EXPECT_DOUBLE_EQ(m.max_distance_m, 12.0);
  EXPECT_DOUBLE_EQ(m.observing_fraction, 0.5);
  EXPECT_DOUBLE_EQ(m.following_fraction, 0.5);
}

TEST(Metrics, SpreadOfRuns) {
  const Spread s = spread({1.0, 4.0, 2.5});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  const Spread e = spread({});
  EXPECT_DOUBLE_EQ(e.mean, 0.0);
}

// The sent set-points' smoothness (issue 13), by hand: at 10 Hz, u = 0, 0, 2.5, 2.5, 2.5 (a step) then
// (2.5, 1) (a step sideways). Accelerations 0, 25, 0, 0, 10 m/s^2; jerks 250, 250, 0, 100 m/s^3. Total
// variation 2.5 + 1 = 3.5 m/s over 0.5 s: 7 m/s^2. An inactive step in between is skipped.
TEST(Metrics, SentSetpointSmoothnessIsTheSecondDifferenceOfTheWorldVelocity) {
  std::vector<ControlRecord> c;
  const Vec2 u[] = {{0, 0}, {0, 0}, {2.5, 0}, {2.5, 0}, {2.5, 0}, {2.5, 1.0}};
  for (int k = 0; k < 6; ++k) {
    ControlRecord r;
    r.t_s = 0.1 * k;
    r.active = true;
    r.v_world_sent_m_s = u[k];
    c.push_back(r);
    if (k == 3) {
      ControlRecord idle;  // not counted
      idle.t_s = 0.35;
      idle.v_world_sent_m_s = Vec2(40, 40);
      c.push_back(idle);
    }
  }
  const RunMetrics m = compute_metrics({}, c, EvaluationParams{});
  EXPECT_NEAR(m.command_total_variation_m_s2, 3.5 / 0.5, 1e-9);
  EXPECT_NEAR(m.command_peak_accel_m_s2, 25.0, 1e-9);
  EXPECT_NEAR(m.command_peak_jerk_m_s3, 250.0, 1e-9);
  // A ramp at exactly 3 m/s^2 has no jerk after its start.
  std::vector<ControlRecord> ramp;
  for (int k = 0; k < 20; ++k) {
    ControlRecord r;
    r.t_s = 0.1 * k;
    r.active = true;
    r.v_world_sent_m_s = Vec2(0.3 * k, 0.0);
    ramp.push_back(r);
  }
  const RunMetrics mr = compute_metrics({}, ramp, EvaluationParams{});
  EXPECT_NEAR(mr.command_peak_accel_m_s2, 3.0, 1e-9);
  EXPECT_NEAR(mr.command_peak_jerk_m_s3, 0.0, 1e-6);
  EXPECT_NEAR(mr.command_total_variation_m_s2, 3.0, 1e-9);
}

}  // namespace
}  // namespace skytrack::closed_loop

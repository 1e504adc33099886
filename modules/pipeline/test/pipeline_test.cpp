// The onboard pipeline on synthetic inputs: a scripted tracker reports the box where the camera geometry
// puts a known target, so every stage downstream (geolocation, IMM-EKF, gimbal, strategy, following law)
// can be checked against the truth.
#include "skytrack/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>

namespace skytrack::pipeline {
namespace {

using control::TrackingMode;
using vision::TrackOutput;
using vision::TrackStatus;

Timestamp at(double s) { return Timestamp::from_seconds(s); }

// Reports whatever the test scripted for the next frame (the last one again when the script runs out).
class ScriptedTracker final : public vision::Tracker {
 public:
  explicit ScriptedTracker(std::deque<TrackOutput>* script, std::vector<vision::TrackHint>* hints = nullptr)
      : script_(script), hints_(hints) {}
  [[nodiscard]] std::string name() const override { return "scripted"; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override {
    last_t_ = t_capture;
    return vision::validate_init(frame, box_px);
  }
  Result<TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                             const std::optional<vision::TrackHint>& prior = std::nullopt) override {
    if (auto st = vision::validate_frame(frame); !st) return st.error();
    if (t_capture <= last_t_) return make_error(ErrorCode::kInvalidArgument, "frame times must increase");
    last_t_ = t_capture;
    if (script_->empty()) return make_error(ErrorCode::kFailedPrecondition, "script empty");
    TrackOutput out = script_->front();
    if (script_->size() > 1) script_->pop_front();
    if (hints_) hints_->push_back(prior.value_or(vision::TrackHint{}));  // the prior this frame came with (empty if none)
    return out;
  }
  bool declare_lost(Timestamp /*t_capture*/) override {
    ++declared_lost;
    return true;
  }
  int declared_lost = 0;

 private:
  std::deque<TrackOutput>* script_;
  std::vector<vision::TrackHint>* hints_;
  Timestamp last_t_;
};

struct Scene {
  PinholeCamera camera = PinholeCamera::from_hfov(640, 360, deg_to_rad(60.0));
  PipelineParams params;
  cv::Mat image = cv::Mat(360, 640, CV_8UC3, cv::Scalar(90, 120, 80));
  std::deque<TrackOutput> script;
  std::vector<vision::TrackHint> hints;

  Scene() {
    // Exact inputs: the test's geometry has no noise, the covariance only weights the IMM.
    params.camera_x_m = params.camera_y_m = params.camera_z_m = 0.0;
  }

  // Vehicle at (0, 0), heading north, 5 m up; gimbal angles relative to the heading frame.
  [[nodiscard]] NavState nav(double t, GimbalAngles g = {0.0, deg_to_rad(-45.0)}, double yaw = 0.0) const {
    NavState s;
    s.t = at(t);
    s.ypr_rad = Vec3(yaw, 0, 0);
    s.altitude_m = 5.0;
    s.gimbal = g;
    s.position_covariance_m2 = Mat2::Identity() * 0.01;
    return s;
  }

  // Where the tracked point (target_height_m above the ground at p_world) appears.
  [[nodiscard]] std::optional<Vec2> pixel_of(const Vec2& p_world, const NavState& s) const {
    const Vec3 rel(p_world.x() - s.p_world_m.x(), p_world.y() - s.p_world_m.y(), s.altitude_m - params.target_height_m);
    const Mat3 R_world_base = Eigen::AngleAxisd(s.yaw_rad(), Vec3::UnitZ()).toRotationMatrix();
    return camera.project(estimation::R_base_cam(s.gimbal).transpose() * (R_world_base.transpose() * rel));
  }

  [[nodiscard]] TrackOutput box_at(const Vec2& uv, TrackStatus status = TrackStatus::kTracking) const {
    TrackOutput o;
    o.box_px = cv::Rect2d(uv.x() - 10.0, uv.y() - 20.0, 20.0, 40.0);
    o.confidence = status == TrackStatus::kTracking ? 0.6 : 0.1;
    o.status = status;
    return o;
  }

  Result<Pipeline> make() {
    auto t = std::make_unique<ScriptedTracker>(&script, &hints);
    tracker = t.get();
    return Pipeline::create(params, camera, std::move(t));
  }
  ScriptedTracker* tracker = nullptr;  // owned by the pipeline made last

  // Image length of the target (a vertical segment from the ground to 2 x target_height_m) at p_world.
  [[nodiscard]] double height_px(const Vec2& p_world, const NavState& s) const {
    const Mat3 R_world_base = Eigen::AngleAxisd(s.yaw_rad(), Vec3::UnitZ()).toRotationMatrix();
    auto project = [&](double h) {
      const Vec3 rel(p_world.x() - s.p_world_m.x(), p_world.y() - s.p_world_m.y(), s.altitude_m - h);
      return *camera.project(estimation::R_base_cam(s.gimbal).transpose() * (R_world_base.transpose() * rel));
    };
    return (project(0.0) - project(2.0 * params.target_height_m)).norm();
  }
};

TEST(Pipeline, RejectsBadConstruction) {
  Scene sc;
  auto no_tracker = Pipeline::create(sc.params, sc.camera, nullptr);
  ASSERT_FALSE(no_tracker.ok());
  EXPECT_NE(no_tracker.error().message.find("tracker"), std::string::npos);
  sc.params.target_height_m = 6.0;
  auto high = sc.make();
  ASSERT_FALSE(high.ok());
  EXPECT_NE(high.error().message.find("target_height_m"), std::string::npos);
}

TEST(Pipeline, FramesBeforeSelectionOrOutOfOrderAreErrors) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  FrameInput f{at(0.0), sc.image, sc.nav(0.0)};
  auto early = p->process_frame(f, at(0.0), sc.nav(0.0));
  ASSERT_FALSE(early.ok());
  EXPECT_EQ(early.error().code, ErrorCode::kFailedPrecondition);
  const Vec2 target(5.0, 0.0);
  const Vec2 uv = *sc.pixel_of(target, sc.nav(0.0));
  ASSERT_TRUE(p->select_target(f, sc.box_at(uv).box_px).ok());
  sc.script = {sc.box_at(uv)};
  auto same_time = p->process_frame(f, at(0.0), sc.nav(0.0));
  ASSERT_FALSE(same_time.ok());
  EXPECT_EQ(same_time.error().code, ErrorCode::kInvalidArgument);
}

TEST(Pipeline, LocatesAStillTargetExactlyAndObservesItInsideTheBand) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 target(5.0, 1.0);  // d = 5.1 m: inside [5 tan 20, 5 tan 70] = [1.82, 13.74] m
  const NavState s0 = sc.nav(0.0);
  const Vec2 uv = *sc.pixel_of(target, s0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(uv).box_px).ok());
  for (int k = 1; k <= 30; ++k) {
    const double t = k / 30.0;
    const NavState s = sc.nav(t);
    sc.script = {sc.box_at(*sc.pixel_of(target, s))};
    auto out = p->process_frame({at(t), sc.image, s}, at(t), s);
    ASSERT_TRUE(out.ok()) << out.error().describe();
    EXPECT_EQ(out->phase, TrackPhase::kTracking);
    ASSERT_TRUE(out->measured);
    EXPECT_NEAR((out->measured_p_world_m - target).norm(), 0.0, 1e-6);  // eq. 1-2 are exact without noise
  }
  const ControlOutput c = p->control(at(1.0), sc.nav(1.0));
  ASSERT_TRUE(c.estimate_valid);
  EXPECT_NEAR((c.estimate.p_world_m() - target).norm(), 0.0, 1e-3);
  EXPECT_LT(c.estimate.v_world_m_s().norm(), 1e-3);
  EXPECT_EQ(c.follower.mode, TrackingMode::kObserving);
  EXPECT_DOUBLE_EQ(c.follower.command.vx_m_s, 0.0);  // observing: no horizontal motion (seed 000 V-B-1)
  EXPECT_DOUBLE_EQ(c.follower.command.vy_m_s, 0.0);
  EXPECT_GT(c.follower.command.yaw_rate_rad_s, 0.0);  // target to the right: yaw right
  EXPECT_DOUBLE_EQ(c.altitude_setpoint_m, 5.0);
}

TEST(Pipeline, FollowsAFarTargetTowardsItAndEstimatesItsVelocity) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 v_target(1.2, 0.0);
  auto target_at = [&](double t) -> Vec2 { return Vec2(16.0, 0.0) + t * v_target; };  // beyond d_max = 13.74 m
  const GimbalAngles g{0.0, deg_to_rad(-20.0)};
  const NavState s0 = sc.nav(0.0, g);
  const auto sel = p->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(target_at(0.0), s0)).box_px);
  ASSERT_TRUE(sel.ok()) << sel.error().describe() << " at " << sc.pixel_of(target_at(0.0), s0)->transpose();
  for (int k = 1; k <= 150; ++k) {
    const double t = k / 30.0;
    const NavState s = sc.nav(t, g);
    sc.script = {sc.box_at(*sc.pixel_of(target_at(t), s))};
    ASSERT_TRUE(p->process_frame({at(t), sc.image, s}, at(t), s).ok());
  }
  const ControlOutput c = p->control(at(5.0), sc.nav(5.0, g));
  ASSERT_TRUE(c.estimate_valid);
  EXPECT_NEAR((c.estimate.p_world_m() - target_at(5.0)).norm(), 0.0, 0.05);
  EXPECT_NEAR((c.estimate.v_world_m_s() - v_target).norm(), 0.0, 0.05);
  EXPECT_EQ(c.follower.mode, TrackingMode::kFollowing);
  EXPECT_GT(c.follower.command.vx_m_s, v_target.x());  // closes in faster than the target moves away
  EXPECT_NEAR(c.follower.command.vy_m_s, 0.0, 1e-3);
}

TEST(Pipeline, LostTargetMeansHoverWhileTheGimbalFollowsThePrediction) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 v_target(0.0, 1.0);  // walking to the right
  auto target_at = [&](double t) -> Vec2 { return Vec2(16.0, 0.0) + t * v_target; };
  const GimbalAngles g{0.0, deg_to_rad(-20.0)};
  const NavState s0 = sc.nav(0.0, g);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(target_at(0.0), s0)).box_px).ok());
  for (int k = 1; k <= 90; ++k) {
    const double t = k / 30.0;
    const NavState s = sc.nav(t, g);
    sc.script = {sc.box_at(*sc.pixel_of(target_at(t), s))};
    ASSERT_TRUE(p->process_frame({at(t), sc.image, s}, at(t), s).ok());
  }
  EXPECT_EQ(p->control(at(3.0), sc.nav(3.0, g)).follower.mode, TrackingMode::kFollowing);

  TrackOutput lost = sc.box_at(Vec2(320, 180), TrackStatus::kLost);
  sc.script = {lost};
  const NavState s = sc.nav(3.1, g);
  auto out = p->process_frame({at(3.1), sc.image, s}, at(3.15), s);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->phase, TrackPhase::kLost);
  EXPECT_FALSE(out->measured);
  // The predicted target is to the right of the optical axis (it walks right): the gimbal pans right.
  EXPECT_GT(out->gimbal.yaw_rate_rad_s, 0.0);

  const ControlOutput c = p->control(at(3.2), sc.nav(3.2, g));
  EXPECT_EQ(c.phase, TrackPhase::kLost);
  EXPECT_TRUE(c.estimate_valid);             // the prediction is still there ...
  EXPECT_EQ(c.follower.mode, TrackingMode::kHold);  // ... but the vehicle hovers (seed 000 III-B)
  EXPECT_DOUBLE_EQ(c.follower.command.vx_m_s, 0.0);
  EXPECT_DOUBLE_EQ(c.follower.command.vy_m_s, 0.0);
  EXPECT_DOUBLE_EQ(c.follower.command.yaw_rate_rad_s, 0.0);
  EXPECT_NEAR(p->lost_for_s(at(3.2)), 0.1, 1e-9);

  // Past lost_predict_max_s the gimbal holds too.
  const double late = 3.1 + sc.params.lost_predict_max_s + 0.5;
  auto held = p->process_frame({at(late), sc.image, sc.nav(late, g)}, at(late), sc.nav(late, g));
  ASSERT_TRUE(held.ok());
  EXPECT_DOUBLE_EQ(held->gimbal.yaw_rate_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(held->gimbal.pitch_rate_rad_s, 0.0);
}

TEST(Pipeline, HintsTheTrackerWithTheRangeScaleAndWhileLostWithThePredictedPosition) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 v_target(-1.0, 0.5);  // coming closer, to the right
  auto target_at = [&](double t) -> Vec2 { return Vec2(16.0, 0.0) + t * v_target; };
  const GimbalAngles g{0.0, deg_to_rad(-20.0)};
  const NavState s0 = sc.nav(0.0, g);
  const double h0 = sc.height_px(target_at(0.0), s0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(target_at(0.0), s0)).box_px).ok());
  for (int k = 1; k <= 90; ++k) {
    const double t = k / 30.0;
    const NavState s = sc.nav(t, g);
    sc.script = {sc.box_at(*sc.pixel_of(target_at(t), s))};
    ASSERT_TRUE(p->process_frame({at(t), sc.image, s}, at(t), s).ok());
  }
  ASSERT_EQ(sc.hints.size(), 90u);
  for (std::size_t k = 0; k < sc.hints.size(); ++k) {
    const double t = double(k + 1) / 30.0;
    EXPECT_FALSE(sc.hints[k].centre_px.has_value()) << "no position hint while tracking";
    ASSERT_TRUE(sc.hints[k].scale.has_value()) << "frame " << k;
    // The projected height at the predicted range over that at the selection; the prediction lags the
    // truth by under a frame of motion once the filter has converged.
    if (k > 30) {
      EXPECT_NEAR(*sc.hints[k].scale, sc.height_px(target_at(t), sc.nav(t, g)) / h0, 0.01) << "frame " << k;
    }
  }
  EXPECT_GT(*sc.hints.back().scale, 1.15) << "the target came 3 m closer";

  sc.script = {sc.box_at(Vec2(320, 180), TrackStatus::kLost)};
  for (int k = 0; k < 2; ++k) {
    const double t = 3.1 + k / 30.0;
    ASSERT_TRUE(p->process_frame({at(t), sc.image, sc.nav(t, g)}, at(t), sc.nav(t, g)).ok());
  }
  // The first lost frame was announced by the tracker itself; the next comes with the prediction.
  ASSERT_TRUE(sc.hints.back().centre_px.has_value());
  const double t_last = 3.1 + 1.0 / 30.0;
  const Vec2 truth = *sc.pixel_of(target_at(t_last), sc.nav(t_last, g));
  EXPECT_NEAR(sc.hints.back().centre_px->x, truth.x(), 2.0);
  EXPECT_NEAR(sc.hints.back().centre_px->y, truth.y(), 2.0);
  // The gate: the prediction's 1.5-sigma ellipse (at least 1.5 m) projected: tens of pixels at 14 m.
  ASSERT_TRUE(sc.hints.back().radius_px.has_value());
  EXPECT_GT(*sc.hints.back().radius_px, 5.0);
  EXPECT_LT(*sc.hints.back().radius_px, 300.0);

  sc.params.hint_tracker = false;
  sc.hints.clear();
  auto quiet = sc.make();
  ASSERT_TRUE(quiet.ok());
  ASSERT_TRUE(quiet->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(target_at(0.0), s0)).box_px).ok());
  sc.script = {sc.box_at(*sc.pixel_of(target_at(0.1), sc.nav(0.1, g)))};
  ASSERT_TRUE(quiet->process_frame({at(0.1), sc.image, sc.nav(0.1, g)}, at(0.1), sc.nav(0.1, g)).ok());
  ASSERT_EQ(sc.hints.size(), 1u);
  EXPECT_FALSE(sc.hints[0].scale.has_value());
  EXPECT_FALSE(sc.hints[0].centre_px.has_value());
}

TEST(Pipeline, HoldModeFreezesTheGimbalAndFollowModeKeepsFlyingWhenAsked) {
  Scene sc;
  sc.params.lost_gimbal = LostGimbal::kHold;
  sc.params.hover_when_lost = false;
  sc.params.lost_behaviour.mode = control::LostMode::kHover;  // seed 000's hover, with its follow-on option
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 target(16.0, 0.0);
  const GimbalAngles g{0.0, deg_to_rad(-20.0)};
  const NavState s0 = sc.nav(0.0, g);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(target, s0)).box_px).ok());
  sc.script = {sc.box_at(Vec2(320, 180), TrackStatus::kLost)};
  auto out = p->process_frame({at(0.1), sc.image, sc.nav(0.1, g)}, at(0.1), sc.nav(0.1, g));
  ASSERT_TRUE(out.ok());
  EXPECT_DOUBLE_EQ(out->gimbal.yaw_rate_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(out->gimbal.pitch_rate_rad_s, 0.0);
  EXPECT_EQ(p->control(at(0.2), sc.nav(0.2, g)).follower.mode, TrackingMode::kFollowing);
}

TEST(Pipeline, ReacquisitionFarFromThePredictionRestartsTheEstimator) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const NavState s0 = sc.nav(0.0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(*sc.pixel_of(Vec2(5.0, 0.0), s0)).box_px).ok());
  sc.script = {sc.box_at(Vec2(320, 180), TrackStatus::kLost)};
  ASSERT_TRUE(p->process_frame({at(0.5), sc.image, sc.nav(0.5)}, at(0.5), sc.nav(0.5)).ok());
  // Re-detected 6 m to the side of where it was lost: a restart, not an update.
  const Vec2 elsewhere(5.0, 6.0);
  const NavState s1 = sc.nav(1.0, GimbalAngles{std::atan2(6.0, 5.0), deg_to_rad(-28.0)});
  sc.script = {sc.box_at(*sc.pixel_of(elsewhere, s1))};
  auto out = p->process_frame({at(1.0), sc.image, s1}, at(1.0), s1);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->measured);
  EXPECT_TRUE(out->reinitialized);
  EXPECT_EQ(out->phase, TrackPhase::kTracking);
  EXPECT_NEAR((p->estimator().estimate().p_world_m() - elsewhere).norm(), 0.0, 1e-6);
  // A close re-detection is an ordinary update.
  sc.script = {sc.box_at(Vec2(320, 180), TrackStatus::kLost)};
  ASSERT_TRUE(p->process_frame({at(1.5), sc.image, s1}, at(1.5), s1).ok());
  sc.script = {sc.box_at(*sc.pixel_of(elsewhere + Vec2(0.3, 0.0), s1))};
  auto near = p->process_frame({at(2.0), sc.image, s1}, at(2.0), s1);
  ASSERT_TRUE(near.ok());
  EXPECT_TRUE(near->measured);
  EXPECT_FALSE(near->reinitialized);
}

TEST(Pipeline, GimbalCentresTheTrackedTarget) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const NavState s0 = sc.nav(0.0);
  const Vec2 target(6.0, 1.5);  // right of the optical axis and farther than where it meets the ground
  const Vec2 uv = *sc.pixel_of(target, s0);
  ASSERT_GT(uv.x(), 320.0);
  ASSERT_LT(uv.y(), 180.0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(uv).box_px).ok());
  sc.script = {sc.box_at(uv)};
  auto out = p->process_frame({at(1 / 30.0), sc.image, sc.nav(1 / 30.0)}, at(1 / 30.0), sc.nav(1 / 30.0));
  ASSERT_TRUE(out.ok());
  EXPECT_GT(out->gimbal.yaw_rate_rad_s, 0.0);    // pan right
  EXPECT_GT(out->gimbal.pitch_rate_rad_s, 0.0);  // tilt up
  EXPECT_NEAR(out->image_error_px.x(), uv.x() - 319.5, 1e-9);
}

TEST(Pipeline, UncertainOutputsCanBeExcluded) {
  Scene sc;
  sc.params.use_uncertain = false;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const NavState s0 = sc.nav(0.0);
  const Vec2 uv = *sc.pixel_of(Vec2(5.0, 0.0), s0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(uv).box_px).ok());
  sc.script = {sc.box_at(uv, TrackStatus::kUncertain)};
  auto out = p->process_frame({at(0.1), sc.image, sc.nav(0.1)}, at(0.1), sc.nav(0.1));
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(out->measured);
  EXPECT_EQ(out->phase, TrackPhase::kTracking);
}

}  // namespace
}  // namespace skytrack::pipeline

namespace skytrack::pipeline {
namespace {

TEST(Pipeline, AStaticLockIsDroppedAndItsPlaceExcluded) {
  // The tracker reports, with full confidence, a point that never moves (a tree it re-detected) while the
  // vehicle hovers: after static_alone_s the monitor fires, the tracker is told, the estimate goes, and
  // the next hints carry the place as an exclusion zone, which the pipeline enforces itself.
  Scene sc;
  sc.params.lost_behaviour.mode = control::LostMode::kHover;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  const Vec2 tree(8.0, 0.0);
  const NavState s0 = sc.nav(0.0);
  const Vec2 uv = *sc.pixel_of(tree, s0);
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, s0}, sc.box_at(uv).box_px).ok());
  sc.script = {sc.box_at(uv)};
  double fired_at = -1.0;
  int k = 1;
  for (; k < 30 * 30; ++k) {
    const double t = k / 30.0;
    auto out = p->process_frame({at(t), sc.image, sc.nav(t)}, at(t), sc.nav(t));
    ASSERT_TRUE(out.ok());
    if (out->false_lock.fired) {
      fired_at = t;
      EXPECT_EQ(out->phase, TrackPhase::kLost);
      EXPECT_FALSE(out->measured);
      EXPECT_NEAR(out->false_lock.p_world_m.x(), tree.x(), 0.05);
      break;
    }
    EXPECT_EQ(out->phase, TrackPhase::kTracking) << "t " << t;
  }
  EXPECT_NEAR(fired_at, sc.params.false_lock.static_alone_s, 0.2);
  EXPECT_EQ(sc.tracker->declared_lost, 1);
  EXPECT_FALSE(p->estimator().initialized());
  // The same box again: inside the zone the hint carried, refused.
  const double t = (k + 1) / 30.0;
  auto again = p->process_frame({at(t), sc.image, sc.nav(t)}, at(t), sc.nav(t));
  ASSERT_TRUE(again.ok());
  ASSERT_TRUE(sc.hints.back().exclude_centre_px.has_value());
  EXPECT_NEAR(sc.hints.back().exclude_centre_px->x, uv.x(), 1.0);
  EXPECT_NEAR(sc.hints.back().exclude_centre_px->y, uv.y(), 1.0);
  EXPECT_GT(*sc.hints.back().exclude_radius_px, 5.0);
  EXPECT_TRUE(again->excluded);
  EXPECT_EQ(again->phase, TrackPhase::kLost);
  EXPECT_EQ(sc.tracker->declared_lost, 2);
  // A box well away from the zone is the target again.
  sc.script = {sc.box_at(*sc.pixel_of(Vec2(8.0, 4.0), sc.nav(t)))};
  const double t2 = t + 1.0 / 30.0;
  auto elsewhere = p->process_frame({at(t2), sc.image, sc.nav(t2)}, at(t2), sc.nav(t2));
  ASSERT_TRUE(elsewhere.ok());
  EXPECT_FALSE(elsewhere->excluded);
  EXPECT_EQ(elsewhere->phase, TrackPhase::kTracking);
}

TEST(Pipeline, AWalkingTargetNeverTripsTheMonitor) {
  Scene sc;
  auto p = sc.make();
  ASSERT_TRUE(p.ok());
  auto where = [](double t) {  // to and fro between 6 and 11 m north at 1 m/s, a 4 s pause after each 5 m
    const double cycle = std::fmod(t, 9.0);
    const double leg = std::min(cycle, 5.0);
    const bool out = static_cast<int>(std::floor(t / 9.0)) % 2 == 0;
    return Vec2(out ? 6.0 + leg : 11.0 - leg, 0.0);
  };
  ASSERT_TRUE(p->select_target({at(0.0), sc.image, sc.nav(0.0)}, sc.box_at(*sc.pixel_of(where(0.0), sc.nav(0.0))).box_px).ok());
  for (int k = 1; k < 60 * 30; ++k) {
    const double t = k / 30.0;
    sc.script = {sc.box_at(*sc.pixel_of(where(t), sc.nav(t)))};
    auto out = p->process_frame({at(t), sc.image, sc.nav(t)}, at(t), sc.nav(t));
    ASSERT_TRUE(out.ok());
    ASSERT_FALSE(out->false_lock.fired) << "t " << t;
  }
  EXPECT_EQ(sc.tracker->declared_lost, 0);
}

}  // namespace
}  // namespace skytrack::pipeline

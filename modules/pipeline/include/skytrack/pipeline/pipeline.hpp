#pragma once
// The one onboard pipeline of seed 000 (docs/ARCHITECTURE.md), the same for every vehicle behind it:
//
//   camera frame (image, capture time, vehicle state and gimbal angles at capture)
//     -> tracker: KCF with target-loss detection and re-detection (seed 000 III)
//     -> measurement: the tracked pixel located on the ground from the gimbal geometry and the height,
//        eq. 1-2 (estimation/geolocation.hpp), with its first-order covariance
//     -> IMM-EKF with the constant-velocity and current-statistical models, eq. 3-4 (estimation/imm_ekf.hpp)
//     -> gimbal PD on the forecast target direction, eq. 5-6 (control/gimbal_controller.hpp), every frame
//     -> switchable strategy, eq. 7, and the following law, eq. 8-11 (Lyapunov) or PID (control/target_follower.hpp),
//        at the control rate
//     -> velocity and yaw-rate set-points for the vehicle, rate set-points for the gimbal.
//
// While the target is lost the vehicle hovers and the tracker keeps re-detecting (seed 000 III-B: "the
// UAV hovers and starts to search the target when the target loss is detected"). The paper leaves the
// gimbal's behaviour while lost open; by default (lost_gimbal = predict, ours) the gimbal keeps pointing
// at the IMM-EKF's prediction for lost_predict_max_s, so that a target walking out of a passage appears
// in the image where the re-detection looks; lost_gimbal = hold freezes it. Before each frame the tracker
// gets a hint (hint_tracker, ours): while lost, the prediction projected into the frame, so that its
// re-detection searches there rather than around the last position, and the prediction's ellipse at
// redetect_gate_sigma projected as a gate (a window on an occluder's roof 100 px above the hidden
// target passes every image test); always, the size the range
// predicts (projected_height_px at the prediction over that at the selection), which keeps a tracker's
// scale from growing onto the ground around a small target.
//
// False locks (issue 18 item 5, ours; false_lock_monitor.hpp): each frame the tracker reports the target
// in, the located position, the IMM-EKF's speed, the box's colours against a template stored at the
// selection (vision::ColourModel, refreshed on frames that match it well) and the image error go to the
// FalseLockMonitor. When it fires, the tracker is told (Tracker::declare_lost), the IMM-EKF forgets the
// false target, and the place becomes an exclusion zone (false_lock_exclusion_radius_m on the ground, for
// false_lock_exclusion_s) that every later hint carries into the image (TrackHint::exclude_*) and that the
// pipeline enforces itself: a re-acquisition inside it is refused (declare_lost again).
//
// Lost-target behaviour (issue 18 item 6; control/lost_behaviour.hpp): `lost_behaviour.mode: hover` (the
// default) is seed 000's hover (with hover_when_lost and lost_gimbal as before); `search` hovers for hover_s, follows the
// prediction while it is recent, climbs, sweeps the camera over where the target can be, then holds and awaits the operator
// (FrameOutput/ControlOutput::lost_stage). The gimbal points at the search's look-at point while searching.
//
// Pure: plain structs in and out, no clock, no I/O, no threads. The caller (an adapter: the simulator's
// closed loop, an autopilot link) keeps time, feeds frames in capture order with the vehicle state at
// their capture time (NavFilter::state_at), sends the gimbal rates after each frame and the vehicle
// set-points after each control step.
//
// Frames: world NED (the NavFilter's frame), body FRD, gimbal and camera as in estimation/gimbal.hpp.
// With a stabilised gimbal (seed 000's Zenmuse X3) the gimbal angles are relative to the heading-level
// frame, otherwise to the body.

#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include "skytrack/control/gimbal_controller.hpp"
#include "skytrack/control/lost_behaviour.hpp"
#include "skytrack/control/target_follower.hpp"
#include "skytrack/core/camera.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/estimation/geolocation.hpp"
#include "skytrack/estimation/imm_ekf.hpp"
#include "skytrack/pipeline/false_lock_monitor.hpp"
#include "skytrack/pipeline/nav_filter.hpp"
#include "skytrack/vision/colour_model.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::pipeline {

enum class TrackPhase {
  kIdle,      // no target selected yet
  kTracking,  // the tracker reports the target (tracking or uncertain)
  kLost,      // the tracker lost it; re-detection runs, the vehicle hovers
};
const char* to_string(TrackPhase phase);  // "idle", "tracking", "lost"

enum class LostGimbal {
  kHold,     // zero gimbal rates while lost
  kPredict,  // point at the IMM-EKF's predicted target for lost_predict_max_s, then hold (ours)
};

struct PipelineParams {
  estimation::GeolocationParams geolocation;        // eq. 1-2
  estimation::GeolocationNoise measurement_noise;   // input noise behind each measurement's covariance (IMM R)
  estimation::ImmParams imm;                        // eq. 3-4
  control::GimbalPdParams gimbal;                   // eq. 5-6
  control::FollowerParams follower;                 // eq. 7-11 and the PID alternative
  bool gimbal_stabilized = true;      // gimbal angles relative to the heading-level frame; seed 000's Zenmuse X3
  double camera_x_m = 0.1;            // camera centre in the body frame, forward; m (seed 000 neglects it)
  double camera_y_m = 0.0;            // right; m
  double camera_z_m = 0.1;            // down; m
  double target_height_m = 0.9;       // height of the tracked point (box centre) above the ground; m (person 1.8 m tall)
  double altitude_setpoint_m = 5.0;   // height the vehicle holds; m (seed 000 VI-E flew at 5 m)
  bool use_uncertain = true;          // uncertain tracker outputs (low score) still feed the estimator and gimbal
  double uncertain_noise_factor = 2.0;  // their measurement std is multiplied by this
  double reinit_distance_m = 4.0;     // after a loss, a measurement this far from the prediction restarts the IMM; m
  LostGimbal lost_gimbal = LostGimbal::kPredict;  // gimbal while lost (see above)
  double lost_predict_max_s = 10.0;   // how long the gimbal follows the prediction while lost (imm.max_gap_s bounds it); s (ours)
  double lost_gimbal_gain_1_s = 3.0;  // pointing gain towards the prediction; (rad/s)/rad (ours)
  bool hover_when_lost = true;        // seed 000 III-B; false: keep following the prediction for lost_predict_max_s
  bool hint_tracker = true;           // give the tracker the predicted position (while lost) and size (always) in each frame (ours)
  double redetect_gate_sigma = 1.5;   // while lost, the position hint's radius: the prediction's ellipse at this many sigma, projected (0: none); ours; tuned on: loop seed 10 of seeds 1-20, issue 3 (8e621c5)
  double redetect_gate_min_m = 1.5;   // ... widened to at least this on the ground; m (ours); chosen on: loop seeds 1-20, issue 3 (8e621c5)
  FalseLockParams false_lock;         // the false-lock monitor (false_lock_monitor.hpp)
  double false_lock_exclusion_radius_m = 2.0;  // a rejected place is excluded within this on the ground; m (ours)
  double false_lock_exclusion_s = 30.0;        // ... for this long; s (ours)
  double appearance_rate = 0.02;               // the colour template learns frames matching it this well ...
  double appearance_update_min_similarity = 0.85;  // ... (similarity over the selection's) at this rate (ours)
  control::LostBehaviourParams lost_behaviour;  // what the vehicle does while lost (control/lost_behaviour.hpp)
  template <class V>
  void visit(V& v) {
    v.section("geolocation", geolocation);
    v.section("measurement_noise", measurement_noise);
    v.section("imm", imm);
    v.section("gimbal", gimbal);
    v.section("follower", follower);
    v.field("gimbal_stabilized", gimbal_stabilized);
    v.field("camera_x_m", camera_x_m, -10.0, 10.0);
    v.field("camera_y_m", camera_y_m, -10.0, 10.0);
    v.field("camera_z_m", camera_z_m, -10.0, 10.0);
    v.field("target_height_m", target_height_m, 0.0, 100.0);
    v.field("altitude_setpoint_m", altitude_setpoint_m, 0.1, 1e4);
    v.field("use_uncertain", use_uncertain);
    v.field("uncertain_noise_factor", uncertain_noise_factor, 1.0, 100.0);
    v.field("reinit_distance_m", reinit_distance_m, 0.0, 1e4);
    v.choice("lost_gimbal", lost_gimbal, {{"hold", LostGimbal::kHold}, {"predict", LostGimbal::kPredict}});
    v.field("lost_predict_max_s", lost_predict_max_s, 0.0, 1e4);
    v.field("lost_gimbal_gain_1_s", lost_gimbal_gain_1_s, 0.0, 100.0);
    v.field("hover_when_lost", hover_when_lost);
    v.field("hint_tracker", hint_tracker);
    v.field("redetect_gate_sigma", redetect_gate_sigma, 0.0, 100.0);
    v.field("redetect_gate_min_m", redetect_gate_min_m, 0.0, 1e4);
    v.section("false_lock", false_lock);
    v.field("false_lock_exclusion_radius_m", false_lock_exclusion_radius_m, 0.0, 1e4);
    v.field("false_lock_exclusion_s", false_lock_exclusion_s, 0.0, 1e6);
    v.field("appearance_rate", appearance_rate, 0.0, 1.0);
    v.field("appearance_update_min_similarity", appearance_update_min_similarity, 0.0, 10.0);
    v.section("lost_behaviour", lost_behaviour);
  }
};

// One camera frame and the vehicle at its capture time.
struct FrameInput {
  Timestamp t_capture;   // when the image was exposed (the time its pixels describe)
  cv::Mat image;         // 8-bit BGR or grey
  NavState nav;          // the vehicle and gimbal at t_capture (NavFilter::state_at(t_capture))
};

struct FrameOutput {
  Timestamp t_capture;
  TrackPhase phase = TrackPhase::kIdle;
  vision::TrackOutput track;              // the tracker's box, score and status
  bool measured = false;                  // a located target went into the IMM-EKF
  bool reinitialized = false;             // the IMM-EKF (re)started from this measurement
  std::optional<estimation::RelativeTarget> relative;  // eq. 1-2 for the box centre, when measured
  Vec2 measured_p_world_m{0, 0};          // the located target in the world, when measured
  Vec2 image_error_px{0, 0};              // box centre minus principal point, when the target is seen
  control::GimbalCommand gimbal;          // gimbal rates to apply from now on
  FalseLockVerdict false_lock;            // the false-lock monitor on this frame (fired: the tracker was told)
  bool excluded = false;                  // the tracker re-acquired inside an exclusion zone: refused, lost
  std::optional<double> appearance;       // the box's colour similarity to the template (over the selection's)
  control::LostStage lost_stage = control::LostStage::kNone;  // of the last control step (kNone: not lost)
};

struct ControlOutput {
  Timestamp t;
  TrackPhase phase = TrackPhase::kIdle;
  bool estimate_valid = false;            // the IMM-EKF has a recent estimate
  estimation::TargetEstimate estimate;    // predicted to t (when valid)
  control::FollowerOutput follower;       // mode, saturated command, band, relative state, errors
  double altitude_setpoint_m = 5.0;       // height to hold
  control::LostStage lost_stage = control::LostStage::kNone;  // the lost-target behaviour's stage (kAwaitOperator:
                                          // the search is over, the operator is asked to select the target again)
  std::optional<Vec2> look_at_world_m;    // searching: where the camera looks
};

class Pipeline {
 public:
  // Errors: no tracker, invalid camera or parameters (gimbal limits, IMM probabilities, ...).
  static Result<Pipeline> create(const PipelineParams& params, const PinholeCamera& camera,
                                 std::unique_ptr<vision::Tracker> tracker);

  // Starts tracking the target in box_px of this frame (the operator's selection) and locates it.
  Status select_target(const FrameInput& frame, const cv::Rect2d& box_px);
  // One frame, processed at t_now (t_now >= t_capture: the frame's latency) when the vehicle is at nav_now.
  // Errors: before select_target(), frames out of order, tracker errors.
  Result<FrameOutput> process_frame(const FrameInput& frame, Timestamp t_now, const NavState& nav_now);
  // One control step at t: strategy and following law on the estimate predicted to t.
  ControlOutput control(Timestamp t, const NavState& nav_now);

  [[nodiscard]] TrackPhase phase() const { return phase_; }
  [[nodiscard]] const PipelineParams& params() const { return params_; }
  [[nodiscard]] const PinholeCamera& camera() const { return camera_; }
  [[nodiscard]] const estimation::ImmEkf& estimator() const { return imm_; }
  [[nodiscard]] const vision::Tracker& tracker() const { return *tracker_; }
  // The seconds since the tracker lost the target (0 while tracking).
  [[nodiscard]] double lost_for_s(Timestamp t) const;

 private:
  Pipeline(const PipelineParams& params, const PinholeCamera& camera, std::unique_ptr<vision::Tracker> tracker,
           control::GimbalPdController gimbal, estimation::ImmEkf imm);
  // Eq. 1-2 and the IMM-EKF update for a box centre seen in `frame`.
  Status measure(const FrameInput& frame, const Vec2& uv_px, double noise_factor, FrameOutput& out);
  [[nodiscard]] estimation::GeolocationInput geolocation_input(const NavState& nav, const Vec2& uv_px) const;
  // Gimbal rates that point at the predicted target (lost_gimbal = predict).
  [[nodiscard]] control::GimbalCommand point_at_prediction(Timestamp t_now, const NavState& nav_now) const;
  // Gimbal rates that point at a world point, height_m above the ground.
  [[nodiscard]] control::GimbalCommand point_at(const Vec2& p_world_m, double height_m, const NavState& nav_now) const;
  // The frame is lost (the tracker's word, or a refused or rejected lock): phase, gimbal.
  void on_lost_frame(const FrameInput& frame, Timestamp t_now, const NavState& nav_now, FrameOutput& out);
  // The false-lock monitor on a frame the target was reported in; acts when it fires.
  void check_false_lock(const FrameInput& frame, const vision::TrackOutput& track, FrameOutput& out);
  [[nodiscard]] std::optional<double> appearance_similarity(const FrameInput& frame, const cv::Rect2d& box_px) const;
  // The world point p_world_m, height_m above the ground, in the image of a camera at nav; none behind it.
  [[nodiscard]] std::optional<Vec2> project_to_image(const Vec2& p_world_m, double height_m, const NavState& nav) const;
  // The tracker's hint for this frame (see the header comment): from the estimate (when from_estimate and
  // it is recent) and the exclusion zone of a rejected false lock (while it lasts); none without either.
  [[nodiscard]] std::optional<vision::TrackHint> tracker_hint(const FrameInput& frame, bool from_estimate) const;
  [[nodiscard]] std::optional<vision::TrackHint> estimate_hint(const FrameInput& frame) const;
  // Image length of a vertical target (ground to 2 x target_height_m) standing at p_world_m, px.
  [[nodiscard]] std::optional<double> projected_height_px(const Vec2& p_world_m, const NavState& nav) const;
  [[nodiscard]] bool estimate_recent(Timestamp t) const;

  PipelineParams params_;
  PinholeCamera camera_;
  std::unique_ptr<vision::Tracker> tracker_;
  control::GimbalPdController gimbal_;
  estimation::ImmEkf imm_;
  control::TargetFollower follower_;
  TrackPhase phase_ = TrackPhase::kIdle;
  bool lost_since_last_measurement_ = false;
  bool have_frame_ = false;
  std::optional<double> selection_height_px_;  // projected_height_px of the target at the selection
  Timestamp last_frame_t_;
  Timestamp last_measurement_t_;
  Timestamp lost_since_;
  // False locks.
  FalseLockMonitor false_lock_;
  vision::ColourModel appearance_;             // the target's colours, from the selection
  double appearance_reference_ = 0.0;          // the template's score on the selection box
  struct Exclusion {
    Vec2 p_world_m{0, 0};
    Timestamp until;
  };
  std::optional<Exclusion> exclusion_;
  // Lost-target behaviour: the estimate at the loss, and how old the position was then.
  std::optional<Vec2> p_at_loss_m_;
  Vec2 v_at_loss_m_s_{0, 0};
  double loss_reference_age_s_ = 0.0;
  control::LostStage lost_stage_ = control::LostStage::kNone;
  std::optional<Vec2> look_at_m_;
};

}  // namespace skytrack::pipeline

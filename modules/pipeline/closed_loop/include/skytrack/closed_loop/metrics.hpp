#pragma once
// What a closed-loop run is judged by (issue 3, "Commands and outputs"), computed from the per-capture and
// per-control-step records of a run against the simulator's ground truth. Pure: records in, numbers out.
//
// Definitions (every fraction counts only what happens after the operator selected the target):
//   target_in_view_fraction    captures (dropped ones too) whose target centre projects inside the image
//   frames_tracked_fraction    seed 000 Table I accuracy N_td / N_t: of the delivered frames that contain the
//                              target (visible fraction >= present_visible_fraction), those where the tracker
//                              reports it (tracking or uncertain) with its box centre inside the target's box
//   following_distance_rmse_m  RMS of the true distance's excursion from seed 000's band [d_min, d_max] (eq. 7
//                              with the true height): eps_d of eq. 8-9 on the truth, 0 inside the band
//   target_position_rmse_m     RMS of |estimated - true| horizontal target position over the control steps with
//   target_velocity_rmse_m_s   a valid estimate (the pipeline's world frame is the navigation frame, so the
//                              vehicle's own navigation error is included)
//   occlusions                 runs of captures with the target's visible fraction under
//                              occlusion_visible_fraction lasting at least occlusion_min_s (behind an occluder or
//                              out of view); each ends at the first capture with visible fraction at least
//                              reappear_visible_fraction
//   reacquired_occlusions      occlusions after whose end the tracker is correct again within reacquire_timeout_s
//   reacquisition_time_s       for each re-acquired occlusion, end of occlusion to the first correct frame
//   false_lock_events          frames the pipeline's false-lock monitor fired on (false_lock_false_alarms: with
//                              the box centre on the true target, i.e. the monitor was wrong)
//   command_total_variation    sum over control steps of |v_k - v_(k-1)| of the horizontal velocity command, m/s
//                              (seed 000 Fig. 9(b): the smoother law has the smaller total variation); the
//                              follower's command, before the runner's set-point shaper
//   Of the set-points sent to the vehicle (after the shaper) in world NED (one sent in the heading frame turned
//   with the vehicle's true yaw at its step), u_k, at times t_k, over the control steps after the selection
//   (issue 13):
//   command_total_variation_m_s2  sum of |u_k - u_(k-1)| divided by the time they span: per second of flight
//   command_peak_accel_m_s2    max |a_k|, a_k = (u_k - u_(k-1)) / (t_k - t_(k-1))
//   command_peak_jerk_m_s3     max |a_k - a_(k-1)| / (t_k - t_(k-1)): the second difference of the set-points
//                              (a step of 2.5 m/s at 10 Hz reads 250 m/s^3)

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "skytrack/control/tracking_strategy.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/pipeline/pipeline.hpp"

namespace skytrack::closed_loop {

struct EvaluationParams {
  double present_visible_fraction = 0.3;   // a frame "contains the target" (Table I's N_t) from this visible share
  double occlusion_visible_fraction = 0.05;  // below this visible share the target is hidden
  double occlusion_min_s = 1.0;            // a hidden spell this long is an occlusion; s (seed 000: >= 3 s in Table I)
  double reappear_visible_fraction = 0.5;  // an occlusion ends at the first capture this visible
  double reacquire_timeout_s = 10.0;       // re-acquisition later than this after the end does not count; s
  double correct_box_margin_px = 2.0;      // the tracker box centre may lie this far outside the target box; px
  template <class V>
  void visit(V& v) {
    v.field("present_visible_fraction", present_visible_fraction, 0.0, 1.0);
    v.field("occlusion_visible_fraction", occlusion_visible_fraction, 0.0, 1.0);
    v.field("occlusion_min_s", occlusion_min_s, 0.0, 1e4);
    v.field("reappear_visible_fraction", reappear_visible_fraction, 0.0, 1.0);
    v.field("reacquire_timeout_s", reacquire_timeout_s, 0.0, 1e4);
    v.field("correct_box_margin_px", correct_box_margin_px, 0.0, 1e4);
  }
};

// One camera capture (every capture, dropped or delivered).
struct FrameRecord {
  int64_t index = 0;
  double t_capture_s = 0.0;
  double t_delivered_s = 0.0;                // when the pipeline got it (0 when dropped)
  bool dropped = false;
  bool after_selection = false;              // captured once the target had been selected
  bool processed = false;                    // delivered and run through the pipeline
  // Truth at capture.
  bool target_center_in_image = false;
  double visible_fraction = 0.0;
  cv::Rect2d truth_box_px;                   // projected target, clipped to the image
  Vec2 truth_center_px{0, 0};                // projected target centre (valid when in front of the camera)
  // Pipeline output (processed frames).
  pipeline::TrackPhase phase = pipeline::TrackPhase::kIdle;
  vision::TrackStatus status = vision::TrackStatus::kLost;
  double confidence = 0.0;
  cv::Rect2d box_px;
  bool measured = false;
  bool correct = false;                      // reports the target with its box centre on it
  // The false-lock monitor (pipeline/false_lock_monitor.hpp): fired on this frame (the reason), or a
  // re-acquisition inside an exclusion zone was refused.
  pipeline::FalseLockReason false_lock = pipeline::FalseLockReason::kNone;
  bool false_lock_refused = false;
  bool false_lock_on_target = false;         // fired while the box centre was on the true target (a false alarm)
};

// One control step.
struct ControlRecord {
  double t_s = 0.0;
  bool active = false;                       // the pipeline was running (target selected)
  // Truth.
  Vec2 p_world_uav_m{0, 0};
  double uav_yaw_rad = 0.0;
  double uav_altitude_m = 0.0;
  Vec2 v_world_uav_m_s{0, 0};
  Vec2 p_world_target_m{0, 0};
  Vec2 v_world_target_m_s{0, 0};
  double gimbal_pitch_rad = 0.0;
  double gimbal_yaw_rad = 0.0;
  double true_distance_m = 0.0;              // horizontal vehicle-target distance
  control::DistanceBand true_band;           // eq. 7 with the true height
  // Pipeline.
  Vec2 p_world_uav_nav_m{0, 0};              // where the vehicle thinks it is
  pipeline::TrackPhase phase = pipeline::TrackPhase::kIdle;
  control::TrackingMode mode = control::TrackingMode::kHold;
  bool estimate_valid = false;
  Vec2 p_world_target_est_m{0, 0};
  Vec2 v_world_target_est_m_s{0, 0};
  double estimated_distance_m = 0.0;         // d the follower used
  control::VelocityCommand command;          // the follower's (the pipeline's output)
  Vec2 v_world_sent_m_s{0, 0};               // the velocity set-point sent (after the shaper), world NED (a
                                             // heading-frame one turned with the vehicle's true yaw)
  double sent_yaw_rate_rad_s = 0.0;
  control::LostStage lost_stage = control::LostStage::kNone;  // the lost-target behaviour's stage
  double altitude_setpoint_m = 0.0;
};

struct TableIRow {       // seed 000 Table I
  int64_t n_s = 0;       // frames processed (N_s)
  int64_t n_t = 0;       // ... containing the target (N_t)
  int64_t n_td = 0;      // ... where it was correctly tracked or re-detected (N_td)
  double accuracy = 0.0; // N_td / N_t
  int64_t false_tracked = 0;  // frames reported as tracked with the box off the target
};

struct RunMetrics {
  double duration_s = 0.0;
  double target_in_view_fraction = 0.0;
  double frames_tracked_fraction = 0.0;
  double following_distance_rmse_m = 0.0;
  double target_position_rmse_m = 0.0;
  double target_velocity_rmse_m_s = 0.0;
  int occlusions = 0;
  int reacquired_occlusions = 0;
  std::vector<double> reacquisition_time_s;
  double command_total_variation = 0.0;        // m/s
  double yaw_rate_total_variation_rad_s = 0.0; // the same for the yaw-rate command, rad/s
  double command_total_variation_m_s2 = 0.0;   // of the sent set-points, per second (see the top)
  double command_peak_accel_m_s2 = 0.0;
  double command_peak_jerk_m_s3 = 0.0;
  double realtime_factor = 0.0;                // simulated / wall-clock time (filled by the runner)
  double realtime_factor_cpu = 0.0;            // simulated / process CPU time (all threads)
  // Also reported.
  double relative_position_rmse_m = 0.0;       // the same for the target relative to the vehicle (estimate minus the
                                               // vehicle's navigated position vs the truth): without navigation error
  double distance_estimate_rmse_m = 0.0;       // |d used by the follower - true d|
  double mean_distance_m = 0.0, min_distance_m = 0.0, max_distance_m = 0.0;
  double lost_fraction = 0.0;                  // processed frames in the lost phase
  double observing_fraction = 0.0, following_fraction = 0.0, hold_fraction = 0.0;  // control steps per mode
  int64_t frames_captured = 0, frames_dropped = 0;
  int false_lock_events = 0;                   // frames the false-lock monitor fired on
  int false_lock_false_alarms = 0;             // ... with the box on the true target
  int64_t false_lock_refused_frames = 0;       // re-acquisitions refused inside an exclusion zone
  double await_operator_fraction = 0.0;        // control steps in the lost behaviour's await-operator stage
  TableIRow table_i;
};

// Whether a processed frame's output is on the target (box centre inside the truth box, with the margin).
bool output_on_target(const FrameRecord& f, const EvaluationParams& p);

RunMetrics compute_metrics(const std::vector<FrameRecord>& frames, const std::vector<ControlRecord>& control,
                           const EvaluationParams& params);

// Mean, minimum and maximum of one metric over runs.
struct Spread {
  double mean = 0.0, min = 0.0, max = 0.0;
};
Spread spread(const std::vector<double>& values);

}  // namespace skytrack::closed_loop

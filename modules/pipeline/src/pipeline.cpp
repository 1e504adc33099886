#include "skytrack/pipeline/pipeline.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <string>

namespace skytrack::pipeline {

const char* to_string(TrackPhase phase) {
  switch (phase) {
    case TrackPhase::kIdle:
      return "idle";
    case TrackPhase::kTracking:
      return "tracking";
    case TrackPhase::kLost:
      return "lost";
  }
  return "?";
}

namespace {

Vec2 box_centre(const cv::Rect2d& b) { return {b.x + 0.5 * b.width, b.y + 0.5 * b.height}; }

Mat3 Rz(double yaw_rad) { return Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix(); }

}  // namespace

Pipeline::Pipeline(const PipelineParams& params, const PinholeCamera& camera, std::unique_ptr<vision::Tracker> tracker,
                   control::GimbalPdController gimbal, estimation::ImmEkf imm)
    : params_(params),
      camera_(camera),
      tracker_(std::move(tracker)),
      gimbal_(std::move(gimbal)),
      imm_(std::move(imm)),
      follower_(params.follower),
      false_lock_(params.false_lock) {}

Result<Pipeline> Pipeline::create(const PipelineParams& params, const PinholeCamera& camera,
                                  std::unique_ptr<vision::Tracker> tracker) {
  if (!tracker) return make_error(ErrorCode::kInvalidArgument, "Pipeline: no tracker given");
  auto cam = PinholeCamera::create(camera.intrinsics());
  if (!cam) return cam.error();
  auto gimbal = control::GimbalPdController::create(params.gimbal, camera);
  if (!gimbal) return gimbal.error();
  auto imm = estimation::ImmEkf::create(params.imm);
  if (!imm) return imm.error();
  if (params.follower.strategy.theta1_deg >= params.follower.strategy.theta2_deg)
    return make_error(ErrorCode::kInvalidArgument, "Pipeline: follower.strategy.theta1_deg must be below theta2_deg");
  if (params.target_height_m >= params.altitude_setpoint_m)
    return make_error(ErrorCode::kInvalidArgument,
                      "Pipeline: target_height_m must be below altitude_setpoint_m (the camera looks down at the target)");
  return Pipeline(params, camera, std::move(tracker), std::move(*gimbal), std::move(*imm));
}

double Pipeline::lost_for_s(Timestamp t) const {
  return phase_ == TrackPhase::kLost ? std::max(0.0, to_seconds(t - lost_since_)) : 0.0;
}

estimation::GeolocationInput Pipeline::geolocation_input(const NavState& nav, const Vec2& uv_px) const {
  estimation::GeolocationInput in;
  in.uv_px = uv_px;
  in.gimbal = nav.gimbal;
  // A stabilised gimbal's base is the heading-level frame: the camera ignores the body's roll and pitch.
  in.R_world_base = params_.gimbal_stabilized ? Rz(nav.yaw_rad()) : nav.R_world_body();
  // Eq. 2 intersects with the plane of the tracked point, target_height_m above the ground.
  in.altitude_m = nav.altitude_m - params_.target_height_m;
  in.p_body_cam_m = Vec3(params_.camera_x_m, params_.camera_y_m, params_.camera_z_m);
  return in;
}

bool Pipeline::estimate_recent(Timestamp t) const {
  return imm_.initialized() && to_seconds(t - last_measurement_t_) <= params_.imm.max_gap_s;
}

Status Pipeline::measure(const FrameInput& frame, const Vec2& uv_px, double noise_factor, FrameOutput& out) {
  const estimation::GeolocationInput in = geolocation_input(frame.nav, uv_px);
  auto rel = estimation::locate_target(camera_, in, params_.geolocation);
  if (!rel) return ok_status();  // line of sight above the horizon band: no measurement this frame
  auto cov = estimation::horizontal_covariance(camera_, in, params_.measurement_noise, params_.geolocation);
  if (!cov) return ok_status();
  const Mat2 R = *cov * (noise_factor * noise_factor);
  const Vec3 p_vehicle(frame.nav.p_world_m.x(), frame.nav.p_world_m.y(), 0.0);
  estimation::PositionMeasurement z =
      estimation::make_position_measurement(frame.t_capture, p_vehicle, *rel, R, frame.nav.position_covariance_m2);
  // Keep the covariance positive definite when every noise source is configured to zero.
  z.covariance_m2 += Mat2::Identity() * 1e-6;

  bool restart = !imm_.initialized() || !estimate_recent(frame.t_capture);
  if (!restart && lost_since_last_measurement_) {
    auto pred = imm_.predicted(frame.t_capture);
    restart = !pred || (pred->p_world_m() - z.p_world_m).norm() > params_.reinit_distance_m;
  }
  if (restart) {
    if (auto st = imm_.initialize(z); !st) return st;
    out.reinitialized = true;
  } else if (auto st = imm_.update(z); !st) {
    return st;
  }
  out.measured = true;
  out.relative = *rel;
  out.measured_p_world_m = z.p_world_m;
  last_measurement_t_ = frame.t_capture;
  lost_since_last_measurement_ = false;
  return ok_status();
}

Status Pipeline::select_target(const FrameInput& frame, const cv::Rect2d& box_px) {
  if (auto st = tracker_->init(frame.image, frame.t_capture, box_px); !st) return st;
  phase_ = TrackPhase::kTracking;
  have_frame_ = true;
  last_frame_t_ = frame.t_capture;
  gimbal_.reset();
  imm_.reset();
  follower_.reset();
  FrameOutput scratch;
  if (auto st = measure(frame, box_centre(box_px), 1.0, scratch); !st) return st;
  selection_height_px_.reset();
  if (scratch.measured) selection_height_px_ = projected_height_px(scratch.measured_p_world_m, frame.nav);
  // The false-lock monitor's template: the target's colours as the operator selected it.
  false_lock_.reset();
  exclusion_.reset();
  appearance_.reset();
  appearance_.learn(frame.image, box_px, 1.0);
  appearance_reference_ = appearance_.score(frame.image, box_px);
  p_at_loss_m_.reset();
  lost_stage_ = control::LostStage::kNone;
  look_at_m_.reset();
  return ok_status();
}

std::optional<Vec2> Pipeline::project_to_image(const Vec2& p_world_m, double height_m, const NavState& nav) const {
  // The inverse of measure()'s geometry, camera offset included (geolocation_input).
  estimation::GeolocationInput in = geolocation_input(nav, Vec2(0, 0));
  in.altitude_m = nav.altitude_m - height_m;
  const Vec2 rel = p_world_m - nav.p_world_m;
  return estimation::project_relative_point(camera_, in, Vec3(rel.x(), rel.y(), in.altitude_m));
}

std::optional<double> Pipeline::projected_height_px(const Vec2& p_world_m, const NavState& nav) const {
  auto bottom = project_to_image(p_world_m, 0.0, nav);
  auto top = project_to_image(p_world_m, 2.0 * params_.target_height_m, nav);
  if (!bottom || !top) return std::nullopt;
  const double h = (*bottom - *top).norm();
  return h > 1e-6 ? std::optional<double>(h) : std::nullopt;
}

control::GimbalCommand Pipeline::point_at_prediction(Timestamp t_now, const NavState& nav_now) const {
  if (!imm_.initialized()) return {};
  auto pred = imm_.predicted(t_now);
  if (!pred) return {};
  return point_at(pred->p_world_m(), params_.target_height_m, nav_now);
}

control::GimbalCommand Pipeline::point_at(const Vec2& p_world_m, double height_m, const NavState& nav_now) const {
  control::GimbalCommand cmd;
  const Vec2 rel = p_world_m - nav_now.p_world_m;
  const Vec3 rel_world(rel.x(), rel.y(), nav_now.altitude_m - height_m);
  const Mat3 R_world_base = params_.gimbal_stabilized ? Rz(nav_now.yaw_rad()) : nav_now.R_world_body();
  const Vec3 dir_base = R_world_base.transpose() * rel_world;
  const estimation::GimbalAngles want = estimation::pointing_angles(dir_base, nav_now.gimbal.yaw_rad);
  const control::GimbalPdParams& g = params_.gimbal;
  const double pitch_want = std::clamp(want.pitch_rad, deg_to_rad(g.min_pitch_deg), deg_to_rad(g.max_pitch_deg));
  cmd.error_rad.yaw_rad = wrap_angle(want.yaw_rad - nav_now.gimbal.yaw_rad);
  cmd.error_rad.pitch_rad = pitch_want - nav_now.gimbal.pitch_rad;
  cmd.yaw_rate_rad_s =
      std::clamp(params_.lost_gimbal_gain_1_s * cmd.error_rad.yaw_rad, -g.max_yaw_rate_rad_s(), g.max_yaw_rate_rad_s());
  cmd.pitch_rate_rad_s = std::clamp(params_.lost_gimbal_gain_1_s * cmd.error_rad.pitch_rad, -g.max_pitch_rate_rad_s(),
                                    g.max_pitch_rate_rad_s());
  if (auto uv = project_to_image(p_world_m, height_m, nav_now)) cmd.forecast_uv_px = *uv;
  return cmd;
}

// What the IMM-EKF's prediction and the camera geometry expect in this frame (ours; seed 000's tracker
// works from the image alone): while lost, where the target is (its re-detection then searches where a
// target that walked on behind an occluder comes out, not around the last position) and within which
// radius; always, how big it is (the projected height at the predicted range, over that at the
// selection), so that the tracker's scale stays true to the range.
std::optional<vision::TrackHint> Pipeline::tracker_hint(const FrameInput& frame, bool from_estimate) const {
  std::optional<vision::TrackHint> hint = from_estimate ? estimate_hint(frame) : std::nullopt;
  // A place rejected as a false lock, while its exclusion lasts: its ground disc, projected.
  if (exclusion_ && frame.t_capture <= exclusion_->until) {
    if (auto uv = project_to_image(exclusion_->p_world_m, params_.target_height_m, frame.nav)) {
      double radius = 0.0;
      for (const Vec2& d : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)})
        if (auto e = project_to_image(exclusion_->p_world_m + params_.false_lock_exclusion_radius_m * d,
                                      params_.target_height_m, frame.nav))
          radius = std::max(radius, (*e - *uv).norm());
      if (!hint) hint = vision::TrackHint{};
      hint->exclude_centre_px = cv::Point2d(uv->x(), uv->y());
      hint->exclude_radius_px = radius;
    }
  }
  return hint;
}

std::optional<vision::TrackHint> Pipeline::estimate_hint(const FrameInput& frame) const {
  if (!estimate_recent(frame.t_capture)) return std::nullopt;
  auto pred = imm_.predicted(frame.t_capture);
  if (!pred) return std::nullopt;
  vision::TrackHint hint;
  if (phase_ == TrackPhase::kLost) {
    if (auto uv = project_to_image(pred->p_world_m(), params_.target_height_m, frame.nav)) {
      hint.centre_px = cv::Point2d(uv->x(), uv->y());
      // The gate: the prediction's position ellipse at redetect_gate_sigma (at least
      // redetect_gate_min_m), its axis ends projected into the frame; the farthest is the radius.
      if (params_.redetect_gate_sigma > 0.0) {
        const int i = estimation::state_index(0, 0);
        const Eigen::SelfAdjointEigenSolver<Mat2> eig(pred->P.block<2, 2>(i, i));
        double radius = 0.0;
        bool all_projected = true;
        for (int axis = 0; axis < 2; ++axis) {
          const double half_m = std::max(params_.redetect_gate_min_m,
                                          params_.redetect_gate_sigma * std::sqrt(std::max(0.0, eig.eigenvalues()(axis))));
          for (const double sign : {-1.0, 1.0}) {
            const Vec2 end = pred->p_world_m() + sign * half_m * eig.eigenvectors().col(axis);
            if (auto e = project_to_image(end, params_.target_height_m, frame.nav)) radius = std::max(radius, (*e - *uv).norm());
            else all_projected = false;
          }
        }
        if (all_projected) hint.radius_px = radius;
      }
    }
  }
  if (selection_height_px_) {
    if (auto h = projected_height_px(pred->p_world_m(), frame.nav)) hint.scale = *h / *selection_height_px_;
  }
  return hint;
}

Result<FrameOutput> Pipeline::process_frame(const FrameInput& frame, Timestamp t_now, const NavState& nav_now) {
  if (phase_ == TrackPhase::kIdle)
    return make_error(ErrorCode::kFailedPrecondition, "Pipeline::process_frame: no target selected yet");
  if (have_frame_ && frame.t_capture <= last_frame_t_)
    return make_error(ErrorCode::kInvalidArgument,
                      "Pipeline::process_frame: frame captured at " + std::to_string(frame.t_capture.seconds()) +
                          " s is not after the previous one (" + std::to_string(last_frame_t_.seconds()) + " s)");
  if (t_now < frame.t_capture)
    return make_error(ErrorCode::kInvalidArgument, "Pipeline::process_frame: t_now (" + std::to_string(t_now.seconds()) +
                                                       " s) is before the frame's capture time (" +
                                                       std::to_string(frame.t_capture.seconds()) + " s)");
  have_frame_ = true;
  last_frame_t_ = frame.t_capture;

  const std::optional<vision::TrackHint> prior = tracker_hint(frame, params_.hint_tracker);
  auto track = tracker_->update(frame.image, frame.t_capture, prior);
  if (!track) return track.error();
  FrameOutput out;
  out.t_capture = frame.t_capture;
  out.track = *track;
  out.lost_stage = lost_stage_;

  bool seen = track->status == vision::TrackStatus::kTracking ||
              (params_.use_uncertain && track->status == vision::TrackStatus::kUncertain);
  if (seen && prior && prior->excludes(cv::Point2d(box_centre(track->box_px).x(), box_centre(track->box_px).y()))) {
    // A re-acquisition on the place rejected as a false lock (a tracker that ignores the hint's zone):
    // refused; the tracker searches on.
    out.excluded = true;
    seen = false;
    tracker_->declare_lost(frame.t_capture);
  }
  if (seen) {
    phase_ = TrackPhase::kTracking;
    const Vec2 uv = box_centre(track->box_px);
    const auto& k = camera_.intrinsics();
    out.image_error_px = uv - Vec2(k.cx_px, k.cy_px);
    const double noise = track->status == vision::TrackStatus::kTracking ? 1.0 : params_.uncertain_noise_factor;
    if (auto st = measure(frame, uv, noise, out); !st) return st.error();
    out.gimbal = gimbal_.update(control::GimbalMeasurement{frame.t_capture, uv, frame.nav.gimbal}, t_now, nav_now.gimbal);
    check_false_lock(frame, *track, out);
  } else if (track->status == vision::TrackStatus::kLost || out.excluded) {
    on_lost_frame(frame, t_now, nav_now, out);
  } else {
    // Uncertain with use_uncertain off: no measurement, and not a loss either; the gimbal stops.
    out.gimbal = control::GimbalCommand{};
  }
  out.phase = phase_;
  return out;
}

void Pipeline::on_lost_frame(const FrameInput& frame, Timestamp t_now, const NavState& nav_now, FrameOutput& out) {
  if (phase_ != TrackPhase::kLost) {
    phase_ = TrackPhase::kLost;
    lost_since_ = frame.t_capture;
    lost_since_last_measurement_ = true;
    // Where the search starts (lost_behaviour): the estimate at the loss.
    p_at_loss_m_.reset();
    if (estimate_recent(frame.t_capture)) {
      if (auto pred = imm_.predicted(frame.t_capture)) {
        p_at_loss_m_ = pred->p_world_m();
        v_at_loss_m_s_ = pred->v_world_m_s();
        loss_reference_age_s_ = std::max(0.0, to_seconds(frame.t_capture - last_measurement_t_));
      }
    }
  }
  out.gimbal = gimbal_.hold();
  if (look_at_m_) {
    out.gimbal = point_at(*look_at_m_, params_.target_height_m, nav_now);
  } else if (params_.lost_gimbal == LostGimbal::kPredict && lost_for_s(t_now) <= params_.lost_predict_max_s &&
             estimate_recent(t_now)) {
    out.gimbal = point_at_prediction(t_now, nav_now);
  }
}

std::optional<double> Pipeline::appearance_similarity(const FrameInput& frame, const cv::Rect2d& box_px) const {
  if (appearance_.empty() || !(appearance_reference_ > 0.0)) return std::nullopt;
  return appearance_.score(frame.image, box_px) / appearance_reference_;
}

void Pipeline::check_false_lock(const FrameInput& frame, const vision::TrackOutput& track, FrameOutput& out) {
  if (!params_.false_lock.enabled) return;
  out.appearance = appearance_similarity(frame, track.box_px);
  FalseLockInput in;
  in.t = frame.t_capture;
  if (out.measured) in.p_world_m = out.measured_p_world_m;
  if (imm_.initialized()) {
    if (auto e = imm_.predicted(frame.t_capture)) in.v_world_est_m_s = e->v_world_m_s();
  }
  in.p_world_vehicle_m = frame.nav.p_world_m;
  in.similarity = out.appearance;
  in.image_error_px = out.image_error_px.norm();
  out.false_lock = false_lock_.update(in);
  if (!out.false_lock.fired) {
    // The template follows the target's slow changes of look, from frames that match it well.
    if (out.appearance && *out.appearance >= params_.appearance_update_min_similarity &&
        track.status == vision::TrackStatus::kTracking && params_.appearance_rate > 0.0)
      appearance_.learn(frame.image, track.box_px, params_.appearance_rate);
    return;
  }
  // A false lock: the place is excluded, the tracker re-detects, the estimate of the false target goes,
  // and the loss counts from now with the false spell's position as the last known one.
  exclusion_ = Exclusion{out.false_lock.p_world_m, frame.t_capture + from_seconds(params_.false_lock_exclusion_s)};
  tracker_->declare_lost(frame.t_capture);
  imm_.reset();
  out.measured = false;
  phase_ = TrackPhase::kLost;
  lost_since_ = frame.t_capture;
  lost_since_last_measurement_ = true;
  p_at_loss_m_ = out.false_lock.p_world_m;
  v_at_loss_m_s_ = Vec2(0, 0);
  loss_reference_age_s_ = out.false_lock.static_s;
  out.gimbal = gimbal_.hold();
}

ControlOutput Pipeline::control(Timestamp t, const NavState& nav_now) {
  ControlOutput out;
  out.t = t;
  out.phase = phase_;
  out.altitude_setpoint_m = params_.altitude_setpoint_m;
  if (estimate_recent(t)) {
    auto pred = imm_.predicted(t);
    if (pred) {
      out.estimate_valid = true;
      out.estimate = *pred;
    }
  }
  control::FollowerInput in;
  in.t = t;
  bool following_allowed =
      phase_ == TrackPhase::kTracking ||
      (phase_ == TrackPhase::kLost && !params_.hover_when_lost && lost_for_s(t) <= params_.lost_predict_max_s);
  // The lost-target behaviour (lost_behaviour.hpp); hover is seed 000's, as above.
  std::optional<control::LostOutput> lost;
  if (phase_ == TrackPhase::kLost && params_.lost_behaviour.mode == control::LostMode::kSearch) {
    control::LostInput li;
    li.lost_for_s = lost_for_s(t);
    li.estimate_valid = out.estimate_valid;
    li.p_world_at_loss_m = p_at_loss_m_;
    li.v_world_at_loss_m_s = v_at_loss_m_s_;
    li.reference_age_s = loss_reference_age_s_;
    li.p_world_uav_m = nav_now.p_world_m;
    li.uav_yaw_rad = nav_now.yaw_rad();
    li.hold_altitude_m = params_.altitude_setpoint_m;
    lost = control::lost_behaviour(li, params_.lost_behaviour, params_.follower.limits);
    following_allowed = lost->follow_prediction;
    lost_stage_ = lost->stage;
    look_at_m_ = lost->look_at_world_m;
    out.altitude_setpoint_m = lost->altitude_setpoint_m;
    out.look_at_world_m = lost->look_at_world_m;
  } else {
    lost_stage_ = phase_ == TrackPhase::kLost ? control::LostStage::kHover : control::LostStage::kNone;
    look_at_m_.reset();
  }
  out.lost_stage = lost_stage_;
  in.target_valid = out.estimate_valid && following_allowed;
  in.altitude_m = nav_now.altitude_m;
  in.p_world_uav_m = nav_now.p_world_m;
  in.uav_yaw_rad = nav_now.yaw_rad();
  in.v_world_uav_m_s = nav_now.v_world_m_s;
  if (out.estimate_valid) {
    in.p_world_target_m = out.estimate.p_world_m();
    in.v_world_target_m_s = out.estimate.v_world_m_s();
    in.a_world_target_m_s2 = out.estimate.a_world_m_s2();
  }
  out.follower = follower_.update(in);
  if (lost && !lost->follow_prediction) out.follower.command = lost->command;  // mode hold: the search's own set-points
  return out;
}

}  // namespace skytrack::pipeline

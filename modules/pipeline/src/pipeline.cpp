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
      follower_(params.follower) {}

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
  control::GimbalCommand cmd;
  if (!imm_.initialized()) return cmd;
  auto pred = imm_.predicted(t_now);
  if (!pred) return cmd;
  const Vec2 rel = pred->p_world_m() - nav_now.p_world_m;
  const Vec3 rel_world(rel.x(), rel.y(), nav_now.altitude_m - params_.target_height_m);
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
  if (auto uv = project_to_image(pred->p_world_m(), params_.target_height_m, nav_now)) cmd.forecast_uv_px = *uv;
  return cmd;
}

// What the IMM-EKF's prediction and the camera geometry expect in this frame (ours; seed 000's tracker
// works from the image alone): while lost, where the target is (its re-detection then searches where a
// target that walked on behind an occluder comes out, not around the last position) and within which
// radius; always, how big it is (the projected height at the predicted range, over that at the
// selection), so that the tracker's scale stays true to the range.
std::optional<vision::TrackHint> Pipeline::tracker_hint(const FrameInput& frame) const {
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
    return make_error(ErrorCode::kInvalidArgument, "Pipeline::process_frame: t_now is before the frame's capture time");
  have_frame_ = true;
  last_frame_t_ = frame.t_capture;

  const std::optional<vision::TrackHint> prior = params_.hint_tracker ? tracker_hint(frame) : std::nullopt;
  auto track = tracker_->update(frame.image, frame.t_capture, prior);
  if (!track) return track.error();
  FrameOutput out;
  out.t_capture = frame.t_capture;
  out.track = *track;

  const bool seen = track->status == vision::TrackStatus::kTracking ||
                    (params_.use_uncertain && track->status == vision::TrackStatus::kUncertain);
  if (seen) {
    phase_ = TrackPhase::kTracking;
    const Vec2 uv = box_centre(track->box_px);
    const auto& k = camera_.intrinsics();
    out.image_error_px = uv - Vec2(k.cx_px, k.cy_px);
    const double noise = track->status == vision::TrackStatus::kTracking ? 1.0 : params_.uncertain_noise_factor;
    if (auto st = measure(frame, uv, noise, out); !st) return st.error();
    out.gimbal = gimbal_.update(control::GimbalMeasurement{frame.t_capture, uv, frame.nav.gimbal}, t_now, nav_now.gimbal);
  } else if (track->status == vision::TrackStatus::kLost) {
    if (phase_ != TrackPhase::kLost) {
      phase_ = TrackPhase::kLost;
      lost_since_ = frame.t_capture;
      lost_since_last_measurement_ = true;
    }
    out.gimbal = gimbal_.hold();
    if (params_.lost_gimbal == LostGimbal::kPredict && lost_for_s(t_now) <= params_.lost_predict_max_s &&
        estimate_recent(t_now))
      out.gimbal = point_at_prediction(t_now, nav_now);
  } else {
    // Uncertain with use_uncertain off: no measurement, and not a loss either; the gimbal stops.
    out.gimbal = control::GimbalCommand{};
  }
  out.phase = phase_;
  return out;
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
  const bool following_allowed =
      phase_ == TrackPhase::kTracking ||
      (phase_ == TrackPhase::kLost && !params_.hover_when_lost && lost_for_s(t) <= params_.lost_predict_max_s);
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
  return out;
}

}  // namespace skytrack::pipeline

#include "skytrack/control/gimbal_controller.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace skytrack::control {

void ImagePredictor::push(Timestamp t, double value) {
  if (!history_.empty()) {
    const double gap = to_seconds(t - history_.back().first);
    if (gap <= 0.0 || gap > params_.max_gap_s) history_.clear();
  }
  history_.emplace_back(t, value);
  while (history_.size() > 5) history_.pop_front();
}

std::optional<ImagePredictor::State> ImagePredictor::state() const {
  const std::size_t n = history_.size();
  if (n == 0) return std::nullopt;
  State s;
  s.value = history_.back().second;
  if (n == 1) return s;
  if (n < 5) {
    const auto& a = history_[n - 2];
    const auto& b = history_[n - 1];
    s.frame_interval_s = to_seconds(b.first - a.first);
    s.rate = (b.second - a.second) / s.frame_interval_s;
    return s;
  }
  // Five frames: u(k-4) .. u(k) are history_[0] .. history_[4].
  double intervals[4];
  double mean = 0.0;
  for (int i = 0; i < 4; ++i) {
    intervals[i] = to_seconds(history_[i + 1].first - history_[i].first);
    mean += intervals[i] / 4.0;
  }
  double jitter = 0.0;
  for (double d : intervals) jitter = std::max(jitter, std::abs(d - mean) / mean);
  s.frame_interval_s = mean;
  if (jitter <= params_.max_interval_jitter) {
    // Eq. 6 (acceleration divisor corrected from the printed 4 dt^2 to 2 dt^2, see the header).
    const double u1 = history_[3].second, u2 = history_[2].second, u3 = history_[1].second, u4 = history_[0].second;
    const double dt = mean;
    s.acceleration = (u1 - u3 - u2 + u4) / (2.0 * dt * dt);
    const double rate_at_k_minus_2_5 = (u1 - u3 + u2 - u4) / (4.0 * dt);
    s.rate = rate_at_k_minus_2_5 + (params_.velocity_at_current_frame ? 2.5 * dt * s.acceleration : 0.0);
    return s;
  }
  // Irregular frames (drops): least-squares quadratic u = c0 + c1 tau + c2 tau^2 on the true times,
  // tau measured from frame k; exact for the same quadratic tracks eq. 6 is exact for.
  Eigen::Matrix<double, 5, 3> A;
  Eigen::Matrix<double, 5, 1> b;
  for (int i = 0; i < 5; ++i) {
    const double tau = to_seconds(history_[i].first - history_.back().first);
    A.row(i) << 1.0, tau, tau * tau;
    b[i] = history_[i].second;
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  s.rate = c[1];
  s.acceleration = 2.0 * c[2];
  return s;
}

std::optional<double> ImagePredictor::predict(double h) const {
  const auto s = state();
  if (!s) return std::nullopt;
  return s->value + s->rate * h + 0.5 * s->acceleration * h * h;  // eq. 5, first row
}

Result<GimbalPdController> GimbalPdController::create(const GimbalPdParams& p, const PinholeCamera& camera) {
  if (!(p.kp_1_s >= 0.0) || !(p.kd >= 0.0))
    return make_error(ErrorCode::kInvalidArgument, "GimbalPdController: kp_1_s and kd must be non-negative");
  if (!(p.max_yaw_rate_deg_s > 0.0) || !(p.max_pitch_rate_deg_s > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "GimbalPdController: rate limits must be positive");
  if (!(p.min_pitch_deg < p.max_pitch_deg))
    return make_error(ErrorCode::kInvalidArgument, "GimbalPdController: min_pitch_deg must be below max_pitch_deg");
  auto cam = PinholeCamera::create(camera.intrinsics());
  if (!cam) return make_error(cam.error().code, "GimbalPdController: " + cam.error().message);
  return GimbalPdController(p, *cam);
}

GimbalCommand GimbalPdController::update(const GimbalMeasurement& m, Timestamp t_now, const GimbalAngles& now) {
  GimbalCommand cmd;
  GimbalAngles e;
  double ff_yaw = 0.0, ff_pitch = 0.0;
  GimbalAngles reference = m.angles;  // the angles the error is measured from

  if (params_.prediction == GimbalPrediction::kLineOfSight) {
    // The target's line of sight in the gimbal base frame at capture.
    const Vec3 los_body = estimation::R_base_cam(m.angles) * camera_.unproject(m.uv_px);
    GimbalAngles los = estimation::pointing_angles(los_body, m.angles.yaw_rad);
    if (los_yaw_.size() > 0) {  // unwrap yaw against the previous sample so eq. 6 sees no 2 pi jumps
      const double prev = *los_yaw_.predict(0.0);
      los.yaw_rad = prev + wrap_angle(los.yaw_rad - prev);
    }
    los_yaw_.push(m.t, los.yaw_rad);
    los_pitch_.push(m.t, los.pitch_rad);
    const auto sy = *los_yaw_.state();
    const auto sp = *los_pitch_.state();
    const double latency = std::max(0.0, to_seconds(t_now - m.t));
    const double h = latency + params_.prediction_horizon_frames * sy.frame_interval_s;  // eq. 5 horizon
    GimbalAngles want{*los_yaw_.predict(h), *los_pitch_.predict(h)};
    e.yaw_rad = wrap_angle(want.yaw_rad - now.yaw_rad);
    e.pitch_rad = want.pitch_rad - now.pitch_rad;
    if (params_.los_rate_feedforward) {
      ff_yaw = sy.rate + sy.acceleration * h;
      ff_pitch = sp.rate + sp.acceleration * h;
    }
    reference = now;
    const Vec3 want_body = estimation::R_base_gimbal(want) * Vec3::UnitX();
    const auto uv = camera_.project(estimation::R_base_cam(now).transpose() * want_body);
    cmd.forecast_uv_px = uv ? *uv : m.uv_px;
  } else {
    u_.push(m.t, m.uv_px.x());
    v_.push(m.t, m.uv_px.y());
    const double frame_dt = u_.state()->frame_interval_s;
    const double h =
        params_.prediction == GimbalPrediction::kImagePlane ? params_.prediction_horizon_frames * frame_dt : 0.0;
    cmd.forecast_uv_px = Vec2(*u_.predict(h), *v_.predict(h));
    // The yaw and pitch that would centre the forecast pixel, from the gimbal angles at capture.
    const Vec3 dir_body = estimation::R_base_cam(m.angles) * camera_.unproject(cmd.forecast_uv_px);
    const GimbalAngles want = estimation::pointing_angles(dir_body, m.angles.yaw_rad);
    e.yaw_rad = wrap_angle(want.yaw_rad - m.angles.yaw_rad);
    e.pitch_rad = want.pitch_rad - m.angles.pitch_rad;
  }
  cmd.error_rad = e;

  double de_yaw = 0.0, de_pitch = 0.0;
  if (have_previous_) {
    const double dt = to_seconds(m.t - t_prev_);
    if (dt > 0.0 && dt <= params_.predictor.max_gap_s) {
      de_yaw = wrap_angle(e.yaw_rad - e_prev_.yaw_rad) / dt;
      de_pitch = (e.pitch_rad - e_prev_.pitch_rad) / dt;
    }
  }
  have_previous_ = true;
  t_prev_ = m.t;
  e_prev_ = e;

  // PD (seed 000 V-A) plus the feed-forward, then the gimbal's rate and tilt limits.
  double yaw_rate = ff_yaw + params_.kp_1_s * e.yaw_rad + params_.kd * de_yaw;
  double pitch_rate = ff_pitch + params_.kp_1_s * e.pitch_rad + params_.kd * de_pitch;
  yaw_rate = std::clamp(yaw_rate, -params_.max_yaw_rate_rad_s(), params_.max_yaw_rate_rad_s());
  pitch_rate = std::clamp(pitch_rate, -params_.max_pitch_rate_rad_s(), params_.max_pitch_rate_rad_s());
  if (reference.pitch_rad >= deg_to_rad(params_.max_pitch_deg) && pitch_rate > 0.0) pitch_rate = 0.0;
  if (reference.pitch_rad <= deg_to_rad(params_.min_pitch_deg) && pitch_rate < 0.0) pitch_rate = 0.0;
  cmd.yaw_rate_rad_s = yaw_rate;
  cmd.pitch_rate_rad_s = pitch_rate;
  return cmd;
}

GimbalCommand GimbalPdController::hold() {
  reset();
  return GimbalCommand{};
}

void GimbalPdController::reset() {
  u_.reset();
  v_.reset();
  los_yaw_.reset();
  los_pitch_.reset();
  have_previous_ = false;
}

}  // namespace skytrack::control

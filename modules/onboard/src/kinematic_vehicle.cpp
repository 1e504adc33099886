#include "skytrack/onboard/kinematic_vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/core/geometry.hpp"

namespace skytrack::onboard {

KinematicVehicle::KinematicVehicle(const KinematicVehicleParams& params, const Timeline& timeline)
    : params_(params), timeline_(timeline), altitude_setpoint_m_(params.altitude_m) {
  t0_ = timeline.now();
  state_.t = t0_;
  state_.p_world_m = Vec3(params.north_m, params.east_m, -params.altitude_m);
  state_.yaw_rad = deg_to_rad(params.yaw_deg);
  state_.gimbal_pitch_rad = deg_to_rad(params.gimbal_pitch_deg);
  state_.gimbal_yaw_rad = deg_to_rad(params.gimbal_yaw_deg);
}

void KinematicVehicle::integrate(Duration dt) {
  const double h = to_seconds(dt);
  if (h <= 0.0) return;
  state_.t = state_.t + dt;
  if (!params_.move) return;
  const double c = std::cos(state_.yaw_rad), s = std::sin(state_.yaw_rad);
  Vec3 v = velocity_.v_m_s;
  if (velocity_.frame == VelocityFrame::kHeading) v = Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
  if (velocity_.altitude_m) {
    const double err = *velocity_.altitude_m - (-state_.p_world_m.z());
    const double climb = std::clamp(err / h, -params_.climb_rate_m_s, params_.climb_rate_m_s);
    v.z() = -climb;
  }
  state_.v_world_m_s = v;
  state_.p_world_m += h * v;
  state_.yaw_rate_rad_s = velocity_.yaw_rate_rad_s;
  state_.yaw_rad = wrap_angle(state_.yaw_rad + h * velocity_.yaw_rate_rad_s);
  const double pmin = deg_to_rad(params_.gimbal_pitch_min_deg), pmax = deg_to_rad(params_.gimbal_pitch_max_deg);
  const double pitch_rate = gimbal_.pitch_rad ? (*gimbal_.pitch_rad - state_.gimbal_pitch_rad) / h : gimbal_.pitch_rate_rad_s;
  const double yaw_rate = gimbal_.yaw_rad ? (*gimbal_.yaw_rad - state_.gimbal_yaw_rad) / h : gimbal_.yaw_rate_rad_s;
  state_.gimbal_pitch_rad = std::clamp(state_.gimbal_pitch_rad + h * pitch_rate, pmin, pmax);
  state_.gimbal_yaw_rad += h * yaw_rate;
}

void KinematicVehicle::emit(Telemetry& out) const {
  const Timestamp t = state_.t;
  out.attitude.push_back(AttitudeSample{t, Vec3(state_.yaw_rad, 0.0, 0.0), Vec3(0.0, 0.0, state_.yaw_rate_rad_s)});
  AltitudeSample alt;
  alt.t = t;
  alt.altitude_m = -state_.p_world_m.z();
  out.altitude.push_back(alt);
  out.position.push_back(PositionSample{t, state_.p_world_m, state_.v_world_m_s});
  out.gimbal.push_back(GimbalSample{t, state_.gimbal_yaw_rad, state_.gimbal_pitch_rad});
}

void KinematicVehicle::advance_to(Timestamp t) {
  while (true) {
    const Timestamp tick =
        t0_ + Duration(std::llround(static_cast<double>(telemetry_index_) * 1e9 / params_.telemetry_hz));
    if (tick > t) break;
    integrate(tick - state_.t);
    emit(pending_);
    ++telemetry_index_;
  }
  integrate(t - state_.t);
}

Telemetry KinematicVehicle::poll_telemetry() {
  advance_to(timeline_.now());
  Telemetry out = std::move(pending_);
  pending_ = Telemetry{};
  if (telemetry_index_ == 1 || !out.empty()) {
    LinkHealth link;
    link.t = state_.t;
    link.armed = armed_;
    link.mode = to_string(mode_);
    out.link = link;
  }
  return out;
}

VehicleInfo KinematicVehicle::info() const {
  VehicleInfo i;
  i.name = params_.move ? "kinematic vehicle" : "fixed camera (no vehicle)";
  i.max_speed_m_s = params_.max_speed_m_s;
  i.max_yaw_rate_deg_s = params_.max_yaw_rate_deg_s;
  i.hold_altitude_m = params_.altitude_m;
  return i;
}

Status KinematicVehicle::send_velocity(const VelocitySetpoint& setpoint) {
  if (!std::isfinite(setpoint.v_m_s.norm()) || !std::isfinite(setpoint.yaw_rate_rad_s))
    return make_error(ErrorCode::kInvalidArgument, "KinematicVehicle: a velocity set-point is not finite");
  advance_to(timeline_.now());
  velocity_ = setpoint;
  if (mode_ != FlightMode::kGuided) {
    velocity_.v_m_s = Vec3::Zero();
    velocity_.yaw_rate_rad_s = 0.0;
  }
  if (setpoint.altitude_m) altitude_setpoint_m_ = *setpoint.altitude_m;
  velocity_log_.push_back(setpoint);
  return ok_status();
}

Status KinematicVehicle::send_gimbal(const GimbalSetpoint& setpoint) {
  if (!std::isfinite(setpoint.pitch_rate_rad_s) || !std::isfinite(setpoint.yaw_rate_rad_s))
    return make_error(ErrorCode::kInvalidArgument, "KinematicVehicle: a gimbal set-point is not finite");
  advance_to(timeline_.now());
  gimbal_ = setpoint;
  gimbal_log_.push_back(setpoint);
  return ok_status();
}

Status KinematicVehicle::hold() {
  advance_to(timeline_.now());
  velocity_ = VelocitySetpoint{};
  velocity_.t = timeline_.now();
  velocity_.altitude_m = altitude_setpoint_m_;
  return ok_status();
}

CommandResult KinematicVehicle::arm(bool arm) {
  armed_ = arm;
  return CommandResult::kAccepted;
}

CommandResult KinematicVehicle::set_mode(FlightMode mode) {
  if (!armed_ && mode == FlightMode::kGuided) return CommandResult::kDenied;
  mode_ = mode;
  if (mode != FlightMode::kGuided) return hold() ? CommandResult::kAccepted : CommandResult::kFailed;
  return CommandResult::kAccepted;
}

}  // namespace skytrack::onboard

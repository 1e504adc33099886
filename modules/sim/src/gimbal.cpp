#include "skytrack/sim/gimbal.hpp"

#include "skytrack/estimation/gimbal.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::sim {

Gimbal::Gimbal(const GimbalParams& params) : p_(params) {
  s_.pitch_rad = deg_to_rad(std::clamp(p_.initial_pitch_deg, p_.pitch_min_deg, p_.pitch_max_deg));
  s_.yaw_rad = deg_to_rad(std::clamp(p_.initial_yaw_deg, p_.yaw_min_deg, p_.yaw_max_deg));
}

Pose3 Gimbal::T_body_cam(const Mat3& R_world_body, const GimbalState& s) const {
  const Mat3 R = estimation::R_body_cam(R_world_body, estimation::GimbalAngles{s.yaw_rad, s.pitch_rad}, p_.stabilized);
  return {R, Vec3(p_.mount_x_m, p_.mount_y_m, p_.mount_z_m)};
}

void Gimbal::advance_axis(double& angle, double& rate, double rate_cmd, const AxisLimits& lim, double dt) const {
  rate_cmd = std::clamp(rate_cmd, -lim.rate_max, lim.rate_max);
  const double tau = p_.rate_time_constant_s;
  double new_rate = rate_cmd;
  double delta = rate_cmd * dt;
  if (tau > 0.0) {
    const double decay = std::exp(-dt / tau);
    delta = rate_cmd * dt + (rate - rate_cmd) * tau * (1.0 - decay);
    new_rate = rate_cmd + (rate - rate_cmd) * decay;
  }
  angle += delta;
  rate = new_rate;
  if (angle <= lim.lo) {  // hard stop: the axis rests on its limit
    angle = lim.lo;
    rate = std::max(rate, 0.0);
  } else if (angle >= lim.hi) {
    angle = lim.hi;
    rate = std::min(rate, 0.0);
  }
}

void Gimbal::advance(Duration dt) {
  double remaining = to_seconds(dt);
  const AxisLimits pitch{deg_to_rad(p_.pitch_rate_max_deg_s), deg_to_rad(p_.pitch_min_deg), deg_to_rad(p_.pitch_max_deg)};
  const AxisLimits yaw{deg_to_rad(p_.yaw_rate_max_deg_s), deg_to_rad(p_.yaw_min_deg), deg_to_rad(p_.yaw_max_deg)};
  // Angle set-points are a feedback loop: sub-step them (5 ms); rate commands are exact in one step.
  const bool angle_mode = command_.pitch_rad.has_value() || command_.yaw_rad.has_value();
  const double h_max = angle_mode ? 0.005 : remaining;
  while (remaining > 0.0) {
    const double h = std::min(remaining, h_max);
    const double pr = command_.pitch_rad ? p_.angle_gain_1_s * (*command_.pitch_rad - s_.pitch_rad) : command_.pitch_rate_rad_s;
    const double yr = command_.yaw_rad ? p_.angle_gain_1_s * (*command_.yaw_rad - s_.yaw_rad) : command_.yaw_rate_rad_s;
    advance_axis(s_.pitch_rad, s_.pitch_rate_rad_s, pr, pitch, h);
    advance_axis(s_.yaw_rad, s_.yaw_rate_rad_s, yr, yaw, h);
    remaining -= h;
  }
}

}  // namespace skytrack::sim

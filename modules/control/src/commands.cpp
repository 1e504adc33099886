#include "skytrack/control/commands.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::control {

VelocityCommand saturate(const VelocityCommand& cmd, const VehicleLimits& limits) {
  VelocityCommand out = cmd;
  const double speed = std::hypot(cmd.vx_m_s, cmd.vy_m_s);
  if (speed > limits.max_speed_m_s && speed > 0.0) {
    const double s = limits.max_speed_m_s / speed;
    out.vx_m_s *= s;
    out.vy_m_s *= s;
  }
  const double w = limits.max_yaw_rate_rad_s();
  out.yaw_rate_rad_s = std::clamp(cmd.yaw_rate_rad_s, -w, w);
  return out;
}

double Pid::update(Timestamp t, double error, double output_limit) {
  double dt = 0.0;
  if (started_) {
    dt = to_seconds(t - t_prev_);
    if (dt < 0.0) dt = 0.0;  // a repeated or out-of-order stamp contributes nothing
  }
  if (dt > 0.0) {
    const double raw = (error - e_prev_) / dt;
    const double tau = gains_.derivative_filter_s;
    derivative_ = tau > 0.0 ? derivative_ + (dt / (tau + dt)) * (raw - derivative_) : raw;
  }
  const double unclamped_without_i = gains_.kp * error + gains_.kd * derivative_;
  const double candidate_integral = integral_ + error * dt;
  const double candidate = unclamped_without_i + gains_.ki * candidate_integral;
  // Integrate only if that does not push a saturated output further out.
  const bool saturated_same_way = std::abs(candidate) > output_limit && candidate * error > 0.0;
  if (!saturated_same_way) integral_ = candidate_integral;
  started_ = true;
  t_prev_ = t;
  e_prev_ = error;
  return std::clamp(unclamped_without_i + gains_.ki * integral_, -output_limit, output_limit);
}

}  // namespace skytrack::control

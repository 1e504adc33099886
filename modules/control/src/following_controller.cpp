#include "skytrack/control/following_controller.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::control {

RelativeState relative_state(const Vec2& p_world_uav_m, double uav_yaw_rad, const Vec2& p_world_target_m,
                             const Vec2& v_world_target_m_s) {
  const Vec2 rel = p_world_target_m - p_world_uav_m;
  RelativeState s;
  s.distance_m = rel.norm();
  s.bearing_rad = wrap_angle(std::atan2(rel.y(), rel.x()) - uav_yaw_rad);
  s.target_speed_m_s = v_world_target_m_s.norm();
  s.target_course_rad =
      s.target_speed_m_s > 0.0 ? wrap_angle(std::atan2(v_world_target_m_s.y(), v_world_target_m_s.x()) - uav_yaw_rad) : 0.0;
  return s;
}

FollowingErrors following_errors(const RelativeState& s, const DistanceBand& band) {
  FollowingErrors e;
  e.desired_distance_m = std::clamp(s.distance_m, band.d_min_m, band.d_max_m);  // eq. 9
  e.distance_error_m = s.distance_m - e.desired_distance_m;                    // eq. 8
  e.angle_error_rad = wrap_angle(s.bearing_rad);
  return e;
}

double lyapunov_v1(const FollowingErrors& e) {
  return 0.5 * (e.distance_error_m * e.distance_error_m + e.angle_error_rad * e.angle_error_rad);  // eq. 12
}

ErrorRates error_rates(const RelativeState& s, const VelocityCommand& c) {
  const double sd = s.bearing_rad;
  const double rel_course = s.target_course_rad - sd;
  ErrorRates r;
  r.distance_rate_m_s = -c.vx_m_s * std::cos(sd) - c.vy_m_s * std::sin(sd) + s.target_speed_m_s * std::cos(rel_course);
  r.bearing_rate_rad_s =
      (c.vx_m_s * std::sin(sd) - c.vy_m_s * std::cos(sd) + s.target_speed_m_s * std::sin(rel_course)) / s.distance_m -
      c.yaw_rate_rad_s;
  return r;
}

VelocityCommand lyapunov_law(const RelativeState& s, const DistanceBand& band, const LyapunovParams& p) {
  const FollowingErrors e = following_errors(s, band);
  const double es = e.angle_error_rad;
  const double vt = p.target_feedforward ? s.target_speed_m_s : 0.0;
  const double rel_course = s.target_course_rad - s.bearing_rad;
  // Eq. 11: move along the line of sight at k1 eps_d plus the target's radial speed; turn at
  // k2 eps_sigma plus the target's bearing rate.
  const double radial = p.k1_1_s * e.distance_error_m + vt * std::cos(rel_course);
  VelocityCommand c;
  c.vx_m_s = radial * std::cos(es);
  c.vy_m_s = radial * std::sin(es);
  c.yaw_rate_rad_s = p.k2_1_s * es + vt * std::sin(rel_course) / std::max(s.distance_m, p.min_distance_m);
  return c;
}

VelocityCommand lyapunov_command(const RelativeState& s, const DistanceBand& band, const LyapunovParams& params,
                                 const VehicleLimits& limits) {
  return saturate(lyapunov_law(s, band, params), limits);
}

VelocityCommand PidFollowingController::update(Timestamp t, const RelativeState& s, const DistanceBand& band,
                                               const VehicleLimits& limits) {
  const FollowingErrors e = following_errors(s, band);
  VelocityCommand c;
  c.vx_m_s = x_.update(t, e.distance_error_m * std::cos(s.bearing_rad), limits.max_speed_m_s);
  c.vy_m_s = y_.update(t, e.distance_error_m * std::sin(s.bearing_rad), limits.max_speed_m_s);
  c.yaw_rate_rad_s = yaw_.update(t, e.angle_error_rad, limits.max_yaw_rate_rad_s());
  return saturate(c, limits);
}

}  // namespace skytrack::control

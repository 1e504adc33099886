// What the vehicle does while the target is lost; see lost_behaviour.hpp.
#include "skytrack/control/lost_behaviour.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::control {

const char* to_string(LostStage s) {
  switch (s) {
    case LostStage::kNone: return "none";
    case LostStage::kHover: return "hover";
    case LostStage::kPredict: return "predict";
    case LostStage::kSearch: return "search";
    case LostStage::kAwaitOperator: return "await_operator";
  }
  return "?";
}

LostOutput lost_behaviour(const LostInput& in, const LostBehaviourParams& p, const VehicleLimits& limits) {
  LostOutput out;
  out.altitude_setpoint_m = in.hold_altitude_m;
  const double t = std::max(0.0, in.lost_for_s);
  if (p.mode == LostMode::kHover || t < p.hover_s) {
    out.stage = LostStage::kHover;
    return out;
  }
  if (t < p.predict_s && in.estimate_valid) {
    out.stage = LostStage::kPredict;
    out.follow_prediction = true;
    return out;
  }
  // Beyond the prediction: climb to widen the view (seed 002), for the search and while awaiting the operator.
  out.altitude_setpoint_m = in.hold_altitude_m + p.climb_m;
  if (t >= p.search_s || !in.p_world_at_loss_m) {
    out.stage = LostStage::kAwaitOperator;
    return out;
  }
  out.stage = LostStage::kSearch;
  // Where the target can be: the estimate at the loss carried on for at most predict_s, and as far from
  // there as it can have walked since.
  const Vec2 centre = *in.p_world_at_loss_m + in.v_world_at_loss_m_s * std::min(t, p.predict_s);
  const double reach = std::clamp(p.target_max_speed_m_s * (t + std::max(0.0, in.reference_age_s)), p.min_look_radius_m, p.max_look_radius_m);
  out.search_centre_m = centre;
  out.search_radius_m = reach;
  // The look-at point circles the centre; its radius breathes between a third of the reach and the reach
  // over three turns, so that the inner area is looked at too.
  const double ts = t - p.predict_s;
  const double phi = 2.0 * M_PI * ts / p.sweep_period_s;
  const double breathe = 0.5 * (1.0 - std::cos(2.0 * M_PI * ts / (3.0 * p.sweep_period_s)));
  const double rho = reach * (1.0 / 3.0 + (2.0 / 3.0) * breathe);
  const Vec2 look = centre + rho * Vec2(std::cos(phi), std::sin(phi));
  out.look_at_world_m = look;
  // The vehicle: towards the centre (heading frame), facing the look-at point.
  const Vec2 to_centre = centre - in.p_world_uav_m;
  const double c = std::cos(in.uav_yaw_rad), s = std::sin(in.uav_yaw_rad);
  if (to_centre.norm() > p.approach_stop_m && to_centre.norm() > 1e-9) {
    const Vec2 v_world = to_centre.normalized() * p.approach_speed_m_s;
    out.command.vx_m_s = c * v_world.x() + s * v_world.y();
    out.command.vy_m_s = -s * v_world.x() + c * v_world.y();
  }
  const Vec2 to_look = look - in.p_world_uav_m;
  if (to_look.norm() > 1e-6) {
    const double bearing = std::atan2(to_look.y(), to_look.x());
    out.command.yaw_rate_rad_s = p.yaw_gain_1_s * wrap_angle(bearing - in.uav_yaw_rad);
  }
  out.command = saturate(out.command, limits);
  return out;
}

}  // namespace skytrack::control

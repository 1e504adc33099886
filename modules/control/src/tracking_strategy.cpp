#include "skytrack/control/tracking_strategy.hpp"

#include <cmath>

namespace skytrack::control {

const char* to_string(TrackingMode m) {
  switch (m) {
    case TrackingMode::kHold: return "hold";
    case TrackingMode::kObserving: return "observing";
    case TrackingMode::kFollowing: return "following";
  }
  return "unknown";
}

DistanceBand distance_band(double altitude_m, const StrategyParams& p) {
  return DistanceBand{altitude_m * std::tan(p.theta1_rad()), altitude_m * std::tan(p.theta2_rad())};  // eq. 7
}

TrackingMode next_mode(TrackingMode current, const StrategyConditions& c) {
  if (!c.target_valid) return TrackingMode::kHold;
  const bool in_band = !c.below_d_min && !c.above_d_max;
  const bool target_coming_back = c.above_d_max && c.accel_exceeds_uav && c.accel_opposes_uav;
  const TrackingMode wanted = (in_band || target_coming_back) ? TrackingMode::kObserving : TrackingMode::kFollowing;
  if (current == TrackingMode::kHold || wanted == current) return wanted;
  if (!c.dwell_elapsed) return current;
  if (wanted == TrackingMode::kFollowing && !c.beyond_hysteresis) return current;
  return wanted;
}

StrategyConditions SwitchingStrategy::conditions(const StrategyInput& in) const {
  StrategyConditions c;
  c.target_valid = in.target_valid && std::isfinite(in.distance_m) && in.altitude_m > 0.0;
  const DistanceBand b = distance_band(in.altitude_m, params_);
  c.below_d_min = in.distance_m < b.d_min_m;
  c.above_d_max = in.distance_m > b.d_max_m;
  c.beyond_hysteresis =
      in.distance_m < b.d_min_m - params_.hysteresis_m || in.distance_m > b.d_max_m + params_.hysteresis_m;
  c.accel_exceeds_uav = params_.acceleration_condition && in.a_world_target_m_s2.norm() > params_.uav_max_accel_m_s2;
  c.accel_opposes_uav = in.a_world_target_m_s2.dot(in.v_world_uav_m_s) < 0.0;
  c.dwell_elapsed = started_ && to_seconds(in.t - entered_) >= params_.min_dwell_s;
  return c;
}

StrategyOutput SwitchingStrategy::update(const StrategyInput& in) {
  StrategyOutput out;
  out.conditions = conditions(in);
  out.band = distance_band(in.altitude_m, params_);
  const TrackingMode next = next_mode(mode_, out.conditions);
  out.switched = next != mode_;
  if (out.switched || !started_) {
    entered_ = in.t;
    started_ = true;
  }
  mode_ = next;
  out.mode = mode_;
  return out;
}

}  // namespace skytrack::control

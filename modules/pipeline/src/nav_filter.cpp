#include "skytrack/pipeline/nav_filter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace skytrack::pipeline {

namespace {

// Index of the last sample at or before t (samples sorted by time), or -1.
template <class Deque>
int last_at_or_before(const Deque& d, Timestamp t) {
  auto it = std::upper_bound(d.begin(), d.end(), t, [](Timestamp a, const auto& s) { return a < s.t; });
  return static_cast<int>(it - d.begin()) - 1;
}

// Linear interpolation weight of t between samples i and i + 1 (0 at i); 0 when there is no i + 1.
template <class Deque>
double weight(const Deque& d, int i, Timestamp t) {
  if (i < 0 || i + 1 >= static_cast<int>(d.size())) return 0.0;
  const double span = to_seconds(d[i + 1].t - d[i].t);
  return span > 0.0 ? std::clamp(to_seconds(t - d[i].t) / span, 0.0, 1.0) : 0.0;
}

double unwrap_near(double angle, double reference) { return reference + wrap_angle(angle - reference); }

}  // namespace

void NavFilter::trim(Timestamp newest) {
  const Timestamp oldest = newest - from_seconds(params_.history_s);
  auto drop = [&](auto& d) {
    while (d.size() > 2 && d[1].t < oldest) d.pop_front();
  };
  drop(attitude_);
  drop(baro_);
  drop(position_);
  drop(gimbal_);
}

void NavFilter::add_attitude(Timestamp t, const Vec3& ypr_rad, const Vec3& omega_body_rad_s) {
  if (!attitude_.empty() && t <= attitude_.back().t) return;
  Vec3 ypr = ypr_rad;
  if (!attitude_.empty()) ypr[0] = unwrap_near(ypr[0], attitude_.back().ypr[0]);
  attitude_.push_back({t, ypr, omega_body_rad_s});
  trim(t);
}

void NavFilter::add_barometer(Timestamp t, double altitude_m) {
  if (!baro_.empty() && t <= baro_.back().t) return;
  baro_.push_back({t, altitude_m});
  trim(t);
}

void NavFilter::add_rangefinder(Timestamp t, double range_m) {
  if (!params_.use_rangefinder || baro_.empty() || !(range_m > 0.0)) return;
  const auto ypr = ypr_at(t);
  if (!ypr) return;
  const double height_m = range_m * std::cos((*ypr)[1]) * std::cos((*ypr)[2]);
  const int i = std::max(0, last_at_or_before(baro_, t));
  const double w = weight(baro_, i, t);
  const double baro_m = w > 0.0 ? (1.0 - w) * baro_[i].value + w * baro_[i + 1].value : baro_[i].value;
  const double bias_sample = baro_m - height_m;
  // A range far from what the (bias-corrected) barometer says hit something other than the ground.
  if (std::abs(bias_sample - baro_bias_m_) > params_.rangefinder_gate_m) return;
  if (!have_range_bias_ || params_.rangefinder_time_constant_s <= 0.0) {
    baro_bias_m_ = bias_sample;
  } else {
    const double dt = std::max(0.0, to_seconds(t - last_range_t_));
    const double a = 1.0 - std::exp(-dt / params_.rangefinder_time_constant_s);
    baro_bias_m_ += a * (bias_sample - baro_bias_m_);
  }
  have_range_bias_ = true;
  last_range_t_ = t;
}

void NavFilter::integrate_velocity(Timestamp t, const Vec2& v_world) {
  if (position_.empty()) {
    position_.push_back({t, Vec2::Zero(), v_world});
    return;
  }
  const Position& last = position_.back();
  if (t <= last.t) return;
  const double dt = to_seconds(t - last.t);
  position_.push_back({t, last.p + 0.5 * dt * (last.v + v_world), v_world});
  trim(t);
}

void NavFilter::add_velocity(Timestamp t, const Vec3& v_heading_m_s) {
  const auto ypr = ypr_at(t);
  if (!ypr) return;  // no heading yet to turn it into the world frame
  have_velocity_sensor_ = true;
  const double c = std::cos((*ypr)[0]), s = std::sin((*ypr)[0]);
  integrate_velocity(t, Vec2(c * v_heading_m_s.x() - s * v_heading_m_s.y(), s * v_heading_m_s.x() + c * v_heading_m_s.y()));
}

void NavFilter::add_gps(Timestamp t, const Vec3& p_world_m, const Vec3& v_world_m_s) {
  if (!have_velocity_sensor_) integrate_velocity(t, v_world_m_s.head<2>());
  const auto dr = dead_reckoned_at(t);
  if (!dr) return;
  const Vec2 fix = p_world_m.head<2>();
  if (!have_gps_ || params_.gps_time_constant_s <= 0.0) {
    gps_offset_ = fix - dr->p;
  } else {
    const double dt = std::max(0.0, to_seconds(t - last_gps_t_));
    const double a = 1.0 - std::exp(-dt / params_.gps_time_constant_s);
    gps_offset_ += a * (fix - (dr->p + gps_offset_));
  }
  have_gps_ = true;
  last_gps_t_ = t;
}

void NavFilter::add_gimbal(Timestamp t, const GimbalAngles& angles) {
  if (!gimbal_.empty() && t <= gimbal_.back().t) return;
  GimbalAngles a = angles;
  if (!gimbal_.empty()) a.yaw_rad = unwrap_near(a.yaw_rad, gimbal_.back().a.yaw_rad);
  gimbal_.push_back({t, a});
  trim(t);
}

bool NavFilter::ready() const {
  return !attitude_.empty() && !baro_.empty() && have_gps_ && !position_.empty() && !gimbal_.empty();
}

std::optional<Vec3> NavFilter::ypr_at(Timestamp t) const {
  if (attitude_.empty()) return std::nullopt;
  const int i = last_at_or_before(attitude_, t);
  if (i < 0) return attitude_.front().ypr;
  const double w = weight(attitude_, i, t);
  return w > 0.0 ? Vec3((1.0 - w) * attitude_[i].ypr + w * attitude_[i + 1].ypr) : attitude_[i].ypr;
}

std::optional<NavFilter::Position> NavFilter::dead_reckoned_at(Timestamp t) const {
  if (position_.empty()) return std::nullopt;
  const int i = last_at_or_before(position_, t);
  if (i < 0) return std::nullopt;
  const Position& a = position_[i];
  if (i + 1 < static_cast<int>(position_.size())) {
    // Exact trapezoid between the two samples: velocity linear in time.
    const Position& b = position_[i + 1];
    const double span = to_seconds(b.t - a.t);
    const double s = to_seconds(t - a.t);
    const double w = span > 0.0 ? s / span : 0.0;
    const Vec2 v = (1.0 - w) * a.v + w * b.v;
    return Position{t, a.p + 0.5 * s * (a.v + v), v};
  }
  return Position{t, a.p + to_seconds(t - a.t) * a.v, a.v};
}

Result<NavState> NavFilter::state_at(Timestamp t) const {
  if (!ready()) {
    std::string missing;
    if (attitude_.empty()) missing += " attitude";
    if (baro_.empty()) missing += " barometer";
    if (!have_gps_) missing += " gps";
    if (position_.empty()) missing += " velocity";
    if (gimbal_.empty()) missing += " gimbal";
    return make_error(ErrorCode::kFailedPrecondition, "NavFilter: no samples yet from:" + missing);
  }
  const Timestamp newest = std::min({attitude_.back().t, baro_.back().t, position_.back().t, gimbal_.back().t});
  if (to_seconds(t - newest) > params_.max_extrapolation_s)
    return make_error(ErrorCode::kFailedPrecondition,
                      "NavFilter: state asked " + std::to_string(to_seconds(t - newest)) +
                          " s after the newest sample of a sensor (max_extrapolation_s = " +
                          std::to_string(params_.max_extrapolation_s) + ")");
  const Timestamp oldest = std::max({attitude_.front().t, baro_.front().t, position_.front().t, gimbal_.front().t});
  if (t < oldest)
    return make_error(ErrorCode::kFailedPrecondition,
                      "NavFilter: state asked " + std::to_string(to_seconds(oldest - t)) +
                          " s before the oldest sample kept (history_s = " + std::to_string(params_.history_s) + ")");
  NavState s;
  s.t = t;
  s.ypr_rad = *ypr_at(t);
  s.ypr_rad[0] = wrap_angle(s.ypr_rad[0]);
  {
    const int i = last_at_or_before(attitude_, t);
    const double w = weight(attitude_, i, t);
    s.omega_body_rad_s = w > 0.0 ? Vec3((1.0 - w) * attitude_[i].omega + w * attitude_[i + 1].omega) : attitude_[i].omega;
  }
  {
    const int i = last_at_or_before(baro_, t);
    const double w = weight(baro_, i, t);
    const double baro_m = w > 0.0 ? (1.0 - w) * baro_[i].value + w * baro_[i + 1].value : baro_[i].value;
    s.altitude_m = baro_m - baro_bias_m_;
  }
  {
    const auto dr = dead_reckoned_at(t);
    s.p_world_m = dr->p + gps_offset_;
    s.v_world_m_s = dr->v;
  }
  {
    const int i = last_at_or_before(gimbal_, t);
    const double w = weight(gimbal_, i, t);
    const GimbalAngles& a = gimbal_[i].a;
    if (w > 0.0) {
      const GimbalAngles& b = gimbal_[i + 1].a;
      s.gimbal.yaw_rad = (1.0 - w) * a.yaw_rad + w * b.yaw_rad;
      s.gimbal.pitch_rad = (1.0 - w) * a.pitch_rad + w * b.pitch_rad;
    } else {
      s.gimbal = a;
    }
    s.gimbal.yaw_rad = wrap_angle(s.gimbal.yaw_rad);
  }
  s.position_covariance_m2 = Mat2::Identity() * (params_.position_sigma_m * params_.position_sigma_m);
  return s;
}

}  // namespace skytrack::pipeline

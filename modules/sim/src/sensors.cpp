#include "skytrack/sim/sensors.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::sim {

namespace {

int64_t period_of(double rate_hz) { return static_cast<int64_t>(std::llround(1e9 / rate_hz)); }
int64_t ms_to_ns(double ms) { return static_cast<int64_t>(std::llround(ms * 1e6)); }

// Moves the entries of `from` whose delivery time is <= t into `to`, keeping their order (sources with
// different latencies share a queue, so due entries need not be a prefix).
template <class T>
void move_due(std::vector<T>& from, std::vector<int64_t>& due, int64_t t, std::vector<T>& to) {
  std::size_t keep = 0;
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (due[i] <= t) {
      to.push_back(from[i]);
    } else {
      from[keep] = from[i];
      due[keep] = due[i];
      ++keep;
    }
  }
  from.resize(keep);
  due.resize(keep);
}

}  // namespace

void SensorSamples::append(const SensorSamples& o) {
  attitude.insert(attitude.end(), o.attitude.begin(), o.attitude.end());
  altitude.insert(altitude.end(), o.altitude.begin(), o.altitude.end());
  gps.insert(gps.end(), o.gps.begin(), o.gps.end());
  velocity.insert(velocity.end(), o.velocity.begin(), o.velocity.end());
  gimbal.insert(gimbal.end(), o.gimbal.begin(), o.gimbal.end());
}

SensorSuite::SensorSuite(const SensorsParams& params, uint64_t seed)
    : p_(params),
      rng_att_(seed, "sensor_attitude"),
      rng_baro_(seed, "sensor_barometer"),
      rng_sonar_(seed, "sensor_ultrasonic"),
      rng_gps_(seed, "sensor_gps"),
      rng_vel_(seed, "sensor_velocity"),
      rng_gim_(seed, "sensor_gimbal") {
  auto sched = [](bool en, double rate, double lat) { return Schedule{en, period_of(rate), ms_to_ns(lat), 0}; };
  att_ = sched(p_.attitude.enabled, p_.attitude.rate_hz, p_.attitude.latency_ms);
  baro_ = sched(p_.barometer.enabled, p_.barometer.rate_hz, p_.barometer.latency_ms);
  sonar_ = sched(p_.ultrasonic.enabled, p_.ultrasonic.rate_hz, p_.ultrasonic.latency_ms);
  gps_ = sched(p_.gps.enabled, p_.gps.rate_hz, p_.gps.latency_ms);
  vel_ = sched(p_.velocity.enabled, p_.velocity.rate_hz, p_.velocity.latency_ms);
  gim_ = sched(p_.gimbal.enabled, p_.gimbal.rate_hz, p_.gimbal.latency_ms);
  yaw_bias_rad_ = rng_att_.normal(0.0, deg_to_rad(p_.attitude.yaw_bias_sigma_deg));
  // The Gauss-Markov GPS error starts from its stationary distribution.
  gps_error_m_ = Vec3(rng_gps_.normal(0.0, p_.gps.horizontal_sigma_m), rng_gps_.normal(0.0, p_.gps.horizontal_sigma_m),
                      rng_gps_.normal(0.0, p_.gps.vertical_sigma_m));
}

int64_t SensorSuite::next_sample_ns() const {
  int64_t t = INT64_MAX;
  for (const Schedule* s : {&att_, &baro_, &sonar_, &gps_, &vel_, &gim_})
    if (s->enabled) t = std::min(t, s->next_ns);
  return t;
}

int64_t SensorSuite::next_delivery_ns() const {
  int64_t t = INT64_MAX;
  for (const auto* v : {&pending_att_, &pending_alt_, &pending_gps_, &pending_vel_, &pending_gim_})
    for (int64_t d : *v) t = std::min(t, d);
  return t;
}

void SensorSuite::sample(int64_t t_ns, const SensorTruth& truth) {
  const Timestamp t = Timestamp::from_ns(t_ns);
  auto due = [t_ns](Schedule& s) {
    if (!s.enabled || s.next_ns > t_ns) return false;
    s.next_ns += s.period_ns;
    return true;
  };
  if (due(att_)) {
    const double n = deg_to_rad(p_.attitude.noise_deg), g = deg_to_rad(p_.attitude.gyro_noise_deg_s);
    AttitudeSample a;
    a.t = t;
    a.ypr_rad = Vec3(wrap_angle(truth.ypr_rad.x() + yaw_bias_rad_ + rng_att_.normal(0.0, deg_to_rad(p_.attitude.yaw_noise_deg))),
                     truth.ypr_rad.y() + rng_att_.normal(0.0, n), truth.ypr_rad.z() + rng_att_.normal(0.0, n));
    a.omega_body_rad_s = truth.omega_body_rad_s + Vec3(rng_att_.normal(0.0, g), rng_att_.normal(0.0, g), rng_att_.normal(0.0, g));
    pending_att_.push_back(t_ns + att_.latency_ns);
    pending_.attitude.push_back(a);
  }
  if (due(baro_)) {
    const double dt = baro_last_ns_ < 0 ? 0.0 : (t_ns - baro_last_ns_) * 1e-9;
    baro_last_ns_ = t_ns;
    baro_drift_m_ += rng_baro_.normal(0.0, p_.barometer.drift_m_sqrt_s * std::sqrt(dt));
    AltitudeSample a;
    a.source = AltitudeSample::Source::kBarometer;
    a.t = t;
    a.altitude_m = -truth.p_world_m.z() + baro_drift_m_ + rng_baro_.normal(0.0, p_.barometer.noise_m);
    pending_alt_.push_back(t_ns + baro_.latency_ns);
    pending_.altitude.push_back(a);
  }
  if (due(sonar_)) {
    const double noise = rng_sonar_.normal(0.0, p_.ultrasonic.noise_m);  // drawn every sample: stream stays aligned
    if (truth.ultrasonic_range_m && *truth.ultrasonic_range_m >= p_.ultrasonic.range_min_m &&
        *truth.ultrasonic_range_m <= p_.ultrasonic.range_max_m) {
      AltitudeSample a;
      a.source = AltitudeSample::Source::kUltrasonic;
      a.t = t;
      a.altitude_m = *truth.ultrasonic_range_m + noise;
      pending_alt_.push_back(t_ns + sonar_.latency_ns);
      pending_.altitude.push_back(a);
    }
  }
  if (due(gps_)) {
    const double dt = gps_last_ns_ < 0 ? 0.0 : (t_ns - gps_last_ns_) * 1e-9;
    gps_last_ns_ = t_ns;
    // Exact discretisation of the first-order Gauss-Markov process e' = -e / tau + w.
    const double phi = std::exp(-dt / p_.gps.correlation_time_s), q = std::sqrt(1.0 - phi * phi);
    const Vec3 sig(p_.gps.horizontal_sigma_m, p_.gps.horizontal_sigma_m, p_.gps.vertical_sigma_m);
    for (int i = 0; i < 3; ++i) gps_error_m_(i) = phi * gps_error_m_(i) + q * rng_gps_.normal(0.0, sig(i));
    GpsSample g;
    g.t = t;
    const double w = p_.gps.white_sigma_m, vs = p_.gps.velocity_sigma_m_s;
    g.p_world_m = truth.p_world_m + gps_error_m_ + Vec3(rng_gps_.normal(0.0, w), rng_gps_.normal(0.0, w), rng_gps_.normal(0.0, w));
    g.v_world_m_s = truth.v_world_m_s + Vec3(rng_gps_.normal(0.0, vs), rng_gps_.normal(0.0, vs), rng_gps_.normal(0.0, vs));
    pending_gps_.push_back(t_ns + gps_.latency_ns);
    pending_.gps.push_back(g);
  }
  if (due(vel_)) {
    const double n = p_.velocity.noise_m_s;
    VelocitySample v;
    v.t = t;
    v.v_heading_m_s = truth.v_heading_m_s + Vec3(rng_vel_.normal(0.0, n), rng_vel_.normal(0.0, n), rng_vel_.normal(0.0, n));
    pending_vel_.push_back(t_ns + vel_.latency_ns);
    pending_.velocity.push_back(v);
  }
  if (due(gim_)) {
    const double n = deg_to_rad(p_.gimbal.noise_deg);
    GimbalSample g;
    g.t = t;
    g.pitch_rad = truth.gimbal_pitch_rad + rng_gim_.normal(0.0, n);
    g.yaw_rad = truth.gimbal_yaw_rad + rng_gim_.normal(0.0, n);
    pending_gim_.push_back(t_ns + gim_.latency_ns);
    pending_.gimbal.push_back(g);
  }
}

void SensorSuite::deliver(int64_t t_ns, SensorSamples& out) {
  move_due(pending_.attitude, pending_att_, t_ns, out.attitude);
  move_due(pending_.altitude, pending_alt_, t_ns, out.altitude);
  move_due(pending_.gps, pending_gps_, t_ns, out.gps);
  move_due(pending_.velocity, pending_vel_, t_ns, out.velocity);
  move_due(pending_.gimbal, pending_gim_, t_ns, out.gimbal);
}

}  // namespace skytrack::sim

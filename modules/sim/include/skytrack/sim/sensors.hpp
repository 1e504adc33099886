#pragma once
// Onboard sensors, each with its own rate, noise, latency and random stream (Rng(seed, "sensor_<name>")).
// A sample carries its measurement time `t`; it reaches the pipeline at t + latency.
//   attitude     roll, pitch, yaw (+ gyro rates), white noise and a constant yaw bias (magnetometer)
//   barometer    altitude above the take-off ground, white noise plus a random-walk drift
//   ultrasonic   range along the body's down axis to the ground or an occluder (AR.Drone, seed 001/003),
//                valid only within its range
//   gps          position and velocity (NED), a first-order Gauss-Markov position error plus white noise
//   velocity     onboard velocity in the heading frame (AR.Drone optical flow, seed 001 section IV; DJI Guidance)
//   gimbal       the gimbal's encoder angles

#include <optional>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/random.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::sim {

// Every sensor has: enabled, rate_hz, latency_ms (measurement time to delivery).
#define SKYTRACK_SENSOR_COMMON_FIELDS(v)            \
  v.field("enabled", enabled);                      \
  v.field("rate_hz", rate_hz, 0.1, 10000.0);        \
  v.field("latency_ms", latency_ms, 0.0, 1e5)

struct AttitudeSensorParams {
  bool enabled = true;
  double rate_hz = 100.0;          // AR.Drone navdata reaches 200 Hz (seed 001 II-A); 100 Hz here
  double latency_ms = 0.0;
  double noise_deg = 0.3;          // roll/pitch white noise
  double yaw_noise_deg = 0.8;      // yaw white noise
  double yaw_bias_sigma_deg = 2.0; // constant yaw bias, drawn once
  double gyro_noise_deg_s = 0.5;   // angular-rate white noise
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("noise_deg", noise_deg, 0.0, 90.0);
    v.field("yaw_noise_deg", yaw_noise_deg, 0.0, 180.0);
    v.field("yaw_bias_sigma_deg", yaw_bias_sigma_deg, 0.0, 180.0);
    v.field("gyro_noise_deg_s", gyro_noise_deg_s, 0.0, 1000.0);
  }
};

struct BarometerParams {
  bool enabled = true;
  double rate_hz = 20.0;
  double latency_ms = 0.0;
  double noise_m = 0.15;              // white noise
  double drift_m_sqrt_s = 0.02;       // random-walk drift density
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("noise_m", noise_m, 0.0, 100.0);
    v.field("drift_m_sqrt_s", drift_m_sqrt_s, 0.0, 10.0);
  }
};

struct UltrasonicParams {
  bool enabled = true;
  double rate_hz = 25.0;
  double latency_ms = 0.0;
  double noise_m = 0.02;
  double range_min_m = 0.2;
  double range_max_m = 6.0;           // AR.Drone ultrasonic altimeter reach (about 6 m)
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("noise_m", noise_m, 0.0, 10.0);
    v.field("range_min_m", range_min_m, 0.0, 100.0);
    v.field("range_max_m", range_max_m, 0.01, 1000.0);
  }
};

struct GpsParams {
  bool enabled = true;
  double rate_hz = 5.0;
  double latency_ms = 100.0;
  double horizontal_sigma_m = 1.2;     // stationary std of the Gauss-Markov horizontal error
  double vertical_sigma_m = 2.5;       // same, vertical
  double correlation_time_s = 30.0;    // Gauss-Markov time constant
  double white_sigma_m = 0.2;          // plus white noise per sample
  double velocity_sigma_m_s = 0.1;
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("horizontal_sigma_m", horizontal_sigma_m, 0.0, 1000.0);
    v.field("vertical_sigma_m", vertical_sigma_m, 0.0, 1000.0);
    v.field("correlation_time_s", correlation_time_s, 0.01, 1e5);
    v.field("white_sigma_m", white_sigma_m, 0.0, 1000.0);
    v.field("velocity_sigma_m_s", velocity_sigma_m_s, 0.0, 100.0);
  }
};

struct VelocitySensorParams {
  bool enabled = true;
  double rate_hz = 50.0;
  double latency_ms = 0.0;
  double noise_m_s = 0.05;
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("noise_m_s", noise_m_s, 0.0, 100.0);
  }
};

struct GimbalEncoderParams {
  bool enabled = true;
  double rate_hz = 50.0;
  double latency_ms = 0.0;
  double noise_deg = 0.05;
  template <class V>
  void visit(V& v) {
    SKYTRACK_SENSOR_COMMON_FIELDS(v);
    v.field("noise_deg", noise_deg, 0.0, 90.0);
  }
};

#undef SKYTRACK_SENSOR_COMMON_FIELDS

struct SensorsParams {
  AttitudeSensorParams attitude;
  BarometerParams barometer;
  UltrasonicParams ultrasonic;
  GpsParams gps;
  VelocitySensorParams velocity;
  GimbalEncoderParams gimbal;
  template <class V>
  void visit(V& v) {
    v.section("attitude", attitude);
    v.section("barometer", barometer);
    v.section("ultrasonic", ultrasonic);
    v.section("gps", gps);
    v.section("velocity", velocity);
    v.section("gimbal", gimbal);
  }
};

struct AttitudeSample {
  Timestamp t;
  Vec3 ypr_rad = Vec3::Zero();
  Vec3 omega_body_rad_s = Vec3::Zero();
};
struct AltitudeSample {
  enum class Source { kBarometer, kUltrasonic } source = Source::kBarometer;
  Timestamp t;
  double altitude_m = 0.0;  // barometer: height above take-off ground; ultrasonic: measured range
};
struct GpsSample {
  Timestamp t;
  Vec3 p_world_m = Vec3::Zero();
  Vec3 v_world_m_s = Vec3::Zero();
};
struct VelocitySample {
  Timestamp t;
  Vec3 v_heading_m_s = Vec3::Zero();
};
struct GimbalSample {
  Timestamp t;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

struct SensorSamples {
  std::vector<AttitudeSample> attitude;
  std::vector<AltitudeSample> altitude;
  std::vector<GpsSample> gps;
  std::vector<VelocitySample> velocity;
  std::vector<GimbalSample> gimbal;
  void append(const SensorSamples& o);
  [[nodiscard]] bool empty() const {
    return attitude.empty() && altitude.empty() && gps.empty() && velocity.empty() && gimbal.empty();
  }
};

// What the sensors measure at one instant (true values).
struct SensorTruth {
  Vec3 ypr_rad = Vec3::Zero();
  Vec3 omega_body_rad_s = Vec3::Zero();
  Vec3 p_world_m = Vec3::Zero();
  Vec3 v_world_m_s = Vec3::Zero();
  Vec3 v_heading_m_s = Vec3::Zero();
  std::optional<double> ultrasonic_range_m;  // true range along the body's down axis, when something is hit
  double gimbal_pitch_rad = 0.0;
  double gimbal_yaw_rad = 0.0;
};

// Schedules every sensor on the simulated clock and queues its samples until their delivery time.
class SensorSuite {
 public:
  SensorSuite(const SensorsParams& params, uint64_t seed);
  // The earliest time a sensor must be sampled next.
  [[nodiscard]] int64_t next_sample_ns() const;
  // The earliest pending delivery, or INT64_MAX.
  [[nodiscard]] int64_t next_delivery_ns() const;
  // Takes every sample due at t_ns from the truth.
  void sample(int64_t t_ns, const SensorTruth& truth);
  // Moves the samples delivered by t_ns into `out`.
  void deliver(int64_t t_ns, SensorSamples& out);

 private:
  struct Schedule {
    bool enabled = false;
    int64_t period_ns = 0;
    int64_t latency_ns = 0;
    int64_t next_ns = 0;
  };
  SensorsParams p_;
  Schedule att_, baro_, sonar_, gps_, vel_, gim_;
  Rng rng_att_, rng_baro_, rng_sonar_, rng_gps_, rng_vel_, rng_gim_;
  double yaw_bias_rad_ = 0.0;
  double baro_drift_m_ = 0.0;
  Vec3 gps_error_m_ = Vec3::Zero();
  int64_t gps_last_ns_ = -1;
  int64_t baro_last_ns_ = -1;
  SensorSamples pending_;
  std::vector<int64_t> pending_att_, pending_alt_, pending_gps_, pending_vel_, pending_gim_;  // delivery times
};

}  // namespace skytrack::sim

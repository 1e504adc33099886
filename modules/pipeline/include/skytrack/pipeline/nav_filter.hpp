#pragma once
// The vehicle's own state from its sensors, as the onboard pipeline needs it: attitude, height above the
// ground, horizontal position and velocity, and the gimbal angles, each available at any recent instant
// (a frame is processed at its capture time, the control loop at the time it runs).
//
// Sensors (plain time-stamped samples; `t` is the measurement time, samples may arrive late):
//   attitude     yaw, pitch, roll and body rates (IMU + magnetometer)
//   barometer    height above the take-off ground (drifts)
//   rangefinder  range along the body's down axis (ultrasonic / downward sensor), meaningful near the ground
//   gps          position and velocity (NED)
//   velocity     onboard velocity in the heading frame (optical flow, DJI Guidance, AR.Drone)
//   gimbal       the gimbal's encoder angles
//
// Fusion, kept deliberately small (each step a parameter):
//   - Attitude and gimbal angles: linear interpolation between samples (yaw unwrapped).
//   - Height: barometer minus a bias that a complementary filter learns from rangefinder heights
//     (range * cos(roll) cos(pitch)) that agree with the barometer within a gate; a range that disagrees
//     (a tree crown, a roof) is ignored. Without rangefinder samples: the barometer alone.
//   - Position: dead reckoning of the velocity sensor (rotated to NED by the yaw at its time), anchored at
//     the first GPS fix and pulled towards later fixes with a time constant (complementary filter), so the
//     pipeline's world frame is smooth (the target estimate lives in it) and drifts from GPS only slowly.
//     Without a velocity sensor the GPS velocity is integrated instead.
//   - Beyond the newest sample a state is extrapolated at most max_extrapolation_s.

#include <deque>
#include <optional>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/estimation/gimbal.hpp"

namespace skytrack::pipeline {

using estimation::GimbalAngles;
using Mat2 = Eigen::Matrix2d;

struct NavFilterParams {
  double history_s = 3.0;                     // samples kept for look-ups in the past; s (>= frame latency)
  double max_extrapolation_s = 0.5;           // a state asked beyond the newest sample by more than this fails; s
  double gps_time_constant_s = 30.0;          // position pull towards GPS; s (0: snap to every fix); ours
  bool use_rangefinder = true;                // correct the barometer with the downward rangefinder
  double rangefinder_gate_m = 1.0;            // rangefinder heights this far from the barometer are ignored; m
  double rangefinder_time_constant_s = 1.0;   // barometer-bias filter time constant; s (ours)
  double position_sigma_m = 0.3;              // reported horizontal position std (relative accuracy); m (assumed)
  template <class V>
  void visit(V& v) {
    v.field("history_s", history_s, 0.1, 60.0);
    v.field("max_extrapolation_s", max_extrapolation_s, 0.0, 10.0);
    v.field("gps_time_constant_s", gps_time_constant_s, 0.0, 1e5);
    v.field("use_rangefinder", use_rangefinder);
    v.field("rangefinder_gate_m", rangefinder_gate_m, 0.0, 100.0);
    v.field("rangefinder_time_constant_s", rangefinder_time_constant_s, 0.0, 1e4);
    v.field("position_sigma_m", position_sigma_m, 0.0, 100.0);
  }
};

// The vehicle at one instant, in the pipeline's world frame (NED, metres; the frame GPS anchors).
struct NavState {
  Timestamp t;
  Vec3 ypr_rad = Vec3::Zero();            // yaw, pitch, roll (Z-Y-X): R_world_body
  Vec3 omega_body_rad_s = Vec3::Zero();   // body rates (gyro)
  Vec2 p_world_m{0, 0};                   // horizontal position (north, east)
  Vec2 v_world_m_s{0, 0};                 // horizontal velocity
  double altitude_m = 0.0;                // height above the ground
  GimbalAngles gimbal;                    // encoder angles
  Mat2 position_covariance_m2 = Mat2::Zero();

  [[nodiscard]] Mat3 R_world_body() const { return rotation_from_ypr(ypr_rad[0], ypr_rad[1], ypr_rad[2]); }
  [[nodiscard]] double yaw_rad() const { return ypr_rad[0]; }
};

class NavFilter {
 public:
  explicit NavFilter(const NavFilterParams& params = {}) : params_(params) {}

  // Samples of each sensor must come in time order (an older one than the newest is ignored).
  void add_attitude(Timestamp t, const Vec3& ypr_rad, const Vec3& omega_body_rad_s);
  void add_barometer(Timestamp t, double altitude_m);
  void add_rangefinder(Timestamp t, double range_m);
  void add_gps(Timestamp t, const Vec3& p_world_m, const Vec3& v_world_m_s);
  void add_velocity(Timestamp t, const Vec3& v_heading_m_s);
  void add_gimbal(Timestamp t, const GimbalAngles& angles);

  // True once attitude, height, position and gimbal angles have each been measured.
  [[nodiscard]] bool ready() const;
  // The state at t. Errors: not ready, t older than the history, or beyond max_extrapolation_s.
  [[nodiscard]] Result<NavState> state_at(Timestamp t) const;
  [[nodiscard]] const NavFilterParams& params() const { return params_; }

 private:
  struct Attitude {
    Timestamp t;
    Vec3 ypr;  // yaw unwrapped against the previous sample
    Vec3 omega;
  };
  struct Scalar {
    Timestamp t;
    double value;
  };
  struct Position {
    Timestamp t;
    Vec2 p;  // dead-reckoned position (before the GPS offset)
    Vec2 v;
  };
  struct Gimbal {
    Timestamp t;
    GimbalAngles a;  // yaw unwrapped
  };
  void trim(Timestamp newest);
  [[nodiscard]] std::optional<Vec3> ypr_at(Timestamp t) const;
  [[nodiscard]] std::optional<Position> dead_reckoned_at(Timestamp t) const;
  void integrate_velocity(Timestamp t, const Vec2& v_world);

  NavFilterParams params_;
  std::deque<Attitude> attitude_;
  std::deque<Scalar> baro_;
  std::deque<Position> position_;     // dead reckoning
  std::deque<Gimbal> gimbal_;
  bool have_velocity_sensor_ = false;
  bool have_gps_ = false;
  Vec2 gps_offset_{0, 0};             // world = dead reckoned + offset
  Timestamp last_gps_t_;
  bool have_range_bias_ = false;
  double baro_bias_m_ = 0.0;          // barometer - true height
  Timestamp last_range_t_;
};

}  // namespace skytrack::pipeline

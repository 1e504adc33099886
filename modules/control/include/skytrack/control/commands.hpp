#pragma once
// Set-points the controllers produce, the vehicle limits they are saturated to, and a small PID.
//
// Velocity set-points are in the vehicle's heading-level frame (FRD turned level: x forward,
// y right), with altitude held by the autopilot (seed 000 V-B assumes constant altitude).

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::control {

struct VelocityCommand {
  double vx_m_s = 0.0;          // forward, heading-level frame
  double vy_m_s = 0.0;          // right, heading-level frame
  double yaw_rate_rad_s = 0.0;  // positive turns right (about FRD z, down)
};

struct VehicleLimits {
  double max_speed_m_s = 6.0;         // horizontal speed limit; m/s (seed 000 VI-D simulation)
  double max_yaw_rate_deg_s = 90.0;   // yaw rate limit; deg/s (seed 000 VI-D simulation)
  [[nodiscard]] double max_yaw_rate_rad_s() const { return deg_to_rad(max_yaw_rate_deg_s); }
  template <class V>
  void visit(V& v) {
    v.field("max_speed_m_s", max_speed_m_s, 0.0, 100.0);
    v.field("max_yaw_rate_deg_s", max_yaw_rate_deg_s, 0.0, 1000.0);
  }
};

// Scales the horizontal velocity down to max_speed_m_s keeping its direction, and clamps the yaw rate.
VelocityCommand saturate(const VelocityCommand& cmd, const VehicleLimits& limits);

struct PidGains {
  double kp = 0.0;                  // proportional gain
  double ki = 0.0;                  // integral gain; 1/s
  double kd = 0.0;                  // derivative gain; s
  double derivative_filter_s = 0.1; // time constant of the first-order filter on the derivative; s
  template <class V>
  void visit(V& v) {
    v.field("kp", kp, 0.0, 1e3);
    v.field("ki", ki, 0.0, 1e3);
    v.field("kd", kd, 0.0, 1e3);
    v.field("derivative_filter_s", derivative_filter_s, 0.0, 10.0);
  }
};

// PID on an error signal, stepped with timestamps. The derivative acts on the filtered error; the
// integrator stops growing while the output is saturated in the direction of the error (conditional
// integration anti-windup). The first call after reset() has no derivative or integral.
class Pid {
 public:
  explicit Pid(const PidGains& gains = {}) : gains_(gains) {}
  // Returns the output clamped to [-output_limit, output_limit].
  double update(Timestamp t, double error, double output_limit);
  void reset() { started_ = false; integral_ = 0.0; derivative_ = 0.0; }
  [[nodiscard]] double integral() const { return integral_; }
  [[nodiscard]] const PidGains& gains() const { return gains_; }

 private:
  PidGains gains_;
  bool started_ = false;
  Timestamp t_prev_;
  double e_prev_ = 0.0;
  double integral_ = 0.0;
  double derivative_ = 0.0;
};

}  // namespace skytrack::control

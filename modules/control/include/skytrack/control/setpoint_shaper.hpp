#pragma once
// A set-point shaper between the follower and the vehicle (issue 13): a real airframe flies what it is
// sent, and the observe/follow strategy's switching makes velocity set-points jump. The shaper turns any
// sequence of set-points into one whose acceleration and jerk stay within the vehicle's limits, and
// which reaches a constant set-point without overshoot.
//
// Per channel (the horizontal velocity as one 2-D vector, so its direction is kept; the yaw rate on its
// own), with e = target - output and a the shaped acceleration, each step of dt:
//   a_want = clamp(e / dt, +-a_max), also limited by the braking bound a^2 / (2 j_max) + a dt / 2 <= |e|
//            (the acceleration from which steps of jerk j_max stop at the target; sqrt(2 j_max |e|)
//            as dt -> 0)
//   a      = a + clamp(a_want - a, +-j_max dt)     (jerk limit)
//   output = output + a dt
// (ours: a discrete version of the classic jerk-limited velocity follower; the braking bound is what
// keeps it from overshooting.)
//
// Pure: state in, state out; the caller supplies each step's time.

#include "skytrack/control/commands.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::control {

struct ShaperParams {
  bool enabled = true;
  double max_accel_m_s2 = 3.0;          // horizontal; the point-mass default vehicle's accel_max_m_s2
  double max_jerk_m_s3 = 10.0;          // horizontal; ours
  double max_yaw_accel_deg_s2 = 180.0;  // ours
  double max_yaw_jerk_deg_s3 = 900.0;   // ours
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("max_accel_m_s2", max_accel_m_s2, 0.01, 100.0);
    v.field("max_jerk_m_s3", max_jerk_m_s3, 0.01, 1e4);
    v.field("max_yaw_accel_deg_s2", max_yaw_accel_deg_s2, 0.01, 1e5);
    v.field("max_yaw_jerk_deg_s3", max_yaw_jerk_deg_s3, 0.01, 1e6);
  }
};

class SetpointShaper {
 public:
  explicit SetpointShaper(const ShaperParams& params = {}) : params_(params) {}
  // The shaped set-point for `target` at time t (the first call passes the target through).
  VelocityCommand shape(const VelocityCommand& target, Timestamp t);
  // Starts again from `current` (e.g. the vehicle's measured velocity) at t.
  void reset(const VelocityCommand& current, Timestamp t);
  [[nodiscard]] const VelocityCommand& output() const { return out_; }

 private:
  ShaperParams params_;
  bool started_ = false;
  Timestamp t_;
  VelocityCommand out_;
  Vec2 accel_m_s2_{0, 0};
  double yaw_accel_rad_s2_ = 0.0;
};

}  // namespace skytrack::control

#include "skytrack/control/setpoint_shaper.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::control {

namespace {

// One jerk-limited step of a vector channel (see the header).
Eigen::Vector2d step(const Eigen::Vector2d& target, Eigen::Vector2d& out, Eigen::Vector2d& accel, double a_max,
                     double j_max, double dt) {
  const Eigen::Vector2d e = target - out;
  const double dist = e.norm();
  Eigen::Vector2d a_want = Eigen::Vector2d::Zero();
  if (dist > 0) {
    // Braking bound for steps of dt: decelerating from a by j_max dt per step changes the velocity by
    // a^2 / (2 j_max) + a dt / 2, which must not exceed the remaining error.
    const double h = 0.5 * j_max * dt;
    const double brake = -h + std::sqrt(h * h + 2.0 * j_max * dist);
    const double mag = std::min({dist / dt, a_max, brake});
    a_want = e / dist * mag;
  }
  const Eigen::Vector2d a_prev = accel;
  Eigen::Vector2d da = a_want - accel;
  const double da_max = j_max * dt;
  if (da.norm() > da_max) da *= da_max / da.norm();
  accel += da;
  Eigen::Vector2d next = out + accel * dt;
  // About to step past the target: land on it when the jerk limit allows that acceleration and, for a
  // target that then stays, the step back to none; else keep the limited step (a sliver of overshoot that
  // the next step takes back). The acceleration of the landing step is kept as the state, so the next
  // step's jerk is measured from it (resetting it to zero there let the next step double the jerk limit
  // when the target moved on at once, as the follower's does).
  if (dist > 0 && (target - next).dot(e) < 0) {
    const Eigen::Vector2d a_exact = e / dt;
    if ((a_exact - a_prev).norm() <= da_max * (1.0 + 1e-9) && a_exact.norm() <= da_max * (1.0 + 1e-9)) {
      accel = a_exact;
      next = target;
    }
  }
  out = next;
  return out;
}

}  // namespace

void SetpointShaper::reset(const VelocityCommand& current, Timestamp t) {
  out_ = current;
  t_ = t;
  accel_m_s2_ = Vec2::Zero();
  yaw_accel_rad_s2_ = 0.0;
  started_ = true;
}

VelocityCommand SetpointShaper::shape(const VelocityCommand& target, Timestamp t) {
  if (!params_.enabled) return target;
  if (!started_) {
    reset(target, t);
    return out_;
  }
  const double dt = to_seconds(t - t_);
  if (dt <= 0) return out_;
  t_ = t;
  Eigen::Vector2d v(out_.vx_m_s, out_.vy_m_s);
  Eigen::Vector2d a = accel_m_s2_;
  step(Eigen::Vector2d(target.vx_m_s, target.vy_m_s), v, a, params_.max_accel_m_s2, params_.max_jerk_m_s3, dt);
  out_.vx_m_s = v.x();
  out_.vy_m_s = v.y();
  accel_m_s2_ = a;
  Eigen::Vector2d w(out_.yaw_rate_rad_s, 0.0);
  Eigen::Vector2d wa(yaw_accel_rad_s2_, 0.0);
  step(Eigen::Vector2d(target.yaw_rate_rad_s, 0.0), w, wa, deg_to_rad(params_.max_yaw_accel_deg_s2),
       deg_to_rad(params_.max_yaw_jerk_deg_s3), dt);
  out_.yaw_rate_rad_s = w.x();
  yaw_accel_rad_s2_ = wa.x();
  return out_;
}

}  // namespace skytrack::control

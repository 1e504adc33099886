#include "skytrack/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/sim/attitude.hpp"

namespace skytrack::sim {

Vec3 VehicleState::v_heading_m_s() const {
  const double yaw = ypr_rad().x();
  return Eigen::AngleAxisd(-yaw, Vec3::UnitZ()) * v_world_m_s;
}

Vec3 world_velocity_setpoint(const VehicleCommand& command, double yaw_rad, double altitude_m,
                             double altitude_gain_1_s, double speed_max_m_s, double vertical_speed_max_m_s) {
  Vec3 v = command.velocity_m_s;
  if (command.frame == VelocityFrame::kHeading) v = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()) * v;
  if (command.altitude_m) v.z() = -altitude_gain_1_s * (*command.altitude_m - altitude_m);  // NED: climb = -z
  const double h = std::hypot(v.x(), v.y());
  if (h > speed_max_m_s) v.head<2>() *= speed_max_m_s / h;
  v.z() = std::clamp(v.z(), -vertical_speed_max_m_s, vertical_speed_max_m_s);
  return v;
}

Mat3 attitude_from_thrust(const Vec3& z_body_world, double yaw_rad) {
  const Vec3 b3 = z_body_world.normalized();
  const Vec3 b1c(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  Vec3 b2 = b3.cross(b1c);
  if (b2.norm() < 1e-9) b2 = Vec3(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);  // thrust horizontal: degenerate
  b2.normalize();
  const Vec3 b1 = b2.cross(b3);
  Mat3 R;
  R.col(0) = b1;
  R.col(1) = b2;
  R.col(2) = b3;
  return R;
}

// ---------------------------------------------------------------------------------------------------
PointMassVehicle::PointMassVehicle(const PointMassParams& params, const VehicleInitialState& initial)
    : p_(params),
      p_world_(initial.n_m, initial.e_m, -initial.altitude_m),
      yaw_rad_(deg_to_rad(initial.yaw_deg)) {}

void PointMassVehicle::advance(Duration dt) {
  // Sub-steps of at most 5 ms let a heading-frame set-point turn with the vehicle while it yaws.
  double remaining = to_seconds(dt);
  while (remaining > 0.0) {
    const double h = std::min(remaining, 0.005);
    advance_s(h);
    remaining -= h;
  }
}

void PointMassVehicle::advance_s(double dt) {
  const double r_max = deg_to_rad(p_.yaw_rate_max_deg_s);
  const double r_sp = std::clamp(command_.yaw_rate_rad_s, -r_max, r_max);
  const Vec3 v_sp = world_velocity_setpoint(command_, yaw_rad_, -p_world_.z(), p_.altitude_gain_1_s, p_.speed_max_m_s,
                                            p_.vertical_speed_max_m_s);

  // Yaw: first-order rate response, integrated exactly.
  const double tr = p_.yaw_rate_time_constant_s;
  if (tr > 0.0) {
    const double decay = std::exp(-dt / tr);
    yaw_rad_ += r_sp * dt + (yaw_rate_rad_s_ - r_sp) * tr * (1.0 - decay);
    yaw_rate_rad_s_ = r_sp + (yaw_rate_rad_s_ - r_sp) * decay;
  } else {
    yaw_rad_ += r_sp * dt;
    yaw_rate_rad_s_ = r_sp;
  }
  yaw_rad_ = wrap_angle(yaw_rad_);

  // Velocity: dv/dt = -(v - v_sp)/tau with |dv/dt| <= a_max. While saturated the error shrinks along a
  // fixed direction at a_max until |e| = a_max tau, then decays exponentially; both phases are exact.
  const double tau = p_.velocity_time_constant_s;
  const double a_max = p_.accel_max_m_s2;
  double t_left = dt;
  Vec3 e = v_world_ - v_sp;
  const double en = e.norm();
  if (en > a_max * tau) {
    const Vec3 dir = -e / en;
    const double t_sat = (en - a_max * tau) / a_max;
    const double h = std::min(t_left, t_sat);
    p_world_ += v_world_ * h + 0.5 * a_max * dir * h * h;
    v_world_ += a_max * dir * h;
    a_world_ = a_max * dir;
    t_left -= h;
    e = v_world_ - v_sp;
  }
  if (t_left > 0.0) {
    const double decay = std::exp(-t_left / tau);
    p_world_ += v_sp * t_left + e * tau * (1.0 - decay);
    v_world_ = v_sp + e * decay;
    a_world_ = -(v_world_ - v_sp) / tau;
  }
}

VehicleState PointMassVehicle::state() const {
  VehicleState s;
  s.T_world_body = Pose3(attitude_from_thrust(kGravity_m_s2 * Vec3::UnitZ() - a_world_, yaw_rad_), p_world_);
  s.v_world_m_s = v_world_;
  s.a_world_m_s2 = a_world_;
  s.omega_body_rad_s = s.T_world_body.rotation().conjugate() * Vec3(0.0, 0.0, yaw_rate_rad_s_);
  return s;
}

// ---------------------------------------------------------------------------------------------------
std::unique_ptr<Vehicle> make_vehicle(const VehicleParams& params) {
  switch (params.model) {
    case VehicleModel::kPointMass: return std::make_unique<PointMassVehicle>(params.point_mass, params.initial);
    case VehicleModel::kQuadrotor: return std::make_unique<QuadrotorVehicle>(params.quadrotor, params.initial);
    case VehicleModel::kArDroneHuang: return std::make_unique<ArDroneVehicle>(params.ardrone_huang, params.initial);
    case VehicleModel::kArDronePereira:
      return std::make_unique<ArDroneVehicle>(params.ardrone_pereira, params.initial);
  }
  return nullptr;
}

}  // namespace skytrack::sim

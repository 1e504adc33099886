#include <algorithm>
#include <cmath>

#include "skytrack/sim/attitude.hpp"
#include "skytrack/sim/vehicle.hpp"

namespace skytrack::sim {

namespace {

Vec3 vee(const Mat3& M) { return {M(2, 1), M(0, 2), M(1, 0)}; }

}  // namespace

QuadrotorVehicle::QuadrotorVehicle(const QuadrotorParams& params, const VehicleInitialState& initial) : p_(params) {
  x_.p_world = Vec3(initial.n_m, initial.e_m, -initial.altitude_m);
  x_.yaw_sp_rad = deg_to_rad(initial.yaw_deg);
  x_.q_world_body = Quat(Eigen::AngleAxisd(x_.yaw_sp_rad, Vec3::UnitZ()));
  x_.thrust_n = p_.mass_kg * kGravity_m_s2;  // starts in hover
}

QuadrotorVehicle::Derivative QuadrotorVehicle::derivative(const State& x) const {
  const double m = p_.mass_kg;
  const Vec3 J(p_.inertia_xx_kg_m2, p_.inertia_yy_kg_m2, p_.inertia_zz_kg_m2);
  const Mat3 R = x.q_world_body.toRotationMatrix();
  const double r_max = deg_to_rad(p_.yaw_rate_max_deg_s);
  const double yaw_rate_sp = std::clamp(command_.yaw_rate_rad_s, -r_max, r_max);

  // Velocity loop: PI on the world velocity error, with the drag it must overcome fed forward.
  const Vec3 v_sp = world_velocity_setpoint(command_, x.yaw_sp_rad, -x.p_world.z(), p_.altitude_gain_1_s,
                                            p_.speed_max_m_s, p_.vertical_speed_max_m_s);
  const Vec3 e_v = v_sp - x.v_world;
  const Vec3 a_des = p_.velocity_gain_1_s * e_v + p_.velocity_integral_gain_1_s2 * x.velocity_integral +
                     (p_.drag_n_s_m / m) * x.v_world;

  // Desired specific thrust f = g e3 - a_des (the body z axis points along f), tilt-limited.
  Vec3 f = kGravity_m_s2 * Vec3::UnitZ() - a_des;
  f.z() = std::max(f.z(), 0.2 * kGravity_m_s2);
  const double tan_max = std::tan(deg_to_rad(p_.tilt_max_deg));
  const double fh = std::hypot(f.x(), f.y());
  const bool tilt_limited = fh > f.z() * tan_max;
  if (tilt_limited) f.head<2>() *= f.z() * tan_max / fh;
  const double thrust_cmd = std::clamp(m * f.norm(), 0.0, p_.thrust_max_to_weight * m * kGravity_m_s2);

  // Attitude loop on SO(3): e_R = 1/2 vee(R_d^T R - R^T R_d); rate command -K e_R plus the yaw feed-forward.
  const Mat3 R_d = attitude_from_thrust(f, x.yaw_sp_rad);
  const Vec3 e_R = 0.5 * vee(R_d.transpose() * R - R.transpose() * R_d);
  const Vec3 K_R(p_.attitude_gain_1_s, p_.attitude_gain_1_s, p_.yaw_gain_1_s);
  const Vec3 omega_cmd = -K_R.cwiseProduct(e_R) + R.transpose() * R_d * Vec3(0.0, 0.0, yaw_rate_sp);

  // Rate loop: torque for the commanded angular acceleration, gyroscopic term compensated.
  const Vec3 Jw = J.cwiseProduct(x.omega_body);
  const Vec3 torque_cmd = J.cwiseProduct(p_.rate_gain_1_s * (omega_cmd - x.omega_body)) + x.omega_body.cross(Jw);

  Derivative d;
  d.p = x.v_world;
  d.v = kGravity_m_s2 * Vec3::UnitZ() - (x.thrust_n / m) * R.col(2) - (p_.drag_n_s_m / m) * x.v_world;
  const Quat w(0.0, x.omega_body.x(), x.omega_body.y(), x.omega_body.z());
  d.q.coeffs() = 0.5 * (x.q_world_body * w).coeffs();
  d.omega = (x.torque_nm - x.omega_body.cross(Jw)).cwiseQuotient(J);
  d.thrust = (thrust_cmd - x.thrust_n) / p_.motor_time_constant_s;
  d.torque = (torque_cmd - x.torque_nm) / p_.motor_time_constant_s;
  for (int i = 0; i < 3; ++i) {
    // Anti-windup: clamp the integral, and freeze the horizontal ones while the tilt limit is active.
    const bool windup = (std::abs(x.velocity_integral(i)) >= p_.velocity_integral_max_m_s &&
                         e_v(i) * x.velocity_integral(i) > 0.0) ||
                        (i < 2 && tilt_limited);
    d.vi(i) = windup ? 0.0 : e_v(i);
  }
  d.yaw_sp = yaw_rate_sp;
  return d;
}

QuadrotorVehicle::State QuadrotorVehicle::add(const State& x, const Derivative& d, double h) {
  State y = x;
  y.p_world += h * d.p;
  y.v_world += h * d.v;
  y.q_world_body.coeffs() += h * d.q.coeffs();
  y.q_world_body.normalize();
  y.omega_body += h * d.omega;
  y.thrust_n += h * d.thrust;
  y.torque_nm += h * d.torque;
  y.velocity_integral += h * d.vi;
  y.yaw_sp_rad += h * d.yaw_sp;
  return y;
}

void QuadrotorVehicle::rk4(double h) {
  const Derivative k1 = derivative(x_);
  const Derivative k2 = derivative(add(x_, k1, 0.5 * h));
  const Derivative k3 = derivative(add(x_, k2, 0.5 * h));
  const Derivative k4 = derivative(add(x_, k3, h));
  Derivative s;
  s.p = (k1.p + 2 * k2.p + 2 * k3.p + k4.p) / 6.0;
  s.v = (k1.v + 2 * k2.v + 2 * k3.v + k4.v) / 6.0;
  s.q.coeffs() = (k1.q.coeffs() + 2 * k2.q.coeffs() + 2 * k3.q.coeffs() + k4.q.coeffs()) / 6.0;
  s.omega = (k1.omega + 2 * k2.omega + 2 * k3.omega + k4.omega) / 6.0;
  s.thrust = (k1.thrust + 2 * k2.thrust + 2 * k3.thrust + k4.thrust) / 6.0;
  s.torque = (k1.torque + 2 * k2.torque + 2 * k3.torque + k4.torque) / 6.0;
  s.vi = (k1.vi + 2 * k2.vi + 2 * k3.vi + k4.vi) / 6.0;
  s.yaw_sp = (k1.yaw_sp + 2 * k2.yaw_sp + 2 * k3.yaw_sp + k4.yaw_sp) / 6.0;
  x_ = add(x_, s, h);
  x_.yaw_sp_rad = wrap_angle(x_.yaw_sp_rad);
  a_world_ = derivative(x_).v;
}

void QuadrotorVehicle::advance(Duration dt) {
  double remaining = to_seconds(dt);
  // Equal sub-steps no longer than integration_step_s.
  const int n = std::max(1, static_cast<int>(std::ceil(remaining / p_.integration_step_s - 1e-9)));
  const double h = remaining / n;
  for (int i = 0; i < n; ++i) rk4(h);
}

VehicleState QuadrotorVehicle::state() const {
  VehicleState s;
  s.T_world_body = Pose3(x_.q_world_body, x_.p_world);
  s.v_world_m_s = x_.v_world;
  s.a_world_m_s2 = a_world_;
  s.omega_body_rad_s = x_.omega_body;
  return s;
}

}  // namespace skytrack::sim

// AR.Drone models identified in seed 001 (eq. 1-4) and seed 003 (eq. 3.2-3.11).
#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/sim/vehicle.hpp"

namespace skytrack::sim {

namespace {

StateSpace ss_of(const TransferFunction& tf) {
  auto r = to_state_space(tf);
  SKYTRACK_CHECK(r.ok(), "AR.Drone transfer function is not realisable");
  return *r;
}

const TransferFunction kIntegrator{{1.0}, {1.0, 0.0}};

double clamp1(double u) { return std::clamp(u, -1.0, 1.0); }

}  // namespace

ArDroneVehicle::Channels ArDroneVehicle::huang_channels() {
  Channels c;
  // Seed 001 eq. 1: F_x = 0.76034 / (0.0247 s^2 + 0.3144 s + 1), G_x = -15.945 / (1.6583 s + 1).
  // G's gain is close to g tau (9.81 * 1.6583 = 16.3) of dv/dt = g theta - v/tau, so F's output is taken in
  // radians (the paper does not name the unit).
  c.pitch = {{0.76034}, {0.0247, 0.3144, 1.0}};
  c.pitch_to_vx = {{-15.945}, {1.6583, 1.0}};
  // Eq. 2: F_y = 0.74113 / (0.0215 s^2 + 0.2935 s + 1), G_y = 10.130 / (1.0569 s + 1).
  c.roll = {{0.74113}, {0.0215, 0.2935, 1.0}};
  c.roll_to_vy = {{10.130}, {1.0569, 1.0}};
  // Eq. 3: H_alt = 0.879 / (0.0619 s^2 + 0.2608 s + 1): command -> vertical velocity (climb rate).
  c.climb = {{0.879}, {0.0619, 0.2608, 1.0}};
  c.climb_outputs_altitude = false;
  // Eq. 4: H_yaw = 1.5203 / (0.0359 s + 1): command -> yaw rate.
  c.yaw = {{1.5203}, {0.0359, 1.0}};
  c.yaw_outputs_angle = false;
  return c;
}

ArDroneVehicle::Channels ArDroneVehicle::pereira_channels() {
  Channels c;
  // Seed 003 eq. 3.2: tfRoll = (1.483 s + 3.524) / (s^2 + 4.268 s + 12.69), tfRoll2V = 4.774 / (s + 0.4596).
  c.roll = {{1.483, 3.524}, {1.0, 4.268, 12.69}};
  c.roll_to_vy = {{4.774}, {1.0, 0.4596}};
  // Eq. 3.5: tfPitch = (2.514 s + 4.866) / (s^2 + 3.978 s + 11.92), tfPitch2U = -6.154 / (s + 0.665).
  c.pitch = {{2.514, 4.866}, {1.0, 3.978, 11.92}};
  c.pitch_to_vx = {{-6.154}, {1.0, 0.665}};
  // Eq. 3.8: tfYaw = 1.265 / (s + 0.0059): yaw-rate command -> yaw angle.
  c.yaw = {{1.265}, {1.0, 0.0059}};
  c.yaw_outputs_angle = true;
  // Eq. 3.11: tfAltitude = (0.1526 s + 5.153) / (s^2 + 5.82 s): vertical-speed command -> altitude.
  c.climb = {{0.1526, 5.153}, {1.0, 5.82, 0.0}};
  c.climb_outputs_altitude = true;
  return c;
}

ArDroneVehicle::ArDroneVehicle(const ArDroneHuangParams& p, const VehicleInitialState& initial)
    : ArDroneVehicle(Model::kHuang,
                     Common{p.sample_time_s, p.delay_samples, p.longitudinal_kp, p.longitudinal_ki, p.lateral_kp,
                            p.lateral_ki, p.speed_max_m_s, deg_to_rad(p.yaw_rate_max_deg_s), p.vertical_speed_max_m_s,
                            p.altitude_gain_1_s},
                     initial) {}

ArDroneVehicle::ArDroneVehicle(const ArDronePereiraParams& p, const VehicleInitialState& initial)
    : ArDroneVehicle(Model::kPereira,
                     Common{p.sample_time_s, p.delay_samples, p.longitudinal_kp, p.longitudinal_ki, p.lateral_kp,
                            p.lateral_ki, p.speed_max_m_s, deg_to_rad(p.yaw_rate_max_deg_s), p.vertical_speed_max_m_s,
                            p.altitude_gain_1_s},
                     initial) {}

ArDroneVehicle::ArDroneVehicle(Model model, const Common& c, const VehicleInitialState& initial)
    : model_(model),
      ch_(model == Model::kHuang ? huang_channels() : pereira_channels()),
      Ts_s_(c.Ts_s),
      Ts_ns_(static_cast<int64_t>(std::llround(c.Ts_s * 1e9))),
      delay_(c.delay),
      c_(c),
      delay_line_(static_cast<std::size_t>(c.delay)),
      p_ne_(initial.n_m, initial.e_m),
      yaw0_rad_(deg_to_rad(initial.yaw_deg)),
      alt0_m_(initial.altitude_m) {
  pitch_ = LtiBlock(series_outputs(ss_of(ch_.pitch), ss_of(ch_.pitch_to_vx)));  // {pitch, v_forward}
  roll_ = LtiBlock(series_outputs(ss_of(ch_.roll), ss_of(ch_.roll_to_vy)));     // {roll, v_right}
  // Outputs {angle or altitude, its rate} in both models.
  climb_ = ch_.climb_outputs_altitude ? LtiBlock(with_derivative_output(ss_of(ch_.climb)))
                                      : LtiBlock(series_outputs(ss_of(ch_.climb), ss_of(kIntegrator)));
  yaw_ = ch_.yaw_outputs_angle ? LtiBlock(with_derivative_output(ss_of(ch_.yaw)))
                               : LtiBlock(series_outputs(ss_of(ch_.yaw), ss_of(kIntegrator)));
}

void ArDroneVehicle::set_command(const VehicleCommand& command) {
  command_ = command;
  native_.reset();
}

void ArDroneVehicle::set_native_input(const ArDroneInput& input) { native_ = input; }

ArDroneOutputs ArDroneVehicle::outputs() const {
  ArDroneOutputs o;
  o.pitch_rad = pitch_.output(0);
  o.v_forward_m_s = pitch_.output(1);
  o.roll_rad = roll_.output(0);
  o.v_right_m_s = roll_.output(1);
  if (ch_.climb_outputs_altitude) {
    o.altitude_m = alt0_m_ + climb_.output(0);
    o.climb_rate_m_s = climb_.output(1);
  } else {
    o.climb_rate_m_s = climb_.output(0);
    o.altitude_m = alt0_m_ + climb_.output(1);
  }
  if (ch_.yaw_outputs_angle) {
    o.yaw_rad = wrap_angle(yaw0_rad_ + yaw_.output(0));
    o.yaw_rate_rad_s = yaw_.output(1);
  } else {
    o.yaw_rate_rad_s = yaw_.output(0);
    o.yaw_rad = wrap_angle(yaw0_rad_ + yaw_.output(1));
  }
  return o;
}

void ArDroneVehicle::sample() {
  ArDroneInput u;
  if (native_) {
    u = *native_;
  } else {
    const ArDroneOutputs o = outputs();
    const Vec3 v_sp_world = world_velocity_setpoint(command_, o.yaw_rad, o.altitude_m, c_.alt_gain, c_.speed_max,
                                                    c_.vz_max);
    const Vec3 v_sp = Eigen::AngleAxisd(-o.yaw_rad, Vec3::UnitZ()) * v_sp_world;  // heading frame
    // Velocity PI at the sample rate (seed 003 section 3.3.2), integral frozen while the command saturates.
    const double e_f = v_sp.x() - o.v_forward_m_s;
    const double e_r = v_sp.y() - o.v_right_m_s;
    const double u_f = c_.kp_fwd * e_f + c_.ki_fwd * (vi_fwd_ + e_f * Ts_s_);
    const double u_r = c_.kp_right * e_r + c_.ki_right * (vi_right_ + e_r * Ts_s_);
    if (std::abs(u_f) < 1.0) vi_fwd_ += e_f * Ts_s_;
    if (std::abs(u_r) < 1.0) vi_right_ += e_r * Ts_s_;
    u.pitch = u_f;
    u.roll = u_r;
    // Climb and yaw rate: inverse of the channel's rate gain as feed-forward (eq. 3, 4; eq. 3.8, 3.11).
    const double climb_gain = ch_.climb_outputs_altitude ? ch_.climb.num.back() / ch_.climb.den[1] : ch_.climb.dc_gain();
    const double yaw_gain = ch_.yaw_outputs_angle ? ch_.yaw.num.back() : ch_.yaw.dc_gain();
    u.climb = -v_sp.z() / climb_gain;
    const double r_sp = std::clamp(command_.yaw_rate_rad_s, -c_.yaw_rate_max, c_.yaw_rate_max);
    u.yaw_rate = r_sp / yaw_gain;
  }
  u = {clamp1(u.roll), clamp1(u.pitch), clamp1(u.climb), clamp1(u.yaw_rate)};
  delay_line_.push_back(u);
  const ArDroneInput applied = delay_line_.front();
  delay_line_.erase(delay_line_.begin());
  pitch_.set_input(applied.pitch);
  roll_.set_input(applied.roll);
  climb_.set_input(applied.climb);
  yaw_.set_input(applied.yaw_rate);
}

void ArDroneVehicle::propagate(int64_t dt_ns) {
  // Horizontal position: trapezoidal integration of the heading-frame velocity rotated by the yaw, in
  // sub-steps of at most 5 ms; every LTI state is propagated exactly.
  constexpr int64_t kSub = 5'000'000;
  while (dt_ns > 0) {
    const int64_t h = std::min(dt_ns, kSub);
    const ArDroneOutputs o0 = outputs();
    pitch_.advance(h);
    roll_.advance(h);
    climb_.advance(h);
    yaw_.advance(h);
    const ArDroneOutputs o1 = outputs();
    const Vec2 v0 = Eigen::Rotation2Dd(o0.yaw_rad) * Vec2(o0.v_forward_m_s, o0.v_right_m_s);
    const Vec2 v1 = Eigen::Rotation2Dd(o1.yaw_rad) * Vec2(o1.v_forward_m_s, o1.v_right_m_s);
    p_ne_ += 0.5 * (v0 + v1) * (static_cast<double>(h) * 1e-9);
    dt_ns -= h;
  }
}

void ArDroneVehicle::advance(Duration dt) {
  const VehicleState before = state();
  int64_t left = dt.count();
  while (left > 0) {
    if (t_ns_ == next_sample_ns_) {
      sample();
      next_sample_ns_ += Ts_ns_;
    }
    const int64_t h = std::min(left, next_sample_ns_ - t_ns_);
    propagate(h);
    t_ns_ += h;
    left -= h;
  }
  // A sample due exactly now is taken at the start of the next advance(), after the caller has had the
  // chance to set the command of this instant (lockstep: set_command(t) then advance()).
  const double dt_s = to_seconds(dt);
  if (dt_s > 0.0) a_world_ = (state().v_world_m_s - before.v_world_m_s) / dt_s;
}

VehicleState ArDroneVehicle::state() const {
  const ArDroneOutputs o = outputs();
  VehicleState s;
  const Mat3 R = rotation_from_ypr(o.yaw_rad, o.pitch_rad, o.roll_rad);
  s.T_world_body = Pose3(R, Vec3(p_ne_.x(), p_ne_.y(), -o.altitude_m));
  const Vec2 v_ne = Eigen::Rotation2Dd(o.yaw_rad) * Vec2(o.v_forward_m_s, o.v_right_m_s);
  s.v_world_m_s = Vec3(v_ne.x(), v_ne.y(), -o.climb_rate_m_s);
  s.a_world_m_s2 = a_world_;
  s.omega_body_rad_s = R.transpose() * Vec3(0.0, 0.0, o.yaw_rate_rad_s);
  return s;
}

}  // namespace skytrack::sim

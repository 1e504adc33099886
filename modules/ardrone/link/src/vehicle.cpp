#include "skytrack/ardrone/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace skytrack::ardrone {

namespace {

constexpr double kMdegToRad = std::numbers::pi / 180.0 / 1000.0;

float clamp_fraction(double v) { return static_cast<float>(std::clamp(v, -1.0, 1.0)); }

}  // namespace

Result<std::unique_ptr<ArdroneVehicle>> ArdroneVehicle::create(const ArdroneVehicleParams& params, const Clock& clock) {
  Result<UdpSocket> at = UdpSocket::open(params.local_host, 0);
  if (!at.ok()) return make_error(at.error().code, "AR.Drone AT socket: " + at.error().message);
  Result<UdpSocket> nav = UdpSocket::open(params.local_host, static_cast<uint16_t>(params.local_navdata_port));
  if (!nav.ok()) return make_error(nav.error().code, "AR.Drone navdata socket (local_navdata_port): " + nav.error().message);
  std::unique_ptr<ArdroneVehicle> v(new ArdroneVehicle(params, clock, std::move(at).value(), std::move(nav).value()));
  // The wake-up and the navdata mode.
  Status s = v->navdata_socket_.send_to(v->navdata_endpoint_, kNavdataStartBytes);
  if (!s.ok()) return make_error(s.error().code, "AR.Drone navdata wake-up to drone_host '" + params.drone_host + "': " + s.error().message);
  s = v->send_commands({Config{"general:navdata_demo", params.navdata_demo ? "TRUE" : "FALSE"}});
  if (!s.ok()) return s.error();
  return v;
}

ArdroneVehicle::ArdroneVehicle(const ArdroneVehicleParams& params, const Clock& clock, UdpSocket at, UdpSocket navdata)
    : params_(params),
      clock_(&clock),
      at_socket_(std::move(at)),
      navdata_socket_(std::move(navdata)),
      at_endpoint_{params.drone_host, static_cast<uint16_t>(params.at_port)},
      navdata_endpoint_{params.drone_host, static_cast<uint16_t>(params.navdata_port)} {}

Status ArdroneVehicle::send_commands(std::vector<AtCommand> commands) {
  Result<std::vector<std::string>> packets = encoder_.encode(commands);
  if (!packets.ok()) return packets.error();
  for (const std::string& p : packets.value()) {
    Status s = at_socket_.send_to(at_endpoint_, std::span(reinterpret_cast<const uint8_t*>(p.data()), p.size()));
    if (!s.ok()) return s;
    ++counters_.datagrams_sent;
  }
  return ok_status();
}

bool ArdroneVehicle::connected() const {
  return heard_ && to_seconds(clock_->now() - last_navdata_) <= params_.navdata_timeout_s;
}

std::string ArdroneVehicle::mode() const {
  if (!state_) return "unknown";
  if (has(*state_, DroneStateBit::kEmergency)) return "emergency";
  if (demo_) {
    switch (demo_->major_state()) {
      case ControlState::kLanded: return "landed";
      case ControlState::kTakeoff: return "taking off";
      case ControlState::kLanding: return "landing";
      case ControlState::kHovering: return "hovering";
      case ControlState::kFlying: return "flying";
      default: break;
    }
  }
  return has(*state_, DroneStateBit::kFlying) ? "flying" : "landed";
}

void ArdroneVehicle::handle(const Navdata& nd, Timestamp now) {
  ++counters_.navdata_received;
  heard_ = true;
  last_navdata_ = now;
  state_ = nd.drone_state;
  if (nd.demo) {
    demo_ = nd.demo;
    const NavdataDemo& d = *nd.demo;
    pending_.attitude.push_back({now, Vec3(d.psi_mdeg * kMdegToRad, d.theta_mdeg * kMdegToRad, d.phi_mdeg * kMdegToRad), Vec3::Zero()});
    pending_.altitude.push_back({onboard::AltitudeSample::Source::kRangefinder, now, d.altitude_mm / 1000.0});
    pending_.velocity.push_back({now, Vec3(d.vx_mm_s / 1000.0, params_.navdata_vy_sign * d.vy_mm_s / 1000.0, 0.0)});
  }
  if (has(nd.drone_state, DroneStateBit::kLowBattery) && want_flying_) {
    want_flying_ = false;  // land now
    ++counters_.low_battery_landings;
  }
  if (has(nd.drone_state, DroneStateBit::kEmergency)) want_flying_ = false;
}

Status ArdroneVehicle::service(std::chrono::milliseconds wait) {
  std::chrono::milliseconds timeout = wait;
  while (true) {
    Result<std::optional<Datagram>> d = navdata_socket_.receive(timeout);
    if (!d.ok()) return d.error();
    if (!d.value()) break;
    timeout = std::chrono::milliseconds(0);
    if (d.value()->from.host != params_.drone_host) {
      ++counters_.navdata_foreign;
      continue;
    }
    if (std::optional<Navdata> nd = navdata_parser_.feed(d.value()->bytes)) handle(*nd, clock_->now());
  }
  const Timestamp now = clock_->now();
  const bool is_connected = connected();
  if (was_connected_ && !is_connected) ++counters_.link_losses;
  if (was_connected_ != is_connected || heard_) {
    pending_.link = onboard::LinkHealth{now, is_connected, 0.0, state_ && has(*state_, DroneStateBit::kFlying), mode()};
  }
  was_connected_ = is_connected;
  if (!sent_once_ || to_seconds(now - last_send_) >= params_.resend_period_s) return send_due(now);
  return ok_status();
}

Pcmd ArdroneVehicle::compute_pcmd(Timestamp now, double dt_s) {
  Pcmd p;  // flags 0: hover
  if (!setpoint_ || !connected() || !demo_) {
    i_forward_ = i_right_ = 0.0;
    return p;
  }
  if (to_seconds(now - setpoint_received_) > params_.watchdog_s) {
    if (!watchdog_hovering_) ++counters_.watchdog_hovers;
    watchdog_hovering_ = true;
    i_forward_ = i_right_ = 0.0;
    return p;
  }
  watchdog_hovering_ = false;
  const onboard::VelocitySetpoint& sp = *setpoint_;
  Vec3 v = sp.v_m_s;
  if (sp.frame == onboard::VelocityFrame::kWorldNed) {
    const double yaw = demo_->psi_mdeg * kMdegToRad;
    const double c = std::cos(yaw), s = std::sin(yaw);
    v = Vec3(c * sp.v_m_s.x() + s * sp.v_m_s.y(), -s * sp.v_m_s.x() + c * sp.v_m_s.y(), sp.v_m_s.z());
  }
  const double speed = std::hypot(v.x(), v.y());
  if (speed > params_.max_speed_m_s && speed > 0) {
    v.x() *= params_.max_speed_m_s / speed;
    v.y() *= params_.max_speed_m_s / speed;
  }
  const double v_fwd = demo_->vx_mm_s / 1000.0;
  const double v_right = params_.navdata_vy_sign * demo_->vy_mm_s / 1000.0;
  const double e_fwd = v.x() - v_fwd;
  const double e_right = v.y() - v_right;
  // Seed 003 section 3.3.2: u = kp e + ki integral(e); the integral is held while u saturates.
  const double pitch = params_.longitudinal_kp * e_fwd + params_.longitudinal_ki * (i_forward_ + e_fwd * dt_s);
  const double roll = params_.lateral_kp * e_right + params_.lateral_ki * (i_right_ + e_right * dt_s);
  if (std::abs(pitch) < 1.0) i_forward_ += e_fwd * dt_s;
  if (std::abs(roll) < 1.0) i_right_ += e_right * dt_s;
  const double max_yaw = params_.max_yaw_rate_deg_s * std::numbers::pi / 180.0;
  const double yaw_rate = std::clamp(sp.yaw_rate_rad_s, -max_yaw, max_yaw);
  double climb_m_s = -v.z();
  if (sp.altitude_m) climb_m_s = params_.altitude_gain_1_s * (*sp.altitude_m - demo_->altitude_mm / 1000.0);
  p.flags = kPcmdProgressive;
  p.pitch_fraction = clamp_fraction(pitch);
  p.roll_fraction = clamp_fraction(roll);
  p.yaw_rate_fraction = clamp_fraction(yaw_rate / params_.yaw_rate_full_rad_s);  // eq. 3.8 inverse DC gain
  p.vertical_speed_fraction = clamp_fraction(climb_m_s / params_.climb_rate_full_m_s);  // eq. 3.11
  return p;
}

Status ArdroneVehicle::send_due(Timestamp now) {
  const double dt_s = sent_once_ ? std::min(to_seconds(now - last_send_), 0.5) : params_.resend_period_s;
  std::vector<AtCommand> cmds;
  if (state_ && has(*state_, DroneStateBit::kComWatchdogProblem)) cmds.emplace_back(Comwdg{});
  // The navdata handshake (Developer Guide ch. 7): in bootstrap mode the drone waits for the
  // navdata_demo setting; once it raises the command ACK bit, AT*CTRL=5,0 resets it.
  if (state_ && has(*state_, DroneStateBit::kNavdataBootstrap))
    cmds.emplace_back(Config{"general:navdata_demo", params_.navdata_demo ? "TRUE" : "FALSE"});
  if (state_ && has(*state_, DroneStateBit::kCommandAck)) cmds.emplace_back(Ctrl{5, 0});
  if (emergency_toggle_) {
    cmds.emplace_back(Ref{false, true});
    emergency_toggle_ = false;
  } else {
    cmds.emplace_back(Ref{want_flying_, false});
  }
  last_pcmd_ = want_flying_ ? compute_pcmd(now, dt_s) : Pcmd{};
  cmds.emplace_back(last_pcmd_);
  last_send_ = now;
  sent_once_ = true;
  return send_commands(std::move(cmds));
}

onboard::Telemetry ArdroneVehicle::poll_telemetry() {
  ignore_failure(service(), "telemetry is what arrived; a send error shows at the next command");
  onboard::Telemetry out = std::move(pending_);
  pending_ = {};
  return out;
}

onboard::VehicleInfo ArdroneVehicle::info() const {
  return {"AR.Drone 2.0", params_.max_speed_m_s, params_.max_yaw_rate_deg_s, params_.hold_altitude_m};
}

Status ArdroneVehicle::send_velocity(const onboard::VelocitySetpoint& setpoint) {
  setpoint_ = setpoint;
  setpoint_received_ = clock_->now();
  return service();
}

Status ArdroneVehicle::send_gimbal(const onboard::GimbalSetpoint& /*setpoint*/) {
  return make_error(ErrorCode::kUnsupported, "the AR.Drone 2.0 has fixed front and bottom cameras, no gimbal");
}

Status ArdroneVehicle::hold() {
  setpoint_.reset();
  i_forward_ = i_right_ = 0.0;
  return send_due(clock_->now());  // hover at once
}

onboard::CommandResult ArdroneVehicle::arm(bool arm) {
  ignore_failure(service(), "the state read below decides");
  if (!arm) {
    want_flying_ = false;  // land at once, then with every resend
    return send_due(clock_->now()).ok() ? onboard::CommandResult::kAccepted : onboard::CommandResult::kFailed;
  }
  if (!connected()) return onboard::CommandResult::kTimeout;
  if (has(*state_, DroneStateBit::kEmergency) || has(*state_, DroneStateBit::kLowBattery)) return onboard::CommandResult::kDenied;
  want_flying_ = true;
  return send_due(clock_->now()).ok() ? onboard::CommandResult::kAccepted : onboard::CommandResult::kFailed;
}

onboard::CommandResult ArdroneVehicle::set_mode(onboard::FlightMode mode) {
  switch (mode) {
    case onboard::FlightMode::kHold: return hold().ok() ? onboard::CommandResult::kAccepted : onboard::CommandResult::kFailed;
    case onboard::FlightMode::kGuided: return onboard::CommandResult::kAccepted;
    case onboard::FlightMode::kLand: return arm(false);
    case onboard::FlightMode::kReturn: return onboard::CommandResult::kUnsupported;
  }
  return onboard::CommandResult::kUnsupported;
}

Status ArdroneVehicle::flat_trim() {
  if (state_ && has(*state_, DroneStateBit::kFlying))
    return make_error(ErrorCode::kFailedPrecondition, "AT*FTRIM is only for a drone on the ground");
  return send_commands({Ftrim{}});
}

Status ArdroneVehicle::toggle_emergency() {
  emergency_toggle_ = true;
  return send_due(clock_->now());
}

}  // namespace skytrack::ardrone

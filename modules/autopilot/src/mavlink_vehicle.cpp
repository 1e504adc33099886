#include "skytrack/autopilot/mavlink_vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skytrack/autopilot/geodesy.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/mavlink/gen/common.hpp"

namespace skytrack::autopilot {

namespace ml = skytrack::mavlink;
using onboard::CommandResult;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr uint16_t kVelocityYawRateMask = 0x05C7;  // ignore position, acceleration, yaw; use velocity, yaw rate

Duration period(double hz) { return from_seconds(1.0 / hz); }

CommandResult from_mav_result(uint8_t r) {
  switch (r) {
    case ml::MAV_RESULT_ACCEPTED: return CommandResult::kAccepted;
    case ml::MAV_RESULT_TEMPORARILY_REJECTED:
    case ml::MAV_RESULT_DENIED: return CommandResult::kDenied;
    case ml::MAV_RESULT_UNSUPPORTED: return CommandResult::kUnsupported;
    default: return CommandResult::kFailed;
  }
}

// yaw, pitch, roll of the body in NED from MAVLink's quaternion (w, x, y, z; body FRD to NED).
Vec3 ypr_from_quaternion(const std::array<float, 4>& q) {
  const Quat quat(q[0], q[1], q[2], q[3]);
  return ypr_from_rotation(quat.normalized().toRotationMatrix());
}

}  // namespace

void TimeSync::observe(Duration remote_since_boot, Timestamp arrival) {
  const Duration offset = arrival.since_epoch - remote_since_boot;
  if (!valid_ || offset < offset_) offset_ = offset;
  valid_ = true;
}

Timestamp TimeSync::to_local(Duration remote_since_boot) const { return Timestamp{remote_since_boot + offset_}; }

Result<std::unique_ptr<MavlinkVehicle>> MavlinkVehicle::create(const MavlinkVehicleParams& params,
                                                                std::unique_ptr<ml::Transport> transport, const Clock& clock) {
  if (!transport) return make_error(ErrorCode::kInvalidArgument, "MavlinkVehicle: no transport");
  if (params.min_altitude_m >= params.max_altitude_m)
    return make_error(ErrorCode::kInvalidArgument, "MavlinkVehicle: min_altitude_m " + std::to_string(params.min_altitude_m) +
                                                       " must be below max_altitude_m " + std::to_string(params.max_altitude_m));
  if (params.hold_altitude_m < params.min_altitude_m || params.hold_altitude_m > params.max_altitude_m)
    return make_error(ErrorCode::kInvalidArgument, "MavlinkVehicle: hold_altitude_m " + std::to_string(params.hold_altitude_m) +
                                                       " is outside the geofence's altitudes");
  return std::unique_ptr<MavlinkVehicle>(new MavlinkVehicle(params, std::move(transport), clock));
}

MavlinkVehicle::MavlinkVehicle(const MavlinkVehicleParams& params, std::unique_ptr<ml::Transport> transport,
                               const Clock& clock)
    : params_(params),
      transport_(std::move(transport)),
      clock_(&clock),
      encoder_(static_cast<uint8_t>(params.sysid), static_cast<uint8_t>(params.compid)),
      parser_(ml::Dialect::ardupilotmega()),
      autopilot_(params.autopilot) {}

bool MavlinkVehicle::connected() const {
  return heard_ && (clock_->now() - last_heartbeat_rx_) <= from_seconds(params_.heartbeat_timeout_s);
}

bool MavlinkVehicle::may_command() const { return commanding_enabled_ && connected(); }

Status MavlinkVehicle::send_frame(const std::vector<uint8_t>& bytes) {
  // udp:// learns where the autopilot is from its first datagram; before that there is nowhere to send.
  auto st = transport_->send(bytes);
  if (st.ok()) {
    ++counters_.sent;
    if (logger_) logger_(true, bytes);
  }
  return st;
}

Status MavlinkVehicle::service(std::chrono::milliseconds wait) {
  // Everything waiting: the first read may wait, the rest do not (bounded, so a flood cannot hold us).
  Timestamp now = clock_->now();
  for (int k = 0; k < 256; ++k) {
    auto bytes = transport_->receive(k == 0 ? wait : std::chrono::milliseconds(0));
    if (!bytes.ok()) return bytes.error();
    now = clock_->now();
    if (bytes->empty()) break;
    std::vector<ml::Frame> frames;
    parser_.feed(*bytes, frames);
    if (transport_->datagrams()) parser_.flush(frames);
    for (const ml::Frame& f : frames) {
      if (logger_) logger_(false, f.raw);
      handle(f, now);
    }
  }
  // Heartbeat loss: stop commanding until heard again.
  const bool is_connected = connected();
  if (was_connected_ && !is_connected) {
    ++counters_.heartbeat_losses;
    onboard::LinkHealth h;
    h.t = now;
    h.connected = false;
    h.armed = armed_;
    h.mode = mode();
    pending_.link = h;
  }
  was_connected_ = is_connected;
  if (!heartbeat_sent_ || now - last_heartbeat_tx_ >= period(params_.heartbeat_hz)) {
    ml::Heartbeat hb;
    hb.type = ml::MAV_TYPE_ONBOARD_CONTROLLER;
    hb.autopilot = ml::MAV_AUTOPILOT_INVALID;
    hb.system_status = ml::MAV_STATE_ACTIVE;
    hb.mavlink_version = 3;
    // Before the autopilot spoke (udp://) there may be nowhere to send: not an error.
    if (send_message(hb).ok()) {
      last_heartbeat_tx_ = now;
      heartbeat_sent_ = true;
    }
  }
  if (autopilot_known() && !telemetry_requested_ && is_connected) request_telemetry();
  if (setpoint_ && may_command() && (!setpoint_sent_ || now - last_setpoint_tx_ >= period(params_.setpoint_hz))) {
    if (auto st = send_setpoint_now(now); !st.ok()) return st;
  }
  return {};
}

bool MavlinkVehicle::handle_operator_command(const ml::Frame& f, Timestamp now) {
  if (f.msgid != ml::CommandLong::kId) return false;
  const auto c = f.as<ml::CommandLong>();
  if (c.command != ml::MAV_CMD_CAMERA_TRACK_RECTANGLE && c.command != ml::MAV_CMD_CAMERA_STOP_TRACKING) return false;
  if ((c.target_system != 0 && c.target_system != params_.sysid) ||
      (c.target_component != 0 && c.target_component != params_.compid))
    return false;
  TrackRequest r;
  r.t_received = now;
  r.from_sysid = f.sysid;
  r.from_compid = f.compid;
  r.stop = c.command == ml::MAV_CMD_CAMERA_STOP_TRACKING;
  r.x0 = c.param1;
  r.y0 = c.param2;
  r.x1 = c.param3;
  r.y1 = c.param4;
  const auto inside = [](double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; };
  const bool valid = r.stop || (inside(r.x0) && inside(r.y0) && inside(r.x1) && inside(r.y1) && r.x1 > r.x0 && r.y1 > r.y0);
  r.command = c.command;
  ml::CommandAck a;
  a.command = c.command;
  a.result = !valid ? ml::MAV_RESULT_DENIED : r.stop ? ml::MAV_RESULT_ACCEPTED : ml::MAV_RESULT_IN_PROGRESS;
  a.target_system = f.sysid;
  a.target_component = f.compid;
  (void)send_message(a);
  if (valid) {
    track_request_ = r;
    ++counters_.track_requests;
  } else {
    ++counters_.track_requests_denied;
  }
  return true;
}

Status MavlinkVehicle::answer_track_request(const TrackRequest& request, uint8_t mav_result) {
  ml::CommandAck a;
  a.command = request.command;
  a.result = mav_result;
  a.progress = 100;
  a.target_system = request.from_sysid;
  a.target_component = request.from_compid;
  return send_message(a);
}

void MavlinkVehicle::handle(const ml::Frame& f, Timestamp now) {
  if (handle_operator_command(f, now)) return;
  if (f.msgid == ml::Heartbeat::kId && target_sysid_ == 0) {
    const auto hb = f.as<ml::Heartbeat>();
    const Autopilot a = autopilot_from_heartbeat(hb.autopilot);
    const bool is_autopilot = hb.autopilot != ml::MAV_AUTOPILOT_INVALID && hb.type != ml::MAV_TYPE_GCS &&
                              hb.type != ml::MAV_TYPE_GIMBAL && hb.type != ml::MAV_TYPE_ONBOARD_CONTROLLER;
    if (is_autopilot && (params_.autopilot == Autopilot::kUnknown || params_.autopilot == a)) {
      target_sysid_ = f.sysid;
      target_compid_ = f.compid;
      if (params_.autopilot == Autopilot::kUnknown) autopilot_ = a;
    }
  }
  if (target_sysid_ == 0 || f.sysid != target_sysid_) {
    ++counters_.foreign;
    return;
  }
  // A gimbal device or manager of the same system may speak from its own component.
  const bool from_autopilot = f.compid == target_compid_;
  if (!from_autopilot && f.msgid != ml::GimbalDeviceAttitudeStatus::kId && f.msgid != ml::GimbalManagerStatus::kId) {
    ++counters_.foreign;
    return;
  }
  ++counters_.received;
  switch (f.msgid) {
    case ml::Heartbeat::kId: {
      const auto hb = f.as<ml::Heartbeat>();
      heard_ = true;
      last_heartbeat_rx_ = now;
      armed_ = (hb.base_mode & ml::MAV_MODE_FLAG_SAFETY_ARMED) != 0;
      custom_mode_ = hb.custom_mode;
      // The vehicle already armed and in its guided mode: the operator handed it to us.
      if (armed_ && is_guided(autopilot_, custom_mode_)) commanding_enabled_ = true;
      onboard::LinkHealth h;
      h.t = now;
      h.connected = true;
      h.armed = armed_;
      h.mode = mode();
      const auto* s = parser_.sender(f.sysid, f.compid);
      if (s != nullptr && s->frames + s->lost > 0)
        h.packet_loss_fraction = static_cast<double>(s->lost) / static_cast<double>(s->frames + s->lost);
      pending_.link = h;
      break;
    }
    case ml::CommandAck::kId: {
      const auto ack = f.as<ml::CommandAck>();
      acks_.push_back({ack.command, ack.result});
      if (acks_.size() > 32) acks_.pop_front();
      break;
    }
    case ml::AttitudeQuaternion::kId: {
      const auto m = f.as<ml::AttitudeQuaternion>();
      const Duration remote = std::chrono::milliseconds(m.time_boot_ms);
      time_sync_.observe(remote, now);
      onboard::AttitudeSample a;
      a.t = time_sync_.to_local(remote);
      a.ypr_rad = ypr_from_quaternion({m.q1, m.q2, m.q3, m.q4});
      a.omega_body_rad_s = Vec3(m.rollspeed, m.pitchspeed, m.yawspeed);
      yaw_rad_ = a.ypr_rad.x();
      pending_.attitude.push_back(a);
      break;
    }
    case ml::LocalPositionNed::kId: {
      const auto m = f.as<ml::LocalPositionNed>();
      const Duration remote = std::chrono::milliseconds(m.time_boot_ms);
      time_sync_.observe(remote, now);
      onboard::PositionSample p;
      p.t = time_sync_.to_local(remote);
      p.p_world_m = Vec3(m.x, m.y, m.z);
      p.v_world_m_s = Vec3(m.vx, m.vy, m.vz);
      p_world_m_ = p.p_world_m;
      pending_.position.push_back(p);
      const double home_z = home_ ? home_->p_world_m.z() : 0.0;
      altitude_m_ = home_z - m.z;
      onboard::AltitudeSample alt;
      alt.t = p.t;
      alt.source = onboard::AltitudeSample::Source::kBarometer;
      alt.altitude_m = *altitude_m_;
      pending_.altitude.push_back(alt);
      break;
    }
    case ml::HomePosition::kId: {
      const auto m = f.as<ml::HomePosition>();
      onboard::HomePosition h;
      h.t = now;
      h.p_world_m = Vec3(m.x, m.y, m.z);
      home_ = h;
      home_lat_lon_alt_ = Vec3(m.latitude * 1e-7, m.longitude * 1e-7, m.altitude * 1e-3);
      pending_.home = h;
      break;
    }
    case ml::GimbalManagerStatus::kId:
      gimbal_manager_ = true;
      break;
    case ml::GimbalDeviceAttitudeStatus::kId: {
      const auto m = f.as<ml::GimbalDeviceAttitudeStatus>();
      const Duration remote = std::chrono::milliseconds(m.time_boot_ms);
      onboard::GimbalSample g;
      g.t = time_sync_.valid() ? time_sync_.to_local(remote) : now;
      const Vec3 ypr = ypr_from_quaternion(m.q);
      g.yaw_rad = ypr.x();
      // With the yaw-in-earth-frame flag the attitude is absolute; our convention is relative to the heading.
      if ((m.flags & ml::GIMBAL_DEVICE_FLAGS_YAW_IN_EARTH_FRAME) != 0) g.yaw_rad = std::remainder(ypr.x() - yaw_rad_, 2 * M_PI);
      g.pitch_rad = ypr.y();
      pending_.gimbal.push_back(g);
      break;
    }
    default:
      break;
  }
}

void MavlinkVehicle::request_telemetry() {
  telemetry_requested_ = true;
  const double fast_us = 1e6 / params_.telemetry_hz;
  struct Request {
    uint32_t id;
    double interval_us;
  };
  const Request requests[] = {
      {ml::AttitudeQuaternion::kId, fast_us},  {ml::LocalPositionNed::kId, fast_us},
      {ml::GlobalPositionInt::kId, 1e6 / 10},  {ml::HomePosition::kId, 1e6},
      {ml::ExtendedSysState::kId, 1e6},        {ml::SysStatus::kId, 1e6},
      {ml::GimbalDeviceAttitudeStatus::kId, fast_us},
  };
  // Fire and forget: an autopilot that refuses one still sends the others, and the answer would stall
  // the start; the acks are collected like any other.
  for (const Request& r : requests) {
    ml::CommandLong c;
    c.target_system = target_sysid_;
    c.target_component = target_compid_;
    c.command = ml::MAV_CMD_SET_MESSAGE_INTERVAL;
    c.param1 = static_cast<float>(r.id);
    c.param2 = static_cast<float>(r.interval_us);
    (void)send_message(c);
  }
}

bool MavlinkVehicle::wait_for_autopilot(Duration timeout) {
  const Timestamp until = clock_->now() + timeout;
  while (!connected()) {
    if (clock_->now() >= until) return false;
    if (!service(std::chrono::milliseconds(20)).ok()) return false;
  }
  return true;
}

onboard::Telemetry MavlinkVehicle::poll_telemetry() {
  (void)service();
  onboard::Telemetry out = std::move(pending_);
  pending_ = {};
  return out;
}

onboard::VehicleInfo MavlinkVehicle::info() const {
  onboard::VehicleInfo i;
  i.name = std::string(to_string(autopilot_)) + " over MAVLink";
  i.max_speed_m_s = params_.max_speed_m_s;
  i.max_yaw_rate_deg_s = params_.max_yaw_rate_deg_s;
  i.hold_altitude_m = params_.hold_altitude_m;
  return i;
}

Status MavlinkVehicle::send_velocity(const onboard::VelocitySetpoint& setpoint) {
  setpoint_ = setpoint;
  setpoint_received_ = clock_->now();
  if (!may_command()) {
    ++counters_.setpoints_gated;
    return service();
  }
  if (auto st = send_setpoint_now(clock_->now()); !st.ok()) return st;
  return service();
}

Status MavlinkVehicle::send_setpoint_now(Timestamp now) {
  if (!setpoint_) return {};
  Vec3 v = setpoint_->v_m_s;
  double yaw_rate = setpoint_->yaw_rate_rad_s;
  if (setpoint_->frame == onboard::VelocityFrame::kHeading) {
    const double c = std::cos(yaw_rad_);
    const double s = std::sin(yaw_rad_);
    v = Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
  }
  if (setpoint_->altitude_m) {
    const double err = *setpoint_->altitude_m - altitude_m_.value_or(*setpoint_->altitude_m);
    v.z() = -params_.altitude_gain_1_s * err;  // NED: climbing is negative z
  }
  // Watchdog: a pipeline that stopped sending set-points stops the vehicle.
  if (now - setpoint_received_ > from_seconds(params_.watchdog_s)) {
    v = Vec3::Zero();
    yaw_rate = 0.0;
    ++counters_.watchdog_stops;
  }
  // Limits, then the geofence.
  const double h = std::hypot(v.x(), v.y());
  if (h > params_.max_speed_m_s) v.head<2>() *= params_.max_speed_m_s / h;
  v.z() = std::clamp(v.z(), -params_.max_vertical_speed_m_s, params_.max_vertical_speed_m_s);
  const double max_yaw_rate = params_.max_yaw_rate_deg_s * kDeg;
  yaw_rate = std::clamp(yaw_rate, -max_yaw_rate, max_yaw_rate);
  bool clamped = false;
  if (p_world_m_) {
    const Vec3 home = home_ ? home_->p_world_m : Vec3::Zero();
    const Eigen::Vector2d r = (*p_world_m_ - home).head<2>();
    if (r.norm() >= params_.max_distance_m) {
      const Eigen::Vector2d out = r.normalized();
      const double outward = v.head<2>().dot(out);
      if (outward > 0) {
        v.head<2>() -= outward * out;
        clamped = true;
      }
    }
  }
  if (altitude_m_) {
    if (*altitude_m_ <= params_.min_altitude_m && v.z() > 0) {
      v.z() = 0;
      clamped = true;
    }
    if (*altitude_m_ >= params_.max_altitude_m && v.z() < 0) {
      v.z() = 0;
      clamped = true;
    }
  }
  if (clamped) ++counters_.geofence_clamps;
  ml::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = static_cast<uint32_t>(now.ns() / 1000000);
  sp.target_system = target_sysid_;
  sp.target_component = target_compid_;
  sp.coordinate_frame = ml::MAV_FRAME_LOCAL_NED;
  sp.type_mask = kVelocityYawRateMask;
  sp.vx = static_cast<float>(v.x());
  sp.vy = static_cast<float>(v.y());
  sp.vz = static_cast<float>(v.z());
  sp.yaw_rate = static_cast<float>(yaw_rate);
  auto st = send_message(sp);
  if (st.ok()) {
    ++counters_.setpoints_sent;
    last_setpoint_tx_ = now;
    setpoint_sent_ = true;
  }
  return st;
}

Status MavlinkVehicle::send_gimbal(const onboard::GimbalSetpoint& setpoint) {
  if (!may_command()) return service();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (gimbal_manager_) {
    ml::GimbalManagerSetPitchyaw g;
    g.target_system = target_sysid_;
    g.target_component = target_compid_;
    g.gimbal_device_id = 0;  // all gimbals
    g.flags = 0;             // yaw relative to the vehicle's heading
    g.pitch = setpoint.pitch_rad ? static_cast<float>(*setpoint.pitch_rad) : nan;
    g.yaw = setpoint.yaw_rad ? static_cast<float>(*setpoint.yaw_rad) : nan;
    g.pitch_rate = setpoint.pitch_rad ? nan : static_cast<float>(setpoint.pitch_rate_rad_s);
    g.yaw_rate = setpoint.yaw_rad ? nan : static_cast<float>(setpoint.yaw_rate_rad_s);
    if (auto st = send_message(g); !st.ok()) return st;
    return service();
  }
  // MAV_CMD_DO_MOUNT_CONTROL takes angles (degrees): integrate rates from the last call.
  const double dt = 1.0 / params_.setpoint_hz;
  mount_pitch_rad_ = setpoint.pitch_rad.value_or(mount_pitch_rad_ + setpoint.pitch_rate_rad_s * dt);
  mount_yaw_rad_ = setpoint.yaw_rad.value_or(mount_yaw_rad_ + setpoint.yaw_rate_rad_s * dt);
  ml::CommandLong c;
  c.target_system = target_sysid_;
  c.target_component = target_compid_;
  c.command = ml::MAV_CMD_DO_MOUNT_CONTROL;
  c.param1 = static_cast<float>(mount_pitch_rad_ / kDeg);
  c.param3 = static_cast<float>(mount_yaw_rad_ / kDeg);
  c.param7 = static_cast<float>(ml::MAV_MOUNT_MODE_MAVLINK_TARGETING);
  if (auto st = send_message(c); !st.ok()) return st;
  return service();
}

Status MavlinkVehicle::hold() {
  onboard::VelocitySetpoint zero;
  zero.t = clock_->now();
  zero.altitude_m = altitude_m_;
  return send_velocity(zero);
}

CommandResult MavlinkVehicle::command(uint16_t cmd, float p1, float p2, float p3, float p4, float p5, float p6, float p7) {
  if (!autopilot_known() || !connected()) return CommandResult::kFailed;
  acks_.clear();
  for (int attempt = 0; attempt <= params_.command_retries; ++attempt) {
    ml::CommandLong c;
    c.target_system = target_sysid_;
    c.target_component = target_compid_;
    c.command = cmd;
    c.confirmation = static_cast<uint8_t>(attempt);
    c.param1 = p1;
    c.param2 = p2;
    c.param3 = p3;
    c.param4 = p4;
    c.param5 = p5;
    c.param6 = p6;
    c.param7 = p7;
    if (!send_message(c).ok()) return CommandResult::kFailed;
    Timestamp until = clock_->now() + from_seconds(params_.command_timeout_s);
    while (clock_->now() < until) {
      if (!service(std::chrono::milliseconds(10)).ok()) return CommandResult::kFailed;
      while (!acks_.empty()) {
        const Ack a = acks_.front();
        acks_.pop_front();
        if (a.command != cmd) continue;
        if (a.result == ml::MAV_RESULT_IN_PROGRESS) {
          until = clock_->now() + from_seconds(params_.command_timeout_s);  // still working on it
          continue;
        }
        return from_mav_result(a.result);
      }
    }
  }
  return CommandResult::kTimeout;
}

CommandResult MavlinkVehicle::arm(bool arm) {
  const CommandResult r = command(ml::MAV_CMD_COMPONENT_ARM_DISARM, arm ? 1.0F : 0.0F);
  if (r == CommandResult::kAccepted) {
    commanding_enabled_ = arm;  // the operator's explicit arm hands the vehicle to the runner
    armed_ = arm;
  }
  return r;
}

CommandResult MavlinkVehicle::set_mode(onboard::FlightMode mode) {
  const auto custom = custom_mode_for(autopilot_, mode);
  if (!custom) return CommandResult::kUnsupported;
  if (mode == onboard::FlightMode::kGuided && !commanding_enabled_) return CommandResult::kDenied;
  if (mode == onboard::FlightMode::kGuided && autopilot_ == Autopilot::kPx4) {
    // PX4 accepts OFFBOARD only while set-points stream: send a few zero ones first.
    onboard::VelocitySetpoint zero;
    zero.t = clock_->now();
    zero.altitude_m = altitude_m_;
    if (!setpoint_) setpoint_ = zero;
    setpoint_received_ = clock_->now();
    for (int k = 0; k < 5; ++k) {
      (void)send_setpoint_now(clock_->now());
      (void)service(std::chrono::milliseconds(static_cast<int>(1000.0 / params_.setpoint_hz)));
    }
  }
  const SetModeParams p = set_mode_params(autopilot_, *custom);
  return command(ml::MAV_CMD_DO_SET_MODE, static_cast<float>(ml::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), p.param2, p.param3);
}

CommandResult MavlinkVehicle::release() {
  const bool was = commanding_enabled_;
  commanding_enabled_ = false;
  setpoint_.reset();
  if (!was && !is_guided(autopilot_, custom_mode_)) return CommandResult::kAccepted;  // we never had it
  const auto custom = custom_mode_for(autopilot_, onboard::FlightMode::kHold);
  if (!custom) return CommandResult::kUnsupported;
  const SetModeParams p = set_mode_params(autopilot_, *custom);
  return command(ml::MAV_CMD_DO_SET_MODE, static_cast<float>(ml::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), p.param2, p.param3);
}

Status MavlinkVehicle::send_target(Timestamp t, const Vec3& p_world_m, const Vec3& v_world_m_s) {
  if (!may_command()) return {};
  ml::FollowTarget ft;
  ft.timestamp = static_cast<uint64_t>(t.ns() / 1000000);
  ft.est_capabilities = 1 | 2;  // position, velocity
  if (home_ && home_lat_lon_alt_) {
    const Vec3 g = lat_lon_alt_from_ned(*home_lat_lon_alt_, p_world_m - home_->p_world_m);
    ft.lat = static_cast<int32_t>(std::lround(g.x() * 1e7));
    ft.lon = static_cast<int32_t>(std::lround(g.y() * 1e7));
    ft.alt = static_cast<float>(g.z());
  } else {
    ft.est_capabilities = 2;  // no position without a home to place it
  }
  ft.vel = {static_cast<float>(v_world_m_s.x()), static_cast<float>(v_world_m_s.y()), static_cast<float>(v_world_m_s.z())};
  ft.attitude_q = {1.0F, 0.0F, 0.0F, 0.0F};
  return send_message(ft);
}

}  // namespace skytrack::autopilot

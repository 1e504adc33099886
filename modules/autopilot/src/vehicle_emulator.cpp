#include "skytrack/autopilot/vehicle_emulator.hpp"

#include <cmath>

#include "skytrack/autopilot/geodesy.hpp"
#include "skytrack/mavlink/gen/common.hpp"

namespace skytrack::autopilot {

namespace ml = skytrack::mavlink;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr uint16_t kIgnoreVelocity = 8 | 16 | 32;
constexpr uint16_t kIgnoreYawRate = 2048;

std::array<float, 4> quaternion_from_ypr(const Vec3& ypr) {
  const Quat q(rotation_from_ypr(ypr.x(), ypr.y(), ypr.z()));
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}

uint32_t boot_ms(Timestamp now, Timestamp boot) { return static_cast<uint32_t>((now - boot).count() / 1000000); }

}  // namespace

VehicleEmulator::VehicleEmulator(const EmulatorParams& params)
    : params_(params), encoder_(static_cast<uint8_t>(params.sysid), static_cast<uint8_t>(params.compid)) {
  // Boot modes: PX4 starts in POSCTL-like manual control (here AUTO.LOITER on the ground), ArduCopter
  // in STABILIZE.
  custom_mode_ = params.personality == Autopilot::kPx4 ? *custom_mode_for(Autopilot::kPx4, onboard::FlightMode::kHold) : 0;
  // What PX4 and ArduPilot stream unasked on a companion link is configuration; here only the heartbeat
  // and the gimbal manager's status until the companion asks.
  intervals_[ml::GimbalManagerStatus::kId] = std::chrono::seconds(1);
}

void VehicleEmulator::set_custom_mode(uint32_t mode) { custom_mode_ = mode; }

void VehicleEmulator::ack(uint16_t command, uint8_t result) {
  ml::CommandAck a;
  a.command = command;
  a.result = result;
  a.target_system = companion_sysid_;
  a.target_component = companion_compid_;
  queue(a);
}

void VehicleEmulator::receive(const ml::Frame& f, Timestamp now) {
  switch (f.msgid) {
    case ml::CommandLong::kId: {
      companion_sysid_ = f.sysid;
      companion_compid_ = f.compid;
      handle_command(f, now);
      break;
    }
    case ml::SetPositionTargetLocalNed::kId: {
      const auto sp = f.as<ml::SetPositionTargetLocalNed>();
      if (sp.target_system != 0 && sp.target_system != params_.sysid) break;
      have_setpoint_ = true;
      last_setpoint_ = now;
      if (sp.coordinate_frame != ml::MAV_FRAME_LOCAL_NED || (sp.type_mask & kIgnoreVelocity) != 0) break;
      if (!armed_) break;
      const bool guided = is_guided(params_.personality, custom_mode_);
      if (!guided) break;
      command_.kind = EmulatorCommand::Kind::kVelocity;
      command_.v_ned_m_s = Vec3(sp.vx, sp.vy, sp.vz);
      command_.yaw_rate_rad_s = (sp.type_mask & kIgnoreYawRate) != 0 ? 0.0 : sp.yaw_rate;
      break;
    }
    case ml::GimbalManagerSetPitchyaw::kId: {
      const auto g = f.as<ml::GimbalManagerSetPitchyaw>();
      command_.gimbal_pitch_rad = std::isnan(g.pitch) ? std::nullopt : std::optional<double>(g.pitch);
      command_.gimbal_yaw_rad = std::isnan(g.yaw) ? std::nullopt : std::optional<double>(g.yaw);
      command_.gimbal_pitch_rate_rad_s = std::isnan(g.pitch_rate) ? 0.0 : g.pitch_rate;
      command_.gimbal_yaw_rate_rad_s = std::isnan(g.yaw_rate) ? 0.0 : g.yaw_rate;
      break;
    }
    default:
      break;
  }
}

void VehicleEmulator::handle_command(const ml::Frame& f, Timestamp now) {
  const auto c = f.as<ml::CommandLong>();
  if (c.target_system != 0 && c.target_system != params_.sysid) return;
  switch (c.command) {
    case ml::MAV_CMD_COMPONENT_ARM_DISARM: {
      const bool arm = c.param1 > 0.5F;
      if (arm && !position_valid_) {
        ack(c.command, ml::MAV_RESULT_DENIED);  // pre-arm check: no position estimate
        return;
      }
      armed_ = arm;
      if (!arm) command_.kind = EmulatorCommand::Kind::kIdle;
      else if (command_.kind == EmulatorCommand::Kind::kIdle) command_.kind = EmulatorCommand::Kind::kHold;
      ack(c.command, ml::MAV_RESULT_ACCEPTED);
      return;
    }
    case ml::MAV_CMD_DO_SET_MODE: {
      uint32_t mode = 0;
      if (params_.personality == Autopilot::kPx4) {
        mode = (static_cast<uint32_t>(c.param2) << 16) | (static_cast<uint32_t>(c.param3) << 24);
        const bool offboard = is_guided(Autopilot::kPx4, mode);
        // PX4 switches to OFFBOARD only while set-points arrive.
        if (offboard && (!have_setpoint_ || now - last_setpoint_ > from_seconds(params_.offboard_loss_s))) {
          ack(c.command, ml::MAV_RESULT_DENIED);
          return;
        }
      } else {
        mode = static_cast<uint32_t>(c.param2);
      }
      set_custom_mode(mode);
      if (!is_guided(params_.personality, mode) && armed_) {
        command_.kind = EmulatorCommand::Kind::kHold;
        command_.v_ned_m_s = Vec3::Zero();
        command_.yaw_rate_rad_s = 0.0;
      }
      ack(c.command, ml::MAV_RESULT_ACCEPTED);
      return;
    }
    case ml::MAV_CMD_SET_MESSAGE_INTERVAL: {
      const auto id = static_cast<uint32_t>(c.param1);
      if (c.param2 < 0) {
        intervals_.erase(id);
      } else if (c.param2 > 0) {
        intervals_[id] = std::chrono::microseconds(static_cast<int64_t>(c.param2));
      }
      ack(c.command, ml::MAV_RESULT_ACCEPTED);
      return;
    }
    case ml::MAV_CMD_REQUEST_MESSAGE:
      requested_once_.push_back(static_cast<uint32_t>(c.param1));
      ack(c.command, ml::MAV_RESULT_ACCEPTED);
      return;
    case ml::MAV_CMD_DO_MOUNT_CONTROL:
      command_.gimbal_pitch_rad = c.param1 * kDeg;
      command_.gimbal_yaw_rad = c.param3 * kDeg;
      ack(c.command, ml::MAV_RESULT_ACCEPTED);
      return;
    default:
      ack(c.command, ml::MAV_RESULT_UNSUPPORTED);
      return;
  }
}

void VehicleEmulator::send_telemetry(uint32_t id, const EmulatedVehicleState& s, Timestamp now) {
  const uint32_t ms = boot_ms(now, boot_);
  switch (id) {
    case ml::AttitudeQuaternion::kId: {
      ml::AttitudeQuaternion a;
      a.time_boot_ms = ms;
      const auto q = quaternion_from_ypr(s.ypr_rad);
      a.q1 = q[0];
      a.q2 = q[1];
      a.q3 = q[2];
      a.q4 = q[3];
      a.rollspeed = static_cast<float>(s.omega_body_rad_s.x());
      a.pitchspeed = static_cast<float>(s.omega_body_rad_s.y());
      a.yawspeed = static_cast<float>(s.omega_body_rad_s.z());
      queue(a);
      break;
    }
    case ml::LocalPositionNed::kId: {
      ml::LocalPositionNed p;
      p.time_boot_ms = ms;
      p.x = static_cast<float>(s.p_ned_m.x());
      p.y = static_cast<float>(s.p_ned_m.y());
      p.z = static_cast<float>(s.p_ned_m.z());
      p.vx = static_cast<float>(s.v_ned_m_s.x());
      p.vy = static_cast<float>(s.v_ned_m_s.y());
      p.vz = static_cast<float>(s.v_ned_m_s.z());
      queue(p);
      break;
    }
    case ml::GlobalPositionInt::kId: {
      ml::GlobalPositionInt g;
      g.time_boot_ms = ms;
      const Vec3 p = lat_lon_alt_from_ned(Vec3(params_.home_lat_deg, params_.home_lon_deg, params_.home_alt_m), s.p_ned_m);
      g.lat = static_cast<int32_t>(std::lround(p.x() * 1e7));
      g.lon = static_cast<int32_t>(std::lround(p.y() * 1e7));
      g.alt = static_cast<int32_t>(std::lround(p.z() * 1000));
      g.relative_alt = static_cast<int32_t>(std::lround(-s.p_ned_m.z() * 1000));
      g.vx = static_cast<int16_t>(std::lround(s.v_ned_m_s.x() * 100));
      g.vy = static_cast<int16_t>(std::lround(s.v_ned_m_s.y() * 100));
      g.vz = static_cast<int16_t>(std::lround(s.v_ned_m_s.z() * 100));
      g.hdg = static_cast<uint16_t>(std::lround(std::fmod(std::fmod(s.ypr_rad.x() / kDeg, 360.0) + 360.0, 360.0) * 100));
      queue(g);
      break;
    }
    case ml::HomePosition::kId: {
      ml::HomePosition h;
      h.latitude = static_cast<int32_t>(std::lround(params_.home_lat_deg * 1e7));
      h.longitude = static_cast<int32_t>(std::lround(params_.home_lon_deg * 1e7));
      h.altitude = static_cast<int32_t>(std::lround(params_.home_alt_m * 1000));
      h.q = {1.0F, 0.0F, 0.0F, 0.0F};
      queue(h);
      break;
    }
    case ml::ExtendedSysState::kId: {
      ml::ExtendedSysState e;
      e.vtol_state = ml::MAV_VTOL_STATE_MC;
      e.landed_state = s.landed ? ml::MAV_LANDED_STATE_ON_GROUND : ml::MAV_LANDED_STATE_IN_AIR;
      queue(e);
      break;
    }
    case ml::SysStatus::kId: {
      ml::SysStatus st;
      st.voltage_battery = 16200;
      st.battery_remaining = 80;
      st.current_battery = -1;
      queue(st);
      break;
    }
    case ml::GimbalManagerStatus::kId: {
      ml::GimbalManagerStatus g;
      g.time_boot_ms = ms;
      g.gimbal_device_id = 154;  // MAV_COMP_ID_GIMBAL: a gimbal device of this system
      queue(g);
      break;
    }
    case ml::GimbalDeviceAttitudeStatus::kId: {
      ml::GimbalDeviceAttitudeStatus g;
      g.time_boot_ms = ms;
      g.q = quaternion_from_ypr(Vec3(s.gimbal_yaw_rad, s.gimbal_pitch_rad, 0.0));
      g.angular_velocity_x = g.angular_velocity_y = g.angular_velocity_z = std::numeric_limits<float>::quiet_NaN();
      queue(g);
      break;
    }
    default:
      break;
  }
}

std::vector<std::vector<uint8_t>> VehicleEmulator::step(Timestamp now, const EmulatedVehicleState& state) {
  if (!booted_) {
    boot_ = now;
    booted_ = true;
  }
  position_valid_ = state.position_valid;
  // Failsafes on set-point loss.
  if (armed_ && is_guided(params_.personality, custom_mode_) && have_setpoint_) {
    const Duration since = now - last_setpoint_;
    if (params_.personality == Autopilot::kPx4 && since > from_seconds(params_.offboard_loss_s)) {
      set_custom_mode(*custom_mode_for(Autopilot::kPx4, onboard::FlightMode::kHold));  // COM_OBL_ACT: hold
      command_.kind = EmulatorCommand::Kind::kHold;
      command_.v_ned_m_s = Vec3::Zero();
      command_.yaw_rate_rad_s = 0.0;
      ++failsafes_;
    } else if (params_.personality == Autopilot::kArduPilot && since > from_seconds(params_.guided_timeout_s) &&
               command_.kind == EmulatorCommand::Kind::kVelocity) {
      command_.kind = EmulatorCommand::Kind::kHold;  // GUIDED: velocity commands time out, the copter stops
      command_.v_ned_m_s = Vec3::Zero();
      command_.yaw_rate_rad_s = 0.0;
      ++failsafes_;
    }
  }
  if (!heartbeat_sent_ || now - last_heartbeat_ >= std::chrono::seconds(1)) {
    ml::Heartbeat hb;
    hb.type = ml::MAV_TYPE_QUADROTOR;
    hb.autopilot = params_.personality == Autopilot::kPx4 ? ml::MAV_AUTOPILOT_PX4 : ml::MAV_AUTOPILOT_ARDUPILOTMEGA;
    hb.base_mode = static_cast<uint8_t>(ml::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (armed_ ? static_cast<uint32_t>(ml::MAV_MODE_FLAG_SAFETY_ARMED) : 0U));
    hb.custom_mode = custom_mode_;
    hb.system_status = armed_ ? ml::MAV_STATE_ACTIVE : ml::MAV_STATE_STANDBY;
    hb.mavlink_version = 3;
    queue(hb);
    last_heartbeat_ = now;
    heartbeat_sent_ = true;
  }
  for (const auto& [id, interval] : intervals_) {
    auto it = last_sent_.find(id);
    if (it == last_sent_.end() || now - it->second >= interval) {
      send_telemetry(id, state, now);
      last_sent_[id] = now;
    }
  }
  for (uint32_t id : requested_once_) send_telemetry(id, state, now);
  requested_once_.clear();
  return std::exchange(out_, {});
}

}  // namespace skytrack::autopilot

#pragma once
// The vehicle side of MAVLink: an autopilot emulator that lets any vehicle model (the simulator's, a
// kinematic stand-in) be flown over the real protocol, the way PX4's SITL is (issue 13 item 4). It
// behaves like PX4 or, with personality = kArduPilot, like ArduCopter, in what a companion computer
// sees:
//   - HEARTBEAT at 1 Hz with the autopilot's type, base mode (armed flag) and custom mode;
//   - arming (MAV_CMD_COMPONENT_ARM_DISARM) refused without a valid position (a pre-arm check);
//   - PX4: OFFBOARD accepted only while set-points stream (one within offboard_loss_s), and the
//     offboard-loss failsafe: no set-point for offboard_loss_s (COM_OF_LOSS_T, 1 s) switches to
//     AUTO.LOITER (hold);
//   - ArduPilot: GUIDED velocity set-points time out after guided_timeout_s (3 s): the vehicle stops;
//   - MAV_CMD_SET_MESSAGE_INTERVAL honoured for the telemetry it can send; MAV_CMD_REQUEST_MESSAGE;
//   - a gimbal manager (GIMBAL_MANAGER_STATUS, GIMBAL_MANAGER_SET_PITCHYAW, GIMBAL_DEVICE_ATTITUDE_STATUS)
//     and MAV_CMD_DO_MOUNT_CONTROL;
//   - every command answered with COMMAND_ACK; unknown commands MAV_RESULT_UNSUPPORTED.
// Pure: frames and the vehicle's state in, frames and the command to fly out; the caller keeps time.

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "skytrack/autopilot/modes.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/mavlink/codec.hpp"

namespace skytrack::autopilot {

struct EmulatorParams {
  Autopilot personality = Autopilot::kPx4;
  int sysid = 1;
  int compid = 1;
  double offboard_loss_s = 1.0;      // PX4 COM_OF_LOSS_T default
  double guided_timeout_s = 3.0;     // ArduCopter's GUIDED velocity command time-out
  double home_lat_deg = 47.397742;   // where the local frame's origin is on the globe (PX4 SITL's default)
  double home_lon_deg = 8.545594;
  double home_alt_m = 488.0;
  template <class V>
  void visit(V& v) {
    v.choice("personality", personality, {{"px4", Autopilot::kPx4}, {"ardupilot", Autopilot::kArduPilot}});
    v.field("sysid", sysid, 1, 255);
    v.field("compid", compid, 1, 255);
    v.field("offboard_loss_s", offboard_loss_s, 0.1, 60.0);
    v.field("guided_timeout_s", guided_timeout_s, 0.1, 60.0);
    v.field("home_lat_deg", home_lat_deg, -90.0, 90.0);
    v.field("home_lon_deg", home_lon_deg, -180.0, 180.0);
    v.field("home_alt_m", home_alt_m, -1000.0, 10000.0);
  }
};

// The vehicle as the emulator reports it (from the simulator's truth or sensors).
struct EmulatedVehicleState {
  Timestamp t;
  Vec3 p_ned_m = Vec3::Zero();       // local NED, origin at home
  Vec3 v_ned_m_s = Vec3::Zero();
  Vec3 ypr_rad = Vec3::Zero();
  Vec3 omega_body_rad_s = Vec3::Zero();
  bool position_valid = true;
  bool landed = false;
  double gimbal_yaw_rad = 0.0;       // relative to the heading
  double gimbal_pitch_rad = 0.0;
};

// What the vehicle should fly now.
struct EmulatorCommand {
  enum class Kind { kIdle, kHold, kVelocity } kind = Kind::kIdle;  // idle: disarmed
  Vec3 v_ned_m_s = Vec3::Zero();
  double yaw_rate_rad_s = 0.0;
  // Gimbal: angles when set, else rates.
  std::optional<double> gimbal_pitch_rad;
  std::optional<double> gimbal_yaw_rad;
  double gimbal_pitch_rate_rad_s = 0.0;
  double gimbal_yaw_rate_rad_s = 0.0;
};

class VehicleEmulator {
 public:
  explicit VehicleEmulator(const EmulatorParams& params = {});

  // A frame from the companion (other systems' frames are ignored).
  void receive(const mavlink::Frame& frame, Timestamp now);
  // The frames due at `now` (heartbeat, requested telemetry, answers), encoded; and the failsafes.
  std::vector<std::vector<uint8_t>> step(Timestamp now, const EmulatedVehicleState& state);

  [[nodiscard]] const EmulatorCommand& command() const { return command_; }
  [[nodiscard]] bool armed() const { return armed_; }
  [[nodiscard]] uint32_t custom_mode() const { return custom_mode_; }
  [[nodiscard]] std::string mode() const { return mode_name(params_.personality, custom_mode_); }
  [[nodiscard]] int failsafes() const { return failsafes_; }

 private:
  void handle_command(const mavlink::Frame& f, Timestamp now);
  void ack(uint16_t command, uint8_t result);
  void set_custom_mode(uint32_t mode);
  template <class M>
  void queue(const M& m) { out_.push_back(encoder_.encode(m)); }
  void send_telemetry(uint32_t id, const EmulatedVehicleState& s, Timestamp now);

  EmulatorParams params_;
  mavlink::Encoder encoder_;
  bool armed_ = false;
  uint32_t custom_mode_ = 0;
  bool have_setpoint_ = false;
  Timestamp last_setpoint_;
  Timestamp boot_;
  bool booted_ = false;
  Timestamp last_heartbeat_;
  bool heartbeat_sent_ = false;
  bool position_valid_ = false;
  int failsafes_ = 0;
  EmulatorCommand command_;
  std::map<uint32_t, Duration> intervals_;      // message id -> interval
  std::map<uint32_t, Timestamp> last_sent_;
  std::vector<uint32_t> requested_once_;
  uint8_t companion_sysid_ = 0;
  uint8_t companion_compid_ = 0;
  std::vector<std::vector<uint8_t>> out_;
};

}  // namespace skytrack::autopilot

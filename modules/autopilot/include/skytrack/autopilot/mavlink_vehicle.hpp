#pragma once
// A PX4 or ArduPilot flight controller over MAVLink 2, as an onboard::VehicleLink: the onboard runner
// flies it exactly as it flies the simulator.
//
//   - Our HEARTBEAT at heartbeat_hz (MAV_TYPE_ONBOARD_CONTROLLER, our system and component ids).
//   - The autopilot is the first system whose HEARTBEAT names an autopilot (PX4 or ArduPilot, or the
//     one `autopilot` forces); everything from other systems or components is counted and ignored.
//   - Telemetry is requested with MAV_CMD_SET_MESSAGE_INTERVAL (ATTITUDE_QUATERNION, LOCAL_POSITION_NED,
//     GLOBAL_POSITION_INT, HOME_POSITION, EXTENDED_SYS_STATE, SYS_STATUS, GIMBAL_DEVICE_ATTITUDE_STATUS)
//     and stamped on our clock from the autopilot's time_boot_ms (TimeSync: the offset is the smallest
//     arrival-minus-boot-time seen, so a sample is dated by when it was measured, not when it arrived).
//   - Commands are COMMAND_LONG with COMMAND_ACK handling: IN_PROGRESS keeps waiting, no answer within
//     command_timeout_s is retried (confirmation + 1) up to command_retries times, then kTimeout.
//   - Velocity and yaw-rate set-points go out as SET_POSITION_TARGET_LOCAL_NED in MAV_FRAME_LOCAL_NED
//     with type mask 0x05C7 (velocity and yaw rate only), which both PX4 Offboard and ArduPilot Guided
//     take; heading-frame set-points are turned into NED with the latest yaw; an altitude set-point
//     becomes a vertical speed (altitude_gain_1_s). The latest set-point is re-sent at setpoint_hz
//     (PX4 leaves Offboard when set-points come slower than 2 Hz; ArduPilot stops after 3 s).
//   - The gimbal through the gimbal protocol v2 (GIMBAL_MANAGER_SET_PITCHYAW, angles or rates, yaw
//     relative to the vehicle's heading) or, when the autopilot offers no gimbal manager,
//     MAV_CMD_DO_MOUNT_CONTROL (angles only; rates are integrated here).
//
// Safety, each tested (modules/autopilot/test):
//   - Nothing but our heartbeat is sent before the operator's arm() or before the vehicle is seen
//     armed and in its guided mode (commanding_enabled()).
//   - Set-point watchdog: a set-point older than watchdog_s is replaced by zero velocity (a stalled
//     pipeline makes the vehicle stop, not fly on).
//   - No HEARTBEAT from the autopilot for heartbeat_timeout_s: nothing more is commanded, the link
//     reports disconnected, until it is heard again.
//   - A geofence clamps every set-point: no horizontal speed away from home beyond max_distance_m, no
//     vertical speed below min_altitude_m or above max_altitude_m.
//   - release() (the app calls it on Ctrl-C/SIGTERM) switches the autopilot to its hold mode.
//
// The operator's selection may come over the link, the way a ground station asks a tracking camera:
// MAV_CMD_CAMERA_TRACK_RECTANGLE (normalised corners) and MAV_CMD_CAMERA_STOP_TRACKING addressed to our
// system and component (or to all), from any system (a GCS has its own system id). A rectangle that is
// not inside the image is answered DENIED at once; a valid one IN_PROGRESS, and take_track_request()
// hands it on; whoever applies it to a frame gives the final answer with answer_track_request()
// (ACCEPTED, or TEMPORARILY_REJECTED when it came too late for the frames: the GCS sends it again).
//
// Threads: none inside. service(), called by every method and by the app's loop between frames, reads
// the transport and sends what is due; the time-outs read the injected Clock, so tests step a FakeClock
// through a scripted autopilot.

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <span>
#include <memory>
#include <optional>
#include <string>

#include "skytrack/autopilot/modes.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/transport.hpp"
#include "skytrack/onboard/vehicle_link.hpp"

namespace skytrack::autopilot {

struct MavlinkVehicleParams {
  int sysid = 1;                      // ours: a companion computer shares the vehicle's system id
  int compid = 191;                   // MAV_COMP_ID_ONBOARD_COMPUTER
  Autopilot autopilot = Autopilot::kUnknown;  // kUnknown: whatever the first autopilot heartbeat says
  double heartbeat_hz = 1.0;
  double heartbeat_timeout_s = 3.0;   // the autopilot counts as lost after this long without a heartbeat
  double setpoint_hz = 20.0;          // re-send rate of the latest set-point (>= 2 Hz for PX4 Offboard)
  double watchdog_s = 0.5;            // a set-point older than this becomes zero velocity
  double command_timeout_s = 1.0;     // per attempt
  int command_retries = 3;            // attempts after the first
  double telemetry_hz = 50.0;         // requested rate of attitude and position; others slower
  double altitude_gain_1_s = 1.0;     // vertical speed per metre of altitude error for altitude set-points
  double max_vertical_speed_m_s = 1.5;
  double max_speed_m_s = 6.0;         // horizontal speed the set-points are clamped to
  double max_yaw_rate_deg_s = 90.0;
  double max_distance_m = 100.0;      // geofence: horizontal distance from home
  double min_altitude_m = 2.0;        // geofence: height above home
  double max_altitude_m = 40.0;
  double hold_altitude_m = 5.0;       // VehicleInfo::hold_altitude_m
  template <class V>
  void visit(V& v) {
    v.field("sysid", sysid, 1, 255);
    v.field("compid", compid, 1, 255);
    v.choice("autopilot", autopilot, {{"auto", Autopilot::kUnknown}, {"px4", Autopilot::kPx4}, {"ardupilot", Autopilot::kArduPilot}});
    v.field("heartbeat_hz", heartbeat_hz, 0.1, 100.0);
    v.field("heartbeat_timeout_s", heartbeat_timeout_s, 0.1, 60.0);
    v.field("setpoint_hz", setpoint_hz, 2.0, 500.0);
    v.field("watchdog_s", watchdog_s, 0.01, 10.0);
    v.field("command_timeout_s", command_timeout_s, 0.01, 60.0);
    v.field("command_retries", command_retries, 0, 20);
    v.field("telemetry_hz", telemetry_hz, 1.0, 500.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.0, 10.0);
    v.field("max_vertical_speed_m_s", max_vertical_speed_m_s, 0.0, 20.0);
    v.field("max_speed_m_s", max_speed_m_s, 0.0, 50.0);
    v.field("max_yaw_rate_deg_s", max_yaw_rate_deg_s, 0.0, 720.0);
    v.field("max_distance_m", max_distance_m, 1.0, 1e5);
    v.field("min_altitude_m", min_altitude_m, 0.0, 1e4);
    v.field("max_altitude_m", max_altitude_m, 0.0, 1e4);
    v.field("hold_altitude_m", hold_altitude_m, 0.1, 1e4);
  }
};

// The autopilot's boot clock onto ours: offset = min(arrival - remote) over the samples seen.
class TimeSync {
 public:
  void observe(Duration remote_since_boot, Timestamp arrival);
  [[nodiscard]] Timestamp to_local(Duration remote_since_boot) const;
  [[nodiscard]] bool valid() const { return valid_; }

 private:
  bool valid_ = false;
  Duration offset_{0};
};

// An operator's request from a ground station (MAV_CMD_CAMERA_TRACK_RECTANGLE / _STOP_TRACKING).
struct TrackRequest {
  Timestamp t_received;
  bool stop = false;                 // stop tracking (else: track this rectangle)
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // normalised corners: top left, bottom right (0..1)
  uint8_t from_sysid = 0, from_compid = 0;
  uint16_t command = 0;
};

// Called with every frame sent (outgoing) and received, whole, as on the wire (flight logs).
using FrameLogger = std::function<void(bool outgoing, std::span<const uint8_t> frame)>;

struct LinkCounters {
  uint64_t sent = 0;
  uint64_t received = 0;           // frames from the autopilot
  uint64_t foreign = 0;            // frames from other systems or components, ignored
  uint64_t setpoints_sent = 0;
  uint64_t setpoints_gated = 0;    // asked for before commanding was enabled, not sent
  uint64_t watchdog_stops = 0;     // set-points replaced by zero velocity
  uint64_t geofence_clamps = 0;
  uint64_t heartbeat_losses = 0;
  uint64_t track_requests = 0;     // operator selections accepted
  uint64_t track_requests_denied = 0;
};

class MavlinkVehicle final : public onboard::VehicleLink {
 public:
  // Errors: invalid parameters (limits out of order).
  static Result<std::unique_ptr<MavlinkVehicle>> create(const MavlinkVehicleParams& params,
                                                        std::unique_ptr<mavlink::Transport> transport, const Clock& clock);

  // Reads what the transport has (waiting at most `wait`) and sends what is due: heartbeat, the
  // re-sent set-point, the telemetry requests once the autopilot is known.
  Status service(std::chrono::milliseconds wait = std::chrono::milliseconds(0));
  // Waits (servicing) until the autopilot's heartbeat is heard or timeout passes.
  bool wait_for_autopilot(Duration timeout);

  onboard::Telemetry poll_telemetry() override;
  [[nodiscard]] onboard::VehicleInfo info() const override;
  Status send_velocity(const onboard::VelocitySetpoint& setpoint) override;
  Status send_gimbal(const onboard::GimbalSetpoint& setpoint) override;
  Status hold() override;
  onboard::CommandResult arm(bool arm) override;
  onboard::CommandResult set_mode(onboard::FlightMode mode) override;
  // The estimated target for the autopilot's own follow mode (FOLLOW_TARGET). p and v in world NED
  // relative to home; converted to latitude/longitude from the home position when it is known.
  Status send_target(Timestamp t, const Vec3& p_world_m, const Vec3& v_world_m_s);
  // Leaves guided control: the autopilot's hold mode (Ctrl-C, SIGTERM, end of the job).
  onboard::CommandResult release();

  // The latest operator request not yet taken (a newer one replaces it).
  std::optional<TrackRequest> take_track_request() { return std::exchange(track_request_, std::nullopt); }
  // The final COMMAND_ACK of a request take_track_request() gave (MAV_RESULT_ACCEPTED, ..._TEMPORARILY_REJECTED).
  Status answer_track_request(const TrackRequest& request, uint8_t mav_result);
  // Every frame sent and received from now on goes to `logger` too (empty: none).
  void set_frame_logger(FrameLogger logger) { logger_ = std::move(logger); }

  // A COMMAND_LONG with its answer (retries, time-outs as above).
  onboard::CommandResult command(uint16_t command, float p1 = 0, float p2 = 0, float p3 = 0, float p4 = 0, float p5 = 0,
                                 float p6 = 0, float p7 = 0);

  [[nodiscard]] bool autopilot_known() const { return target_sysid_ != 0; }
  [[nodiscard]] Autopilot autopilot() const { return autopilot_; }
  [[nodiscard]] bool connected() const;
  [[nodiscard]] bool armed() const { return armed_; }
  [[nodiscard]] std::string mode() const { return mode_name(autopilot_, custom_mode_); }
  [[nodiscard]] bool commanding_enabled() const { return commanding_enabled_; }
  [[nodiscard]] const LinkCounters& counters() const { return counters_; }
  [[nodiscard]] const mavlink::Parser& parser() const { return parser_; }

 private:
  MavlinkVehicle(const MavlinkVehicleParams& params, std::unique_ptr<mavlink::Transport> transport, const Clock& clock);
  Status send_frame(const std::vector<uint8_t>& bytes);
  template <class M>
  Status send_message(const M& m) { return send_frame(encoder_.encode(m)); }
  void handle(const mavlink::Frame& f, Timestamp now);
  bool handle_operator_command(const mavlink::Frame& f, Timestamp now);  // true: it was one (consumed)
  Status send_setpoint_now(Timestamp now);
  void request_telemetry();
  [[nodiscard]] bool may_command() const;

  MavlinkVehicleParams params_;
  std::unique_ptr<mavlink::Transport> transport_;
  const Clock* clock_;
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
  TimeSync time_sync_;
  LinkCounters counters_;

  uint8_t target_sysid_ = 0;
  uint8_t target_compid_ = 0;
  Autopilot autopilot_ = Autopilot::kUnknown;
  uint32_t custom_mode_ = 0;
  bool armed_ = false;
  bool heard_ = false;
  bool was_connected_ = false;
  bool gimbal_manager_ = false;
  bool telemetry_requested_ = false;
  bool commanding_enabled_ = false;
  Timestamp last_heartbeat_rx_;
  Timestamp last_heartbeat_tx_;
  bool heartbeat_sent_ = false;

  std::optional<onboard::VelocitySetpoint> setpoint_;  // the latest, as the runner sent it
  Timestamp setpoint_received_;
  Timestamp last_setpoint_tx_;
  bool setpoint_sent_ = false;
  double yaw_rad_ = 0.0;
  std::optional<double> altitude_m_;      // above home, latest
  std::optional<Vec3> p_world_m_;         // latest local position
  std::optional<onboard::HomePosition> home_;
  std::optional<Vec3> home_lat_lon_alt_;  // degrees, degrees, m
  double mount_pitch_rad_ = 0.0;          // DO_MOUNT_CONTROL integrates rates
  double mount_yaw_rad_ = 0.0;

  // The last COMMAND_ACK per command id, consumed by command().
  struct Ack {
    uint16_t command;
    uint8_t result;
  };
  std::deque<Ack> acks_;
  std::optional<TrackRequest> track_request_;
  FrameLogger logger_;
  onboard::Telemetry pending_;
};

}  // namespace skytrack::autopilot

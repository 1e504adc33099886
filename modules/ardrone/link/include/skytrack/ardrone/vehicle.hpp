#pragma once
// The AR.Drone 2.0 as an onboard::VehicleLink, over its own protocol (AT commands to UDP 5556, navdata
// from UDP 5554; the video stream is not read here).
//
//   - Start: the navdata wake-up datagram from our navdata socket (the drone answers to its sender),
//     AT*CONFIG general:navdata_demo (demo: 15 Hz navdata_demo only; full: 200 Hz, every option),
//     repeated while the drone's navdata says bootstrap; AT*CTRL=5,0 while it shows the command ACK
//     bit (the Developer Guide's navdata handshake).
//   - Telemetry from navdata_demo: attitude (theta/phi/psi millidegrees -> pitch/roll/yaw rad), the
//     ultrasound altitude (a rangefinder sample), the body-frame velocity as a heading-frame velocity
//     (the same within the small tilts the drone flies at), and the link health (connected: navdata
//     within navdata_timeout_s; mode named from the state bits and the control state). navdata_demo's
//     vz is not used: the SDK leaves its sign undocumented. Samples are dated on arrival.
//   - Every resend_period_s (30 ms) the current command goes out as one datagram: AT*REF (take-off
//     held while flying is wanted, land otherwise) and AT*PCMD; AT*COMWDG first when the drone reports
//     its communication watchdog.
//   - Velocity and yaw-rate set-points become PCMD fractions through the identified AR.Drone 2.0 models
//     of seed 003 (Pereira): the longitudinal and lateral velocity PIs of section 3.3.2 on the navdata
//     velocity (integral held while the command saturates), the yaw rate through the inverse DC gain of
//     eq. 3.8 (1.265 rad/s at full command), the climb rate through that of eq. 3.11 (0.885 m/s), an
//     altitude set-point through the altitude P of section 3.3.1 (0.93 1/s).
//   - Safety: a set-point older than watchdog_s becomes hover (PCMD flag 0); the emergency bit stops
//     every take-off (arm() is denied until the drone leaves emergency); the low-battery bit lands the
//     drone and denies take-off; no navdata for navdata_timeout_s reports the link lost (the runner
//     holds) and the command falls back to hover.
//
// Threads: none. service() (called by every method and by the app's loop) reads the navdata socket and
// sends what is due; time-outs read the injected Clock, so tests step a FakeClock.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "skytrack/ardrone/at.hpp"
#include "skytrack/ardrone/navdata.hpp"
#include "skytrack/ardrone/udp.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/onboard/vehicle_link.hpp"

namespace skytrack::ardrone {

struct ArdroneVehicleParams {
  std::string drone_host = "192.168.1.1";    // the drone's address on its own Wi-Fi (SDK default)
  int at_port = kAtPort;                     // the drone's AT port
  int navdata_port = kNavdataPort;           // the drone's navdata port
  std::string local_host = "0.0.0.0";        // where our sockets bind
  int local_navdata_port = 0;                // 0: the OS picks (the drone answers to the wake-up's sender)
  bool navdata_demo = true;                  // true: navdata_demo at 15 Hz; false: every option at 200 Hz
  double resend_period_s = 0.030;            // s: command resend period (Developer Guide ch. 6; issue 14)
  double navdata_timeout_s = 1.0;            // s: no navdata for this long = link lost (issue 14)
  double watchdog_s = 0.5;                   // s: a set-point older than this becomes hover (ours, as MavlinkVehicle)
  double longitudinal_kp = -0.222;           // forward-velocity PI, command per m/s; seed 003 section 3.3.2
  double longitudinal_ki = -0.204;           // per m; seed 003 section 3.3.2 (negative: pitch > 0 moves backwards)
  double lateral_kp = 0.61;                  // right-velocity PI; seed 003 section 3.3.2
  double lateral_ki = 0.327;                 // seed 003 section 3.3.2
  double yaw_rate_full_rad_s = 1.265;        // rad/s at yaw command 1; seed 003 eq. 3.8 DC gain
  double climb_rate_full_m_s = 0.885;        // m/s at climb command 1; seed 003 eq. 3.11
  double altitude_gain_1_s = 0.93;           // climb rate per metre of altitude error; seed 003 section 3.3.1
  double max_speed_m_s = 3.0;                // set-point clamp; about the speed at full tilt (eq. 3.2/3.5)
  double max_yaw_rate_deg_s = 70.0;          // set-point clamp (1.265 rad/s at full command)
  double hold_altitude_m = 1.5;              // VehicleInfo::hold_altitude_m (ours: an indoor hover height)
  double navdata_vy_sign = 1.0;              // sign of navdata vy for motion to the right (+1 as our emulator; not yet checked on a real drone)

  template <class V>
  void visit(V& v) {
    v.field("drone_host", drone_host);
    v.field("at_port", at_port, 1, 65535);
    v.field("navdata_port", navdata_port, 1, 65535);
    v.field("local_host", local_host);
    v.field("local_navdata_port", local_navdata_port, 0, 65535);
    v.field("navdata_demo", navdata_demo);
    v.field("resend_period_s", resend_period_s, 0.005, 1.0);
    v.field("navdata_timeout_s", navdata_timeout_s, 0.05, 60.0);
    v.field("watchdog_s", watchdog_s, 0.01, 10.0);
    v.field("longitudinal_kp", longitudinal_kp, -10.0, 10.0);
    v.field("longitudinal_ki", longitudinal_ki, -10.0, 10.0);
    v.field("lateral_kp", lateral_kp, -10.0, 10.0);
    v.field("lateral_ki", lateral_ki, -10.0, 10.0);
    v.field("yaw_rate_full_rad_s", yaw_rate_full_rad_s, 0.01, 20.0);
    v.field("climb_rate_full_m_s", climb_rate_full_m_s, 0.01, 20.0);
    v.field("altitude_gain_1_s", altitude_gain_1_s, 0.0, 10.0);
    v.field("max_speed_m_s", max_speed_m_s, 0.0, 20.0);
    v.field("max_yaw_rate_deg_s", max_yaw_rate_deg_s, 0.0, 720.0);
    v.field("hold_altitude_m", hold_altitude_m, 0.1, 100.0);
    v.field("navdata_vy_sign", navdata_vy_sign, -1.0, 1.0);
  }
};

struct ArdroneLinkCounters {
  uint64_t datagrams_sent = 0;
  uint64_t navdata_received = 0;
  uint64_t navdata_foreign = 0;    // from another address than the drone's, ignored
  uint64_t watchdog_hovers = 0;    // set-points replaced by hover
  uint64_t link_losses = 0;
  uint64_t low_battery_landings = 0;
};

class ArdroneVehicle final : public onboard::VehicleLink {
 public:
  // Opens the sockets and sends the start-up datagrams. Errors: bad parameters (named), socket errors.
  static Result<std::unique_ptr<ArdroneVehicle>> create(const ArdroneVehicleParams& params, const Clock& clock);

  // Reads every navdata datagram waiting (the first for at most `wait`) and sends the command if due.
  Status service(std::chrono::milliseconds wait = std::chrono::milliseconds(0));

  onboard::Telemetry poll_telemetry() override;
  [[nodiscard]] onboard::VehicleInfo info() const override;
  Status send_velocity(const onboard::VelocitySetpoint& setpoint) override;
  Status send_gimbal(const onboard::GimbalSetpoint& setpoint) override;  // kUnsupported: fixed cameras
  Status hold() override;
  // arm(true): take off (denied in emergency or on low battery; timeout without navdata); arm(false): land.
  onboard::CommandResult arm(bool arm) override;
  // kHold: hover; kGuided: follow set-points (accepted); kLand: land; kReturn: unsupported.
  onboard::CommandResult set_mode(onboard::FlightMode mode) override;
  // AT*FTRIM (on the ground only) and the emergency toggle.
  Status flat_trim();
  Status toggle_emergency();

  [[nodiscard]] bool connected() const;
  [[nodiscard]] std::optional<uint32_t> drone_state() const { return state_; }
  [[nodiscard]] const std::optional<NavdataDemo>& last_demo() const { return demo_; }
  [[nodiscard]] std::string mode() const;
  // The PCMD the last resend carried (for tests and logs).
  [[nodiscard]] const Pcmd& last_pcmd() const { return last_pcmd_; }
  [[nodiscard]] const ArdroneLinkCounters& counters() const { return counters_; }
  [[nodiscard]] const NavdataStats& navdata_stats() const { return navdata_parser_.stats(); }
  [[nodiscard]] uint16_t local_navdata_port() const { return navdata_socket_.local_port(); }
  [[nodiscard]] uint16_t local_at_port() const { return at_socket_.local_port(); }

 private:
  ArdroneVehicle(const ArdroneVehicleParams& params, const Clock& clock, UdpSocket at, UdpSocket navdata);
  Status send_commands(std::vector<AtCommand> commands);
  Status send_due(Timestamp now);
  Pcmd compute_pcmd(Timestamp now, double dt_s);
  void handle(const Navdata& nd, Timestamp now);

  ArdroneVehicleParams params_;
  const Clock* clock_;
  UdpSocket at_socket_;
  UdpSocket navdata_socket_;
  Endpoint at_endpoint_;
  Endpoint navdata_endpoint_;
  AtEncoder encoder_;
  NavdataParser navdata_parser_;
  ArdroneLinkCounters counters_;
  onboard::Telemetry pending_;

  std::optional<uint32_t> state_;
  std::optional<NavdataDemo> demo_;
  Timestamp last_navdata_;
  bool heard_ = false;
  bool was_connected_ = false;
  bool want_flying_ = false;
  bool emergency_toggle_ = false;   // one REF with the emergency bit in the next datagram
  std::optional<onboard::VelocitySetpoint> setpoint_;
  Timestamp setpoint_received_;
  Timestamp last_send_;
  bool sent_once_ = false;
  bool watchdog_hovering_ = false;
  double i_forward_ = 0.0, i_right_ = 0.0;  // velocity PI integrals (m)
  Pcmd last_pcmd_;
};

}  // namespace skytrack::ardrone

#pragma once
// The vehicle edge of the onboard runner (docs/ARCHITECTURE.md, "The onboard seam"). A VehicleLink brings
// telemetry in, each sample with the vehicle's own timestamp on the runner's clock, and takes commands out:
// velocity and yaw-rate set-points in a named frame, gimbal rates or angles, hold, and arm/mode requests
// that answer with a result. Implementations: the lockstep simulator (closed_loop::LockstepSimulation),
// a kinematic stand-in for videos without a vehicle and for tests (onboard::KinematicVehicle), and, as they
// land, MAVLink autopilots and the AR.Drone.
//
// Frames: world NED (the navigation frame the vehicle's position is given in), body FRD, heading-level
// (NED turned by the yaw only). Angles in radians; the yaw rate is positive clockwise seen from above.

#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::onboard {

struct AttitudeSample {
  Timestamp t;
  Vec3 ypr_rad = Vec3::Zero();            // yaw, pitch, roll (Z-Y-X) of the body in world NED
  Vec3 omega_body_rad_s = Vec3::Zero();   // body rates (gyro)
};
struct AltitudeSample {
  enum class Source { kBarometer, kRangefinder } source = Source::kBarometer;
  Timestamp t;
  double altitude_m = 0.0;  // barometer: height above the take-off ground; rangefinder: the measured range
};
struct PositionSample {     // GNSS or the autopilot's local position
  Timestamp t;
  Vec3 p_world_m = Vec3::Zero();
  Vec3 v_world_m_s = Vec3::Zero();
};
struct VelocitySample {     // e.g. optical flow or the AR.Drone's navdata
  Timestamp t;
  Vec3 v_heading_m_s = Vec3::Zero();  // in the heading-level frame
};
struct GimbalSample {       // encoder angles (estimation::GimbalAngles' convention)
  Timestamp t;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;   // -pi/2: nadir
};
struct HomePosition {
  Timestamp t;
  Vec3 p_world_m = Vec3::Zero();          // in the navigation frame
};
struct LinkHealth {
  Timestamp t;
  bool connected = true;                  // the vehicle is heard from
  double packet_loss_fraction = 0.0;      // over the link's recent window
  bool armed = false;
  std::string mode;                       // the autopilot's mode, as it names it
};

// What arrived since the last poll. Each list is in time order.
struct Telemetry {
  std::vector<AttitudeSample> attitude;
  std::vector<AltitudeSample> altitude;
  std::vector<PositionSample> position;
  std::vector<VelocitySample> velocity;
  std::vector<GimbalSample> gimbal;
  std::optional<HomePosition> home;
  std::optional<LinkHealth> link;
  [[nodiscard]] bool empty() const {
    return attitude.empty() && altitude.empty() && position.empty() && velocity.empty() && gimbal.empty() && !home &&
           !link;
  }
};

// What the vehicle can do, for the pipeline's limits.
struct VehicleInfo {
  std::string name;                       // e.g. "simulator (quadrotor)", "PX4 quadrotor"
  double max_speed_m_s = 6.0;             // horizontal speed the vehicle accepts; m/s
  double max_yaw_rate_deg_s = 90.0;       // deg/s
  double hold_altitude_m = 5.0;           // height it flies at (and holds before the target is selected); m
  double max_accel_m_s2 = 0.0;            // horizontal acceleration it can fly; m/s^2 (0: not known)
  double max_jerk_m_s3 = 0.0;             // horizontal jerk it can fly; m/s^3 (0: not known)
};

enum class VelocityFrame {
  kHeading,   // x forward-level along the heading, y right, z down
  kWorldNed,  // the navigation frame
};

struct VelocitySetpoint {
  Timestamp t;                            // when it was computed
  Vec3 v_m_s = Vec3::Zero();              // in `frame`
  VelocityFrame frame = VelocityFrame::kHeading;
  double yaw_rate_rad_s = 0.0;
  std::optional<double> altitude_m;       // when set: hold this height above the ground (v_m_s.z ignored)
};

struct GimbalSetpoint {
  Timestamp t;
  double pitch_rate_rad_s = 0.0;
  double yaw_rate_rad_s = 0.0;
  std::optional<double> pitch_rad;        // when set: hold this angle instead of the rate
  std::optional<double> yaw_rad;
};

enum class CommandResult { kAccepted, kDenied, kTimeout, kUnsupported, kFailed };
const char* to_string(CommandResult r);

enum class FlightMode {
  kHold,      // hover in place (PX4 Hold, ArduPilot Loiter/Brake)
  kGuided,    // follows the runner's set-points (PX4 Offboard, ArduPilot Guided)
  kLand,
  kReturn,
};
const char* to_string(FlightMode m);

class VehicleLink {
 public:
  virtual ~VehicleLink() = default;
  // Telemetry received since the last call.
  virtual Telemetry poll_telemetry() = 0;
  [[nodiscard]] virtual VehicleInfo info() const = 0;
  // Set-points act from now until the next one. Errors: the link cannot send (closed socket, ...).
  virtual Status send_velocity(const VelocitySetpoint& setpoint) = 0;
  virtual Status send_gimbal(const GimbalSetpoint& setpoint) = 0;
  // Stop moving and hover where the vehicle is.
  virtual Status hold() = 0;
  // Requests with an answer. A link that has no such notion accepts (the simulator is always armed).
  virtual CommandResult arm(bool arm) = 0;
  virtual CommandResult set_mode(FlightMode mode) = 0;
};

}  // namespace skytrack::onboard

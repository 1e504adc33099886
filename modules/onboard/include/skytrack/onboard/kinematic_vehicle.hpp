#pragma once
// A kinematic stand-in vehicle behind the VehicleLink interface: a level vehicle that flies its velocity
// and yaw-rate set-points exactly, climbs to its altitude set-point at a bounded rate, and turns its gimbal
// at the commanded rates within its limits; perfect telemetry at telemetry_hz on the Timeline's clock.
//   move = false: it stays where it is (a video recorded without a vehicle: `skytrack track --pipeline`
//                 runs the whole pipeline with the camera's height and tilt given on the command line);
//   move = true:  scripted closed loops in tests, with every set-point recorded.
// Not a flight model: the simulator (skytrack::sim) has those.

#include <deque>
#include <vector>

#include "skytrack/onboard/timeline.hpp"
#include "skytrack/onboard/vehicle_link.hpp"

namespace skytrack::onboard {

struct KinematicVehicleParams {
  bool move = false;                 // fly the set-points (false: hold the initial state whatever is sent)
  double altitude_m = 5.0;           // initial height above the ground; m (seed 000 VI-E flew at 5 m)
  double north_m = 0.0, east_m = 0.0;  // initial position; m
  double yaw_deg = 0.0;              // initial heading; deg
  double gimbal_pitch_deg = -45.0;   // initial camera tilt (-90: nadir); deg
  double gimbal_yaw_deg = 0.0;       // initial camera pan relative to the heading; deg
  double gimbal_pitch_min_deg = -90.0, gimbal_pitch_max_deg = 30.0;  // deg
  double climb_rate_m_s = 1.0;       // towards the altitude set-point; m/s
  double telemetry_hz = 50.0;        // Hz
  double max_speed_m_s = 6.0;        // reported in info(); m/s
  double max_yaw_rate_deg_s = 90.0;  // deg/s
  template <class V>
  void visit(V& v) {
    v.field("move", move);
    v.field("altitude_m", altitude_m, 0.0, 1e4);
    v.field("north_m", north_m, -1e7, 1e7);
    v.field("east_m", east_m, -1e7, 1e7);
    v.field("yaw_deg", yaw_deg, -360.0, 360.0);
    v.field("gimbal_pitch_deg", gimbal_pitch_deg, -180.0, 180.0);
    v.field("gimbal_yaw_deg", gimbal_yaw_deg, -360.0, 360.0);
    v.field("gimbal_pitch_min_deg", gimbal_pitch_min_deg, -180.0, 180.0);
    v.field("gimbal_pitch_max_deg", gimbal_pitch_max_deg, -180.0, 180.0);
    v.field("climb_rate_m_s", climb_rate_m_s, 0.0, 100.0);
    v.field("telemetry_hz", telemetry_hz, 1.0, 10000.0);
    v.field("max_speed_m_s", max_speed_m_s, 0.0, 100.0);
    v.field("max_yaw_rate_deg_s", max_yaw_rate_deg_s, 0.0, 1000.0);
  }
};

struct KinematicState {
  Timestamp t;
  Vec3 p_world_m = Vec3::Zero();      // NED (z = -altitude)
  Vec3 v_world_m_s = Vec3::Zero();
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double gimbal_pitch_rad = 0.0, gimbal_yaw_rad = 0.0;
};

class KinematicVehicle final : public VehicleLink {
 public:
  // The Timeline must outlive the vehicle; its present is the vehicle's.
  KinematicVehicle(const KinematicVehicleParams& params, const Timeline& timeline);

  Telemetry poll_telemetry() override;
  [[nodiscard]] VehicleInfo info() const override;
  Status send_velocity(const VelocitySetpoint& setpoint) override;
  Status send_gimbal(const GimbalSetpoint& setpoint) override;
  Status hold() override;
  CommandResult arm(bool arm) override;
  CommandResult set_mode(FlightMode mode) override;

  [[nodiscard]] const KinematicState& state() const { return state_; }
  [[nodiscard]] const std::vector<VelocitySetpoint>& velocity_setpoints() const { return velocity_log_; }
  [[nodiscard]] const std::vector<GimbalSetpoint>& gimbal_setpoints() const { return gimbal_log_; }
  [[nodiscard]] bool armed() const { return armed_; }
  [[nodiscard]] FlightMode mode() const { return mode_; }

 private:
  void advance_to(Timestamp t);  // integrates the set-points to t, emitting the telemetry ticks on the way
  void integrate(Duration dt);
  void emit(Telemetry& out) const;

  KinematicVehicleParams params_;
  const Timeline& timeline_;
  KinematicState state_;
  VelocitySetpoint velocity_;
  GimbalSetpoint gimbal_;
  double altitude_setpoint_m_;
  int64_t telemetry_index_ = 0;
  Timestamp t0_;
  Telemetry pending_;
  std::vector<VelocitySetpoint> velocity_log_;
  std::vector<GimbalSetpoint> gimbal_log_;
  bool armed_ = true;
  FlightMode mode_ = FlightMode::kGuided;
};

}  // namespace skytrack::onboard

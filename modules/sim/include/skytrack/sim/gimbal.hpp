#pragma once
// Two-axis (pitch, yaw) camera gimbal with rate and angle limits.
//
// Frames and the camera's orientation are estimation/gimbal.hpp's, the one place the simulator and the
// onboard estimation share: the gimbal's base is the body or, for a stabilised gimbal (DJI Zenmuse,
// seed 000), the body's heading frame; R_base_gimbal = Rz(yaw) * Ry(pitch) (pitch = -90 deg looks
// straight down; seed 000's theta = 90 deg + pitch); T_body_cam's rotation is estimation::R_body_cam.
//
// Each axis follows its rate command through a first-order lag and saturates at its rate and angle
// limits; angle set-points go through a proportional loop. Motion is integrated exactly per axis.

#include <optional>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::sim {

struct GimbalParams {
  bool stabilized = true;                 // compensate body roll and pitch (seed 000's Zenmuse X3 is stabilised)
  double pitch_rate_max_deg_s = 120.0;    // DJI Zenmuse X3 max controlled tilt speed
  double yaw_rate_max_deg_s = 180.0;      // DJI Zenmuse X3 max controlled pan speed
  double pitch_min_deg = -90.0;           // Zenmuse X3 tilt range -90 .. +30 deg
  double pitch_max_deg = 30.0;
  double yaw_min_deg = -320.0;            // Zenmuse X3 pan range +-320 deg
  double yaw_max_deg = 320.0;
  double rate_time_constant_s = 0.03;     // first-order response of each axis to its rate command (ours)
  double angle_gain_1_s = 5.0;            // angle set-point mode: rate = gain * error (ours)
  double initial_pitch_deg = -45.0;       // looking down at 45 deg (seed 000's 20-70 deg band centre)
  double initial_yaw_deg = 0.0;
  double mount_x_m = 0.1;                 // gimbal centre in the body frame (forward, right, down)
  double mount_y_m = 0.0;
  double mount_z_m = 0.1;
  template <class V>
  void visit(V& v) {
    v.field("stabilized", stabilized);
    v.field("pitch_rate_max_deg_s", pitch_rate_max_deg_s, 1.0, 1000.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 1.0, 1000.0);
    v.field("pitch_min_deg", pitch_min_deg, -180.0, 180.0);
    v.field("pitch_max_deg", pitch_max_deg, -180.0, 180.0);
    v.field("yaw_min_deg", yaw_min_deg, -720.0, 720.0);
    v.field("yaw_max_deg", yaw_max_deg, -720.0, 720.0);
    v.field("rate_time_constant_s", rate_time_constant_s, 0.0, 5.0);
    v.field("angle_gain_1_s", angle_gain_1_s, 0.01, 100.0);
    v.field("initial_pitch_deg", initial_pitch_deg, -180.0, 180.0);
    v.field("initial_yaw_deg", initial_yaw_deg, -720.0, 720.0);
    v.field("mount_x_m", mount_x_m, -10.0, 10.0);
    v.field("mount_y_m", mount_y_m, -10.0, 10.0);
    v.field("mount_z_m", mount_z_m, -10.0, 10.0);
  }
};

// Rate command (seed 000 V-A: the gimbal PD outputs angular velocities) or angle set-points.
struct GimbalCommand {
  double pitch_rate_rad_s = 0.0;
  double yaw_rate_rad_s = 0.0;
  std::optional<double> pitch_rad;  // when set, overrides the pitch rate with the angle loop
  std::optional<double> yaw_rad;
};

struct GimbalState {
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double pitch_rate_rad_s = 0.0;
  double yaw_rate_rad_s = 0.0;
};

class Gimbal {
 public:
  explicit Gimbal(const GimbalParams& params);
  void set_command(const GimbalCommand& command) { command_ = command; }
  void advance(Duration dt);
  [[nodiscard]] const GimbalState& state() const { return s_; }
  void set_state(const GimbalState& s) { s_ = s; }
  [[nodiscard]] const GimbalParams& params() const { return p_; }

  // T_body_cam for a body attitude and gimbal angles (the stabilised mount depends on the attitude).
  [[nodiscard]] Pose3 T_body_cam(const Mat3& R_world_body, const GimbalState& s) const;

 private:
  struct AxisLimits {
    double rate_max, lo, hi;
  };
  void advance_axis(double& angle, double& rate, double rate_cmd, const AxisLimits& lim, double dt) const;
  GimbalParams p_;
  GimbalCommand command_{};
  GimbalState s_{};
};

}  // namespace skytrack::sim

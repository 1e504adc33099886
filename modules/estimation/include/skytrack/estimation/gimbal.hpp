#pragma once
// Geometry of the 2-axis (yaw, pitch) camera gimbal, shared by geolocation (seed 000 eq. 1-2),
// the gimbal controller (eq. 5-6) and the simulator.
//
// Frames (docs/ARCHITECTURE.md): body FRD (x forward, y right, z down). The gimbal's angles are measured
// from its base: the body, or for a stabilised gimbal (seed 000's Zenmuse X3) the heading-level frame
// (the body without roll and pitch). The gimbal frame is the base rotated by the gimbal yaw about base
// z, then by the gimbal pitch about the yawed y axis, so its x axis is the optical axis:
// R_base_gimbal = Rz(yaw) * Ry(pitch). Positive yaw turns the camera
// to the right; positive pitch tilts it up; pitch = -pi/2 looks straight down (nadir). The camera
// optical frame (x right, y down, z forward) is fixed in the gimbal frame by R_gimbal_cam.
//
// Seed 000 measures its "pitch angle" theta from the vertical: its band [20, 70] deg (eq. 7,
// Fig. 8) with d = h * tan(theta) only makes sense for the angle between the line of sight and the
// nadir. So theta_paper = pitch + pi/2 (off-nadir angle). Because the band is symmetric about 45 deg,
// eq. 7 gives the same d_min, d_max whichever way the angle is read.

#include "skytrack/core/geometry.hpp"

namespace skytrack::estimation {

struct GimbalAngles {
  double yaw_rad = 0.0;    // about the base's z (down), positive to the right
  double pitch_rad = 0.0;  // about the yawed y axis, positive up; -pi/2 = nadir
};

// R_base_gimbal = Rz(yaw) * Ry(pitch); gimbal x is the optical axis.
Mat3 R_base_gimbal(const GimbalAngles& angles);
// Camera optical axes in the gimbal frame: cam x = gimbal y, cam y = gimbal z, cam z = gimbal x.
Mat3 R_gimbal_cam();
// R_base_cam = R_base_gimbal * R_gimbal_cam.
Mat3 R_base_cam(const GimbalAngles& angles);
// The camera in the body frame of a vehicle at R_world_body: R_base_cam, and for a stabilised gimbal
// R_body_level * R_base_cam (the simulator's camera pose; the one place it and the estimation share).
Mat3 R_body_cam(const Mat3& R_world_body, const GimbalAngles& angles, bool stabilized);

// The gimbal angles that put a direction (in the gimbal's base frame) on the optical axis.
// Yaw is atan2(y, x); at the exact nadir (x = y = 0) yaw is undefined and `yaw_hint_rad` is kept.
GimbalAngles pointing_angles(const Vec3& dir_body, double yaw_hint_rad = 0.0);

// Seed 000's pitch angle theta (off-nadir angle of the optical axis) <-> gimbal pitch.
constexpr double off_nadir_from_pitch(double pitch_rad) { return pitch_rad + kPi / 2.0; }
constexpr double pitch_from_off_nadir(double off_nadir_rad) { return off_nadir_rad - kPi / 2.0; }

// Heading-level frame of the vehicle: NED rotated by the vehicle yaw only (x forward-level,
// y right-level, z down). Seed 000 eq. 2 and the planar following law (eq. 8-11) live in it.
// R_world_level = Rz(yaw of R_world_body).
Mat3 R_world_level(const Mat3& R_world_body);

}  // namespace skytrack::estimation

#pragma once
// Attitude helpers shared by the vehicle models.

#include "skytrack/core/geometry.hpp"

namespace skytrack::sim {

// R_world_body whose z axis (down, opposite to the thrust) is `z_body_world` and whose heading is yaw:
// b3 = z, b2 = b3 x (cos yaw, sin yaw, 0) normalised, b1 = b2 x b3 (Lee, Leok, McClamroch 2010).
Mat3 attitude_from_thrust(const Vec3& z_body_world, double yaw_rad);

}  // namespace skytrack::sim

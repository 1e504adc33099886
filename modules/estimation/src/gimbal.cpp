#include "skytrack/estimation/gimbal.hpp"

#include <cmath>

namespace skytrack::estimation {

Mat3 R_base_gimbal(const GimbalAngles& a) {
  return (Eigen::AngleAxisd(a.yaw_rad, Vec3::UnitZ()) * Eigen::AngleAxisd(a.pitch_rad, Vec3::UnitY()))
      .toRotationMatrix();
}

Mat3 R_gimbal_cam() {
  Mat3 R;
  // columns: camera x, y, z expressed in the gimbal frame
  R << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return R;
}

Mat3 R_base_cam(const GimbalAngles& a) { return R_base_gimbal(a) * R_gimbal_cam(); }

Mat3 R_body_cam(const Mat3& R_world_body, const GimbalAngles& a, bool stabilized) {
  if (!stabilized) return R_base_cam(a);
  return R_world_body.transpose() * R_world_level(R_world_body) * R_base_cam(a);
}

GimbalAngles pointing_angles(const Vec3& dir_body, double yaw_hint_rad) {
  const double horizontal = std::hypot(dir_body.x(), dir_body.y());
  GimbalAngles a;
  a.yaw_rad = horizontal > 1e-12 * dir_body.norm() ? std::atan2(dir_body.y(), dir_body.x()) : yaw_hint_rad;
  a.pitch_rad = std::atan2(-dir_body.z(), horizontal);
  return a;
}

Mat3 R_world_level(const Mat3& R_world_body) {
  const double yaw = std::atan2(R_world_body(1, 0), R_world_body(0, 0));
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

}  // namespace skytrack::estimation

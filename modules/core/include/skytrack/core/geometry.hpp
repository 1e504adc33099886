#pragma once
// Rigid-body geometry with the T_a_b convention: T_a_b is the pose of frame b expressed in frame a;
// it maps p_b to p_a, so adjacent letters cancel: T_world_cam = T_world_body * T_body_gimbal * T_gimbal_cam.
// Frames (docs/ARCHITECTURE.md): world NED, body FRD, gimbal, camera optical (x right, y down, z forward).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skytrack {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// SE(3) element stored as a unit quaternion and a translation.
class Pose3 {
 public:
  Pose3() = default;
  Pose3(const Quat& q_a_b, const Vec3& t_a_b) : q_(q_a_b.normalized()), t_(t_a_b) {}
  Pose3(const Mat3& R_a_b, const Vec3& t_a_b) : q_(Quat(R_a_b).normalized()), t_(t_a_b) {}

  static Pose3 identity() { return {}; }

  [[nodiscard]] const Quat& rotation() const { return q_; }
  [[nodiscard]] Mat3 rotation_matrix() const { return q_.toRotationMatrix(); }
  [[nodiscard]] const Vec3& translation() const { return t_; }

  // p_a = T_a_b * p_b
  Vec3 operator*(const Vec3& p_b) const { return q_ * p_b + t_; }
  // T_a_c = T_a_b * T_b_c
  Pose3 operator*(const Pose3& T_b_c) const { return {q_ * T_b_c.q_, q_ * T_b_c.t_ + t_}; }
  // T_b_a = T_a_b.inverse()
  [[nodiscard]] Pose3 inverse() const {
    const Quat qi = q_.conjugate();
    return {qi, -(qi * t_)};
  }
  [[nodiscard]] Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = rotation_matrix();
    iso.translation() = t_;
    return iso;
  }

 private:
  Quat q_ = Quat::Identity();
  Vec3 t_ = Vec3::Zero();
};

// Rotation from Z-Y-X (yaw, pitch, roll) Euler angles in radians, aerospace convention:
// R_world_body = Rz(yaw) * Ry(pitch) * Rx(roll).
Mat3 rotation_from_ypr(double yaw_rad, double pitch_rad, double roll_rad);
// Inverse of rotation_from_ypr; returns (yaw, pitch, roll) in radians.
Vec3 ypr_from_rotation(const Mat3& R);

constexpr double kPi = 3.14159265358979323846;
constexpr double deg_to_rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad_to_deg(double rad) { return rad * 180.0 / kPi; }
// Wraps an angle to (-pi, pi].
double wrap_angle(double rad);

}  // namespace skytrack

// Seed 003's visual servoing laws; see visual_servo.hpp.
#include "skytrack/servo/visual_servo.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skytrack::servo {

Vec2 normalised_from_pixel(const Vec2& uv, const CameraIntrinsics& k) {
  return {(uv.x() - k.cx_px) / k.fx_px, (uv.y() - k.cy_px) / k.fy_px};  // eq. 2.14
}

Vec2 pixel_from_normalised(const Vec2& xy, const CameraIntrinsics& k) {
  return {k.fx_px * xy.x() + k.cx_px, k.fy_px * xy.y() + k.cy_px};  // eq. 2.4 with s_theta = 0
}

Mat26 point_interaction_matrix(const Vec2& xy, double z) {
  const double x = xy.x(), y = xy.y();
  Mat26 l;
  // Eq. 2.19.
  l << -1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y,
       0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x;
  return l;
}

namespace {
Status check_features(const std::vector<PointFeature>& f, const char* which) {
  if (f.empty()) return make_error(ErrorCode::kInvalidArgument, std::string("servo: no ") + which + " features");
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!(f[i].depth_m > 0.0) || !std::isfinite(f[i].depth_m) || !f[i].xy.allFinite())
      return make_error(ErrorCode::kInvalidArgument, std::string("servo: ") + which + " feature " + std::to_string(i) +
                                                         " needs finite coordinates and a depth > 0, got depth " +
                                                         std::to_string(f[i].depth_m));
  }
  return ok_status();
}
}  // namespace

Result<Eigen::MatrixXd> interaction_matrix(const std::vector<PointFeature>& features) {
  if (auto s = check_features(features, "current"); !s) return s.error();
  Eigen::MatrixXd l(2 * features.size(), 6);
  for (std::size_t i = 0; i < features.size(); ++i) l.block<2, 6>(2 * i, 0) = point_interaction_matrix(features[i].xy, features[i].depth_m);
  return l;
}

const char* to_string(LeEstimate e) {
  switch (e) {
    case LeEstimate::kCurrent: return "current";
    case LeEstimate::kDesired: return "desired";
    case LeEstimate::kMean: return "mean";
  }
  return "?";
}

Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& m) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  const double tol = std::numeric_limits<double>::epsilon() * std::max(m.rows(), m.cols()) * (s.size() ? s(0) : 0.0);
  Eigen::VectorXd s_inv = s;
  for (Eigen::Index i = 0; i < s.size(); ++i) s_inv(i) = s(i) > tol ? 1.0 / s(i) : 0.0;
  return svd.matrixV() * s_inv.asDiagonal() * svd.matrixU().transpose();
}

Result<Eigen::MatrixXd> estimate_pinv(const Eigen::MatrixXd& l, const Eigen::MatrixXd& l_star, LeEstimate estimate) {
  if (l.rows() != l_star.rows() || l.cols() != l_star.cols())
    return make_error(ErrorCode::kInvalidArgument, "servo: the current and desired interaction matrices differ in shape");
  switch (estimate) {
    case LeEstimate::kCurrent: return pseudo_inverse(l);                  // eq. 2.20
    case LeEstimate::kDesired: return pseudo_inverse(l_star);             // eq. 2.21
    case LeEstimate::kMean: return pseudo_inverse(0.5 * (l + l_star));    // eq. 2.22
  }
  return make_error(ErrorCode::kInvalidArgument, "servo: unknown L_e estimate");
}

Eigen::VectorXd saturate_each(const Eigen::VectorXd& e, double limit) {
  if (!(limit > 0.0)) return e;
  return e.cwiseMax(-limit).cwiseMin(limit);
}

Result<Vec6> ibvs_velocity(const std::vector<PointFeature>& current, const std::vector<PointFeature>& desired, double lambda,
                           LeEstimate estimate, double max_error) {
  if (!(lambda > 0.0) || !std::isfinite(lambda))
    return make_error(ErrorCode::kInvalidArgument, "servo: lambda must be > 0, got " + std::to_string(lambda));
  if (!(max_error >= 0.0)) return make_error(ErrorCode::kInvalidArgument, "servo: max_error must be >= 0");
  if (current.size() != desired.size())
    return make_error(ErrorCode::kInvalidArgument, "servo: " + std::to_string(current.size()) + " current features but " +
                                                       std::to_string(desired.size()) + " desired ones");
  if (auto s = check_features(desired, "desired"); !s) return s.error();
  auto l = interaction_matrix(current);
  if (!l) return l.error();
  Eigen::MatrixXd l_star(l->rows(), 6);
  Eigen::VectorXd e(l->rows());
  for (std::size_t i = 0; i < current.size(); ++i) {
    l_star.block<2, 6>(2 * i, 0) = point_interaction_matrix(desired[i].xy, desired[i].depth_m);
    e.segment<2>(2 * i) = current[i].xy - desired[i].xy;  // eq. 2.8: e = s - s*
  }
  auto l_pinv = estimate_pinv(*l, l_star, estimate);
  if (!l_pinv) return l_pinv.error();
  return Vec6(-lambda * (*l_pinv) * saturate_each(e, max_error));  // eq. 2.13
}

Vec2 ibvs_translation_xy(const Vec2& xy, const Vec2& xy_desired, double z, double z_desired, double lambda, LeEstimate estimate) {
  double z_hat = z;  // eq. 2.20
  if (estimate == LeEstimate::kDesired) z_hat = z_desired;  // eq. 2.21
  if (estimate == LeEstimate::kMean) z_hat = 2.0 * z * z_desired / (z + z_desired);  // eq. 2.22: (-(1/Z + 1/Z*)/2 I)^+
  // Eq. 2.13 with L_e^+ = -Z_hat I, the inverse of eq. 4.6.
  return lambda * z_hat * (xy - xy_desired);
}

Vec6 pbvs_velocity(const Vec3& t, const Vec3& t_star, const Mat3& R_desired_cam, double lambda) {
  const Eigen::AngleAxisd aa(R_desired_cam);
  const Vec3 theta_u = aa.angle() * aa.axis();
  Vec6 v;
  v.head<3>() = -lambda * ((t_star - t) + t.cross(theta_u));  // eq. 2.26 (C&H 2006 eq. 24)
  v.tail<3>() = -lambda * theta_u;
  return v;
}

Status validate(const CentroidServoParams& params) {
  struct Check {
    std::string error;
    void field(const char* key, double& v, double lo, double hi) {
      if (error.empty() && !(v >= lo && v <= hi))
        error = std::string("servo: ") + key + " = " + std::to_string(v) + " is outside the allowed range [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]";
    }
  } check;
  CentroidServoParams p = params;
  p.visit(check);
  if (!check.error.empty()) return make_error(ErrorCode::kInvalidArgument, check.error);
  return ok_status();
}

Vec2 ibvs_centroid_thesis(const Vec2& centroid_px, const Vec2& desired_px, double depth_m, const CentroidServoParams& p) {
  const Eigen::Vector2d e = saturate_each(centroid_px - desired_px, p.max_error_px);
  return {p.ibvs_lambda_x * e.x() / depth_m, p.ibvs_lambda_y * e.y() / depth_m};  // eq. 4.5
}

Vec2 pbvs_centroid_thesis(const Vec3& t, const Vec3& t_star, const CentroidServoParams& p) {
  const Eigen::Vector2d e = saturate_each((t - t_star).head<2>(), p.max_error_m);
  return {-p.pbvs_lambda_x * e.x(), -p.pbvs_lambda_y * e.y()};  // eq. 4.3, L_e^+ = -I (eq. 4.4)
}

Mat3 R_cam_drone_bottom() {
  Mat3 r;
  r << 0, 1, 0, -1, 0, 0, 0, 0, 1;  // eq. 4.2
  return r;
}

Mat3 R_fixed_drone(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) * Eigen::AngleAxisd(roll, Vec3::UnitX()))
      .toRotationMatrix();
}

std::optional<Vec3> target_in_camera(const Vec2& centroid_px, const CameraIntrinsics& k, const Mat3& R_cam_fixed, double height_m) {
  if (!(height_m > 0.0)) return std::nullopt;
  // Eq. 2.5 with (X_f, Y_f, Z_f) = 0: t_cf = Z_c K_int^-1 (u, v, 1)^T = Z_c r, r_z = 1.
  const Vec2 xy = normalised_from_pixel(centroid_px, k);
  const Vec3 r(xy.x(), xy.y(), 1.0);
  // The camera centre in f is c_f = -R_cf^T t_cf; it lies height_m above the ground (c_f,z = -h, z
  // down), so Z_c (R_cf^T r)_z = h.
  const double along_down = R_cam_fixed.col(2).dot(r);
  if (!(along_down > 1e-9)) return std::nullopt;
  return Vec3(height_m / along_down * r);
}

}  // namespace skytrack::servo

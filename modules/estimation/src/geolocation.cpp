#include "skytrack/estimation/geolocation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "skytrack/core/random.hpp"

namespace skytrack::estimation {

namespace {

// The eight scalar inputs of eq. 1-2 that carry noise, in this order.
enum InputIndex { kU, kV, kGimbalYaw, kGimbalPitch, kRoll, kPitch, kHeading, kAltitude, kInputs };
using InputVec = Eigen::Matrix<double, kInputs, 1>;

InputVec pack(const GeolocationInput& in) {
  const Vec3 ypr = ypr_from_rotation(in.R_world_base);
  InputVec x;
  x << in.uv_px.x(), in.uv_px.y(), in.gimbal.yaw_rad, in.gimbal.pitch_rad, ypr[2], ypr[1], ypr[0], in.altitude_m;
  return x;
}

GeolocationInput unpack(const InputVec& x, const GeolocationInput& like) {
  GeolocationInput in = like;
  in.uv_px = Vec2(x[kU], x[kV]);
  in.gimbal = GimbalAngles{x[kGimbalYaw], x[kGimbalPitch]};
  in.R_world_base = rotation_from_ypr(x[kHeading], x[kPitch], x[kRoll]);
  in.altitude_m = x[kAltitude];
  return in;
}

InputVec sigmas(const GeolocationNoise& n) {
  InputVec s;
  s << n.pixel_sigma_px, n.pixel_sigma_px, deg_to_rad(n.gimbal_angle_sigma_deg), deg_to_rad(n.gimbal_angle_sigma_deg),
      deg_to_rad(n.roll_sigma_deg), deg_to_rad(n.pitch_sigma_deg), deg_to_rad(n.heading_sigma_deg), n.altitude_sigma_m;
  return s;
}

// Central-difference steps per input (px, rad, m): small against any realistic noise.
InputVec steps() {
  InputVec h;
  h << 1e-3, 1e-3, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-5;
  return h;
}

// Jacobian of g(input) by central differences; g returns nullopt when the geometry fails.
template <int Rows, class G>
std::optional<Eigen::Matrix<double, Rows, kInputs>> numeric_jacobian(const GeolocationInput& in, G&& g) {
  const InputVec x0 = pack(in);
  const InputVec h = steps();
  Eigen::Matrix<double, Rows, kInputs> J;
  for (int i = 0; i < kInputs; ++i) {
    InputVec xp = x0, xm = x0;
    xp[i] += h[i];
    xm[i] -= h[i];
    const auto fp = g(unpack(xp, in));
    const auto fm = g(unpack(xm, in));
    if (!fp || !fm) return std::nullopt;
    J.col(i) = (*fp - *fm) / (2.0 * h[i]);
  }
  return J;
}

}  // namespace

Result<RelativeTarget> locate_target(const PinholeCamera& camera, const GeolocationInput& in,
                                     const GeolocationParams& params) {
  if (!(in.altitude_m > 0.0) || !std::isfinite(in.altitude_m))
    return make_error(ErrorCode::kInvalidArgument,
                      "locate_target: altitude_m must be positive and finite, got " + std::to_string(in.altitude_m));
  if (!in.uv_px.allFinite()) return make_error(ErrorCode::kInvalidArgument, "locate_target: uv_px is not finite");

  // Eq. 1: bearing ray of the pixel, rotated camera -> gimbal -> body -> heading-level frame.
  const Vec3 r_cam = camera.unproject(in.uv_px);
  const Mat3 R_wl = R_world_level(in.R_world_base);
  const Mat3 R_level_body = R_wl.transpose() * in.R_world_base;
  const Vec3 r_level = R_level_body * (R_base_cam(in.gimbal) * r_cam);

  const Vec3 p_level_cam = R_level_body * in.p_body_cam_m;
  const double cam_height_m = in.altitude_m - p_level_cam.z();
  if (!(cam_height_m > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "locate_target: the camera is not above the ground plane");

  const double off_nadir = std::acos(std::clamp(r_level.z(), -1.0, 1.0));
  if (off_nadir > deg_to_rad(params.max_off_nadir_deg))
    return make_error(ErrorCode::kInvalidArgument,
                      "locate_target: line of sight is " + std::to_string(rad_to_deg(off_nadir)) +
                          " deg from the nadir, beyond max_off_nadir_deg = " + std::to_string(params.max_off_nadir_deg));

  // Eq. 2: scale the ray by h / z_t so it ends on the ground; d is its horizontal length.
  RelativeTarget out;
  out.p_level_target_m = p_level_cam + (cam_height_m / r_level.z()) * r_level;
  out.distance_m = std::hypot(out.p_level_target_m.x(), out.p_level_target_m.y());
  out.bearing_rad = std::atan2(out.p_level_target_m.y(), out.p_level_target_m.x());
  out.off_nadir_rad = off_nadir;
  out.p_world_rel_m = R_wl * out.p_level_target_m;
  return out;
}

std::optional<Vec2> project_relative_point(const PinholeCamera& camera, const GeolocationInput& in,
                                           const Vec3& p_world_rel_m) {
  // locate_target puts the camera at R_level_body * p_body_cam_m in the level frame, i.e. at
  // R_world_base * p_body_cam_m in world axes, and turns the ray by R_world_base * R_base_cam.
  const Vec3 p_world_cam_rel = in.R_world_base * in.p_body_cam_m;
  const Vec3 dir_cam = R_base_cam(in.gimbal).transpose() * (in.R_world_base.transpose() * (p_world_rel_m - p_world_cam_rel));
  return camera.project(dir_cam);
}

std::optional<Vec3> intersect_ground_plane(const PinholeCamera& camera, const Pose3& T_world_cam, const Vec2& uv_px,
                                           double ground_z_m) {
  const Vec3 ray_world = T_world_cam.rotation() * camera.unproject(uv_px);
  const Vec3& origin = T_world_cam.translation();
  if (std::abs(ray_world.z()) < 1e-12) return std::nullopt;
  const double s = (ground_z_m - origin.z()) / ray_world.z();
  if (!(s > 0.0)) return std::nullopt;
  return origin + s * ray_world;
}

Result<Mat2> horizontal_covariance(const PinholeCamera& camera, const GeolocationInput& input,
                                   const GeolocationNoise& noise, const GeolocationParams& params) {
  auto centre = locate_target(camera, input, params);
  if (!centre) return centre.error();
  const auto J = numeric_jacobian<2>(input, [&](const GeolocationInput& in) -> std::optional<Vec2> {
    auto r = locate_target(camera, in, params);
    if (!r) return std::nullopt;
    return Vec2(r->p_world_rel_m.x(), r->p_world_rel_m.y());
  });
  if (!J)
    return make_error(ErrorCode::kInvalidArgument,
                      "horizontal_covariance: the line of sight is at the edge of the valid range");
  const InputVec s = sigmas(noise);
  const Eigen::Matrix<double, kInputs, kInputs> Sigma = s.cwiseProduct(s).asDiagonal();
  return Mat2(*J * Sigma * J->transpose());
}

Result<DistanceErrorStats> distance_estimation_error(const PinholeCamera& true_camera, const PinholeCamera& model_camera,
                                                     const DistanceErrorCase& c, const GeolocationNoise& noise,
                                                     int samples, uint64_t seed, const GeolocationParams& params) {
  if (samples < 1)
    return make_error(ErrorCode::kInvalidArgument,
                      "distance_estimation_error: samples must be >= 1, got " + std::to_string(samples));
  const auto& k = true_camera.intrinsics();

  // True scene: the target at the given pixel offset of the true camera.
  GeolocationInput truth;
  truth.uv_px = Vec2(k.cx_px, k.cy_px) + c.target_offset_px;
  truth.gimbal = GimbalAngles{c.gimbal_yaw_rad, pitch_from_off_nadir(c.off_nadir_rad)};
  truth.R_world_base = rotation_from_ypr(0.0, c.vehicle_pitch_rad, c.vehicle_roll_rad);
  truth.altitude_m = c.altitude_m;
  auto true_target = locate_target(true_camera, truth, params);
  if (!true_target) return true_target.error();
  const double d_true = true_target->distance_m;
  if (!(d_true > 1e-9))
    return make_error(ErrorCode::kInvalidArgument,
                      "distance_estimation_error: the target is straight below the camera; delta_d is undefined");

  DistanceErrorStats st;
  st.true_distance_m = d_true;

  // First-order RMS through the model camera at the true pixel.
  const auto J = numeric_jacobian<1>(truth, [&](const GeolocationInput& in) -> std::optional<Eigen::Matrix<double, 1, 1>> {
    auto r = locate_target(model_camera, in, params);
    if (!r) return std::nullopt;
    return Eigen::Matrix<double, 1, 1>(r->distance_m);
  });
  const InputVec s = sigmas(noise);
  if (J) st.linearized_rms_relative = std::sqrt((*J * s.cwiseProduct(s).asDiagonal() * J->transpose())(0, 0)) / d_true;

  Rng rng(seed, "distance_estimation_error");
  const InputVec x_true = pack(truth);
  double sum = 0, sum_sq = 0, sum_abs = 0;
  for (int i = 0; i < samples; ++i) {
    InputVec x = x_true;
    for (int j = 0; j < kInputs; ++j) x[j] += rng.normal(0.0, s[j]);
    auto est = locate_target(model_camera, unpack(x, truth), params);
    if (!est) {
      ++st.rejected;
      continue;
    }
    const double delta = (est->distance_m - d_true) / d_true;
    sum += delta;
    sum_sq += delta * delta;
    sum_abs += std::abs(delta);
    ++st.samples;
  }
  if (st.samples > 0) {
    st.mean_relative = sum / st.samples;
    st.rms_relative = std::sqrt(sum_sq / st.samples);
    st.mean_abs_relative = sum_abs / st.samples;
  }
  return st;
}

Result<std::vector<DistanceErrorCell>> distance_error_map(const PinholeCamera& true_camera,
                                                          const PinholeCamera& model_camera,
                                                          const std::vector<double>& off_nadir_rad,
                                                          const std::vector<double>& gimbal_yaw_rad,
                                                          const DistanceErrorCase& base, const GeolocationNoise& noise,
                                                          int samples, uint64_t seed, const GeolocationParams& params) {
  std::vector<DistanceErrorCell> cells;
  cells.reserve(off_nadir_rad.size() * gimbal_yaw_rad.size());
  for (double theta : off_nadir_rad) {
    for (double yaw : gimbal_yaw_rad) {
      DistanceErrorCase c = base;
      c.off_nadir_rad = theta;
      c.gimbal_yaw_rad = yaw;
      auto st = distance_estimation_error(true_camera, model_camera, c, noise, samples, seed, params);
      if (!st)
        return make_error(st.error().code, "distance_error_map: cell (off-nadir " + std::to_string(rad_to_deg(theta)) +
                                               " deg, yaw " + std::to_string(rad_to_deg(yaw)) + " deg): " +
                                               st.error().message);
      cells.push_back(DistanceErrorCell{theta, yaw, *st});
    }
  }
  return cells;
}

}  // namespace skytrack::estimation

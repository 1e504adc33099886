#pragma once
// Pinhole camera with OpenCV's radial-tangential ("plumb_bob") distortion k1 k2 p1 p2 [k3].
// Camera optical frame: x right, y down, z forward; pixels: origin at the top-left pixel's centre,
// u right, v down (the OpenCV convention).
// Loads OpenCV calibration files (cv::FileStorage YAML/XML with camera_matrix and
// distortion_coefficients) and ROS camera_info YAML (camera_matrix.data, distortion_coefficients.data).

#include <array>
#include <optional>
#include <string>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"

namespace skytrack {

struct CameraIntrinsics {
  int width_px = 640;    // image width in pixels
  int height_px = 480;   // image height in pixels
  double fx_px = 500.0;  // focal length in pixels along u
  double fy_px = 500.0;  // focal length in pixels along v
  double cx_px = 319.5;  // principal point u
  double cy_px = 239.5;  // principal point v
  // k1, k2, p1, p2, k3 (OpenCV order); zeros = no distortion.
  std::array<double, 5> distortion{0, 0, 0, 0, 0};
};

class PinholeCamera {
 public:
  PinholeCamera() = default;
  explicit PinholeCamera(const CameraIntrinsics& intrinsics);

  // Validates the intrinsics (positive size and focal lengths, finite values).
  static Result<PinholeCamera> create(const CameraIntrinsics& intrinsics);
  // Ideal camera of the given size and horizontal field of view, principal point at the centre.
  static PinholeCamera from_hfov(int width_px, int height_px, double hfov_rad);

  [[nodiscard]] const CameraIntrinsics& intrinsics() const { return k_; }
  [[nodiscard]] bool has_distortion() const;

  // Projects a point in the camera optical frame; nullopt when it is behind the camera (z <= 0).
  [[nodiscard]] std::optional<Vec2> project(const Vec3& p_cam) const;
  // Projection with its 2x3 Jacobian d(uv)/d(p_cam).
  [[nodiscard]] std::optional<Vec2> project(const Vec3& p_cam, Eigen::Matrix<double, 2, 3>* J) const;
  // Unit bearing ray in the camera frame for a pixel (undistorts iteratively).
  [[nodiscard]] Vec3 unproject(const Vec2& uv_px) const;

  // Normalised image coordinates <-> distorted normalised coordinates.
  [[nodiscard]] Vec2 distort(const Vec2& xy) const;
  [[nodiscard]] Vec2 undistort(const Vec2& xy_distorted) const;

 private:
  CameraIntrinsics k_{};
};

// Reads an OpenCV (cv::FileStorage) or ROS camera_info calibration file; the format is detected
// from the keys. Errors name the file and the missing or malformed key.
Result<PinholeCamera> load_camera(const std::string& path);

}  // namespace skytrack

#pragma once
// Visual servoing laws of seed 003 (Pereira, "Visual servo control of a quadrotor", AR.Drone 2.0),
// pure functions of plain values. Equation and table numbers are the thesis's; the general case is
// the textbook law it follows (Chaumette & Hutchinson, "Visual servo control, Part I", IEEE RAM 2006,
// the thesis's reference [21]).
//
// Frames and units. Camera optical frame c: x right, y down, z forward (the project's convention; for
// the AR.Drone's bottom camera z points at the ground). A camera twist v_cam = (v, omega) is the
// camera's velocity relative to the static scene, in camera axes, m/s and rad/s (eq. 2.16: a static
// point moves as p_dot = -v - omega x p). Normalised image coordinates (x, y) = (X/Z, Y/Z) (eq.
// 2.14); pixels (u, v) with origin at the top-left pixel's centre, through CameraIntrinsics (fx = f
// s_x, fy = f s_y, the thesis's skew s_theta = 0 in eq. 4.7 and 4.8). The PBVS fixed frame f has its
// origin at the target's centroid on the ground plane and z down (NED-like), so a camera h metres
// above the ground is at z = -h.
//
// The thesis's centroid laws (eq. 4.3 and 4.5) as printed, with Table 4.2's gains (negative for IBVS,
// positive for PBVS), give the velocity reference of its Simulink model, whose sign convention it does
// not state; on a kinematic camera they converge when their output is the scene's velocity relative to
// the camera, v_cam = -output (checked in the tests). Eq. 4.5 divides the pixel error by Z_c where
// the inverse of its own eq. 4.6 would multiply by it; it is implemented as printed
// (ibvs_centroid_thesis) beside the law that follows from eq. 2.13 and 4.6 (ibvs_translation_xy).

#include <Eigen/Core>

#include <optional>
#include <vector>

#include "skytrack/core/camera.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"

namespace skytrack::servo {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat26 = Eigen::Matrix<double, 2, 6>;

// Eq. 2.14: normalised coordinates of a pixel (no distortion: the thesis's camera model has none).
Vec2 normalised_from_pixel(const Vec2& uv_px, const CameraIntrinsics& k);
Vec2 pixel_from_normalised(const Vec2& xy, const CameraIntrinsics& k);

// Eq. 2.19: the interaction matrix of a point feature at normalised (x, y) and depth Z_c (> 0, m), so
// that (x_dot, y_dot) = L_e v_cam (eq. 2.18).
Mat26 point_interaction_matrix(const Vec2& xy, double depth_m);

struct PointFeature {
  Vec2 xy;         // normalised image coordinates (eq. 2.14)
  double depth_m;  // Z_c of the point in the camera frame, m (> 0)
};

// The 2N x 6 interaction matrix of N point features stacked (Chaumette & Hutchinson 2006 sec. IV-A;
// four points, a rectangle's corners, constrain all six degrees of freedom). Error: empty, depth <= 0.
Result<Eigen::MatrixXd> interaction_matrix(const std::vector<PointFeature>& features);

// The three estimates of L_e^+ (sec. 2.2.1).
enum class LeEstimate {
  kCurrent,  // eq. 2.20: L_e^+ of the current features and depths
  kDesired,  // eq. 2.21: L_e*^+ of the desired features and depths (constant)
  kMean,     // eq. 2.22: (1/2 (L_e + L_e*))^+ (Chaumette & Hutchinson 2006 eq. 17; the thesis prints the 1/2 outside)
};
const char* to_string(LeEstimate e);  // "current", "desired", "mean"

// Moore-Penrose pseudo-inverse (eq. 2.13's (L^T L)^-1 L^T for a full-column-rank L), by SVD.
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& m);

// The estimate of L_e^+ from the current and desired interaction matrices. Error: shapes differ.
Result<Eigen::MatrixXd> estimate_pinv(const Eigen::MatrixXd& l_current, const Eigen::MatrixXd& l_desired, LeEstimate estimate);

// Eq. 2.13 with e = s - s* (eq. 2.8): v_cam = -lambda L_e^+ e for point features, six DOF. lambda > 0,
// 1/s. max_error (> 0, normalised units) saturates each component of e first (sec. 5.2); 0: none.
// Errors: different feature counts, empty, bad depth, lambda <= 0, max_error < 0.
Result<Vec6> ibvs_velocity(const std::vector<PointFeature>& current, const std::vector<PointFeature>& desired, double lambda,
                           LeEstimate estimate, double max_error = 0.0);

// Sec. 5.2: each component of e clamped to [-limit, limit] (limit <= 0: unchanged).
Eigen::VectorXd saturate_each(const Eigen::VectorXd& e, double limit);

// Eq. 4.6 into eq. 2.13: the centroid at constant altitude and heading, only v_x, v_y controlled.
// L_e = -I / Z (4.6), so v = lambda Z_hat (s - s*) in normalised coordinates, Z_hat = Z (current, eq.
// 2.20), Z* (desired, 2.21) or the Z of (1/2 (L_e + L_e*)) (mean, 2.22: the harmonic mean). lambda > 0.
Vec2 ibvs_translation_xy(const Vec2& xy, const Vec2& xy_desired, double depth_m, double depth_desired_m, double lambda,
                         LeEstimate estimate);

// PBVS, six DOF (sec. 2.2.2, eq. 2.23-2.26; Chaumette & Hutchinson 2006 sec. V-A): s = (t_cf, theta u)
// with t_cf the target frame's origin in the current camera frame and theta u the axis-angle of
// R_desired_cam (the current camera's orientation in the desired camera's frame), e = (t_cf - t*_cf,
// theta u) (eq. 2.23). v = -lambda ((t*_cf - t_cf) + [t_cf]x theta u), omega = -lambda theta u: the
// textbook form of eq. 2.26, which prints the product with t* as a transpose. Both parts of e then
// decay as exp(-lambda t) and the target's origin moves on a straight line in the image. lambda > 0.
Vec6 pbvs_velocity(const Vec3& t_cam_target_m, const Vec3& t_cam_target_desired_m, const Mat3& R_desired_cam, double lambda);

// Table 4.2 and the error saturation of sec. 5.2.
struct CentroidServoParams {
  double ibvs_lambda_x = -0.0001;  // IBVS gain on x_i,p; Table 4.2
  double ibvs_lambda_y = -0.0001;  // IBVS gain on y_i,p; Table 4.2
  double pbvs_lambda_x = 0.1;      // PBVS gain on t_cf,x, 1/s; Table 4.2
  double pbvs_lambda_y = 0.1;      // PBVS gain on t_cf,y, 1/s; Table 4.2
  // Sec. 5.2 saturates the error of both laws; the thesis gives no limit. 0: no saturation (the
  // classical laws of sec. 5.1). skytrack
  double max_error_px = 0.0;       // IBVS: each pixel error component limited to this, px
  double max_error_m = 0.0;        // PBVS: each position error component limited to this, m

  template <class V>
  void visit(V& v) {
    v.field("ibvs_lambda_x", ibvs_lambda_x, -1.0, 1.0);
    v.field("ibvs_lambda_y", ibvs_lambda_y, -1.0, 1.0);
    v.field("pbvs_lambda_x", pbvs_lambda_x, -10.0, 10.0);
    v.field("pbvs_lambda_y", pbvs_lambda_y, -10.0, 10.0);
    v.field("max_error_px", max_error_px, 0.0, 10000.0);
    v.field("max_error_m", max_error_m, 0.0, 1000.0);
  }
};
// Checks visit()'s ranges; the error names the field.
Status validate(const CentroidServoParams& p);

// Eq. 4.5 as printed: (v_x, v_y) = lambda (x_i,p - x*_i,p) / Z_c, pixels, with Table 4.2's lambda; depth_m > 0.
Vec2 ibvs_centroid_thesis(const Vec2& centroid_px, const Vec2& desired_px, double depth_m, const CentroidServoParams& p);
// Eq. 4.3 with eq. 4.4's L_e^+ = -I: (v_x, v_y) = -lambda (t_cf - t*_cf) in x and y, m.
Vec2 pbvs_centroid_thesis(const Vec3& t_cam_target_m, const Vec3& t_cam_target_desired_m, const CentroidServoParams& p);

// Eq. 4.2: R_cd, the rotation from the AR.Drone's body frame d to its bottom camera's frame c.
Mat3 R_cam_drone_bottom();
// The drone's attitude as R_fd (roll, pitch, yaw, rad; Z-Y-X order): maps drone-frame vectors to the fixed frame.
Mat3 R_fixed_drone(double roll_rad, double pitch_rad, double yaw_rad);

// Sec. 4.1: the target's position in the camera frame, t_cf, from its centroid (eq. 2.5 with the
// target at the fixed frame's origin, X_f = Y_f = Z_f = 0): Z_c (u, v, 1)^T = K_int t_cf, with Z_c fixed
// by the camera's height above the ground plane and R_cf = R_cd R_fd^T. nullopt when the pixel's ray
// does not meet the ground in front of the camera, or height_m <= 0.
std::optional<Vec3> target_in_camera(const Vec2& centroid_px, const CameraIntrinsics& k, const Mat3& R_cam_fixed, double height_m);

}  // namespace skytrack::servo

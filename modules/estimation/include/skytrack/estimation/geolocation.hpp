#pragma once
// Target geolocation from the gimbal camera (seed 000 section IV-A, eq. 1-2).
//
// Eq. 1: p_B ~ R_BC K^-1 (u, v, 1)^T, the bearing ray of the target pixel in the vehicle frame.
// Eq. 2: d = h / z_t * sqrt(x_t^2 + y_t^2), the horizontal distance to where that ray meets the
// ground, h metres below. Eq. 2 scales the ray by h / z_t, which is right only in a frame whose z
// axis is vertical; the paper's body frame is that frame when the vehicle is level. Here the ray is
// rotated by the full attitude into the heading-level frame (NED turned by the vehicle yaw) first,
// so eq. 2 holds for any roll and pitch; for a level vehicle it is the paper's formula verbatim.
// K^-1 is PinholeCamera::unproject, which also removes lens distortion.
//
// Also: the general intersection of a pixel ray with a ground plane using core's PinholeCamera and
// Pose3, the first-order covariance of the located target, and the distance-estimation error model
// behind the Fig. 8 reproduction (error over gimbal pitch and yaw for given noise).

#include <cstdint>
#include <optional>
#include <vector>

#include "skytrack/core/camera.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/estimation/gimbal.hpp"

namespace skytrack::estimation {

using Mat2 = Eigen::Matrix2d;

struct GeolocationParams {
  double max_off_nadir_deg = 85.0;  // lines of sight flatter than this are rejected (d -> infinity); deg
  template <class V>
  void visit(V& v) {
    v.field("max_off_nadir_deg", max_off_nadir_deg, 1.0, 89.9);
  }
};

// One observation of the target, all at the image's capture time.
struct GeolocationInput {
  Vec2 uv_px{0, 0};                        // target pixel (e.g. the box's bottom-centre or centre)
  GimbalAngles gimbal;                     // gimbal angles relative to the gimbal's base
  Mat3 R_world_base = Mat3::Identity();    // the gimbal's base in the world (NED): the body's attitude, or
                                           // for a stabilised gimbal the heading-level frame Rz(yaw)
  double altitude_m = 5.0;                 // height of the vehicle above the target's ground plane
  Vec3 p_body_cam_m = Vec3::Zero();        // camera position in the body frame (seed 000: neglected)
};

struct RelativeTarget {
  Vec3 p_level_target_m = Vec3::Zero();    // target relative to the vehicle, heading-level frame
  Vec3 p_world_rel_m = Vec3::Zero();       // the same vector in world (NED) axes
  double distance_m = 0.0;                 // eq. 2: horizontal distance d
  double bearing_rad = 0.0;                // sigma_d = atan2(y, x) in the heading-level frame
  double off_nadir_rad = 0.0;              // angle between the line of sight and the nadir
};

// Eq. 1-2. Errors: non-positive altitude, or a line of sight above max_off_nadir_deg.
Result<RelativeTarget> locate_target(const PinholeCamera& camera, const GeolocationInput& input,
                                     const GeolocationParams& params = {});

// The inverse of eq. 1-2, with the same geometry (camera offset and attitude as locate_target applies
// them; in.uv_px is not used): the pixel where a point p_world_rel_m relative to the vehicle (world NED
// axes; a point on the target's plane has z = in.altitude_m) appears; none behind the camera.
std::optional<Vec2> project_relative_point(const PinholeCamera& camera, const GeolocationInput& in,
                                           const Vec3& p_world_rel_m);

// The ray through uv_px from a camera at T_world_cam, intersected with the horizontal plane
// z_world = ground_z_m (NED, z down). nullopt when the ray does not reach the plane ahead.
std::optional<Vec3> intersect_ground_plane(const PinholeCamera& camera, const Pose3& T_world_cam,
                                           const Vec2& uv_px, double ground_z_m);

// Standard deviations of the inputs of eq. 1-2.
struct GeolocationNoise {
  double pixel_sigma_px = 2.0;           // tracker box centre noise; px (assumed, KCF on 640x360)
  double gimbal_angle_sigma_deg = 0.3;   // gimbal encoder/IMU angle noise, each axis; deg (assumed)
  double roll_sigma_deg = 0.5;           // vehicle roll estimate noise; deg (assumed)
  double pitch_sigma_deg = 0.5;          // vehicle pitch estimate noise; deg (assumed)
  double heading_sigma_deg = 1.0;        // vehicle heading estimate noise; deg (assumed)
  double altitude_sigma_m = 0.2;         // barometer/ultrasonic altitude noise; m (assumed)
  template <class V>
  void visit(V& v) {
    v.field("pixel_sigma_px", pixel_sigma_px, 0.0, 100.0);
    v.field("gimbal_angle_sigma_deg", gimbal_angle_sigma_deg, 0.0, 30.0);
    v.field("roll_sigma_deg", roll_sigma_deg, 0.0, 30.0);
    v.field("pitch_sigma_deg", pitch_sigma_deg, 0.0, 30.0);
    v.field("heading_sigma_deg", heading_sigma_deg, 0.0, 90.0);
    v.field("altitude_sigma_m", altitude_sigma_m, 0.0, 100.0);
  }
};

// First-order covariance (m^2) of the horizontal target position (north, east) relative to the
// vehicle, propagated from `noise` through eq. 1-2 by central differences. Feeds the IMM-EKF's R.
Result<Mat2> horizontal_covariance(const PinholeCamera& camera, const GeolocationInput& input,
                                   const GeolocationNoise& noise, const GeolocationParams& params = {});

// One cell of the Fig. 8 error map: the geometry of the true scene.
struct DistanceErrorCase {
  double off_nadir_rad = deg_to_rad(45.0);  // seed 000's gimbal pitch angle theta
  double gimbal_yaw_rad = 0.0;              // gimbal yaw relative to the body
  double altitude_m = 5.0;                  // seed 000 VI-E flight altitude
  Vec2 target_offset_px{0, 0};              // where the target appears, from the principal point
  double vehicle_roll_rad = 0.0;            // true vehicle attitude
  double vehicle_pitch_rad = 0.0;
};

struct DistanceErrorStats {
  double mean_relative = 0.0;            // mean of delta_d = (d_est - d_true) / d_true (seed 000 VI-C)
  double rms_relative = 0.0;             // RMS of delta_d
  double mean_abs_relative = 0.0;        // mean of |delta_d|
  double linearized_rms_relative = 0.0;  // first-order prediction of the RMS (no bias)
  double true_distance_m = 0.0;
  int samples = 0;                       // Monte Carlo draws that gave a valid estimate
  int rejected = 0;                      // draws whose noisy line of sight was rejected
};

// Monte Carlo distance-estimation error of eq. 1-2 for one case: the target pixel comes from
// `true_camera` (may carry lens distortion, Fig. 8's first cause) and is perturbed with pixel noise;
// the estimator uses `model_camera` (e.g. the ideal pinhole) with noisy gimbal angles, attitude and
// altitude. Deterministic for a seed (common random numbers across cases, so maps are smooth).
Result<DistanceErrorStats> distance_estimation_error(const PinholeCamera& true_camera,
                                                     const PinholeCamera& model_camera,
                                                     const DistanceErrorCase& c, const GeolocationNoise& noise,
                                                     int samples, uint64_t seed,
                                                     const GeolocationParams& params = {});

struct DistanceErrorCell {
  double off_nadir_rad = 0.0;
  double gimbal_yaw_rad = 0.0;
  DistanceErrorStats stats;
};

// The Fig. 8 map: every (off-nadir, yaw) pair, row-major with off-nadir outer. `base` supplies the
// altitude, offset and attitude of every cell.
Result<std::vector<DistanceErrorCell>> distance_error_map(const PinholeCamera& true_camera,
                                                          const PinholeCamera& model_camera,
                                                          const std::vector<double>& off_nadir_rad,
                                                          const std::vector<double>& gimbal_yaw_rad,
                                                          const DistanceErrorCase& base,
                                                          const GeolocationNoise& noise, int samples,
                                                          uint64_t seed, const GeolocationParams& params = {});

}  // namespace skytrack::estimation

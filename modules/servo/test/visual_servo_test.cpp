// Seed 003's visual servoing laws against analytic truth: the interaction matrix against a numerical
// derivative of the projection under a rigid camera motion, IBVS and PBVS on a kinematic camera.
#include "skytrack/servo/visual_servo.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace skytrack::servo {
namespace {

// A camera pose: R_world_cam, p_world_cam; a world point seen at p_cam = R^T (p_world - p).
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  [[nodiscard]] Vec3 to_cam(const Vec3& p_world) const { return R.transpose() * (p_world - p); }
  // The camera moves with twist (v, omega) in its own axes for dt (first order in dt).
  void integrate(const Vec6& v_cam, double dt) {
    p += R * v_cam.head<3>() * dt;
    const Vec3 w = v_cam.tail<3>() * dt;
    if (w.norm() > 0) R = R * Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  }
};

PointFeature feature(const Vec3& p_cam) { return {Vec2(p_cam.x() / p_cam.z(), p_cam.y() / p_cam.z()), p_cam.z()}; }

// Eq. 2.19 against the central difference of the projection of a static point while the camera
// moves along each of the six twist axes, over a grid of points and depths.
TEST(InteractionMatrix, MatchesTheNumericalDerivativeOfTheProjection) {
  const double h = 1e-6;
  for (double x : {-0.6, -0.1, 0.0, 0.3, 0.7})
    for (double y : {-0.5, 0.0, 0.2, 0.6})
      for (double z : {0.4, 1.5, 6.0}) {
        const Vec3 p_world(x * z, y * z, z);
        const Mat26 l = point_interaction_matrix({x, y}, z);
        for (int i = 0; i < 6; ++i) {
          Vec6 twist = Vec6::Zero();
          twist(i) = 1.0;
          Pose plus, minus;
          plus.integrate(twist, h);
          minus.integrate(twist, -h);
          const PointFeature fp = feature(plus.to_cam(p_world)), fm = feature(minus.to_cam(p_world));
          const Vec2 numeric = (fp.xy - fm.xy) / (2 * h);
          EXPECT_NEAR(numeric.x(), l(0, i), 1e-6) << "x " << x << " y " << y << " z " << z << " axis " << i;
          EXPECT_NEAR(numeric.y(), l(1, i), 1e-6) << "x " << x << " y " << y << " z " << z << " axis " << i;
        }
      }
}

TEST(InteractionMatrix, EstimatesOfThePseudoInverse) {
  const std::vector<PointFeature> cur = {{{0.1, 0.2}, 1.0}, {{-0.2, 0.1}, 1.2}, {{0.0, -0.3}, 0.9}};
  const std::vector<PointFeature> des = {{{0.0, 0.1}, 1.5}, {{-0.1, 0.0}, 1.5}, {{0.1, -0.1}, 1.5}};
  const Eigen::MatrixXd l = *interaction_matrix(cur), ls = *interaction_matrix(des);
  EXPECT_TRUE(estimate_pinv(l, ls, LeEstimate::kCurrent)->isApprox(pseudo_inverse(l)));
  EXPECT_TRUE(estimate_pinv(l, ls, LeEstimate::kDesired)->isApprox(pseudo_inverse(ls)));
  EXPECT_TRUE(estimate_pinv(l, ls, LeEstimate::kMean)->isApprox(pseudo_inverse(0.5 * (l + ls))));
  // Three points, six columns of full rank: L^+ = (L^T L)^-1 L^T (eq. 2.13's definition).
  EXPECT_TRUE(pseudo_inverse(l).isApprox((l.transpose() * l).inverse() * l.transpose(), 1e-9));
  EXPECT_FALSE(estimate_pinv(l, ls.topRows(4), LeEstimate::kMean).ok());
}

// The exact case: one point, L_e of the current features (eq. 2.20), L_e L_e^+ = I, so e(t) = e(0)
// exp(-lambda t) and the image trajectory is the straight line to s*.
TEST(Ibvs, OnePointConvergesExponentiallyOnAStraightImageLine) {
  const double lambda = 1.2, dt = 1e-4;
  const Vec3 p_world(0.3, -0.2, 2.0);
  const std::vector<PointFeature> desired = {{{0.0, 0.0}, 2.0}};
  Pose cam;
  const Vec2 e0 = feature(cam.to_cam(p_world)).xy;
  double max_line_offset = 0, max_exp_error = 0;
  for (int k = 0; k <= 30000; ++k) {
    const double t = k * dt;
    const PointFeature f = feature(cam.to_cam(p_world));
    const Vec2 e = f.xy - desired[0].xy;
    max_exp_error = std::max(max_exp_error, (e - e0 * std::exp(-lambda * t)).norm());
    max_line_offset = std::max(max_line_offset, std::abs(e.x() * e0.y() - e.y() * e0.x()) / e0.norm());  // distance from the line
    auto v = ibvs_velocity({f}, desired, lambda, LeEstimate::kCurrent);
    ASSERT_TRUE(v.ok());
    cam.integrate(*v, dt);
  }
  EXPECT_LT(max_exp_error, 1e-3 * e0.norm());
  EXPECT_LT(max_line_offset, 1e-4 * e0.norm());
}

// Eq. 4.6 into 2.13 at constant altitude: x_dot = -v_x / Z = -lambda (Z_hat / Z) e: exponential at
// lambda with the current or mean estimate at Z = Z*, and at lambda Z*/Z with the desired one.
TEST(Ibvs, CentroidTranslationLawAtConstantAltitude) {
  const double lambda = 0.8, dt = 1e-3, z = 1.5;
  for (LeEstimate est : {LeEstimate::kCurrent, LeEstimate::kDesired, LeEstimate::kMean}) {
    const double z_desired = est == LeEstimate::kDesired ? 3.0 : 1.5;
    const double z_hat = est == LeEstimate::kDesired ? 3.0 : 1.5;
    const double rate = lambda * z_hat / z;
    Vec2 xy(0.25, -0.15);
    const Vec2 xy0 = xy;
    for (int k = 1; k <= 4000; ++k) {
      const Vec2 v = ibvs_translation_xy(xy, Vec2::Zero(), z, z_desired, lambda, est);
      xy += -v / z * dt;  // eq. 2.17 with v_z = 0, omega = 0
      const Vec2 expected = xy0 * std::pow(1.0 - rate * dt, k);  // the exact discrete solution
      ASSERT_NEAR((xy - expected).norm(), 0.0, 1e-12) << to_string(est) << " step " << k;
    }
    EXPECT_NEAR(xy.norm(), xy0.norm() * std::exp(-rate * 4.0), 2e-3 * xy0.norm()) << to_string(est);
  }
  // The mean of 1/Z and 1/Z*: the harmonic mean depth.
  EXPECT_TRUE(ibvs_translation_xy({1, 0}, {0, 0}, 1.0, 3.0, 1.0, LeEstimate::kMean).isApprox(Vec2(1.5, 0)));
}

// The general case: four points, a rectangle's corners, the full six-DOF L_e. Each estimate brings
// the camera back to the desired pose from a displacement in all six DOF; with the current estimate
// ||e|| never increases (e^T L L^+ e >= 0).
TEST(Ibvs, FourPointsSixDofConvergeWithEachEstimate) {
  const std::vector<Vec3> corners = {{-0.2, -0.15, 1.5}, {0.2, -0.15, 1.5}, {0.2, 0.15, 1.5}, {-0.2, 0.15, 1.5}};
  std::vector<PointFeature> desired;
  for (const Vec3& c : corners) desired.push_back(feature(c));  // the desired camera is the world frame
  const double lambda = 1.0, dt = 2e-3;
  for (LeEstimate est : {LeEstimate::kCurrent, LeEstimate::kDesired, LeEstimate::kMean}) {
    Pose cam;
    cam.p = Vec3(0.12, -0.08, -0.25);
    cam.R = (Eigen::AngleAxisd(0.2, Vec3::UnitZ()) * Eigen::AngleAxisd(0.08, Vec3::UnitX()) * Eigen::AngleAxisd(-0.06, Vec3::UnitY()))
                .toRotationMatrix();
    double e0 = 0, e_prev = 1e9, e_now = 0;
    bool monotone = true;
    for (int k = 0; k <= 6000; ++k) {
      std::vector<PointFeature> cur;
      for (const Vec3& c : corners) cur.push_back(feature(cam.to_cam(c)));
      Eigen::VectorXd e(8);
      for (int i = 0; i < 4; ++i) e.segment<2>(2 * i) = cur[i].xy - desired[i].xy;
      e_now = e.norm();
      if (k == 0) e0 = e_now;
      if (e_now > e_prev + 1e-12) monotone = false;
      e_prev = e_now;
      auto v = ibvs_velocity(cur, desired, lambda, est);
      ASSERT_TRUE(v.ok());
      cam.integrate(*v, dt);
    }
    EXPECT_LT(e_now, 1e-4 * e0) << to_string(est);
    EXPECT_LT(cam.p.norm(), 1e-3) << to_string(est);
    EXPECT_LT(Eigen::AngleAxisd(cam.R).angle(), 1e-3) << to_string(est);
    if (est == LeEstimate::kCurrent) {
      EXPECT_TRUE(monotone);
    }
  }
}

TEST(Ibvs, ErrorSaturationAndBadInput) {
  Eigen::VectorXd e(3);
  e << 0.5, -2.0, 0.1;
  EXPECT_TRUE(saturate_each(e, 0.3).isApprox(Eigen::Vector3d(0.3, -0.3, 0.1)));
  EXPECT_TRUE(saturate_each(e, 0.0).isApprox(e));
  const std::vector<PointFeature> cur = {{{0.4, -0.3}, 1.0}}, des = {{{0.0, 0.0}, 1.0}};
  const std::vector<PointFeature> clamped = {{{0.1, -0.1}, 1.0}};
  // Saturating e at 0.1 is the law applied to an error of (0.1, -0.1) with the current L_e.
  const Vec6 v_sat = *ibvs_velocity(cur, des, 1.0, LeEstimate::kCurrent, 0.1);
  const Eigen::MatrixXd l_pinv = pseudo_inverse(point_interaction_matrix(cur[0].xy, 1.0));
  EXPECT_TRUE(v_sat.isApprox(-l_pinv * Eigen::Vector2d(0.1, -0.1)));
  EXPECT_FALSE(ibvs_velocity(cur, {}, 1.0, LeEstimate::kCurrent).ok());
  EXPECT_FALSE(ibvs_velocity({{{0, 0}, -1.0}}, des, 1.0, LeEstimate::kCurrent).ok());
  EXPECT_FALSE(ibvs_velocity(cur, des, 0.0, LeEstimate::kCurrent).ok());
  EXPECT_FALSE(ibvs_velocity(cur, des, 1.0, LeEstimate::kCurrent, -1.0).ok());
  // The thesis's laws saturate too.
  CentroidServoParams p;
  p.max_error_px = 50;
  EXPECT_TRUE(ibvs_centroid_thesis({520, 100}, {320, 180}, 2.0, p).isApprox(Vec2(-0.0001 * 50 / 2.0, -0.0001 * -50 / 2.0)));
  p.max_error_m = 0.2;
  EXPECT_TRUE(pbvs_centroid_thesis({0.5, -0.1, 1.5}, {0, 0, 1.5}, p).isApprox(Vec2(-0.1 * 0.2, -0.1 * -0.1)));
}

TEST(CentroidServoParams, Table42DefaultsAndRangesByName) {
  const CentroidServoParams p;
  EXPECT_EQ(p.ibvs_lambda_x, -0.0001);
  EXPECT_EQ(p.pbvs_lambda_y, 0.1);
  EXPECT_TRUE(validate(p).ok());
  CentroidServoParams bad;
  bad.pbvs_lambda_x = 50;
  auto s = validate(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("pbvs_lambda_x"), std::string::npos);
  bad = {};
  bad.max_error_px = -1;
  s = validate(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("max_error_px"), std::string::npos);
}

// The AR.Drone's real bottom camera, eq. 4.7.
CameraIntrinsics ardrone_bottom() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 360;
  k.fx_px = 823.12;
  k.fy_px = 821.31;
  k.cx_px = 320.57;
  k.cy_px = 180.89;
  return k;
}

// Eq. 2.5 solved for t_cf against the projection of a known target, over attitudes and positions.
TEST(Pbvs, TargetPositionFromTheCentroidAndTheAttitude) {
  const CameraIntrinsics k = ardrone_bottom();
  int checked = 0;
  for (double roll : {-0.15, 0.0, 0.1})
    for (double pitch : {-0.1, 0.0, 0.12})
      for (double yaw : {0.0, 1.0, -2.5})
        for (const Vec3& c_f : {Vec3(0.1, -0.05, -1.2), Vec3(-0.2, 0.15, -2.0), Vec3(0.0, 0.0, -0.8)}) {
          const Mat3 R_cf = R_cam_drone_bottom() * R_fixed_drone(roll, pitch, yaw).transpose();
          const Vec3 t_cf = -R_cf * c_f;  // the target at the fixed frame's origin
          ASSERT_GT(t_cf.z(), 0.0);
          const Vec2 uv(k.fx_px * t_cf.x() / t_cf.z() + k.cx_px, k.fy_px * t_cf.y() / t_cf.z() + k.cy_px);
          const auto est = target_in_camera(uv, k, R_cf, -c_f.z());
          ASSERT_TRUE(est.has_value());
          EXPECT_LT((*est - t_cf).norm(), 1e-9);
          ++checked;
        }
  EXPECT_EQ(checked, 81);
  // A ray parallel to or away from the ground meets no target.
  const Mat3 R_side = R_cam_drone_bottom() * R_fixed_drone(M_PI / 2, 0, 0).transpose();
  EXPECT_FALSE(target_in_camera({320.57, 180.89}, k, R_side, 1.0).has_value());
  EXPECT_FALSE(target_in_camera({320, 180}, k, R_cam_drone_bottom(), 0.0).has_value());
  EXPECT_NEAR(R_cam_drone_bottom().determinant(), 1.0, 1e-12);
}

// Eq. 4.3 with Table 4.2's lambda = 0.1 on a level kinematic camera at constant altitude, applied as
// v_cam = -output (see the header): t_cf - t*_cf decays as exp(-0.1 t), from a target seen through
// the centroid, eq. 2.5.
TEST(Pbvs, ThesisLawConvergesExponentiallyWithTable42Gains) {
  const CameraIntrinsics k = ardrone_bottom();
  const CentroidServoParams p;
  const double h = 1.5, dt = 0.01;
  const Mat3 R_cf = R_cam_drone_bottom();  // level, yaw 0
  Vec3 c_f(0.3, -0.25, -h);                 // camera above and beside the target
  const Vec3 t_star(0, 0, h);
  const Vec3 t0 = -R_cf * c_f;
  for (int step = 0; step <= 3000; ++step) {
    const Vec3 t_cf_true = -R_cf * c_f;
    const Vec2 uv(k.fx_px * t_cf_true.x() / t_cf_true.z() + k.cx_px, k.fy_px * t_cf_true.y() / t_cf_true.z() + k.cy_px);
    const Vec3 t_cf = *target_in_camera(uv, k, R_cf, h);
    const double expected = (t0 - t_star).head<2>().norm() * std::pow(1.0 - 0.1 * dt, step);
    ASSERT_NEAR((t_cf - t_star).head<2>().norm(), expected, 1e-9) << step;
    const Vec2 out = pbvs_centroid_thesis(t_cf, t_star, p);
    const Vec3 v_cam(-out.x(), -out.y(), 0.0);
    c_f += R_cf.transpose() * v_cam * dt;  // the camera moves in the fixed frame
  }
  EXPECT_NEAR((-R_cf * c_f - t_star).head<2>().norm(), (t0 - t_star).head<2>().norm() * std::exp(-0.1 * 30.0), 1e-3);
}

// Eq. 4.5 as printed with Table 4.2's lambda = -0.0001, applied as v_cam = -output: the pixel error
// decays at |lambda| f / Z^2 per second (0.037 /s at Z = 1.5 m with eq. 4.7's f), a time constant
// of 27 s.
TEST(Ibvs, ThesisCentroidLawConvergesAtItsImpliedRate) {
  const CameraIntrinsics k = ardrone_bottom();
  const CentroidServoParams p;
  const double z = 1.5, dt = 0.01;
  const Vec2 desired(k.cx_px, k.cy_px);
  Vec2 xy(0.12, -0.08);
  const Vec2 e0 = pixel_from_normalised(xy, k) - desired;
  for (int step = 1; step <= 3000; ++step) {
    const Vec2 out = ibvs_centroid_thesis(pixel_from_normalised(xy, k), desired, z, p);
    xy += (out / z) * dt;  // eq. 2.17: x_dot = -v_cam,x / Z with v_cam = -out
  }
  const Vec2 e = pixel_from_normalised(xy, k) - desired;
  EXPECT_NEAR(e.x(), e0.x() * std::exp(-1e-4 * k.fx_px / (z * z) * 30.0), 0.01 * std::abs(e0.x()));
  EXPECT_NEAR(e.y(), e0.y() * std::exp(-1e-4 * k.fy_px / (z * z) * 30.0), 0.01 * std::abs(e0.y()));
  EXPECT_LT(e.norm(), 0.4 * e0.norm());
}

// Six-DOF PBVS on a kinematic camera: t_cf - t*_cf and theta u both decay as exp(-lambda t), the
// target's origin on the straight image line to its desired place.
TEST(Pbvs, SixDofLawDecaysExponentiallyOnAStraightImageLine) {
  const double lambda = 0.7, dt = 1e-4;
  const Vec3 p_world_target(0.0, 0.0, 1.5);  // the desired camera is the world frame
  const Vec3 t_star = p_world_target;
  Pose cam;
  cam.p = Vec3(0.2, -0.15, -0.3);
  cam.R = (Eigen::AngleAxisd(0.4, Vec3::UnitZ()) * Eigen::AngleAxisd(0.15, Vec3::UnitX())).toRotationMatrix();
  const Vec3 e_t0 = cam.to_cam(p_world_target) - t_star;
  const Eigen::AngleAxisd aa0(cam.R);
  const Vec3 theta_u0 = aa0.angle() * aa0.axis();
  const Vec2 img0 = feature(cam.to_cam(p_world_target)).xy, img_star = feature(t_star).xy;
  double max_t_err = 0, max_r_err = 0, max_line = 0;
  for (int k = 0; k <= 40000; ++k) {
    const double decay = std::exp(-lambda * k * dt);
    const Vec3 t = cam.to_cam(p_world_target);
    const Eigen::AngleAxisd aa(cam.R);  // R_desired_cam = R_world_cam here
    const Vec3 theta_u = aa.angle() * aa.axis();
    max_t_err = std::max(max_t_err, (t - t_star - e_t0 * decay).norm());
    max_r_err = std::max(max_r_err, (theta_u - theta_u0 * decay).norm());
    const Vec2 d = feature(t).xy - img_star, d0 = img0 - img_star;
    max_line = std::max(max_line, std::abs(d.x() * d0.y() - d.y() * d0.x()) / d0.norm());
    cam.integrate(pbvs_velocity(t, t_star, cam.R, lambda), dt);
  }
  EXPECT_LT(max_t_err, 1e-3 * e_t0.norm());
  EXPECT_LT(max_r_err, 1e-3 * theta_u0.norm());
  EXPECT_LT(max_line, 1e-3 * (img0 - img_star).norm());
  EXPECT_LT((cam.to_cam(p_world_target) - t_star).norm(), 0.07 * e_t0.norm());  // exp(-2.8)
}

}  // namespace
}  // namespace skytrack::servo

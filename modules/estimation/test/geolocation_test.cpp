// Geolocation (seed 000 eq. 1-2) against analytic geometry, and the Fig. 8 error model against its
// closed-form first-order error.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "skytrack/core/random.hpp"
#include "skytrack/estimation/geolocation.hpp"

namespace skytrack::estimation {
namespace {

PinholeCamera test_camera() { return PinholeCamera::from_hfov(640, 360, deg_to_rad(90.0)); }

std::vector<double> range_deg(double lo, double hi, double step) {
  std::vector<double> v;
  for (double x = lo; x <= hi + 1e-9; x += step) v.push_back(deg_to_rad(x));
  return v;
}

TEST(Gimbal, AxesFollowTheConventions) {
  // Level gimbal: optical axis (camera z) is body forward, image right (camera x) is body right.
  const Mat3 R0 = R_base_cam(GimbalAngles{0.0, 0.0});
  EXPECT_NEAR((R0 * Vec3::UnitZ() - Vec3::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((R0 * Vec3::UnitX() - Vec3::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((R0 * Vec3::UnitY() - Vec3::UnitZ()).norm(), 0.0, 1e-12);
  // Pitch -90 deg looks straight down; image up (-y) is then body forward.
  const Mat3 Rn = R_base_cam(GimbalAngles{0.0, -kPi / 2});
  EXPECT_NEAR((Rn * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((Rn * -Vec3::UnitY() - Vec3::UnitX()).norm(), 0.0, 1e-12);
  // Positive yaw turns the optical axis to the right.
  EXPECT_GT((R_base_cam(GimbalAngles{0.3, 0.0}) * Vec3::UnitZ()).y(), 0.0);
  // Positive pitch tilts it up (negative z in FRD).
  EXPECT_LT((R_base_cam(GimbalAngles{0.0, 0.3}) * Vec3::UnitZ()).z(), 0.0);
}

TEST(Gimbal, PointingAnglesInvertTheOpticalAxis) {
  for (double yaw : range_deg(-170, 170, 10))
    for (double pitch : range_deg(-85, 85, 5)) {
      const Vec3 axis = R_base_cam(GimbalAngles{yaw, pitch}) * Vec3::UnitZ();
      const GimbalAngles a = pointing_angles(axis);
      EXPECT_NEAR(wrap_angle(a.yaw_rad - yaw), 0.0, 1e-12);
      EXPECT_NEAR(a.pitch_rad, pitch, 1e-12);
    }
  EXPECT_DOUBLE_EQ(pointing_angles(Vec3::UnitZ(), 0.7).yaw_rad, 0.7);  // nadir keeps the hint
  EXPECT_NEAR(off_nadir_from_pitch(deg_to_rad(-70.0)), deg_to_rad(20.0), 1e-12);
}

// Target on the optical axis of a level vehicle: d = h tan(theta), bearing = gimbal yaw, over the
// grid of Fig. 8's angles and several altitudes.
TEST(Geolocation, OpticalAxisGridMatchesAnalyticDistance) {
  const PinholeCamera cam = test_camera();
  const Vec2 centre(cam.intrinsics().cx_px, cam.intrinsics().cy_px);
  for (double h : {2.0, 5.0, 10.0, 30.0})
    for (double theta : range_deg(20, 70, 5))
      for (double yaw : range_deg(-60, 60, 10)) {
        GeolocationInput in;
        in.uv_px = centre;
        in.gimbal = GimbalAngles{yaw, pitch_from_off_nadir(theta)};
        in.altitude_m = h;
        auto r = locate_target(cam, in);
        ASSERT_TRUE(r.ok()) << r.error().message;
        EXPECT_NEAR(r->distance_m, h * std::tan(theta), 1e-9 * h);
        EXPECT_NEAR(r->bearing_rad, yaw, 1e-12);
        EXPECT_NEAR(r->off_nadir_rad, theta, 1e-12);
        EXPECT_NEAR(r->p_level_target_m.z(), h, 1e-9);
      }
}

// Eq. 1-2 written out literally with K^-1 for a level vehicle, against locate_target, over pixels.
TEST(Geolocation, LiteralEquationsOneAndTwo) {
  const PinholeCamera cam = test_camera();
  const auto& k = cam.intrinsics();
  Mat3 K;
  K << k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1;
  for (double theta : range_deg(20, 70, 10))
    for (double yaw : range_deg(-60, 60, 30))
      for (double u : {40.0, 320.0, 600.0})
        for (double v : {30.0, 180.0, 330.0}) {
          const GimbalAngles g{yaw, pitch_from_off_nadir(theta)};
          const Vec3 p_B = R_base_cam(g) * (K.inverse() * Vec3(u, v, 1.0));  // eq. 1
          if (p_B.z() <= std::cos(deg_to_rad(80.0)) * p_B.norm()) continue;  // near or above the horizon
          const double h = 5.0;
          const double d = h / p_B.z() * std::hypot(p_B.x(), p_B.y());  // eq. 2
          GeolocationInput in;
          in.uv_px = Vec2(u, v);
          in.gimbal = g;
          in.altitude_m = h;
          auto r = locate_target(cam, in);
          ASSERT_TRUE(r.ok()) << r.error().message;
          EXPECT_NEAR(r->distance_m, d, 1e-9 * d);
          EXPECT_NEAR(r->bearing_rad, std::atan2(p_B.y(), p_B.x()), 1e-12);
        }
}

// Any attitude, heading, lever arm and pixel: a ground point projected through the Pose3 chain
// T_world_body * T_body_cam and core's camera is located back exactly, and the general ray/plane
// intersection agrees.
TEST(Geolocation, RecoversProjectedGroundPointsForAnyAttitude) {
  CameraIntrinsics ki = test_camera().intrinsics();
  ki.distortion = {-0.12, 0.03, 0.001, -0.0005, 0.0};
  const PinholeCamera cam(ki);
  Rng rng(7, "geolocation_grid");
  int located = 0;
  for (int i = 0; i < 400; ++i) {
    const double h = rng.uniform(1.0, 40.0);
    const Mat3 R_world_body = rotation_from_ypr(rng.uniform(-kPi, kPi), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    const GimbalAngles g{rng.uniform(-1.2, 1.2), pitch_from_off_nadir(rng.uniform(deg_to_rad(10), deg_to_rad(70)))};
    const Vec3 p_body_cam(rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), rng.uniform(0.0, 0.2));
    const Vec3 p_world_body(rng.uniform(-50, 50), rng.uniform(-50, 50), -h);  // ground at z = 0
    const Pose3 T_world_body(R_world_body, p_world_body);
    const Pose3 T_body_cam(R_base_cam(g), p_body_cam);
    const Pose3 T_world_cam = T_world_body * T_body_cam;
    // A ground point somewhere in view.
    const Vec2 uv_aim(rng.uniform(20, 620), rng.uniform(20, 340));
    auto ground = intersect_ground_plane(cam, T_world_cam, uv_aim, 0.0);
    if (!ground) continue;
    auto uv = cam.project(T_world_cam.inverse() * *ground);
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR((*uv - uv_aim).norm(), 0.0, 1e-6);

    GeolocationInput in;
    in.uv_px = *uv;
    in.gimbal = g;
    in.R_world_base = R_world_body;
    in.altitude_m = h;
    in.p_body_cam_m = p_body_cam;
    auto r = locate_target(cam, in);
    if (!r) continue;  // flatter than max_off_nadir_deg
    ++located;
    const Vec3 expected = *ground - p_world_body;
    EXPECT_NEAR((r->p_world_rel_m - expected).norm(), 0.0, 1e-6 * (1.0 + expected.norm()));
    EXPECT_NEAR(r->distance_m, std::hypot(expected.x(), expected.y()), 1e-6 * (1.0 + expected.norm()));
  }
  EXPECT_GT(located, 300);
}

TEST(Geolocation, ProjectingALocatedTargetGivesItsPixelBackWithTheCameraOffset) {
  // project_relative_point is the inverse of locate_target with the same camera offset and attitude
  // (the pipeline's hints and gates used to project without the offset: 0.1 m apart at the default).
  const PinholeCamera camera = test_camera();
  int checked = 0;
  for (double roll : range_deg(-10, 10, 10))
    for (double pitch_body : range_deg(-8, 8, 8))
      for (double gimbal_pitch : range_deg(-80, -20, 20))
        for (double gimbal_yaw : range_deg(-40, 40, 40)) {
          GeolocationInput in;
          in.gimbal = GimbalAngles{gimbal_yaw, gimbal_pitch};
          in.R_world_base = rotation_from_ypr(0.7, pitch_body, roll);
          in.altitude_m = 6.0;
          in.p_body_cam_m = Vec3(0.3, -0.1, 0.2);
          for (const Vec2& uv : {Vec2(320, 180), Vec2(100, 60), Vec2(600, 330)}) {
            in.uv_px = uv;
            auto rel = locate_target(camera, in);
            if (!rel) continue;
            EXPECT_NEAR(rel->p_world_rel_m.z(), in.altitude_m, 1e-9);
            auto back = project_relative_point(camera, in, rel->p_world_rel_m);
            ASSERT_TRUE(back);
            EXPECT_NEAR((*back - uv).norm(), 0.0, 1e-6) << "uv " << uv.transpose();
            ++checked;
          }
        }
  EXPECT_GT(checked, 200);
  // Without the offset the same point lands elsewhere: the offset is not negligible up close.
  GeolocationInput in;
  in.gimbal = GimbalAngles{0.0, deg_to_rad(-60.0)};
  in.altitude_m = 2.0;
  in.p_body_cam_m = Vec3(0.3, 0.0, 0.2);
  in.uv_px = Vec2(320, 180);
  auto rel = locate_target(camera, in);
  ASSERT_TRUE(rel);
  GeolocationInput no_offset = in;
  no_offset.p_body_cam_m = Vec3::Zero();
  auto wrong = project_relative_point(camera, no_offset, rel->p_world_rel_m);
  ASSERT_TRUE(wrong);
  EXPECT_GT((*wrong - in.uv_px).norm(), 5.0);
}

TEST(Geolocation, RejectsBadInputWithClearMessages) {
  const PinholeCamera cam = test_camera();
  GeolocationInput in;
  in.uv_px = Vec2(320, 180);
  in.gimbal = GimbalAngles{0.0, pitch_from_off_nadir(deg_to_rad(45))};
  in.altitude_m = 0.0;
  auto r = locate_target(cam, in);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("altitude_m"), std::string::npos);
  in.altitude_m = 5.0;
  in.gimbal.pitch_rad = 0.1;  // looking above the horizon
  r = locate_target(cam, in);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("max_off_nadir_deg"), std::string::npos);
  EXPECT_FALSE(intersect_ground_plane(cam, Pose3(R_base_cam(in.gimbal), Vec3(0, 0, -5)), Vec2(320, 10), 0.0));
}

// The propagated covariance matches the Monte Carlo spread of the located point.
TEST(Geolocation, CovarianceMatchesMonteCarlo) {
  const PinholeCamera cam = test_camera();
  GeolocationInput in;
  in.uv_px = Vec2(350, 200);
  in.gimbal = GimbalAngles{0.4, pitch_from_off_nadir(deg_to_rad(45))};
  in.R_world_base = rotation_from_ypr(0.8, 0.05, -0.03);
  in.altitude_m = 5.0;
  GeolocationNoise noise;
  auto cov = horizontal_covariance(cam, in, noise);
  ASSERT_TRUE(cov.ok()) << cov.error().message;

  Rng rng(3, "covariance_mc");
  const Vec3 ypr = ypr_from_rotation(in.R_world_base);
  const int n = 20000;
  std::vector<Vec2> pts;
  Vec2 mean = Vec2::Zero();
  for (int i = 0; i < n; ++i) {
    GeolocationInput s = in;
    s.uv_px += Vec2(rng.normal(0, noise.pixel_sigma_px), rng.normal(0, noise.pixel_sigma_px));
    s.gimbal.yaw_rad += rng.normal(0, deg_to_rad(noise.gimbal_angle_sigma_deg));
    s.gimbal.pitch_rad += rng.normal(0, deg_to_rad(noise.gimbal_angle_sigma_deg));
    s.R_world_base = rotation_from_ypr(ypr[0] + rng.normal(0, deg_to_rad(noise.heading_sigma_deg)),
                                       ypr[1] + rng.normal(0, deg_to_rad(noise.pitch_sigma_deg)),
                                       ypr[2] + rng.normal(0, deg_to_rad(noise.roll_sigma_deg)));
    s.altitude_m += rng.normal(0, noise.altitude_sigma_m);
    auto r = locate_target(cam, s);
    ASSERT_TRUE(r.ok());
    pts.emplace_back(r->p_world_rel_m.x(), r->p_world_rel_m.y());
    mean += pts.back();
  }
  mean /= n;
  Mat2 sample = Mat2::Zero();
  for (const auto& p : pts) sample += (p - mean) * (p - mean).transpose();
  sample /= (n - 1);
  EXPECT_NEAR(sample(0, 0), (*cov)(0, 0), 0.08 * (*cov)(0, 0));
  EXPECT_NEAR(sample(1, 1), (*cov)(1, 1), 0.08 * (*cov)(1, 1));
  EXPECT_NEAR(sample(0, 1), (*cov)(0, 1), 0.08 * std::sqrt((*cov)(0, 0) * (*cov)(1, 1)));
}

// Pitch noise alone: d = h tan(theta) gives delta_d = 2 dtheta / sin(2 theta), smallest at 45 deg and
// growing towards both ends of the 20-70 deg band (Fig. 8's low-error region is pitch 30-55 deg).
TEST(DistanceErrorMap, PitchNoiseMatchesClosedForm) {
  const PinholeCamera cam = test_camera();
  GeolocationNoise noise{};
  noise.pixel_sigma_px = noise.gimbal_angle_sigma_deg = noise.roll_sigma_deg = noise.pitch_sigma_deg = 0.0;
  noise.heading_sigma_deg = noise.altitude_sigma_m = 0.0;
  noise.gimbal_angle_sigma_deg = 0.5;
  const double s = deg_to_rad(0.5);
  auto map = distance_error_map(cam, cam, range_deg(20, 70, 10), range_deg(-60, 60, 30), DistanceErrorCase{}, noise,
                                20000, 11);
  ASSERT_TRUE(map.ok()) << map.error().message;
  ASSERT_EQ(map->size(), 6u * 5u);
  for (const auto& cell : *map) {
    const double expected = 2.0 * s / std::sin(2.0 * cell.off_nadir_rad);
    EXPECT_NEAR(cell.stats.linearized_rms_relative, expected, 1e-4 * expected);
    EXPECT_NEAR(cell.stats.rms_relative, expected, 0.05 * expected);
    EXPECT_EQ(cell.stats.samples + cell.stats.rejected, 20000);
  }
  // Same seed, same map.
  auto again = distance_error_map(cam, cam, range_deg(20, 70, 10), range_deg(-60, 60, 30), DistanceErrorCase{}, noise,
                                  20000, 11);
  ASSERT_TRUE(again.ok());
  for (std::size_t i = 0; i < map->size(); ++i)
    EXPECT_EQ((*map)[i].stats.rms_relative, (*again)[i].stats.rms_relative);
}

TEST(DistanceErrorMap, AltitudeNoiseIsRelativeAndNoNoiseIsExact) {
  const PinholeCamera cam = test_camera();
  GeolocationNoise none{0, 0, 0, 0, 0, 0};
  DistanceErrorCase c;
  c.target_offset_px = Vec2(120, -60);
  auto exact = distance_estimation_error(cam, cam, c, none, 10, 1);
  ASSERT_TRUE(exact.ok());
  EXPECT_NEAR(exact->rms_relative, 0.0, 1e-12);

  GeolocationNoise alt = none;
  alt.altitude_sigma_m = 0.25;
  auto st = distance_estimation_error(cam, cam, c, alt, 20000, 2);
  ASSERT_TRUE(st.ok());
  EXPECT_NEAR(st->linearized_rms_relative, 0.25 / c.altitude_m, 1e-6);  // d is proportional to h
  EXPECT_NEAR(st->rms_relative, 0.25 / c.altitude_m, 0.03 * 0.05);
}

// Unmodelled lens distortion (Fig. 8's first cause): a target off the image centre is located with a
// bias that grows towards the image edge; at the centre there is none.
TEST(DistanceErrorMap, UnmodelledDistortionBiasesOffCentreTargets) {
  const PinholeCamera ideal = test_camera();
  CameraIntrinsics ki = ideal.intrinsics();
  ki.distortion = {-0.25, 0.05, 0, 0, 0};
  const PinholeCamera lens(ki);
  GeolocationNoise none{0, 0, 0, 0, 0, 0};
  DistanceErrorCase c;
  auto at_centre = distance_estimation_error(lens, ideal, c, none, 1, 1);
  ASSERT_TRUE(at_centre.ok());
  EXPECT_NEAR(at_centre->mean_relative, 0.0, 1e-9);
  double previous = 0.0;
  for (double dv : {40.0, 80.0, 120.0}) {
    c.target_offset_px = Vec2(0, dv);
    auto st = distance_estimation_error(lens, ideal, c, none, 1, 1);
    ASSERT_TRUE(st.ok());
    EXPECT_GT(std::abs(st->mean_relative), previous);
    previous = std::abs(st->mean_relative);
  }
  EXPECT_GT(previous, 0.01);
}

TEST(DistanceErrorMap, RejectsDegenerateRequests) {
  const PinholeCamera cam = test_camera();
  EXPECT_FALSE(distance_estimation_error(cam, cam, DistanceErrorCase{}, GeolocationNoise{}, 0, 1).ok());
  DistanceErrorCase nadir;
  nadir.off_nadir_rad = 0.0;
  auto r = distance_estimation_error(cam, cam, nadir, GeolocationNoise{}, 10, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("straight below"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::estimation

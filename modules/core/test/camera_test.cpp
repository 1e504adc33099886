#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "skytrack/core/camera.hpp"

namespace skytrack {
namespace {

CameraIntrinsics distorted() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx_px = 520.0;
  k.fy_px = 515.0;
  k.cx_px = 322.0;
  k.cy_px = 241.0;
  k.distortion = {-0.28, 0.09, 0.0012, -0.0007, -0.01};
  return k;
}

TEST(Camera, ProjectUnprojectRoundTripOverGrid) {
  const PinholeCamera cam(distorted());
  for (int v = 0; v < 480; v += 40) {
    for (int u = 0; u < 640; u += 40) {
      const Vec2 uv(u, v);
      const Vec3 ray = cam.unproject(uv);
      EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
      const auto back = cam.project(ray * 7.5);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR((*back - uv).norm(), 0.0, 1e-6) << "u=" << u << " v=" << v;
    }
  }
}

TEST(Camera, AnalyticJacobianMatchesNumeric) {
  const PinholeCamera cam(distorted());
  for (double x = -1.0; x <= 1.0; x += 0.5) {
    for (double y = -0.8; y <= 0.8; y += 0.4) {
      const Vec3 p(x, y, 2.0);
      Eigen::Matrix<double, 2, 3> J;
      ASSERT_TRUE(cam.project(p, &J).has_value());
      for (int c = 0; c < 3; ++c) {
        Vec3 dp = Vec3::Zero();
        dp[c] = 1e-6;
        const Vec2 num = (*cam.project(p + dp) - *cam.project(p - dp)) / 2e-6;
        EXPECT_NEAR((J.col(c) - num).norm(), 0.0, 1e-4);
      }
    }
  }
}

TEST(Camera, BehindCameraHasNoProjection) {
  const PinholeCamera cam(distorted());
  EXPECT_FALSE(cam.project(Vec3(0, 0, -1)).has_value());
}

TEST(Camera, RejectsInvalidIntrinsics) {
  CameraIntrinsics k;
  k.fx_px = -1;
  EXPECT_FALSE(PinholeCamera::create(k).ok());
}

TEST(Camera, LoadsOpenCvAndRosCalibration) {
  const auto dir = std::filesystem::temp_directory_path() / "skytrack_camera_test";
  std::filesystem::create_directories(dir);
  const auto ocv = (dir / "ocv.yaml").string();
  std::ofstream(ocv) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                        "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 520., 0., 322., 0., 515., 241., 0., 0., 1. ]\n"
                        "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
                        "   data: [ -0.28, 0.09, 0.0012, -0.0007, -0.01 ]\n";
  const auto ros = (dir / "ros.yaml").string();
  std::ofstream(ros) << "image_width: 640\nimage_height: 480\ncamera_name: cam\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
                        "  data: [520, 0, 322, 0, 515, 241, 0, 0, 1]\ndistortion_model: plumb_bob\n"
                        "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.28, 0.09, 0.0012, -0.0007, -0.01]\n";
  for (const auto& path : {ocv, ros}) {
    auto cam = load_camera(path);
    ASSERT_TRUE(cam.ok()) << cam.error().message;
    EXPECT_DOUBLE_EQ(cam->intrinsics().fx_px, 520.0);
    EXPECT_DOUBLE_EQ(cam->intrinsics().cy_px, 241.0);
    EXPECT_DOUBLE_EQ(cam->intrinsics().distortion[0], -0.28);
    EXPECT_EQ(cam->intrinsics().width_px, 640);
  }
  const auto broken = (dir / "broken.yaml").string();
  std::ofstream(broken) << "image_width: 640\nimage_height: 480\n";
  auto r = load_camera(broken);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("camera_matrix"), std::string::npos);
  EXPECT_EQ(load_camera((dir / "missing.yaml").string()).error().code, ErrorCode::kNotFound);
  // A matrix whose dt is cut into its data: OpenCV throws while reading it (found by fuzzing).
  const auto no_dt = (dir / "no_dt.yaml").string();
  std::ofstream(no_dt) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                          "   rows: 3\n   cols: 3\n   dt: ddata: [ -0.28, 0.09 ]\n";
  auto bad = load_camera(no_dt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no_dt.yaml"), std::string::npos) << bad.error().message;
  // OpenCV 4.6's reader loops forever on this file (found by fuzzing); ours answers with an error.
  const auto hang = std::filesystem::path(SKYTRACK_SOURCE_DIR) / "fuzz/camera_calibration_corpus/regression_opencv_parser_hang.yaml";
  EXPECT_FALSE(load_camera(hang.string()).ok());
}

}  // namespace
}  // namespace skytrack

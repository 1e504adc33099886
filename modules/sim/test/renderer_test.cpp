// The renderer draws where the camera model projects: a small bright marker's centroid lands on
// PinholeCamera::project within 0.5 px; occluders hide targets in the coverage buffer.
#include "skytrack/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../src/ground_raster.hpp"
#include "skytrack/core/camera.hpp"
#include "skytrack/core/simd.hpp"

namespace skytrack::sim {
namespace {

struct Scene {
  std::unique_ptr<Renderer> renderer;
  PinholeCamera camera;
};

Scene make_scene(int w, int h) {
  auto r = Renderer::create(w, h);
  if (!r.ok()) ADD_FAILURE() << r.error().describe();
  return {r.ok() ? std::move(*r) : nullptr, PinholeCamera::from_hfov(w, h, deg_to_rad(60.0))};
}

Eigen::Matrix4d clip_from_world(const PinholeCamera& cam, const Pose3& T_world_cam) {
  const auto& k = cam.intrinsics();
  return clip_from_camera(k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.width_px, k.height_px, 0.1, 500.0) *
         T_world_cam.inverse().isometry().matrix();
}

Eigen::Matrix4f translation(const Vec3& p) {
  Eigen::Matrix4f T = Eigen::Matrix4f::Identity();
  T.block<3, 1>(0, 3) = p.cast<float>();
  return T;
}

TEST(Renderer, ReportsItsDriver) {
  Scene s = make_scene(64, 48);
  ASSERT_NE(s.renderer, nullptr);
  EXPECT_FALSE(s.renderer->description().empty());
}

TEST(Renderer, MarkerLandsOnTheProjectedPixel) {
  Scene s = make_scene(640, 360);
  ASSERT_NE(s.renderer, nullptr);
  auto marker = s.renderer->upload(make_sphere(0.04f, 24, 16, Vec3f(1, 1, 1)));
  ASSERT_TRUE(marker.ok());
  Lighting dark;
  dark.sky_rgb = Vec3::Zero();
  // A camera somewhere above the ground, looking down and to the east.
  const Mat3 R_world_cam = rotation_from_ypr(0.7, -0.6, 0.05) *
                           (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();  // FRD axes -> optical axes
  const Pose3 T_world_cam(R_world_cam, Vec3(3.0, -2.0, -5.0));
  const std::vector<Vec2> pixels = {{320.0, 180.0}, {100.3, 50.7}, {600.8, 330.2}, {17.25, 300.5}, {455.5, 20.1}};
  double worst = 0.0;
  for (const Vec2& uv : pixels) {
    const Vec3 p_world = T_world_cam * (s.camera.unproject(uv) * 8.0 / s.camera.unproject(uv).z());
    const auto projected = s.camera.project(T_world_cam.inverse() * p_world);
    ASSERT_TRUE(projected.has_value());
    ASSERT_LT((*projected - uv).norm(), 1e-9);
    DrawItem item;
    item.mesh = *marker;
    item.T_world_object = translation(p_world);
    item.unlit = true;
    cv::Mat rgba;
    ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {item}, dark, {}, rgba, nullptr).ok());
    cv::Mat gray;
    cv::cvtColor(rgba, gray, cv::COLOR_RGBA2GRAY);
    const cv::Moments m = cv::moments(gray, false);
    ASSERT_GT(m.m00, 0.0) << "marker not rendered at " << uv.transpose();
    const Vec2 centroid(m.m10 / m.m00, m.m01 / m.m00);
    const double err = (centroid - uv).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.5) << "pixel " << uv.transpose() << " rendered at " << centroid.transpose();
  }
  RecordProperty("worst_centroid_error_px", std::to_string(worst));
}

TEST(Renderer, GroundTexelLandsOnTheProjectedPixel) {
  Scene s = make_scene(640, 360);
  ASSERT_NE(s.renderer, nullptr);
  // A black ground with one white 4x4-texel square (10 cm texels); its centre is texel (102, 62).
  GroundTexture g;
  g.macro_bgr = cv::Mat(256, 256, CV_8UC3, cv::Scalar::all(0));
  g.macro_bgr(cv::Rect(100, 60, 4, 4)).setTo(cv::Scalar::all(255));
  g.size_n_m = g.size_e_m = 25.6;
  g.north_max_m = 12.8;
  g.east_min_m = -12.8;
  ASSERT_TRUE(s.renderer->set_ground(g).ok());
  const Vec3 centre(12.8 - 6.2, -12.8 + 10.2, 0.0);
  Lighting light;
  light.sky_rgb = Vec3::Zero();
  double worst = 0.0;
  for (const Vec3& offset : {Vec3(1.0, -1.5, -10.0), Vec3(-2.0, 0.7, -6.0), Vec3(0.3, 2.2, -12.0)}) {
    // Looking down (optical z = down), image x = east, rotated about the vertical by 0.4 rad.
    const Mat3 R_world_cam = rotation_from_ypr(0.4, 0.0, 0.0) * (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
    const Pose3 T_world_cam(R_world_cam, centre + offset);
    const auto expected = s.camera.project(T_world_cam.inverse() * centre);
    ASSERT_TRUE(expected.has_value());
    cv::Mat rgba;
    ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {}, light, {}, rgba, nullptr).ok());
    cv::Mat gray;
    cv::cvtColor(rgba, gray, cv::COLOR_RGBA2GRAY);
    const cv::Moments m = cv::moments(gray, false);
    ASSERT_GT(m.m00, 0.0);
    const Vec2 centroid(m.m10 / m.m00, m.m01 / m.m00);
    const double err = (centroid - *expected).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.5) << "square expected at " << expected->transpose() << ", rendered at " << centroid.transpose();
  }
  RecordProperty("worst_ground_centroid_error_px", std::to_string(worst));
}

// The CPU ground under every instruction-set level this host runs gives the portable C++'s pixels, with
// and without the detail texture, over mip levels, both wrap modes, saturating light, object pixels
// (alpha 255) left alone and a width that is not a multiple of the vector width. The shading (AVX2, SSE2)
// gives the same bytes from the same coordinates. The coordinates for x86-64-v3 and v4 contract
// multiply-adds into FMA: a few texel positions move by a rounding, so there a few pixels may differ;
// below v3 they are exact.
TEST(Renderer, GroundEveryIsaGivesThePortableBytes) {
  cv::Mat macro(200, 300, CV_8UC3), detail(64, 64, CV_8UC3);
  cv::randu(macro, 0, 256);
  cv::randu(detail, 60, 200);
  const PinholeCamera cam = PinholeCamera::from_hfov(637, 359, deg_to_rad(70.0));
  cv::Mat objects(359, 637, CV_8UC4, cv::Scalar(0, 0, 0, 0));
  cv::randu(objects, 0, 256);
  for (int y = 0; y < objects.rows; ++y)
    for (int x = 0; x < objects.cols; ++x) {
      cv::Vec4b& p = objects.at<cv::Vec4b>(y, x);
      p[3] = (x * 7 + y * 13) % 23 == 0 ? 255 : 0;  // a few object pixels
    }
  int compared = 0, max_differ = 0;
  for (const bool mirror : {false, true})
    for (const bool with_detail : {false, true}) {
      GroundTexture g;
      g.macro_bgr = macro;
      g.size_n_m = 40.0;
      g.size_e_m = 60.0;
      g.north_max_m = 20.0;
      g.east_min_m = -30.0;
      g.mirror = mirror;
      if (with_detail) g.detail_bgr = detail;
      const detail::GroundRaster raster(g);
      for (const double tilt_rad : {0.0, 0.7, 1.25})
        for (const float light : {0.8f, 1.7f}) {
          const Mat3 down = (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
          const Mat3 R_world_cam = rotation_from_ypr(0.3, 0.0, 0.0) * down * Eigen::AngleAxisd(-tilt_rad, Vec3::UnitX()).matrix();
          const Pose3 T_world_cam(R_world_cam, Vec3(3.0, -2.0, -8.0));
          const Eigen::Matrix4d M = clip_from_world(cam, T_world_cam);
          cv::Mat portable = objects.clone();
          {
            const simd::ScopedIsaOverride o(simd::Isa::kPortable);
            raster.draw(M, light, portable);
          }
          cv::Mat best;
          for (const simd::Isa isa : simd::available_isas()) {
            SCOPED_TRACE(std::string(simd::to_string(isa)) + " " + std::to_string(mirror) + std::to_string(with_detail) + " " +
                         std::to_string(tilt_rad) + " " + std::to_string(light));
            cv::Mat shaded = objects.clone();
            raster.draw(M, light, shaded, simd::Isa::kPortable, isa);
            EXPECT_EQ(cv::norm(shaded, portable, cv::NORM_INF), 0.0);
            best = objects.clone();
            raster.draw(M, light, best, isa, simd::Isa::kPortable);
            cv::Mat differ;
            cv::compare(best.reshape(1), portable.reshape(1), differ, cv::CMP_NE);
            const int n_differ = cv::countNonZero(differ);
            if (isa < simd::Isa::kAvx2) {
              EXPECT_EQ(n_differ, 0);
            } else {
              // At most 0.1 % of the channel values (0.05 % seen), 0.05 DN on average: a bilinear step, or
              // a neighbouring detail texel (nearest sampling: up to the texture's contrast).
              EXPECT_LE(n_differ, 4 * static_cast<int>(best.total()) / 1000);
              EXPECT_LE(cv::norm(best, portable, cv::NORM_L1) / (4.0 * static_cast<double>(best.total())), 0.05);
            }
            max_differ = std::max(max_differ, n_differ);
            const simd::ScopedIsaOverride o(isa);  // draw() takes both levels from simd::active()
            cv::Mat both = objects.clone(), want = objects.clone();
            raster.draw(M, light, both);
            raster.draw(M, light, want, isa, isa);
            EXPECT_EQ(cv::norm(both, want, cv::NORM_INF), 0.0);
            best = both;
          }
          cv::Mat changed;
          cv::compare(best.reshape(1), objects.reshape(1), changed, cv::CMP_NE);
          compared += static_cast<std::size_t>(cv::countNonZero(changed)) > objects.total() / 4 ? 1 : 0;  // the ground was drawn
        }
    }
  EXPECT_EQ(compared, 24);
  RecordProperty("most_channels_differing_by_fma", std::to_string(max_differ));
  std::printf("ground: at most %d channel values of %d differ from the portable coordinates\n", max_differ, 4 * 359 * 637);
}

TEST(Renderer, OccluderHidesTargetInCoverage) {
  Scene s = make_scene(320, 240);
  ASSERT_NE(s.renderer, nullptr);
  auto target = s.renderer->upload(make_box(Vec3f(0.5f, 0.5f, 1.7f), Vec3f(1, 0, 0)));
  auto wall = s.renderer->upload(make_box(Vec3f(0.2f, 4.0f, 4.0f), Vec3f(0.5f, 0.5f, 0.5f)));
  ASSERT_TRUE(target.ok() && wall.ok());
  // Camera at the origin looking north (optical z = north).
  const Pose3 T_world_cam((Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished(), Vec3(0, 0, -1));
  DrawItem t;
  t.mesh = *target;
  t.role = DrawRole::kTarget;
  t.T_world_object = translation(Vec3(10, 0, -0.85));
  DrawItem w;
  w.mesh = *wall;
  w.T_world_object = translation(Vec3(5, 0, -1.0));
  const cv::Rect all(0, 0, 320, 240);
  cv::Mat rgba;
  TargetCoverage open, hidden, behind;
  ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {t}, Lighting{}, all, rgba, &open).ok());
  EXPECT_GT(open.visible_px, 100);
  EXPECT_EQ(open.visible_px, open.unoccluded_px);
  // The red target is in the image: its pixels are red.
  const cv::Vec4b c = rgba.at<cv::Vec4b>(open.visible_box_px.y + open.visible_box_px.height / 2,
                                         open.visible_box_px.x + open.visible_box_px.width / 2);
  EXPECT_GT(c[0], 100);
  EXPECT_LT(c[1], 10);
  ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {t, w}, Lighting{}, all, rgba, &hidden).ok());
  EXPECT_EQ(hidden.visible_px, 0);
  EXPECT_EQ(hidden.unoccluded_px, open.unoccluded_px);
  EXPECT_TRUE(hidden.visible_box_px.empty());
  // No red pixel survives in the image.
  int red = 0;
  for (int y = 0; y < rgba.rows; ++y)
    for (int x = 0; x < rgba.cols; ++x) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(y, x);
      red += p[0] > 100 && p[1] < 30 && p[2] < 30;
    }
  EXPECT_EQ(red, 0);
  // A wall behind the target hides nothing.
  w.T_world_object = translation(Vec3(15, 0, -1.0));
  ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {t, w}, Lighting{}, all, rgba, &behind).ok());
  EXPECT_EQ(behind.visible_px, open.visible_px);
}

// The image is not cleared between frames (objects tag their pixels with the frame's alpha; see
// renderer.cpp): over 300 frames of a box sliding across the view and a wall that comes and goes, each
// checked frame, tag wrap-around included, gives the bytes and the coverage of a fresh renderer.
TEST(Renderer, StalePixelsOfEarlierFramesNeverShow) {
  const int W = 160, H = 120;
  auto make = [&](Scene& sc, int& target, int& wall) {
    sc = make_scene(W, H);
    ASSERT_NE(sc.renderer, nullptr);
    auto t = sc.renderer->upload(make_box(Vec3f(0.5f, 0.5f, 1.7f), Vec3f(1, 0, 0)));
    auto w = sc.renderer->upload(make_box(Vec3f(0.2f, 2.0f, 3.0f), Vec3f(0.5f, 0.5f, 0.5f)));
    ASSERT_TRUE(t.ok() && w.ok());
    target = *t;
    wall = *w;
  };
  Scene s;
  int target = -1, wall = -1;
  make(s, target, wall);
  const Pose3 T_world_cam((Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished(), Vec3(0, 0, -1));
  auto items_at = [&](int k) {
    DrawItem t;
    t.mesh = target;
    t.role = DrawRole::kTarget;
    t.T_world_object = translation(Vec3(10, -4.0 + 0.03 * k, -0.85));
    std::vector<DrawItem> items{t};
    if ((k / 7) % 2 == 0) {
      DrawItem w;
      w.mesh = wall;
      w.T_world_object = translation(Vec3(6, -2.0 + 0.02 * k, -1.5));
      items.push_back(w);
    }
    return items;
  };
  const cv::Rect all(0, 0, W, H);
  int checked = 0;
  for (int k = 0; k < 300; ++k) {
    cv::Mat rgba;
    TargetCoverage cov;
    ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), items_at(k), Lighting{}, all, rgba, &cov).ok());
    if (k != 1 && k != 8 && k != 137 && k != 249 && k != 250 && k != 251 && k != 299) continue;
    Scene fresh;
    int ft = -1, fw = -1;
    make(fresh, ft, fw);
    ASSERT_EQ(ft, target);
    ASSERT_EQ(fw, wall);
    cv::Mat want;
    TargetCoverage want_cov;
    ASSERT_TRUE(fresh.renderer->render(clip_from_world(s.camera, T_world_cam), items_at(k), Lighting{}, all, want, &want_cov).ok());
    EXPECT_EQ(cv::norm(rgba, want, cv::NORM_INF), 0.0) << "frame " << k;
    EXPECT_EQ(cov.visible_px, want_cov.visible_px) << "frame " << k;
    EXPECT_EQ(cov.unoccluded_px, want_cov.unoccluded_px) << "frame " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 7);
}

// The renderer clears, draws and reads back only where objects can show (rectangles of mesh chunks,
// clipped to the near plane): every pixel whose ray meets an object must still show it, and no other
// pixel may, with boxes in one mesh in front of, beside, across and behind the camera.
TEST(Renderer, ObjectsShowWhereverTheirRaysHit) {
  Scene s = make_scene(320, 240);
  ASSERT_NE(s.renderer, nullptr);
  struct Box {
    Vec3 centre, size;
  };
  const std::vector<Box> boxes = {
      {{4.0, -3.0, -1.0}, {30.0, 1.0, 2.0}},  // along the view axis, from behind the camera to far ahead
      {{6.0, 2.0, -0.5}, {0.5, 0.5, 3.0}},    // ahead, right
      {{-3.0, 0.0, -1.0}, {1.0, 1.0, 1.0}},   // behind the camera
      {{2.0, 0.0, 1.2}, {2.0, 6.0, 0.4}},     // ahead, below, across the whole width
      {{40.0, -9.0, -4.0}, {1.0, 1.0, 8.0}},  // far, left
  };
  Mesh mesh;
  for (const Box& b : boxes) {
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    T.translation() = b.centre.cast<float>();
    mesh.append(make_box(b.size.cast<float>(), Vec3f(0.8f, 0.6f, 0.4f)), T);
  }
  auto id = s.renderer->upload(mesh);
  ASSERT_TRUE(id.ok());
  DrawItem item;
  item.mesh = *id;
  // Camera at 1 m height looking north (optical z = north), slightly down.
  const Mat3 R_world_cam = rotation_from_ypr(0.05, -0.1, 0.0) * (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  const Pose3 T_world_cam(R_world_cam, Vec3(0, 0, -1));
  Lighting light;
  light.sky_rgb = Vec3(0.2, 0.4, 0.8);
  cv::Mat rgba;
  ASSERT_TRUE(s.renderer->render(clip_from_world(s.camera, T_world_cam), {item}, light, {}, rgba, nullptr).ok());
  // Does the ray through pixel (u, v) meet a box grown (margin > 0) or shrunk (margin < 0) by `margin`?
  auto hits = [&](int u, int v, double margin) {
    const Vec3 o = T_world_cam.translation();
    const Vec3 ray_cam = s.camera.unproject(Vec2(u, v));  // unit length
    const Vec3 d = R_world_cam * ray_cam;
    for (const Box& b : boxes) {
      double t0 = 0.1 / ray_cam.z(), t1 = 500.0 / ray_cam.z();  // the near and far planes of clip_from_world
      for (int a = 0; a < 3 && t0 <= t1; ++a) {
        const double lo = b.centre(a) - 0.5 * b.size(a) - margin, hi = b.centre(a) + 0.5 * b.size(a) + margin;
        if (std::abs(d(a)) < 1e-12) {
          if (o(a) < lo || o(a) > hi) t0 = 2.0 * t1;
          continue;
        }
        const double ta = (lo - o(a)) / d(a), tb = (hi - o(a)) / d(a);
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
      }
      if (t0 <= t1) return true;
    }
    return false;
  };
  int object_px = 0, sky_px = 0;
  const cv::Vec4b sky = rgba.at<cv::Vec4b>(0, 319);  // the top right corner sees sky
  for (int v = 0; v < rgba.rows; ++v)
    for (int u = 0; u < rgba.cols; ++u) {
      const cv::Vec4b p = rgba.at<cv::Vec4b>(v, u);
      if (hits(u, v, -0.03)) {
        ++object_px;
        EXPECT_EQ(p[3], 255) << "object missing at pixel " << u << ", " << v;
      } else if (!hits(u, v, 0.03)) {
        ++sky_px;
        EXPECT_EQ(p, sky) << "not sky at pixel " << u << ", " << v;
      }
    }
  EXPECT_GT(object_px, 320 * 240 / 10);
  EXPECT_GT(sky_px, 320 * 240 / 5);
  EXPECT_EQ(sky[3], 0);
}

// Back-face culling of closed meshes: the faces it skips are behind front faces of the same mesh, so
// the image is the same but for pixel centres that fall exactly on a silhouette edge (where the
// rasteriser's tie rule may give the pixel to the back face); the coverage is the same.
TEST(Renderer, BackFaceCullingKeepsTheImage) {
  RendererParams off;
  off.cull_back_faces = false;
  auto culled = Renderer::create(320, 240);
  auto full = Renderer::create(320, 240, off);
  ASSERT_TRUE(culled.ok() && full.ok());
  const PinholeCamera cam = PinholeCamera::from_hfov(320, 240, deg_to_rad(60.0));
  Mesh scene;
  auto place = [&](const Mesh& m, const Vec3& p, double yaw) {
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    T.translate(p.cast<float>());
    T.rotate(Eigen::AngleAxisf(static_cast<float>(yaw), Vec3f::UnitZ()));
    scene.append(m, T);
  };
  place(make_box(Vec3f(2.0f, 3.0f, 4.0f), Vec3f(0.7f, 0.6f, 0.5f)), Vec3(12, -4, -2), 0.4);
  place(make_cylinder(0.3f, 3.0f, 8, Vec3f(0.3f, 0.2f, 0.1f)), Vec3(9, 2, 0), 0.0);
  place(make_sphere(1.5f, 16, 10, Vec3f(0.2f, 0.5f, 0.1f)), Vec3(9, 2, -4), 0.0);
  place(make_cone(1.0f, 2.0f, 12, Vec3f(0.6f, 0.2f, 0.2f)), Vec3(7, -1, 0), 0.0);
  Mesh target = make_box(Vec3f(0.4f, 0.5f, 1.7f), Vec3f(1, 0, 0));
  target.append(make_sphere(0.12f, 12, 8, Vec3f(0.8f, 0.6f, 0.5f)), Eigen::Affine3f(Eigen::Translation3f(0, 0, -0.97f)));
  auto ids_c = std::make_pair((*culled)->upload(scene), (*culled)->upload(target));
  auto ids_f = std::make_pair((*full)->upload(scene), (*full)->upload(target));
  ASSERT_TRUE(ids_c.first.ok() && ids_c.second.ok() && ids_f.first.ok() && ids_f.second.ok());
  std::vector<DrawItem> items(2);
  items[0].mesh = *ids_c.first;
  items[1].mesh = *ids_c.second;
  items[1].role = DrawRole::kTarget;
  items[1].T_world_object = translation(Vec3(8.5, 0.5, -0.85));
  const Mat3 R_world_cam = rotation_from_ypr(0.1, -0.15, 0.0) * (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  const Pose3 T_world_cam(R_world_cam, Vec3(0, 0, -2));
  const cv::Rect all(0, 0, 320, 240);
  cv::Mat a, b;
  TargetCoverage ca, cb;
  ASSERT_TRUE((*culled)->render(clip_from_world(cam, T_world_cam), items, Lighting{}, all, a, &ca).ok());
  ASSERT_TRUE((*full)->render(clip_from_world(cam, T_world_cam), items, Lighting{}, all, b, &cb).ok());
  int object_px = 0, differing = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) {
      object_px += b.at<cv::Vec4b>(v, u)[3] == 255;
      differing += a.at<cv::Vec4b>(v, u) != b.at<cv::Vec4b>(v, u);
    }
  EXPECT_GT(object_px, 320 * 240 / 10);
  EXPECT_LE(differing, object_px / 500) << differing << " of " << object_px << " object pixels differ";
  EXPECT_NEAR(ca.visible_px, cb.visible_px, 2);
  EXPECT_NEAR(ca.unoccluded_px, cb.unoccluded_px, 2);
  RecordProperty("differing_px", std::to_string(differing));
}

TEST(Renderer, RejectsBadInput) {
  EXPECT_FALSE(Renderer::create(0, 10).ok());
  Scene s = make_scene(32, 32);
  ASSERT_NE(s.renderer, nullptr);
  EXPECT_FALSE(s.renderer->upload(Mesh{}).ok());
  EXPECT_FALSE(s.renderer->set_ground(GroundTexture{}).ok());
}

// The library does not set LP_NUM_THREADS (CTest sets 0 for the tests): a thread count that differs
// from it is refused with a message naming the variable, not silently ignored.
TEST(Renderer, ThreadsMustMatchTheEnvironment) {
  const char* lp = std::getenv(kLlvmpipeThreadsEnv);
  ASSERT_NE(lp, nullptr) << "run through ctest, or set LP_NUM_THREADS=0";
  RendererParams p;
  p.threads = std::string(lp) == "3" ? 2 : 3;
  const auto r = Renderer::create(32, 32, p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_NE(r.error().message.find("LP_NUM_THREADS"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace skytrack::sim

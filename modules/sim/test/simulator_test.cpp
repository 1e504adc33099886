#include "skytrack/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim_test_util.hpp"

namespace skytrack::sim {
namespace {

using test::clean_image;
using test::small_scenario;

std::unique_ptr<Simulator> make(const Scenario& sc, std::optional<uint64_t> seed = std::nullopt) {
  auto s = Simulator::create(sc, seed);
  if (!s.ok()) {
    ADD_FAILURE() << s.error().describe();
    return nullptr;
  }
  return std::move(*s);
}

// Runs to the end with a time-varying command; returns every output.
std::vector<SimOutput> run(Simulator& sim) {
  std::vector<SimOutput> outs;
  while (!sim.finished()) {
    auto o = sim.advance();
    if (!o.ok()) {
      ADD_FAILURE() << o.error().describe();
      break;
    }
    if (o->control_tick) {
      const double t = o->t.seconds();
      VehicleCommand c;
      c.velocity_m_s = Vec3(1.0 + 0.5 * std::sin(t), 0.3 * std::cos(2 * t), 0.0);
      c.yaw_rate_rad_s = 0.2 * std::sin(0.7 * t);
      c.altitude_m = 5.0;
      sim.set_vehicle_command(c);
      GimbalCommand g;
      g.yaw_rate_rad_s = 0.3 * std::sin(1.3 * t);
      sim.set_gimbal_command(g);
    }
    outs.push_back(std::move(*o));
  }
  return outs;
}

TEST(Simulator, SameSeedGivesTheSameFramesAndStates) {
  Scenario sc = small_scenario(1.5);
  auto a = make(sc, 7), b = make(sc, 7), c = make(sc, 8);
  ASSERT_TRUE(a && b && c);
  const auto oa = run(*a), ob = run(*b), oc = run(*c);
  ASSERT_EQ(oa.size(), ob.size());
  int frames = 0;
  for (std::size_t i = 0; i < oa.size(); ++i) {
    EXPECT_EQ(oa[i].t, ob[i].t);
    EXPECT_EQ(oa[i].truth.vehicle.T_world_body.translation(), ob[i].truth.vehicle.T_world_body.translation());
    EXPECT_EQ(oa[i].truth.target.p_world_m, ob[i].truth.target.p_world_m);
    ASSERT_EQ(oa[i].frames.size(), ob[i].frames.size());
    for (std::size_t f = 0; f < oa[i].frames.size(); ++f) {
      EXPECT_EQ(cv::norm(oa[i].frames[f].image_bgr, ob[i].frames[f].image_bgr, cv::NORM_INF), 0.0);
      EXPECT_EQ(oa[i].frames[f].t_image, ob[i].frames[f].t_image);
      ++frames;
    }
    ASSERT_EQ(oa[i].sensors.gps.size(), ob[i].sensors.gps.size());
    for (std::size_t g = 0; g < oa[i].sensors.gps.size(); ++g)
      EXPECT_EQ(oa[i].sensors.gps[g].p_world_m, ob[i].sensors.gps[g].p_world_m);
  }
  EXPECT_GT(frames, 30);
  // Another seed: another world, walk and noise.
  bool differs = false;
  for (std::size_t i = 0; i < std::min(oa.size(), oc.size()) && !differs; ++i)
    if (!oa[i].frames.empty() && !oc[i].frames.empty())
      differs = cv::norm(oa[i].frames[0].image_bgr, oc[i].frames[0].image_bgr, cv::NORM_INF) > 0.0;
  EXPECT_TRUE(differs);
}

TEST(Simulator, LockstepTicksAtControlAndVideoRates) {
  Scenario sc = small_scenario(1.0);
  sc.camera.render = false;
  sc.camera.faults.latency_ms = 0.0;
  sc.camera.faults.latency_jitter_ms = 0.0;
  sc.camera.faults.drop_probability = 0.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  std::vector<int64_t> ticks, frames;
  for (const auto& o : run(*sim)) {
    if (o.control_tick) ticks.push_back(o.t.ns());
    for (const auto& f : o.frames) frames.push_back(f.t_capture.ns());
  }
  ASSERT_EQ(ticks.size(), 11u);  // 0, 0.1, ..., 1.0 s
  for (std::size_t k = 0; k < ticks.size(); ++k) EXPECT_EQ(ticks[k], static_cast<int64_t>(k) * 100'000'000);
  ASSERT_EQ(frames.size(), 31u);  // 30 Hz over [0, 1] s
  for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frames[k], std::llround(k * 1e9 / 30.0));
}

TEST(Simulator, FrameDropsAndLatency) {
  Scenario sc = small_scenario(4.0);
  sc.camera.faults.drop_probability = 0.2;
  sc.camera.faults.drop_burst_mean_frames = 2.0;
  sc.camera.faults.latency_ms = 150.0;
  sc.camera.faults.latency_jitter_ms = 0.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  std::vector<CaptureRecord> captures;
  std::vector<int64_t> delivered;
  for (const auto& o : run(*sim)) {
    captures.insert(captures.end(), o.captures.begin(), o.captures.end());
    for (const auto& f : o.frames) {
      // t_image = t_capture + latency, and the frame arrives exactly then.
      EXPECT_EQ((f.t_image - f.t_capture).count(), 150'000'000);
      EXPECT_EQ(o.t, f.t_image);
      EXPECT_FALSE(f.image_bgr.empty());
      delivered.push_back(f.index);
    }
  }
  ASSERT_EQ(captures.size(), 121u);
  int dropped = 0;
  std::vector<int64_t> expected;
  for (const auto& c : captures) {
    if (c.dropped) ++dropped;
    else if (c.t_capture.ns() + 150'000'000 <= sc.duration_s * 1e9) expected.push_back(c.index);
  }
  EXPECT_EQ(delivered, expected);  // every kept frame, in order, none of the dropped ones
  EXPECT_EQ((*sim).stats().frames_dropped, dropped);
  // Stationary share of dropped frames p L / (1 - p + p L) = 1/3.
  EXPECT_NEAR(static_cast<double>(dropped) / captures.size(), 1.0 / 3.0, 0.15);

  // Jitter: latencies in [latency, latency + jitter], deliveries in capture order.
  sc.camera.faults.drop_probability = 0.0;
  sc.camera.faults.latency_jitter_ms = 80.0;
  sc.camera.render = false;
  auto jit = make(sc);
  ASSERT_TRUE(jit);
  int64_t last = 0;
  for (const auto& o : run(*jit))
    for (const auto& f : o.frames) {
      const int64_t lat = (f.t_image - f.t_capture).count();
      EXPECT_GE(lat, 150'000'000);
      EXPECT_GE(f.t_image.ns(), last);
      last = f.t_image.ns();
      EXPECT_LE(lat, 230'000'000 + 34'000'000);  // jitter plus waiting for a later-delivered predecessor
    }
}

// A person walks through a closed building: the rendered coverage shows it fully hidden for over 3 s.
TEST(Simulator, OccluderHidesTheTargetInRenderedFrames) {
  Scenario sc = clean_image(small_scenario(12.0));
  sc.world.random_trees.count = 0;
  OccluderParams box;
  box.n_m = 0.0;
  box.e_m = 0.0;
  box.length_m = 6.0;
  box.width_m = 3.0;
  box.height_m = 3.0;
  box.walkable = true;
  sc.world.occluders = {box};
  sc.target.motion = TargetMotion::kScripted;
  sc.target.scripted = {{0.0, -7.0, 0.0, 0.0}, {12.0, 7.0, 0.0, 0.0}};  // 1.17 m/s northwards
  sc.target.scripted_smooth = false;
  sc.vehicle.initial = {0.0, -12.0, 6.0, 90.0};  // west of the box, facing east
  sc.gimbal.initial_pitch_deg = -26.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  double hidden_run = 0.0, longest = 0.0;
  int visible_early = 0, frames = 0;
  while (!sim->finished()) {
    auto r = sim->advance();
    ASSERT_TRUE(r.ok());
    const SimOutput& o = *r;
    for (const auto& f : o.frames) {
      ++frames;
      ASSERT_TRUE(f.target.from_render);
      ASSERT_TRUE(f.target.in_fov) << f.t_capture.seconds();
      if (f.t_capture.seconds() < 1.0) visible_early += f.target.visible_fraction > 0.9;
      if (f.target.visible_px == 0) {
        hidden_run += 1.0 / 30.0;
        EXPECT_TRUE(f.target.visible_box_px.empty());
      } else {
        hidden_run = 0.0;
      }
      longest = std::max(longest, hidden_run);
    }
    // Keep the drone still and the camera on the target.
    if (o.control_tick) {
      sim->set_vehicle_command(VehicleCommand{});
      GimbalCommand g;
      const Vec3 d = o.truth.target.p_world_m - o.truth.vehicle.T_world_body.translation();
      g.yaw_rad = std::atan2(d.y(), d.x()) - deg_to_rad(90.0);
      g.pitch_rad = deg_to_rad(-26.0);
      sim->set_gimbal_command(g);
    }
  }
  EXPECT_GT(frames, 300);
  EXPECT_GT(visible_early, 20);
  EXPECT_GE(longest, 3.0);
}

// A rendered target lands where the simulator's camera chain projects it (within 0.5 px).
TEST(Simulator, RenderedTargetCentroidMatchesProjection) {
  Scenario sc = clean_image(small_scenario(1.0));
  sc.world.random_trees.count = 0;
  sc.world.occluders.clear();
  sc.world.ground.texture = "procedural";
  sc.target.kind = TargetKind::kRectangle;
  sc.target.appearance.primary_rgb = {1.0, 0.0, 0.0};
  sc.target.motion = TargetMotion::kConstantVelocity;
  sc.target.constant_velocity = {0.0, 0.0};
  sc.target.start_n_m = 1.3;
  sc.target.start_e_m = 0.4;
  sc.vehicle.initial = {-3.0, 0.0, 4.0, 10.0};
  sc.gimbal.initial_pitch_deg = -50.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  auto o = sim->advance();
  ASSERT_TRUE(o.ok());
  ASSERT_FALSE(o->frames.empty());
  const SimFrame& f = o->frames[0];
  ASSERT_TRUE(f.target.center_px.has_value());
  cv::Mat hsv, mask;
  cv::cvtColor(f.image_bgr, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(f.image_bgr, cv::Scalar(0, 0, 120), cv::Scalar(40, 40, 255), mask);  // red
  const cv::Moments m = cv::moments(mask, true);
  ASSERT_GT(m.m00, 50.0);
  const Vec2 centroid(m.m10 / m.m00, m.m01 / m.m00);
  // Seen obliquely, the near half of the rectangle is larger: compare with the area centroid of its
  // projected top face (shoelace formula), not with the projection of its centre.
  std::vector<Vec2> quad;
  for (const Vec2& c : {Vec2(0.25, 0.175), Vec2(0.25, -0.175), Vec2(-0.25, -0.175), Vec2(-0.25, 0.175)}) {
    const auto uv = sim->camera().project(f.truth.T_world_cam.inverse() * Vec3(1.3 + c.x(), 0.4 + c.y(), -0.011));
    ASSERT_TRUE(uv.has_value());
    quad.push_back(*uv);
  }
  double area = 0.0;
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec2& a = quad[i];
    const Vec2& b = quad[(i + 1) % 4];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += 0.5 * cross;
    c += (a + b) * cross;
  }
  c /= 6.0 * area;
  EXPECT_LT((centroid - c).norm(), 0.5) << centroid.transpose() << " vs " << c.transpose();
  EXPECT_LT((*f.target.center_px - c).norm(), 1.5);
  // The visible box from the coverage buffer hugs the projected box.
  EXPECT_NEAR(f.target.visible_box_px.x, f.target.box_px.x, 1.0);
  EXPECT_NEAR(f.target.visible_box_px.width, f.target.box_px.width, 2.0);
  EXPECT_NEAR(f.target.visible_fraction, 1.0, 1e-9);
}

// An aerial image as the ground: north up, east right, metres as configured.
TEST(Simulator, GroundImageIsPlacedNorthUp) {
  const std::string path = (std::filesystem::temp_directory_path() / "skytrack_sim_ground_test.png").string();
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::rectangle(img, cv::Rect(150, 30, 20, 20), cv::Scalar(0, 0, 255), -1);  // red square in the north-east
  ASSERT_TRUE(cv::imwrite(path, img));
  Scenario sc = clean_image(small_scenario(0.5));
  sc.world.random_trees.count = 0;
  sc.world.occluders.clear();
  sc.world.ground.texture = "image";
  sc.world.ground.image_path = path;
  sc.world.ground.image_width_m = 20.0;  // 0.1 m per pixel, centred on the origin
  sc.world.ground.detail_strength = 0.0;
  sc.target.start_n_m = -50.0;  // out of view
  sc.vehicle.initial = {0.0, 0.0, 25.0, 0.0};
  sc.gimbal.initial_pitch_deg = -90.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  auto o = sim->advance();
  ASSERT_TRUE(o.ok() && !o->frames.empty());
  const SimFrame& f = o->frames[0];
  // The square's centre: column 160 -> east (160 - 100 + 0.5) * 0.1 m; row 40 -> north (100 - 40 - 0.5) * 0.1 m.
  const Vec3 p_world(5.95, 6.05, 0.0);
  const auto uv = sim->camera().project(f.truth.T_world_cam.inverse() * p_world);
  ASSERT_TRUE(uv.has_value());
  const cv::Vec3b c = f.image_bgr.at<cv::Vec3b>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x())));
  EXPECT_GT(c[2], 150);
  EXPECT_LT(c[1], 40);
  // Its mirror images (north-west, south-east) are grey.
  for (const Vec3& q : {Vec3(5.95, -6.05, 0.0), Vec3(-5.95, 6.05, 0.0)}) {
    const auto w = sim->camera().project(f.truth.T_world_cam.inverse() * q);
    ASSERT_TRUE(w.has_value());
    const cv::Vec3b g = f.image_bgr.at<cv::Vec3b>(static_cast<int>(std::lround(w->y())), static_cast<int>(std::lround(w->x())));
    EXPECT_LT(std::abs(g[2] - g[1]), 20);
  }
  std::filesystem::remove(path);
}

TEST(Simulator, MissingGroundImageIsAnError) {
  Scenario sc = small_scenario(0.5);
  sc.world.ground.texture = "image";
  sc.world.ground.image_path = "/nonexistent/aerial.png";
  auto sim = Simulator::create(sc);
  ASSERT_FALSE(sim.ok());
  EXPECT_NE(sim.error().message.find("/nonexistent/aerial.png"), std::string::npos);
}

TEST(Simulator, AutoExposureCompensatesALightDrop) {
  Scenario sc = small_scenario(6.0);
  sc.camera.noise.read_sigma_dn = 0.0;
  sc.camera.noise.shot_gain_dn = 0.0;
  sc.world.lighting.keyframes = {{0.0, 1.0, 1.0}, {2.0, 1.0, 1.0}, {2.5, 0.3, 0.5}};
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  double gain_before = 0, gain_after = 0, mean_before = 0, mean_dip = 1e9, mean_after = 0;
  for (const auto& o : run(*sim))
    for (const auto& f : o.frames) {
      const double t = f.t_capture.seconds(), mean = cv::mean(f.image_bgr)[1];
      if (t > 1.5 && t < 2.0) gain_before = f.exposure_gain, mean_before = mean;
      if (t > 2.5 && t < 3.0) mean_dip = std::min(mean_dip, mean);
      if (t > 5.5) gain_after = f.exposure_gain, mean_after = mean;
    }
  EXPECT_GT(gain_after, 1.5 * gain_before);
  EXPECT_LT(mean_dip, 0.8 * mean_before);                // the image darkens first ...
  EXPECT_NEAR(mean_after, mean_before, 0.15 * mean_before);  // ... and auto exposure brings it back
}

TEST(Simulator, MotionBlurSmearsAFastPan) {
  auto sharpness = [](MotionBlurMode mode) {
    Scenario sc = clean_image(small_scenario(0.5));
    sc.camera.motion_blur.mode = mode;
    sc.camera.motion_blur.exposure_time_ms = 20.0;
    sc.camera.motion_blur.samples = 6;
    sc.gimbal.rate_time_constant_s = 0.0;
    auto sim = make(sc);
    GimbalCommand g;
    g.yaw_rate_rad_s = deg_to_rad(150.0);
    sim->set_gimbal_command(g);
    double lap_var = -1;
    while (!sim->finished() && lap_var < 0) {
      auto o = sim->advance();
      for (const auto& f : o->frames)
        if (f.t_capture.seconds() > 0.2) {
          cv::Mat gray, lap;
          cv::cvtColor(f.image_bgr, gray, cv::COLOR_BGR2GRAY);
          cv::Laplacian(gray, lap, CV_32F);
          cv::Scalar mu, sd;
          cv::meanStdDev(lap, mu, sd);
          lap_var = sd[0] * sd[0];
        }
    }
    return lap_var;
  };
  const double none = sharpness(MotionBlurMode::kNone);
  const double kernel = sharpness(MotionBlurMode::kKernel);
  const double super = sharpness(MotionBlurMode::kSupersample);
  EXPECT_LT(kernel, 0.6 * none);
  EXPECT_LT(super, 0.6 * none);
}

TEST(Simulator, SensorsSampleAtTheirRatesWithTheirNoise) {
  Scenario sc = small_scenario(20.0);
  sc.camera.render = false;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  SensorSamples all;
  for (const auto& o : run(*sim)) all.append(o.sensors);
  const double T = sc.duration_s;
  EXPECT_NEAR(static_cast<double>(all.attitude.size()), T * sc.sensors.attitude.rate_hz, 2.0);
  EXPECT_NEAR(static_cast<double>(all.gps.size()), T * sc.sensors.gps.rate_hz - sc.sensors.gps.latency_ms * 1e-3 * sc.sensors.gps.rate_hz, 2.0);
  EXPECT_NEAR(static_cast<double>(all.velocity.size()), T * sc.sensors.velocity.rate_hz, 2.0);
  EXPECT_NEAR(static_cast<double>(all.gimbal.size()), T * sc.sensors.gimbal.rate_hz, 2.0);
  int baro = 0, sonar = 0;
  for (const auto& a : all.altitude) {
    if (a.source == AltitudeSample::Source::kBarometer) ++baro;
    else {
      ++sonar;
      EXPECT_GT(a.altitude_m, 4.0);  // the drone holds about 5 m over flat ground
      EXPECT_LT(a.altitude_m, 6.0);
    }
  }
  EXPECT_NEAR(baro, T * sc.sensors.barometer.rate_hz, 2.0);
  EXPECT_NEAR(sonar, T * sc.sensors.ultrasonic.rate_hz, 2.0);
  for (const auto& g : all.gps) EXPECT_LT((g.p_world_m - Vec3(-6, 0, -5)).norm(), 40.0);
  // GPS samples carry their measurement time; they arrive latency_ms later.
  EXPECT_EQ(all.gps.front().t.ns(), 0);
}

TEST(Simulator, UltrasonicIsSilentOutOfRange) {
  Scenario sc = small_scenario(3.0);
  sc.camera.render = false;
  sc.vehicle.initial.altitude_m = 10.0;  // above the 6 m reach
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  int sonar = 0;
  while (!sim->finished()) {
    auto o = sim->advance();
    ASSERT_TRUE(o.ok());
    for (const auto& a : o->sensors.altitude) sonar += a.source == AltitudeSample::Source::kUltrasonic;
  }
  EXPECT_EQ(sonar, 0);
}

TEST(Simulator, EveryVehicleModelFliesInTheLoop) {
  for (auto model : {VehicleModel::kPointMass, VehicleModel::kQuadrotor, VehicleModel::kArDroneHuang, VehicleModel::kArDronePereira}) {
    Scenario sc = small_scenario(12.0);
    sc.camera.render = false;
    sc.vehicle.model = model;
    auto sim = make(sc);
    ASSERT_TRUE(sim);
    VehicleCommand c;
    c.velocity_m_s = Vec3(1.0, 0.0, 0.0);
    c.altitude_m = 5.0;
    sim->set_vehicle_command(c);
    while (!sim->finished()) ASSERT_TRUE(sim->advance().ok());
    const VehicleState s = sim->truth().vehicle;
    EXPECT_NEAR(s.v_heading_m_s().x(), 1.0, 0.1) << static_cast<int>(model);
    EXPECT_NEAR(s.altitude_m(), 5.0, 0.2) << static_cast<int>(model);
  }
}

TEST(Simulator, TargetsOfEveryKindRender) {
  for (auto kind : {TargetKind::kPerson, TargetKind::kCar, TargetKind::kRectangle, TargetKind::kDrone}) {
    Scenario sc = clean_image(small_scenario(0.2));
    sc.world.random_trees.count = 0;
    sc.target.kind = kind;
    sc.target.altitude_m = kind == TargetKind::kDrone ? 1.5 : 0.0;
    sc.target.motion = TargetMotion::kConstantVelocity;
    sc.target.start_n_m = 0.0;
    auto sim = make(sc);
    ASSERT_TRUE(sim);
    auto o = sim->advance();
    ASSERT_TRUE(o.ok() && !o->frames.empty());
    EXPECT_TRUE(o->frames[0].target.in_fov) << static_cast<int>(kind);
    EXPECT_GT(o->frames[0].target.visible_px, 20) << static_cast<int>(kind);
  }
}

}  // namespace
}  // namespace skytrack::sim

namespace skytrack::sim {
namespace {

// With a distorted calibration the renderer draws an ideal canvas that is remapped: the rendered target
// still lands on the distorted projection (centroid of the distorted outline) within 0.5 px.
TEST(Simulator, DistortedCalibrationRendersWhereTheModelProjects) {
  const std::string calib = (std::filesystem::temp_directory_path() / "skytrack_sim_calib_test.yaml").string();
  {
    std::ofstream f(calib);
    f << "image_width: 640\nimage_height: 360\n"
         "camera_matrix: {rows: 3, cols: 3, data: [520, 0, 319.5, 0, 520, 179.5, 0, 0, 1]}\n"
         "distortion_coefficients: {rows: 1, cols: 5, data: [-0.3, 0.1, 0.0, 0.0, 0.0]}\n";
  }
  Scenario sc = clean_image(small_scenario(0.2));
  sc.world.random_trees.count = 0;
  sc.world.occluders.clear();
  sc.camera.calibration_file = calib;
  sc.target.kind = TargetKind::kRectangle;
  sc.target.appearance.primary_rgb = {1.0, 0.0, 0.0};
  sc.target.motion = TargetMotion::kConstantVelocity;
  sc.target.constant_velocity = {0.0, 0.0};
  sc.target.start_n_m = 1.15;   // near the top-left corner of a nadir view from 6 m
  sc.target.start_e_m = -2.42;
  sc.vehicle.initial = {0.0, 0.0, 6.0, 0.0};
  sc.gimbal.initial_pitch_deg = -90.0;
  auto sim = make(sc);
  ASSERT_TRUE(sim);
  ASSERT_TRUE(sim->camera().has_distortion());
  auto o = sim->advance();
  ASSERT_TRUE(o.ok() && !o->frames.empty());
  const SimFrame& f = o->frames[0];
  ASSERT_EQ(f.image_bgr.cols, 640);
  ASSERT_EQ(f.image_bgr.rows, 360);
  cv::Mat mask;
  cv::inRange(f.image_bgr, cv::Scalar(0, 0, 120), cv::Scalar(40, 40, 255), mask);
  const cv::Moments m = cv::moments(mask, true);
  ASSERT_GT(m.m00, 200.0);
  const Vec2 centroid(m.m10 / m.m00, m.m01 / m.m00);
  // Distorted outline of the top face, 50 points per edge, and its area centroid.
  std::vector<Vec2> poly;
  const Vec2 corners[] = {{0.25, 0.175}, {0.25, -0.175}, {-0.25, -0.175}, {-0.25, 0.175}};
  for (int e = 0; e < 4; ++e)
    for (int i = 0; i < 50; ++i) {
      const Vec2 c = corners[e] + (corners[(e + 1) % 4] - corners[e]) * (i / 50.0);
      const auto uv = sim->camera().project(f.truth.T_world_cam.inverse() * Vec3(1.15 + c.x(), -2.42 + c.y(), -0.011));
      ASSERT_TRUE(uv.has_value());
      poly.push_back(*uv);
    }
  double area = 0.0;
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % poly.size()];
    const double cross = a.x() * b.y() - b.x() * a.y();
    area += 0.5 * cross;
    c += (a + b) * cross;
  }
  c /= 6.0 * area;
  EXPECT_LT((centroid - c).norm(), 0.5) << centroid.transpose() << " vs " << c.transpose();
  // Without distortion the target would be elsewhere: the test is sensitive to it.
  const Vec3 pc = f.truth.T_world_cam.inverse() * Vec3(1.15, -2.42, -0.011);
  const Vec2 ideal(520 * pc.x() / pc.z() + 319.5, 520 * pc.y() / pc.z() + 179.5);
  EXPECT_GT((ideal - c).norm(), 5.0);
  EXPECT_TRUE(f.target.visible_box_px.contains(cv::Point2d(c.x(), c.y())));
  std::filesystem::remove(calib);
}

}  // namespace
}  // namespace skytrack::sim

// The procedural ground textures (world.hpp): deterministic per seed, different between seeds and from
// the grass, seamless when tiled; and every scenario file of modules/sim/scenarios loads and builds its
// world, trajectory and vehicle (issue 18 item 4).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>

#include "skytrack/sim/scenario.hpp"
#include "skytrack/sim/simulator.hpp"
#include "skytrack/sim/world.hpp"

namespace fs = std::filesystem;

namespace skytrack::sim {
namespace {

constexpr int kSizePx = 256;
constexpr double kSizeM = 12.8;  // 5 cm texels: small and fast, every feature still present

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

// Mean |difference| between neighbouring columns (and rows) inside the tile and across its wrap-around
// edge: a seamless tile has no larger step at the edge than inside.
void expect_seamless(const cv::Mat& img, const std::string& name) {
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  const int n = f.cols;
  auto step = [&](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar m = cv::mean(d);
    return (m[0] + m[1] + m[2]) / 3.0;
  };
  double inside_c = 0.0, inside_r = 0.0;
  for (int i = 0; i + 1 < n; ++i) {
    inside_c += step(f.col(i), f.col(i + 1));
    inside_r += step(f.row(i), f.row(i + 1));
  }
  inside_c /= n - 1;
  inside_r /= n - 1;
  EXPECT_LT(step(f.col(n - 1), f.col(0)), 2.0 * inside_c + 1.0) << name << ": seam between the last and first column";
  EXPECT_LT(step(f.row(n - 1), f.row(0)), 2.0 * inside_r + 1.0) << name << ": seam between the last and first row";
}

TEST(GroundTexture, ProceduralVariantsAreDeterministicPerSeedAndDifferFromGrass) {
  const cv::Mat grass = make_procedural_ground(kSizePx, kSizeM, 3);
  // "procedural" is the grass texture of every existing scenario, unchanged; "grass" names the same.
  EXPECT_TRUE(same(*make_named_ground("procedural", kSizePx, kSizeM, 3), grass));
  EXPECT_TRUE(same(*make_named_ground("grass", kSizePx, kSizeM, 3), grass));
  cv::Scalar grass_mean = cv::mean(grass);
  for (const std::string name : {"water", "snow", "asphalt"}) {
    SCOPED_TRACE(name);
    const auto a = make_named_ground(name, kSizePx, kSizeM, 3);
    const auto b = make_named_ground(name, kSizePx, kSizeM, 3);
    const auto c = make_named_ground(name, kSizePx, kSizeM, 4);
    ASSERT_TRUE(a && b && c);
    ASSERT_EQ(a->type(), CV_8UC3);
    ASSERT_EQ(a->rows, kSizePx);
    ASSERT_EQ(a->cols, kSizePx);
    EXPECT_TRUE(same(*a, *b)) << "the same seed must give the same texture";
    EXPECT_GT(mean_abs_diff(*a, *c), 2.0) << "another seed must give another texture";
    EXPECT_GT(mean_abs_diff(*a, grass), 20.0) << "must not look like grass";
    // Not flat: a tracker needs texture to be fooled by (and the renderer's mip levels something to average).
    cv::Mat grey;
    cv::cvtColor(*a, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(grey, mean, sd);
    EXPECT_GT(sd[0], 3.0);
    expect_seamless(*a, name);
    const cv::Scalar m = cv::mean(*a);
    EXPECT_GT(std::abs(m[0] - grass_mean[0]) + std::abs(m[1] - grass_mean[1]) + std::abs(m[2] - grass_mean[2]), 30.0);
  }
  expect_seamless(grass, "grass");
  // Their character: water is blue (B > R), snow is bright, asphalt is dark and grey.
  const cv::Scalar water = cv::mean(*make_named_ground("water", kSizePx, kSizeM, 3));
  const cv::Scalar snow = cv::mean(*make_named_ground("snow", kSizePx, kSizeM, 3));
  const cv::Scalar asphalt = cv::mean(*make_named_ground("asphalt", kSizePx, kSizeM, 3));
  EXPECT_GT(water[0], water[2] + 20.0);
  EXPECT_GT(snow[0] + snow[1] + snow[2], 3 * 180.0);
  EXPECT_LT(asphalt[0] + asphalt[1] + asphalt[2], 3 * 110.0);
  EXPECT_LT(std::abs(asphalt[0] - asphalt[2]), 15.0);
  EXPECT_FALSE(make_named_ground("lava", kSizePx, kSizeM, 3).has_value());
  EXPECT_FALSE(make_named_ground("image", kSizePx, kSizeM, 3).has_value());
}

TEST(GroundTexture, AnUnknownTextureNameIsAnErrorListingTheKnownOnes) {
  WorldParams p = Scenario::default_world();
  p.ground.texture = "lava";
  p.ground.procedural_size_px = 64;
  auto w = World::create(p, 1, {});
  ASSERT_TRUE(w.ok());
  auto t = w->make_ground_texture(1);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("world.ground.texture"), std::string::npos);
  for (const char* n : {"water", "snow", "asphalt", "image"}) EXPECT_NE(t.error().message.find(n), std::string::npos) << n;
}

// Every scenario file loads, is named after its file, says what it tests in its header comment, and
// builds: world, target trajectory, vehicle (no rendering, so it stays fast). The drone never starts
// inside an occluder.
TEST(ScenarioFiles, EveryFileOfTheFolderLoadsAndBuilds) {
  const fs::path dir = fs::path(SKYTRACK_SOURCE_DIR) / "modules" / "sim" / "scenarios";
  int count = 0;
  for (const auto& f : fs::directory_iterator(dir)) {
    if (f.path().extension() != ".yaml" || f.path().filename() == "suite.yaml") continue;
    SCOPED_TRACE(f.path().string());
    ++count;
    std::ifstream in(f.path());
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first.rfind("# ", 0), 0u) << "the file starts with a comment saying what it tests";
    auto sc = load_scenario(f.path().string());
    ASSERT_TRUE(sc.ok()) << sc.error().describe();
    EXPECT_EQ(sc->name, f.path().stem().string());
    if (sc->name != "default") {
      EXPECT_NE(first.find("role: "), std::string::npos) << "the header names the suite role";
    }
    Scenario s = *sc;
    s.camera.render = false;
    s.duration_s = std::min(s.duration_s, 5.0);
    auto sim = Simulator::create(s);
    ASSERT_TRUE(sim.ok()) << sim.error().describe();
    const World* w = &(*sim)->world();
    const Vec3 start(s.vehicle.initial.n_m, s.vehicle.initial.e_m, -s.vehicle.initial.altitude_m);
    for (const Vec3& dir3 : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)})
      EXPECT_FALSE(w->ray_hit(start - 0.05 * dir3, dir3, 0.1).has_value()) << "the drone starts inside an occluder";
    // The procedural textures at a small size (the real size is the renderer's business).
    s.world.ground.procedural_size_px = 64;
    auto w2 = World::create(s.world, 1, {});
    ASSERT_TRUE(w2.ok());
    if (s.world.ground.texture != "image") {
      EXPECT_TRUE(w2->make_ground_texture(1).ok()) << s.world.ground.texture;
    }
  }
  EXPECT_GE(count, 7);
}

}  // namespace
}  // namespace skytrack::sim

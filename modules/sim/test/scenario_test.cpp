#include "skytrack/sim/scenario.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "skytrack/sim/simulator.hpp"

namespace skytrack::sim {
namespace {

TEST(Scenario, DefaultYamlFileIsTheBuiltInDefault) {
  auto s = load_scenario(SKYTRACK_SOURCE_DIR "/modules/sim/scenarios/default.yaml");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_EQ(dump_scenario(*s), dump_scenario(Scenario{}));
}

TEST(Scenario, DumpRoundTrips) {
  Scenario a;
  a.target.kind = TargetKind::kCar;
  a.vehicle.model = VehicleModel::kArDronePereira;
  a.world.occluders.pop_back();
  a.target.scripted = {{0.0, 1.0, 2.0, 0.0}, {5.0, 3.0, 4.0, 0.0}};
  auto b = parse_scenario(YAML::Load(dump_scenario(a)), "round trip");
  ASSERT_TRUE(b.ok()) << b.error().describe();
  EXPECT_EQ(dump_scenario(*b), dump_scenario(a));
}

TEST(Scenario, ErrorsNameTheSourceAndKey) {
  auto e1 = parse_scenario(YAML::Load("world: {grund: {}}"), "s.yaml");
  ASSERT_FALSE(e1.ok());
  EXPECT_NE(e1.error().message.find("s.yaml"), std::string::npos);
  EXPECT_NE(e1.error().message.find("world.grund"), std::string::npos);
  auto e2 = parse_scenario(YAML::Load("world: {occluders: [{shape: box, height_m: -1}]}"), "s.yaml");
  ASSERT_FALSE(e2.ok());
  EXPECT_NE(e2.error().message.find("world.occluders[0]"), std::string::npos) << e2.error().message;
  EXPECT_NE(e2.error().message.find("height_m"), std::string::npos);
  auto e3 = parse_scenario(YAML::Load("target: {scripted: 3}"), "s.yaml");
  ASSERT_FALSE(e3.ok());
  EXPECT_NE(e3.error().message.find("expected a list"), std::string::npos);
  auto e4 = parse_scenario(YAML::Load("vehicle: {model: helicopter}"), "s.yaml");
  ASSERT_FALSE(e4.ok());
  EXPECT_NE(e4.error().message.find("point_mass"), std::string::npos);
  EXPECT_FALSE(load_scenario("/nonexistent/scenario.yaml").ok());
}

TEST(Scenario, ListsReplaceTheDefaults) {
  auto s = parse_scenario(YAML::Load("world: {occluders: [], lighting: {keyframes: [{t_s: 0, sun_scale: 0.5}]}}"), "s");
  ASSERT_TRUE(s.ok()) << s.error().describe();
  EXPECT_TRUE(s->world.occluders.empty());
  ASSERT_EQ(s->world.lighting.keyframes.size(), 1u);
  EXPECT_DOUBLE_EQ(s->world.lighting.keyframes[0].sun_scale, 0.5);
  EXPECT_EQ(s->target.random_waypoints.passes.size(), 1u);  // untouched list keeps its default
}

TEST(Scenario, BadOccluderShapeIsRejectedBySimulator) {
  Scenario sc;
  sc.camera.render = false;
  sc.world.occluders[0].shape = "pyramid";
  auto sim = Simulator::create(sc);
  ASSERT_FALSE(sim.ok());
  EXPECT_NE(sim.error().message.find("pyramid"), std::string::npos);
}

// The default scenario has one full occlusion of at least 3 s: the person is wholly inside the closed
// passage, so no viewpoint sees any of it.
TEST(Scenario, DefaultScenarioHasAFullOcclusionOfAtLeastThreeSeconds) {
  Scenario sc;
  sc.camera.render = false;
  auto sim = Simulator::create(sc);
  ASSERT_TRUE(sim.ok()) << sim.error().describe();
  const World& w = (*sim)->world();
  const OccluderParams& passage = w.occluders()[0];
  ASSERT_TRUE(passage.walkable);
  double longest = 0.0, run = 0.0;
  int hidden_views = 0, inside_samples = 0;
  for (double t = 0.0; t <= sc.duration_s; t += 0.05) {
    const TargetState s = (*sim)->target_at(Timestamp::from_seconds(t));
    // 0.6 m: the reach of a swinging leg or arm beyond the body centre.
    const bool inside = std::abs(s.p_world_m.x() - passage.n_m) < 0.5 * passage.length_m - 0.6 &&
                        std::abs(s.p_world_m.y() - passage.e_m) < 0.5 * passage.width_m - 0.6;
    run = inside ? run + 0.05 : 0.0;
    longest = std::max(longest, run);
    if (inside) {
      ++inside_samples;
      // A drone 6 m behind and 5 m above, looking at the target, sees none of it.
      const Vec3 eye = s.p_world_m + Vec3(-6.0 * std::cos(s.heading_rad), -6.0 * std::sin(s.heading_rad), -5.0);
      const Vec3 fwd = (s.p_world_m + Vec3(0, 0, -0.9) - eye).normalized();
      const Vec3 right = Vec3::UnitZ().cross(fwd).normalized();
      Mat3 R;
      R.col(0) = right;
      R.col(1) = fwd.cross(right);
      R.col(2) = fwd;
      const TargetImageTruth ti = (*sim)->project_target(Pose3(R, eye), s);
      EXPECT_TRUE(ti.in_fov);
      hidden_views += ti.visible_fraction == 0.0;
    }
  }
  EXPECT_GE(longest, 3.0);
  RecordProperty("longest_full_occlusion_s", std::to_string(longest));
  EXPECT_EQ(hidden_views, inside_samples);
}

}  // namespace
}  // namespace skytrack::sim

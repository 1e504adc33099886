#include "skytrack/sim/target.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skytrack::sim {
namespace {

World empty_world() { return *World::create(WorldParams{}, 1, {}); }

TEST(TargetTrajectory, ConstantVelocityIsExact) {
  TargetParams p;
  p.motion = TargetMotion::kConstantVelocity;
  p.start_n_m = 2.0;
  p.constant_velocity = {1.5, -0.5};
  auto tr = TargetTrajectory::create(p, empty_world(), 10.0, 1);
  ASSERT_TRUE(tr.ok());
  const TargetState s = tr->at(Timestamp::from_seconds(4.0));
  EXPECT_TRUE(s.p_world_m.isApprox(Vec3(8.0, -2.0, 0.0), 1e-12));
  EXPECT_NEAR(s.heading_rad, std::atan2(-0.5, 1.5), 1e-12);
}

TEST(TargetTrajectory, ScriptedPathPassesThroughItsWaypoints) {
  TargetParams p;
  p.motion = TargetMotion::kScripted;
  p.scripted = {{0.0, 0.0, 0.0, 0.0}, {4.0, 4.0, 0.0, 0.0}, {8.0, 4.0, 4.0, 2.0}, {12.0, 0.0, 4.0, 0.0}};
  for (bool smooth : {true, false}) {
    p.scripted_smooth = smooth;
    auto tr = TargetTrajectory::create(p, empty_world(), 12.0, 1);
    ASSERT_TRUE(tr.ok());
    for (const auto& w : p.scripted)
      EXPECT_TRUE(tr->at(Timestamp::from_seconds(w.t_s)).p_world_m.isApprox(Vec3(w.n_m, w.e_m, -w.altitude_m), 1e-9));
    // Velocity is the derivative of position.
    const double t = 5.3, h = 1e-4;
    const Vec3 fd = (tr->at(Timestamp::from_seconds(t + h)).p_world_m - tr->at(Timestamp::from_seconds(t - h)).p_world_m) / (2 * h);
    EXPECT_TRUE(tr->at(Timestamp::from_seconds(t)).v_world_m_s.isApprox(fd, 1e-4));
  }
  p.scripted[2].t_s = 3.0;  // not increasing
  EXPECT_FALSE(TargetTrajectory::create(p, empty_world(), 12.0, 1).ok());
}

TEST(TargetTrajectory, RandomWaypointsRespectTheirLimitsAndObstacles) {
  WorldParams wp;
  OccluderParams wall;
  wall.n_m = 10.0;
  wall.length_m = 6.0;
  wall.width_m = 6.0;
  wp.occluders = {wall};
  wp.random_trees.count = 15;
  wp.random_trees.area_half_m = 30.0;
  auto world = World::create(wp, 3, {Vec2::Zero()});
  ASSERT_TRUE(world.ok());
  TargetParams p;
  const RandomWaypointParams& rp = p.random_waypoints;
  auto tr = TargetTrajectory::create(p, *world, 300.0, 3);
  ASSERT_TRUE(tr.ok());
  double max_speed = 0.0, min_cruise_speed = 1e9, max_turn = 0.0, prev_heading = 0.0;
  const double dt = 0.01;
  for (double t = 0.0; t < 300.0; t += dt) {
    const TargetState s = tr->at(Timestamp::from_seconds(t));
    const double speed = s.v_world_m_s.norm();
    max_speed = std::max(max_speed, speed);
    if (t > 1.0) max_turn = std::max(max_turn, std::abs(wrap_angle(s.heading_rad - prev_heading)) / dt);
    prev_heading = s.heading_rad;
    if (speed > 0.5) min_cruise_speed = std::min(min_cruise_speed, speed);
    EXPECT_LE(s.p_world_m.head<2>().cwiseAbs().maxCoeff(), rp.area_half_m + 2.0);
    // Never inside a trunk or the wall.
    for (const Footprint& f : world->obstacles()) {
      const Vec2 d = Eigen::Rotation2Dd(-f.yaw_rad) * (s.p_world_m.head<2>() - f.center);
      if (f.radius > 0) EXPECT_GT(d.norm(), f.radius) << t;
      else EXPECT_FALSE(std::abs(d.x()) < f.half_size.x() && std::abs(d.y()) < f.half_size.y()) << t;
    }
  }
  EXPECT_LE(max_speed, rp.speed_max_m_s + 1e-9);
  EXPECT_GT(max_speed, 0.8 * rp.speed_max_m_s);  // speeds vary over the walk
  EXPECT_LE(max_turn, deg_to_rad(rp.turn_rate_max_deg_s) * 1.05);
  // Position and velocity agree.
  const double t = 77.7, h = 0.005;
  const Vec3 fd = (tr->at(Timestamp::from_seconds(t + h)).p_world_m - tr->at(Timestamp::from_seconds(t - h)).p_world_m) / (2 * h);
  EXPECT_LT((tr->at(Timestamp::from_seconds(t)).v_world_m_s - fd).norm(), 0.02);
}

TEST(TargetModel, PersonIsAboutHumanSizedAndSwingsItsLegs) {
  const TargetModel m = TargetModel::make(TargetKind::kPerson, TargetAppearance{});
  TargetState s;
  s.v_world_m_s = Vec3(1.4, 0.0, 0.0);
  s.gait_phase_rad = kPi / 2;
  double zmin = 0.0, zmax = -10.0;
  for (const Vec3& p : m.surface_points(s)) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  EXPECT_NEAR(-zmin, 1.75, 0.05);  // height
  EXPECT_GT(zmax, -0.02);          // feet on the ground
  const auto poses = m.part_poses(s);
  ASSERT_EQ(poses.size(), 5u);
  EXPECT_FALSE(poses[1].matrix().isApprox(poses[0].matrix()));  // a leg is swung
}

}  // namespace
}  // namespace skytrack::sim

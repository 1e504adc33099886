#pragma once
// Targets: what they look like (walking person, car, seed 003's red rectangle, seed 004's small drone) and
// how they move (seed 000 VI-D random way-points with varying speed and acceleration, constant velocity,
// or a scripted path of time-stamped way-points). A trajectory is computed once for the whole scenario,
// so the target's state is a pure function of time, independent of how the simulator steps.

#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/sim/mesh.hpp"
#include "skytrack/sim/world.hpp"

namespace skytrack::sim {

enum class TargetKind { kPerson, kCar, kRectangle, kDrone };
enum class TargetMotion { kRandomWaypoints, kConstantVelocity, kScripted };

struct TargetState {
  Vec3 p_world_m = Vec3::Zero();     // reference point: on the ground under the target (drone: its centre)
  Vec3 v_world_m_s = Vec3::Zero();
  Vec3 a_world_m_s2 = Vec3::Zero();
  double heading_rad = 0.0;          // direction the target faces
  double gait_phase_rad = 0.0;       // walking cycle (person)
};

// A forced segment of a random walk: after t_s, the target walks from `from` to `to` in a straight line
// (how the default scenario sends the person through a covered passage for a full occlusion).
struct WaypointPass {
  double t_s = 60.0;
  double from_n_m = 0.0, from_e_m = 0.0;
  double to_n_m = 10.0, to_e_m = 0.0;
  double speed_m_s = 1.2;
  template <class V>
  void visit(V& v) {
    v.field("t_s", t_s, 0.0, 1e7);
    v.field("from_n_m", from_n_m, -1e5, 1e5);
    v.field("from_e_m", from_e_m, -1e5, 1e5);
    v.field("to_n_m", to_n_m, -1e5, 1e5);
    v.field("to_e_m", to_e_m, -1e5, 1e5);
    v.field("speed_m_s", speed_m_s, 0.01, 100.0);
  }
};

// Seed 000 VI-D: "a set of random way-points with varying velocities and accelerations".
struct RandomWaypointParams {
  double area_half_m = 40.0;          // way-points within +-area around the start
  double leg_min_m = 6.0;             // distance between consecutive way-points
  double leg_max_m = 25.0;
  double speed_min_m_s = 0.6;         // cruise speed, drawn per leg and re-drawn within legs (walking person)
  double speed_max_m_s = 1.8;
  double accel_min_m_s2 = 0.2;        // acceleration towards the cruise speed, drawn per leg
  double accel_max_m_s2 = 1.0;
  double speed_change_interval_s = 8.0;  // mean time between re-draws of the cruise speed within a leg
  double turn_rate_max_deg_s = 90.0;  // heading rate limit
  double pause_probability = 0.15;    // chance to stand still at a way-point
  double pause_min_s = 1.0;
  double pause_max_s = 4.0;
  double arrive_radius_m = 1.0;
  std::vector<WaypointPass> passes;   // YAML list "passes"
  template <class V>
  void visit(V& v) {
    v.field("area_half_m", area_half_m, 1.0, 1e5);
    v.field("leg_min_m", leg_min_m, 0.1, 1e5);
    v.field("leg_max_m", leg_max_m, 0.1, 1e5);
    v.field("speed_min_m_s", speed_min_m_s, 0.0, 100.0);
    v.field("speed_max_m_s", speed_max_m_s, 0.01, 100.0);
    v.field("accel_min_m_s2", accel_min_m_s2, 0.01, 100.0);
    v.field("accel_max_m_s2", accel_max_m_s2, 0.01, 100.0);
    v.field("speed_change_interval_s", speed_change_interval_s, 0.1, 1e5);
    v.field("turn_rate_max_deg_s", turn_rate_max_deg_s, 1.0, 3600.0);
    v.field("pause_probability", pause_probability, 0.0, 1.0);
    v.field("pause_min_s", pause_min_s, 0.0, 1e4);
    v.field("pause_max_s", pause_max_s, 0.0, 1e4);
    v.field("arrive_radius_m", arrive_radius_m, 0.05, 100.0);
  }
};

struct ConstantVelocityParams {
  double vn_m_s = 1.0;  // north velocity
  double ve_m_s = 0.0;  // east velocity
  template <class V>
  void visit(V& v) {
    v.field("vn_m_s", vn_m_s, -100.0, 100.0);
    v.field("ve_m_s", ve_m_s, -100.0, 100.0);
  }
};

struct ScriptedWaypoint {
  double t_s = 0.0;
  double n_m = 0.0;
  double e_m = 0.0;
  double altitude_m = 0.0;  // above the ground
  template <class V>
  void visit(V& v) {
    v.field("t_s", t_s, 0.0, 1e7);
    v.field("n_m", n_m, -1e5, 1e5);
    v.field("e_m", e_m, -1e5, 1e5);
    v.field("altitude_m", altitude_m, 0.0, 1e4);
  }
};

struct TargetAppearance {
  std::vector<double> primary_rgb{0.75, 0.12, 0.10};    // person: shirt; car: body; rectangle: face; drone: body
  std::vector<double> secondary_rgb{0.12, 0.14, 0.22};  // person: trousers; car: windows; drone: rotors
  double scale = 1.0;                                   // size multiplier
  template <class V>
  void visit(V& v) {
    v.field("primary_rgb", primary_rgb, 0.0, 1.0);
    v.field("secondary_rgb", secondary_rgb, 0.0, 1.0);
    v.field("scale", scale, 0.05, 20.0);
  }
};

struct TargetParams {
  TargetKind kind = TargetKind::kPerson;                  // issue 3's default: a walking person
  TargetMotion motion = TargetMotion::kRandomWaypoints;   // seed 000 VI-D
  double start_n_m = 0.0;
  double start_e_m = 0.0;
  double start_heading_deg = 0.0;
  double altitude_m = 0.0;          // flight height of a drone target (ground targets: 0)
  RandomWaypointParams random_waypoints;
  ConstantVelocityParams constant_velocity;
  std::vector<ScriptedWaypoint> scripted;  // YAML list "scripted"
  bool scripted_smooth = true;      // Catmull-Rom through the scripted way-points (false: straight segments)
  TargetAppearance appearance;
  template <class V>
  void visit(V& v) {
    v.choice("kind", kind,
             {{"person", TargetKind::kPerson}, {"car", TargetKind::kCar}, {"rectangle", TargetKind::kRectangle},
              {"drone", TargetKind::kDrone}});
    v.choice("motion", motion,
             {{"random_waypoints", TargetMotion::kRandomWaypoints},
              {"constant_velocity", TargetMotion::kConstantVelocity},
              {"scripted", TargetMotion::kScripted}});
    v.field("start_n_m", start_n_m, -1e5, 1e5);
    v.field("start_e_m", start_e_m, -1e5, 1e5);
    v.field("start_heading_deg", start_heading_deg, -360.0, 360.0);
    v.field("altitude_m", altitude_m, 0.0, 1e4);
    v.section("random_waypoints", random_waypoints);
    v.section("constant_velocity", constant_velocity);
    v.field("scripted_smooth", scripted_smooth);
    v.section("appearance", appearance);
  }
};

class TargetTrajectory {
 public:
  // Random way-points draw from Rng(seed, "target_motion") and avoid the world's obstacles.
  static Result<TargetTrajectory> create(const TargetParams& params, const World& world, double duration_s,
                                         uint64_t seed);
  [[nodiscard]] TargetState at(Timestamp t) const;
  [[nodiscard]] double duration_s() const { return duration_s_; }

 private:
  TargetParams p_;
  double duration_s_ = 0.0;
  double dt_s_ = 0.01;
  std::vector<TargetState> samples_;  // random way-points, every dt_s_
};

// Mesh parts of a target and where they are for a state: parts in the target's frame (x forward,
// y right, z down, origin on the ground under its centre), posed in the world by part_poses().
class TargetModel {
 public:
  static TargetModel make(TargetKind kind, const TargetAppearance& appearance);
  [[nodiscard]] const std::vector<Mesh>& parts() const { return parts_; }
  [[nodiscard]] std::vector<Eigen::Affine3f> part_poses(const TargetState& s) const;
  // Points on the target's surface (world frame) for geometric visibility and its image box.
  [[nodiscard]] std::vector<Vec3> surface_points(const TargetState& s) const;
  [[nodiscard]] TargetKind kind() const { return kind_; }

 private:
  enum class Motion { kRigid, kLeftLeg, kRightLeg, kLeftArm, kRightArm };
  TargetKind kind_ = TargetKind::kPerson;
  std::vector<Mesh> parts_;
  std::vector<Motion> motion_;
  std::vector<Vec3f> pivot_;
  double scale_ = 1.0;
};

}  // namespace skytrack::sim

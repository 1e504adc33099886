#include "skytrack/sim/target.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

#include "skytrack/core/random.hpp"

namespace skytrack::sim {

namespace {

constexpr double kStrideM = 1.4;       // distance per full walking cycle of an adult (two steps)
constexpr double kObstacleMarginM = 0.6;

bool segment_hits_footprint(const Vec2& a, const Vec2& b, const Footprint& f, double margin) {
  if (f.radius > 0.0) {
    const Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((f.center - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + t * ab - f.center).norm() < f.radius + margin;
  }
  const Eigen::Rotation2Dd Rinv(-f.yaw_rad);
  const Vec2 p = Rinv * (a - f.center), q = Rinv * (b - f.center);
  const Vec2 h = f.half_size + Vec2::Constant(margin);
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = q - p;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(d(i)) < 1e-12) {
      if (std::abs(p(i)) > h(i)) return false;
      continue;
    }
    double lo = (-h(i) - p(i)) / d(i), hi = (h(i) - p(i)) / d(i);
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
    if (t0 > t1) return false;
  }
  return true;
}

TargetState hermite(const TargetState& a, const TargetState& b, double dt, double s) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  TargetState o;
  o.p_world_m = h00 * a.p_world_m + h10 * dt * a.v_world_m_s + h01 * b.p_world_m + h11 * dt * b.v_world_m_s;
  o.v_world_m_s = (1 - s) * a.v_world_m_s + s * b.v_world_m_s;
  o.a_world_m_s2 = (1 - s) * a.a_world_m_s2 + s * b.a_world_m_s2;
  o.heading_rad = a.heading_rad + s * wrap_angle(b.heading_rad - a.heading_rad);
  o.gait_phase_rad = a.gait_phase_rad + s * (b.gait_phase_rad - a.gait_phase_rad);
  return o;
}

}  // namespace

Result<TargetTrajectory> TargetTrajectory::create(const TargetParams& params, const World& world, double duration_s,
                                                  uint64_t seed) {
  TargetTrajectory tr;
  tr.p_ = params;
  tr.duration_s_ = duration_s;
  if (params.motion == TargetMotion::kScripted) {
    if (params.scripted.empty())
      return make_error(ErrorCode::kInvalidArgument, "target.scripted: motion is 'scripted' but no way-points are given");
    for (std::size_t i = 1; i < params.scripted.size(); ++i)
      if (params.scripted[i].t_s <= params.scripted[i - 1].t_s)
        return make_error(ErrorCode::kInvalidArgument,
                          "target.scripted[" + std::to_string(i) + "].t_s: way-point times must increase");
    return tr;
  }
  if (params.motion == TargetMotion::kConstantVelocity) return tr;

  const RandomWaypointParams& rp = params.random_waypoints;
  if (rp.leg_min_m > rp.leg_max_m || rp.speed_min_m_s > rp.speed_max_m_s || rp.accel_min_m_s2 > rp.accel_max_m_s2 ||
      rp.pause_min_s > rp.pause_max_s)
    return make_error(ErrorCode::kInvalidArgument, "target.random_waypoints: a minimum is above its maximum");
  Rng rng(seed, "target_motion");
  const Vec2 start(params.start_n_m, params.start_e_m);
  std::vector<WaypointPass> passes = rp.passes;
  std::sort(passes.begin(), passes.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  std::size_t next_pass = 0;
  struct Leg {
    Vec2 to;
    std::optional<double> speed;
  };
  std::deque<Leg> legs;
  const double dt = tr.dt_s_;
  double t = 0.0;
  Vec2 p = start;
  double heading = deg_to_rad(params.start_heading_deg);
  double speed = 0.0, phase = 0.0, pause_left = 0.0;
  double cruise = rng.uniform(rp.speed_min_m_s, rp.speed_max_m_s);
  double accel = rng.uniform(rp.accel_min_m_s2, rp.accel_max_m_s2);
  double next_speed_change = rng.uniform(0.5, 1.5) * rp.speed_change_interval_s;
  Vec2 last_waypoint = start;

  auto clear = [&](const Vec2& a, const Vec2& b) {
    for (const Footprint& f : world.obstacles())
      if (segment_hits_footprint(a, b, f, kObstacleMarginM)) return false;
    return true;
  };
  auto inside_area = [&](const Vec2& c) { return (c - start).cwiseAbs().maxCoeff() <= rp.area_half_m; };
  // Walks to `goal` around obstacles: straight when clear, else through one random detour point.
  auto route_to = [&](const Vec2& goal) {
    if (!clear(last_waypoint, goal)) {
      for (int attempt = 0; attempt < 300; ++attempt) {
        const Vec2 c = last_waypoint + rng.uniform(0.3, 1.0) * (goal - last_waypoint) +
                       rng.uniform(-1.0, 1.0) * 15.0 * Vec2(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        if (inside_area(c) && clear(last_waypoint, c) && clear(c, goal)) {
          legs.push_back({c, std::nullopt});
          break;
        }
      }
    }
    legs.push_back({goal, std::nullopt});
    last_waypoint = goal;
  };
  auto plan_next = [&]() {
    if (next_pass < passes.size() && t >= passes[next_pass].t_s) {
      // Lead-in 3 m before the entry so that the target walks straight through.
      const WaypointPass& ps = passes[next_pass++];
      const Vec2 from(ps.from_n_m, ps.from_e_m), to(ps.to_n_m, ps.to_e_m);
      const Vec2 dir = (to - from).normalized();
      route_to(from - 3.0 * dir);
      legs.push_back({from, ps.speed_m_s});
      legs.push_back({to, ps.speed_m_s});
      last_waypoint = to;
      return;
    }
    for (int attempt = 0; attempt < 300; ++attempt) {
      const double dist = rng.uniform(rp.leg_min_m, rp.leg_max_m), dir = rng.uniform(0.0, 2.0 * kPi);
      const Vec2 c = last_waypoint + dist * Vec2(std::cos(dir), std::sin(dir));
      if (!inside_area(c) || !clear(last_waypoint, c)) continue;
      legs.push_back({c, std::nullopt});
      last_waypoint = c;
      return;
    }
    route_to(start);  // nothing found: walk back to the start
  };

  const auto n = static_cast<std::size_t>(std::ceil(duration_s / dt)) + 2;
  tr.samples_.reserve(n);
  const double turn_max = deg_to_rad(rp.turn_rate_max_deg_s);
  const double z = -params.altitude_m;
  for (std::size_t k = 0; k < n; ++k) {
    TargetState s;
    s.p_world_m = Vec3(p.x(), p.y(), z);
    s.v_world_m_s = Vec3(speed * std::cos(heading), speed * std::sin(heading), 0.0);
    s.heading_rad = heading;
    s.gait_phase_rad = phase;
    tr.samples_.push_back(s);

    double target_speed = 0.0;
    if (pause_left > 0.0) {
      pause_left -= dt;
    } else {
      if (legs.empty()) plan_next();
      Vec2 d = legs.front().to - p;
      if (d.norm() < rp.arrive_radius_m) {
        legs.pop_front();
        const bool paused = legs.empty() && rng.bernoulli(rp.pause_probability);
        if (paused) pause_left = rng.uniform(rp.pause_min_s, rp.pause_max_s);
        if (legs.empty()) plan_next();
        cruise = rng.uniform(rp.speed_min_m_s, rp.speed_max_m_s);
        accel = rng.uniform(rp.accel_min_m_s2, rp.accel_max_m_s2);
        d = legs.front().to - p;
      }
      if (pause_left <= 0.0) {
        const double err = wrap_angle(std::atan2(d.y(), d.x()) - heading);
        heading = wrap_angle(heading + std::clamp(err, -turn_max * dt, turn_max * dt));
        if (t >= next_speed_change) {
          cruise = rng.uniform(rp.speed_min_m_s, rp.speed_max_m_s);
          next_speed_change = t + rng.uniform(0.5, 1.5) * rp.speed_change_interval_s;
        }
        // Slow down for sharp turns so that the turn-rate limit never makes the target circle a way-point.
        target_speed = legs.front().speed.value_or(cruise) * std::max(0.2, std::cos(err));
      }
    }
    const double a = legs.empty() || !legs.front().speed ? accel : rp.accel_max_m_s2;
    speed += std::clamp(target_speed - speed, -a * dt, a * dt);
    p += speed * dt * Vec2(std::cos(heading), std::sin(heading));
    phase += 2.0 * kPi * speed * dt / (kStrideM * params.appearance.scale);
    t += dt;
  }
  for (std::size_t k = 0; k < tr.samples_.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, tr.samples_.size() - 1);
    tr.samples_[k].a_world_m_s2 = (tr.samples_[b].v_world_m_s - tr.samples_[a].v_world_m_s) / (dt * static_cast<double>(b - a));
  }
  return tr;
}

TargetState TargetTrajectory::at(Timestamp t) const {
  const double ts = std::max(0.0, t.seconds());
  TargetState s;
  if (p_.motion == TargetMotion::kConstantVelocity) {
    const Vec3 v(p_.constant_velocity.vn_m_s, p_.constant_velocity.ve_m_s, 0.0);
    s.p_world_m = Vec3(p_.start_n_m, p_.start_e_m, -p_.altitude_m) + v * ts;
    s.v_world_m_s = v;
    s.heading_rad = v.head<2>().norm() > 1e-9 ? std::atan2(v.y(), v.x()) : deg_to_rad(p_.start_heading_deg);
    s.gait_phase_rad = 2.0 * kPi * v.norm() * ts / (kStrideM * p_.appearance.scale);
    return s;
  }
  if (p_.motion == TargetMotion::kScripted) {
    const auto& w = p_.scripted;
    auto pos = [&](std::size_t i) { return Vec3(w[i].n_m, w[i].e_m, -w[i].altitude_m); };
    if (w.size() == 1 || ts <= w.front().t_s) {
      s.p_world_m = pos(0);
    } else if (ts >= w.back().t_s) {
      s.p_world_m = pos(w.size() - 1);
    } else {
      std::size_t i = 0;
      while (i + 1 < w.size() && w[i + 1].t_s < ts) ++i;
      const double t0 = w[i].t_s, t1 = w[i + 1].t_s, h = t1 - t0, u = (ts - t0) / h;
      const Vec3 p0 = pos(i), p1 = pos(i + 1);
      if (!p_.scripted_smooth) {
        s.p_world_m = p0 + u * (p1 - p0);
        s.v_world_m_s = (p1 - p0) / h;
      } else {
        // Catmull-Rom tangents (one-sided at the ends), cubic Hermite in between.
        auto tangent = [&](std::size_t j) -> Vec3 {
          const std::size_t a = j == 0 ? 0 : j - 1, b = std::min(j + 1, w.size() - 1);
          return (pos(b) - pos(a)) / (w[b].t_s - w[a].t_s);
        };
        const Vec3 m0 = tangent(i) * h, m1 = tangent(i + 1) * h;
        const double u2 = u * u, u3 = u2 * u;
        s.p_world_m = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
        s.v_world_m_s = ((6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 + (3 * u2 - 2 * u) * m1) / h;
        s.a_world_m_s2 = ((12 * u - 6) * p0 + (6 * u - 4) * m0 + (-12 * u + 6) * p1 + (6 * u - 2) * m1) / (h * h);
      }
      const Vec3 dir = p1 - p0;
      s.heading_rad = s.v_world_m_s.head<2>().norm() > 0.05 ? std::atan2(s.v_world_m_s.y(), s.v_world_m_s.x())
                                                            : std::atan2(dir.y(), dir.x());
    }
    // Gait phase from the distance along the way-points covered so far (approximate, for animation only).
    double dist = 0.0;
    for (std::size_t i = 0; i + 1 < w.size() && w[i].t_s < ts; ++i) {
      const double f = std::min(1.0, (ts - w[i].t_s) / (w[i + 1].t_s - w[i].t_s));
      dist += f * (pos(i + 1) - pos(i)).head<2>().norm();
    }
    s.gait_phase_rad = 2.0 * kPi * dist / (kStrideM * p_.appearance.scale);
    return s;
  }
  const double x = ts / dt_s_;
  const auto k = std::min(static_cast<std::size_t>(x), samples_.size() - 2);
  return hermite(samples_[k], samples_[k + 1], dt_s_, std::clamp(x - static_cast<double>(k), 0.0, 1.0));
}

// ---------------------------------------------------------------------------------------------------
TargetModel TargetModel::make(TargetKind kind, const TargetAppearance& ap) {
  TargetModel m;
  m.kind_ = kind;
  m.scale_ = ap.scale;
  auto col = [](const std::vector<double>& c, Vec3f fb) {
    return c.size() == 3 ? Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])) : fb;
  };
  const Vec3f primary = col(ap.primary_rgb, Vec3f(0.75f, 0.12f, 0.10f));
  const Vec3f secondary = col(ap.secondary_rgb, Vec3f(0.12f, 0.14f, 0.22f));
  const Vec3f skin(0.80f, 0.60f, 0.46f), dark(0.06f, 0.06f, 0.07f);
  auto at = [](float x, float y, float z) {
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    T.translate(Vec3f(x, y, z));
    return T;
  };
  auto add = [&](Mesh mesh, Motion motion, Vec3f pivot) {
    m.parts_.push_back(std::move(mesh));
    m.motion_.push_back(motion);
    m.pivot_.push_back(pivot);
  };
  switch (kind) {
    case TargetKind::kPerson: {
      Mesh body;
      body.append(make_box(Vec3f(0.24f, 0.42f, 0.60f), primary), at(0, 0, -1.15f));       // torso
      body.append(make_sphere(0.11f, 12, 8, skin), at(0, 0, -1.60f));                     // head
      body.append(make_sphere(0.115f, 12, 8, Vec3f(0.15f, 0.10f, 0.07f)), at(-0.02f, 0, -1.64f));  // hair
      add(std::move(body), Motion::kRigid, Vec3f::Zero());
      for (int side : {-1, 1}) {
        const float y = 0.1f * static_cast<float>(side);
        Mesh leg;
        leg.append(make_box(Vec3f(0.15f, 0.15f, 0.80f), secondary), at(0, y, -0.46f));
        leg.append(make_box(Vec3f(0.26f, 0.12f, 0.08f), dark), at(0.05f, y, -0.04f));   // shoe
        add(std::move(leg), side < 0 ? Motion::kLeftLeg : Motion::kRightLeg, Vec3f(0, y, -0.86f));
        const float ya = 0.27f * static_cast<float>(side);
        Mesh arm;
        arm.append(make_box(Vec3f(0.10f, 0.10f, 0.52f), primary), at(0, ya, -1.16f));
        arm.append(make_box(Vec3f(0.09f, 0.09f, 0.10f), skin), at(0, ya, -0.85f));     // hand
        add(std::move(arm), side < 0 ? Motion::kLeftArm : Motion::kRightArm, Vec3f(0, ya, -1.42f));
      }
      break;
    }
    case TargetKind::kCar: {
      Mesh car;
      car.append(make_box(Vec3f(4.4f, 1.8f, 0.70f), primary), at(0, 0, -0.65f));
      car.append(make_box(Vec3f(2.3f, 1.62f, 0.55f), secondary), at(-0.2f, 0, -1.27f));  // windows
      car.append(make_box(Vec3f(2.0f, 1.50f, 0.05f), primary), at(-0.2f, 0, -1.57f));    // roof
      Eigen::Affine3f wheel_axis = Eigen::Affine3f::Identity();
      wheel_axis.rotate(Eigen::AngleAxisf(static_cast<float>(kPi / 2), Vec3f::UnitX()));
      for (float x : {-1.4f, 1.4f})
        for (float y : {-0.78f, 0.78f}) {
          Eigen::Affine3f T = at(x, y - 0.125f, -0.33f) * wheel_axis;
          car.append(make_cylinder(0.33f, 0.25f, 12, dark), T);
        }
      add(std::move(car), Motion::kRigid, Vec3f::Zero());
      break;
    }
    case TargetKind::kRectangle: {
      Mesh r = make_box(Vec3f(0.50f, 0.35f, 0.01f), primary);  // seed 003's red target, flat on the ground
      Mesh placed;
      placed.append(r, at(0, 0, -0.006f));
      add(std::move(placed), Motion::kRigid, Vec3f::Zero());
      break;
    }
    case TargetKind::kDrone: {
      Mesh d;
      d.append(make_box(Vec3f(0.18f, 0.18f, 0.07f), primary));
      for (float a : {0.25f * static_cast<float>(kPi), -0.25f * static_cast<float>(kPi)}) {
        Eigen::Affine3f T = Eigen::Affine3f::Identity();
        T.rotate(Eigen::AngleAxisf(a, Vec3f::UnitZ()));
        d.append(make_box(Vec3f(0.50f, 0.025f, 0.02f), dark), T);
      }
      for (float x : {-0.177f, 0.177f})
        for (float y : {-0.177f, 0.177f}) d.append(make_cylinder(0.11f, 0.01f, 16, secondary), at(x, y, -0.02f));
      add(std::move(d), Motion::kRigid, Vec3f::Zero());
      break;
    }
  }
  if (ap.scale != 1.0) {
    for (auto& part : m.parts_)
      for (auto& p : part.positions) p *= static_cast<float>(ap.scale);
    for (auto& pv : m.pivot_) pv *= static_cast<float>(ap.scale);
  }
  return m;
}

std::vector<Eigen::Affine3f> TargetModel::part_poses(const TargetState& s) const {
  Eigen::Affine3f T_world_target = Eigen::Affine3f::Identity();
  T_world_target.translate(s.p_world_m.cast<float>());
  T_world_target.rotate(Eigen::AngleAxisf(static_cast<float>(s.heading_rad), Vec3f::UnitZ()));
  const double walk = std::min(1.0, s.v_world_m_s.head<2>().norm() / 1.0);
  const double swing = std::sin(s.gait_phase_rad) * walk;
  std::vector<Eigen::Affine3f> poses;
  poses.reserve(parts_.size());
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    double angle = 0.0;
    switch (motion_[i]) {
      case Motion::kRigid: break;
      case Motion::kLeftLeg: angle = 0.45 * swing; break;
      case Motion::kRightLeg: angle = -0.45 * swing; break;
      case Motion::kLeftArm: angle = -0.35 * swing; break;
      case Motion::kRightArm: angle = 0.35 * swing; break;
    }
    Eigen::Affine3f T = T_world_target;
    if (angle != 0.0) {
      // Swing about the body's y axis (right) at the hip or shoulder.
      T.translate(pivot_[i]);
      T.rotate(Eigen::AngleAxisf(static_cast<float>(angle), Vec3f::UnitY()));
      T.translate(-pivot_[i]);
    }
    poses.push_back(T);
  }
  return poses;
}

std::vector<Vec3> TargetModel::surface_points(const TargetState& s) const {
  const auto poses = part_poses(s);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < parts_.size(); ++i)
    for (const Vec3f& p : parts_[i].positions) pts.push_back((poses[i] * p).cast<double>());
  return pts;
}

}  // namespace skytrack::sim

// The Lyapunov following law (seed 000 eq. 8-14) and the PID alternative, on the planar kinematics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "skytrack/control/following_controller.hpp"

namespace skytrack::control {
namespace {

const DistanceBand kBand = distance_band(5.0, StrategyParams{});  // h = 5 m: [1.82, 13.74] m

// World kinematics of the planar problem: vehicle (north, east, yaw), target (north, east).
struct World {
  Vec2 p_uav{0, 0};
  double yaw = 0.0;
  Vec2 p_target{0, 0};
  Vec2 v_target{0, 0};
  [[nodiscard]] RelativeState relative() const { return relative_state(p_uav, yaw, p_target, v_target); }
};

// Derivative of the world state under body-frame commands.
struct WorldRate {
  Vec2 dp_uav;
  double dyaw;
  Vec2 dp_target;
};
WorldRate world_rate(const World& w, const VelocityCommand& c) {
  const double cy = std::cos(w.yaw), sy = std::sin(w.yaw);
  return {Vec2(cy * c.vx_m_s - sy * c.vy_m_s, sy * c.vx_m_s + cy * c.vy_m_s), c.yaw_rate_rad_s, w.v_target};
}
World advance(const World& w, const WorldRate& r, double h) {
  World o = w;
  o.p_uav += h * r.dp_uav;
  o.yaw += h * r.dyaw;
  o.p_target += h * r.dp_target;
  return o;
}
// One RK4 step of the closed loop with the control law evaluated continuously.
World rk4(const World& w, double h, const std::function<VelocityCommand(const RelativeState&)>& law) {
  const WorldRate k1 = world_rate(w, law(w.relative()));
  const World w2 = advance(w, k1, h / 2);
  const WorldRate k2 = world_rate(w2, law(w2.relative()));
  const World w3 = advance(w, k2, h / 2);
  const WorldRate k3 = world_rate(w3, law(w3.relative()));
  const World w4 = advance(w, k3, h);
  const WorldRate k4 = world_rate(w4, law(w4.relative()));
  World o = w;
  o.p_uav += h / 6 * (k1.dp_uav + 2 * k2.dp_uav + 2 * k3.dp_uav + k4.dp_uav);
  o.yaw += h / 6 * (k1.dyaw + 2 * k2.dyaw + 2 * k3.dyaw + k4.dyaw);
  o.p_target += h * w.v_target;
  return o;
}

World make_world(double d0, double sigma0, double speed, double course_world) {
  World w;
  w.yaw = 0.3;
  w.p_target = d0 * Vec2(std::cos(w.yaw + sigma0), std::sin(w.yaw + sigma0));
  w.v_target = speed * Vec2(std::cos(course_world), std::sin(course_world));
  return w;
}

// The corrected eq. 10 against finite differences of the world geometry.
TEST(ErrorRates, MatchTheWorldKinematics) {
  for (double d0 : {0.7, 4.0, 20.0})
    for (double s0 : {-2.5, -0.4, 0.0, 1.1, 3.0})
      for (double speed : {0.0, 1.5})
        for (double course : {-1.0, 2.0}) {
          const World w = make_world(d0, s0, speed, course);
          const VelocityCommand c{1.3, -0.7, 0.4};
          const ErrorRates r = error_rates(w.relative(), c);
          const double h = 1e-6;
          const World wp = advance(w, world_rate(w, c), h), wm = advance(w, world_rate(w, c), -h);
          EXPECT_NEAR(r.distance_rate_m_s, (wp.relative().distance_m - wm.relative().distance_m) / (2 * h), 1e-6);
          EXPECT_NEAR(r.bearing_rate_rad_s,
                      wrap_angle(wp.relative().bearing_rad - wm.relative().bearing_rad) / (2 * h), 1e-6);
        }
}

// Eq. 14: with eq. 11 the errors obey eps_d' = -k1 eps_d and eps_sigma' = -k2 eps_sigma exactly.
TEST(LyapunovLaw, GivesEquationFourteen) {
  const LyapunovParams p;
  for (double d0 : {0.6, 1.0, 5.0, 13.0, 17.0, 40.0})
    for (double s0 = -3.0; s0 <= 3.0; s0 += 0.5)
      for (double speed : {0.0, 1.0, 3.0})
        for (double course = -3.0; course <= 3.0; course += 1.5) {
          const RelativeState s = make_world(d0, s0, speed, course).relative();
          const FollowingErrors e = following_errors(s, kBand);
          const ErrorRates r = error_rates(s, lyapunov_law(s, kBand, p));
          EXPECT_NEAR(r.distance_rate_m_s, -p.k1_1_s * e.distance_error_m, 1e-9);
          EXPECT_NEAR(r.bearing_rate_rad_s, -p.k2_1_s * e.angle_error_rad, 1e-9);
          const double v_dot = e.distance_error_m * r.distance_rate_m_s + e.angle_error_rad * r.bearing_rate_rad_s;
          EXPECT_NEAR(v_dot, -p.k1_1_s * std::pow(e.distance_error_m, 2) - p.k2_1_s * std::pow(e.angle_error_rad, 2),
                      1e-9);
        }
}

struct GridResult {
  int runs = 0;
  int monotone_violations = 0;   // steps where V grew although the saturation condition held
  int unconverged = 0;
  long checked_steps = 0;
  long steps = 0;
};

// Integrates the closed loop from a grid of initial states (distance, bearing, target speed and
// course) and checks V1 (eq. 12) at every step.
GridResult lyapunov_grid(bool saturated) {
  const LyapunovParams p;
  const VehicleLimits lim;
  GridResult g;
  const double h = 0.01, duration = 30.0;
  for (double d0 : {0.6, 1.0, 3.0, 8.0, 14.5, 25.0, 40.0})
    for (double s0_deg = -170; s0_deg <= 170; s0_deg += 34)
      for (double speed : {0.0, 1.0, 2.5, 4.0})
        for (double course : {0.0, 1.6, 3.1, -0.8}) {
          World w = make_world(d0, deg_to_rad(s0_deg), speed, course);
          auto law = [&](const RelativeState& s) {
            return saturated ? lyapunov_command(s, kBand, p, lim) : lyapunov_law(s, kBand, p);
          };
          double V = lyapunov_v1(following_errors(w.relative(), kBand));
          const double V0 = V;
          for (int k = 0; k < static_cast<int>(duration / h); ++k) {
            const RelativeState s = w.relative();
            // V1 may only rise under saturation when the target itself out-runs the limits (header).
            const double rel_course = s.target_course_rad - s.bearing_rad;
            const bool condition = !saturated || (std::abs(s.target_speed_m_s * std::cos(rel_course)) <= lim.max_speed_m_s &&
                                                  std::abs(s.target_speed_m_s * std::sin(rel_course)) /
                                                          std::max(s.distance_m, p.min_distance_m) <=
                                                      lim.max_yaw_rate_rad_s());
            w = rk4(w, h, law);
            const double V_next = lyapunov_v1(following_errors(w.relative(), kBand));
            ++g.steps;
            if (condition) {
              ++g.checked_steps;
              if (V_next > V + 1e-9 * (1.0 + V)) ++g.monotone_violations;
            }
            V = V_next;
          }
          ++g.runs;
          if (!(V < 1e-4 * V0 + 1e-8)) ++g.unconverged;
        }
  return g;
}

TEST(LyapunovLaw, V1DecreasesAlongTheClosedLoopOverAGridOfStates) {
  const GridResult g = lyapunov_grid(false);
  std::printf("unsaturated: %d runs, %ld steps, %d increases of V1, %d unconverged\n", g.runs, g.steps,
              g.monotone_violations, g.unconverged);
  EXPECT_EQ(g.runs, 7 * 11 * 4 * 4);
  EXPECT_EQ(g.monotone_violations, 0);
  EXPECT_EQ(g.unconverged, 0);
}

TEST(LyapunovLaw, V1DecreasesUnderTheVehicleLimits) {
  const GridResult g = lyapunov_grid(true);
  std::printf("saturated (6 m/s, 90 deg/s): %d runs, %ld of %ld steps satisfy the condition, %d increases of V1, "
              "%d unconverged\n",
              g.runs, g.checked_steps, g.steps, g.monotone_violations, g.unconverged);
  EXPECT_EQ(g.monotone_violations, 0);
  EXPECT_EQ(g.unconverged, 0);
  EXPECT_GT(g.checked_steps, g.steps * 95 / 100);
}

// Sampled as in seed 000 (10 Hz control, commands held between samples), both laws bring a walking
// target to the band edge. The total variation of the velocity commands is printed for the record;
// Fig. 9(b)'s "smoother" claim is for the closed loop with manoeuvres and is measured in the simulator.
TEST(FollowingLaws, BothConvergeAtTenHertz) {
  const VehicleLimits lim;
  for (double course : {0.0, 1.2, -2.5}) {
    World wl = make_world(25.0, 0.8, 1.5, course);
    World wp = wl;
    PidFollowingController pid;
    double tv_l = 0.0, tv_p = 0.0;
    VelocityCommand prev_l, prev_p;
    for (int k = 0; k < 600; ++k) {  // 60 s
      const Timestamp t = Timestamp::from_seconds(0.1 * k);
      const VelocityCommand cl = lyapunov_command(wl.relative(), kBand, LyapunovParams{}, lim);
      const VelocityCommand cp = pid.update(t, wp.relative(), kBand, lim);
      if (k > 0) {
        tv_l += std::hypot(cl.vx_m_s - prev_l.vx_m_s, cl.vy_m_s - prev_l.vy_m_s);
        tv_p += std::hypot(cp.vx_m_s - prev_p.vx_m_s, cp.vy_m_s - prev_p.vy_m_s);
      }
      prev_l = cl;
      prev_p = cp;
      for (int i = 0; i < 20; ++i) {  // zero-order hold over 0.1 s
        wl = rk4(wl, 0.005, [&](const RelativeState&) { return cl; });
        wp = rk4(wp, 0.005, [&](const RelativeState&) { return cp; });
      }
    }
    const FollowingErrors el = following_errors(wl.relative(), kBand);
    const FollowingErrors ep = following_errors(wp.relative(), kBand);
    std::printf("course %.1f: final |eps_d| lyapunov %.3f m, pid %.3f m; |eps_sigma| %.4f, %.4f rad; velocity "
                "command total variation %.2f vs %.2f m/s\n",
                course, std::abs(el.distance_error_m), std::abs(ep.distance_error_m), std::abs(el.angle_error_rad),
                std::abs(ep.angle_error_rad), tv_l, tv_p);
    EXPECT_LT(std::abs(el.distance_error_m), 0.05);
    EXPECT_LT(std::abs(el.angle_error_rad), 0.01);
    // The PID has no target feed-forward: it trails a moving target by a steady error its integrator
    // only slowly removes; it must still hold the target close to the stand-off.
    EXPECT_LT(std::abs(ep.distance_error_m), 1.0);
    EXPECT_LT(std::abs(ep.angle_error_rad), 0.1);
  }
}

TEST(RelativeState, BearingAndCourseAreRelativeToTheHeading) {
  const RelativeState s = relative_state(Vec2(1, 1), kPi / 2, Vec2(1, 4), Vec2(-2, 0));
  EXPECT_NEAR(s.distance_m, 3.0, 1e-12);
  EXPECT_NEAR(s.bearing_rad, 0.0, 1e-12);             // straight ahead when facing east
  EXPECT_NEAR(s.target_course_rad, kPi / 2, 1e-12);   // moving south = to the vehicle's right
  EXPECT_NEAR(s.target_speed_m_s, 2.0, 1e-12);
  const FollowingErrors e = following_errors(RelativeState{20.0, 0.5, 0, 0}, kBand);
  EXPECT_NEAR(e.desired_distance_m, kBand.d_max_m, 1e-12);
  EXPECT_NEAR(e.distance_error_m, 20.0 - kBand.d_max_m, 1e-12);
  EXPECT_NEAR(following_errors(RelativeState{1.0, 0, 0, 0}, kBand).desired_distance_m, kBand.d_min_m, 1e-12);
  EXPECT_EQ(following_errors(RelativeState{5.0, 0, 0, 0}, kBand).distance_error_m, 0.0);
}

}  // namespace
}  // namespace skytrack::control

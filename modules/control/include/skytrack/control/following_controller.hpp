#pragma once
// Following-mode controllers of seed 000 section V-B-2: the Lyapunov-based nonlinear law (eq. 8-14)
// and the PID law the paper compares it with (VI-D: "nine parameters").
//
// Planar geometry in the vehicle's heading-level frame (Fig. 6): the target is at distance d and
// bearing sigma_d (eq. 8-10: x_d = d cos sigma_d, y_d = d sin sigma_d); it moves with speed v_t
// along course sigma_t, both relative to the vehicle's heading. The vehicle commands body
// velocities v_x, v_y and yaw rate omega.
//
// Eq. 10 as printed has no omega in the bearing dynamics, yet eq. 11's omega is what makes eq. 14
// hold. Differentiating sigma_d = atan2(y_d, x_d) in the rotating frame gives
//   d' = -v_x cos s - v_y sin s + v_t cos(sigma_t - s)
//   s' = (v_x sin s - v_y cos s + v_t sin(sigma_t - s)) / d - omega          (s = sigma_d)
// and with eq. 11 these become d' = -k1 eps_d, s' = -k2 eps_sigma, so V1' = -k1 eps_d^2 - k2 eps_sigma^2
// (eq. 14) exactly. error_rates() implements this corrected eq. 10; the tests integrate it.
// The garbled v_d / v_t / sigma_v in eq. 10-13 all denote the target's speed and course.
//
// Saturation (speed 6 m/s, yaw rate 90 deg/s) keeps V1 non-increasing as long as the target's own
// radial speed and bearing rate, v_t cos(sigma_t - s) and v_t sin(sigma_t - s) / d, are within the
// limits: the saturated radial command still has the sign of eps_d relative to the feed-forward.

#include "skytrack/control/commands.hpp"
#include "skytrack/control/tracking_strategy.hpp"

namespace skytrack::control {

// The target relative to the vehicle (seed 000 Fig. 6).
struct RelativeState {
  double distance_m = 0.0;         // d
  double bearing_rad = 0.0;        // sigma_d, from the vehicle heading, positive right
  double target_speed_m_s = 0.0;   // v_t
  double target_course_rad = 0.0;  // sigma_t, from the vehicle heading, positive right
};

// From world (NED, horizontal) positions, the vehicle yaw and the target velocity.
RelativeState relative_state(const Vec2& p_world_uav_m, double uav_yaw_rad, const Vec2& p_world_target_m,
                             const Vec2& v_world_target_m_s);

// Eq. 8-9: eps_d = d - E(d), eps_sigma = sigma_d, with E(d) = d_min below the band, d_max above it,
// and d itself inside it (no distance error in the band, where the strategy observes instead).
struct FollowingErrors {
  double desired_distance_m = 0.0;  // E(d)
  double distance_error_m = 0.0;    // eps_d
  double angle_error_rad = 0.0;     // eps_sigma, wrapped to (-pi, pi]
};
FollowingErrors following_errors(const RelativeState& s, const DistanceBand& band);

// Eq. 12.
double lyapunov_v1(const FollowingErrors& e);

// The corrected eq. 10: time derivatives of d and sigma_d for vehicle commands `cmd`.
struct ErrorRates {
  double distance_rate_m_s = 0.0;
  double bearing_rate_rad_s = 0.0;
};
ErrorRates error_rates(const RelativeState& s, const VelocityCommand& cmd);

struct LyapunovParams {
  double k1_1_s = 0.6;                 // distance gain k1 of eq. 11; 1/s (assumed; paper: "a wide range")
  double k2_1_s = 1.2;                 // bearing gain k2 of eq. 11; 1/s (assumed)
  double min_distance_m = 0.5;         // floor on d in the v_t sin(.) / d term (target below the vehicle); m
  bool target_feedforward = true;      // the v_t terms of eq. 11; false leaves the pure error feedback
  template <class V>
  void visit(V& v) {
    v.field("k1_1_s", k1_1_s, 0.0, 100.0);
    v.field("k2_1_s", k2_1_s, 0.0, 100.0);
    v.field("min_distance_m", min_distance_m, 1e-3, 100.0);
    v.field("target_feedforward", target_feedforward);
  }
};

// Eq. 11, unsaturated.
VelocityCommand lyapunov_law(const RelativeState& s, const DistanceBand& band, const LyapunovParams& params);
// Eq. 11 saturated to the vehicle limits.
VelocityCommand lyapunov_command(const RelativeState& s, const DistanceBand& band, const LyapunovParams& params,
                                 const VehicleLimits& limits);

// The PID alternative: one PID per axis on the position error to the stand-off point E(d) along the
// line of sight (e_x = eps_d cos sigma_d, e_y = eps_d sin sigma_d) and one on the bearing, 3 x 3 gains.
struct PidFollowingParams {
  PidGains x{0.5, 0.05, 0.1, 0.1};    // v_x from e_x: kp, ki 1/s, kd s, derivative filter s (assumed)
  PidGains y{0.5, 0.05, 0.1, 0.1};    // v_y from e_y (assumed)
  PidGains yaw{1.2, 0.05, 0.05, 0.1}; // omega from sigma_d (assumed)
  template <class V>
  void visit(V& v) {
    v.section("x", x);
    v.section("y", y);
    v.section("yaw", yaw);
  }
};

class PidFollowingController {
 public:
  explicit PidFollowingController(const PidFollowingParams& params = {})
      : x_(params.x), y_(params.y), yaw_(params.yaw) {}
  VelocityCommand update(Timestamp t, const RelativeState& s, const DistanceBand& band, const VehicleLimits& limits);
  void reset() { x_.reset(); y_.reset(); yaw_.reset(); }

 private:
  Pid x_, y_, yaw_;
};

}  // namespace skytrack::control

#pragma once
// Switchable tracking strategy of seed 000 section V-B.
//
// Eq. 7: d_max = h tan(theta_2), d_min = h tan(theta_1), theta = 20 and 70 deg measured from the
// nadir (estimation/gimbal.hpp explains the angle; the band is the same read either way).
//
// Observing mode (the vehicle only yaws, no horizontal motion) works when d_min <= d <= d_max, and
// also when the target's acceleration a (from the IMM-EKF), the vehicle's maximum acceleration a_max
// and the vehicle velocity v_p satisfy |a| > |a_max| and a . v_p < 0. The paper adds that this
// "implies that the target's relative distance tends to decrease to the condition d <= d_max": the
// acceleration condition is read here as keeping the vehicle observing when the target is beyond
// d_max but braking or turning back harder than the vehicle could chase; it does not apply below
// d_min, where the vehicle must back away. Following mode works otherwise (the paper's "d <= d_min
// and d >= d_max" must mean "or").
//
// The paper states no hysteresis. Two optional guards against chattering at the band edges (with the
// following law's set-point at d_max, eq. 9, the paper's rule switches at almost every control step there):
// a distance margin the band must be left by before observing turns into following, and a minimum dwell
// time in a mode before switching between observing and following
// (modules/pipeline/config/strategy_hysteresis.yaml: 1 m, 1 s). Off by default: issue 13 made them the
// default together with the set-point shaper, and on the development seeds 21-40 the guards lost the
// target in 7 runs of 20 against 3 with the shaper alone (docs/BENCHMARKS.md, "Smooth set-points"); the
// shaper (onboard runner) is what smooths the commands a vehicle flies. With no valid target estimate the strategy holds (the vehicle hovers while re-detection
// runs, seed 000 III-B), and re-enters whichever mode the conditions give.

#include <string>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::control {

enum class TrackingMode { kHold, kObserving, kFollowing };
const char* to_string(TrackingMode m);

struct StrategyParams {
  double theta1_deg = 20.0;            // eq. 7 lower off-nadir angle; deg (seed 000 V-B)
  double theta2_deg = 70.0;            // eq. 7 upper off-nadir angle; deg (seed 000 V-B)
  double uav_max_accel_m_s2 = 2.0;     // a_max of the acceleration condition; m/s^2 (assumed, not in the paper)
  bool acceleration_condition = true;  // the |a| > |a_max| and a . v_p < 0 rule of V-B-1
  double hysteresis_m = 0.0;           // leave the band by this much before observing -> following; m (0: paper,
                                       // the default: 1 m lost targets on development seeds 21-40, docs/BENCHMARKS.md)
  double min_dwell_s = 0.0;            // least time in observing/following before switching; s (0: paper, as
                                       // hysteresis_m; strategy_hysteresis.yaml has 1 m and 1 s)
  [[nodiscard]] double theta1_rad() const { return deg_to_rad(theta1_deg); }
  [[nodiscard]] double theta2_rad() const { return deg_to_rad(theta2_deg); }
  template <class V>
  void visit(V& v) {
    v.field("theta1_deg", theta1_deg, 0.0, 89.0);
    v.field("theta2_deg", theta2_deg, 0.0, 89.0);
    v.field("uav_max_accel_m_s2", uav_max_accel_m_s2, 0.0, 100.0);
    v.field("acceleration_condition", acceleration_condition);
    v.field("hysteresis_m", hysteresis_m, 0.0, 100.0);
    v.field("min_dwell_s", min_dwell_s, 0.0, 100.0);
  }
};

struct DistanceBand {
  double d_min_m = 0.0;
  double d_max_m = 0.0;
};
// Eq. 7.
DistanceBand distance_band(double altitude_m, const StrategyParams& params);

// Every condition the mode decision depends on.
struct StrategyConditions {
  bool target_valid = false;          // an estimate of the target exists
  bool below_d_min = false;           // d < d_min
  bool above_d_max = false;           // d > d_max
  bool beyond_hysteresis = false;     // d < d_min - hysteresis or d > d_max + hysteresis
  bool accel_exceeds_uav = false;     // |a| > |a_max| (false when the condition is disabled)
  bool accel_opposes_uav = false;     // a . v_p < 0
  bool dwell_elapsed = false;         // time in the current mode >= min_dwell_s
};

// The mode after `current` given the conditions (pure; the exhaustive table test drives it).
TrackingMode next_mode(TrackingMode current, const StrategyConditions& c);

struct StrategyInput {
  Timestamp t;
  bool target_valid = false;
  double distance_m = 0.0;            // d of eq. 2 (from the IMM-EKF estimate)
  double altitude_m = 0.0;            // h of eq. 7
  Vec2 a_world_target_m_s2{0, 0};     // target acceleration estimate (IMM-EKF), world frame
  Vec2 v_world_uav_m_s{0, 0};         // vehicle velocity, same frame
};

struct StrategyOutput {
  TrackingMode mode = TrackingMode::kHold;
  DistanceBand band;
  StrategyConditions conditions;
  bool switched = false;              // the mode changed at this step
};

class SwitchingStrategy {
 public:
  explicit SwitchingStrategy(const StrategyParams& params = {}) : params_(params) {}
  // Evaluates the conditions at input.t (which should not go backwards) and steps the state machine.
  StrategyOutput update(const StrategyInput& input);
  [[nodiscard]] StrategyConditions conditions(const StrategyInput& input) const;
  [[nodiscard]] TrackingMode mode() const { return mode_; }
  void reset() { mode_ = TrackingMode::kHold; started_ = false; }
  [[nodiscard]] const StrategyParams& params() const { return params_; }

 private:
  StrategyParams params_;
  TrackingMode mode_ = TrackingMode::kHold;
  bool started_ = false;
  Timestamp entered_;
};

}  // namespace skytrack::control

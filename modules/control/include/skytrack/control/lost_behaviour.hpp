#pragma once
// What the vehicle does while the target is lost (issue 18 item 6). Two named behaviours:
//
//   hover   seed 000 III-B: "the UAV hovers and starts to search the target when the target loss is
//           detected"; the tracker re-detects, the vehicle holds its position and height, for ever.
//   search  ours, after seed 002 (section 5: "the drone increases its altitude by 5 m to get back to the
//           target for tracking and keeps moving in the predicted path ... If the target is still not
//           visible, then the drone takes the operator's help"), as a sequence of stages timed from the loss:
//             [0, hover_s)          hover, as seed 000 (most losses are re-detected in place within 1 s);
//             [hover_s, predict_s)  follow the estimator's prediction (the following law on the IMM-EKF's
//                                   prediction, while it is recent; the gimbal keeps pointing at it);
//             [predict_s, search_s) search where the target can be: the vehicle climbs by climb_m, moves
//                                   towards the search centre (the estimate at the loss, carried on with its
//                                   velocity for at most predict_s) at approach_speed_m_s until it is within
//                                   approach_stop_m of it, and the camera looks at a point that sweeps
//                                   circles around that centre, at a radius growing with the distance the
//                                   target can have walked (target_max_speed_m_s x the time lost), at most
//                                   max_look_radius_m; the vehicle yaws to face that point (the gimbal
//                                   keeps it centred vertically and within its pan range);
//             [search_s, ...)       hold at the climbed height and ask the operator (stage await_operator,
//                                   which the runner reports); re-detection keeps running.
// A re-acquisition at any stage ends the behaviour: the following law takes over and the height set-point
// returns to the hold height.
//
// Pure: plain structs in and out; the pipeline (pipeline.hpp) feeds it and applies its output.

#include <optional>

#include "skytrack/control/commands.hpp"
#include "skytrack/core/geometry.hpp"

namespace skytrack::control {

enum class LostMode { kHover, kSearch };
enum class LostStage { kNone, kHover, kPredict, kSearch, kAwaitOperator };
const char* to_string(LostStage s);  // "none", "hover", "predict", "search", "await_operator"

struct LostBehaviourParams {
  LostMode mode = LostMode::kHover;       // hover: seed 000; search: the sequence above. Hover stays the default: search
                                          // gained one failed run on seeds 21-40 and cost two of 1-20 (docs/BENCHMARKS.md)
  double hover_s = 1.5;                   // hover this long first; s (ours)
  double predict_s = 10.0;                // follow the prediction until this long after the loss; s (ours: the IMM-EKF's
                                          // max_gap_s; 6 s lost seeds 1 and 1001 to an early sweep, see docs/BENCHMARKS.md)
  double search_s = 60.0;                 // search until this long after the loss, then await the operator; s (ours)
  double climb_m = 5.0;                   // climb by this above the hold height from predict_s on; m (seed 002)
  double target_max_speed_m_s = 1.8;      // how fast the target can walk away (the default scenario's 1.8); m/s
  double min_look_radius_m = 2.0;         // the sweep's radius at least; m (ours)
  double max_look_radius_m = 25.0;        // ... and at most; m (ours)
  double sweep_period_s = 10.0;           // one turn of the sweep; s (ours)
  double approach_speed_m_s = 1.5;        // towards the search centre; m/s (ours)
  double approach_stop_m = 6.0;           // ... until this close; m (ours)
  double yaw_gain_1_s = 1.5;              // vehicle yaw rate per rad of bearing error to the look-at point; 1/s (ours)
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"hover", LostMode::kHover}, {"search", LostMode::kSearch}});
    v.field("hover_s", hover_s, 0.0, 1e4);
    v.field("predict_s", predict_s, 0.0, 1e4);
    v.field("search_s", search_s, 0.0, 1e5);
    v.field("climb_m", climb_m, 0.0, 1e3);
    v.field("target_max_speed_m_s", target_max_speed_m_s, 0.0, 100.0);
    v.field("min_look_radius_m", min_look_radius_m, 0.0, 1e4);
    v.field("max_look_radius_m", max_look_radius_m, 0.0, 1e4);
    v.field("sweep_period_s", sweep_period_s, 0.1, 1e4);
    v.field("approach_speed_m_s", approach_speed_m_s, 0.0, 100.0);
    v.field("approach_stop_m", approach_stop_m, 0.0, 1e4);
    v.field("yaw_gain_1_s", yaw_gain_1_s, 0.0, 100.0);
  }
};

struct LostInput {
  double lost_for_s = 0.0;            // seconds since the loss
  bool estimate_valid = false;        // the IMM-EKF's prediction is recent
  std::optional<Vec2> p_world_at_loss_m;     // the estimate at the loss (none: there was none)
  Vec2 v_world_at_loss_m_s{0, 0};            // ... its velocity
  double reference_age_s = 0.0;              // how long before the loss that position was last measured (a false
                                             // lock: the whole false spell); the reach grows from it
  Vec2 p_world_uav_m{0, 0};
  double uav_yaw_rad = 0.0;
  double hold_altitude_m = 5.0;       // the pipeline's hold height
};

struct LostOutput {
  LostStage stage = LostStage::kNone;
  bool follow_prediction = false;     // run the following law on the prediction (predict stage)
  VelocityCommand command;            // otherwise: this command (heading frame)
  double altitude_setpoint_m = 5.0;
  std::optional<Vec2> look_at_world_m;  // search: where the camera should look (ground, world NED)
  Vec2 search_centre_m{0, 0};
  double search_radius_m = 0.0;
};

// The stage and set-points for one control step while lost (pure; hover and search as above).
LostOutput lost_behaviour(const LostInput& in, const LostBehaviourParams& p, const VehicleLimits& limits);

}  // namespace skytrack::control

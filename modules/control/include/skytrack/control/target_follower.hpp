#pragma once
// The vehicle side of seed 000's system in one step function: the switchable strategy (eq. 7) picks
// the mode; observing yaws towards the target with a PID and holds position (V-B-1); following runs
// the Lyapunov law (eq. 11) or the PID alternative (VI-D); hold (no target) hovers. Plain structs in
// and out; the caller owns timing and the estimator.

#include "skytrack/control/commands.hpp"
#include "skytrack/control/following_controller.hpp"
#include "skytrack/control/tracking_strategy.hpp"

namespace skytrack::control {

enum class FollowingLaw { kLyapunov, kPid };

struct FollowerParams {
  StrategyParams strategy;
  FollowingLaw law = FollowingLaw::kLyapunov;  // seed 000's proposed law; pid is its comparison
  LyapunovParams lyapunov;
  PidFollowingParams pid;
  PidGains observing_yaw{1.2, 0.05, 0.05, 0.1};  // yaw PID of the observing mode (V-B-1); assumed gains
  VehicleLimits limits;
  template <class V>
  void visit(V& v) {
    v.section("strategy", strategy);
    v.choice("law", law, {{"lyapunov", FollowingLaw::kLyapunov}, {"pid", FollowingLaw::kPid}});
    v.section("lyapunov", lyapunov);
    v.section("pid", pid);
    v.section("observing_yaw", observing_yaw);
    v.section("limits", limits);
  }
};

struct FollowerInput {
  Timestamp t;
  bool target_valid = false;          // the estimator has a current target estimate
  double altitude_m = 5.0;            // h (eq. 7)
  Vec2 p_world_uav_m{0, 0};           // vehicle position, NED horizontal
  double uav_yaw_rad = 0.0;           // vehicle heading
  Vec2 v_world_uav_m_s{0, 0};         // vehicle velocity
  Vec2 p_world_target_m{0, 0};        // IMM-EKF estimate
  Vec2 v_world_target_m_s{0, 0};
  Vec2 a_world_target_m_s2{0, 0};
};

struct FollowerOutput {
  TrackingMode mode = TrackingMode::kHold;
  VelocityCommand command;            // saturated to the limits
  DistanceBand band;                  // eq. 7
  RelativeState relative;
  FollowingErrors errors;             // eq. 8-9
  double lyapunov_v = 0.0;            // eq. 12
  bool switched = false;
};

class TargetFollower {
 public:
  explicit TargetFollower(const FollowerParams& params = {})
      : params_(params), strategy_(params.strategy), pid_(params.pid), observing_yaw_(params.observing_yaw) {}
  FollowerOutput update(const FollowerInput& in);
  void reset();
  [[nodiscard]] TrackingMode mode() const { return strategy_.mode(); }
  [[nodiscard]] const FollowerParams& params() const { return params_; }

 private:
  FollowerParams params_;
  SwitchingStrategy strategy_;
  PidFollowingController pid_;
  Pid observing_yaw_;
};

}  // namespace skytrack::control

#include "skytrack/control/target_follower.hpp"

namespace skytrack::control {

FollowerOutput TargetFollower::update(const FollowerInput& in) {
  FollowerOutput out;
  StrategyInput si;
  si.t = in.t;
  si.target_valid = in.target_valid;
  si.altitude_m = in.altitude_m;
  si.a_world_target_m_s2 = in.a_world_target_m_s2;
  si.v_world_uav_m_s = in.v_world_uav_m_s;
  out.relative = relative_state(in.p_world_uav_m, in.uav_yaw_rad, in.p_world_target_m, in.v_world_target_m_s);
  si.distance_m = out.relative.distance_m;
  const StrategyOutput so = strategy_.update(si);
  out.mode = so.mode;
  out.band = so.band;
  out.switched = so.switched;
  out.errors = following_errors(out.relative, out.band);
  out.lyapunov_v = lyapunov_v1(out.errors);
  if (so.switched) {  // each mode's integrators start clean
    pid_.reset();
    observing_yaw_.reset();
  }
  switch (so.mode) {
    case TrackingMode::kHold:
      out.command = VelocityCommand{};
      break;
    case TrackingMode::kObserving:
      out.command.yaw_rate_rad_s =
          observing_yaw_.update(in.t, out.errors.angle_error_rad, params_.limits.max_yaw_rate_rad_s());
      break;
    case TrackingMode::kFollowing:
      out.command = params_.law == FollowingLaw::kLyapunov
                        ? lyapunov_command(out.relative, out.band, params_.lyapunov, params_.limits)
                        : pid_.update(in.t, out.relative, out.band, params_.limits);
      break;
  }
  out.command = saturate(out.command, params_.limits);
  return out;
}

void TargetFollower::reset() {
  strategy_.reset();
  pid_.reset();
  observing_yaw_.reset();
}

}  // namespace skytrack::control

#include "skytrack/onboard/runner.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "skytrack/core/check.hpp"

namespace skytrack::onboard {

const char* to_string(CommandResult r) {
  switch (r) {
    case CommandResult::kAccepted: return "accepted";
    case CommandResult::kDenied: return "denied";
    case CommandResult::kTimeout: return "timeout";
    case CommandResult::kUnsupported: return "unsupported";
    case CommandResult::kFailed: return "failed";
  }
  return "?";
}

const char* to_string(FlightMode m) {
  switch (m) {
    case FlightMode::kHold: return "hold";
    case FlightMode::kGuided: return "guided";
    case FlightMode::kLand: return "land";
    case FlightMode::kReturn: return "return";
  }
  return "?";
}

std::optional<cv::Rect2d> FixedSelection::select(const CameraFrame& frame) {
  if (done_ || frame.index < from_) return std::nullopt;
  done_ = true;
  return box_;
}

namespace {

Status check_shaper(const control::ShaperParams& p) {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(p.max_accel_m_s2) || !positive(p.max_jerk_m_s3) || !positive(p.max_yaw_accel_deg_s2) ||
      !positive(p.max_yaw_jerk_deg_s3))
    return make_error(ErrorCode::kInvalidArgument,
                      "OnboardRunner: shaper limits (max_accel_m_s2, max_jerk_m_s3, max_yaw_accel_deg_s2, "
                      "max_yaw_jerk_deg_s3) must be positive and finite");
  return ok_status();
}

template <class T>
void set_noting(T& field, const T& value, const char* key, std::vector<std::string>& overrides) {
  if (field == value) return;
  std::ostringstream os;
  os << key << ": " << field << " -> " << value;
  overrides.push_back(os.str());
  field = value;
}

}  // namespace

AdaptedParams adapt_pipeline_params(const pipeline::PipelineParams& params, const CameraMount& mount,
                                    const VehicleInfo& vehicle) {
  AdaptedParams a{params, {}};
  pipeline::PipelineParams& p = a.params;
  auto& o = a.overrides;
  set_noting(p.gimbal_stabilized, mount.gimbal_stabilized, "gimbal_stabilized", o);
  set_noting(p.camera_x_m, mount.p_body_cam_m.x(), "camera_x_m", o);
  set_noting(p.camera_y_m, mount.p_body_cam_m.y(), "camera_y_m", o);
  set_noting(p.camera_z_m, mount.p_body_cam_m.z(), "camera_z_m", o);
  set_noting(p.gimbal.max_yaw_rate_deg_s, mount.yaw_rate_max_deg_s, "gimbal.max_yaw_rate_deg_s", o);
  set_noting(p.gimbal.max_pitch_rate_deg_s, mount.pitch_rate_max_deg_s, "gimbal.max_pitch_rate_deg_s", o);
  set_noting(p.gimbal.min_pitch_deg, mount.pitch_min_deg, "gimbal.min_pitch_deg", o);
  set_noting(p.gimbal.max_pitch_deg, mount.pitch_max_deg, "gimbal.max_pitch_deg", o);
  set_noting(p.follower.limits.max_speed_m_s, vehicle.max_speed_m_s, "follower.limits.max_speed_m_s", o);
  set_noting(p.follower.limits.max_yaw_rate_deg_s, vehicle.max_yaw_rate_deg_s, "follower.limits.max_yaw_rate_deg_s", o);
  set_noting(p.altitude_setpoint_m, vehicle.hold_altitude_m, "altitude_setpoint_m", o);
  return a;
}

control::ShaperParams adapt_shaper_params(const control::ShaperParams& params, const VehicleInfo& vehicle,
                                          std::vector<std::string>& overrides) {
  control::ShaperParams s = params;
  if (vehicle.max_accel_m_s2 > 0.0) set_noting(s.max_accel_m_s2, vehicle.max_accel_m_s2, "shaper.max_accel_m_s2", overrides);
  if (vehicle.max_jerk_m_s3 > 0.0) set_noting(s.max_jerk_m_s3, vehicle.max_jerk_m_s3, "shaper.max_jerk_m_s3", overrides);
  return s;
}

Result<std::unique_ptr<OnboardRunner>> OnboardRunner::create(const RunnerParams& params,
                                                             const pipeline::PipelineParams& pipeline_params,
                                                             const pipeline::NavFilterParams& nav_params,
                                                             std::unique_ptr<vision::Tracker> tracker,
                                                             Timeline& timeline, CameraSource& camera,
                                                             VehicleLink& vehicle, TargetSelector& selector) {
  if (!(params.control_hz > 0.0) || !std::isfinite(params.control_hz))
    return make_error(ErrorCode::kInvalidArgument, "OnboardRunner: control_hz must be positive and finite");
  if (auto st = check_shaper(params.shaper); !st) return st.error();
  AdaptedParams adapted{pipeline_params, {}};
  const CameraMount mount = camera.mount();
  RunnerParams runner_params = params;
  if (params.adapt_to_hardware) {
    adapted = adapt_pipeline_params(pipeline_params, mount, vehicle.info());
    runner_params.shaper = adapt_shaper_params(params.shaper, vehicle.info(), adapted.overrides);
  }
  auto pipe = pipeline::Pipeline::create(adapted.params, camera.camera(), std::move(tracker));
  if (!pipe) return pipe.error();
  std::unique_ptr<OnboardRunner> r(
      new OnboardRunner(runner_params, std::move(*pipe), nav_params, timeline, camera, vehicle, selector));
  r->overrides_ = std::move(adapted.overrides);
  r->gimbal_controllable_ = mount.gimbal_controllable;
  return r;
}

OnboardRunner::OnboardRunner(const RunnerParams& params, pipeline::Pipeline pipeline,
                             const pipeline::NavFilterParams& nav, Timeline& timeline, CameraSource& camera,
                             VehicleLink& vehicle, TargetSelector& selector)
    : params_(params),
      pipeline_(std::move(pipeline)),
      nav_(nav),
      timeline_(timeline),
      camera_(camera),
      vehicle_(vehicle),
      selector_(selector),
      shaper_(params.shaper) {
  hold_altitude_m_ = pipeline_->params().altitude_setpoint_m;
}

Timestamp OnboardRunner::control_time(int64_t k) const {
  // The same integer schedule as the simulator's ticks: round(k * 1e9 / hz) ns after the start.
  return stats_.t_start + Duration(std::llround(static_cast<double>(k) * 1e9 / params_.control_hz));
}

Result<RunnerStats> OnboardRunner::run() {
  stats_ = RunnerStats{};
  stats_.t_start = timeline_.now();
  control_index_ = 0;
  const bool bounded = params_.max_duration_s > 0.0;
  const Timestamp t_stop = stats_.t_start + from_seconds(params_.max_duration_s);
  Status failure = ok_status();
  while (true) {
    if (camera_.finished()) break;
    Timestamp deadline = control_time(control_index_);
    if (bounded && deadline > t_stop) deadline = t_stop;
    auto more = timeline_.wait_until(deadline);
    if (!more) {
      failure = more.error();
      break;
    }
    if (!*more) break;
    const Timestamp now = timeline_.now();
    if (bounded && now > t_stop) break;
    if (auto st = step(now); !st) {
      failure = st;
      break;
    }
    if (bounded && now >= t_stop) break;
  }
  stats_.t_end = timeline_.now();
  {
    const Stopwatch sw;
    for (RunnerObserver* o : observers_) o->on_finish(stats_);
    stats_.observers_wall_s += sw.elapsed_s();
  }
  if (!failure) return failure.error();
  return stats_;
}

void OnboardRunner::feed(const Telemetry& t) {
  // Attitude first: a velocity sample is turned into the world frame with the heading at its time.
  for (const auto& a : t.attitude) nav_.add_attitude(a.t, a.ypr_rad, a.omega_body_rad_s);
  for (const auto& a : t.altitude) {
    if (a.source == AltitudeSample::Source::kBarometer)
      nav_.add_barometer(a.t, a.altitude_m);
    else
      nav_.add_rangefinder(a.t, a.altitude_m);
  }
  for (const auto& v : t.velocity) nav_.add_velocity(v.t, v.v_heading_m_s);
  for (const auto& p : t.position) nav_.add_gps(p.t, p.p_world_m, p.v_world_m_s);
  for (const auto& g : t.gimbal) nav_.add_gimbal(g.t, pipeline::GimbalAngles{g.yaw_rad, g.pitch_rad});
}

Status OnboardRunner::step(Timestamp now) {
  const Telemetry telemetry = vehicle_.poll_telemetry();
  feed(telemetry);
  if (!telemetry.empty() && !observers_.empty()) {
    const Stopwatch sw;
    for (RunnerObserver* o : observers_) o->on_telemetry(now, telemetry);
    stats_.observers_wall_s += sw.elapsed_s();
  }
  while (true) {
    auto f = camera_.poll();
    if (!f) {
      ++stats_.frame_errors;
      const Stopwatch sw;
      for (RunnerObserver* o : observers_) o->on_frame_error(now, f.error());
      stats_.observers_wall_s += sw.elapsed_s();
      continue;
    }
    if (!*f) break;
    // The present after the poll: a live camera's frame may have arrived while an earlier frame of this
    // step was processed (a simulated or replayed Timeline does not move within a step).
    if (auto st = handle_frame(**f, std::max(now, timeline_.now())); !st) return st;
  }
  if (now >= control_time(control_index_)) {
    if (auto st = control_step(now); !st) return st;
    // One step however late the wake-up: the next one is the first of the schedule after now.
    do {
      ++control_index_;
    } while (control_time(control_index_) <= now);
  }
  return ok_status();
}

Status OnboardRunner::handle_frame(const CameraFrame& frame, Timestamp now) {
  ++stats_.frames;
  FrameEvent ev;
  ev.t_now = now;
  ev.frame = &frame;
  ev.mode = mode_;
  std::optional<pipeline::FrameOutput> out;
  auto nav_cap = nav_.state_at(frame.t_capture);
  auto nav_now = nav_.state_at(now);
  if (nav_cap && nav_now) {
    ev.nav_capture = &*nav_cap;
    const pipeline::FrameInput in{frame.t_capture, frame.image, *nav_cap};
    const Stopwatch sw;
    if (!stats_.selected) {
      if (auto box = selector_.select(frame)) {
        if (auto st = pipeline_->select_target(in, *box); !st) return st;
        stats_.selected = true;
        stats_.selected_at = frame.t_capture;
        ev.selected_now = true;
      }
    } else {
      auto o = pipeline_->process_frame(in, now, *nav_now);
      if (!o) return o.error();
      out = std::move(*o);
      ++stats_.frames_processed;
      GimbalSetpoint g;
      g.t = now;
      g.pitch_rate_rad_s = out->gimbal.pitch_rate_rad_s;
      g.yaw_rate_rad_s = out->gimbal.yaw_rate_rad_s;
      if (gimbal_controllable_) {
        if (auto st = vehicle_.send_gimbal(g); !st) return st;
      }
    }
    stats_.pipeline_wall_s += sw.elapsed_s();
  }
  ev.output = out ? &*out : nullptr;
  if (!observers_.empty()) {
    const Stopwatch sw;
    for (RunnerObserver* o : observers_) o->on_frame(ev);
    stats_.observers_wall_s += sw.elapsed_s();
  }
  return ok_status();
}

Status OnboardRunner::control_step(Timestamp now) {
  ++stats_.control_steps;
  ControlEvent ev;
  ev.t = now;
  ev.setpoint.t = now;
  ev.setpoint.frame = VelocityFrame::kHeading;
  ev.setpoint.altitude_m = hold_altitude_m_;
  std::optional<pipeline::ControlOutput> co;
  auto nav_now = nav_.state_at(now);
  if (nav_now) ev.nav = &*nav_now;
  if (stats_.selected && nav_now) {
    const Stopwatch sw;
    co = pipeline_->control(now, *nav_now);
    stats_.pipeline_wall_s += sw.elapsed_s();
    mode_ = co->follower.mode;
    const control::VelocityCommand& h = co->follower.command;
    if (!params_.shaper.enabled) {
      ev.setpoint.v_m_s = Vec3(h.vx_m_s, h.vy_m_s, 0.0);
      ev.setpoint.yaw_rate_rad_s = h.yaw_rate_rad_s;
    } else {
      // Shaped in the world frame, where the airframe accelerates, and sent in it: the heading frame turns
      // with the yaw (a constant world velocity reads there as a changing one), and taking the shaped
      // velocity back into it with the estimated yaw would add that estimate's noise to the set-points.
      const double yaw = nav_now->yaw_rad();
      const double c = std::cos(yaw), s = std::sin(yaw);
      control::VelocityCommand world;
      world.vx_m_s = c * h.vx_m_s - s * h.vy_m_s;
      world.vy_m_s = s * h.vx_m_s + c * h.vy_m_s;
      world.yaw_rate_rad_s = h.yaw_rate_rad_s;
      if (!shaper_running_) {
        // At the selection, or when the vehicle state returns: from what the vehicle flies now.
        control::VelocityCommand measured;
        measured.vx_m_s = nav_now->v_world_m_s.x();
        measured.vy_m_s = nav_now->v_world_m_s.y();
        measured.yaw_rate_rad_s = 0.0;  // it was sent none while holding
        shaper_.reset(measured, now);
        shaper_running_ = true;
      }
      const control::VelocityCommand shaped = shaper_.shape(world, now);
      ev.setpoint.frame = VelocityFrame::kWorldNed;
      ev.setpoint.v_m_s = Vec3(shaped.vx_m_s, shaped.vy_m_s, 0.0);
      ev.setpoint.yaw_rate_rad_s = shaped.yaw_rate_rad_s;
    }
    ev.setpoint.altitude_m = co->altitude_setpoint_m;
  } else {
    shaper_running_ = false;  // zero at the hold height, sent as it is
  }
  ev.output = co ? &*co : nullptr;
  if (auto st = vehicle_.send_velocity(ev.setpoint); !st) return st;
  if (!observers_.empty()) {
    const Stopwatch sw;
    for (RunnerObserver* o : observers_) o->on_control(ev);
    stats_.observers_wall_s += sw.elapsed_s();
  }
  return ok_status();
}

}  // namespace skytrack::onboard

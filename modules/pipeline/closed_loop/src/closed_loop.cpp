#include "skytrack/closed_loop/closed_loop.hpp"

#include <algorithm>
#include <ctime>
#include <optional>

#include "skytrack/core/check.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/sim/target.hpp"

namespace skytrack::closed_loop {

namespace {

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Height above the ground of the point a box centre sees: the middle of the target's vertical extent (the
// box of an upright person seen obliquely spans feet to head; the mean of its surface points sits higher).
double target_centre_height_m(const sim::TargetParams& target) {
  const sim::TargetModel model = sim::TargetModel::make(target.kind, target.appearance);
  sim::TargetState s;
  s.p_world_m = Vec3(0, 0, -target.altitude_m);
  const std::vector<Vec3> pts = model.surface_points(s);
  if (pts.empty()) return 0.0;
  double z_min = pts.front().z(), z_max = pts.front().z();
  for (const Vec3& p : pts) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  return std::max(0.0, -0.5 * (z_min + z_max));
}

void feed_sensors(const sim::SensorSamples& s, pipeline::NavFilter& nav) {
  // Attitude first: the velocity sensor is turned into the world frame with the heading at its time.
  for (const auto& a : s.attitude) nav.add_attitude(a.t, a.ypr_rad, a.omega_body_rad_s);
  for (const auto& a : s.altitude) {
    if (a.source == sim::AltitudeSample::Source::kBarometer)
      nav.add_barometer(a.t, a.altitude_m);
    else
      nav.add_rangefinder(a.t, a.altitude_m);
  }
  for (const auto& v : s.velocity) nav.add_velocity(v.t, v.v_heading_m_s);
  for (const auto& g : s.gps) nav.add_gps(g.t, g.p_world_m, g.v_world_m_s);
  for (const auto& g : s.gimbal) nav.add_gimbal(g.t, pipeline::GimbalAngles{g.yaw_rad, g.pitch_rad});
}

bool selectable(const sim::SimFrame& f, const PinholeCamera& camera, const ClosedLoopParams& p) {
  const sim::TargetImageTruth& t = f.target;
  if (!t.in_fov || t.visible_fraction < p.select_visible_fraction) return false;
  const cv::Rect2d& b = t.visible_box_px;
  const auto& k = camera.intrinsics();
  const double m = p.select_margin_px;
  return b.width >= p.select_min_side_px && b.height >= p.select_min_side_px && b.x >= m && b.y >= m &&
         b.x + b.width <= k.width_px - m && b.y + b.height <= k.height_px - m;
}

void fill_truth(const sim::TargetImageTruth& t, const PinholeCamera& camera, FrameRecord& r) {
  const auto& k = camera.intrinsics();
  r.visible_fraction = t.in_fov ? t.visible_fraction : 0.0;
  r.truth_box_px = t.box_px;
  if (t.center_px) {
    r.truth_center_px = *t.center_px;
    r.target_center_in_image = t.center_px->x() >= -0.5 && t.center_px->x() <= k.width_px - 0.5 &&
                               t.center_px->y() >= -0.5 && t.center_px->y() <= k.height_px - 0.5;
  }
}

}  // namespace

Status TruthTracker::init(const cv::Mat& /*frame*/, Timestamp /*t_capture*/, const cv::Rect2d& box_px) {
  if (!(box_px.width > 0.0 && box_px.height > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "TruthTracker::init: the box must have a positive size");
  initialized_ = true;
  last_box_px_ = box_px;
  return ok_status();
}

Result<vision::TrackOutput> TruthTracker::update(const cv::Mat& /*frame*/, Timestamp /*t_capture*/,
                                                 const std::optional<vision::TrackHint>& /*prior*/) {
  if (!initialized_) return make_error(ErrorCode::kFailedPrecondition, "TruthTracker::update before init");
  vision::TrackOutput out;
  const cv::Rect2d& visible = truth_.visible_box_px;
  if (truth_.in_fov && truth_.visible_fraction >= min_visible_ && visible.area() > 0.0) {
    out.box_px = visible;
    out.confidence = truth_.visible_fraction;
    out.status = vision::TrackStatus::kTracking;
    last_box_px_ = visible;
  } else {
    out.box_px = last_box_px_;
    out.confidence = 0.0;
    out.status = vision::TrackStatus::kLost;
  }
  return out;
}

pipeline::PipelineParams adapt_pipeline_params(pipeline::PipelineParams p, const sim::Scenario& sc) {
  const sim::GimbalParams& g = sc.gimbal;
  p.gimbal_stabilized = g.stabilized;
  p.camera_x_m = g.mount_x_m;
  p.camera_y_m = g.mount_y_m;
  p.camera_z_m = g.mount_z_m;
  p.gimbal.max_yaw_rate_deg_s = g.yaw_rate_max_deg_s;
  p.gimbal.max_pitch_rate_deg_s = g.pitch_rate_max_deg_s;
  p.gimbal.min_pitch_deg = g.pitch_min_deg;
  p.gimbal.max_pitch_deg = g.pitch_max_deg;
  const sim::VehicleParams& v = sc.vehicle;
  control::VehicleLimits& lim = p.follower.limits;
  switch (v.model) {
    case sim::VehicleModel::kPointMass:
      lim.max_speed_m_s = v.point_mass.speed_max_m_s;
      lim.max_yaw_rate_deg_s = v.point_mass.yaw_rate_max_deg_s;
      break;
    case sim::VehicleModel::kQuadrotor:
      lim.max_speed_m_s = v.quadrotor.speed_max_m_s;
      lim.max_yaw_rate_deg_s = v.quadrotor.yaw_rate_max_deg_s;
      break;
    case sim::VehicleModel::kArDroneHuang:
      lim.max_speed_m_s = v.ardrone_huang.speed_max_m_s;
      lim.max_yaw_rate_deg_s = v.ardrone_huang.yaw_rate_max_deg_s;
      break;
    case sim::VehicleModel::kArDronePereira:
      lim.max_speed_m_s = v.ardrone_pereira.speed_max_m_s;
      lim.max_yaw_rate_deg_s = v.ardrone_pereira.yaw_rate_max_deg_s;
      break;
  }
  p.altitude_setpoint_m = v.initial.altitude_m;
  p.target_height_m = target_centre_height_m(sc.target);
  return p;
}

YAML::Node adapt_tracker_params(const std::string& tracker, const YAML::Node& params, const sim::Scenario& sc) {
  (void)tracker;
  (void)sc;
  return params;
}

Result<RunResult> run_closed_loop(const sim::Scenario& scenario, uint64_t seed, const ClosedLoopParams& params,
                                  std::unique_ptr<vision::Tracker> tracker, const RunHooks& hooks) {
  const Stopwatch wall;
  const double cpu0 = process_cpu_s();
  auto* truth_tracker = dynamic_cast<TruthTracker*>(tracker.get());
  if (!scenario.camera.render && !truth_tracker)
    return make_error(ErrorCode::kInvalidArgument,
                      "run_closed_loop: the scenario does not render (camera.render = false); the tracker needs images "
                      "(only the truth tracker runs without them)");
  auto sim_r = sim::Simulator::create(scenario, seed);
  if (!sim_r) return sim_r.error();
  sim::Simulator& sim = **sim_r;
  const PinholeCamera& camera = sim.camera();

  RunResult result;
  result.seed = seed;
  result.pipeline_params = params.adapt_to_scenario ? adapt_pipeline_params(params.pipeline, scenario) : params.pipeline;
  auto pipe_r = pipeline::Pipeline::create(result.pipeline_params, camera, std::move(tracker));
  if (!pipe_r) return pipe_r.error();
  pipeline::Pipeline& pipe = *pipe_r;
  pipeline::NavFilter nav(params.nav);
  result.renderer = sim.renderer_description();

  bool selected = false;
  double selected_at_s = 0.0;
  control::TrackingMode mode = control::TrackingMode::kHold;
  const double altitude_hold_m = result.pipeline_params.altitude_setpoint_m;
  {
    sim::VehicleCommand hover;
    hover.altitude_m = altitude_hold_m;
    sim.set_vehicle_command(hover);
  }

  while (!sim.finished()) {
    Stopwatch sw_sim;
    auto out_r = sim.advance();
    result.sim_wall_s += sw_sim.elapsed_s();
    if (!out_r) return out_r.error();
    sim::SimOutput& out = *out_r;
    feed_sensors(out.sensors, nav);

    for (const sim::CaptureRecord& c : out.captures) {
      SKYTRACK_CHECK(c.index == static_cast<int64_t>(result.frames.size()), "captures must arrive in order");
      FrameRecord r;
      r.index = c.index;
      r.t_capture_s = c.t_capture.seconds();
      r.dropped = c.dropped;
      r.after_selection = selected;
      fill_truth(c.target, camera, r);
      result.frames.push_back(r);
    }

    for (const sim::SimFrame& f : out.frames) {
      SKYTRACK_CHECK(f.index >= 0 && f.index < static_cast<int64_t>(result.frames.size()), "frame before its capture");
      FrameRecord& r = result.frames[static_cast<std::size_t>(f.index)];
      r.t_delivered_s = out.t.seconds();
      // Rendered visibility is better than the geometric one the capture record carries.
      fill_truth(f.target, camera, r);
      std::optional<pipeline::FrameOutput> fo;
      auto nav_cap = nav.state_at(f.t_capture);
      auto nav_now = nav.state_at(out.t);
      if (nav_cap && nav_now) {
        const pipeline::FrameInput in{f.t_capture, f.image_bgr, *nav_cap};
        if (truth_tracker) truth_tracker->set_truth(f.target);
        const Stopwatch sw_pipe;
        if (!selected) {
          if (selectable(f, camera, params)) {
            if (auto st = pipe.select_target(in, f.target.visible_box_px); !st) return st.error();
            selected = true;
            selected_at_s = f.t_capture.seconds();
            for (FrameRecord& later : result.frames)
              if (later.t_capture_s >= selected_at_s) later.after_selection = true;
          }
        } else {
          auto o = pipe.process_frame(in, out.t, *nav_now);
          if (!o) return o.error();
          fo = *o;
          sim::GimbalCommand gc;
          gc.pitch_rate_rad_s = o->gimbal.pitch_rate_rad_s;
          gc.yaw_rate_rad_s = o->gimbal.yaw_rate_rad_s;
          sim.set_gimbal_command(gc);
          r.processed = true;
          r.phase = o->phase;
          r.status = o->track.status;
          r.confidence = o->track.confidence;
          r.box_px = o->track.box_px;
          r.measured = o->measured;
          r.correct = output_on_target(r, params.evaluation);
        }
        result.pipeline_wall_s += sw_pipe.elapsed_s();
      }
      if (hooks.on_frame) {
        const Stopwatch sw_hook;
        hooks.on_frame(f, fo ? &*fo : nullptr, mode, r);
        result.hooks_wall_s += sw_hook.elapsed_s();
      }
    }

    if (out.control_tick) {
      ControlRecord c;
      c.t_s = out.t.seconds();
      const sim::GroundTruth& g = out.truth;
      const Vec3 p_uav = g.vehicle.T_world_body.translation();
      c.p_world_uav_m = p_uav.head<2>();
      c.uav_yaw_rad = g.vehicle.ypr_rad().x();
      c.uav_altitude_m = g.vehicle.altitude_m();
      c.v_world_uav_m_s = g.vehicle.v_world_m_s.head<2>();
      c.p_world_target_m = g.target.p_world_m.head<2>();
      c.v_world_target_m_s = g.target.v_world_m_s.head<2>();
      c.gimbal_pitch_rad = g.gimbal.pitch_rad;
      c.gimbal_yaw_rad = g.gimbal.yaw_rad;
      c.true_distance_m = (c.p_world_target_m - c.p_world_uav_m).norm();
      c.true_band = control::distance_band(c.uav_altitude_m, result.pipeline_params.follower.strategy);
      sim::VehicleCommand vc;
      vc.altitude_m = altitude_hold_m;
      auto nav_now = nav.state_at(out.t);
      if (selected && nav_now) {
        const Stopwatch sw_pipe;
        const pipeline::ControlOutput co = pipe.control(out.t, *nav_now);
        result.pipeline_wall_s += sw_pipe.elapsed_s();
        c.active = true;
        c.p_world_uav_nav_m = nav_now->p_world_m;
        c.phase = co.phase;
        c.mode = co.follower.mode;
        c.estimate_valid = co.estimate_valid;
        c.p_world_target_est_m = co.estimate.p_world_m();
        c.v_world_target_est_m_s = co.estimate.v_world_m_s();
        c.estimated_distance_m = co.follower.relative.distance_m;
        c.command = co.follower.command;
        mode = co.follower.mode;
        vc.velocity_m_s = Vec3(co.follower.command.vx_m_s, co.follower.command.vy_m_s, 0.0);
        vc.frame = sim::VelocityFrame::kHeading;
        vc.yaw_rate_rad_s = co.follower.command.yaw_rate_rad_s;
        vc.altitude_m = co.altitude_setpoint_m;
      }
      sim.set_vehicle_command(vc);
      result.control.push_back(c);
      if (hooks.on_progress) hooks.on_progress(c.t_s, scenario.duration_s);
    }
  }
  if (!selected)
    return make_error(ErrorCode::kFailedPrecondition,
                      "run_closed_loop: the target was never visible enough to be selected (scenario '" + scenario.name +
                          "', seed " + std::to_string(seed) + ")");

  result.metrics = compute_metrics(result.frames, result.control, params.evaluation);
  result.metrics.duration_s = scenario.duration_s;
  result.wall_s = wall.elapsed_s();
  result.cpu_s = process_cpu_s() - cpu0;
  result.metrics.realtime_factor = result.wall_s > 0 ? scenario.duration_s / result.wall_s : 0.0;
  result.metrics.realtime_factor_cpu = result.cpu_s > 0 ? scenario.duration_s / result.cpu_s : 0.0;
  result.sim_stats = sim.stats();
  return result;
}

}  // namespace skytrack::closed_loop

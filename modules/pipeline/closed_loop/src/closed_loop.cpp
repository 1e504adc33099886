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

}  // namespace

// The middle of the target's vertical extent (the box of an upright person seen obliquely spans feet to
// head; the mean of its surface points sits higher).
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

namespace {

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
  const sim::TargetImageTruth& truth = truth_.current_frame_truth();
  const cv::Rect2d& visible = truth.visible_box_px;
  if (truth.in_fov && truth.visible_fraction >= min_visible_ && visible.area() > 0.0) {
    out.box_px = visible;
    out.confidence = truth.visible_fraction;
    out.status = vision::TrackStatus::kTracking;
    last_box_px_ = visible;
  } else {
    out.box_px = last_box_px_;
    out.confidence = 0.0;
    out.status = vision::TrackStatus::kLost;
  }
  return out;
}

TrackerChoice TrackerChoice::of(std::unique_ptr<vision::Tracker> tracker) {
  // std::function needs a copyable callable: the tracker is handed over once.
  auto holder = std::make_shared<std::unique_ptr<vision::Tracker>>(std::move(tracker));
  TrackerChoice c;
  c.make = [holder](const FrameTruthSource&) -> Result<std::unique_ptr<vision::Tracker>> {
    if (!*holder) return make_error(ErrorCode::kInvalidArgument, "run_closed_loop: no tracker");
    return std::move(*holder);
  };
  return c;
}

TrackerChoice TrackerChoice::truth(double min_visible_fraction) {
  TrackerChoice c;
  c.make = [min_visible_fraction](const FrameTruthSource& truth) -> Result<std::unique_ptr<vision::Tracker>> {
    return std::unique_ptr<vision::Tracker>(std::make_unique<TruthTracker>(truth, min_visible_fraction));
  };
  c.needs_images = false;
  return c;
}

onboard::AdaptedParams adapt_pipeline_params(const pipeline::PipelineParams& params, const sim::Scenario& sc) {
  onboard::AdaptedParams a = onboard::adapt_pipeline_params(params, camera_mount(sc), vehicle_info(sc));
  const double h = target_centre_height_m(sc.target);
  if (a.params.target_height_m != h) {
    a.overrides.push_back("target_height_m: " + std::to_string(a.params.target_height_m) + " -> " + std::to_string(h));
    a.params.target_height_m = h;
  }
  return a;
}

void SimRecorder::take_captures() {
  for (const sim::CaptureRecord& c : session_.take_captures()) {
    SKYTRACK_CHECK(c.index == static_cast<int64_t>(frames_.size()), "captures must arrive in order");
    FrameRecord r;
    r.index = c.index;
    r.t_capture_s = c.t_capture.seconds();
    r.dropped = c.dropped;
    r.after_selection = selected_;
    fill_truth(c.target, session_.camera(), r);
    frames_.push_back(r);
  }
}

void SimRecorder::on_frame(const onboard::FrameEvent& e) {
  take_captures();
  const sim::SimFrame& f = session_.current_frame();
  SKYTRACK_CHECK(f.index == e.frame->index, "SimRecorder: the frame is not the session's current one");
  SKYTRACK_CHECK(f.index >= 0 && f.index < static_cast<int64_t>(frames_.size()), "frame before its capture");
  FrameRecord& r = frames_[static_cast<std::size_t>(f.index)];
  r.t_delivered_s = e.t_now.seconds();
  // Rendered visibility is better than the geometric one the capture record carries.
  fill_truth(f.target, session_.camera(), r);
  if (e.selected_now) {
    selected_ = true;
    const double selected_at_s = f.t_capture.seconds();
    for (FrameRecord& later : frames_)
      if (later.t_capture_s >= selected_at_s) later.after_selection = true;
  }
  if (const pipeline::FrameOutput* o = e.output) {
    r.processed = true;
    r.phase = o->phase;
    r.status = o->track.status;
    r.confidence = o->track.confidence;
    r.box_px = o->track.box_px;
    r.measured = o->measured;
    r.correct = output_on_target(r, evaluation_);
    r.false_lock = o->false_lock.fired ? o->false_lock.reason : pipeline::FalseLockReason::kNone;
    r.false_lock_refused = o->excluded;
    if (o->false_lock.fired) {
      // Was the monitor right? The box before the verdict, scored as if tracking.
      FrameRecord as_tracked = r;
      as_tracked.phase = pipeline::TrackPhase::kTracking;
      r.false_lock_on_target = output_on_target(as_tracked, evaluation_);
    }
  }
}

void SimRecorder::on_control(const onboard::ControlEvent& e) {
  take_captures();
  ControlRecord c;
  c.t_s = e.t.seconds();
  const sim::GroundTruth& g = session_.truth();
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
  c.true_band = control::distance_band(c.uav_altitude_m, strategy_);
  if (e.setpoint.frame == onboard::VelocityFrame::kWorldNed) {
    c.v_world_sent_m_s = e.setpoint.v_m_s.head<2>();
  } else {
    const double cy = std::cos(c.uav_yaw_rad), sy = std::sin(c.uav_yaw_rad);
    const Vec3& v = e.setpoint.v_m_s;
    c.v_world_sent_m_s = Vec2(cy * v.x() - sy * v.y(), sy * v.x() + cy * v.y());
  }
  c.sent_yaw_rate_rad_s = e.setpoint.yaw_rate_rad_s;
  if (const pipeline::ControlOutput* co = e.output) {
    c.active = true;
    c.p_world_uav_nav_m = e.nav->p_world_m;
    c.phase = co->phase;
    c.mode = co->follower.mode;
    c.estimate_valid = co->estimate_valid;
    c.p_world_target_est_m = co->estimate.p_world_m();
    c.v_world_target_est_m_s = co->estimate.v_world_m_s();
    c.estimated_distance_m = co->follower.relative.distance_m;
    c.command = co->follower.command;
    c.lost_stage = co->lost_stage;
    c.altitude_setpoint_m = co->altitude_setpoint_m;
  }
  control_.push_back(c);
}

void SimRecorder::on_finish(const onboard::RunnerStats& /*stats*/) { take_captures(); }

namespace {

// The caller's hooks as an observer: the frame with its record, and the progress.
class HookObserver final : public onboard::RunnerObserver {
 public:
  HookObserver(const RunHooks& hooks, const LockstepSimulation& session, const SimRecorder& recorder, double duration_s)
      : hooks_(hooks), session_(session), recorder_(recorder), duration_s_(duration_s) {}
  void on_frame(const onboard::FrameEvent& e) override {
    if (!hooks_.on_frame) return;
    const Stopwatch sw;
    hooks_.on_frame(session_.current_frame(), e.output, e.mode,
                    recorder_.frames()[static_cast<std::size_t>(e.frame->index)]);
    wall_s += sw.elapsed_s();
  }
  void on_control(const onboard::ControlEvent& e) override {
    if (hooks_.on_progress) hooks_.on_progress(e.t.seconds(), duration_s_);
  }
  double wall_s = 0.0;

 private:
  const RunHooks& hooks_;
  const LockstepSimulation& session_;
  const SimRecorder& recorder_;
  double duration_s_;
};

}  // namespace

Result<RunResult> run_closed_loop(const sim::Scenario& scenario, uint64_t seed, const ClosedLoopParams& params,
                                  const TrackerChoice& tracker_choice, const RunHooks& hooks) {
  const Stopwatch wall;
  const double cpu0 = process_cpu_s();
  if (!scenario.camera.render && tracker_choice.needs_images)
    return make_error(ErrorCode::kInvalidArgument,
                      "run_closed_loop: the scenario does not render (camera.render = false); the tracker needs images "
                      "(only the truth tracker runs without them)");
  if (!tracker_choice.make) return make_error(ErrorCode::kInvalidArgument, "run_closed_loop: no tracker");
  auto session_r = LockstepSimulation::create(scenario, seed);
  if (!session_r) return session_r.error();
  LockstepSimulation& session = **session_r;
  auto tracker = tracker_choice.make(session);
  if (!tracker) return tracker.error();

  RunResult result;
  result.seed = seed;
  pipeline::PipelineParams pipeline_params = params.pipeline;
  if (params.adapt_to_scenario) {
    onboard::AdaptedParams a = adapt_pipeline_params(params.pipeline, scenario);
    pipeline_params = a.params;
    result.overrides = std::move(a.overrides);
  }
  onboard::RunnerParams runner_params;
  runner_params.control_hz = scenario.rates.control_hz;
  runner_params.adapt_to_hardware = false;  // done above (pipeline) and here (shaper), with the target's height
  runner_params.shaper = params.shaper;
  if (params.adapt_to_scenario)
    runner_params.shaper = onboard::adapt_shaper_params(params.shaper, vehicle_info(scenario), result.overrides);
  const SelectionParams selection{params.select_visible_fraction, params.select_margin_px, params.select_min_side_px};
  TruthSelector selector(session, selection);
  auto runner = onboard::OnboardRunner::create(runner_params, pipeline_params, params.nav, std::move(*tracker), session,
                                               session, session, selector);
  if (!runner) return runner.error();
  result.pipeline_params = (*runner)->pipeline_params();
  result.renderer = session.simulator().renderer_description();

  SimRecorder recorder(session, params.evaluation);
  recorder.set_band_params(result.pipeline_params.follower.strategy);
  HookObserver hook_observer(hooks, session, recorder, scenario.duration_s);
  (*runner)->add_observer(&recorder);
  (*runner)->add_observer(&hook_observer);
  for (onboard::RunnerObserver* o : hooks.observers) (*runner)->add_observer(o);

  auto stats = (*runner)->run();
  if (!stats) return stats.error();
  if (!stats->selected)
    return make_error(ErrorCode::kFailedPrecondition,
                      "run_closed_loop: the target was never visible enough to be selected (scenario '" + scenario.name +
                          "', seed " + std::to_string(seed) + ")");

  result.frames = recorder.take_frames();
  result.control = recorder.take_control();
  result.metrics = compute_metrics(result.frames, result.control, params.evaluation);
  result.metrics.duration_s = scenario.duration_s;
  result.wall_s = wall.elapsed_s();
  result.cpu_s = process_cpu_s() - cpu0;
  result.metrics.realtime_factor = result.wall_s > 0 ? scenario.duration_s / result.wall_s : 0.0;
  result.metrics.realtime_factor_cpu = result.cpu_s > 0 ? scenario.duration_s / result.cpu_s : 0.0;
  result.sim_stats = session.simulator().stats();
  result.sim_wall_s = session.sim_wall_s();
  result.pipeline_wall_s = stats->pipeline_wall_s;
  result.hooks_wall_s = hook_observer.wall_s;
  return result;
}

}  // namespace skytrack::closed_loop

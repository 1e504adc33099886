#pragma once
// A scenario with the camera in the loop: the lockstep simulator's adapters (lockstep.hpp) + the one onboard
// runner (onboard/runner.hpp) + observers that record and score the run (SimRecorder, metrics.hpp).
//
// The simulator steps in lockstep on simulated time (sim/simulator.hpp); the runner feeds its sensor
// samples to the NavFilter and its frames, in capture order, to the Pipeline (with the vehicle state at each
// frame's capture time and at its delivery), sends the gimbal rates back at once, and at every control tick
// (the scenario's control_hz) sends the velocity and yaw-rate set-points with the altitude to hold. The
// operator's selection is simulated (TruthSelector): the first frame whose target is almost fully visible
// and well inside the image gives the tracker its initial box (the target's visible box).
//
// The hardware (gimbal mounting, limits and camera offset, the vehicle's speed and yaw-rate limits, the
// height it starts at) comes to the pipeline through the runner's CameraMount and VehicleInfo; the height
// of the target's centre from the scenario's target. RunResult::overrides lists what that changed.
//
// Everything is deterministic for a scenario, seed and tracker: the same inputs give the same records.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "skytrack/closed_loop/lockstep.hpp"
#include "skytrack/closed_loop/metrics.hpp"
#include "skytrack/control/setpoint_shaper.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/pipeline/nav_filter.hpp"
#include "skytrack/onboard/runner.hpp"
#include "skytrack/pipeline/pipeline.hpp"
#include "skytrack/sim/scenario.hpp"
#include "skytrack/sim/simulator.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::closed_loop {

struct ClosedLoopParams {
  pipeline::PipelineParams pipeline;  // the onboard pipeline (hardware fields are overwritten from the scenario)
  pipeline::NavFilterParams nav;      // vehicle state from the sensors
  EvaluationParams evaluation;        // how the run is scored
  double select_visible_fraction = 0.9;  // the operator selects the target once this much of it is visible
  double select_margin_px = 8.0;         // ... and its box is this far inside the image; px
  double select_min_side_px = 8.0;       // ... and at least this big; px
  bool adapt_to_scenario = true;      // copy gimbal, camera offset, vehicle limits and heights from the scenario
  control::ShaperParams shaper;       // the onboard runner's set-point shaper (onboard::RunnerParams::shaper);
                                      // with adapt_to_scenario, the point-mass vehicle's accel_max_m_s2
  template <class V>
  void visit(V& v) {
    v.section("pipeline", pipeline);
    v.section("nav", nav);
    v.section("evaluation", evaluation);
    v.section("shaper", shaper);
    v.field("select_visible_fraction", select_visible_fraction, 0.0, 1.0);
    v.field("select_margin_px", select_margin_px, 0.0, 1000.0);
    v.field("select_min_side_px", select_min_side_px, 1.0, 1000.0);
    v.field("adapt_to_scenario", adapt_to_scenario);
  }
};

// A tracker that reports the simulator's ground truth: the target's visible box while at least
// min_visible_fraction of it is visible, lost otherwise. It isolates the estimator, strategy and
// controllers from the tracker's errors, as seed 000 VI-D compares its control laws in a simulation without
// vision, and needs no images (it runs with camera.render = false). The truth of each frame comes from the
// FrameTruthSource it is given (the LockstepSimulation of the run).
class TruthTracker final : public vision::Tracker {
 public:
  explicit TruthTracker(const FrameTruthSource& truth, double min_visible_fraction = 0.3)
      : truth_(truth), min_visible_(min_visible_fraction) {}
  [[nodiscard]] std::string name() const override { return "truth"; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                                     const std::optional<vision::TrackHint>& prior = std::nullopt) override;

 private:
  const FrameTruthSource& truth_;
  double min_visible_;
  bool initialized_ = false;
  cv::Rect2d last_box_px_;
};

// How run_closed_loop gets its tracker: made once the run's simulation exists (the truth tracker reads
// it), and whether it needs rendered images.
struct TrackerChoice {
  std::function<Result<std::unique_ptr<vision::Tracker>>(const FrameTruthSource&)> make;
  bool needs_images = true;
  static TrackerChoice of(std::unique_ptr<vision::Tracker> tracker);  // a tracker made beforehand
  static TrackerChoice truth(double min_visible_fraction = 0.3);      // TruthTracker
};

// The pipeline parameters for a scenario's hardware (what adapt_to_scenario applies: the runner's
// adaptation to camera_mount() and vehicle_info(), and the target's centre height).
onboard::AdaptedParams adapt_pipeline_params(const pipeline::PipelineParams& params, const sim::Scenario& scenario);

// The height above the ground of the point a box centre sees on the scenario's target; m.
double target_centre_height_m(const sim::TargetParams& target);


struct RunResult {
  uint64_t seed = 0;
  RunMetrics metrics;
  std::vector<FrameRecord> frames;      // every capture
  std::vector<ControlRecord> control;   // every control tick
  double wall_s = 0.0;                  // wall-clock time of the run
  double cpu_s = 0.0;                   // process CPU time of the run (all threads, incl. the renderer's)
  double sim_wall_s = 0.0;              // wall-clock time inside Simulator::advance (physics, rendering, sensors)
  double pipeline_wall_s = 0.0;         // wall-clock time inside the pipeline (tracker included)
  double hooks_wall_s = 0.0;            // wall-clock time in the caller's hooks (video writing)
  sim::SimStats sim_stats;
  std::string renderer;                 // GL renderer description
  pipeline::PipelineParams pipeline_params;  // what the pipeline ran with
  std::vector<std::string> overrides;   // parameters the scenario's hardware changed ("key: old -> new")
};

struct RunHooks {
  // After every delivered frame: the frame (image, truth), the pipeline's output (nullptr before the target
  // was selected or while the vehicle state is not yet known), the current mode and the frame's record.
  std::function<void(const sim::SimFrame&, const pipeline::FrameOutput*, control::TrackingMode, const FrameRecord&)>
      on_frame;
  // After every control tick: simulated time and the scenario's duration.
  std::function<void(double t_s, double duration_s)> on_progress;
  // More observers of the runner, called after the run's own recorder (they must outlive the run).
  std::vector<onboard::RunnerObserver*> observers;
};

// Records every capture and control step of a lockstep run against the simulator's truth (what
// compute_metrics scores). An observer of the runner; reads the session's truth, changes nothing.
class SimRecorder final : public onboard::RunnerObserver {
 public:
  SimRecorder(LockstepSimulation& session, const EvaluationParams& evaluation)
      : session_(session), evaluation_(evaluation) {}
  void on_frame(const onboard::FrameEvent& event) override;
  void on_control(const onboard::ControlEvent& event) override;
  void on_finish(const onboard::RunnerStats& stats) override;
  [[nodiscard]] const std::vector<FrameRecord>& frames() const { return frames_; }
  [[nodiscard]] const std::vector<ControlRecord>& control() const { return control_; }
  std::vector<FrameRecord> take_frames() { return std::move(frames_); }
  std::vector<ControlRecord> take_control() { return std::move(control_); }
  void set_band_params(const control::StrategyParams& strategy) { strategy_ = strategy; }

 private:
  void take_captures();
  LockstepSimulation& session_;
  EvaluationParams evaluation_;
  control::StrategyParams strategy_;
  std::vector<FrameRecord> frames_;
  std::vector<ControlRecord> control_;
  bool selected_ = false;
};

// Runs the scenario with `seed` (overriding scenario.seed) and the given tracker. Errors: the simulator
// cannot start (renderer, scenario), a scenario without rendering for a tracker that needs images, the
// target is never selectable, tracker or pipeline errors.
Result<RunResult> run_closed_loop(const sim::Scenario& scenario, uint64_t seed, const ClosedLoopParams& params,
                                  const TrackerChoice& tracker, const RunHooks& hooks = {});
inline Result<RunResult> run_closed_loop(const sim::Scenario& scenario, uint64_t seed, const ClosedLoopParams& params,
                                         std::unique_ptr<vision::Tracker> tracker, const RunHooks& hooks = {}) {
  return run_closed_loop(scenario, seed, params, TrackerChoice::of(std::move(tracker)), hooks);
}

}  // namespace skytrack::closed_loop

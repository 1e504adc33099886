#pragma once
// The simulator adapter of the onboard pipeline: runs a scenario with the camera in the loop.
//
// The simulator steps in lockstep on simulated time (sim/simulator.hpp). At every delivery the adapter
// feeds the sensor samples to the NavFilter and the frames, in capture order, to the Pipeline (with the
// vehicle state at each frame's capture time and at its delivery), and sends the gimbal rates back at once;
// at every control tick it runs the pipeline's control step and sends the velocity and yaw-rate set-points
// with the altitude to hold. The operator's selection is simulated: the first frame whose target is almost
// fully visible and well inside the image gives the tracker its initial box (the target's visible box).
//
// The adapter also describes the hardware to the pipeline: gimbal mounting, limits and camera offset, the
// vehicle's speed and yaw-rate limits, the height it starts at and the height of the target's centre.
//
// Everything is deterministic for a scenario, seed and tracker: the same inputs give the same records.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "skytrack/closed_loop/metrics.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/pipeline/nav_filter.hpp"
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
  template <class V>
  void visit(V& v) {
    v.section("pipeline", pipeline);
    v.section("nav", nav);
    v.section("evaluation", evaluation);
    v.field("select_visible_fraction", select_visible_fraction, 0.0, 1.0);
    v.field("select_margin_px", select_margin_px, 0.0, 1000.0);
    v.field("select_min_side_px", select_min_side_px, 1.0, 1000.0);
    v.field("adapt_to_scenario", adapt_to_scenario);
  }
};

// A tracker that reports the simulator's ground truth: the target's visible box while at least
// min_visible_fraction of it is visible, lost otherwise. It isolates the estimator, strategy and
// controllers from the tracker's errors, as seed 000 VI-D compares its control laws in a simulation without
// vision, and needs no images (it runs with camera.render = false). run_closed_loop feeds it the truth of
// each frame before the pipeline asks it.
class TruthTracker final : public vision::Tracker {
 public:
  explicit TruthTracker(double min_visible_fraction = 0.3) : min_visible_(min_visible_fraction) {}
  [[nodiscard]] std::string name() const override { return "truth"; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                                      const std::optional<vision::TrackHint>& prior = std::nullopt) override;
  void set_truth(const sim::TargetImageTruth& truth) { truth_ = truth; }

 private:
  double min_visible_;
  bool initialized_ = false;
  sim::TargetImageTruth truth_;
  cv::Rect2d last_box_px_;
};

// The pipeline parameters for a scenario's hardware (what adapt_to_scenario applies).
pipeline::PipelineParams adapt_pipeline_params(pipeline::PipelineParams params, const sim::Scenario& scenario);

// Tracker parameters for a scenario's video rate, over the caller's (keys the caller set are kept):
// kcf-onboard at 25 Hz or more runs its scale filter and, while lost, its moving-object detector at
// about 15 Hz (scale_interval_frames and redetect_motion_interval_frames = floor(video_hz / 15)), the
// larger part of its cost. On the 10 fps benchmark sequences every frame counts, so the tracker's own
// defaults stay 1. Other trackers' parameters are returned as they are.
YAML::Node adapt_tracker_params(const std::string& tracker, const YAML::Node& params, const sim::Scenario& scenario);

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
};

struct RunHooks {
  // After every delivered frame: the frame (image, truth), the pipeline's output (nullptr before the target
  // was selected or while the vehicle state is not yet known), the current mode and the frame's record.
  std::function<void(const sim::SimFrame&, const pipeline::FrameOutput*, control::TrackingMode, const FrameRecord&)>
      on_frame;
  // After every control tick: simulated time and the scenario's duration.
  std::function<void(double t_s, double duration_s)> on_progress;
};

// Runs the scenario with `seed` (overriding scenario.seed) and the given tracker. Errors: the simulator
// cannot start (renderer, scenario), a scenario without rendering for a tracker other than TruthTracker,
// the target is never selectable, tracker or pipeline errors.
Result<RunResult> run_closed_loop(const sim::Scenario& scenario, uint64_t seed, const ClosedLoopParams& params,
                                  std::unique_ptr<vision::Tracker> tracker, const RunHooks& hooks = {});

}  // namespace skytrack::closed_loop

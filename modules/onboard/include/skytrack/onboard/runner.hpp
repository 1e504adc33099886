#pragma once
// The one onboard runner (docs/ARCHITECTURE.md, "The onboard seam"): the loop that drives the pure pipeline
// (pipeline/pipeline.hpp) from a CameraSource and a VehicleLink on a Timeline, for every vehicle alike.
//
//   loop:  wait on the Timeline until the next control step (or until a source has something new)
//          telemetry from the VehicleLink -> NavFilter (each sample at its own timestamp)
//          each frame the CameraSource delivered, in capture order:
//            vehicle state at the frame's capture time (NavFilter::state_at(t_capture)) and now
//            before the selection: the TargetSelector (the operator) may give the target's box
//            after it: Pipeline::process_frame -> gimbal set-point to the VehicleLink at once
//          at the control rate: Pipeline::control -> velocity and yaw-rate set-point
//            -> control::SetpointShaper (acceleration and jerk limits) -> the VehicleLink, in world NED (the
//            follower's heading-frame command turned with the estimated yaw); with shaper.enabled false the
//            follower's command goes as it is, in the heading frame
//          (before the selection, or while the vehicle state is unknown: zero velocity at the hold height,
//          unshaped; the shaper then starts again from the vehicle's measured velocity; in the strategy's
//          hold, the target lost, it keeps running, so the vehicle brakes within its limits)
//
// Time is handled here and only here: the control schedule is t_start + k / control_hz (integer ns), a
// frame's vehicle state is the one at its capture time, its latency is now - t_capture. Metrics, logs,
// video and plots are RunnerObservers: they see every frame and control step and change nothing.
//
// The runner is deterministic when its sources are: the lockstep simulator gives the same set-points on
// every run.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "skytrack/control/setpoint_shaper.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/onboard/camera_source.hpp"
#include "skytrack/onboard/timeline.hpp"
#include "skytrack/onboard/vehicle_link.hpp"
#include "skytrack/pipeline/nav_filter.hpp"
#include "skytrack/pipeline/pipeline.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::onboard {

struct RunnerParams {
  double control_hz = 30.0;        // velocity set-point rate; Hz (PX4 leaves offboard below 2 Hz)
  double max_duration_s = 0.0;     // stop after this long on the Timeline (0: when a source ends); s
  bool adapt_to_hardware = true;   // take gimbal, camera offset, vehicle limits and hold height from the
                                   // CameraMount and VehicleInfo (each value changed is listed in overrides())
  control::ShaperParams shaper;    // between the pipeline's follower and the vehicle (issue 13); its
                                   // acceleration and jerk limits come from VehicleInfo where it knows them
  template <class V>
  void visit(V& v) {
    v.field("control_hz", control_hz, 0.1, 1000.0);
    v.field("max_duration_s", max_duration_s, 0.0, 1e7);
    v.field("adapt_to_hardware", adapt_to_hardware);
    v.section("shaper", shaper);
  }
};

// The operator's choice of target: the box to track in a frame, or none yet.
class TargetSelector {
 public:
  virtual ~TargetSelector() = default;
  virtual std::optional<cv::Rect2d> select(const CameraFrame& frame) = 0;
};

// A box given beforehand (--roi): selected in the first frame whose index is at least `from_index`.
class FixedSelection final : public TargetSelector {
 public:
  explicit FixedSelection(const cv::Rect2d& box_px, int64_t from_index = 0) : box_(box_px), from_(from_index) {}
  std::optional<cv::Rect2d> select(const CameraFrame& frame) override;

 private:
  cv::Rect2d box_;
  int64_t from_;
  bool done_ = false;
};

struct FrameEvent {
  Timestamp t_now;                                  // when the runner handled the frame
  const CameraFrame* frame = nullptr;
  const pipeline::NavState* nav_capture = nullptr;  // vehicle at t_capture (nullptr: not known yet)
  bool selected_now = false;                        // this frame carried the operator's selection
  const pipeline::FrameOutput* output = nullptr;    // the pipeline's output (nullptr before the selection or
                                                    // without the vehicle state)
  control::TrackingMode mode = control::TrackingMode::kHold;  // of the last control step
};

struct ControlEvent {
  Timestamp t;
  const pipeline::NavState* nav = nullptr;          // vehicle now (nullptr: not known yet)
  const pipeline::ControlOutput* output = nullptr;  // nullptr before the selection or without the vehicle state
  VelocitySetpoint setpoint;                        // what was sent
};

struct RunnerStats {
  Timestamp t_start, t_end;
  int64_t frames = 0;              // frames delivered by the camera
  int64_t frames_processed = 0;    // ... run through the pipeline after the selection
  int64_t frame_errors = 0;        // frames the camera could not deliver (corrupt images)
  int64_t control_steps = 0;
  bool selected = false;
  Timestamp selected_at;           // capture time of the selection frame
  double pipeline_wall_s = 0.0;    // wall-clock time in the pipeline (tracker included)
  double observers_wall_s = 0.0;   // ... in the observers
};

class RunnerObserver {
 public:
  virtual ~RunnerObserver() = default;
  virtual void on_telemetry(Timestamp /*t_now*/, const Telemetry& /*telemetry*/) {}
  virtual void on_frame(const FrameEvent& /*event*/) {}
  virtual void on_frame_error(Timestamp /*t_now*/, const Error& /*error*/) {}
  virtual void on_control(const ControlEvent& /*event*/) {}
  virtual void on_finish(const RunnerStats& /*stats*/) {}
};

// The pipeline parameters for a camera mount and a vehicle: gimbal limits, camera offset, stabilisation,
// speed and yaw-rate limits, hold height. `overrides` lists each value that changed ("key: old -> new").
struct AdaptedParams {
  pipeline::PipelineParams params;
  std::vector<std::string> overrides;
};
AdaptedParams adapt_pipeline_params(const pipeline::PipelineParams& params, const CameraMount& mount,
                                    const VehicleInfo& vehicle);

// The shaper's limits for a vehicle: its max_accel_m_s2 and max_jerk_m_s3 where it states them (non-zero).
// `overrides` gets "shaper.key: old -> new" for each value that changed.
control::ShaperParams adapt_shaper_params(const control::ShaperParams& params, const VehicleInfo& vehicle,
                                          std::vector<std::string>& overrides);

class OnboardRunner {
 public:
  // The sources must outlive the runner. Errors: no tracker, invalid parameters or camera.
  static Result<std::unique_ptr<OnboardRunner>> create(const RunnerParams& params,
                                                       const pipeline::PipelineParams& pipeline_params,
                                                       const pipeline::NavFilterParams& nav_params,
                                                       std::unique_ptr<vision::Tracker> tracker, Timeline& timeline,
                                                       CameraSource& camera, VehicleLink& vehicle,
                                                       TargetSelector& selector);

  // Observers are called in the order they were added; they must outlive run().
  void add_observer(RunnerObserver* observer) { observers_.push_back(observer); }
  // Runs until the Timeline ends, the camera is finished or max_duration_s passed. Errors: the tracker, the
  // pipeline, the Timeline or a link failed (observers have seen everything up to then).
  Result<RunnerStats> run();

  [[nodiscard]] const pipeline::PipelineParams& pipeline_params() const { return pipeline_->params(); }
  [[nodiscard]] const std::vector<std::string>& overrides() const { return overrides_; }
  [[nodiscard]] const pipeline::Pipeline& pipeline() const { return *pipeline_; }
  [[nodiscard]] const pipeline::NavFilter& nav() const { return nav_; }

 private:
  OnboardRunner(const RunnerParams& params, pipeline::Pipeline pipeline, const pipeline::NavFilterParams& nav,
                Timeline& timeline, CameraSource& camera, VehicleLink& vehicle, TargetSelector& selector);
  Status step(Timestamp now);
  void feed(const Telemetry& t);
  Status handle_frame(const CameraFrame& frame, Timestamp now);
  Status control_step(Timestamp now);
  [[nodiscard]] Timestamp control_time(int64_t k) const;

  RunnerParams params_;
  std::optional<pipeline::Pipeline> pipeline_;
  pipeline::NavFilter nav_;
  Timeline& timeline_;
  CameraSource& camera_;
  VehicleLink& vehicle_;
  TargetSelector& selector_;
  std::vector<RunnerObserver*> observers_;
  std::vector<std::string> overrides_;
  RunnerStats stats_;
  control::TrackingMode mode_ = control::TrackingMode::kHold;
  double hold_altitude_m_ = 5.0;
  bool gimbal_controllable_ = true;   // the camera's mount, read once at creation
  int64_t control_index_ = 0;
  control::SetpointShaper shaper_;
  bool shaper_running_ = false;       // false: the next pipeline command restarts it from the measured velocity
};

}  // namespace skytrack::onboard

#pragma once
// The lockstep simulator behind the onboard seam: one object that is the runner's Timeline (simulated
// time, stepped to the simulator's next event), its CameraSource (the rendered frames, delivered after
// their latency) and its VehicleLink (the sensor samples as telemetry; set-points to the simulated vehicle
// and gimbal). It only translates between sim:: and onboard:: types; the loop is onboard::OnboardRunner's.
//
// It also keeps the truth an evaluation needs (every capture, the truth of the frame being processed, the
// ground truth now), for observers such as SimRecorder and for the truth tracker, and for nothing else.

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "skytrack/onboard/camera_source.hpp"
#include "skytrack/onboard/runner.hpp"
#include "skytrack/onboard/timeline.hpp"
#include "skytrack/onboard/vehicle_link.hpp"
#include "skytrack/sim/scenario.hpp"
#include "skytrack/sim/simulator.hpp"

namespace skytrack::closed_loop {

// Where the target is in the frame being processed (what the truth tracker reports).
class FrameTruthSource {
 public:
  virtual ~FrameTruthSource() = default;
  [[nodiscard]] virtual const sim::TargetImageTruth& current_frame_truth() const = 0;
};

// The scenario's hardware as the runner sees it.
onboard::CameraMount camera_mount(const sim::Scenario& scenario);
onboard::VehicleInfo vehicle_info(const sim::Scenario& scenario);

class LockstepSimulation final : public onboard::Timeline,
                                 public onboard::CameraSource,
                                 public onboard::VehicleLink,
                                 public FrameTruthSource {
 public:
  // Errors: the simulator cannot start (renderer, scenario).
  static Result<std::unique_ptr<LockstepSimulation>> create(const sim::Scenario& scenario, uint64_t seed);

  // Timeline: each wait is one Simulator::advance() (to its next control tick or frame delivery).
  [[nodiscard]] Timestamp now() const override { return sim_->now(); }
  Result<bool> wait_until(Timestamp deadline) override;

  // CameraSource.
  Result<std::optional<onboard::CameraFrame>> poll() override;
  [[nodiscard]] bool finished() const override { return sim_->finished() && frames_.empty(); }
  [[nodiscard]] const PinholeCamera& camera() const override { return sim_->camera(); }
  [[nodiscard]] onboard::CameraMount mount() const override { return camera_mount(sim_->scenario()); }
  [[nodiscard]] std::string describe() const override;

  // VehicleLink.
  onboard::Telemetry poll_telemetry() override;
  [[nodiscard]] onboard::VehicleInfo info() const override { return vehicle_info(sim_->scenario()); }
  Status send_velocity(const onboard::VelocitySetpoint& setpoint) override;
  Status send_gimbal(const onboard::GimbalSetpoint& setpoint) override;
  Status hold() override;
  onboard::CommandResult arm(bool /*arm*/) override { return onboard::CommandResult::kAccepted; }
  onboard::CommandResult set_mode(onboard::FlightMode /*mode*/) override { return onboard::CommandResult::kAccepted; }

  // Truth, for evaluation.
  [[nodiscard]] const sim::TargetImageTruth& current_frame_truth() const override { return current_.target; }
  [[nodiscard]] const sim::SimFrame& current_frame() const { return current_; }  // the frame poll() gave last
  [[nodiscard]] const sim::GroundTruth& truth() const { return truth_; }         // at now()
  std::vector<sim::CaptureRecord> take_captures();                               // captures since the last call
  [[nodiscard]] const sim::Simulator& simulator() const { return *sim_; }
  [[nodiscard]] double sim_wall_s() const { return sim_wall_s_; }  // wall-clock time inside advance()

 private:
  explicit LockstepSimulation(std::unique_ptr<sim::Simulator> sim) : sim_(std::move(sim)) {}

  std::unique_ptr<sim::Simulator> sim_;
  std::deque<sim::SimFrame> frames_;
  sim::SensorSamples sensors_;
  std::vector<sim::CaptureRecord> captures_;
  sim::SimFrame current_;
  sim::GroundTruth truth_;
  double last_altitude_m_ = 0.0;
  double sim_wall_s_ = 0.0;
};

// The simulated operator: selects the target in the first frame where it is almost fully visible, well
// inside the image and big enough, with its visible box.
struct SelectionParams {
  double visible_fraction = 0.9;
  double margin_px = 8.0;
  double min_side_px = 8.0;
};
class TruthSelector final : public onboard::TargetSelector {
 public:
  TruthSelector(const LockstepSimulation& session, const SelectionParams& params) : session_(session), params_(params) {}
  std::optional<cv::Rect2d> select(const onboard::CameraFrame& frame) override;

 private:
  const LockstepSimulation& session_;
  SelectionParams params_;
};

}  // namespace skytrack::closed_loop

#pragma once
// The lockstep simulator. One thread steps simulated time (integer nanoseconds) from event to event:
// physics (at most 1 / physics_hz apart), camera captures (video_hz), sensor samples, deliveries of
// frames and samples, and control ticks (control_hz). advance() returns at every control tick and at
// every frame delivery with what happened since the last call; the caller then runs its pipeline and sets
// the vehicle and gimbal commands, which act from that instant on. Given a scenario and a seed, every
// state, sample and rendered frame is the same on every run (each random purpose has its own stream).
//
// Frames: T_world_cam = T_world_body * T_body_cam, T_body_cam from the gimbal (gimbal.hpp).

#include <deque>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

#include "skytrack/core/camera.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/sim/scenario.hpp"

namespace skytrack::sim {

struct GroundTruth {
  Timestamp t;
  VehicleState vehicle;
  GimbalState gimbal;
  Pose3 T_world_cam;
  TargetState target;
};

// Where the target is in an image.
struct TargetImageTruth {
  std::optional<Vec2> center_px;   // projection of the target's centre (mid-height), when in front
  cv::Rect2d box_px;               // box of the projected target, clipped to the image; empty when out of view
  bool in_fov = false;             // any part of the target projects into the image
  double visible_fraction = 0.0;   // share of the target not hidden by occluders (0 when out of view)
  cv::Rect2d visible_box_px;       // box of the visible pixels (rendered frames; else the clipped box if visible)
  int visible_px = 0;              // visible pixels (rendered frames)
  bool from_render = false;        // visibility from the coverage buffer (else from rays to surface points)
};

struct SimFrame {
  int64_t index = 0;         // capture index, counting dropped frames
  Timestamp t_capture;       // end of the exposure
  Timestamp t_image;         // t_image = t_capture + latency (delivery time)
  cv::Mat image_bgr;         // CV_8UC3
  double exposure_gain = 1.0;
  GroundTruth truth;         // at t_capture
  TargetImageTruth target;   // at t_capture
};

// Every capture, delivered or dropped (for evaluation).
struct CaptureRecord {
  int64_t index = 0;
  Timestamp t_capture;
  bool dropped = false;
  TargetImageTruth target;
};

struct SimOutput {
  Timestamp t;                        // simulated time now
  bool control_tick = false;          // the control loop runs now
  std::vector<SimFrame> frames;       // delivered since the last call, in order
  std::vector<CaptureRecord> captures;
  SensorSamples sensors;              // delivered since the last call
  GroundTruth truth;                  // at t
};

struct SimStats {
  int64_t frames_captured = 0;
  int64_t frames_dropped = 0;
  int64_t frames_rendered = 0;
  double render_wall_s = 0.0;    // wall time in rendering and image effects (benchmarks only)
  double raster_wall_s = 0.0;    // of which: OpenGL draw and read-back (supersampling: all its renders)
  double effects_wall_s = 0.0;   // of which: motion blur, distortion remap, exposure and noise
};

class Simulator {
 public:
  // `seed` overrides scenario.seed.
  static Result<std::unique_ptr<Simulator>> create(const Scenario& scenario, std::optional<uint64_t> seed = std::nullopt);
  ~Simulator();

  Result<SimOutput> advance();
  [[nodiscard]] bool finished() const;
  [[nodiscard]] Timestamp now() const { return Timestamp::from_ns(now_ns_); }

  void set_vehicle_command(const VehicleCommand& command) { vehicle_->set_command(command); }
  void set_gimbal_command(const GimbalCommand& command) { gimbal_.set_command(command); }

  [[nodiscard]] GroundTruth truth() const;
  [[nodiscard]] TargetState target_at(Timestamp t) const { return trajectory_.at(t); }
  [[nodiscard]] const PinholeCamera& camera() const { return camera_; }
  [[nodiscard]] const World& world() const { return world_; }
  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const Gimbal& gimbal() const { return gimbal_; }
  [[nodiscard]] uint64_t seed() const { return seed_; }
  [[nodiscard]] const SimStats& stats() const { return stats_; }
  // The renderer in use ("" when rendering is off).
  [[nodiscard]] std::string renderer_description() const;
  // Where the target projects for a camera pose and target state (geometric; no rendering).
  [[nodiscard]] TargetImageTruth project_target(const Pose3& T_world_cam, const TargetState& target) const;

 private:
  Simulator() = default;
  struct PoseSample {
    int64_t t_ns;
    Pose3 T_world_cam;
  };
  void integrate_to(int64_t t_ns);
  Status capture(int64_t t_ns, SimOutput& out);
  Status render_frame(int64_t t_ns, const Pose3& T_world_cam, const TargetState& target, SimFrame& frame);
  Status render_raw(const Pose3& T_world_cam, const TargetState& target, Timestamp t, const cv::Rect& roi,
                    cv::Mat& rgba, TargetCoverage* coverage);
  [[nodiscard]] Pose3 camera_pose_at(int64_t t_ns) const;
  [[nodiscard]] SensorTruth sensor_truth() const;
  [[nodiscard]] Eigen::Matrix4d clip_from_world(const Pose3& T_world_cam) const;

  Scenario scenario_;
  uint64_t seed_ = 0;
  World world_;
  TargetTrajectory trajectory_;
  TargetModel target_model_;
  std::unique_ptr<Vehicle> vehicle_;
  Gimbal gimbal_{GimbalParams{}};
  PinholeCamera camera_;
  std::unique_ptr<SensorSuite> sensors_;
  std::unique_ptr<FrameLink> link_;
  std::unique_ptr<ImageNoise> noise_;
  std::unique_ptr<Renderer> renderer_;
  int occluder_mesh_ = -1;
  std::vector<int> target_meshes_;
  // Distortion: the renderer draws an ideal pinhole canvas with margins, remapped to the distorted image.
  bool distorted_ = false;
  int margin_x_ = 0, margin_y_ = 0;
  cv::Mat remap1_, remap2_;
  double exposure_gain_ = 1.0;
  int64_t now_ns_ = 0, end_ns_ = 0;
  int64_t capture_index_ = 0, next_capture_ns_ = 0, control_index_ = 0, next_control_ns_ = 0;
  int64_t physics_step_ns_ = 2'000'000;
  std::deque<std::pair<int64_t, SimFrame>> in_flight_;  // (delivery time, frame)
  std::deque<PoseSample> pose_history_;
  SimStats stats_;
  MotionBlurFilter blur_;
  cv::Mat scratch_rgba_, scratch_bgr_, scratch_blur_;
};

}  // namespace skytrack::sim

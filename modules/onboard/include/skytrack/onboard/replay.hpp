#pragma once
// A recorded or live video as the runner's camera: io::FrameSource (video files, image folders, camera
// indices, stream URLs) behind CameraSource, with the Timeline that goes with it: the clock follows the
// frames' own times (index / fps for files and folders, the receive time for cameras and streams), jumping
// from frame to frame or to the runner's next control step, whichever comes first. For a file that is as
// fast as the pipeline runs and the same result on every run; a live source's read blocks until its next
// frame. A frame is delivered latency_s after its time.

#include <memory>
#include <optional>
#include <string>

#include "skytrack/io/frame_source.hpp"
#include "skytrack/onboard/camera_source.hpp"
#include "skytrack/onboard/timeline.hpp"

namespace skytrack::onboard {

struct ReplayParams {
  CameraMount mount;            // how the camera was carried (a video without telemetry: a fixed camera)
  double latency_s = 0.0;       // capture to delivery; the frame is delivered that long after its time; s
  double hfov_deg = 60.0;       // without a calibrated camera: an ideal one of this horizontal field of view
                                // and the first frame's size; deg
  template <class V>
  void visit(V& v) {
    v.field("latency_s", latency_s, 0.0, 10.0);
    v.field("hfov_deg", hfov_deg, 1.0, 179.0);
  }
};

class ReplaySession final : public Timeline, public CameraSource {
 public:
  // camera: the calibrated model, or none for an ideal one from params.hfov_deg and the first frame's size
  // (read here). Errors: no source, invalid camera or field of view, an empty source, a first frame that
  // cannot be decoded without a camera.
  static Result<std::unique_ptr<ReplaySession>> create(std::unique_ptr<io::FrameSource> source,
                                                       const std::optional<PinholeCamera>& camera,
                                                       const ReplayParams& params = {});

  // Timeline: jumps to the next frame's delivery or to the deadline, whichever is first; ends with the source.
  [[nodiscard]] Timestamp now() const override { return now_; }
  Result<bool> wait_until(Timestamp deadline) override;

  // CameraSource.
  Result<std::optional<CameraFrame>> poll() override;
  [[nodiscard]] bool finished() const override { return ended_ && !pending_; }
  [[nodiscard]] const PinholeCamera& camera() const override { return camera_; }
  [[nodiscard]] CameraMount mount() const override { return params_.mount; }
  [[nodiscard]] std::string describe() const override { return source_->describe(); }

  [[nodiscard]] const io::FrameSource& source() const { return *source_; }
  // The io::Frame behind the last frame poll() returned (its file name, for logs).
  [[nodiscard]] const io::Frame& last_frame() const { return last_; }

 private:
  ReplaySession(std::unique_ptr<io::FrameSource> source, const ReplayParams& params);
  void read_ahead();  // fills pending_ from the source unless it ended

  struct Pending {
    Timestamp t_delivery;
    Result<std::optional<io::Frame>> frame;
  };
  std::unique_ptr<io::FrameSource> source_;
  PinholeCamera camera_;
  ReplayParams params_;
  Timestamp now_;
  std::optional<Pending> pending_;
  bool ended_ = false;
  io::Frame last_;
  int64_t errors_ = 0;
};

}  // namespace skytrack::onboard

#pragma once
// A camera that runs on its own: frames come when they come (an RTP stream, a USB camera, or a video file
// played at its frame rate), and the runner takes the newest one when it looks. A reader thread pulls the
// io::FrameSource and keeps only the latest frame; one the runner had no time for is replaced and counted
// as dropped (a live pipeline must work on the present, not fall behind).
//
// Time: every frame is stamped on the steady clock (SteadyClock, the RealTimeline's): a live source's own
// arrival stamp (io::Frame::t of a stream or camera, taken on that clock), or, for a file, the moment the
// reader hands it over (files are paced at their frame rate from the first frame on). t_capture =
// arrival - latency_s: the camera's exposure-to-arrival delay, which only the user knows (the simulator
// writes it into the companion profile).
//
// Threads: the reader thread; poll() and the accessors are called from the runner's thread. The
// destructor stops the reader and joins it (a source whose next() can block must bound it, as
// video::RtpH264Receiver does).

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "skytrack/io/frame_source.hpp"
#include "skytrack/onboard/camera_source.hpp"

namespace skytrack::onboard {

struct LiveCameraParams {
  CameraMount mount;
  double latency_s = 0.0;        // exposure to arrival; s
  double hfov_deg = 60.0;        // without a calibration: an ideal camera of this field of view; deg
  double first_frame_timeout_s = 10.0;  // create() waits this long for the first frame (its size); s
  template <class V>
  void visit(V& v) {
    v.field("latency_s", latency_s, 0.0, 10.0);
    v.field("hfov_deg", hfov_deg, 1.0, 179.0);
    v.field("first_frame_timeout_s", first_frame_timeout_s, 0.1, 600.0);
  }
};

struct LiveCameraStats {
  int64_t delivered = 0;   // frames poll() returned
  int64_t dropped = 0;     // replaced by a newer one before the runner took them
  int64_t errors = 0;      // frames the source could not decode
};

class LiveCamera final : public CameraSource {
 public:
  // Starts the reader and waits for the first frame (for the image size, unless a camera is given).
  // Errors: no source, invalid parameters, no frame within first_frame_timeout_s, or the source failed.
  static Result<std::unique_ptr<LiveCamera>> create(std::unique_ptr<io::FrameSource> source,
                                                    const std::optional<PinholeCamera>& camera,
                                                    const LiveCameraParams& params = {});
  ~LiveCamera() override;

  Result<std::optional<CameraFrame>> poll() override;
  [[nodiscard]] bool finished() const override;
  [[nodiscard]] const PinholeCamera& camera() const override { return camera_; }
  [[nodiscard]] CameraMount mount() const override { return params_.mount; }
  [[nodiscard]] std::string describe() const override { return description_; }

  [[nodiscard]] LiveCameraStats stats() const;
  // Called on the reader thread after each new frame, under the camera's lock (keep it short: e.g.
  // RealTimeline::notify, so that the runner wakes at once rather than at its next poll). Once
  // set_on_frame({}) returned, it is no longer called.
  void set_on_frame(std::function<void()> f) {
    std::lock_guard lock(mutex_);
    on_frame_ = std::move(f);
  }
  // Why the reader stopped ("" while it runs or at a clean end of a file).
  [[nodiscard]] std::string reader_error() const;

 private:
  explicit LiveCamera(const LiveCameraParams& params) : params_(params) {}
  void read_loop();

  LiveCameraParams params_;
  std::unique_ptr<io::FrameSource> source_;
  std::string description_;
  PinholeCamera camera_;
  std::thread reader_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<CameraFrame> latest_;
  bool ended_ = false;
  std::string error_;
  LiveCameraStats stats_;
  int64_t pending_errors_ = 0;
  std::function<void()> on_frame_;
};

}  // namespace skytrack::onboard

#include "skytrack/onboard/live_camera.hpp"

#include <chrono>
#include <cmath>

namespace skytrack::onboard {

Result<std::unique_ptr<LiveCamera>> LiveCamera::create(std::unique_ptr<io::FrameSource> source,
                                                       const std::optional<PinholeCamera>& camera,
                                                       const LiveCameraParams& params) {
  if (!source) return make_error(ErrorCode::kInvalidArgument, "LiveCamera: no frame source");
  if (!(params.latency_s >= 0.0) || !std::isfinite(params.latency_s))
    return make_error(ErrorCode::kInvalidArgument, "LiveCamera: latency_s must be finite and not negative");
  if (!camera && !(params.hfov_deg > 0.0 && params.hfov_deg < 180.0))
    return make_error(ErrorCode::kInvalidArgument, "LiveCamera: hfov_deg must be in (0, 180)");
  std::unique_ptr<LiveCamera> c(new LiveCamera(params));
  c->description_ = source->describe();
  c->source_ = std::move(source);
  c->reader_ = std::thread([p = c.get()] { p->read_loop(); });
  std::unique_lock lock(c->mutex_);
  const bool got = c->cv_.wait_for(lock, std::chrono::duration<double>(params.first_frame_timeout_s),
                                   [&] { return c->latest_.has_value() || c->ended_; });
  if (!c->latest_) {
    const std::string why = !got ? "no frame within " + std::to_string(params.first_frame_timeout_s) + " s"
                                 : (c->error_.empty() ? "the source ended before its first frame" : c->error_);
    lock.unlock();
    return make_error(ErrorCode::kIoError, c->description_ + ": " + why);
  }
  if (camera) {
    if (auto k = PinholeCamera::create(camera->intrinsics()); !k) return k.error();
    c->camera_ = *camera;
  } else {
    const cv::Size size = c->latest_->image.size();
    c->camera_ = PinholeCamera::from_hfov(size.width, size.height, deg_to_rad(params.hfov_deg));
  }
  return c;
}

LiveCamera::~LiveCamera() {
  stop_.store(true);
  if (reader_.joinable()) reader_.join();
}

void LiveCamera::read_loop() {
  const SteadyClock clock;
  const bool file = source_->frame_count().has_value();
  const double fps = source_->fps().value_or(30.0);
  Timestamp t0;
  int64_t played = 0;
  const Duration latency = from_seconds(params_.latency_s);
  while (!stop_.load()) {
    auto f = source_->next();
    if (!f) {
      std::lock_guard lock(mutex_);
      ++pending_errors_;
      ++stats_.errors;
      continue;
    }
    if (!*f) break;
    io::Frame& frame = **f;
    Timestamp arrival;
    if (file) {
      // A file plays at its frame rate from its first frame on, as a camera would deliver it.
      if (played == 0) t0 = clock.now();
      const Timestamp due = t0 + from_seconds(static_cast<double>(played) / fps);
      while (!stop_.load() && clock.now() < due)
        std::this_thread::sleep_for(std::min<Duration>(due - clock.now(), std::chrono::milliseconds(5)));
      arrival = clock.now();
      ++played;
    } else {
      arrival = frame.t;
    }
    CameraFrame cf;
    cf.index = frame.index;
    cf.t_capture = arrival - latency;
    cf.image = std::move(frame.image);
    {
      std::lock_guard lock(mutex_);
      if (latest_) ++stats_.dropped;
      latest_ = std::move(cf);
      // Under the lock, so that set_on_frame({}) returns only when no call is under way.
      if (on_frame_) on_frame_();
    }
    cv_.notify_all();
  }
  {
    std::lock_guard lock(mutex_);
    ended_ = true;
  }
  cv_.notify_all();
}

Result<std::optional<CameraFrame>> LiveCamera::poll() {
  std::lock_guard lock(mutex_);
  if (pending_errors_ > 0) {
    --pending_errors_;
    return make_error(ErrorCode::kIoError, description_ + ": a frame could not be decoded");
  }
  if (!latest_) return std::optional<CameraFrame>();
  ++stats_.delivered;
  return std::exchange(latest_, std::nullopt);
}

bool LiveCamera::finished() const {
  std::lock_guard lock(mutex_);
  return ended_ && !latest_;
}

LiveCameraStats LiveCamera::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

std::string LiveCamera::reader_error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace skytrack::onboard

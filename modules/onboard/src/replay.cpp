#include "skytrack/onboard/replay.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::onboard {

Result<std::unique_ptr<ReplaySession>> ReplaySession::create(std::unique_ptr<io::FrameSource> source,
                                                             const std::optional<PinholeCamera>& camera,
                                                             const ReplayParams& params) {
  if (!source) return make_error(ErrorCode::kInvalidArgument, "ReplaySession: no frame source");
  if (!(params.latency_s >= 0.0) || !std::isfinite(params.latency_s))
    return make_error(ErrorCode::kInvalidArgument, "ReplaySession: latency_s must be finite and not negative");
  std::unique_ptr<ReplaySession> s(new ReplaySession(std::move(source), params));
  if (camera) {
    if (auto c = PinholeCamera::create(camera->intrinsics()); !c) return c.error();
    s->camera_ = *camera;
    return s;
  }
  if (!(params.hfov_deg > 0.0 && params.hfov_deg < 180.0))
    return make_error(ErrorCode::kInvalidArgument, "ReplaySession: hfov_deg must be in (0, 180)");
  s->read_ahead();
  if (!s->pending_) return make_error(ErrorCode::kInvalidArgument, s->source_->describe() + " has no frames");
  if (!s->pending_->frame)
    return make_error(s->pending_->frame.error().code,
                      "the first frame (needed for the camera's size) cannot be decoded: " +
                          s->pending_->frame.error().message);
  const cv::Size size = (*s->pending_->frame)->image.size();
  s->camera_ = PinholeCamera::from_hfov(size.width, size.height, deg_to_rad(params.hfov_deg));
  return s;
}

ReplaySession::ReplaySession(std::unique_ptr<io::FrameSource> source, const ReplayParams& params)
    : source_(std::move(source)), params_(params) {}

void ReplaySession::read_ahead() {
  if (pending_ || ended_) return;
  auto f = source_->next();
  if (f && !*f) {
    ended_ = true;
    return;
  }
  // A frame that cannot be decoded is reported when the one before it has been handled.
  const Timestamp t = f ? (*f)->t + from_seconds(params_.latency_s) : now_;
  pending_ = Pending{std::max(t, now_), std::move(f)};
}

Result<bool> ReplaySession::wait_until(Timestamp deadline) {
  read_ahead();
  if (!pending_) return false;
  if (pending_->t_delivery <= now_) return true;
  now_ = std::max(now_, std::min(deadline, pending_->t_delivery));
  return true;
}

Result<std::optional<CameraFrame>> ReplaySession::poll() {
  read_ahead();
  if (!pending_ || pending_->t_delivery > now_) return std::optional<CameraFrame>();
  Pending p = std::move(*pending_);
  pending_.reset();
  if (!p.frame) {
    ++errors_;
    return p.frame.error();
  }
  last_ = std::move(**p.frame);
  CameraFrame out;
  out.index = last_.index;
  out.t_capture = last_.t;
  out.image = last_.image;
  return std::optional<CameraFrame>(std::move(out));
}

}  // namespace skytrack::onboard

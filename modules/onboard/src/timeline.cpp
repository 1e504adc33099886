#include "skytrack/onboard/timeline.hpp"

#include <algorithm>
#include <thread>

namespace skytrack::onboard {

Result<bool> SteppedTimeline::wait_until(Timestamp deadline) {
  if (clock_.now() >= end_) return false;
  clock_.set(std::clamp(deadline, clock_.now(), end_));
  return true;
}

RealTimeline::RealTimeline(Duration poll_period, Duration max_duration)
    : poll_period_(poll_period > Duration::zero() ? poll_period : from_seconds(0.002)),
      max_duration_(max_duration),
      start_(clock_.now()) {}

Result<bool> RealTimeline::wait_until(Timestamp deadline) {
  if (stop_.load()) return false;
  const Timestamp now = clock_.now();
  if (max_duration_ > Duration::zero() && now - start_ >= max_duration_) return false;
  if (deadline > now) {
    const auto wait = std::min<Duration>(deadline - now, poll_period_);
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, wait, [this] { return notified_; });
    notified_ = false;
  }
  return !stop_.load();
}

void RealTimeline::notify() {
  {
    std::lock_guard lock(mutex_);
    notified_ = true;
  }
  cv_.notify_all();
}

}  // namespace skytrack::onboard

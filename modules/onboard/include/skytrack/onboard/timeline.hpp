#pragma once
// Time for the onboard runner, in one place. The runner reads the present from its Timeline and waits on
// it for the next thing to do; what "waiting" means is the Timeline's: the lockstep simulator steps its
// simulated time to its next event, a replayed video jumps to its next frame, a real vehicle sleeps on the
// steady clock. Every source the runner reads stamps its data on the same clock.

#include <atomic>
#include <condition_variable>
#include <mutex>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::onboard {

class Timeline {
 public:
  virtual ~Timeline() = default;
  [[nodiscard]] virtual Timestamp now() const = 0;
  // Returns at `deadline` or earlier when a source may have something new. false: the session is over
  // (simulation or file at its end, stop requested). Errors: the underlying source failed.
  virtual Result<bool> wait_until(Timestamp deadline) = 0;
};

// Steps a fake clock straight to each deadline, up to `end` (tests, scripted vehicles).
class SteppedTimeline final : public Timeline {
 public:
  explicit SteppedTimeline(Timestamp end, Timestamp start = {}) : clock_(start), end_(end) {}
  [[nodiscard]] Timestamp now() const override { return clock_.now(); }
  Result<bool> wait_until(Timestamp deadline) override;

 private:
  FakeClock clock_;
  Timestamp end_;
};

// The steady clock, for live vehicles: sleeps until the deadline, at most poll_period at a time so that
// sources that receive on their own threads are looked at promptly, and wakes at once when such a
// source calls notify() (a camera's reader thread when a frame arrived). Ends when stop() is called (a
// signal handler may call it) or after max_duration (zero: no limit).
class RealTimeline final : public Timeline {
 public:
  explicit RealTimeline(Duration poll_period = from_seconds(0.002), Duration max_duration = Duration::zero());
  [[nodiscard]] Timestamp now() const override { return clock_.now(); }
  Result<bool> wait_until(Timestamp deadline) override;
  void stop() { stop_.store(true); }
  // Thread-safe: the current or next wait returns now.
  void notify();

 private:
  SteadyClock clock_;
  Duration poll_period_;
  Duration max_duration_;
  Timestamp start_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  bool notified_ = false;
};

}  // namespace skytrack::onboard

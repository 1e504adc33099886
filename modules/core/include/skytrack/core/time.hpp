#pragma once
// One time type for the whole project: std::chrono nanoseconds. Never a double as a key.
// Offsets are written where they are defined, e.g. t_image = t_capture + latency.

#include <chrono>
#include <cstdint>

namespace skytrack {

using Duration = std::chrono::nanoseconds;

// A point on a clock, in nanoseconds since that clock's epoch (simulation start, stream start, ...).
struct Timestamp {
  Duration since_epoch{0};

  static constexpr Timestamp from_ns(int64_t ns) { return Timestamp{Duration(ns)}; }
  static constexpr Timestamp from_seconds(double s) {
    return Timestamp{Duration(static_cast<int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)))};
  }
  [[nodiscard]] constexpr int64_t ns() const { return since_epoch.count(); }
  [[nodiscard]] constexpr double seconds() const { return static_cast<double>(since_epoch.count()) * 1e-9; }

  constexpr Timestamp operator+(Duration d) const { return Timestamp{since_epoch + d}; }
  constexpr Timestamp operator-(Duration d) const { return Timestamp{since_epoch - d}; }
  constexpr Duration operator-(Timestamp o) const { return since_epoch - o.since_epoch; }
  constexpr auto operator<=>(const Timestamp&) const = default;
};

constexpr double to_seconds(Duration d) { return static_cast<double>(d.count()) * 1e-9; }
constexpr Duration from_seconds(double s) { return Duration(static_cast<int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5))); }

// An injectable clock: the simulator and tests step a FakeClock; onboard code reads a SteadyClock.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual Timestamp now() const = 0;
};

class SteadyClock final : public Clock {
 public:
  [[nodiscard]] Timestamp now() const override {
    return Timestamp{std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now().time_since_epoch())};
  }
};

class FakeClock final : public Clock {
 public:
  explicit FakeClock(Timestamp start = {}) : now_(start) {}
  [[nodiscard]] Timestamp now() const override { return now_; }
  void advance(Duration d) { now_ = now_ + d; }
  void set(Timestamp t) { now_ = t; }

 private:
  Timestamp now_;
};

// Wall-clock stopwatch for benchmarks and progress (never used for control decisions).
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void restart() { start_ = std::chrono::steady_clock::now(); }
  [[nodiscard]] Duration elapsed() const {
    return std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now() - start_);
  }
  [[nodiscard]] double elapsed_s() const { return to_seconds(elapsed()); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace skytrack

#include "skytrack/onboard/live_camera.hpp"
#include "skytrack/onboard/timeline.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace skytrack::onboard {
namespace {

// A live source: `n` frames, `period` apart, stamped on the steady clock when produced; optionally a
// corrupt frame, optionally never any frame.
class FakeStream final : public io::FrameSource {
 public:
  FakeStream(int n, std::chrono::milliseconds period, bool file = false, int corrupt_at = -1)
      : n_(n), period_(period), file_(file), corrupt_at_(corrupt_at) {}
  Result<std::optional<io::Frame>> next() override {
    if (k_ >= n_) return std::optional<io::Frame>();
    if (!file_) std::this_thread::sleep_for(period_);
    const int k = k_++;
    if (k == corrupt_at_) return make_error(ErrorCode::kParseError, "corrupt");
    io::Frame f;
    f.index = k;
    f.image = cv::Mat(36, 64, CV_8UC3, cv::Scalar(k, k, k));
    f.t = clock_.now();
    return std::optional<io::Frame>(std::move(f));
  }
  [[nodiscard]] std::optional<double> fps() const override { return 50.0; }
  [[nodiscard]] std::optional<int> frame_count() const override {
    return file_ ? std::optional<int>(n_) : std::nullopt;
  }
  [[nodiscard]] std::string describe() const override { return "fake stream"; }

 private:
  int n_;
  std::chrono::milliseconds period_;
  bool file_;
  int corrupt_at_;
  int k_ = 0;
  SteadyClock clock_;
};

TEST(LiveCamera, DeliversTheNewestFrameStampedOnArrivalMinusLatency) {
  LiveCameraParams p;
  p.latency_s = 0.1;
  p.hfov_deg = 90.0;
  const SteadyClock clock;
  auto cam = LiveCamera::create(std::make_unique<FakeStream>(6, std::chrono::milliseconds(20)), std::nullopt, p);
  ASSERT_TRUE(cam.ok()) << cam.error().message;
  EXPECT_EQ((*cam)->camera().intrinsics().width_px, 64);
  EXPECT_NEAR((*cam)->camera().intrinsics().fx_px, 32.0, 1e-9);  // 90 deg over 64 px
  int64_t last = -1;
  int got = 0;
  while (!(*cam)->finished()) {
    auto f = (*cam)->poll();
    ASSERT_TRUE(f.ok());
    if (*f) {
      EXPECT_GT((*f)->index, last);
      last = (*f)->index;
      const double age = (clock.now() - (*f)->t_capture).count() * 1e-9;
      EXPECT_GE(age, 0.1);    // at least the latency old
      EXPECT_LT(age, 0.1 + 5.0);
      ++got;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(45));  // slower than the source: drops
  }
  EXPECT_EQ(last, 5);  // the newest frame is never lost
  const LiveCameraStats s = (*cam)->stats();
  EXPECT_EQ(s.delivered, got);
  EXPECT_EQ(s.delivered + s.dropped, 6);
  EXPECT_GT(s.dropped, 0);
}

TEST(LiveCamera, PlaysAFileAtItsFrameRate) {
  const SteadyClock clock;
  const Timestamp t0 = clock.now();
  auto cam = LiveCamera::create(std::make_unique<FakeStream>(10, std::chrono::milliseconds(0), true), std::nullopt, {});
  ASSERT_TRUE(cam.ok()) << cam.error().message;
  int got = 0;
  while (!(*cam)->finished()) {
    auto f = (*cam)->poll();
    ASSERT_TRUE(f.ok());
    if (*f) ++got;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // 10 frames at 50 fps take 0.18 s from the first; polled every millisecond none is dropped.
  EXPECT_GE((clock.now() - t0).count() * 1e-9, 0.17);
  EXPECT_EQ(got, 10);
}

TEST(LiveCamera, CorruptFramesAreReportedOneByOne) {
  auto cam = LiveCamera::create(std::make_unique<FakeStream>(4, std::chrono::milliseconds(5), false, 2), std::nullopt, {});
  ASSERT_TRUE(cam.ok());
  int errors = 0;
  while (!(*cam)->finished()) {
    auto f = (*cam)->poll();
    if (!f) ++errors;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(errors, 1);
}

TEST(LiveCamera, NoFrameIsAClearError) {
  LiveCameraParams p;
  p.first_frame_timeout_s = 0.2;
  auto cam = LiveCamera::create(std::make_unique<FakeStream>(0, std::chrono::milliseconds(0)), std::nullopt, p);
  ASSERT_FALSE(cam.ok());
  EXPECT_NE(cam.error().message.find("fake stream"), std::string::npos);
  EXPECT_FALSE(LiveCamera::create(nullptr, std::nullopt, p).ok());
}

}  // namespace
}  // namespace skytrack::onboard

namespace skytrack::onboard {
namespace {

TEST(RealTimeline, ANotifyEndsTheWaitAtOnce) {
  RealTimeline t(from_seconds(5.0));
  const SteadyClock clock;
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    t.notify();
  });
  const Timestamp t0 = clock.now();
  auto more = t.wait_until(t0 + from_seconds(5.0));
  other.join();
  ASSERT_TRUE(more.ok());
  EXPECT_TRUE(*more);
  EXPECT_LT((clock.now() - t0).count() * 1e-9, 2.0);  // not the 5 s poll period
}

TEST(LiveCamera, CallsBackOnEveryFrameUntilUnset) {
  std::atomic<int> calls{0};
  auto cam = LiveCamera::create(std::make_unique<FakeStream>(5, std::chrono::milliseconds(10)), std::nullopt, {});
  ASSERT_TRUE(cam.ok());
  (*cam)->set_on_frame([&] { ++calls; });
  while (!(*cam)->finished()) {
    (void)(*cam)->poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  (*cam)->set_on_frame({});
  EXPECT_GE(calls.load(), 3);  // the first frame may have come before the callback was set
}

}  // namespace
}  // namespace skytrack::onboard

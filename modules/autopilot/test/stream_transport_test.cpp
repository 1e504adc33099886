// The MAVLink vehicle adapter over a byte stream (tcp://, serial://): frames arrive split across reads, and
// the adapter must keep the parser's pending bytes between them (Transport::datagrams() false) instead of
// flushing after each read as it may for UDP datagrams.
#include <gtest/gtest.h>

#include <deque>

#include "scripted_autopilot.hpp"
#include "skytrack/autopilot/mavlink_vehicle.hpp"

namespace skytrack::autopilot {
namespace {

using testing::ScriptedAutopilot;

// The scripted autopilot's bytes handed out at most `chunk` at a time, as a serial port or TCP socket may.
class ChunkedStream final : public mavlink::Transport {
 public:
  ChunkedStream(std::unique_ptr<ScriptedAutopilot> inner, std::size_t chunk, bool claim_datagrams)
      : inner_(std::move(inner)), chunk_(chunk), claim_datagrams_(claim_datagrams) {}
  Status send(std::span<const uint8_t> bytes) override { return inner_->send(bytes); }
  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    if (pending_.empty()) {
      auto r = inner_->receive(timeout);
      if (!r.ok()) return r;
      pending_.insert(pending_.end(), r->begin(), r->end());
    }
    const std::size_t n = std::min(chunk_, pending_.size());
    std::vector<uint8_t> out(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
    return out;
  }
  [[nodiscard]] bool datagrams() const override { return claim_datagrams_; }
  [[nodiscard]] uint16_t local_port() const override { return 0; }

 private:
  std::unique_ptr<ScriptedAutopilot> inner_;
  std::size_t chunk_;
  bool claim_datagrams_;
  std::deque<uint8_t> pending_;
};

struct StreamRig {
  FakeClock clock{Timestamp::from_seconds(100.0)};
  ScriptedAutopilot::State state;
  std::unique_ptr<MavlinkVehicle> vehicle;
  explicit StreamRig(bool claim_datagrams) {
    auto inner = std::make_unique<ScriptedAutopilot>(clock, state);
    auto v = MavlinkVehicle::create({}, std::make_unique<ChunkedStream>(std::move(inner), 5, claim_datagrams), clock);
    EXPECT_TRUE(v.ok());
    vehicle = std::move(*v);
  }
};

TEST(MavlinkVehicleStream, FramesSplitAcrossReadsAreFound) {
  StreamRig rig(false);
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_EQ(rig.vehicle->autopilot(), Autopilot::kPx4);
  EXPECT_EQ(rig.vehicle->mode(), "POSCTL");
  EXPECT_GE(rig.vehicle->counters().received, 1U);
  EXPECT_EQ(rig.vehicle->parser().stats().bad_crc, 0U);
}

TEST(MavlinkVehicleStream, AStreamTakenForDatagramsWouldLoseThem) {
  // The same bytes with the parser flushed after every read: no 21-byte heartbeat survives 5-byte reads.
  // (Why stream transports report datagrams() false.)
  StreamRig rig(true);
  EXPECT_FALSE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_EQ(rig.vehicle->counters().received, 0U);
}

}  // namespace
}  // namespace skytrack::autopilot

#pragma once
// A scripted PX4 or ArduPilot autopilot behind the Transport interface, on a FakeClock: what the vehicle
// adapter sends is decoded and answered at once (COMMAND_ACK by script, mode and arming state), and
// receive(timeout) lets `timeout` pass on the clock, emitting the autopilot's heartbeats that fall in it.
#include <deque>
#include <map>
#include <vector>

#include "skytrack/core/time.hpp"
#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/gen/common.hpp"
#include "skytrack/mavlink/transport.hpp"

namespace skytrack::autopilot::testing {

namespace ml = skytrack::mavlink;

constexpr uint8_t kNoAnswer = 255;  // a scripted answer that is never sent (a lost ACK)

class ScriptedAutopilot final : public ml::Transport {
 public:
  struct State {
    bool px4 = true;
    bool armed = false;
    uint32_t custom_mode = 3U << 16;  // PX4 POSCTL / ArduPilot mode 3
    bool silent = false;              // no heartbeats (a lost link)
    std::map<uint16_t, std::deque<uint8_t>> answers;  // per command: MAV_RESULTs to give, in turn (default ACCEPTED)
    std::vector<ml::Frame> received;  // everything the adapter sent
  };

  ScriptedAutopilot(FakeClock& clock, State& state) : clock_(&clock), s_(&state), enc_(1, 1), parser_(ml::Dialect::ardupilotmega()) {}

  Status send(std::span<const uint8_t> bytes) override {
    std::vector<ml::Frame> frames;
    parser_.feed(bytes, frames);
    parser_.flush(frames);
    for (const auto& f : frames) {
      s_->received.push_back(f);
      if (f.msgid == ml::CommandLong::kId) answer(f.as<ml::CommandLong>());
    }
    return {};
  }

  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    const Timestamp until = clock_->now() + timeout;
    if (!s_->silent && (!beat_ || next_beat_ <= until)) {
      heartbeat();
      next_beat_ = (beat_ ? next_beat_ : clock_->now()) + std::chrono::seconds(1);
      beat_ = true;
    }
    clock_->set(until);
    std::vector<uint8_t> out;
    if (!outbox_.empty()) {
      out = std::move(outbox_.front());
      outbox_.pop_front();
    }
    return out;
  }

  [[nodiscard]] bool datagrams() const override { return true; }
  [[nodiscard]] uint16_t local_port() const override { return 0; }

  // Queues a message from the autopilot (sysid 1, compid 1) or from anyone else.
  template <class M>
  void emit(const M& m, uint8_t sysid = 1, uint8_t compid = 1) {
    if (sysid == 1 && compid == 1) {
      outbox_.push_back(enc_.encode(m));
    } else {
      ml::Encoder other(sysid, compid);
      outbox_.push_back(other.encode(m));
    }
  }

  void heartbeat() {
    ml::Heartbeat hb;
    hb.type = ml::MAV_TYPE_QUADROTOR;
    hb.autopilot = s_->px4 ? ml::MAV_AUTOPILOT_PX4 : ml::MAV_AUTOPILOT_ARDUPILOTMEGA;
    hb.base_mode = ml::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (s_->armed ? static_cast<uint8_t>(ml::MAV_MODE_FLAG_SAFETY_ARMED) : uint8_t{0});
    hb.custom_mode = s_->custom_mode;
    hb.system_status = ml::MAV_STATE_ACTIVE;
    hb.mavlink_version = 3;
    emit(hb);
  }

 private:
  void answer(const ml::CommandLong& c) {
    uint8_t result = ml::MAV_RESULT_ACCEPTED;
    auto it = s_->answers.find(c.command);
    if (it != s_->answers.end() && !it->second.empty()) {
      result = it->second.front();
      it->second.pop_front();
    }
    if (result == kNoAnswer) return;
    if (result == ml::MAV_RESULT_ACCEPTED) {
      if (c.command == ml::MAV_CMD_COMPONENT_ARM_DISARM) s_->armed = c.param1 > 0.5F;
      if (c.command == ml::MAV_CMD_DO_SET_MODE)
        s_->custom_mode = s_->px4 ? (static_cast<uint32_t>(c.param2) << 16) | (static_cast<uint32_t>(c.param3) << 24)
                                  : static_cast<uint32_t>(c.param2);
    }
    ml::CommandAck ack;
    ack.command = c.command;
    ack.result = result;
    emit(ack);
    if (result == ml::MAV_RESULT_IN_PROGRESS) {
      ack.result = ml::MAV_RESULT_ACCEPTED;
      emit(ack);
    }
  }

  FakeClock* clock_;
  State* s_;
  ml::Encoder enc_;
  ml::Parser parser_;
  std::deque<std::vector<uint8_t>> outbox_;
  bool beat_ = false;
  Timestamp next_beat_;
};

}  // namespace skytrack::autopilot::testing

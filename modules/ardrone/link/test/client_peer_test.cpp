// npm ar-drone 0.3.3's client (an independent AR.Drone 2.0 client, test/peer/fly.cjs) flies a scripted
// drone over UDP on 127.0.0.1. The drone is made of our protocol code only (AtParser for its commands,
// encode_navdata for its state, UdpSocket), with a small state machine: landed -> (REF take-off) taking
// off -> hovering -> (PCMD progressive) flying -> (REF land) landing -> landed, and the AT*CONFIG ACK
// bit the client's blocking CONFIG waits for. What is checked is what each side received, never time.
// Skips, saying why, without Node.js or the installed package.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "skytrack/ardrone/at.hpp"
#include "skytrack/ardrone/navdata.hpp"
#include "skytrack/ardrone/udp.hpp"

namespace skytrack::ardrone {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
const fs::path kPeerDir = fs::path(SKYTRACK_SOURCE_DIR) / "modules/ardrone/test/peer";

std::string peer_missing() {
  if (std::system("node --version > /dev/null 2>&1") != 0) return "Node.js (node) is not on PATH";
  if (!fs::exists(kPeerDir / "node_modules/ar-drone/package.json"))
    return "npm ar-drone 0.3.3 is not installed (scripts/install-peers.sh installs it into " + kPeerDir.string() + ")";
  return "";
}

TEST(ArdroneClientPeer, ItsClientFliesOurProtocolOverLoopback) {
  if (const std::string why = peer_missing(); !why.empty()) GTEST_SKIP() << why;
  UdpSocket at = UdpSocket::open("127.0.0.1", 0).value();  // a failure here aborts: a test host without loopback
  UdpSocket nav = UdpSocket::open("127.0.0.1", 0).value();
  const std::string cmd = "cd '" + kPeerDir.string() + "' && node fly.cjs 127.0.0.1 " + std::to_string(at.local_port()) + " " +
                          std::to_string(nav.local_port()) + " 2>/dev/null";
  std::atomic<bool> done{false};
  std::string output;
  int node_status = -1;
  std::thread client([&] {
    FILE* p = popen(cmd.c_str(), "r");
    if (p != nullptr) {
      char buf[4096];
      std::size_t n = 0;
      while ((n = fread(buf, 1, sizeof buf, p)) > 0) output.append(buf, n);
      node_status = pclose(p);
    }
    done = true;
  });

  enum class Phase { kLanded, kTakingOff, kHovering, kFlying, kLanding };
  Phase phase = Phase::kLanded;
  int phase_ticks = 0;
  bool ack = false;
  AtParser parser;
  std::optional<Endpoint> client_nav;
  uint32_t sequence = 0;
  int32_t altitude_mm = 0;
  bool saw_config = false, saw_ctrl_ack_reset = false, saw_takeoff = false, saw_land_after_flight = false;
  std::vector<Pcmd> progressive;
  std::vector<Phase> phases = {phase};
  auto set_phase = [&](Phase p) {
    if (p != phase) phases.push_back(p);
    phase = p;
    phase_ticks = 0;
  };
  while (!done) {
    // Commands: wait up to 30 ms, the drone's navdata period here.
    while (auto d = at.receive(milliseconds(30)).value()) {
      for (const ParsedAt& c : parser.feed(d->bytes)) {
        if (const auto* cfg = std::get_if<Config>(&c.command)) {
          saw_config = saw_config || (cfg->key == "general:navdata_demo" && cfg->value == "TRUE");
          ack = true;
        } else if (const auto* ctrl = std::get_if<Ctrl>(&c.command)) {
          if (ctrl->mode == 5) {
            ack = false;
            saw_ctrl_ack_reset = true;
          }
        } else if (const auto* ref = std::get_if<Ref>(&c.command)) {
          if (ref->takeoff && phase == Phase::kLanded) {
            saw_takeoff = true;
            set_phase(Phase::kTakingOff);
          }
          if (!ref->takeoff && (phase == Phase::kHovering || phase == Phase::kFlying)) {
            saw_land_after_flight = !progressive.empty();
            set_phase(Phase::kLanding);
          }
        } else if (const auto* pcmd = std::get_if<Pcmd>(&c.command)) {
          const bool moving = (pcmd->flags & kPcmdProgressive) != 0;
          if (moving) progressive.push_back(*pcmd);
          if (phase == Phase::kHovering && moving) set_phase(Phase::kFlying);
          if (phase == Phase::kFlying && !moving) set_phase(Phase::kHovering);
        }
      }
      if (!d->bytes.empty()) break;
    }
    while (auto w = nav.receive(milliseconds(0)).value()) client_nav = w->from;  // the wake-up's sender
    ++phase_ticks;
    if (phase == Phase::kTakingOff) altitude_mm += 100;
    if (phase == Phase::kLanding) altitude_mm = std::max(0, altitude_mm - 150);
    if (phase == Phase::kTakingOff && phase_ticks > 8) set_phase(Phase::kHovering);
    if (phase == Phase::kLanding && altitude_mm == 0) set_phase(Phase::kLanded);
    if (!client_nav) continue;
    Navdata nd;
    nd.sequence = ++sequence;
    nd.drone_state = static_cast<uint32_t>(DroneStateBit::kNavdataDemo) |
                     (phase == Phase::kLanded ? 0u : static_cast<uint32_t>(DroneStateBit::kFlying)) |
                     (ack ? static_cast<uint32_t>(DroneStateBit::kCommandAck) : 0u);
    NavdataDemo demo;
    const ControlState cs = phase == Phase::kLanded     ? ControlState::kLanded
                            : phase == Phase::kTakingOff ? ControlState::kTakeoff
                            : phase == Phase::kHovering  ? ControlState::kHovering
                            : phase == Phase::kFlying    ? ControlState::kFlying
                                                         : ControlState::kLanding;
    demo.ctrl_state = static_cast<uint32_t>(cs) << 16;
    demo.battery_percent = 90;
    demo.altitude_mm = altitude_mm;
    nd.demo = demo;
    EXPECT_TRUE(nav.send_to(*client_nav, encode_navdata(nd)).ok());  // not ASSERT: the client thread must be joined
  }
  client.join();

  // What its client saw.
  ASSERT_EQ(node_status, 0) << "ar-drone's client did not finish its flight: " << output;
  nlohmann::json last;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) last = nlohmann::json::parse(line);
  ASSERT_TRUE(last.value("done", false)) << output;
  const auto events = last["events"].get<std::vector<std::string>>();
  // stop() and land() go out in the same datagram (REF land before PCMD hover), so the drone goes from
  // flying straight to landing.
  const std::vector<std::string> want = {"takeoff", "hovering", "flying", "landing", "landed"};
  EXPECT_EQ(events, want) << output;
  EXPECT_GT(last["navdata"].get<int>(), 10);
  EXPECT_GE(last["max_altitude_m"].get<double>(), 0.8);
  // What our side saw.
  EXPECT_EQ(parser.stats().malformed, 0u);
  EXPECT_EQ(parser.stats().unknown, 0u);
  EXPECT_EQ(parser.stats().oversized_datagrams, 0u);
  EXPECT_GT(parser.stats().commands, 20u);
  EXPECT_TRUE(saw_config);
  EXPECT_TRUE(saw_ctrl_ack_reset);
  EXPECT_TRUE(saw_takeoff);
  EXPECT_TRUE(saw_land_after_flight);
  ASSERT_FALSE(progressive.empty());
  for (const Pcmd& p : progressive) {
    EXPECT_EQ(p.pitch_fraction, -0.3F);  // front(0.3): nose down
    EXPECT_EQ(p.roll_fraction, 0.0F);
  }
  EXPECT_EQ(phases.back(), Phase::kLanded);
  std::cout << parser.stats().commands << " commands from ar-drone's client (" << parser.stats().stale
            << " stale by sequence number), " << sequence << " navdata packets to it, " << progressive.size()
            << " progressive PCMDs; its events: " << nlohmann::json(events).dump() << "\n";
}

}  // namespace
}  // namespace skytrack::ardrone

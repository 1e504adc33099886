// ArdroneVehicle against a scripted drone over UDP on 127.0.0.1: the scripted side is our own protocol
// code (the AT parser and the navdata encoder, themselves checked against npm ar-drone 0.3.3), the
// clock is a FakeClock stepped by the test, so every time-out is exact and nothing sleeps.
#include <gtest/gtest.h>

#include <numbers>

#include "skytrack/ardrone/vehicle.hpp"

namespace skytrack::ardrone {
namespace {

using std::chrono::milliseconds;

constexpr uint32_t bits(std::initializer_list<DroneStateBit> list) {
  uint32_t v = 0;
  for (DroneStateBit b : list) v |= static_cast<uint32_t>(b);
  return v;
}

// The drone's side: two sockets, what the vehicle sent, navdata on demand.
struct ScriptedDrone {
  UdpSocket at = UdpSocket::open("127.0.0.1", 0).value();
  UdpSocket nav = UdpSocket::open("127.0.0.1", 0).value();
  std::optional<Endpoint> client;  // where navdata goes (the wake-up's sender)
  AtParser parser;
  uint32_t sequence = 0;
  bool wake_up_seen = false;

  // Every AT command that arrived (waiting up to 1 s for the first).
  std::vector<AtCommand> commands(milliseconds first_wait = milliseconds(1000)) {
    std::vector<AtCommand> out;
    milliseconds wait = first_wait;
    while (auto d = at.receive(wait).value()) {
      for (ParsedAt& p : parser.feed(d->bytes)) out.push_back(std::move(p.command));
      wait = milliseconds(50);
    }
    return out;
  }
  void accept_wake_up() {
    auto d = nav.receive(milliseconds(1000)).value();
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->bytes, std::vector<uint8_t>(kNavdataStartBytes.begin(), kNavdataStartBytes.end()));
    client = d->from;
    wake_up_seen = true;
  }
  void send_navdata(uint32_t state, ControlState control, uint32_t battery = 80, float vx_mm_s = 0, int32_t altitude_mm = 0,
                    float psi_mdeg = 0) {
    Navdata nd;
    nd.drone_state = state;
    nd.sequence = ++sequence;
    NavdataDemo d;
    d.ctrl_state = static_cast<uint32_t>(control) << 16;
    d.battery_percent = battery;
    d.theta_mdeg = -2000.0F;  // 2 deg nose down
    d.phi_mdeg = 1000.0F;
    d.psi_mdeg = psi_mdeg;
    d.altitude_mm = altitude_mm;
    d.vx_mm_s = vx_mm_s;
    nd.demo = d;
    const std::vector<uint8_t> bytes = encode_navdata(nd);
    ASSERT_TRUE(nav.send_to(*client, bytes).ok());
  }
};

template <class T>
std::vector<T> only(const std::vector<AtCommand>& cmds) {
  std::vector<T> out;
  for (const AtCommand& c : cmds)
    if (const T* t = std::get_if<T>(&c)) out.push_back(*t);
  return out;
}

class ArdroneVehicleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ArdroneVehicleParams p;
    p.drone_host = "127.0.0.1";
    p.local_host = "127.0.0.1";
    p.at_port = drone.at.local_port();
    p.navdata_port = drone.nav.local_port();
    params = p;
    auto v = ArdroneVehicle::create(p, clock);
    ASSERT_TRUE(v.ok()) << v.error().describe();
    vehicle = std::move(v).value();
    drone.accept_wake_up();
    const auto cmds = drone.commands();
    const auto configs = only<Config>(cmds);
    ASSERT_EQ(configs.size(), 1u);
    EXPECT_EQ(configs[0].key, "general:navdata_demo");
    EXPECT_EQ(configs[0].value, "TRUE");
  }
  // Steps the clock by one resend period and lets the vehicle read (waiting for navdata when asked).
  void step(milliseconds wait = milliseconds(0)) {
    clock.advance(from_seconds(params.resend_period_s));
    ASSERT_TRUE(vehicle->service(wait).ok());
  }

  FakeClock clock{Timestamp{} + from_seconds(100.0)};
  ScriptedDrone drone;
  ArdroneVehicleParams params;
  std::unique_ptr<ArdroneVehicle> vehicle;
};

TEST_F(ArdroneVehicleTest, NavdataBecomesTelemetry) {
  EXPECT_FALSE(vehicle->connected());
  EXPECT_EQ(vehicle->arm(true), onboard::CommandResult::kTimeout);  // nothing heard yet
  drone.send_navdata(bits({DroneStateBit::kNavdataDemo}), ControlState::kLanded, 80, 250.0F, 1200, 90000.0F);
  step(milliseconds(1000));
  onboard::Telemetry t = vehicle->poll_telemetry();
  ASSERT_EQ(t.attitude.size(), 1u);
  EXPECT_NEAR(t.attitude[0].ypr_rad.x(), std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(t.attitude[0].ypr_rad.y(), -2.0 * std::numbers::pi / 180, 1e-9);
  EXPECT_NEAR(t.attitude[0].ypr_rad.z(), 1.0 * std::numbers::pi / 180, 1e-9);
  ASSERT_EQ(t.altitude.size(), 1u);
  EXPECT_EQ(t.altitude[0].source, onboard::AltitudeSample::Source::kRangefinder);
  EXPECT_DOUBLE_EQ(t.altitude[0].altitude_m, 1.2);
  ASSERT_EQ(t.velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(t.velocity[0].v_heading_m_s.x(), 0.25);
  ASSERT_TRUE(t.link.has_value());
  EXPECT_TRUE(t.link->connected);
  EXPECT_EQ(t.link->mode, "landed");
  EXPECT_EQ(vehicle->info().name, "AR.Drone 2.0");
}

TEST_F(ArdroneVehicleTest, TakeOffVelocityWatchdogLand) {
  drone.send_navdata(0, ControlState::kLanded);
  step(milliseconds(1000));
  drone.commands(milliseconds(200));  // the resends so far
  ASSERT_EQ(vehicle->arm(true), onboard::CommandResult::kAccepted);
  auto refs = only<Ref>(drone.commands());
  ASSERT_FALSE(refs.empty());
  EXPECT_TRUE(refs.back().takeoff);
  // Flying, forward set-point of 1 m/s, drone still at rest: pitch forward (negative), progressive.
  drone.send_navdata(bits({DroneStateBit::kFlying}), ControlState::kHovering, 80, 0.0F, 1000);
  step(milliseconds(1000));
  onboard::VelocitySetpoint sp;
  sp.v_m_s = Vec3(1.0, 0.0, 0.0);
  sp.yaw_rate_rad_s = 0.5;
  sp.altitude_m = 1.5;
  ASSERT_TRUE(vehicle->send_velocity(sp).ok());
  step();
  auto pcmds = only<Pcmd>(drone.commands());
  ASSERT_FALSE(pcmds.empty());
  const Pcmd& p = pcmds.back();
  EXPECT_EQ(p.flags, kPcmdProgressive);
  EXPECT_LT(p.pitch_fraction, 0.0F);
  // seed 003 section 3.3.2: kp * e + ki * integral; one 30 ms step of a 1 m/s error.
  EXPECT_NEAR(p.pitch_fraction, -0.222 * 1.0 - 0.204 * 0.030, 1e-6);
  EXPECT_NEAR(p.roll_fraction, 0.0F, 1e-6);
  EXPECT_NEAR(p.yaw_rate_fraction, 0.5 / 1.265, 1e-6);              // eq. 3.8 inverse DC gain
  EXPECT_NEAR(p.vertical_speed_fraction, 0.93 * 0.5 / 0.885, 1e-6); // altitude P, eq. 3.11
  // No new set-point for longer than the watchdog: hover.
  for (int i = 0; i < 20; ++i) {
    if (i % 5 == 0) drone.send_navdata(bits({DroneStateBit::kFlying}), ControlState::kFlying, 80, 300.0F, 1500);
    step(milliseconds(i % 5 == 0 ? 1000 : 0));
  }
  pcmds = only<Pcmd>(drone.commands());
  ASSERT_FALSE(pcmds.empty());
  EXPECT_EQ(pcmds.back().flags, 0u);
  EXPECT_EQ(vehicle->counters().watchdog_hovers, 1u);
  // Land.
  EXPECT_EQ(vehicle->set_mode(onboard::FlightMode::kLand), onboard::CommandResult::kAccepted);
  refs = only<Ref>(drone.commands());
  ASSERT_FALSE(refs.empty());
  EXPECT_FALSE(refs.back().takeoff);
  EXPECT_EQ(vehicle->set_mode(onboard::FlightMode::kReturn), onboard::CommandResult::kUnsupported);
  EXPECT_FALSE(vehicle->send_gimbal({}).ok());
}

TEST_F(ArdroneVehicleTest, EmergencyLowBatteryComWatchdogAndLinkLoss) {
  // Emergency: take-off denied.
  drone.send_navdata(bits({DroneStateBit::kEmergency}), ControlState::kDefault);
  step(milliseconds(1000));
  EXPECT_EQ(vehicle->mode(), "emergency");
  EXPECT_EQ(vehicle->arm(true), onboard::CommandResult::kDenied);
  ASSERT_TRUE(vehicle->toggle_emergency().ok());
  bool toggled = false;
  for (const Ref& r : only<Ref>(drone.commands())) toggled = toggled || r.emergency;
  EXPECT_TRUE(toggled);
  // Flying, then low battery: the link lands by itself and denies another take-off.
  drone.send_navdata(bits({DroneStateBit::kFlying}), ControlState::kFlying);
  step(milliseconds(1000));
  ASSERT_EQ(vehicle->arm(true), onboard::CommandResult::kAccepted);
  drone.commands(milliseconds(200));
  drone.send_navdata(bits({DroneStateBit::kFlying, DroneStateBit::kLowBattery}), ControlState::kFlying, 5);
  step(milliseconds(1000));
  step();
  auto refs = only<Ref>(drone.commands());
  ASSERT_FALSE(refs.empty());
  EXPECT_FALSE(refs.back().takeoff);
  EXPECT_EQ(vehicle->counters().low_battery_landings, 1u);
  EXPECT_EQ(vehicle->arm(true), onboard::CommandResult::kDenied);
  // The drone's communication watchdog: AT*COMWDG goes out.
  drone.send_navdata(bits({DroneStateBit::kComWatchdogProblem}), ControlState::kLanded);
  step(milliseconds(1000));
  step();
  EXPECT_FALSE(only<Comwdg>(drone.commands()).empty());
  // No navdata for over 1 s: link lost, reported once; commands fall back to hover.
  vehicle->poll_telemetry();
  clock.advance(from_seconds(1.1));
  onboard::Telemetry t = vehicle->poll_telemetry();
  ASSERT_TRUE(t.link.has_value());
  EXPECT_FALSE(t.link->connected);
  EXPECT_FALSE(vehicle->connected());
  EXPECT_EQ(vehicle->counters().link_losses, 1u);
  // Garbage on the navdata port is dropped and counted, never a crash.
  ASSERT_TRUE(drone.nav.send_to(*drone.client, std::vector<uint8_t>{1, 2, 3, 4, 5}).ok());
  step(milliseconds(1000));
  EXPECT_EQ(vehicle->navdata_stats().truncated, 1u);
}

TEST_F(ArdroneVehicleTest, NavdataHandshake) {
  // Bootstrap: the drone waits for the navdata mode; the link repeats it.
  drone.send_navdata(bits({DroneStateBit::kNavdataBootstrap}), ControlState::kLanded);
  step(milliseconds(1000));
  auto configs = only<Config>(drone.commands());
  ASSERT_FALSE(configs.empty());
  EXPECT_EQ(configs.back().key, "general:navdata_demo");
  // The drone acknowledges: AT*CTRL=5,0 resets the ACK bit; no more CONFIG.
  drone.send_navdata(bits({DroneStateBit::kCommandAck, DroneStateBit::kNavdataDemo}), ControlState::kLanded);
  step(milliseconds(1000));
  const auto cmds = drone.commands();
  const auto ctrls = only<Ctrl>(cmds);
  ASSERT_FALSE(ctrls.empty());
  EXPECT_EQ(ctrls.back().mode, 5);
  EXPECT_TRUE(only<Config>(cmds).empty());
  drone.send_navdata(bits({DroneStateBit::kNavdataDemo}), ControlState::kLanded);
  step(milliseconds(1000));
  EXPECT_TRUE(only<Ctrl>(drone.commands()).empty());
}

TEST(ArdroneVehicleParams, BadAddressIsRejectedByName) {
  FakeClock clock;
  ArdroneVehicleParams p;
  p.local_host = "not-an-ip";
  auto v = ArdroneVehicle::create(p, clock);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.error().message.find("not-an-ip"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::ardrone

// Our vehicle adapter flying our autopilot emulator, both ends of the protocol in one process on a
// FakeClock: the adapter's commands become the emulated vehicle's motion, and the emulator's PX4 and
// ArduPilot rules (pre-arm check, OFFBOARD only while set-points stream, offboard-loss failsafe,
// GUIDED time-out) hold.
#include <gtest/gtest.h>

#include "skytrack/autopilot/mavlink_vehicle.hpp"
#include "skytrack/autopilot/vehicle_emulator.hpp"
#include "skytrack/mavlink/gen/common.hpp"

namespace skytrack::autopilot {
namespace {

namespace ml = skytrack::mavlink;
using onboard::CommandResult;
using onboard::FlightMode;

// The emulator and a kinematic vehicle (velocity followed at once) behind the adapter's transport.
class EmulatedLink final : public ml::Transport {
 public:
  EmulatedLink(FakeClock& clock, VehicleEmulator& emulator, EmulatedVehicleState& state)
      : clock_(&clock), emu_(&emulator), state_(&state), parser_(ml::Dialect::ardupilotmega()) {}

  Status send(std::span<const uint8_t> bytes) override {
    std::vector<ml::Frame> frames;
    parser_.feed(bytes, frames);
    parser_.flush(frames);
    for (const auto& f : frames) emu_->receive(f, clock_->now());
    return {};
  }
  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    std::vector<uint8_t> out;
    const Timestamp until = clock_->now() + timeout;
    do {
      const Duration dt = std::min<Duration>(std::chrono::milliseconds(10), until - clock_->now());
      advance(dt);
      for (auto& f : emu_->step(clock_->now(), *state_)) out.insert(out.end(), f.begin(), f.end());
    } while (clock_->now() < until);
    return out;
  }
  [[nodiscard]] bool datagrams() const override { return true; }
  [[nodiscard]] uint16_t local_port() const override { return 0; }

  // Time passing with nobody on the companion side (the companion process killed).
  void run_alone(double s) {
    const Timestamp until = clock_->now() + from_seconds(s);
    while (clock_->now() < until) {
      advance(std::chrono::milliseconds(10));
      (void)emu_->step(clock_->now(), *state_);
    }
  }

 private:
  void advance(Duration dt) {
    clock_->advance(dt);
    const auto& c = emu_->command();
    state_->t = clock_->now();
    if (c.kind == EmulatorCommand::Kind::kVelocity) {
      state_->v_ned_m_s = c.v_ned_m_s;
      state_->ypr_rad.x() += c.yaw_rate_rad_s * to_seconds(dt);
    } else {
      state_->v_ned_m_s = Vec3::Zero();
    }
    state_->p_ned_m += state_->v_ned_m_s * to_seconds(dt);
  }

  FakeClock* clock_;
  VehicleEmulator* emu_;
  EmulatedVehicleState* state_;
  ml::Parser parser_;
};

struct Flight {
  FakeClock clock{Timestamp::from_seconds(10.0)};
  VehicleEmulator emulator;
  EmulatedVehicleState state;
  EmulatedLink* link = nullptr;
  std::unique_ptr<MavlinkVehicle> vehicle;

  explicit Flight(Autopilot personality) : emulator(EmulatorParams{personality}) {
    state.p_ned_m = Vec3(0, 0, -5);  // hovering at 5 m
    auto t = std::make_unique<EmulatedLink>(clock, emulator, state);
    link = t.get();
    auto v = MavlinkVehicle::create({}, std::move(t), clock);
    EXPECT_TRUE(v.ok());
    vehicle = std::move(v.value());
  }
  void fly(const Vec3& v_heading, double seconds) {
    const Timestamp until = clock.now() + from_seconds(seconds);
    while (clock.now() < until) {
      onboard::VelocitySetpoint sp;
      sp.t = clock.now();
      sp.v_m_s = v_heading;
      ASSERT_TRUE(vehicle->send_velocity(sp).ok());
      ASSERT_TRUE(vehicle->service(std::chrono::milliseconds(100)).ok());  // the runner's 10 Hz
    }
  }
};

TEST(VehicleEmulator, OurAdapterFliesTheEmulatedPx4InOffboard) {
  Flight f(Autopilot::kPx4);
  ASSERT_TRUE(f.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_EQ(f.vehicle->autopilot(), Autopilot::kPx4);
  ASSERT_EQ(f.vehicle->arm(true), CommandResult::kAccepted);
  EXPECT_TRUE(f.emulator.armed());
  ASSERT_EQ(f.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  EXPECT_EQ(f.emulator.mode(), "OFFBOARD");
  const Vec3 start = f.state.p_ned_m;
  f.fly(Vec3(1.0, 0.0, 0.0), 3.0);  // 1 m/s forward, heading north
  EXPECT_NEAR(f.state.p_ned_m.x() - start.x(), 3.0, 0.3);
  EXPECT_NEAR(f.state.p_ned_m.y() - start.y(), 0.0, 1e-6);
  // The adapter sees the telemetry it asked for.
  const auto t = f.vehicle->poll_telemetry();
  EXPECT_FALSE(t.position.empty());
  EXPECT_FALSE(t.attitude.empty());
}

TEST(VehicleEmulator, Px4RefusesOffboardWithoutSetpointsAndArmingWithoutPosition) {
  Flight f(Autopilot::kPx4);
  f.state.position_valid = false;
  ASSERT_TRUE(f.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_EQ(f.vehicle->arm(true), CommandResult::kDenied);
  f.state.position_valid = true;
  ASSERT_TRUE(f.vehicle->service(std::chrono::milliseconds(20)).ok());
  ASSERT_EQ(f.vehicle->arm(true), CommandResult::kAccepted);
  // A raw DO_SET_MODE to OFFBOARD with no set-point stream (the adapter's set_mode streams first).
  const auto custom = *custom_mode_for(Autopilot::kPx4, FlightMode::kGuided);
  const auto p = set_mode_params(Autopilot::kPx4, custom);
  EXPECT_EQ(f.vehicle->command(ml::MAV_CMD_DO_SET_MODE, 1.0F, p.param2, p.param3), CommandResult::kDenied);
  EXPECT_NE(f.emulator.mode(), "OFFBOARD");
}

TEST(VehicleEmulator, KillingTheCompanionMakesPx4HoldNotFlyAway) {
  Flight f(Autopilot::kPx4);
  ASSERT_TRUE(f.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(f.vehicle->arm(true), CommandResult::kAccepted);
  ASSERT_EQ(f.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  f.fly(Vec3(2.0, 0.0, 0.0), 1.0);
  ASSERT_EQ(f.emulator.command().kind, EmulatorCommand::Kind::kVelocity);
  // The companion dies: nothing more arrives.
  f.link->run_alone(0.8);
  EXPECT_EQ(f.emulator.mode(), "OFFBOARD");  // within COM_OF_LOSS_T
  f.link->run_alone(0.5);
  EXPECT_EQ(f.emulator.mode(), "AUTO.LOITER");
  EXPECT_EQ(f.emulator.command().kind, EmulatorCommand::Kind::kHold);
  const Vec3 held = f.state.p_ned_m;
  f.link->run_alone(5.0);
  EXPECT_NEAR((f.state.p_ned_m - held).norm(), 0.0, 1e-9);
  EXPECT_EQ(f.emulator.failsafes(), 1);
}

TEST(VehicleEmulator, ArduPilotGuidedVelocityTimesOutAfterThreeSeconds) {
  Flight f(Autopilot::kArduPilot);
  ASSERT_TRUE(f.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_EQ(f.vehicle->autopilot(), Autopilot::kArduPilot);
  ASSERT_EQ(f.vehicle->arm(true), CommandResult::kAccepted);
  ASSERT_EQ(f.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  EXPECT_EQ(f.emulator.mode(), "GUIDED");
  f.fly(Vec3(0.0, 1.0, 0.0), 1.0);  // right, heading north: east
  EXPECT_GT(f.state.p_ned_m.y(), 0.8);
  f.link->run_alone(2.5);
  EXPECT_EQ(f.emulator.command().kind, EmulatorCommand::Kind::kVelocity);
  f.link->run_alone(1.0);
  EXPECT_EQ(f.emulator.command().kind, EmulatorCommand::Kind::kHold);
  EXPECT_EQ(f.emulator.mode(), "GUIDED");  // ArduCopter stays in GUIDED and stops
}

TEST(VehicleEmulator, ReleaseOnSignalPutsTheVehicleInHold) {
  Flight f(Autopilot::kPx4);
  ASSERT_TRUE(f.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(f.vehicle->arm(true), CommandResult::kAccepted);
  ASSERT_EQ(f.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  f.fly(Vec3(1.0, 0.0, 0.0), 0.5);
  EXPECT_EQ(f.vehicle->release(), CommandResult::kAccepted);
  EXPECT_EQ(f.emulator.mode(), "AUTO.LOITER");
  EXPECT_EQ(f.emulator.failsafes(), 0);  // a clean hand-back, not a failsafe
}

}  // namespace
}  // namespace skytrack::autopilot

// The MAVLink vehicle adapter against a scripted autopilot: discovery, telemetry, the command state
// machine, set-point streaming, and each safety rule.
#include <gtest/gtest.h>

#include <cmath>

#include "scripted_autopilot.hpp"
#include "skytrack/autopilot/mavlink_vehicle.hpp"
#include "skytrack/autopilot/modes.hpp"

namespace skytrack::autopilot {
namespace {

using testing::kNoAnswer;
using testing::ScriptedAutopilot;
using onboard::CommandResult;
using onboard::FlightMode;

struct Rig {
  FakeClock clock{Timestamp::from_seconds(100.0)};
  ScriptedAutopilot::State state;
  ScriptedAutopilot* autopilot = nullptr;
  std::unique_ptr<MavlinkVehicle> vehicle;

  explicit Rig(MavlinkVehicleParams params = {}, bool px4 = true) {
    state.px4 = px4;
    auto t = std::make_unique<ScriptedAutopilot>(clock, state);
    autopilot = t.get();
    auto v = MavlinkVehicle::create(params, std::move(t), clock);
    EXPECT_TRUE(v.ok());
    vehicle = std::move(*v);
  }
  // Lets `s` seconds pass in steps of 10 ms, servicing the link.
  void run_for(double s) {
    const Timestamp until = clock.now() + from_seconds(s);
    while (clock.now() < until) ASSERT_TRUE(vehicle->service(std::chrono::milliseconds(10)).ok());
  }
  template <class M>
  std::vector<M> sent() const {
    std::vector<M> out;
    for (const auto& f : state.received)
      if (f.msgid == M::kId) out.push_back(f.as<M>());
    return out;
  }
  std::vector<mavlink::CommandLong> commands(uint16_t id) const {
    std::vector<mavlink::CommandLong> out;
    for (const auto& c : sent<mavlink::CommandLong>())
      if (c.command == id) out.push_back(c);
    return out;
  }
};

onboard::VelocitySetpoint forward(double v, Timestamp t) {
  onboard::VelocitySetpoint sp;
  sp.t = t;
  sp.v_m_s = Vec3(v, 0, 0);
  sp.frame = onboard::VelocityFrame::kHeading;
  return sp;
}

TEST(AutopilotModes, Px4AndArduPilotNumbers) {
  EXPECT_EQ(custom_mode_for(Autopilot::kPx4, FlightMode::kGuided), 6U << 16);
  EXPECT_EQ(custom_mode_for(Autopilot::kPx4, FlightMode::kHold), (4U << 16) | (3U << 24));
  EXPECT_EQ(mode_name(Autopilot::kPx4, (4U << 16) | (3U << 24)), "AUTO.LOITER");
  EXPECT_EQ(mode_name(Autopilot::kPx4, 6U << 16), "OFFBOARD");
  EXPECT_EQ(custom_mode_for(Autopilot::kArduPilot, FlightMode::kGuided), 4U);
  EXPECT_EQ(mode_name(Autopilot::kArduPilot, 5), "LOITER");
  const auto p = set_mode_params(Autopilot::kPx4, (4U << 16) | (3U << 24));
  EXPECT_EQ(p.param2, 4.0F);
  EXPECT_EQ(p.param3, 3.0F);
  EXPECT_FALSE(custom_mode_for(Autopilot::kUnknown, FlightMode::kGuided).has_value());
}

TEST(MavlinkVehicle, FindsTheAutopilotAndRequestsItsTelemetry) {
  Rig rig;
  // A ground station's heartbeat first: not an autopilot, ignored.
  mavlink::Heartbeat gcs;
  gcs.type = mavlink::MAV_TYPE_GCS;
  gcs.autopilot = mavlink::MAV_AUTOPILOT_INVALID;
  rig.autopilot->emit(gcs, 255, 190);
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  rig.run_for(0.1);
  EXPECT_EQ(rig.vehicle->autopilot(), Autopilot::kPx4);
  EXPECT_EQ(rig.vehicle->mode(), "POSCTL");
  EXPECT_GE(rig.vehicle->counters().foreign, 1U);
  const auto requests = rig.commands(mavlink::MAV_CMD_SET_MESSAGE_INTERVAL);
  std::vector<uint32_t> ids;
  for (const auto& c : requests) ids.push_back(static_cast<uint32_t>(c.param1));
  for (uint32_t id : {mavlink::AttitudeQuaternion::kId, mavlink::LocalPositionNed::kId, mavlink::GlobalPositionInt::kId,
                      mavlink::HomePosition::kId, mavlink::ExtendedSysState::kId, mavlink::SysStatus::kId})
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  // Our own heartbeat goes out at 1 Hz as an onboard controller.
  rig.run_for(3.0);
  const auto beats = rig.sent<mavlink::Heartbeat>();
  EXPECT_GE(beats.size(), 3U);
  EXPECT_EQ(beats.front().type, mavlink::MAV_TYPE_ONBOARD_CONTROLLER);
}

TEST(MavlinkVehicle, TelemetryIsDatedByTheAutopilotsClock) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  (void)rig.vehicle->poll_telemetry();
  // Boot time 5.000 s arrives at our 100.5 s (first sample: offset 95.5 s), a later one 20 ms late.
  rig.clock.set(Timestamp::from_seconds(100.5));
  mavlink::AttitudeQuaternion a;
  a.time_boot_ms = 5000;
  const double yaw = 0.5;
  a.q1 = static_cast<float>(std::cos(yaw / 2));
  a.q4 = static_cast<float>(std::sin(yaw / 2));
  rig.autopilot->emit(a);
  ASSERT_TRUE(rig.vehicle->service().ok());
  rig.clock.set(Timestamp::from_seconds(100.62));
  a.time_boot_ms = 5100;
  rig.autopilot->emit(a);
  mavlink::LocalPositionNed p;
  p.time_boot_ms = 5100;
  p.z = -7.5F;
  rig.autopilot->emit(p);
  ASSERT_TRUE(rig.vehicle->service().ok());
  ASSERT_TRUE(rig.vehicle->service().ok());
  const auto t = rig.vehicle->poll_telemetry();
  ASSERT_EQ(t.attitude.size(), 2U);
  EXPECT_NEAR(t.attitude[0].t.seconds(), 100.5, 1e-9);
  EXPECT_NEAR(t.attitude[1].t.seconds(), 100.6, 1e-9);  // measured at 5.1 s boot time, not at arrival
  EXPECT_NEAR(t.attitude[1].ypr_rad.x(), yaw, 1e-6);
  ASSERT_EQ(t.altitude.size(), 1U);
  EXPECT_NEAR(t.altitude[0].altitude_m, 7.5, 1e-6);
  // Each heartbeat brings the link's state.
  rig.run_for(1.0);
  const auto later = rig.vehicle->poll_telemetry();
  ASSERT_TRUE(later.link.has_value());
  EXPECT_TRUE(later.link->connected);
  EXPECT_EQ(later.link->mode, "POSCTL");
}

TEST(MavlinkVehicle, NothingIsCommandedBeforeTheOperatorArms) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_TRUE(rig.vehicle->send_velocity(forward(1.0, rig.clock.now())).ok());
  rig.run_for(1.0);
  EXPECT_TRUE(rig.sent<mavlink::SetPositionTargetLocalNed>().empty());
  EXPECT_EQ(rig.vehicle->counters().setpoints_gated, 1U);
  EXPECT_EQ(rig.vehicle->set_mode(FlightMode::kGuided), CommandResult::kDenied);
  EXPECT_TRUE(rig.commands(mavlink::MAV_CMD_DO_SET_MODE).empty());

  EXPECT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  EXPECT_TRUE(rig.vehicle->commanding_enabled());
  ASSERT_TRUE(rig.vehicle->send_velocity(forward(1.0, rig.clock.now())).ok());
  EXPECT_FALSE(rig.sent<mavlink::SetPositionTargetLocalNed>().empty());
}

TEST(MavlinkVehicle, AVehicleAlreadyArmedInItsGuidedModeIsOursWithoutArming) {
  Rig rig;
  rig.state.armed = true;
  rig.state.custom_mode = 6U << 16;  // OFFBOARD
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  EXPECT_TRUE(rig.vehicle->commanding_enabled());
}

TEST(MavlinkVehicle, CommandsAreAcknowledgedRetriedAndTimedOut) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  rig.run_for(0.1);
  // Denied.
  rig.state.answers[mavlink::MAV_CMD_COMPONENT_ARM_DISARM] = {mavlink::MAV_RESULT_DENIED};
  EXPECT_EQ(rig.vehicle->arm(true), CommandResult::kDenied);
  EXPECT_FALSE(rig.vehicle->commanding_enabled());
  // The first ACK lost: the retry (confirmation 1) is accepted.
  rig.state.answers[mavlink::MAV_CMD_COMPONENT_ARM_DISARM] = {kNoAnswer, mavlink::MAV_RESULT_ACCEPTED};
  const std::size_t before = rig.commands(mavlink::MAV_CMD_COMPONENT_ARM_DISARM).size();
  EXPECT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  const auto arms = rig.commands(mavlink::MAV_CMD_COMPONENT_ARM_DISARM);
  ASSERT_EQ(arms.size(), before + 2);
  EXPECT_EQ(arms.back().confirmation, 1);
  // In progress, then accepted.
  rig.state.answers[mavlink::MAV_CMD_DO_SET_MODE] = {mavlink::MAV_RESULT_IN_PROGRESS};
  EXPECT_EQ(rig.vehicle->set_mode(FlightMode::kHold), CommandResult::kAccepted);
  // Never answered: 1 + 3 attempts of 1 s each, then a time-out.
  rig.state.answers[mavlink::MAV_CMD_DO_SET_MODE] = {kNoAnswer, kNoAnswer, kNoAnswer, kNoAnswer};
  const Timestamp t0 = rig.clock.now();
  EXPECT_EQ(rig.vehicle->set_mode(FlightMode::kLand), CommandResult::kTimeout);
  EXPECT_NEAR(to_seconds(rig.clock.now() - t0), 4.0, 0.1);
  // Unsupported.
  rig.state.answers[mavlink::MAV_CMD_DO_SET_MODE] = {mavlink::MAV_RESULT_UNSUPPORTED};
  EXPECT_EQ(rig.vehicle->set_mode(FlightMode::kReturn), CommandResult::kUnsupported);
}

TEST(MavlinkVehicle, Px4OffboardIsEnteredWhileSetpointsStream) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  ASSERT_EQ(rig.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
  EXPECT_EQ(rig.state.custom_mode, 6U << 16);
  // Set-points went out before the mode request.
  std::size_t first_sp = 0;
  std::size_t mode_cmd = 0;
  for (std::size_t k = 0; k < rig.state.received.size(); ++k) {
    const auto& f = rig.state.received[k];
    if (f.msgid == mavlink::SetPositionTargetLocalNed::kId && first_sp == 0) first_sp = k;
    if (f.msgid == mavlink::CommandLong::kId && f.as<mavlink::CommandLong>().command == mavlink::MAV_CMD_DO_SET_MODE) mode_cmd = k;
  }
  EXPECT_GT(first_sp, 0U);
  EXPECT_LT(first_sp, mode_cmd);
  rig.run_for(1.1);  // the next heartbeat reports the mode
  EXPECT_EQ(rig.vehicle->mode(), "OFFBOARD");
}

TEST(MavlinkVehicle, SetpointsStreamAt20HzInNedWithTheVelocityMask) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  // Heading 90 deg (east): forward is +E in NED.
  mavlink::AttitudeQuaternion a;
  a.time_boot_ms = 1000;
  a.q1 = static_cast<float>(std::cos(M_PI / 4));
  a.q4 = static_cast<float>(std::sin(M_PI / 4));
  rig.autopilot->emit(a);
  rig.run_for(0.05);
  rig.state.received.clear();
  // The runner sends at 10 Hz; the adapter keeps the stream at >= 20 Hz.
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(rig.vehicle->send_velocity(forward(2.0, rig.clock.now())).ok());
    rig.run_for(0.1);
  }
  const auto sps = rig.sent<mavlink::SetPositionTargetLocalNed>();
  EXPECT_GE(sps.size(), 20U);
  for (const auto& sp : sps) {
    EXPECT_EQ(sp.type_mask, 0x05C7);
    EXPECT_EQ(sp.coordinate_frame, mavlink::MAV_FRAME_LOCAL_NED);
    EXPECT_NEAR(sp.vx, 0.0, 1e-5);
    EXPECT_NEAR(sp.vy, 2.0, 1e-5);
  }
}

TEST(MavlinkVehicle, AStalledPipelineStopsTheVehicle) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  ASSERT_TRUE(rig.vehicle->send_velocity(forward(2.0, rig.clock.now())).ok());
  rig.run_for(0.4);
  ASSERT_NEAR(rig.sent<mavlink::SetPositionTargetLocalNed>().back().vx, 2.0, 1e-5);
  rig.run_for(0.3);  // 0.7 s since the last set-point: more than the 0.5 s watchdog
  const auto last = rig.sent<mavlink::SetPositionTargetLocalNed>().back();
  EXPECT_EQ(last.vx, 0.0F);
  EXPECT_EQ(last.vy, 0.0F);
  EXPECT_GT(rig.vehicle->counters().watchdog_stops, 0U);
}

TEST(MavlinkVehicle, ALostAutopilotIsNoLongerCommanded) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  (void)rig.vehicle->poll_telemetry();
  rig.state.silent = true;
  for (int k = 0; k < 40; ++k) {  // the runner keeps sending for 4 s
    ASSERT_TRUE(rig.vehicle->send_velocity(forward(1.0, rig.clock.now())).ok());
    rig.run_for(0.1);
  }
  EXPECT_FALSE(rig.vehicle->connected());
  EXPECT_EQ(rig.vehicle->counters().heartbeat_losses, 1U);
  const auto t = rig.vehicle->poll_telemetry();
  ASSERT_TRUE(t.link.has_value());
  EXPECT_FALSE(t.link->connected);
  rig.state.received.clear();
  ASSERT_TRUE(rig.vehicle->send_velocity(forward(1.0, rig.clock.now())).ok());
  rig.run_for(0.5);
  EXPECT_TRUE(rig.sent<mavlink::SetPositionTargetLocalNed>().empty());
  EXPECT_EQ(rig.vehicle->arm(false), CommandResult::kFailed);
  // Heard again: commanding resumes.
  rig.state.silent = false;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_TRUE(rig.vehicle->send_velocity(forward(1.0, rig.clock.now())).ok());
  EXPECT_FALSE(rig.sent<mavlink::SetPositionTargetLocalNed>().empty());
}

TEST(MavlinkVehicle, TheGeofenceClampsSetpoints) {
  MavlinkVehicleParams params;
  params.max_distance_m = 50.0;
  params.min_altitude_m = 2.0;
  Rig rig(params);
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  mavlink::LocalPositionNed p;
  p.time_boot_ms = 1000;
  p.x = 50.5F;  // north of home, on the fence
  p.z = -1.5F;  // 1.5 m: below the minimum height
  rig.autopilot->emit(p);
  rig.run_for(0.05);
  onboard::VelocitySetpoint sp;
  sp.t = rig.clock.now();
  sp.frame = onboard::VelocityFrame::kWorldNed;
  sp.v_m_s = Vec3(2.0, 1.0, 0.5);  // outwards, sideways, down
  ASSERT_TRUE(rig.vehicle->send_velocity(sp).ok());
  const auto last = rig.sent<mavlink::SetPositionTargetLocalNed>().back();
  EXPECT_NEAR(last.vx, 0.0, 1e-6);  // no further out
  EXPECT_NEAR(last.vy, 1.0, 1e-6);  // along the fence is fine
  EXPECT_NEAR(last.vz, 0.0, 1e-6);  // no lower
  EXPECT_GT(rig.vehicle->counters().geofence_clamps, 0U);
  // Inwards and up pass.
  sp.v_m_s = Vec3(-2.0, 0.0, -0.5);
  ASSERT_TRUE(rig.vehicle->send_velocity(sp).ok());
  const auto in = rig.sent<mavlink::SetPositionTargetLocalNed>().back();
  EXPECT_NEAR(in.vx, -2.0, 1e-6);
  EXPECT_NEAR(in.vz, -0.5, 1e-6);
}

TEST(MavlinkVehicle, ReleaseLeavesGuidedForHold) {
  for (bool px4 : {true, false}) {
    Rig rig({}, px4);
    ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
    ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
    ASSERT_EQ(rig.vehicle->set_mode(FlightMode::kGuided), CommandResult::kAccepted);
    EXPECT_EQ(rig.vehicle->release(), CommandResult::kAccepted);
    EXPECT_FALSE(rig.vehicle->commanding_enabled());
    rig.run_for(1.2);
    EXPECT_EQ(rig.vehicle->mode(), px4 ? "AUTO.LOITER" : "LOITER");
    // Nothing is streamed any more.
    rig.state.received.clear();
    rig.run_for(0.5);
    EXPECT_TRUE(rig.sent<mavlink::SetPositionTargetLocalNed>().empty());
  }
}

TEST(MavlinkVehicle, TheGimbalGoesThroughTheGimbalManagerOrTheMountCommand) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  onboard::GimbalSetpoint g;
  g.t = rig.clock.now();
  g.pitch_rate_rad_s = -0.2;
  g.yaw_rate_rad_s = 0.1;
  // No gimbal manager heard: DO_MOUNT_CONTROL with the integrated angles, in degrees.
  ASSERT_TRUE(rig.vehicle->send_gimbal(g).ok());
  const auto mounts = rig.commands(mavlink::MAV_CMD_DO_MOUNT_CONTROL);
  ASSERT_EQ(mounts.size(), 1U);
  EXPECT_NEAR(mounts[0].param1, -0.2 / 20.0 * 180.0 / M_PI, 1e-4);
  EXPECT_TRUE(rig.sent<mavlink::GimbalManagerSetPitchyaw>().empty());
  // A gimbal manager announces itself: the gimbal protocol v2, rates with NaN angles.
  mavlink::GimbalManagerStatus status;
  rig.autopilot->emit(status);
  rig.run_for(0.05);
  ASSERT_TRUE(rig.vehicle->send_gimbal(g).ok());
  const auto v2 = rig.sent<mavlink::GimbalManagerSetPitchyaw>();
  ASSERT_EQ(v2.size(), 1U);
  EXPECT_TRUE(std::isnan(v2[0].pitch));
  EXPECT_NEAR(v2[0].pitch_rate, -0.2, 1e-6);
  EXPECT_NEAR(v2[0].yaw_rate, 0.1, 1e-6);
  g.pitch_rad = -0.5;
  ASSERT_TRUE(rig.vehicle->send_gimbal(g).ok());
  const auto angle = rig.sent<mavlink::GimbalManagerSetPitchyaw>().back();
  EXPECT_NEAR(angle.pitch, -0.5, 1e-6);
  EXPECT_TRUE(std::isnan(angle.pitch_rate));
}

TEST(MavlinkVehicle, TheTargetGoesOutAsFollowTargetPlacedFromHome) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  ASSERT_EQ(rig.vehicle->arm(true), CommandResult::kAccepted);
  mavlink::HomePosition home;
  home.latitude = 473977420;
  home.longitude = 85455940;
  home.altitude = 488000;
  rig.autopilot->emit(home);
  rig.run_for(0.05);
  ASSERT_TRUE(rig.vehicle->send_target(rig.clock.now(), Vec3(111.32, 0.0, 0.0), Vec3(1.0, 0.5, 0.0)).ok());
  const auto ft = rig.sent<mavlink::FollowTarget>();
  ASSERT_EQ(ft.size(), 1U);
  EXPECT_NEAR((ft[0].lat - home.latitude) * 1e-7, 111.32 / 6378137.0 * 180.0 / M_PI, 1e-6);  // ~0.001 deg north
  EXPECT_EQ(ft[0].lon, home.longitude);
  EXPECT_NEAR(ft[0].alt, 488.0, 1e-3);
  EXPECT_NEAR(ft[0].vel[0], 1.0, 1e-6);
  EXPECT_EQ(ft[0].est_capabilities, 3);
}

TEST(MavlinkVehicle, AGroundStationsTrackRectangleIsTakenAndAnsweredInTwoSteps) {
  Rig rig;
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  mavlink::CommandLong c;
  c.target_system = 1;
  c.target_component = 191;
  c.command = mavlink::MAV_CMD_CAMERA_TRACK_RECTANGLE;
  c.param1 = 0.25F;
  c.param2 = 0.5F;
  c.param3 = 0.5F;
  c.param4 = 0.75F;
  rig.autopilot->emit(c, 255, 190);  // from a ground station: another system, not ignored for this
  rig.run_for(0.05);
  auto r = rig.vehicle->take_track_request();
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->stop);
  EXPECT_FLOAT_EQ(static_cast<float>(r->x0), 0.25F);
  EXPECT_FLOAT_EQ(static_cast<float>(r->y1), 0.75F);
  EXPECT_EQ(r->from_sysid, 255);
  EXPECT_FALSE(rig.vehicle->take_track_request().has_value());  // taken once
  auto acks = rig.sent<mavlink::CommandAck>();
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].result, mavlink::MAV_RESULT_IN_PROGRESS);
  EXPECT_EQ(acks[0].target_system, 255);
  ASSERT_TRUE(rig.vehicle->answer_track_request(*r, mavlink::MAV_RESULT_ACCEPTED).ok());
  acks = rig.sent<mavlink::CommandAck>();
  ASSERT_EQ(acks.size(), 2U);
  EXPECT_EQ(acks[1].result, mavlink::MAV_RESULT_ACCEPTED);
  EXPECT_EQ(acks[1].command, mavlink::MAV_CMD_CAMERA_TRACK_RECTANGLE);

  // A rectangle that is not inside the image is denied at once and never handed on.
  c.param3 = 1.5F;
  rig.autopilot->emit(c, 255, 190);
  rig.run_for(0.05);
  EXPECT_FALSE(rig.vehicle->take_track_request().has_value());
  acks = rig.sent<mavlink::CommandAck>();
  EXPECT_EQ(acks.back().result, mavlink::MAV_RESULT_DENIED);
  EXPECT_EQ(rig.vehicle->counters().track_requests_denied, 1U);
  // One addressed to another component is not ours.
  c.param3 = 0.5F;
  c.target_component = 100;
  rig.autopilot->emit(c, 255, 190);
  rig.run_for(0.05);
  EXPECT_FALSE(rig.vehicle->take_track_request().has_value());
}

TEST(MavlinkVehicle, EveryFrameSentAndReceivedReachesTheLogger) {
  Rig rig;
  int sent = 0, received = 0;
  rig.vehicle->set_frame_logger([&](bool outgoing, std::span<const uint8_t> frame) {
    ASSERT_FALSE(frame.empty());
    EXPECT_EQ(frame[0], 0xFD);  // whole MAVLink 2 frames
    (outgoing ? sent : received)++;
  });
  ASSERT_TRUE(rig.vehicle->wait_for_autopilot(std::chrono::seconds(3)));
  rig.run_for(2.0);
  EXPECT_EQ(static_cast<uint64_t>(sent), rig.vehicle->counters().sent);
  EXPECT_GE(received, 2);
}

TEST(MavlinkVehicle, InvalidLimitsAreRefused) {
  MavlinkVehicleParams params;
  params.min_altitude_m = 10.0;
  params.max_altitude_m = 5.0;
  FakeClock clock;
  ScriptedAutopilot::State state;
  auto v = MavlinkVehicle::create(params, std::make_unique<ScriptedAutopilot>(clock, state), clock);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.error().message.find("min_altitude_m"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::autopilot

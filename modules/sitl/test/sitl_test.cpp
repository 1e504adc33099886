// The simulator as a MAVLink vehicle, flown by our own MavlinkVehicle over UDP loopback in real time.
#include "skytrack/sitl/sitl.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "skytrack/autopilot/mavlink_vehicle.hpp"

namespace skytrack::sitl {
namespace {

TEST(Sitl, ACompanionArmsSwitchesToOffboardFliesAndItsDeathMakesTheVehicleHold) {
  sim::Scenario sc;
  sc.duration_s = 6.0;
  sc.camera.render = false;  // the control link alone
  auto companion_transport = mavlink::open_transport("udp://127.0.0.1:0");
  ASSERT_TRUE(companion_transport.ok()) << companion_transport.error().message;
  const uint16_t port = (*companion_transport)->local_port();
  auto sim_transport = mavlink::open_transport("udpout://127.0.0.1:" + std::to_string(port));
  ASSERT_TRUE(sim_transport.ok());
  SitlParams p;
  auto session = SitlSession::create(sc, 7, p, std::move(*sim_transport), nullptr);
  ASSERT_TRUE(session.ok()) << session.error().message;
  Result<SitlResult> result = make_error(ErrorCode::kInternal, "not run");
  std::thread sim_thread([&] { result = (*session)->run(); });

  const SteadyClock clock;
  std::vector<onboard::AttitudeSample> attitude;
  std::vector<onboard::PositionSample> positions;
  Timestamp t_loop_end;
  {
    auto vehicle = autopilot::MavlinkVehicle::create({}, std::move(*companion_transport), clock);
    ASSERT_TRUE(vehicle.ok());
    autopilot::MavlinkVehicle& v = **vehicle;
    ASSERT_TRUE(v.wait_for_autopilot(from_seconds(3.0)));
    EXPECT_EQ(v.autopilot(), autopilot::Autopilot::kPx4);
    EXPECT_EQ(v.arm(true), onboard::CommandResult::kAccepted);
    EXPECT_EQ(v.set_mode(onboard::FlightMode::kGuided), onboard::CommandResult::kAccepted);
    const Timestamp t0 = clock.now();
    while (clock.now() - t0 < from_seconds(2.0)) {
      onboard::VelocitySetpoint s;
      s.t = clock.now();
      s.frame = onboard::VelocityFrame::kWorldNed;
      s.v_m_s = Vec3(1.0, 0.0, 0.0);
      s.yaw_rate_rad_s = 0.3;
      s.altitude_m = sc.vehicle.initial.altitude_m;
      ASSERT_TRUE(v.send_velocity(s).ok());
      ASSERT_TRUE(v.service(std::chrono::milliseconds(20)).ok());
      const onboard::Telemetry tm = v.poll_telemetry();
      for (const auto& a : tm.attitude) {
        if (!attitude.empty()) EXPECT_GT(a.t, attitude.back().t);
        attitude.push_back(a);
      }
      for (const auto& p : tm.position) positions.push_back(p);
    }
    t_loop_end = clock.now();
    EXPECT_TRUE(v.connected());
    EXPECT_GT(v.counters().setpoints_sent, 20u);
  }  // the companion dies here: nothing more is sent
  sim_thread.join();
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SitlResult& r = *result;
  ASSERT_GT(r.control.size(), 20u);
  const auto& first = r.control.front();
  const auto& last = r.control.back();
  // It flew north (about 1 m/s for 2 s, less the acceleration) ...
  EXPECT_GT(last.p_world_uav_m.x() - first.p_world_uav_m.x(), 0.8);
  EXPECT_LT(std::abs(last.p_world_uav_m.y() - first.p_world_uav_m.y()), 0.5);
  // ... and, once the set-points stopped, PX4's offboard-loss failsafe made it hold: no speed at the end.
  EXPECT_GE(r.stats.failsafes, 1);
  EXPECT_LT(last.v_world_uav_m_s.norm(), 0.2);
  EXPECT_TRUE(r.stats.armed);
  EXPECT_TRUE(r.stats.companion_heard);
  EXPECT_GT(r.stats.frames_rx, 20);
  // The telemetry the companion got is the vehicle's: it turned at the commanded rate and flew north.
  ASSERT_GT(attitude.size(), 40u);
  ASSERT_GT(positions.size(), 40u);
  const double turned = attitude.back().ypr_rad.x() - attitude.front().ypr_rad.x();
  EXPECT_GT(turned, 0.3);
  EXPECT_GT(positions.back().p_world_m.x() - positions.front().p_world_m.x(), 0.5);
  // Stamped on our clock within the link's delay of when they were measured.
  EXPECT_LT((t_loop_end - attitude.back().t).count() * 1e-9, 0.5);
}

}  // namespace
}  // namespace skytrack::sitl

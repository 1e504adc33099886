// The onboard runner against scripted sources: its control schedule, the vehicle state each frame is
// matched to, what it sends before and after the selection, and how it takes bad frames.
#include "skytrack/onboard/runner.hpp"

#include <gtest/gtest.h>

#include "fakes.hpp"

namespace skytrack::onboard {
namespace {

using testing::ScriptedCamera;
using testing::ScriptedVehicle;
using testing::SquareTracker;

cv::Rect centre_box(double) { return cv::Rect(300, 160, 40, 40); }

// Records what the observers see.
struct Recorder final : RunnerObserver {
  struct Frame {
    int64_t index;
    double t_capture_s, t_now_s;
    bool has_nav, selected_now, has_output;
    double nav_yaw_rad = 0.0, nav_t_s = 0.0;
  };
  std::vector<Frame> frames;
  std::vector<ControlEvent> control;
  std::vector<bool> control_active;
  int errors = 0, finishes = 0, telemetry = 0;
  void on_telemetry(Timestamp, const Telemetry&) override { ++telemetry; }
  void on_frame(const FrameEvent& e) override {
    Frame f{e.frame->index, e.frame->t_capture.seconds(), e.t_now.seconds(), e.nav_capture != nullptr, e.selected_now,
            e.output != nullptr};
    if (e.nav_capture) {
      f.nav_yaw_rad = e.nav_capture->yaw_rad();
      f.nav_t_s = e.nav_capture->t.seconds();
    }
    frames.push_back(f);
  }
  void on_frame_error(Timestamp, const Error&) override { ++errors; }
  void on_control(const ControlEvent& e) override {
    control.push_back(e);  // its pointers are only valid during the call: copies below
    control.back().output = nullptr;
    control.back().nav = nullptr;
    control_active.push_back(e.output != nullptr);
    outputs.push_back(e.output ? std::optional<pipeline::ControlOutput>(*e.output) : std::nullopt);
    navs.push_back(e.nav ? std::optional<pipeline::NavState>(*e.nav) : std::nullopt);
  }
  std::vector<std::optional<pipeline::ControlOutput>> outputs;
  std::vector<std::optional<pipeline::NavState>> navs;
  void on_finish(const RunnerStats&) override { ++finishes; }
};

struct Rig {
  SteppedTimeline timeline;
  ScriptedCamera camera;
  ScriptedVehicle vehicle;
  FixedSelection selector;
  RunnerParams params;
  pipeline::PipelineParams pipeline;
  Recorder recorder;
  Rig(double end_s, double fps, double latency_s, std::function<cv::Rect(double)> box,
      std::function<double(double)> yaw = [](double) { return 0.0; }, int64_t select_index = 0)
      : timeline(Timestamp::from_seconds(end_s)),
        camera(timeline, fps, latency_s, std::move(box)),
        vehicle(timeline, std::move(yaw)),
        selector(cv::Rect2d(300, 160, 40, 40), select_index) {}
  Result<RunnerStats> run(std::vector<std::string>* overrides = nullptr) {
    auto r = OnboardRunner::create(params, pipeline, pipeline::NavFilterParams{},
                                   std::make_unique<SquareTracker>(), timeline, camera, vehicle, selector);
    if (!r) return r.error();
    (*r)->add_observer(&recorder);
    if (overrides) *overrides = (*r)->overrides();
    return (*r)->run();
  }
};

TEST(OnboardRunner, ControlStepsFollowTheScheduleAndEachReachesTheVehicle) {
  Rig rig(2.0, 25.0, 0.04, centre_box);
  rig.params.control_hz = 20.0;
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  ASSERT_EQ(rig.vehicle.velocity.size(), 41u);  // t = 0, 0.05, ..., 2.0
  for (std::size_t k = 0; k < rig.vehicle.velocity.size(); ++k)
    EXPECT_EQ(rig.vehicle.velocity[k].t.ns(), static_cast<int64_t>(k) * 50'000'000) << k;
  EXPECT_EQ(stats->control_steps, 41);
  EXPECT_EQ(rig.recorder.control.size(), 41u);
  EXPECT_EQ(rig.recorder.finishes, 1);
  EXPECT_GT(rig.recorder.telemetry, 0);
}

TEST(OnboardRunner, EachFrameGetsTheVehicleStateAtItsCaptureTimeNotAtItsDelivery) {
  // The vehicle turns at 0.3 rad/s and every frame arrives 120 ms after its exposure: a runner that
  // used the state at delivery would be 0.036 rad off.
  Rig rig(3.0, 30.0, 0.12, centre_box, [](double t) { return 0.3 * t; });
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  int checked = 0;
  for (const auto& f : rig.recorder.frames) {
    EXPECT_GE(f.t_now_s - f.t_capture_s, 0.12 - 1e-9) << "frame " << f.index << " before its delivery";
    if (!f.has_nav) continue;
    EXPECT_NEAR(f.nav_t_s, f.t_capture_s, 1e-9);
    EXPECT_NEAR(f.nav_yaw_rad, 0.3 * f.t_capture_s, 1e-6) << "frame " << f.index;
    ++checked;
  }
  EXPECT_GT(checked, 80);
  EXPECT_EQ(stats->frames, static_cast<int64_t>(rig.recorder.frames.size()));
}

TEST(OnboardRunner, BeforeTheSelectionTheVehicleHoldsItsHeightAndTheGimbalIsLeftAlone) {
  Rig rig(2.0, 25.0, 0.0, [](double) { return cv::Rect(420, 100, 30, 30); }, [](double) { return 0.0; }, 20);
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  ASSERT_TRUE(stats->selected);
  EXPECT_NEAR(stats->selected_at.seconds(), 20 / 25.0, 1e-9);
  int before = 0;
  for (std::size_t k = 0; k < rig.recorder.control.size(); ++k) {
    const ControlEvent& c = rig.recorder.control[k];
    if (c.t < stats->selected_at) {
      EXPECT_FALSE(rig.recorder.control_active[k]);
      EXPECT_EQ(c.setpoint.v_m_s, Vec3::Zero());
      EXPECT_EQ(c.setpoint.yaw_rate_rad_s, 0.0);
      ASSERT_TRUE(c.setpoint.altitude_m);
      EXPECT_DOUBLE_EQ(*c.setpoint.altitude_m, 5.0);  // the vehicle's hold height
      ++before;
    }
  }
  EXPECT_GT(before, 20);
  for (const GimbalSetpoint& g : rig.vehicle.gimbal) EXPECT_GT(g.t, stats->selected_at);
  // The selection frame itself is not processed; every later one is.
  for (const auto& f : rig.recorder.frames) {
    EXPECT_EQ(f.selected_now, f.index == 20);
    EXPECT_EQ(f.has_output, f.has_nav && f.index > 20) << f.index;
  }
  EXPECT_EQ(rig.vehicle.gimbal.size(), static_cast<std::size_t>(stats->frames_processed));
}

TEST(OnboardRunner, TheGimbalTurnsTowardsATargetRightOfAndAboveTheCentre) {
  Rig rig(1.0, 25.0, 0.0, [](double) { return cv::Rect(460, 60, 30, 30); });
  rig.selector = FixedSelection(cv::Rect2d(460, 60, 30, 30));
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  ASSERT_FALSE(rig.vehicle.gimbal.empty());
  EXPECT_GT(rig.vehicle.gimbal.back().yaw_rate_rad_s, 0.0);    // pan right
  EXPECT_GT(rig.vehicle.gimbal.back().pitch_rate_rad_s, 0.0);  // tilt up
}

TEST(OnboardRunner, TheVehiclesLimitsReplaceTheDefaultsAndEachChangeIsListed) {
  Rig rig(0.2, 25.0, 0.0, centre_box);
  std::vector<std::string> overrides;
  auto stats = rig.run(&overrides);
  ASSERT_TRUE(stats) << stats.error().message;
  auto has = [&](const std::string& s) { return std::find(overrides.begin(), overrides.end(), s) != overrides.end(); };
  EXPECT_TRUE(has("follower.limits.max_speed_m_s: 6 -> 3")) << ::testing::PrintToString(overrides);
  EXPECT_TRUE(has("follower.limits.max_yaw_rate_deg_s: 90 -> 45"));
  // Equal values are not listed.
  for (const auto& o : overrides) EXPECT_EQ(o.find("altitude_setpoint_m"), std::string::npos) << o;

  Rig fixed(0.2, 25.0, 0.0, centre_box);
  fixed.params.adapt_to_hardware = false;
  auto none = fixed.run(&overrides);
  ASSERT_TRUE(none);
  EXPECT_TRUE(overrides.empty());
}

TEST(OnboardRunner, FramesThatCannotBeDecodedAreCountedAndTheRunGoesOn) {
  Rig rig(2.0, 25.0, 0.0, centre_box);
  rig.camera.error_every = 10;
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->frame_errors, 5);  // frames 9, 19, 29, 39, 49 of 0..50
  EXPECT_EQ(rig.recorder.errors, 5);
  EXPECT_EQ(stats->frames, 51 - 5);
  EXPECT_GT(stats->frames_processed, 40);
}

TEST(OnboardRunner, MaxDurationEndsTheRun) {
  Rig rig(10.0, 25.0, 0.0, centre_box);
  rig.params.max_duration_s = 1.0;
  rig.params.control_hz = 10.0;
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->control_steps, 11);
  EXPECT_NEAR(stats->t_end.seconds(), 1.0, 1e-9);
}

TEST(OnboardRunner, TheSameSourcesGiveTheSameSetpoints) {
  Rig a(2.0, 30.0, 0.05, [](double t) { return cv::Rect(static_cast<int>(300 + 40 * t), 160, 30, 30); });
  Rig b(2.0, 30.0, 0.05, [](double t) { return cv::Rect(static_cast<int>(300 + 40 * t), 160, 30, 30); });
  ASSERT_TRUE(a.run());
  ASSERT_TRUE(b.run());
  ASSERT_EQ(a.vehicle.velocity.size(), b.vehicle.velocity.size());
  for (std::size_t k = 0; k < a.vehicle.velocity.size(); ++k) {
    EXPECT_EQ(a.vehicle.velocity[k].v_m_s, b.vehicle.velocity[k].v_m_s);
    EXPECT_EQ(a.vehicle.velocity[k].yaw_rate_rad_s, b.vehicle.velocity[k].yaw_rate_rad_s);
  }
  ASSERT_EQ(a.vehicle.gimbal.size(), b.vehicle.gimbal.size());
}

// The set-point shaper between the follower and the vehicle (issue 13): a target far up in the frame and to
// the right makes the follower jump to a speed and a yaw rate at the selection; what the vehicle gets ramps
// within the shaper's limits, in world NED, while the vehicle turns.
struct SentProfile {
  double peak_accel = 0, peak_jerk = 0, peak_yaw_accel = 0, peak_yaw_jerk = 0, max_speed = 0;
};
SentProfile profile(const std::vector<Vec2>& v, const std::vector<double>& yaw_rate, double dt) {
  SentProfile p;
  Vec2 a_prev(0, 0);
  double ya_prev = 0;
  for (std::size_t k = 1; k < v.size(); ++k) {
    const Vec2 a = (v[k] - v[k - 1]) / dt;
    const double ya = (yaw_rate[k] - yaw_rate[k - 1]) / dt;
    p.peak_accel = std::max(p.peak_accel, a.norm());
    p.peak_yaw_accel = std::max(p.peak_yaw_accel, std::abs(ya));
    if (k > 1) {
      p.peak_jerk = std::max(p.peak_jerk, (a - a_prev).norm() / dt);
      p.peak_yaw_jerk = std::max(p.peak_yaw_jerk, std::abs(ya - ya_prev) / dt);
    }
    a_prev = a;
    ya_prev = ya;
  }
  for (const Vec2& x : v) p.max_speed = std::max(p.max_speed, x.norm());
  return p;
}

TEST(OnboardRunner, TheShaperLimitsWhatTheVehicleGetsNotWhatTheFollowerWants) {
  const auto right = [](double) { return cv::Rect(540, 160, 30, 30); };
  const auto turning = [](double t) { return 0.4 * t; };
  Rig rig(4.0, 25.0, 0.0, right, turning);
  rig.selector = FixedSelection(cv::Rect2d(540, 160, 30, 30));
  // A band that ends below the target's 5 m: the follower follows at once.
  rig.pipeline.follower.strategy.theta1_deg = 5.0;
  rig.pipeline.follower.strategy.theta2_deg = 10.0;
  rig.params.control_hz = 10.0;
  rig.vehicle.vehicle_info.max_accel_m_s2 = 0.5;  // taken over by the shaper
  rig.params.shaper.max_jerk_m_s3 = 2.0;          // tighter than the follower's own ramp
  rig.params.shaper.max_yaw_accel_deg_s2 = 20.0;
  rig.params.shaper.max_yaw_jerk_deg_s3 = 100.0;
  std::vector<std::string> overrides;
  auto stats = rig.run(&overrides);
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_NE(std::find(overrides.begin(), overrides.end(), "shaper.max_accel_m_s2: 3 -> 0.5"), overrides.end())
      << ::testing::PrintToString(overrides);
  std::vector<Vec2> wanted, sent;
  std::vector<double> wanted_yaw, sent_yaw;
  for (std::size_t k = 0; k < rig.recorder.control.size(); ++k) {
    const ControlEvent& c = rig.recorder.control[k];
    if (!rig.recorder.outputs[k]) continue;
    EXPECT_EQ(c.setpoint.frame, VelocityFrame::kWorldNed);
    // The follower's heading-frame command in world NED, with the yaw the runner used.
    const double yaw = rig.recorder.navs[k]->yaw_rad();
    const auto& h = rig.recorder.outputs[k]->follower.command;
    wanted.emplace_back(std::cos(yaw) * h.vx_m_s - std::sin(yaw) * h.vy_m_s,
                        std::sin(yaw) * h.vx_m_s + std::cos(yaw) * h.vy_m_s);
    wanted_yaw.push_back(h.yaw_rate_rad_s);
    sent.push_back(c.setpoint.v_m_s.head<2>());
    sent_yaw.push_back(c.setpoint.yaw_rate_rad_s);
  }
  ASSERT_GT(sent.size(), 30u);
  const SentProfile w = profile(wanted, wanted_yaw, 0.1), g = profile(sent, sent_yaw, 0.1);
  const control::ShaperParams& limits = rig.params.shaper;
  // The follower asks for more than the limits allow (else this test shows nothing) ...
  EXPECT_GT(w.max_speed, 1.0);
  EXPECT_GT(w.peak_accel, 2.0 * 0.5);
  EXPECT_GT(w.peak_yaw_accel, deg_to_rad(limits.max_yaw_accel_deg_s2));
  // ... and the vehicle gets it within them.
  EXPECT_LE(g.peak_accel, 0.5 + 1e-9);
  EXPECT_LE(g.peak_jerk, limits.max_jerk_m_s3 + 1e-6);
  EXPECT_LE(g.peak_yaw_accel, deg_to_rad(limits.max_yaw_accel_deg_s2) + 1e-9);
  EXPECT_LE(g.peak_yaw_jerk, deg_to_rad(limits.max_yaw_jerk_deg_s3) + 1e-6);
  EXPECT_GT(g.max_speed, 0.5);  // and still gets moving
}

TEST(OnboardRunner, AShaperTurnedOffSendsTheFollowersCommandAsItIs) {
  const auto far_right = [](double) { return cv::Rect(560, 4, 30, 30); };
  Rig rig(2.0, 25.0, 0.0, far_right, [](double t) { return 0.4 * t; });
  rig.selector = FixedSelection(cv::Rect2d(560, 4, 30, 30));
  rig.params.shaper.enabled = false;
  auto stats = rig.run();
  ASSERT_TRUE(stats) << stats.error().message;
  int active = 0;
  for (std::size_t k = 0; k < rig.recorder.control.size(); ++k) {
    const ControlEvent& c = rig.recorder.control[k];
    if (!rig.recorder.outputs[k]) continue;
    ++active;
    const auto& h = rig.recorder.outputs[k]->follower.command;
    EXPECT_EQ(c.setpoint.frame, VelocityFrame::kHeading);
    EXPECT_EQ(c.setpoint.v_m_s.x(), h.vx_m_s);
    EXPECT_EQ(c.setpoint.v_m_s.y(), h.vy_m_s);
    EXPECT_EQ(c.setpoint.yaw_rate_rad_s, h.yaw_rate_rad_s);
  }
  EXPECT_GT(active, 20);
}

TEST(OnboardRunner, RejectsAMissingTrackerAndABadControlRate) {
  SteppedTimeline tl(Timestamp::from_seconds(1));
  ScriptedCamera cam(tl, 25, 0, centre_box);
  ScriptedVehicle veh(tl);
  FixedSelection sel(cv::Rect2d(300, 160, 40, 40));
  EXPECT_FALSE(OnboardRunner::create({}, {}, {}, nullptr, tl, cam, veh, sel));
  RunnerParams p;
  p.control_hz = 0.0;
  EXPECT_FALSE(OnboardRunner::create(p, {}, {}, std::make_unique<SquareTracker>(), tl, cam, veh, sel));
}

}  // namespace
}  // namespace skytrack::onboard

// The false-lock monitor alone (false_lock_monitor.hpp): scripted located positions, speeds, colour
// similarities and vehicle positions at 30 Hz, against the combination rule.
#include "skytrack/pipeline/false_lock_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace skytrack::pipeline {
namespace {

constexpr double kDt = 1.0 / 30.0;

struct Script {
  std::function<Vec2(double)> target = [](double) { return Vec2(10, 0); };
  std::function<Vec2(double)> vehicle = [](double) { return Vec2(0, 0); };
  std::function<double(double)> similarity = [](double) { return 1.0; };
  std::function<bool(double)> seen = [](double) { return true; };
};

// The first time (s) the monitor fires over duration_s, or a negative number.
double first_fire(const FalseLockParams& p, const Script& s, double duration_s, FalseLockReason* reason = nullptr) {
  FalseLockMonitor m(p);
  for (int k = 0; k * kDt <= duration_s; ++k) {
    const double t = k * kDt;
    if (!s.seen(t)) continue;
    FalseLockInput in;
    in.t = Timestamp::from_seconds(t);
    in.p_world_m = s.target(t);
    const Vec2 v = (s.target(t + 0.5) - s.target(t - 0.5));  // an ideal estimator's velocity
    in.v_world_est_m_s = v;
    in.p_world_vehicle_m = s.vehicle(t);
    in.similarity = s.similarity(t);
    const FalseLockVerdict out = m.update(in);
    if (out.fired) {
      if (reason) *reason = out.reason;
      return t;
    }
  }
  return -1.0;
}

TEST(FalseLockMonitor, AWalkingTargetWithPausesOfUpToFourSecondsNeverFires) {
  Script s;
  // Walks 1 m/s east, pausing 4 s every 10 s, with 0.2 m of noise on its located position.
  s.target = [](double t) {
    const double cycle = std::fmod(t, 14.0);
    const double walked = std::floor(t / 14.0) * 10.0 + std::min(cycle, 10.0);
    return Vec2(0.2 * std::sin(7.0 * t), walked);
  };
  EXPECT_LT(first_fire(FalseLockParams{}, s, 180.0), 0.0);
  // Even with its colours half gone (partial occlusions) the whole time.
  s.similarity = [](double) { return 0.3; };
  EXPECT_LT(first_fire(FalseLockParams{}, s, 180.0), 0.0);
}

TEST(FalseLockMonitor, AStaticPointFiresAloneAfterStaticAloneS) {
  Script s;
  s.target = [](double t) { return Vec2(10 + 0.3 * std::sin(5.0 * t), 4); };
  FalseLockReason reason{};
  const double t = first_fire(FalseLockParams{}, s, 60.0, &reason);
  EXPECT_NEAR(t, FalseLockParams{}.static_alone_s, 0.5);  // the noisy speed delays the spell's start a little
  EXPECT_EQ(reason, FalseLockReason::kStatic);
}

TEST(FalseLockMonitor, AStaticPointWithOtherColoursFiresEarly) {
  Script s;
  s.similarity = [](double t) { return t < 1.0 ? 1.0 : 0.2; };
  FalseLockReason reason{};
  const double t = first_fire(FalseLockParams{}, s, 60.0, &reason);
  EXPECT_NEAR(t, FalseLockParams{}.static_with_evidence_s, 0.1);
  EXPECT_EQ(reason, FalseLockReason::kStaticAppearance);
}

TEST(FalseLockMonitor, AStaticPointCentredWhileTheVehicleMovesFiresEarly) {
  Script s;
  s.vehicle = [](double t) { return Vec2(t, 0); };  // 1 m/s: 6 m by static_with_evidence_s
  FalseLockReason reason{};
  const double t = first_fire(FalseLockParams{}, s, 60.0, &reason);
  EXPECT_NEAR(t, FalseLockParams{}.static_with_evidence_s, 0.1);
  EXPECT_EQ(reason, FalseLockReason::kStaticParallax);
}

TEST(FalseLockMonitor, LostFramesPauseTheSpellAndALongGapEndsIt) {
  Script s;
  // Seen 10 s, unseen 5 s (longer than max_gap_s), seen again: the spell restarts.
  s.seen = [](double t) { return t < 10.0 || t > 15.0; };
  const double t = first_fire(FalseLockParams{}, s, 60.0);
  EXPECT_NEAR(t, 15.0 + FalseLockParams{}.static_alone_s, 0.2);
  FalseLockParams off;
  off.enabled = false;
  EXPECT_LT(first_fire(off, s, 60.0), 0.0);
}

TEST(FalseLockMonitor, AfterFiringItStartsOver) {
  FalseLockMonitor m;
  FalseLockInput in;
  in.p_world_m = Vec2(1, 1);
  int fired = 0;
  for (int k = 0; k * kDt <= 31.0; ++k) {
    in.t = Timestamp::from_seconds(k * kDt);
    if (m.update(in).fired) ++fired;
  }
  EXPECT_EQ(fired, 2);  // at 15 s and 30 s
}

}  // namespace
}  // namespace skytrack::pipeline

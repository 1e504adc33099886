// A scripted false lock in the closed loop (issue 18 item 5): a tracker that follows the simulator's truth
// until t_lock, then reports, with full confidence, the box of a static "ghost" left where the person
// stood at t_lock (what a tracker that re-detected a tree reports), while the person walks on. The
// pipeline's false-lock monitor must catch it within a bounded time, tell the tracker (which then
// re-detects: it reports the truth again) and the loop must get the person back. No images (truth-based,
// camera.render = false): seconds per run.
#include <gtest/gtest.h>

#include <cstdio>

#include "skytrack/closed_loop/closed_loop.hpp"

namespace skytrack::closed_loop {
namespace {

class GhostLockTracker final : public vision::Tracker {
 public:
  // declared_at_s: where the time of the verdict goes (the tracker itself ends with the run).
  GhostLockTracker(const LockstepSimulation& session, double lock_at_s, double* declared_at_s)
      : session_(session), truth_(session), lock_at_s_(lock_at_s), declared_at_s_(declared_at_s) {}
  [[nodiscard]] std::string name() const override { return "ghost-lock"; }
  Status init(const cv::Mat& frame, Timestamp t, const cv::Rect2d& box) override { return truth_.init(frame, t, box); }
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp t,
                                     const std::optional<vision::TrackHint>& prior = std::nullopt) override {
    const sim::SimFrame& f = session_.current_frame();
    if (!released_ && t.seconds() >= lock_at_s_) {
      if (!ghost_) {
        ghost_ = f.truth.target;  // the person's state now, frozen: a static object of its size where it stood
        ghost_->v_world_m_s.setZero();
      }
      const sim::TargetImageTruth g = session_.simulator().project_target(f.truth.T_world_cam, *ghost_);
      vision::TrackOutput out;
      out.box_px = g.box_px;
      out.confidence = 0.9;
      out.status = g.in_fov && g.box_px.area() > 0.0 ? vision::TrackStatus::kTracking : vision::TrackStatus::kLost;
      return out;
    }
    return truth_.update(frame, t, prior);  // before the lock, and re-detection after declare_lost
  }
  bool declare_lost(Timestamp t) override {
    if (ghost_ && !released_) *declared_at_s_ = t.seconds();
    released_ = ghost_.has_value();
    return true;
  }

 private:
  const LockstepSimulation& session_;
  TruthTracker truth_;
  double lock_at_s_;
  double* declared_at_s_;
  std::optional<sim::TargetState> ghost_;
  bool released_ = false;
};

sim::Scenario no_render(double duration_s) {
  sim::Scenario sc;
  sc.duration_s = duration_s;
  sc.camera.render = false;
  return sc;
}

// One scripted false lock from kLockAt s under the given lost-target behaviour. Returns the run; the time of
// the verdict in declared_at_s (negative: never).
Result<RunResult> run_ghost_lock(control::LostMode mode, double lock_at_s, double& declared_at_s) {
  TrackerChoice choice;
  choice.needs_images = false;
  choice.make = [&declared_at_s, lock_at_s](const FrameTruthSource& truth) -> Result<std::unique_ptr<vision::Tracker>> {
    return std::unique_ptr<vision::Tracker>(
        std::make_unique<GhostLockTracker>(dynamic_cast<const LockstepSimulation&>(truth), lock_at_s, &declared_at_s));
  };
  ClosedLoopParams params;
  params.pipeline.lost_behaviour.mode = mode;
  declared_at_s = -1.0;
  return run_closed_loop(no_render(60.0), 3, params, choice);
}

TEST(ClosedLoopFalseLock, AStaticLockIsCaughtAndNeverReportedAfterwards) {
  // The default (seed 000's hover while lost): caught in bounded time, with no false alarm, and from the
  // verdict on the pipeline never again reports the ghost as the target.
  constexpr double kLockAt = 8.0;
  const ClosedLoopParams defaults;
  for (const control::LostMode mode : {control::LostMode::kHover, control::LostMode::kSearch}) {
    double declared_at_s = -1.0;
    auto r = run_ghost_lock(mode, kLockAt, declared_at_s);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    // Caught: at most the monitor's static_alone_s (plus a second for the estimator's speed to settle).
    ASSERT_GT(declared_at_s, kLockAt) << "the monitor never fired";
    EXPECT_LE(declared_at_s, kLockAt + defaults.pipeline.false_lock.static_alone_s + 1.0);
    int fired = 0, false_alarms = 0, wrong_after = 0;
    for (const FrameRecord& f : r->frames) {
      if (f.false_lock != pipeline::FalseLockReason::kNone) ++fired;
      if (f.false_lock_on_target) ++false_alarms;
      if (f.processed && f.t_capture_s > declared_at_s && f.phase == pipeline::TrackPhase::kTracking && !f.correct) ++wrong_after;
    }
    EXPECT_EQ(fired, 1);
    EXPECT_EQ(false_alarms, 0);
    EXPECT_EQ(r->metrics.false_lock_events, 1);
    EXPECT_EQ(wrong_after, 0);
  }
}

TEST(ClosedLoopFalseLock, WithTheSearchThePersonIsReacquired) {
  constexpr double kLockAt = 8.0;
  double declared_at_s = -1.0;
  auto r = run_ghost_lock(control::LostMode::kSearch, kLockAt, declared_at_s);
  ASSERT_TRUE(r.ok()) << r.error().describe();
  ASSERT_GT(declared_at_s, kLockAt);
  // The person is back: correct frames within 15 s of the verdict, and the last 10 s mostly on target.
  double back_at = -1.0;
  int late = 0, late_correct = 0;
  for (const FrameRecord& f : r->frames) {
    if (!f.processed) continue;
    if (back_at < 0.0 && f.t_capture_s > declared_at_s && f.correct) back_at = f.t_capture_s;
    if (f.t_capture_s > 50.0) {
      ++late;
      if (f.correct) ++late_correct;
    }
  }
  ASSERT_GT(back_at, 0.0) << "never re-acquired";
  std::printf("false lock from %.1f s, caught at %.2f s, person re-acquired at %.2f s\n", kLockAt, declared_at_s, back_at);
  EXPECT_LE(back_at - declared_at_s, 15.0);
  EXPECT_GE(late_correct, 0.9 * late);
}

TEST(ClosedLoopFalseLock, AnUnmodifiedRunNeverTripsTheMonitor) {
  // The truth tracker on the default scenario: the person walks and pauses (1-4 s); no verdict.
  for (uint64_t seed : {1, 2}) {
    auto r = run_closed_loop(no_render(90.0), seed, ClosedLoopParams{}, TrackerChoice::truth());
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_EQ(r->metrics.false_lock_events, 0) << "seed " << seed;
  }
}

}  // namespace
}  // namespace skytrack::closed_loop

// The loss state machine alone: every input sequence of four frames over a grid of peaks, colour
// evidence and visibility, against a reference written from the rules in loss_monitor.hpp (a fold
// over the whole history, recomputed at every frame), and the transitions one by one.
#include "skytrack/vision/loss_monitor.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace skytrack::vision {
namespace {

struct Input {
  double peak, evidence, visible;
};

// The rules of loss_monitor.hpp, from the start of the track each time.
struct Reference {
  KcfParams p;
  double evidence0 = 1.0;

  // The status of the last frame of `history` (all earlier frames not lost).
  TrackStatus status(const std::vector<Input>& history) const {
    double peak_avg = 0.0, ref_peak = 0.0, ev_avg = evidence0;
    int low_run = 0;
    TrackStatus s = TrackStatus::kTracking;
    for (const Input& in : history) {
      const bool checks_on = p.occlusion_evidence_factor > 0.0 && ev_avg >= p.min_colour_evidence &&
                             (ref_peak <= 0.0 || in.peak < p.occlusion_peak_factor * ref_peak);
      const bool low = checks_on && in.evidence < p.occlusion_evidence_factor * ev_avg;
      low_run = low ? low_run + 1 : 0;
      const bool hold = checks_on && in.evidence < p.occlusion_hold_factor * ev_avg;
      const bool lost = in.peak < p.loss_threshold || (peak_avg > 0.0 && in.peak < p.relative_loss_factor * peak_avg) ||
                        in.visible < p.min_visible_fraction || (low && low_run >= p.occlusion_frames);
      if (lost) return TrackStatus::kLost;
      const auto avg = [&](double a, double x, double rate) { return a > 0.0 ? (1.0 - rate) * a + rate * x : x; };
      if (!hold) {
        peak_avg = avg(peak_avg, in.peak, p.peak_average_rate);
        ref_peak = avg(ref_peak, in.peak, p.peak_average_rate);
      }
      s = (in.peak < p.uncertain_threshold || hold) ? TrackStatus::kUncertain : TrackStatus::kTracking;
      if (s == TrackStatus::kTracking) ev_avg = (1.0 - p.evidence_average_rate) * ev_avg + p.evidence_average_rate * in.evidence;
    }
    return s;
  }
};

std::vector<Input> alphabet() {
  std::vector<Input> out;
  // Peaks: under loss_threshold, between it and uncertain_threshold, a third of a high one (a sudden
  // drop after high frames), high. Evidence: the average, a hold level, an occlusion level. Visible: in, out.
  for (const double peak : {0.1, 0.2, 0.3, 0.9})
    for (const double evidence : {1.0, 0.45, 0.1})
      for (const double visible : {1.0, 0.1}) out.push_back({peak, evidence, visible});
  return out;
}

void check_every_sequence(const KcfParams& p, int length) {
  const Reference ref{p};
  const std::vector<Input> a = alphabet();
  std::vector<int> idx(std::size_t(length), 0);
  long checked = 0;
  while (true) {
    LossMonitor m(p);
    m.reset(ref.evidence0);
    std::vector<Input> history;
    for (int i = 0; i < length; ++i) {
      history.push_back(a[std::size_t(idx[std::size_t(i)])]);
      const Input& in = history.back();
      const LossVerdict v = m.assess(in.peak, in.evidence, in.visible);
      const TrackStatus expected = ref.status(history);
      ASSERT_EQ(v.status, expected) << "frame " << i << " of sequence #" << checked;
      ASSERT_EQ(m.lost(), expected == TrackStatus::kLost);
      ++checked;
      if (m.lost()) break;  // while lost only the re-detector runs
    }
    int k = length - 1;
    while (k >= 0 && ++idx[std::size_t(k)] == int(a.size())) idx[std::size_t(k--)] = 0;
    if (k < 0) break;
  }
  EXPECT_GT(checked, 300000);
}

TEST(LossMonitor, EveryFourFrameSequenceMatchesTheRules) { check_every_sequence(KcfParams{}, 4); }

TEST(LossMonitor, EveryFourFrameSequenceMatchesTheRulesWithoutColourChecks) {
  KcfParams p;
  p.occlusion_evidence_factor = 0.0;  // kcf-no-evidence
  check_every_sequence(p, 4);
}

TEST(LossMonitor, EveryFourFrameSequenceMatchesTheRulesWithOneLowFrame) {
  KcfParams p;
  p.occlusion_frames = 1;
  p.occlusion_peak_factor = 10.0;  // the colour checks act whatever the peak
  check_every_sequence(p, 4);
}

TEST(LossMonitor, OcclusionNeedsConsecutiveLowFrames) {
  LossMonitor m{KcfParams{}};
  m.reset(1.0);
  EXPECT_EQ(m.assess(0.9, 1.0, 1.0).status, TrackStatus::kTracking);
  // A peak under the reference (0.85 x) lets the colour checks act; two low frames hold, the third loses.
  EXPECT_EQ(m.assess(0.7, 0.1, 1.0).status, TrackStatus::kUncertain);
  EXPECT_EQ(m.low_evidence_frames(), 1);
  EXPECT_EQ(m.assess(0.7, 0.1, 1.0).status, TrackStatus::kUncertain);
  EXPECT_EQ(m.assess(0.7, 1.0, 1.0).status, TrackStatus::kTracking);  // the run is broken
  EXPECT_EQ(m.low_evidence_frames(), 0);
  EXPECT_EQ(m.assess(0.7, 0.1, 1.0).status, TrackStatus::kUncertain);
  EXPECT_EQ(m.assess(0.7, 0.1, 1.0).status, TrackStatus::kUncertain);
  const LossVerdict v = m.assess(0.7, 0.1, 1.0);
  EXPECT_EQ(v.status, TrackStatus::kLost);
  EXPECT_TRUE(m.lost());
}

TEST(LossMonitor, HoldFreezesTheAveragesAndReacquisitionRestartsThem) {
  KcfParams p;
  LossMonitor m(p);
  m.reset(1.0);
  ASSERT_EQ(m.assess(0.8, 1.0, 1.0).status, TrackStatus::kTracking);
  EXPECT_DOUBLE_EQ(m.peak_average(), 0.8);
  EXPECT_DOUBLE_EQ(m.reference_peak(), 0.8);
  const LossVerdict hold = m.assess(0.6, 0.45, 1.0);  // evidence under 0.6 x its average
  EXPECT_TRUE(hold.hold);
  EXPECT_EQ(hold.status, TrackStatus::kUncertain);
  EXPECT_DOUBLE_EQ(m.peak_average(), 0.8) << "nothing learns while the colours say occlusion";
  EXPECT_DOUBLE_EQ(m.evidence_average(), 1.0);
  ASSERT_EQ(m.assess(0.1, 1.0, 1.0).status, TrackStatus::kLost);
  m.reacquired(0.5);
  EXPECT_FALSE(m.lost());
  EXPECT_DOUBLE_EQ(m.peak_average(), 0.5);
  EXPECT_DOUBLE_EQ(m.reference_peak(), 0.5);
  // keep_reference_peak: the reference survives the re-detection.
  p.keep_reference_peak = true;
  LossMonitor k(p);
  k.reset(1.0);
  ASSERT_EQ(k.assess(0.8, 1.0, 1.0).status, TrackStatus::kTracking);
  ASSERT_EQ(k.assess(0.1, 1.0, 1.0).status, TrackStatus::kLost);
  k.reacquired(0.5);
  EXPECT_DOUBLE_EQ(k.peak_average(), 0.5);
  EXPECT_DOUBLE_EQ(k.reference_peak(), 0.8);
}

TEST(LossMonitor, ColourChecksNeedDistinctColours) {
  KcfParams p;
  LossMonitor grey(p);
  grey.reset(0.1);  // under min_colour_evidence: a grey target on grey ground
  EXPECT_FALSE(grey.colour_checks_active());
  for (int k = 0; k < 5; ++k) EXPECT_EQ(grey.assess(0.7, 0.0, 1.0).status, TrackStatus::kTracking);
  LossMonitor colour(p);
  colour.reset(0.5);
  EXPECT_TRUE(colour.colour_checks_active());
}

}  // namespace
}  // namespace skytrack::vision

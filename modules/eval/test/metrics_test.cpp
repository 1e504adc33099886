#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/eval/metrics.hpp"

namespace skytrack::eval {
namespace {

TEST(Iou, HandComputedBoxes) {
  const cv::Rect2d a(0, 0, 10, 10);
  EXPECT_DOUBLE_EQ(iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(iou(a, cv::Rect2d(5, 0, 10, 10)), 50.0 / 150.0);   // half overlap
  EXPECT_DOUBLE_EQ(iou(a, cv::Rect2d(2, 2, 5, 5)), 25.0 / 100.0);     // contained
  EXPECT_DOUBLE_EQ(iou(a, cv::Rect2d(5, 5, 10, 10)), 25.0 / 175.0);   // corner overlap
  EXPECT_DOUBLE_EQ(iou(a, cv::Rect2d(10, 0, 10, 10)), 0.0);           // touching edges
  EXPECT_DOUBLE_EQ(iou(a, cv::Rect2d(30, 30, 4, 4)), 0.0);            // disjoint
  EXPECT_DOUBLE_EQ(iou(cv::Rect2d(-4, -2, 8, 4), cv::Rect2d(0, 0, 8, 4)), 8.0 / 56.0);  // negative coordinates
  EXPECT_DOUBLE_EQ(iou(cv::Rect2d(5, 0, 10, 10), a), iou(a, cv::Rect2d(5, 0, 10, 10)));  // symmetric
}

TEST(CentreError, HandComputed) {
  const cv::Rect2d gt(0, 0, 10, 20);
  EXPECT_DOUBLE_EQ(centre_error_px(gt, cv::Rect2d(3, 4, 10, 20)), 5.0);
  EXPECT_DOUBLE_EQ(centre_error_px(gt, cv::Rect2d(0, 0, 16, 20)), 3.0);  // centre moves by half the width change
  EXPECT_DOUBLE_EQ(normalised_centre_error(gt, cv::Rect2d(3, 4, 10, 20)), std::hypot(0.3, 0.2));
  EXPECT_DOUBLE_EQ(box_centre(gt).x, 5.0);
  EXPECT_DOUBLE_EQ(box_centre(gt).y, 10.0);
}

TEST(Thresholds, MatchPysot) {
  EXPECT_DOUBLE_EQ(success_threshold(0), 0.0);
  EXPECT_DOUBLE_EQ(success_threshold(20), 1.0);
  EXPECT_DOUBLE_EQ(success_threshold(10), 0.5);
  EXPECT_DOUBLE_EQ(precision_threshold_px(kPrecisionIndex), 20.0);
  EXPECT_DOUBLE_EQ(norm_precision_threshold(kNormPrecisionIndex), 0.2);
  EXPECT_DOUBLE_EQ(norm_precision_threshold(50), 0.5);
}

// Five frames: IoU 1, 0.62, 0.33 (boxes shrunk in width inside the ground truth), a present target
// without a prediction, and an absent target with a prediction.
struct KnownSequence {
  std::vector<MaybeBox> gt, pred;
  KnownSequence() {
    const cv::Rect2d g(0, 0, 10, 10);
    gt = {g, g, g, g, std::nullopt};
    pred = {g, cv::Rect2d(0, 0, 6.2, 10), cv::Rect2d(0, 0, 3.3, 10), std::nullopt, g};
  }
};

TEST(Metrics, SuccessCurveAndAucOfAKnownIouList) {
  const KnownSequence k;
  const auto scores = score_frames(k.gt, k.pred);
  ASSERT_EQ(scores.size(), 5u);
  EXPECT_NEAR(scores[1].iou, 0.62, 1e-12);
  EXPECT_NEAR(scores[2].iou, 0.33, 1e-12);
  const Metrics m = summarise(scores);
  EXPECT_EQ(m.frames, 5);
  EXPECT_EQ(m.gt_present_frames, 4);
  EXPECT_EQ(m.predicted_frames, 4);
  // IoU > t: t in [0, 0.30] -> 3 frames (7 thresholds), [0.35, 0.60] -> 2 (6), [0.65, 0.95] -> 1 (7), 1.0 -> 0.
  for (int i = 0; i <= 6; ++i) EXPECT_DOUBLE_EQ(m.success[i], 3.0 / 5) << i;
  for (int i = 7; i <= 12; ++i) EXPECT_DOUBLE_EQ(m.success[i], 2.0 / 5) << i;
  for (int i = 13; i <= 19; ++i) EXPECT_DOUBLE_EQ(m.success[i], 1.0 / 5) << i;
  EXPECT_DOUBLE_EQ(m.success[20], 0.0);
  EXPECT_NEAR(m.auc, (7 * 3 + 6 * 2 + 7 * 1) / 5.0 / 21.0, 1e-12);  // = 8/21
  EXPECT_NEAR(m.mean_iou, (1.0 + 0.62 + 0.33) / 5.0, 1e-12);
}

TEST(Metrics, PrecisionCentreErrorAndSucceededFrames) {
  const KnownSequence k;
  const Metrics m = compute_metrics(k.gt, k.pred);
  // Centre errors of the three frames with both boxes: 0, 1.9, 3.35 px.
  EXPECT_DOUBLE_EQ(m.precision[0], 1.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision[1], 1.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision[2], 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision[3], 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision[4], 3.0 / 5);
  EXPECT_DOUBLE_EQ(m.precision_20px, 3.0 / 5);  // the absent frame and the missing prediction are failures
  EXPECT_DOUBLE_EQ(m.precision[50], 3.0 / 5);
  ASSERT_TRUE(m.mean_centre_error_px.has_value());
  EXPECT_NEAR(*m.mean_centre_error_px, (0.0 + 1.9 + 3.35) / 3.0, 1e-12);
  EXPECT_EQ(m.centre_error_frames, 3);
  // Normalised by the ground-truth width 10: 0, 0.19, 0.335.
  EXPECT_DOUBLE_EQ(m.norm_precision_0_2, 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.norm_precision[34], 3.0 / 5);
  EXPECT_DOUBLE_EQ(m.norm_precision[33], 2.0 / 5);
  EXPECT_EQ(m.succeeded_frames, 2);  // IoU 1 and 0.62
  EXPECT_DOUBLE_EQ(m.succeeded_fraction, 0.4);
}

TEST(Metrics, StateAccuracyWithAbsentFrames) {
  const cv::Rect2d g(0, 0, 10, 10);
  // present+exact, present+half (IoU 1/3), present+none, absent+none, absent+box
  const std::vector<MaybeBox> gt = {g, g, g, std::nullopt, std::nullopt};
  const std::vector<MaybeBox> pred = {g, cv::Rect2d(5, 0, 10, 10), std::nullopt, std::nullopt, g};
  const auto scores = score_frames(gt, pred);
  EXPECT_DOUBLE_EQ(scores[0].state_score, 1.0);
  EXPECT_DOUBLE_EQ(scores[1].state_score, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(scores[2].state_score, 0.0);
  EXPECT_DOUBLE_EQ(scores[3].state_score, 1.0);
  EXPECT_DOUBLE_EQ(scores[4].state_score, 0.0);
  EXPECT_NEAR(summarise(scores).state_accuracy, (1.0 + 1.0 / 3.0 + 0 + 1.0 + 0) / 5.0, 1e-12);
  // A tracker that reports nothing on an all-absent sequence scores 1; success and precision stay 0.
  const std::vector<MaybeBox> none(3);
  const Metrics m = compute_metrics(none, none);
  EXPECT_DOUBLE_EQ(m.state_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(m.auc, 0.0);
  EXPECT_DOUBLE_EQ(m.precision_20px, 0.0);
  EXPECT_FALSE(m.mean_centre_error_px.has_value());
}

TEST(Metrics, AbsenceEpisodesAndReacquisition) {
  const cv::Rect2d g(0, 0, 10, 10), off(40, 40, 10, 10), half(5, 0, 10, 10);  // IoU 1, 0, 1/3
  // frame: 0 absent (before the first sighting), 1-2 present, 3-5 absent, 6-9 present, 10 absent to the end.
  const std::vector<MaybeBox> gt = {std::nullopt, g, g, std::nullopt, std::nullopt, std::nullopt, g, g, g, g, std::nullopt};
  const std::vector<MaybeBox> pred = {std::nullopt, g, g, std::nullopt, off, std::nullopt, off, off, half, g, g};
  const auto scores = score_frames(gt, pred);
  const auto episodes = absence_episodes(scores);
  ASSERT_EQ(episodes.size(), 2u);
  EXPECT_EQ(episodes[0].first_frame, 3);
  EXPECT_EQ(episodes[0].frames, 3);
  EXPECT_EQ(episodes[0].silent_frames, 2);
  EXPECT_TRUE(episodes[0].target_returns);
  ASSERT_TRUE(episodes[0].reacquired_after.has_value());
  EXPECT_EQ(*episodes[0].reacquired_after, 2);  // frame 8: IoU 1/3 > 0.3
  EXPECT_EQ(episodes[1].first_frame, 10);
  EXPECT_FALSE(episodes[1].target_returns);
  EXPECT_FALSE(episodes[1].reacquired_after.has_value());
  EXPECT_EQ(summarise(scores).absent_frames_silent, 3);  // frames 0, 3, 5
}

TEST(Metrics, InvalidPredictionBoxesAreNoPrediction) {
  const cv::Rect2d g(0, 0, 10, 10);
  const std::vector<MaybeBox> gt = {g, g, g};
  const std::vector<MaybeBox> pred = {cv::Rect2d(0, 0, 0, 10), cv::Rect2d(NAN, 0, 10, 10), cv::Rect2d(0, 0, -3, 10)};
  const Metrics m = compute_metrics(gt, pred);
  EXPECT_EQ(m.predicted_frames, 0);
  EXPECT_DOUBLE_EQ(m.auc, 0.0);
}

TEST(Metrics, PerfectTrackingAndEmptyInput) {
  const cv::Rect2d g(3, 4, 20, 10);
  const std::vector<MaybeBox> gt(7, g);
  const Metrics m = compute_metrics(gt, gt);
  EXPECT_NEAR(m.auc, 20.0 / 21.0, 1e-12);  // IoU 1 passes every threshold but t = 1 (strict >)
  EXPECT_DOUBLE_EQ(m.precision[0], 1.0);
  EXPECT_DOUBLE_EQ(m.state_accuracy, 1.0);
  EXPECT_DOUBLE_EQ(*m.mean_centre_error_px, 0.0);
  const Metrics e = summarise({});
  EXPECT_EQ(e.frames, 0);
  EXPECT_DOUBLE_EQ(e.auc, 0.0);
}

TEST(Metrics, MeanOverSequencesWeighsSequencesEqually) {
  const cv::Rect2d g(0, 0, 10, 10);
  const Metrics perfect = compute_metrics(std::vector<MaybeBox>(2, g), std::vector<MaybeBox>(2, g));
  const Metrics failed = compute_metrics(std::vector<MaybeBox>(8, g), std::vector<MaybeBox>(8));
  const std::vector<Metrics> both = {perfect, failed};
  const Metrics mean = mean_over_sequences(both);
  EXPECT_NEAR(mean.auc, 0.5 * 20.0 / 21.0, 1e-12);
  EXPECT_DOUBLE_EQ(mean.precision_20px, 0.5);
  EXPECT_DOUBLE_EQ(mean.succeeded_fraction, 0.5);
  EXPECT_EQ(mean.frames, 10);
  EXPECT_EQ(mean.succeeded_frames, 2);
  ASSERT_TRUE(mean.mean_centre_error_px.has_value());  // only the sequence that has one
  EXPECT_DOUBLE_EQ(*mean.mean_centre_error_px, 0.0);
  // Pooled over frames the long failed sequence dominates: 2 of 10 frames tracked.
  std::vector<FrameScore> pooled = score_frames(std::vector<MaybeBox>(2, g), std::vector<MaybeBox>(2, g));
  const auto f = score_frames(std::vector<MaybeBox>(8, g), std::vector<MaybeBox>(8));
  pooled.insert(pooled.end(), f.begin(), f.end());
  EXPECT_DOUBLE_EQ(summarise(pooled).precision_20px, 0.2);
}

// The Anti-UAV 2021 challenge's evaluation (ZhaoJ9014/Anti-UAV Eval/test.py `eval`), by hand: an
// absent frame scores 1 only without a prediction (a "lost" box the tracker kept is a prediction),
// a present frame its IoU (0 without a prediction); the overall SA is the mean of sequence means.
TEST(Metrics, StateAccuracyMatchesTheAntiUavChallengeByHand) {
  const cv::Rect2d g(0, 0, 10, 10), quarter(0, 0, 10, 2.5), corner(5, 5, 10, 10);  // IoU 1, 1/4, 25/175
  const std::vector<MaybeBox> gt = {g, g, std::nullopt, std::nullopt, g, g};
  const std::vector<MaybeBox> pred = {g, quarter, std::nullopt, corner, std::nullopt, corner};
  const Metrics a = compute_metrics(gt, pred);
  const double sa_a = (1.0 + 0.25 + 1.0 + 0.0 + 0.0 + 25.0 / 175.0) / 6.0;
  EXPECT_NEAR(a.state_accuracy, sa_a, 1e-12);
  const Metrics b = compute_metrics(std::vector<MaybeBox>(2, std::nullopt), std::vector<MaybeBox>(2, std::nullopt));
  EXPECT_DOUBLE_EQ(b.state_accuracy, 1.0);
  const std::vector<Metrics> both = {a, b};
  EXPECT_NEAR(mean_over_sequences(both).state_accuracy, 0.5 * (sa_a + 1.0), 1e-12);
}

TEST(Metrics, ConfidentWrongFramesNeedTheStatusAndAPresentTarget) {
  using S = OutputStatus;
  const cv::Rect2d g(0, 0, 10, 10), far(9, 9, 10, 10), gone(50, 50, 10, 10), tenth(0, 0, 1, 10);  // IoU 1, 1/199, 0, 0.1
  const MaybeBox none;
  //                                0      1                     2     3     4     5     6     7     8
  const std::vector<MaybeBox> gt = {g, g, g, g, g, g, none, g, g};
  const std::vector<MaybeBox> pred = {g, cv::Rect2d(5, 0, 10, 10), far, far, gone, none, g, none, tenth};
  const std::vector<S> status = {S::kTracking, S::kTracking, S::kTracking,  // exact, IoU 1/3, IoU 1/199: wrong
                                 S::kUncertain,                             // wrong but not confident
                                 S::kLost,                                  // a kept lost box: not confident
                                 S::kLost,                                  // no box, lost
                                 S::kTracking,                              // target absent: never confident-wrong
                                 S::kTracking,                              // tracking without a box: wrong
                                 S::kTracking};                             // IoU exactly 0.1: on target
  const Metrics m = compute_metrics(gt, pred, status);
  EXPECT_EQ(m.gt_present_frames, 8);
  ASSERT_TRUE(m.confident_wrong_frames.has_value());
  EXPECT_EQ(*m.confident_wrong_frames, 2);  // frames 2 and 7
  EXPECT_DOUBLE_EQ(*m.confident_wrong_fraction, 2.0 / 8.0);
  // Without statuses the metric is unknown, not zero; everything else is unchanged.
  const Metrics no_status = compute_metrics(gt, pred);
  EXPECT_FALSE(no_status.confident_wrong_frames.has_value());
  EXPECT_FALSE(no_status.confident_wrong_fraction.has_value());
  EXPECT_DOUBLE_EQ(no_status.auc, m.auc);
  EXPECT_DOUBLE_EQ(no_status.state_accuracy, m.state_accuracy);
  // A sequence with no present frame has fraction 0; the mean needs every sequence's status.
  const std::vector<MaybeBox> absent(3);
  const std::vector<S> lost(3, S::kLost);
  const Metrics empty = compute_metrics(absent, absent, lost);
  EXPECT_EQ(*empty.confident_wrong_frames, 0);
  EXPECT_DOUBLE_EQ(*empty.confident_wrong_fraction, 0.0);
  const std::vector<Metrics> with = {m, empty};
  const Metrics mean = mean_over_sequences(with);
  EXPECT_EQ(*mean.confident_wrong_frames, 2);
  EXPECT_DOUBLE_EQ(*mean.confident_wrong_fraction, 0.5 * 0.25);
  const std::vector<Metrics> mixed = {m, no_status};
  EXPECT_FALSE(mean_over_sequences(mixed).confident_wrong_frames.has_value());
}

TEST(Metrics, FailuresAndTimeToRecover) {
  const cv::Rect2d g(0, 0, 10, 10), off(9, 9, 10, 10);  // IoU 1, 1/199
  const MaybeBox none;
  // frame:                         0     1     2  3    4     5    6  7  8     9  10   11
  const std::vector<MaybeBox> gt = {none, g, g, g, none, g, g, g, g, g, g, g};
  const std::vector<MaybeBox> pred = {none, none, g, off, none, off, g, g, none, g, off, off};
  // 0 absent; 1 off target before the tracker was ever on it: no failure; 2 on target;
  // 3 failure 1 starts (4 absent, 5 still off), 6 back on: 3 frames; 8 failure 2 (no box while
  // present), 9 back: 1 frame; 10 failure 3, still open at the end: never recovered.
  const Metrics m = compute_metrics(gt, pred);
  EXPECT_EQ(m.failures, 3);
  EXPECT_EQ(m.recovered_failures, 2);
  EXPECT_EQ(m.unrecovered_failures, 1);
  EXPECT_EQ(m.recovery_frames, (std::vector<int>{3, 1}));
  EXPECT_DOUBLE_EQ(*m.mean_recovery_frames, 2.0);
  EXPECT_DOUBLE_EQ(*m.median_recovery_frames, 2.0);
  EXPECT_DOUBLE_EQ(*frames_to_s(m.median_recovery_frames, 10.0), 0.2);
  EXPECT_FALSE(frames_to_s(m.median_recovery_frames, 0.0).has_value());

  // A sequence that never fails has no recovery time; one lost for good has one unrecovered failure.
  const Metrics clean = compute_metrics(std::vector<MaybeBox>(4, g), std::vector<MaybeBox>(4, g));
  EXPECT_EQ(clean.failures, 0);
  EXPECT_FALSE(clean.mean_recovery_frames.has_value());
  const std::vector<MaybeBox> long_gt(12, g);
  std::vector<MaybeBox> long_pred(12, off);
  long_pred[0] = g;
  long_pred[11] = g;  // back after 10 frames
  const Metrics slow = compute_metrics(long_gt, long_pred);
  EXPECT_EQ(slow.recovery_frames, (std::vector<int>{10}));

  // Mean over sequences: counts summed, time to recover over all recovered failures (3, 1, 10).
  const std::vector<Metrics> all = {m, clean, slow};
  const Metrics mean = mean_over_sequences(all);
  EXPECT_EQ(mean.failures, 4);
  EXPECT_EQ(mean.recovered_failures, 3);
  EXPECT_EQ(mean.unrecovered_failures, 1);
  EXPECT_DOUBLE_EQ(*mean.mean_recovery_frames, 14.0 / 3.0);
  EXPECT_DOUBLE_EQ(*mean.median_recovery_frames, 3.0);

  // Pooled frames keep sequences apart: the open failure at the end of the first sequence is not
  // "recovered" by the next sequence's first (initialisation) frame.
  std::vector<FrameScore> pooled = score_frames(gt, pred);
  const auto next = score_frames(std::vector<MaybeBox>(2, g), std::vector<MaybeBox>(2, g));
  pooled.insert(pooled.end(), next.begin(), next.end());
  const Metrics p = summarise(pooled);
  EXPECT_EQ(p.failures, 3);
  EXPECT_EQ(p.recovered_failures, 2);
  EXPECT_EQ(p.unrecovered_failures, 1);
}

}  // namespace
}  // namespace skytrack::eval

#include <gtest/gtest.h>

#include "skytrack/tinydrone/consensus.hpp"

namespace skytrack::tinydrone {
namespace {

// Predicted box 30x40 at the origin: diagonal 50, alpha 0.2 gives a threshold of 10 px.
const cv::Rect2d kPredicted(0, 0, 30, 40);
cv::Rect2d at(double dx, double dy) { return {dx, dy, 30, 40}; }

ConsensusParams params(int max_run = 3, bool mutual = true) {
  ConsensusParams p;
  p.alpha = 0.2;
  p.max_mistracking_frames = max_run;
  p.mutual_agreement = mutual;
  return p;
}

// Candidates in the tracker's order: KCF (appearance), optical flow (motion), histogram (appearance).
std::vector<Candidate> cands(std::optional<cv::Rect2d> k, std::optional<cv::Rect2d> of, std::optional<cv::Rect2d> h) {
  return {{k, true}, {of, false}, {h, true}};
}

TEST(Consensus, SeveralTrackersOnTheTrajectoryConfirmTheFirstInPriority) {
  Consensus c(params());
  auto r = c.decide(kPredicted, cands(std::nullopt, at(3, 0), at(0, 4)));
  EXPECT_EQ(r.decision, ConsensusDecision::kTrajectory);
  EXPECT_EQ(r.source, 1);
  EXPECT_EQ(r.output_px, at(3, 0));
  EXPECT_TRUE(r.confirmed);
  EXPECT_DOUBLE_EQ(r.threshold_px, 10.0);
  EXPECT_TRUE(r.agrees[1] && r.agrees[2] && !r.agrees[0]);
  r = c.decide(kPredicted, cands(at(-2, 0), at(3, 0), at(0, 30)));
  EXPECT_EQ(r.source, 0);
  EXPECT_FALSE(r.agrees[2]);
}

TEST(Consensus, ALoneAppearanceTrackerConfirmsALoneMotionTrackerDoesNot) {
  Consensus c(params(3));
  auto r = c.decide(kPredicted, cands(std::nullopt, at(50, 0), at(2, 2)));  // Fig. 2 rule 2
  EXPECT_EQ(r.source, 2);
  EXPECT_TRUE(r.confirmed);
  r = c.decide(kPredicted, cands(std::nullopt, at(2, 2), at(50, 0)));       // Fig. 2 rule 3
  EXPECT_EQ(r.source, 1);
  EXPECT_FALSE(r.confirmed);
  EXPECT_EQ(r.mistracking_run, 1);
}

TEST(Consensus, TwoTrackersAgreeingWithEachOtherOutvoteThePrediction) {
  Consensus c(params());
  // A camera jerk: both trackers 30 px from the prediction, 4 px from each other.
  auto r = c.decide(kPredicted, cands(std::nullopt, at(30, 0), at(30, 4)));
  EXPECT_EQ(r.decision, ConsensusDecision::kMutual);
  EXPECT_EQ(r.source, 1);
  EXPECT_TRUE(r.confirmed);
  EXPECT_TRUE(r.agrees[1] && r.agrees[2]);
  // Without the rule (Fig. 2 as printed) the prediction is the output.
  Consensus fig2(params(3, false));
  r = fig2.decide(kPredicted, cands(std::nullopt, at(30, 0), at(30, 4)));
  EXPECT_EQ(r.decision, ConsensusDecision::kPrediction);
  EXPECT_EQ(r.output_px, kPredicted);
  EXPECT_FALSE(r.confirmed);
}

TEST(Consensus, ARunOfMistrackingDeclaresTheTargetLost) {
  Consensus c(params(3));
  EXPECT_FALSE(c.decide(kPredicted, cands(std::nullopt, std::nullopt, std::nullopt)).lost);
  EXPECT_FALSE(c.decide(kPredicted, cands(at(40, 0), at(0, 40), std::nullopt)).lost);  // no pair agrees
  auto r = c.decide(kPredicted, cands(std::nullopt, at(1, 1), std::nullopt));         // motion alone
  EXPECT_TRUE(r.lost);
  EXPECT_EQ(c.mistracking_run(), 0);
  // A confirmed decision ends the run; an unconfirmable frame continues it.
  c.decide(kPredicted, cands(std::nullopt, std::nullopt, std::nullopt));
  c.decide(kPredicted, cands(at(1, 0), std::nullopt, std::nullopt));
  EXPECT_EQ(c.mistracking_run(), 0);
  c.decide(kPredicted, cands(at(1, 0), at(1, 0), std::nullopt), /*confirmable=*/false);
  c.decide(kPredicted, cands(at(1, 0), at(1, 0), std::nullopt), /*confirmable=*/false);
  EXPECT_EQ(c.mistracking_run(), 2);
  EXPECT_TRUE(c.decide(kPredicted, cands(at(1, 0), at(1, 0), std::nullopt), false).lost);
  EXPECT_STREQ(to_string(ConsensusDecision::kMutual), "mutual");
}

}  // namespace
}  // namespace skytrack::tinydrone

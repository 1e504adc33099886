#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/tinydrone/refinement.hpp"

namespace skytrack::tinydrone {
namespace {

// Predicted box 30x40 at the origin: diagonal 50, so with alpha = 0.2 the threshold is 10 px.
const cv::Rect2d kPredicted(0, 0, 30, 40);
cv::Rect2d shifted(double dx, double dy) { return {kPredicted.x + dx, kPredicted.y + dy, 30, 40}; }

RefinementParams params(int max_run) {
  RefinementParams p;
  p.alpha = 0.2;
  p.max_mistracking_frames = max_run;
  return p;
}

TEST(Refinement, Equations13And14) {
  EXPECT_DOUBLE_EQ(centre_error_px(kPredicted, shifted(3, 4)), 5.0);  // eq. 13 on the centres
  EXPECT_DOUBLE_EQ(centre_error_px({0, 0, 10, 10}, {0, 0, 20, 20}), std::sqrt(50.0));
  EXPECT_DOUBLE_EQ(decision_threshold_px(kPredicted, 0.2), 10.0);    // eq. 14
  EXPECT_DOUBLE_EQ(decision_threshold_px(kPredicted, 1.0), 50.0);
}

TEST(Refinement, Rule1BothWithinThresholdGivesTheOpticalFlowBox) {
  Refinement ref(params(3));
  const auto r = ref.decide(kPredicted, shifted(6, 0), shifted(0, -9));
  EXPECT_EQ(r.decision, Decision::kBothAgree);
  EXPECT_EQ(r.output_px, shifted(6, 0));
  EXPECT_FALSE(r.reinit_optical_flow);
  EXPECT_FALSE(r.reinit_all);
  EXPECT_DOUBLE_EQ(r.threshold_px, 10.0);
  EXPECT_DOUBLE_EQ(r.error_optical_flow_px, 6.0);
  EXPECT_DOUBLE_EQ(r.error_histogram_px, 9.0);
}

TEST(Refinement, Rule2OnlyHistogramWithinThresholdGivesTheHistogramBoxAndRestartsOpticalFlow) {
  Refinement ref(params(3));
  auto r = ref.decide(kPredicted, shifted(10, 0), shifted(2, 2));  // E_OF == thr counts as outside (>=)
  EXPECT_EQ(r.decision, Decision::kHistogramOnly);
  EXPECT_EQ(r.output_px, shifted(2, 2));
  EXPECT_TRUE(r.reinit_optical_flow);
  EXPECT_FALSE(r.reinit_all);
  // No optical-flow box at all (every point lost) is the same decision.
  r = ref.decide(kPredicted, std::nullopt, shifted(2, 2));
  EXPECT_EQ(r.decision, Decision::kHistogramOnly);
  EXPECT_TRUE(std::isinf(r.error_optical_flow_px));
}

TEST(Refinement, Rule3OnlyOpticalFlowWithinThresholdGivesTheOpticalFlowBoxAndCountsMistracking) {
  Refinement ref(params(3));
  auto r = ref.decide(kPredicted, shifted(1, 1), shifted(20, 0));
  EXPECT_EQ(r.decision, Decision::kOpticalFlowOnly);
  EXPECT_EQ(r.output_px, shifted(1, 1));
  EXPECT_FALSE(r.reinit_optical_flow);
  EXPECT_EQ(r.mistracking_run, 1);
  r = ref.decide(kPredicted, shifted(1, 1), std::nullopt);
  EXPECT_EQ(r.decision, Decision::kOpticalFlowOnly);
  EXPECT_EQ(r.mistracking_run, 2);
  EXPECT_FALSE(r.reinit_all);
  // Third in a row: tracking failure by mistracking, every process restarts on the output.
  r = ref.decide(kPredicted, shifted(1, 1), shifted(20, 0));
  EXPECT_TRUE(r.reinit_all);
  EXPECT_EQ(r.output_px, shifted(1, 1));
  EXPECT_EQ(ref.mistracking_run(), 0);
}

TEST(Refinement, Rule4NeitherWithinThresholdGivesThePredictionAndRestartsWhenRepeated) {
  Refinement ref(params(2));
  auto r = ref.decide(kPredicted, shifted(30, 0), std::nullopt);
  EXPECT_EQ(r.decision, Decision::kNeitherAgrees);
  EXPECT_EQ(r.output_px, kPredicted);
  EXPECT_FALSE(r.reinit_all);
  r = ref.decide(kPredicted, std::nullopt, std::nullopt);
  EXPECT_EQ(r.decision, Decision::kNeitherAgrees);
  EXPECT_TRUE(r.reinit_all);
  EXPECT_EQ(r.output_px, kPredicted);
}

TEST(Refinement, AGoodDecisionEndsTheMistrackingRun) {
  Refinement ref(params(3));
  ref.decide(kPredicted, shifted(1, 0), shifted(50, 0));  // rule 3
  ref.decide(kPredicted, shifted(50, 0), shifted(50, 0)); // rule 4
  EXPECT_EQ(ref.mistracking_run(), 2);
  auto r = ref.decide(kPredicted, shifted(50, 0), shifted(1, 0));  // rule 2 resets
  EXPECT_EQ(r.mistracking_run, 0);
  ref.decide(kPredicted, shifted(1, 0), shifted(50, 0));
  ref.decide(kPredicted, shifted(50, 0), shifted(50, 0));
  r = ref.decide(kPredicted, shifted(1, 0), shifted(1, 0));  // rule 1 resets
  EXPECT_EQ(r.mistracking_run, 0);
  EXPECT_FALSE(r.reinit_all);
  // Rules 3 and 4 alternating are one run of mistracking.
  ref.decide(kPredicted, shifted(1, 0), shifted(50, 0));
  ref.decide(kPredicted, shifted(50, 0), shifted(50, 0));
  r = ref.decide(kPredicted, shifted(1, 0), shifted(50, 0));
  EXPECT_TRUE(r.reinit_all);
  ref.decide(kPredicted, shifted(50, 0), shifted(50, 0));
  ref.reset();
  EXPECT_EQ(ref.mistracking_run(), 0);
}

TEST(Refinement, DecisionNames) {
  EXPECT_STREQ(to_string(Decision::kBothAgree), "both-agree");
  EXPECT_STREQ(to_string(Decision::kHistogramOnly), "histogram-only");
  EXPECT_STREQ(to_string(Decision::kOpticalFlowOnly), "optical-flow-only");
  EXPECT_STREQ(to_string(Decision::kNeitherAgrees), "neither-agrees");
}

}  // namespace
}  // namespace skytrack::tinydrone

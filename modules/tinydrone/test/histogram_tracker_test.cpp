#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/tinydrone/histogram_tracker.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"
#include "synthetic_sequence.hpp"

namespace skytrack::tinydrone {
namespace {

using testing::centre_distance_px;
using testing::SceneParams;
using testing::SyntheticScene;

TEST(HistogramTracker, BhattacharyyaCoefficientOfTwoGaussians) {
  EXPECT_DOUBLE_EQ(bhattacharyya_similarity({100, 10}, {100, 10}), 1.0);
  // Equal spreads: D_B = dm^2 / (8 s^2) -> exp(-400 / 800).
  EXPECT_NEAR(bhattacharyya_similarity({100, 10}, {120, 10}), std::exp(-0.5), 1e-12);
  // Equal means: D_B = 1/2 ln((s1^2 + s2^2) / (2 s1 s2)) -> (10^2 + 20^2) / 400 = 1.25.
  EXPECT_NEAR(bhattacharyya_similarity({50, 10}, {50, 20}), std::exp(-0.5 * std::log(1.25)), 1e-12);
  EXPECT_DOUBLE_EQ(bhattacharyya_similarity({50, 10}, {80, 20}), bhattacharyya_similarity({80, 20}, {50, 10}));
}

TEST(HistogramTracker, FindsTheBlobAroundAnOffsetPrediction) {
  const SyntheticScene scene(SceneParams{});
  HistogramTracker h;
  ASSERT_TRUE(h.init(to_grey(scene.frame(0)), scene.truth(0)).ok());
  EXPECT_GT(h.model().mean, 130.0);  // the blob is brighter than the 110 grey-level sky
  for (int k = 1; k <= 40; ++k) {
    // The prediction misses by 6 px: the histogram box must come back to the target.
    const cv::Rect2d truth = scene.truth(k);
    const cv::Rect2d predicted(truth.x + 6, truth.y - 3, truth.width, truth.height);
    const auto box = h.track(to_grey(scene.frame(k)), predicted);
    ASSERT_TRUE(box.has_value()) << "frame " << k;
    // The corners' centroid, not the blob's centre: well within the decision threshold (alpha 1.5 x diagonal).
    EXPECT_LT(centre_distance_px(*box, truth), 0.2 * std::hypot(truth.width, truth.height)) << "frame " << k;
    EXPECT_EQ(box->size(), predicted.size());
    EXPECT_FALSE(h.last_positives().empty());
  }
}

TEST(HistogramTracker, FindsNothingWhereTheTargetIsNotAndUpdatesItsModel) {
  const SyntheticScene scene(SceneParams{});
  HistogramTracker h;
  ASSERT_TRUE(h.init(to_grey(scene.frame(0)), scene.truth(0)).ok());
  const LuminanceModel before = h.model();
  EXPECT_FALSE(h.track(to_grey(scene.frame(5, /*target_visible=*/false)), scene.truth(5)).has_value());
  EXPECT_FALSE(h.update_model(scene.truth(5)));  // no positive point: the model stays
  EXPECT_EQ(h.model().mean, before.mean);
  // A dimmer target: the positive points pull the model towards it.
  SceneParams dim;
  dim.target_contrast = 60.0;
  const SyntheticScene dimmer(dim);
  ASSERT_TRUE(h.track(to_grey(dimmer.frame(5)), dimmer.truth(5)).has_value());
  ASSERT_TRUE(h.update_model(dimmer.truth(5)));
  EXPECT_LT(h.model().mean, before.mean);
}

TEST(HistogramTracker, RejectsBadInput) {
  HistogramTracker h;
  EXPECT_FALSE(h.init(cv::Mat(), {0, 0, 5, 5}).ok());
  EXPECT_FALSE(h.init(cv::Mat(40, 40, CV_8UC3), {0, 0, 5, 5}).ok());
  EXPECT_FALSE(h.init(cv::Mat(40, 40, CV_8UC1), {0, 0, -1, 5}).ok());
  const auto flat = h.init(cv::Mat(40, 40, CV_8UC1, cv::Scalar(7)), {10, 10, 10, 10});
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.error().message.find("no corner"), std::string::npos);
  EXPECT_FALSE(h.track(cv::Mat(40, 40, CV_8UC1, cv::Scalar(7)), {10, 10, 10, 10}).has_value());
}

}  // namespace
}  // namespace skytrack::tinydrone

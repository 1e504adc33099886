#include "skytrack/vision/colour_model.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace skytrack::vision {
namespace {

TEST(ColourModel, ScoresTheLearnedColoursHighAndOthersLow) {
  // A dark-blue target and a light distractor of the same size on green grass.
  cv::Mat img(200, 300, CV_8UC3, cv::Scalar(40, 140, 60));
  const cv::Rect2d target(40, 50, 30, 60), distractor(200, 50, 30, 60);
  img(cv::Rect(target)).setTo(cv::Scalar(120, 40, 30));
  img(cv::Rect(distractor)).setTo(cv::Scalar(230, 215, 205));
  ColourModel model;
  EXPECT_TRUE(model.empty());
  EXPECT_DOUBLE_EQ(model.score(img, target), 0.5);
  model.learn(img, target, 1.0);
  EXPECT_NEAR(model.score(img, target), 1.0, 1e-9);
  EXPECT_NEAR(model.score(img, distractor), 0.0, 1e-9);
  // Half target, half grass: Bhattacharyya coefficient sqrt(0.5 * 1) = 0.707.
  EXPECT_NEAR(model.score(img, cv::Rect2d(40, 20, 30, 60)), std::sqrt(0.5), 0.02);
  EXPECT_DOUBLE_EQ(model.score(img, cv::Rect2d(400, 400, 10, 10)), 0.0);  // outside the image
}

TEST(ColourModel, BlendsWithTheLearningRateAndHandlesGrey) {
  cv::Mat grey(100, 100, CV_8U, cv::Scalar(20));
  grey(cv::Rect(0, 0, 50, 100)).setTo(200);
  ColourModel model;
  model.learn(grey, cv::Rect2d(0, 0, 50, 100), 1.0);      // all bright
  model.learn(grey, cv::Rect2d(50, 0, 50, 100), 0.25);    // a quarter dark
  // Model = 0.75 bright + 0.25 dark; a dark box scores sqrt(0.25) = 0.5, a bright one sqrt(0.75).
  EXPECT_NEAR(model.score(grey, cv::Rect2d(60, 0, 30, 100)), 0.5, 1e-9);
  EXPECT_NEAR(model.score(grey, cv::Rect2d(10, 0, 30, 100)), std::sqrt(0.75), 1e-9);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_DOUBLE_EQ(model.score(bgr, cv::Rect2d(10, 0, 30, 100)), 0.5);  // another channel count: no opinion
  model.reset();
  EXPECT_TRUE(model.empty());
}

TEST(ColourModel, SamplesLargeBoxesOnAGrid) {
  cv::Mat img(1000, 1000, CV_8UC3, cv::Scalar(10, 10, 10));
  ColourModel model(256);
  model.learn(img, cv::Rect2d(0, 0, 1000, 1000), 1.0);
  EXPECT_NEAR(model.score(img, cv::Rect2d(100, 100, 800, 800)), 1.0, 1e-9);
}

TEST(ColourEvidence, TargetColoursScoreTheirShareAndBackgroundOrUnseenColoursNothing) {
  // A red target (30 x 60) on green grass, a beige wall never seen elsewhere in the image's right part.
  cv::Mat img(200, 300, CV_8UC3, cv::Scalar(40, 140, 60));
  const cv::Rect2d target(40, 50, 30, 60);
  img(cv::Rect(target)).setTo(cv::Scalar(30, 30, 190));
  img(cv::Rect(200, 0, 100, 200)).setTo(cv::Scalar(140, 160, 175));
  ColourEvidence model;
  EXPECT_TRUE(model.empty());
  EXPECT_DOUBLE_EQ(model.evidence(img, target), 0.0);
  model.learn(img, target, 1.0);
  // Red is only in the box, so P(target | red) = 1 (CVPR 2015 eq. 2): every pixel is evidence.
  EXPECT_NEAR(model.evidence(img, target), 1.0, 1e-9);
  // A box half on the target: half the evidence.
  EXPECT_NEAR(model.evidence(img, cv::Rect2d(40, 80, 30, 60)), 0.5, 0.02);
  EXPECT_NEAR(model.evidence(img, cv::Rect2d(100, 50, 30, 60)), 0.0, 1e-9) << "grass: the surroundings' colour";
  EXPECT_NEAR(model.evidence(img, cv::Rect2d(220, 50, 30, 60)), 0.0, 1e-9) << "a colour never seen: no evidence";
  EXPECT_DOUBLE_EQ(model.evidence(img, cv::Rect2d(400, 400, 10, 10)), 0.0);  // outside the image
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  EXPECT_DOUBLE_EQ(model.evidence(grey, target), 0.0) << "another channel count";
  model.reset();
  EXPECT_TRUE(model.empty());
}

TEST(ColourEvidence, ColoursSharedWithTheSurroundingsCountByTheirOdds) {
  // Grey image: the box (20 x 20 at the centre) is half bright, half dark; its surroundings (the
  // 40 x 40 square around it, less the box: 1200 px) are all dark. Bright: P = 1. Dark: 200 px in the
  // box against 1200 around, P = 200 / 1400, no evidence. The box's evidence is 0.5.
  cv::Mat grey(100, 100, CV_8U, cv::Scalar(20));
  grey(cv::Rect(40, 40, 10, 20)).setTo(200);
  ColourEvidence model(1 << 20, 2.0);
  const cv::Rect2d box(40, 40, 20, 20);
  model.learn(grey, box, 1.0);
  EXPECT_NEAR(model.evidence(grey, box), 0.5, 1e-9);
  // Blending: after learning a dark box at rate 0.5 the bright colour is still only the target's.
  model.learn(grey, cv::Rect2d(0, 0, 20, 20), 0.5);
  EXPECT_NEAR(model.evidence(grey, cv::Rect2d(40, 40, 10, 20)), 1.0, 1e-9);
}

TEST(ColourEvidence, CentroidIsWhereTheTargetsColoursAre) {
  cv::Mat img(200, 300, CV_8UC3, cv::Scalar(40, 140, 60));
  const cv::Rect2d target(100, 60, 20, 40);
  img(cv::Rect(target)).setTo(cv::Scalar(30, 30, 190));
  ColourEvidence model(1 << 20);
  model.learn(img, target, 1.0);
  // A box shifted 10 px right holds the target's right half: the centroid is the centre of that half.
  auto c = model.centroid(img, cv::Rect2d(110, 60, 20, 40));
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->x, 115.0, 1e-9);
  EXPECT_NEAR(c->y, 80.0, 1e-9);
  EXPECT_FALSE(model.centroid(img, cv::Rect2d(200, 60, 20, 40)).has_value()) << "no target colour in the box";
}

}  // namespace
}  // namespace skytrack::vision

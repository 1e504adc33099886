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

}  // namespace
}  // namespace skytrack::vision

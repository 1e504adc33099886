// good_features against cv::goodFeaturesToTrack: the same corners in the same order, to the bit, on
// textures, plateaus (equal eigenvalues: the tie order), blank and tiny images, every spacing.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "../src/corners.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::detection::detail {
namespace {

void expect_same_as_opencv(const cv::Mat& grey, int max_corners, double quality, double min_distance, const std::string& what) {
  std::vector<cv::Point2f> want;
  cv::goodFeaturesToTrack(grey, want, max_corners, quality, min_distance);
  cv::Mat eig;
  std::vector<std::pair<float, int32_t>> cand;
  std::vector<std::vector<cv::Point2f>> grid;
  std::vector<cv::Point2f> got;
  good_features(grey, max_corners, quality, min_distance, got, {&eig, &cand, &grid});
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) ASSERT_EQ(got[i], want[i]) << what << ", corner " << i;
}

cv::Mat texture(cv::Size size, uint64_t seed, double blur) {
  Rng rng(seed, "corners texture");
  cv::Mat noise(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) noise.at<float>(y, x) = float(rng.normal());
  if (blur > 0.0) cv::GaussianBlur(noise, noise, cv::Size(), blur);
  cv::Mat out;
  cv::normalize(noise, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  return out;
}

TEST(GoodFeatures, MatchOpenCvOnTextures) {
  int k = 0;
  for (const cv::Size size : {cv::Size(640, 360), cv::Size(320, 180), cv::Size(97, 61)})
    for (const double blur : {0.0, 1.5, 4.0})
      for (const auto& [n, q, d] : {std::tuple{200, 0.005, 7.0}, std::tuple{400, 0.01, 3.5}, std::tuple{50, 0.1, 0.0},
                                    std::tuple{0, 0.02, 2.5}, std::tuple{1000, 0.001, 1.0}})
        expect_same_as_opencv(texture(size, uint64_t(++k), blur), n, q, d,
                              std::to_string(size.width) + "x" + std::to_string(size.height) + " blur " + std::to_string(blur) +
                                  " n " + std::to_string(n) + " d " + std::to_string(d));
}

TEST(GoodFeatures, MatchOpenCvOnPlateausAndEdgeCases) {
  // Repeated patterns give many equal eigenvalues: the order of ties is OpenCV's.
  cv::Mat checker(120, 160, CV_8U);
  for (int y = 0; y < checker.rows; ++y)
    for (int x = 0; x < checker.cols; ++x) checker.at<uchar>(y, x) = ((x / 8 + y / 8) % 2) ? 200 : 40;
  expect_same_as_opencv(checker, 100, 0.01, 5.0, "checker");
  expect_same_as_opencv(checker, 0, 0.01, 0.0, "checker, all, no spacing");
  cv::Mat squares(90, 90, CV_8U, cv::Scalar(90));
  for (int i = 0; i < 5; ++i) cv::rectangle(squares, cv::Rect(5 + 17 * i, 10, 9, 9), cv::Scalar(220), cv::FILLED);
  expect_same_as_opencv(squares, 30, 0.05, 3.0, "squares");
  expect_same_as_opencv(cv::Mat(50, 60, CV_8U, cv::Scalar(128)), 200, 0.005, 7.0, "blank");
  expect_same_as_opencv(texture({3, 3}, 99, 0.0), 10, 0.01, 1.0, "3x3");
  expect_same_as_opencv(texture({1, 7}, 98, 0.0), 10, 0.01, 1.0, "1x7");
  const cv::Mat big = texture({200, 150}, 97, 1.0);
  expect_same_as_opencv(big(cv::Rect(13, 7, 150, 101)), 200, 0.005, 7.0, "a view into a larger image");
}

}  // namespace
}  // namespace skytrack::detection::detail

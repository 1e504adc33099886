// foreground_components against OpenCV's connectedComponentsWithStats on the whole mask: the same
// components, in the same order, with the same statistics and the centroids equal to the bit.

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "../src/components.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::detection::detail {
namespace {

void expect_same_as_opencv(const cv::Mat& mask, const std::string& what) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Component> got, library;
  cv::Mat l2, s2, c2;
  foreground_components(mask, got, l2, s2, c2);
  opencv_components(mask, library, l2, s2, c2);  // the library path (use_opencv_components)
  ASSERT_EQ(int(got.size()), n - 1) << what;
  ASSERT_EQ(library.size(), got.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(library[i].area, got[i].area);
    EXPECT_EQ(library[i].centroid, got[i].centroid);
  }
  for (int i = 1; i < n; ++i) {
    const Component& c = got[std::size_t(i - 1)];
    SCOPED_TRACE(what + ", component " + std::to_string(i));
    EXPECT_EQ(c.left, stats.at<int>(i, cv::CC_STAT_LEFT));
    EXPECT_EQ(c.top, stats.at<int>(i, cv::CC_STAT_TOP));
    EXPECT_EQ(c.width, stats.at<int>(i, cv::CC_STAT_WIDTH));
    EXPECT_EQ(c.height, stats.at<int>(i, cv::CC_STAT_HEIGHT));
    EXPECT_EQ(c.area, stats.at<int>(i, cv::CC_STAT_AREA));
    EXPECT_EQ(c.centroid.x, centroids.at<double>(i, 0));  // exactly, not near
    EXPECT_EQ(c.centroid.y, centroids.at<double>(i, 1));
  }
}

TEST(ForegroundComponents, MatchOpenCvOnSparseMasksOfEverySize) {
  Rng rng(7, "components");
  // Odd and even sizes (the 2x2 blocks' alignment), blobs of every shape touching every border,
  // bands one empty row apart, single pixels at odd positions.
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + int(rng.uniform(0.0, 120.0)), cols = 1 + int(rng.uniform(0.0, 160.0));
    cv::Mat mask(rows, cols, CV_8U, cv::Scalar(0));
    const int blobs = int(rng.uniform(0.0, 12.0));
    for (int b = 0; b < blobs; ++b) {
      const int x = int(rng.uniform(-4.0, cols + 0.0)), y = int(rng.uniform(-4.0, rows + 0.0));
      const int w = 1 + int(rng.uniform(0.0, 9.0)), h = 1 + int(rng.uniform(0.0, 9.0));
      const cv::Rect r = cv::Rect(x, y, w, h) & cv::Rect(0, 0, cols, rows);
      if (r.empty()) continue;
      if (rng.uniform(0.0, 1.0) < 0.5) {
        mask(r).setTo(rng.uniform(0.0, 1.0) < 0.5 ? 255 : 1);  // any non-zero value is foreground
      } else {
        for (int yy = r.y; yy < r.y + r.height; ++yy)  // ragged, diagonal-connected shapes
          for (int xx = r.x; xx < r.x + r.width; ++xx)
            if (rng.uniform(0.0, 1.0) < 0.45) mask.at<uchar>(yy, xx) = 255;
      }
    }
    expect_same_as_opencv(mask, "trial " + std::to_string(trial) + " (" + std::to_string(cols) + "x" + std::to_string(rows) + ")");
    if (HasFailure()) return;
  }
}

TEST(ForegroundComponents, HandlesEmptyFullAndStripedMasks) {
  expect_same_as_opencv(cv::Mat(36, 64, CV_8U, cv::Scalar(0)), "empty");
  expect_same_as_opencv(cv::Mat(37, 63, CV_8U, cv::Scalar(255)), "full");
  cv::Mat stripes(41, 50, CV_8U, cv::Scalar(0));
  for (int y = 0; y < stripes.rows; y += 2) stripes.row(y).setTo(255);  // bands one empty row apart
  expect_same_as_opencv(stripes, "stripes");
  cv::Mat dots(40, 40, CV_8U, cv::Scalar(0));
  for (int y = 1; y < dots.rows; y += 3)
    for (int x = (y % 2); x < dots.cols; x += 3) dots.at<uchar>(y, x) = 255;
  expect_same_as_opencv(dots, "dots");
  cv::Mat sub = cv::Mat(50, 70, CV_8U, cv::Scalar(0));
  sub(cv::Rect(10, 11, 7, 9)).setTo(255);
  expect_same_as_opencv(sub(cv::Rect(3, 5, 51, 40)), "a view into a larger image");
}

}  // namespace
}  // namespace skytrack::detection::detail

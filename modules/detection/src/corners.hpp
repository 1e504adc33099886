#pragma once

// Shi-Tomasi corners for the motion detector, as cv::goodFeaturesToTrack picks them but faster
// (internal; the tests include it).

#include <opencv2/core.hpp>

#include <cstdint>
#include <utility>
#include <vector>

namespace skytrack::detection::detail {

// Buffers reused across calls (the caller owns them).
struct CornerScratch {
  cv::Mat* eig;
  std::vector<std::pair<float, int32_t>>* candidates;  // (eigenvalue, raster index)
  std::vector<std::vector<cv::Point2f>>* grid;
};

// Exactly cv::goodFeaturesToTrack(grey, out, max_corners, quality, min_distance) of OpenCV 4.6 (no
// mask, 3x3 blocks, 3x3 Sobel, no Harris): the same corners in the same order.
//
// Why not call it: after the eigenvalue map (cv::cornerMinEigenVal, called here too) it thresholds
// the map, dilates it, collects every local maximum and sorts them all, then walks the sorted list
// until max_corners are spaced min_distance apart. On the detector's textured 640x360 frames that is
// thousands of maxima for 200 corners. Here the threshold and the 3x3 maximum test are one pass, and
// the maxima are sorted only as far as the walk needs, in OpenCV's order (eigenvalue descending, ties
// by the later pixel first, which makes it a total order: a partial sort gives the same prefix).
void good_features(const cv::Mat& grey, int max_corners, double quality, double min_distance, std::vector<cv::Point2f>& out,
                   CornerScratch scratch);

}  // namespace skytrack::detection::detail

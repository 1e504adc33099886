#pragma once

// The foreground blobs' statistics for the motion detector, fast on a sparse mask (internal; the
// tests include it).

#include <opencv2/core.hpp>

#include <vector>

namespace skytrack::detection::detail {

struct Component {
  int left = 0, top = 0, width = 0, height = 0;  // bounding box, pixels
  int area = 0;                                  // pixels
  cv::Point2d centroid;                          // mean pixel position
};

// The 8-connected components of a binary 8-bit mask (every non-zero pixel is foreground), without
// the background: exactly what cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8,
// CV_32S) reports for labels 1..n-1, in its order, the centroids equal to the bit.
//
// Why not call it on the whole mask: OpenCV (4.6, Bolelli's Spaghetti) also gathers the background's
// statistics, a pass over every pixel. On the detector's 640x360 mask with a few hundred foreground
// pixels that was 1.5 ms of its 11 ms. Here it runs on the bands of rows that hold foreground,
// cropped to their columns, which gives the same components in the same order: its labels follow
// the first 2x2 block of each component in raster order, so the bands start on even rows and the
// crops on even columns, and a band ends where a row is empty (nothing connects across one). A
// crop's integer pixel sums are recovered from its centroids and shifted, so the centroids are
// those of the whole mask's pass, not just close to them.
void foreground_components(const cv::Mat& mask, std::vector<Component>& out, cv::Mat& labels_scratch,
                           cv::Mat& stats_scratch, cv::Mat& centroids_scratch);

// The library path: cv::connectedComponentsWithStats on the whole mask, labels 1..n-1 (the motion
// detector's use_opencv_components).
void opencv_components(const cv::Mat& mask, std::vector<Component>& out, cv::Mat& labels_scratch, cv::Mat& stats_scratch,
                       cv::Mat& centroids_scratch);

}  // namespace skytrack::detection::detail

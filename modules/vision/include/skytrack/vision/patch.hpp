#pragma once
// Sub-pixel image patch sampling for correlation-filter trackers.
//
// Coordinates are continuous image coordinates with the top-left origin of the box convention:
// pixel (i, j) covers [j, j+1) x [i, i+1), so the centre of a box (x, y, w, h) is (x + w/2, y + h/2).

#include <opencv2/core.hpp>

namespace skytrack::vision {

class PatchSampler {
 public:
  // Resamples the region of `image` centred at centre_px, of size region_px (image pixels, may
  // extend past the image: borders are replicated), into `out` of out_size pixels, keeping the
  // image's type. Bilinear; when the region is at least twice as large as out_size, the image is
  // first reduced with an exact integer area filter so that downsampling does not alias.
  void sample(const cv::Mat& image, cv::Point2d centre_px, cv::Size2d region_px, cv::Size out_size, cv::Mat& out);

 private:
  cv::Mat crop_, reduced_;
};

}  // namespace skytrack::vision

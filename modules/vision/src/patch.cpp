#include "skytrack/vision/patch.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"

namespace skytrack::vision {

void PatchSampler::sample(const cv::Mat& image, cv::Point2d centre, cv::Size2d region, cv::Size out_size, cv::Mat& out) {
  SKYTRACK_CHECK(!image.empty() && out_size.width > 0 && out_size.height > 0 && region.width > 0 && region.height > 0,
                 "PatchSampler::sample: empty image or region");
  const double sx = region.width / out_size.width, sy = region.height / out_size.height;
  const double left = centre.x - region.width / 2.0, top = centre.y - region.height / 2.0;
  const int k = std::min(sx, sy) >= 2.0 ? int(std::floor(std::min(sx, sy))) : 1;
  if (k == 1) {
    // Output pixel u has its centre at image edge coordinate left + (u + 0.5) sx, i.e. at image
    // pixel-centre coordinate left + (u + 0.5) sx - 0.5.
    const cv::Matx23d M(sx, 0.0, left + 0.5 * sx - 0.5, 0.0, sy, top + 0.5 * sy - 0.5);
    cv::warpAffine(image, out, M, out_size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    return;
  }
  // Integer area reduction first: crop a k-aligned region (borders replicated), reduce it by k.
  const int x0 = int(std::floor(left)) - 2 * k, y0 = int(std::floor(top)) - 2 * k;
  int w = int(std::ceil(left + region.width)) + 2 * k - x0, h = int(std::ceil(top + region.height)) + 2 * k - y0;
  w = (w + k - 1) / k * k;
  h = (h + k - 1) / k * k;
  const cv::Rect want(x0, y0, w, h);
  cv::Rect have = want & cv::Rect(0, 0, image.cols, image.rows);
  if (have.empty()) {
    // The region lies wholly outside the image: replicate the nearest image pixel.
    const int cx = std::clamp(x0 + w / 2, 0, image.cols - 1), cy = std::clamp(y0 + h / 2, 0, image.rows - 1);
    have = cv::Rect(cx, cy, 1, 1);
  }
  const int pad_l = std::max(0, have.x - want.x), pad_t = std::max(0, have.y - want.y);
  const int pad_r = std::max(0, w - pad_l - have.width), pad_b = std::max(0, h - pad_t - have.height);
  const cv::Mat src = image(have);
  const cv::Mat* to_reduce = &src;  // a view of the image when no border is needed
  if (pad_l || pad_t || pad_r || pad_b) {
    cv::copyMakeBorder(src, crop_, pad_t, pad_b, pad_l, pad_r, cv::BORDER_REPLICATE);
    to_reduce = &crop_;
  }
  cv::resize(*to_reduce, reduced_, cv::Size(w / k, h / k), 0, 0, cv::INTER_AREA);
  // Reduced pixel j covers image edge coordinates [x0 + j k, x0 + (j + 1) k).
  const double rx = sx / k, ry = sy / k;
  const cv::Matx23d M(rx, 0.0, (left + 0.5 * sx - x0) / k - 0.5, 0.0, ry, (top + 0.5 * sy - y0) / k - 0.5);
  cv::warpAffine(reduced_, out, M, out_size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
}

}  // namespace skytrack::vision

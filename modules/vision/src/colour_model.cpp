#include "skytrack/vision/colour_model.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::vision {
namespace {

constexpr int kColourBins = 8;   // per channel: 512 joint bins
constexpr int kGreyBins = 32;

cv::Rect clip(const cv::Rect2d& r, const cv::Mat& image) {
  const int x0 = int(std::floor(r.x)), y0 = int(std::floor(r.y));
  const int x1 = int(std::ceil(r.x + r.width)), y1 = int(std::ceil(r.y + r.height));
  return cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, image.cols, image.rows);
}

}  // namespace

void ColourModel::reset() {
  target_.clear();
  channels_ = 0;
}

int ColourModel::bin(const cv::Mat& image, int x, int y) const {
  if (image.channels() == 3) {
    const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
    constexpr int q = 256 / kColourBins;
    return (p[0] / q) * kColourBins * kColourBins + (p[1] / q) * kColourBins + p[2] / q;
  }
  return image.at<unsigned char>(y, x) / (256 / kGreyBins);
}

void ColourModel::histogram(const cv::Mat& image, const cv::Rect& region, std::vector<double>& out) const {
  const int bins = image.channels() == 3 ? kColourBins * kColourBins * kColourBins : kGreyBins;
  out.assign(std::size_t(bins), 0.0);
  if (region.empty()) return;
  const int step = std::max(1, int(std::ceil(std::sqrt(double(region.area()) / max_samples_))));
  double n = 0.0;
  for (int y = region.y; y < region.y + region.height; y += step)
    for (int x = region.x; x < region.x + region.width; x += step) {
      out[std::size_t(bin(image, x, y))] += 1.0;
      n += 1.0;
    }
  if (n > 0.0)
    for (double& v : out) v /= n;
}

void ColourModel::learn(const cv::Mat& image, const cv::Rect2d& box, double rate) {
  const cv::Rect b = clip(box, image);
  if (b.empty()) return;
  histogram(image, b, scratch_t_);
  if (target_.empty() || rate >= 1.0 || channels_ != image.channels()) {
    target_ = scratch_t_;
    channels_ = image.channels();
    return;
  }
  for (std::size_t i = 0; i < target_.size(); ++i) target_[i] = (1.0 - rate) * target_[i] + rate * scratch_t_[i];
}

double ColourModel::score(const cv::Mat& image, const cv::Rect2d& box) const {
  if (target_.empty() || channels_ != image.channels()) return 0.5;
  const cv::Rect b = clip(box, image);
  if (b.empty()) return 0.0;
  histogram(image, b, scratch_t_);
  // Bhattacharyya coefficient between the box's histogram and the target model.
  double s = 0.0;
  for (std::size_t i = 0; i < target_.size(); ++i) s += std::sqrt(scratch_t_[i] * target_[i]);
  return s;
}

}  // namespace skytrack::vision

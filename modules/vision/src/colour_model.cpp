#include "skytrack/vision/colour_model.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::vision {
namespace {

constexpr int kColourBins = 8;   // per channel: 512 joint bins
constexpr int kGreyBins = 32;

int colour_bin(const cv::Mat& image, int x, int y) {
  if (image.channels() == 3) {
    const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
    constexpr int q = 256 / kColourBins;
    return (p[0] / q) * kColourBins * kColourBins + (p[1] / q) * kColourBins + p[2] / q;
  }
  return image.at<unsigned char>(y, x) / (256 / kGreyBins);
}

// Grid step that samples at most max_samples pixels of region.
int sample_step(const cv::Rect& region, int max_samples) {
  return std::max(1, int(std::ceil(std::sqrt(double(region.area()) / max_samples))));
}

int bin_count(const cv::Mat& image) { return image.channels() == 3 ? kColourBins * kColourBins * kColourBins : kGreyBins; }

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

int ColourModel::bin(const cv::Mat& image, int x, int y) const { return colour_bin(image, x, y); }

void ColourModel::histogram(const cv::Mat& image, const cv::Rect& region, std::vector<double>& out) const {
  out.assign(std::size_t(bin_count(image)), 0.0);
  if (region.empty()) return;
  const int step = sample_step(region, max_samples_);
  double n = 0.0;
  for (int y = region.y; y < region.y + region.height; y += step)
    for (int x = region.x; x < region.x + region.width; x += step) {
      out[std::size_t(colour_bin(image, x, y))] += 1.0;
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

void ColourEvidence::reset() {
  target_.clear();
  surround_.clear();
  channels_ = 0;
}

// Pixel counts of region less hole, sampled on a grid of at most max_samples_ points over the region
// and scaled back to pixels, so that counts of regions of different sizes compare.
void ColourEvidence::count(const cv::Mat& image, const cv::Rect& region, const cv::Rect& hole, std::vector<double>& out) const {
  out.assign(std::size_t(bin_count(image)), 0.0);
  if (region.empty()) return;
  const int step = sample_step(region, max_samples_);
  const double weight = double(step) * step;
  for (int y = region.y; y < region.y + region.height; y += step) {
    const bool row_in_hole = y >= hole.y && y < hole.y + hole.height;
    for (int x = region.x; x < region.x + region.width; x += step) {
      if (row_in_hole && x >= hole.x && x < hole.x + hole.width) continue;
      out[std::size_t(colour_bin(image, x, y))] += weight;
    }
  }
}

void ColourEvidence::learn(const cv::Mat& image, const cv::Rect2d& box, double rate) {
  const cv::Rect b = clip(box, image);
  if (b.empty()) return;
  const double gx = 0.5 * (surround_factor_ - 1.0) * box.width, gy = 0.5 * (surround_factor_ - 1.0) * box.height;
  const cv::Rect ring = clip(cv::Rect2d(box.x - gx, box.y - gy, box.width + 2.0 * gx, box.height + 2.0 * gy), image);
  count(image, b, cv::Rect(), scratch_o_);
  count(image, ring, b, scratch_s_);
  if (target_.empty() || rate >= 1.0 || channels_ != image.channels()) {
    target_ = scratch_o_;
    surround_ = scratch_s_;
    channels_ = image.channels();
    return;
  }
  for (std::size_t i = 0; i < target_.size(); ++i) {
    target_[i] = (1.0 - rate) * target_[i] + rate * scratch_o_[i];
    surround_[i] = (1.0 - rate) * surround_[i] + rate * scratch_s_[i];
  }
}

double ColourEvidence::evidence(const cv::Mat& image, const cv::Rect2d& box) const {
  if (target_.empty() || channels_ != image.channels()) return 0.0;
  const cv::Rect b = clip(box, image);
  if (b.empty()) return 0.0;
  const int step = sample_step(b, max_samples_);
  double sum = 0.0;
  int n = 0;
  for (int y = b.y; y < b.y + b.height; y += step)
    for (int x = b.x; x < b.x + b.width; x += step) {
      sum += weight(image, x, y);
      ++n;
    }
  return n > 0 ? sum / n : 0.0;
}

// max(0, 2 P(target | colour) - 1), CVPR 2015 eq. 2; unseen colours (o + s = 0) give P = 1/2, no evidence.
double ColourEvidence::weight(const cv::Mat& image, int x, int y) const {
  const std::size_t k = std::size_t(colour_bin(image, x, y));
  const double o = target_[k], s = surround_[k];
  return o + s > 0.0 ? std::max(0.0, 2.0 * o / (o + s) - 1.0) : 0.0;
}

std::optional<cv::Point2d> ColourEvidence::centroid(const cv::Mat& image, const cv::Rect2d& box) const {
  if (target_.empty() || channels_ != image.channels()) return std::nullopt;
  const cv::Rect b = clip(box, image);
  if (b.empty()) return std::nullopt;
  const int step = sample_step(b, max_samples_);
  double sw = 0.0, sx = 0.0, sy = 0.0;
  for (int y = b.y; y < b.y + b.height; y += step)
    for (int x = b.x; x < b.x + b.width; x += step) {
      const double w = weight(image, x, y);
      sw += w;
      sx += w * (x + 0.5);
      sy += w * (y + 0.5);
    }
  if (sw <= 1e-9) return std::nullopt;
  return cv::Point2d(sx / sw, sy / sw);
}

}  // namespace skytrack::vision

#include "skytrack/tinydrone/optical_flow_tracker.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace skytrack::tinydrone {
namespace {

// Integer pixel region covering a box, clipped to the image.
cv::Rect covering_rect(const cv::Rect2d& box, const cv::Size& image) {
  const int x0 = static_cast<int>(std::floor(box.x));
  const int y0 = static_cast<int>(std::floor(box.y));
  const int x1 = static_cast<int>(std::ceil(box.x + box.width));
  const int y1 = static_cast<int>(std::ceil(box.y + box.height));
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)) & cv::Rect(0, 0, image.width, image.height);
}

cv::Point2d mean_of(const std::vector<cv::Point2d>& v) {
  cv::Point2d m(0, 0);
  for (const auto& p : v) m += p;
  return v.empty() ? m : m * (1.0 / static_cast<double>(v.size()));
}

}  // namespace

std::vector<cv::Point2f> shi_tomasi_corners(const cv::Mat& grey, const cv::Rect2d& box_px, int max_corners,
                                            double quality, double min_distance_px, int block_size) {
  std::vector<cv::Point2f> corners;
  const cv::Rect roi = covering_rect(box_px, grey.size());
  if (roi.width < 2 || roi.height < 2) return corners;
  cv::goodFeaturesToTrack(grey(roi), corners, max_corners, quality, min_distance_px, cv::noArray(),
                          std::min(block_size, std::min(roi.width, roi.height)), /*useHarrisDetector=*/false);
  for (auto& c : corners) c += cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
  return corners;
}

std::vector<cv::Point2f> OpticalFlowTracker::detect_corners(const cv::Mat& grey, const cv::Rect2d& box_px) const {
  return shi_tomasi_corners(grey, box_px, params_.max_points, params_.corner_quality, params_.corner_min_distance_px,
                            params_.corner_block_size);
}

Status OpticalFlowTracker::init(const cv::Mat& grey, const cv::Rect2d& box_px) {
  if (grey.empty() || grey.type() != CV_8UC1)
    return make_error(ErrorCode::kInvalidArgument, "optical-flow tracker: expected a non-empty CV_8UC1 image");
  if (!(box_px.width > 0.0) || !(box_px.height > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "optical-flow tracker: box must have a positive size");
  prev_grey_ = grey;
  box_ = box_px;
  last_motion_ = {0, 0};
  points_ = detect_corners(grey, box_px);
  return {};
}

void OpticalFlowTracker::replenish(const cv::Mat& grey, const cv::Rect2d& box_px) {
  if (grey.empty() || static_cast<int>(points_.size()) >= params_.max_points) return;
  const double min_d2 = params_.corner_min_distance_px * params_.corner_min_distance_px;
  for (const auto& c : detect_corners(grey, box_px)) {
    if (static_cast<int>(points_.size()) >= params_.max_points) break;
    const bool crowded = std::any_of(points_.begin(), points_.end(), [&](const cv::Point2f& p) {
      const cv::Point2f d = p - c;
      return d.x * d.x + d.y * d.y < min_d2;
    });
    if (!crowded) points_.push_back(c);
  }
}

std::optional<cv::Rect2d> OpticalFlowTracker::track(const cv::Mat& grey) {
  if (points_.empty() || prev_grey_.empty() || grey.empty() || grey.type() != CV_8UC1 || grey.size() != prev_grey_.size()) {
    points_.clear();
    prev_grey_ = grey;
    return std::nullopt;
  }
  // Lucas-Kanade on the region around the points only: the pyramids of a few hundred pixels instead
  // of the whole frame are what makes the framework fast at 1280x720.
  cv::Rect2d span = box_;
  for (const auto& p : points_) span |= cv::Rect2d(p.x, p.y, 1.0, 1.0);
  const double m = params_.search_margin_px;
  const cv::Rect region = covering_rect(cv::Rect2d(span.x - m, span.y - m, span.width + 2 * m, span.height + 2 * m), grey.size());
  const cv::Point2f offset(static_cast<float>(region.x), static_cast<float>(region.y));

  std::vector<cv::Point2f> from(points_.size()), to;
  for (std::size_t i = 0; i < points_.size(); ++i) from[i] = points_[i] - offset;
  std::vector<uchar> status;
  std::vector<float> err;
  const cv::Mat prev_roi = prev_grey_(region);
  const cv::Mat cur_roi = grey(region);
  const cv::Size win(params_.lk_window_px, params_.lk_window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params_.lk_max_iterations, params_.lk_epsilon_px);
  cv::calcOpticalFlowPyrLK(prev_roi, cur_roi, from, to, status, err, win, params_.lk_pyramid_levels, criteria, 0,
                           params_.lk_min_eigen);
  std::vector<uchar> back_status;
  std::vector<cv::Point2f> back;
  if (params_.forward_backward_check && !from.empty()) {
    cv::calcOpticalFlowPyrLK(cur_roi, prev_roi, to, back, back_status, err, win, params_.lk_pyramid_levels, criteria, 0,
                             params_.lk_min_eigen);
  }

  std::vector<cv::Point2d> old_pts, new_pts, disp;
  const double fb_max2 = params_.forward_backward_max_px * params_.forward_backward_max_px;
  for (std::size_t i = 0; i < from.size(); ++i) {
    if (!status[i]) continue;
    const cv::Point2f q = to[i] + offset;
    if (q.x < 0 || q.y < 0 || q.x > grey.cols - 1 || q.y > grey.rows - 1) continue;
    if (params_.forward_backward_check) {
      if (!back_status[i]) continue;
      const cv::Point2f d = back[i] - from[i];
      if (d.x * d.x + d.y * d.y > fb_max2) continue;
    }
    old_pts.emplace_back(points_[i]);
    new_pts.emplace_back(q);
    disp.emplace_back(cv::Point2d(q) - cv::Point2d(points_[i]));
  }
  prev_grey_ = grey;
  if (disp.empty()) {
    points_.clear();
    return std::nullopt;
  }

  // Section 3.1: the representative motion is the mean displacement; points far from it are
  // unreliable. Dropping the worst point and re-averaging until every point lies within
  // outlier_distance_px of the mean lets the dominant motion emerge even when the first mean is
  // pulled by a group of outliers (never empties the set: a single point is its own mean).
  std::vector<std::size_t> keep(disp.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = i;
  cv::Point2d mean;
  while (true) {
    std::vector<cv::Point2d> d;
    d.reserve(keep.size());
    for (auto k : keep) d.push_back(disp[k]);
    mean = mean_of(d);
    std::size_t worst = 0;
    double worst_r = -1.0;
    for (std::size_t j = 0; j < keep.size(); ++j) {
      const double r = cv::norm(disp[keep[j]] - mean);
      if (r > worst_r) {
        worst_r = r;
        worst = j;
      }
    }
    if (worst_r <= params_.outlier_distance_px || keep.size() == 1) break;
    keep.erase(keep.begin() + static_cast<std::ptrdiff_t>(worst));
  }

  // The box from the remaining points: it moves with their mean displacement and, where asked, scales
  // with the median ratio of their pairwise distances (as MedianFlow [17], on which section 2.1 builds).
  double scale = 1.0;
  if (params_.estimate_scale && keep.size() >= 2) {
    std::vector<double> ratios;
    for (std::size_t a = 0; a < keep.size(); ++a)
      for (std::size_t b = a + 1; b < keep.size(); ++b) {
        const double d0 = cv::norm(old_pts[keep[a]] - old_pts[keep[b]]);
        if (d0 < 2.0) continue;  // too close for a meaningful ratio
        ratios.push_back(cv::norm(new_pts[keep[a]] - new_pts[keep[b]]) / d0);
      }
    if (!ratios.empty()) {
      std::nth_element(ratios.begin(), ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2), ratios.end());
      scale = std::clamp(ratios[ratios.size() / 2], 1.0 - params_.max_scale_change, 1.0 + params_.max_scale_change);
    }
  }
  const cv::Point2d centre(box_.x + 0.5 * box_.width + mean.x, box_.y + 0.5 * box_.height + mean.y);
  const double w = std::max(1.0, box_.width * scale);
  const double h = std::max(1.0, box_.height * scale);
  box_ = cv::Rect2d(centre.x - 0.5 * w, centre.y - 0.5 * h, w, h);
  last_motion_ = mean;

  std::vector<cv::Point2f> kept;
  kept.reserve(keep.size());
  for (auto k : keep) kept.emplace_back(new_pts[k]);
  points_ = std::move(kept);
  return box_;
}

}  // namespace skytrack::tinydrone

#include "skytrack/tinydrone/histogram_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/tinydrone/optical_flow_tracker.hpp"

namespace skytrack::tinydrone {

double bhattacharyya_similarity(const LuminanceModel& a, const LuminanceModel& b) {
  const double va = a.std * a.std;
  const double vb = b.std * b.std;
  const double sum = va + vb;
  const double dm = a.mean - b.mean;
  const double d_b = dm * dm / (4.0 * sum) + 0.5 * std::log(sum / (2.0 * a.std * b.std));
  return std::exp(-d_b);
}

LuminanceModel HistogramTracker::window_stats(const cv::Mat& grey, const cv::Point2f& p) const {
  const int half = params_.window_px / 2;
  const int cx = static_cast<int>(std::lround(p.x));
  const int cy = static_cast<int>(std::lround(p.y));
  const cv::Rect roi = cv::Rect(cx - half, cy - half, 2 * half + 1, 2 * half + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
  LuminanceModel m;
  if (roi.area() == 0) {
    m.std = params_.min_std;
    return m;
  }
  cv::Scalar mean, stddev;
  cv::meanStdDev(grey(roi), mean, stddev);
  m.mean = mean[0];
  m.std = std::max(stddev[0], params_.min_std);
  return m;
}

Status HistogramTracker::init(const cv::Mat& grey, const cv::Rect2d& box_px) {
  if (grey.empty() || grey.type() != CV_8UC1)
    return make_error(ErrorCode::kInvalidArgument, "histogram tracker: expected a non-empty CV_8UC1 image");
  if (!(box_px.width > 0.0) || !(box_px.height > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "histogram tracker: box must have a positive size");
  const auto corners = shi_tomasi_corners(grey, box_px, params_.max_model_points, params_.corner_quality,
                                          params_.corner_min_distance_px, params_.corner_block_size);
  positives_.clear();
  if (corners.empty()) {
    initialized_ = false;
    return make_error(ErrorCode::kInvalidArgument, "histogram tracker: the target box has no corner to build a model from");
  }
  // Section 3.2: the model is the average and standard deviation of the luminance around the
  // target's feature points; we average the windows' means and standard deviations.
  LuminanceModel m;
  for (const auto& c : corners) {
    const auto w = window_stats(grey, c);
    m.mean += w.mean;
    m.std += w.std;
  }
  m.mean /= static_cast<double>(corners.size());
  m.std /= static_cast<double>(corners.size());
  model_ = m;
  initialized_ = true;
  return {};
}

std::optional<cv::Rect2d> HistogramTracker::track(const cv::Mat& grey, const cv::Rect2d& predicted, double search_factor) {
  positives_.clear();
  if (!initialized_ || grey.empty() || grey.type() != CV_8UC1) return std::nullopt;
  const double sw = std::max(params_.min_search_px, params_.search_scale * search_factor * predicted.width);
  const double sh = std::max(params_.min_search_px, params_.search_scale * search_factor * predicted.height);
  const double cx = predicted.x + 0.5 * predicted.width;
  const double cy = predicted.y + 0.5 * predicted.height;
  search_region_ = cv::Rect2d(cx - 0.5 * sw, cy - 0.5 * sh, sw, sh);
  const auto corners = shi_tomasi_corners(grey, search_region_, params_.max_candidates, params_.corner_quality,
                                          params_.corner_min_distance_px, params_.corner_block_size);
  for (const auto& c : corners) {
    HistogramPoint hp{c, window_stats(grey, c), 0.0};
    hp.similarity = bhattacharyya_similarity(hp.window, model_);
    if (hp.similarity >= params_.min_similarity) positives_.push_back(hp);
  }
  if (positives_.empty()) return std::nullopt;

  // The positive points give the box: mean-shift over the positive points (weighted by their
  // similarity, radius half the predicted diagonal) from every positive point, keeping the mode
  // that gathers the most weight, so that a stray background point does not pull the box.
  const double radius = std::max(2.0, 0.5 * std::hypot(predicted.width, predicted.height));
  const double r2 = radius * radius;
  cv::Point2d best_mode;
  double best_weight = -1.0;
  for (const auto& start : positives_) {
    cv::Point2d c(start.p_px);
    double weight = 0.0;
    for (int it = 0; it < 10; ++it) {
      cv::Point2d acc(0, 0);
      double w = 0.0;
      for (const auto& q : positives_) {
        const cv::Point2d d = cv::Point2d(q.p_px) - c;
        if (d.x * d.x + d.y * d.y > r2) continue;
        acc += cv::Point2d(q.p_px) * q.similarity;
        w += q.similarity;
      }
      if (w <= 0.0) break;  // the shifted centre left every point: keep the last one
      weight = w;
      const cv::Point2d next = acc * (1.0 / w);
      const double shift = cv::norm(next - c);
      c = next;
      if (shift < 0.05) break;
    }
    if (weight > best_weight) {
      best_weight = weight;
      best_mode = c;
    }
  }
  return cv::Rect2d(best_mode.x - 0.5 * predicted.width, best_mode.y - 0.5 * predicted.height, predicted.width,
                    predicted.height);
}

bool HistogramTracker::update_model(const cv::Rect2d& box_px) {
  double mean = 0.0, sd = 0.0;
  int n = 0;
  for (const auto& p : positives_) {
    if (!box_px.contains(cv::Point2d(p.p_px))) continue;
    mean += p.window.mean;
    sd += p.window.std;
    ++n;
  }
  if (n == 0) return false;
  // Section 3.2: "fine-tuning the average and standard deviation of the luminance values of the
  // positive feature points": a running average with weight update_rate.
  const double a = params_.update_rate;
  model_.mean = (1.0 - a) * model_.mean + a * mean / n;
  model_.std = (1.0 - a) * model_.std + a * sd / n;
  return true;
}

}  // namespace skytrack::tinydrone

#pragma once
// Histogram tracker of seed 004 (Son et al. 2021), section 3.2. The model is the luminance
// "histogram" of the target summarised, as the paper does, by its mean and standard deviation
// around the target's Shi-Tomasi feature points. Each frame the corners of the search region are
// scored against the model, the positive ones locate the box, and the model is fine-tuned
// periodically from the positive points.
//
// Scoring (the paper names no measure): the mean and standard deviation describe a Gaussian
// luminance distribution, so a candidate window and the model are compared with the Bhattacharyya
// coefficient of the two Gaussians, BC = exp(-D_B),
//   D_B = (mu_1 - mu_2)^2 / (4 (s_1^2 + s_2^2)) + 1/2 ln((s_1^2 + s_2^2) / (2 s_1 s_2)),
// the histogram-overlap measure of mean-shift tracking [9] evaluated on the two fitted histograms;
// a point is positive when BC >= min_similarity.

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::tinydrone {

struct HistogramParams {
  int window_px = 7;                   // side of the luminance window centred on each feature point, px; implementation choice
  double min_std = 2.0;                // floor of a window's standard deviation, grey levels (keeps D_B finite on flat windows)
  int max_model_points = 40;           // corners of the target that form the model
  int max_candidates = 100;            // corners of the search region scored per frame
  double corner_quality = 0.01;        // Shi-Tomasi quality level, relative to the best corner in the region
  double corner_min_distance_px = 2.0; // least spacing of corners, px
  int corner_block_size = 3;           // Shi-Tomasi structure-tensor window, px
  double search_scale = 3.0;           // search region = this times the predicted box, centred on it
  double min_search_px = 24.0;         // least side of the search region, px (a 10x8 target still gets a useful region)
  double min_similarity = 0.8;         // Bhattacharyya coefficient from which a point is positive
  int update_period_frames = 5;        // section 3.2: the model is fine-tuned every this many frames
  double update_rate = 0.2;            // weight of the positive points in a model update ("fine-tuning")

  template <class V>
  void visit(V& v) {
    v.field("window_px", window_px, 3, 101);
    v.field("min_std", min_std, 0.01, 128.0);
    v.field("max_model_points", max_model_points, 1, 10000);
    v.field("max_candidates", max_candidates, 1, 100000);
    v.field("corner_quality", corner_quality, 1e-6, 1.0);
    v.field("corner_min_distance_px", corner_min_distance_px, 0.0, 1000.0);
    v.field("corner_block_size", corner_block_size, 2, 31);
    v.field("search_scale", search_scale, 1.0, 100.0);
    v.field("min_search_px", min_search_px, 1.0, 100000.0);
    v.field("min_similarity", min_similarity, 0.0, 1.0);
    v.field("update_period_frames", update_period_frames, 1, 100000);
    v.field("update_rate", update_rate, 0.0, 1.0);
  }
};

// Mean and standard deviation of luminance, grey levels.
struct LuminanceModel {
  double mean = 0.0;
  double std = 0.0;
};

// Bhattacharyya coefficient of the two Gaussian luminance distributions, in (0, 1].
double bhattacharyya_similarity(const LuminanceModel& a, const LuminanceModel& b);

struct HistogramPoint {
  cv::Point2f p_px;         // corner position
  LuminanceModel window;    // luminance of the window centred on it
  double similarity = 0.0;  // against the model
};

class HistogramTracker {
 public:
  explicit HistogramTracker(const HistogramParams& params = {}) : params_(params) {}

  // Learns the model from the corners of box_px. Errors: grey not CV_8UC1, box of non-positive
  // size, a box with no corner at all (a flat patch has no histogram features).
  Status init(const cv::Mat& grey, const cv::Rect2d& box_px);
  // Searches the region around predicted_px (search_scale x search_factor times its size) and returns
  // B_H: a box of the predicted size centred on the densest cluster of positive points, or
  // std::nullopt when no point is positive.
  std::optional<cv::Rect2d> track(const cv::Mat& grey, const cv::Rect2d& predicted_px, double search_factor = 1.0);
  // Fine-tunes the model with the positive points of the last track() that lie inside box_px
  // (the framework's output). Returns false when none does. The caller chooses when.
  bool update_model(const cv::Rect2d& box_px);

  [[nodiscard]] const LuminanceModel& model() const { return model_; }
  [[nodiscard]] const std::vector<HistogramPoint>& last_positives() const { return positives_; }
  [[nodiscard]] cv::Rect2d last_search_region() const { return search_region_; }
  [[nodiscard]] bool initialized() const { return initialized_; }
  [[nodiscard]] const HistogramParams& params() const { return params_; }

 private:
  LuminanceModel window_stats(const cv::Mat& grey, const cv::Point2f& p) const;

  HistogramParams params_;
  LuminanceModel model_;
  std::vector<HistogramPoint> positives_;
  cv::Rect2d search_region_;
  bool initialized_ = false;
};

}  // namespace skytrack::tinydrone

#pragma once
// Optical-flow tracker of seed 004 (Son et al. 2021), section 3.1: Shi-Tomasi corners [24] in the
// target box, tracked by the pyramidal iterative Lucas-Kanade method (eq. 1, Bouguet [7]); the
// target's motion is the mean displacement of its points, points whose displacement differs much
// from it are dropped, the box follows the remaining points, and new corners are added periodically.

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::tinydrone {

struct OpticalFlowParams {
  int max_points = 40;                 // most feature points kept; implementation choice (a tiny target holds a few)
  double corner_quality = 0.01;        // Shi-Tomasi quality level, relative to the best corner in the box; OpenCV's usual value
  double corner_min_distance_px = 2.0; // least spacing of corners, px; small so that a 10x8 px target still yields several
  int corner_block_size = 3;           // Shi-Tomasi structure-tensor window, px
  int lk_window_px = 9;                // Lucas-Kanade window side (eq. 1: 2 w_x + 1), px; small, as section 2.1 argues for tiny targets
  int lk_pyramid_levels = 2;           // pyramid levels above the image (Bouguet [7]); reach about 2^3 * window/2 px. Measured: at level 3 a 14x8 px target fades into the background
  int lk_max_iterations = 20;          // Lucas-Kanade iterations per level
  double lk_epsilon_px = 0.03;         // Lucas-Kanade stop when the update is smaller, px
  double lk_min_eigen = 1e-4;          // OpenCV's threshold on the normalised minimum eigenvalue of the window
  double outlier_distance_px = 1.0;    // section 3.1: points whose displacement differs from the mean by more are dropped, px
  int replenish_period_frames = 5;     // section 3.1: corners are re-extracted every this many frames
  bool estimate_scale = false;         // also scale the box by the median ratio of point distances (MedianFlow [17]); off: section 3.1 estimates a translation, and on tiny targets the point spread grows (measured)
  double max_scale_change = 0.1;       // largest relative size change per frame from the point spread
  double search_margin_px = 48.0;      // image region around the points given to Lucas-Kanade, px (bounds the motion found)
  bool forward_backward_check = false; // beyond seed 004: also drop points whose backward track misses (Kalal [17]); off in the paper's framework
  double forward_backward_max_px = 1.0;// forward-backward error above which a point is dropped, px

  template <class V>
  void visit(V& v) {
    v.field("max_points", max_points, 1, 10000);
    v.field("corner_quality", corner_quality, 1e-6, 1.0);
    v.field("corner_min_distance_px", corner_min_distance_px, 0.0, 1000.0);
    v.field("corner_block_size", corner_block_size, 2, 31);
    v.field("lk_window_px", lk_window_px, 3, 101);
    v.field("lk_pyramid_levels", lk_pyramid_levels, 0, 8);
    v.field("lk_max_iterations", lk_max_iterations, 1, 1000);
    v.field("lk_epsilon_px", lk_epsilon_px, 1e-6, 10.0);
    v.field("lk_min_eigen", lk_min_eigen, 0.0, 1.0);
    v.field("outlier_distance_px", outlier_distance_px, 0.01, 1000.0);
    v.field("replenish_period_frames", replenish_period_frames, 1, 100000);
    v.field("estimate_scale", estimate_scale);
    v.field("max_scale_change", max_scale_change, 0.0, 1.0);
    v.field("search_margin_px", search_margin_px, 1.0, 10000.0);
    v.field("forward_backward_check", forward_backward_check);
    v.field("forward_backward_max_px", forward_backward_max_px, 0.01, 1000.0);
  }
};

class OpticalFlowTracker {
 public:
  explicit OpticalFlowTracker(const OpticalFlowParams& params = {}) : params_(params) {}

  // Registers the Shi-Tomasi corners of box_px in grey (CV_8UC1) as the feature points. A box
  // without any corner leaves the tracker empty (track() then gives no box), which is not an error.
  // Errors: grey not CV_8UC1, box of non-positive size.
  Status init(const cv::Mat& grey, const cv::Rect2d& box_px);
  // Tracks the points from the previous frame into grey and returns B_OF, or std::nullopt when no
  // point survives (or the tracker is empty). grey must have the size of the previous frame.
  std::optional<cv::Rect2d> track(const cv::Mat& grey);
  // Adds corners of box_px in the last frame given to track() or init(), at least
  // corner_min_distance_px from the present points, up to max_points. Section 3.1's periodic
  // replenishment; the caller chooses when (every replenish_period_frames).
  void replenish(const cv::Mat& grey, const cv::Rect2d& box_px);
  // Moves the tracker's box (not its points) to box_px: the framework's output becomes the box that
  // the next motion is applied to.
  void set_box(const cv::Rect2d& box_px) { box_ = box_px; }

  [[nodiscard]] bool empty() const { return points_.empty(); }
  [[nodiscard]] const std::vector<cv::Point2f>& points() const { return points_; }
  [[nodiscard]] cv::Rect2d box() const { return box_; }
  // Mean displacement of the points kept in the last track(), px.
  [[nodiscard]] cv::Point2d last_motion_px() const { return last_motion_; }
  [[nodiscard]] const OpticalFlowParams& params() const { return params_; }

 private:
  std::vector<cv::Point2f> detect_corners(const cv::Mat& grey, const cv::Rect2d& box_px) const;

  OpticalFlowParams params_;
  cv::Mat prev_grey_;
  std::vector<cv::Point2f> points_;
  cv::Rect2d box_;
  cv::Point2d last_motion_;
};

// Shi-Tomasi corners [24] inside box_px (clipped to the image), in image coordinates; shared by both
// trackers of the framework.
std::vector<cv::Point2f> shi_tomasi_corners(const cv::Mat& grey, const cv::Rect2d& box_px, int max_corners,
                                            double quality, double min_distance_px, int block_size);

}  // namespace skytrack::tinydrone

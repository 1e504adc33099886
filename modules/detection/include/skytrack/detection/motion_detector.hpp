#pragma once
// Moving-object detector by frame differencing with global image-motion compensation.
//
// Seed 000 (section III-B, Fig. 4) re-detects a lost target with a frame-difference detector: the
// previous frame is subtracted from the current one, the difference is Gaussian-blurred to remove
// noise, thresholded, and the foreground blobs become candidate boxes. The paper's camera hovers; ours
// moves (a UAV in flight, a pan/tilt head), and a moving camera makes the whole background "move". So
// the camera's image motion is estimated and undone first:
//
//   1. Both frames are converted to grey and downscaled to at most max_working_width_px (speed; the
//      blobs are reported back in full-resolution pixels).
//   2. Global motion: Shi-Tomasi (GFTT) corners on the previous frame, tracked into the current one with
//      pyramidal Lucas-Kanade and checked forward-backward; a homography H_cur_prev is fitted with RANSAC
//      (cv::findHomography). A homography is exact for a rotating camera and for a distant, near-planar
//      scene, which is the usual case seen from a drone or a pan/tilt sensor; the RANSAC outliers are the
//      moving objects and parallax. Fallbacks, in order: too few inliers or a degenerate homography ->
//      4-DoF similarity (cv::estimateAffinePartial2D, RANSAC), which needs fewer, less spread features;
//      still too few -> the median feature displacement (pure translation); too few features, or
//      features bunched in one part of the image (they may all sit on the moving object, whose motion
//      must not be compensated), as over blank sky or a uniform thermal background -> identity, i.e.
//      the paper's plain frame difference. (With motion_octaves > 0 this step runs on the working
//      frames halved that many times, the model scaled back.)
//   3. The previous frame is warped onto the current one; |current - warped previous| is computed where
//      the warp has valid pixels, blurred, thresholded and cleaned by a morphological closing.
//   4. Connected components become blobs (centroid, bounding box, area) in full-resolution pixels,
//      largest first.
//
// The detector keeps the previous frame: call remember() on frames where no detection is needed so
// that detect() on the next frame has its predecessor, and detect() on the frames that need blobs.
// The threshold adapts to the noise: max(diff_threshold, noise_threshold_factor * robust sigma of the
// blurred difference), so a noisy or badly registered frame does not fill the image with blobs.

#include <opencv2/core.hpp>

#include <cstdint>
#include <utility>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::detection {

struct MotionDetectorParams {
  int max_working_width_px = 640;          // frames wider are downscaled (area filter) first; speed
  bool compensate_motion = true;           // estimate and undo the camera's image motion before differencing
  int max_features = 400;                  // GFTT corners tracked for the global motion
  double feature_quality = 0.005;          // GFTT quality level, relative to the strongest corner
  double feature_min_distance_px = 7.0;    // GFTT minimum corner spacing, working pixels
  int lk_window_px = 21;                   // pyramidal Lucas-Kanade window side, working pixels
  int lk_pyramid_levels = 3;               // Lucas-Kanade pyramid levels above the base
  // The camera motion (corners, Lucas-Kanade, the model fit) on the working frames halved this many
  // times; the differencing stays at working resolution. Each octave quarters the corner search and
  // drops the finest Lucas-Kanade level; the thresholds above stay in working pixels.
  int motion_octaves = 0;
  double fb_max_error_px = 1.0;            // forward-backward LK disagreement above which a track is dropped
  double ransac_threshold_px = 1.5;        // RANSAC inlier distance, working pixels
  int min_homography_inliers = 24;         // fewer inliers: fall back to a similarity
  int min_similarity_inliers = 8;          // fewer: fall back to the median translation, then identity
  double min_feature_spread = 0.3;         // inliers must span this fraction of the image width or height
  double blur_sigma_px = 1.5;              // Gaussian blur of the difference image, working px; seed 000 Fig. 4(c)
  double diff_threshold = 18.0;            // minimum foreground threshold on the blurred difference, grey levels
  double noise_threshold_factor = 5.0;     // threshold is at least this many robust sigmas of the difference
  int border_margin_px = 4;                // pixels next to the warp's invalid border are ignored, working px
  int closing_radius_px = 2;               // morphological closing merging the pieces of one object, working px
  double min_blob_area_px = 6.0;           // smaller blobs are noise, full-resolution pixels
  double max_blob_area_fraction = 0.25;    // larger blobs (failed registration) are dropped, fraction of the image
  int max_blobs = 32;                      // at most this many blobs, largest first
  // The library path for our connected components (same output, tested; docs/BENCHMARKS.md, issue 12).
  bool use_opencv_components = false;      // cv::connectedComponentsWithStats instead of detail::foreground_components

  template <class V>
  void visit(V& v) {
    v.field("max_working_width_px", max_working_width_px, 32, 8192);
    v.field("compensate_motion", compensate_motion);
    v.field("max_features", max_features, 8, 10000);
    v.field("feature_quality", feature_quality, 1e-5, 0.5);
    v.field("feature_min_distance_px", feature_min_distance_px, 1.0, 100.0);
    v.field("lk_window_px", lk_window_px, 5, 101);
    v.field("lk_pyramid_levels", lk_pyramid_levels, 0, 8);
    v.field("motion_octaves", motion_octaves, 0, 3);
    v.field("fb_max_error_px", fb_max_error_px, 0.01, 100.0);
    v.field("ransac_threshold_px", ransac_threshold_px, 0.1, 50.0);
    v.field("min_homography_inliers", min_homography_inliers, 4, 10000);
    v.field("min_similarity_inliers", min_similarity_inliers, 2, 10000);
    v.field("min_feature_spread", min_feature_spread, 0.0, 1.0);
    v.field("blur_sigma_px", blur_sigma_px, 0.0, 20.0);
    v.field("diff_threshold", diff_threshold, 1.0, 255.0);
    v.field("noise_threshold_factor", noise_threshold_factor, 0.0, 100.0);
    v.field("border_margin_px", border_margin_px, 0, 100);
    v.field("closing_radius_px", closing_radius_px, 0, 50);
    v.field("min_blob_area_px", min_blob_area_px, 0.0, 1e8);
    v.field("max_blob_area_fraction", max_blob_area_fraction, 0.0, 1.0);
    v.field("max_blobs", max_blobs, 1, 10000);
    v.field("use_opencv_components", use_opencv_components);
  }
};

// How the previous frame was aligned to the current one.
enum class MotionModel {
  kHomography,   // 8-DoF RANSAC homography
  kSimilarity,   // 4-DoF RANSAC similarity (rotation, uniform scale, translation)
  kTranslation,  // median displacement of the tracked features
  kIdentity,     // no compensation (disabled, or no usable features)
};

const char* to_string(MotionModel model);  // "homography", "similarity", "translation", "identity"

struct Blob {
  cv::Point2d centroid_px;  // centroid of the foreground pixels, full-resolution pixels
  cv::Rect2d box_px;        // bounding box, full-resolution pixels
  double area_px = 0.0;     // foreground area, full-resolution square pixels
};

struct MotionDetection {
  std::vector<Blob> blobs;           // largest first
  cv::Matx33d H_cur_prev = cv::Matx33d::eye();  // maps previous-frame pixels to current-frame pixels (full resolution)
  MotionModel model = MotionModel::kIdentity;
  int inliers = 0;                   // features that agree with the model
  int tracked_features = 0;          // features tracked forward-backward consistently
  double threshold = 0.0;            // foreground threshold actually used, grey levels
};

class MotionDetector {
 public:
  explicit MotionDetector(MotionDetectorParams params = {});

  // Checks the parameters (ranges as in visit(), plus cross-field consistency).
  static Status validate(const MotionDetectorParams& params);

  // Detects what moved between the previous frame given to remember()/detect() and this one, then
  // remembers this one. The first frame (or one of another size than its predecessor) has no
  // predecessor: no blobs. Errors: empty frame or a type other than 8-bit grey / BGR.
  Result<MotionDetection> detect(const cv::Mat& frame);

  // Only remembers the frame as the predecessor of the next one (cheap: a copy, converted to grey and
  // downscaled only when detect() needs it).
  Status remember(const cv::Mat& frame);

  // Forgets the previous frame.
  void reset();

  [[nodiscard]] bool has_previous() const { return pending_valid_ || !prev_.empty(); }
  [[nodiscard]] const MotionDetectorParams& params() const { return params_; }

 private:
  Status to_working(const cv::Mat& frame, cv::Mat& grey_out);
  void estimate_motion(const cv::Mat& prev, const cv::Mat& cur, MotionDetection& out, cv::Matx33d& H_work);
  void fit_motion(const cv::Mat& prev, const cv::Mat& cur, double px, MotionDetection& out, cv::Matx33d& H_work);

  MotionDetectorParams params_;
  cv::Mat prev_;            // previous working frame (grey, downscaled)
  cv::Mat pending_;         // the frame remember() was given, not yet converted to prev_
  bool pending_valid_ = false;
  cv::Size prev_full_size_;
  double scale_ = 1.0;      // working pixels per full-resolution pixel
  // Buffers reused across frames.
  cv::Mat prev_small_, cur_small_;  // prev_ and cur_ halved motion_octaves times
  cv::Mat cur_, grey_, warped_, ones_, valid_, diff_, fg_, labels_, stats_, centroids_;
  std::vector<cv::Point2f> pts_prev_, pts_cur_, pts_back_;
  std::vector<unsigned char> status_, status_back_;
  std::vector<float> err_;
  std::vector<cv::Mat> pyr_prev_, pyr_cur_;
  // pyr_cur_ holds the pyramid of prev_ (built by the last detect(), whose frame prev_ now is): the next
  // detect() reuses it instead of building it again.
  bool prev_pyramid_in_cur_ = false;
  bool pyramid_built_ = false;  // this detect() built pyr_cur_
  int prev_pyramid_levels_ = 0;
};

}  // namespace skytrack::detection

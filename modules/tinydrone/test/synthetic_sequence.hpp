#pragma once
// Synthetic sequences with known motion for the tiny-drone tests: a small textured blob moving with
// constant velocity over a textured background that moves too (the camera pans), rendered with
// sub-pixel accuracy. Everything random comes from a seeded skytrack::Rng.

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace skytrack::tinydrone::testing {

struct SceneParams {
  cv::Size frame_size{320, 240};
  cv::Size2d target_size_px{14.0, 10.0};   // the blob's box
  cv::Point2d target_start_px{100.0, 110.0};// top-left of the blob's box in frame 0
  cv::Point2d target_velocity_px{1.5, -0.6};// per frame
  cv::Point2d background_velocity_px{-2.0, 0.8};  // per frame (camera motion)
  double target_contrast = 70.0;          // blob luminance above the background mean, grey levels
  double target_contrast_rate = 0.0;      // change of target_contrast per frame (a target that fades), grey levels
  // Cloud-like texture. A finer, stronger texture (blur 2 px, 25 grey levels) makes every
  // Lucas-Kanade window that straddles the target mix the two motions: the points then drift by about
  // 2 % of the relative motion per frame, which no point selection removes (measured).
  double background_contrast = 6.0;       // texture amplitude (standard deviation) of the background, grey levels
  double background_blur_px = 8.0;        // smoothness of the background texture (Gaussian sigma), px
  bool colour = true;                     // BGR frames (else grey)
  uint64_t seed = 7;
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const SceneParams& params);
  // Frame k; with target_visible false the blob is not drawn (dropout, occlusion).
  [[nodiscard]] cv::Mat frame(int k, bool target_visible = true) const;
  // The blob's box in frame k.
  [[nodiscard]] cv::Rect2d truth(int k) const;
  [[nodiscard]] const SceneParams& params() const { return params_; }

 private:
  SceneParams params_;
  cv::Mat background_;  // CV_32F texture larger than the frame
  cv::Mat target_;      // CV_32F blob luminance offset
  cv::Mat alpha_;       // CV_32F soft mask of the blob
  cv::Point2d origin_;  // where frame 0 starts in background_
  int pad_ = 0;         // margin of the blob texture around its box
};

double centre_distance_px(const cv::Rect2d& a, const cv::Rect2d& b);
double iou(const cv::Rect2d& a, const cv::Rect2d& b);

}  // namespace skytrack::tinydrone::testing

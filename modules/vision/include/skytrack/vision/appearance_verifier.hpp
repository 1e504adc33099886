#pragma once
// A stored appearance model that checks the correlation filter's answer (issue 18 item 3c), so that the
// background cannot pass for the target.
//
// The failure it is for: a small target in front of textured ground. The filter's window is mostly
// ground, the model learns the ground, the target moves away and the filter's response stays high on
// the ground it learnt: `tracking`, confident, wrong. The filter cannot see this, since its score is
// its likeness to its own model. A second, independent model can: the target's own pixels, stored as
// a small grey template from the frames at which the track was trusted (the selection, then verified
// frames at a slow rate), compared with the box the filter found.
//
//   distance      d(P, T) = mean |P - T| over the template's pixels (grey, template x template,
//                 resampled by area), P the found box, T the template;
//   reference     d_bg = mean of d(T, P_k) over the 8 boxes one box away around the found box, in the
//                 same frame: how unlike the target what surrounds the box is;
//   similarity    s = 1 - d(P, T) / d_bg: 1 identical, 0 no more like the target than its
//                 surroundings (a box on the ground looks like the ground around it: s near 0,
//                 however well the filter's response says it matches the ground the filter learnt).
//
// The absolute grey distance (not a normalised cross-correlation) because the targets it is for are
// often plain: a 12 px dark drone on a cloud has no inner texture for a correlation to see, but its
// grey level differs from the cloud's. Like the DAT-style colour evidence (colour_model.hpp), the
// check applies only where the box's surroundings differ from the target (d_bg at least
// appearance_min_contrast).
// The ingredient is the re-detection verification of long-term trackers (TLD's object model,
// Kalal, Mikolajczyk, Matas TPAMI 2012 sec. 5.2: nearest-neighbour similarity to stored patches;
// LCT's online detector, Ma et al. CVPR 2015), reduced to one template and one distance.

#include <opencv2/core.hpp>

#include <optional>

#include "skytrack/vision/kcf_params.hpp"

namespace skytrack::vision {

class AppearanceVerifier {
 public:
  explicit AppearanceVerifier(const KcfParams& params) : params_(params) {}

  // Stores the target in box_px of frame (BGR or grey, 8 bit) and measures its surroundings.
  void reset(const cv::Mat& frame, const cv::Rect2d& box_px);
  // Similarity of the box to the template (see above); nullopt where the check does not apply (not
  // reset, the target does not stand out from its surroundings, or the box is outside the image).
  [[nodiscard]] std::optional<double> similarity(const cv::Mat& frame, const cv::Rect2d& box_px);
  // A verified frame: the template learns at appearance_rate.
  void learn(const cv::Mat& frame, const cv::Rect2d& box_px);

  [[nodiscard]] double reference() const { return reference_; }  // d_bg of the last similarity(), grey levels / 255
  [[nodiscard]] const cv::Mat& templ() const { return template_; }

 private:
  // The box resampled to the template's size (CV_32F, grey / 255); false when it is off the image.
  bool patch(const cv::Mat& frame, const cv::Rect2d& box_px, cv::Mat& out);
  double surroundings(const cv::Mat& frame, const cv::Rect2d& box_px);  // mean d(T, P_k), -1 if none

  KcfParams params_;
  cv::Mat template_;  // CV_32F, grey / 255
  double reference_ = 0.0;
  cv::Mat grey_, patch_;
};

}  // namespace skytrack::vision

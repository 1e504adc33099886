// The stored appearance model that checks the filter's answer; see appearance_verifier.hpp.
#include "skytrack/vision/appearance_verifier.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace skytrack::vision {

bool AppearanceVerifier::patch(const cv::Mat& frame, const cv::Rect2d& box_px, cv::Mat& out) {
  const cv::Rect r = cv::Rect(int(std::lround(box_px.x)), int(std::lround(box_px.y)), std::max(1, int(std::lround(box_px.width))),
                              std::max(1, int(std::lround(box_px.height)))) &
                     cv::Rect(0, 0, frame.cols, frame.rows);
  // At least half of the box inside the image, else no comparison.
  if (r.area() * 2 < box_px.area() || r.width < 1 || r.height < 1) return false;
  const cv::Mat roi = frame(r);
  const cv::Mat* grey = &roi;
  if (roi.channels() == 3) {
    cv::cvtColor(roi, grey_, cv::COLOR_BGR2GRAY);
    grey = &grey_;
  }
  const int n = params_.appearance_template_px;
  cv::resize(*grey, out, cv::Size(n, n), 0, 0, cv::INTER_AREA);
  out.convertTo(out, CV_32F, 1.0 / 255.0);
  return true;
}

double AppearanceVerifier::surroundings(const cv::Mat& frame, const cv::Rect2d& box_px) {
  double sum = 0.0;
  int n = 0;
  cv::Mat p;
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) {
      if (!i && !j) continue;
      const cv::Rect2d b(box_px.x + i * box_px.width, box_px.y + j * box_px.height, box_px.width, box_px.height);
      if (!patch(frame, b, p)) continue;
      sum += cv::norm(p, template_, cv::NORM_L1) / double(p.total());
      ++n;
    }
  return n > 0 ? sum / n : -1.0;
}

void AppearanceVerifier::reset(const cv::Mat& frame, const cv::Rect2d& box_px) {
  template_.release();
  reference_ = 0.0;
  cv::Mat p;
  if (!patch(frame, box_px, p)) return;
  template_ = p.clone();
  reference_ = std::max(0.0, surroundings(frame, box_px));
}

std::optional<double> AppearanceVerifier::similarity(const cv::Mat& frame, const cv::Rect2d& box_px) {
  if (template_.empty() || !patch(frame, box_px, patch_)) return std::nullopt;
  const double d = cv::norm(patch_, template_, cv::NORM_L1) / double(patch_.total());
  // The reference: the box's surroundings in this frame (a box on the ground looks like the ground
  // around it, so it is no more like the target than they are).
  reference_ = surroundings(frame, box_px);
  if (reference_ < params_.appearance_min_contrast) return std::nullopt;
  return 1.0 - d / reference_;
}

void AppearanceVerifier::learn(const cv::Mat& frame, const cv::Rect2d& box_px) {
  if (template_.empty()) return;
  const double a = params_.appearance_rate;
  if (a <= 0.0) return;
  cv::Mat p;
  if (!patch(frame, box_px, p)) return;
  cv::addWeighted(template_, 1.0 - a, p, a, 0.0, template_);
}

}  // namespace skytrack::vision

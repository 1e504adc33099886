#include "synthetic_sequence.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "skytrack/core/random.hpp"

namespace skytrack::tinydrone::testing {

SyntheticScene::SyntheticScene(const SceneParams& p) : params_(p) {
  Rng rng(p.seed, "synthetic-scene");
  // Background: blurred white noise, large enough for the camera to pan over for a few hundred frames.
  const int bw = p.frame_size.width + 1200, bh = p.frame_size.height + 800;
  background_.create(bh, bw, CV_32F);
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x) background_.at<float>(y, x) = static_cast<float>(rng.normal());
  cv::GaussianBlur(background_, background_, cv::Size(), p.background_blur_px);
  cv::Scalar m, s;
  cv::meanStdDev(background_, m, s);
  background_ = (background_ - m[0]) * (p.background_contrast / s[0]) + 110.0;
  origin_ = {600.0, 400.0};

  // Target: a textured ellipse with a soft edge, its box exactly the ellipse's extent.
  pad_ = 3;
  const int tw = static_cast<int>(std::ceil(p.target_size_px.width)) + 2 * pad_;
  const int th = static_cast<int>(std::ceil(p.target_size_px.height)) + 2 * pad_;
  target_.create(th, tw, CV_32F);
  alpha_.create(th, tw, CV_32F);
  cv::Mat speckle(th, tw, CV_32F);
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) speckle.at<float>(y, x) = static_cast<float>(rng.normal());
  // Optics blur the texture: pixel-scale white noise would change its look with every sub-pixel shift.
  cv::GaussianBlur(speckle, speckle, cv::Size(), 1.0);
  cv::meanStdDev(speckle, m, s);
  speckle = (speckle - m[0]) / s[0];
  const double cx = pad_ + 0.5 * p.target_size_px.width, cy = pad_ + 0.5 * p.target_size_px.height;
  const double rx = 0.5 * p.target_size_px.width, ry = 0.5 * p.target_size_px.height;
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) {
      const double u = (x + 0.5 - cx) / rx, v = (y + 0.5 - cy) / ry;
      const double r = std::sqrt(u * u + v * v);
      alpha_.at<float>(y, x) = static_cast<float>(std::clamp((1.0 - r) * 4.0 + 0.5, 0.0, 1.0));
      // Body brighter than the sky with darker arms (a drone's frame and rotors) and a speckle texture.
      const double arms = (std::abs(u) < 0.2 || std::abs(v) < 0.2) ? -0.5 : 0.0;
      target_.at<float>(y, x) = static_cast<float>(p.target_contrast * (1.0 + arms + 0.2 * speckle.at<float>(y, x)));
    }
}

cv::Rect2d SyntheticScene::truth(int k) const {
  const auto& p = params_;
  return {p.target_start_px.x + k * p.target_velocity_px.x, p.target_start_px.y + k * p.target_velocity_px.y,
          p.target_size_px.width, p.target_size_px.height};
}

cv::Mat SyntheticScene::frame(int k, bool target_visible) const {
  const auto& p = params_;
  // Camera motion: the background moves by k * background_velocity in the image.
  const double ox = origin_.x - k * p.background_velocity_px.x;
  const double oy = origin_.y - k * p.background_velocity_px.y;
  cv::Mat bg;
  const cv::Mat shift_bg = (cv::Mat_<double>(2, 3) << 1, 0, -ox, 0, 1, -oy);
  cv::warpAffine(background_, bg, shift_bg, p.frame_size, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  if (target_visible) {
    const cv::Rect2d b = truth(k);
    const cv::Mat shift_t = (cv::Mat_<double>(2, 3) << 1, 0, b.x - pad_, 0, 1, b.y - pad_);
    cv::Mat t, a;
    cv::warpAffine(target_, t, shift_t, p.frame_size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::warpAffine(alpha_, a, shift_t, p.frame_size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    // The blob replaces the background under its mask: luminance = sky mean + contrast texture.
    const double gain = (p.target_contrast + k * p.target_contrast_rate) / p.target_contrast;
    cv::Mat blob = t * gain + 110.0;
    bg = bg.mul(1.0 - a) + blob.mul(a);
  }
  cv::Mat grey;
  bg.convertTo(grey, CV_8U);
  if (!p.colour) return grey;
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

double centre_distance_px(const cv::Rect2d& a, const cv::Rect2d& b) {
  return std::hypot(a.x + 0.5 * a.width - b.x - 0.5 * b.width, a.y + 0.5 * a.height - b.y - 0.5 * b.height);
}

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

}  // namespace skytrack::tinydrone::testing

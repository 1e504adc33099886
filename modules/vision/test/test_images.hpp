#pragma once
// Synthetic images shared by the tests of the KCF's parts: seeded textures, a textured object on a
// textured ground, and an affine warp (scale about a point, then a translation).

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>

#include "skytrack/core/random.hpp"

namespace skytrack::vision::test_images {

inline cv::Mat texture(cv::Size size, uint64_t seed, double blur_sigma, double contrast) {
  Rng rng(seed, "texture");
  cv::Mat noise(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) noise.at<float>(y, x) = float(rng.normal());
  cv::GaussianBlur(noise, noise, cv::Size(), blur_sigma);
  cv::Scalar mean, stddev;
  cv::meanStdDev(noise, mean, stddev);
  cv::Mat out;
  noise.convertTo(out, CV_8U, contrast / stddev[0], 128.0 - contrast * mean[0] / stddev[0]);
  return out;
}

// A textured image with a more contrasted textured object in `box`.
inline cv::Mat scene_with_object(cv::Size size, const cv::Rect& box, uint64_t seed) {
  cv::Mat img = texture(size, seed, 2.0, 30.0);
  texture(box.size(), seed + 1, 1.2, 60.0).copyTo(img(box));
  return img;
}

// x' = s (x - c) + c + t, in box coordinates (pixel centres at +0.5).
inline cv::Mat warp(const cv::Mat& img, double s, cv::Point2d c, cv::Point2d t) {
  const cv::Point2d cc(c.x - 0.5, c.y - 0.5);
  const cv::Matx23d M(s, 0, (1 - s) * cc.x + t.x, 0, s, (1 - s) * cc.y + t.y);
  cv::Mat out;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

inline cv::Point2d centre_of(const cv::Rect2d& b) { return {b.x + b.width / 2, b.y + b.height / 2}; }

}  // namespace skytrack::vision::test_images

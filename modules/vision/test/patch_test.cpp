#include "skytrack/vision/patch.hpp"

#include <gtest/gtest.h>

namespace skytrack::vision {
namespace {

// I(x, y) = a x + b y + c at pixel (x, y): bilinear interpolation and area averaging reproduce a
// linear function exactly, so the sampled values are known in closed form.
cv::Mat ramp(cv::Size size, double a, double b, double c) {
  cv::Mat m(size, CV_32F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) m.at<float>(y, x) = float(a * x + b * y + c);
  return m;
}

// Expected value of output pixel (u, v): the image's pixel-centre coordinate of its centre.
double expected(cv::Point2d centre, cv::Size2d region, cv::Size out, int u, int v, double a, double b, double c) {
  const double x = centre.x - region.width / 2 + (u + 0.5) * region.width / out.width - 0.5;
  const double y = centre.y - region.height / 2 + (v + 0.5) * region.height / out.height - 0.5;
  return a * x + b * y + c;
}

void check(cv::Point2d centre, cv::Size2d region, cv::Size out_size) {
  const double a = 0.7, b = -0.3, c = 100.0;
  const cv::Mat img = ramp({400, 300}, a, b, c);
  PatchSampler sampler;
  cv::Mat out;
  sampler.sample(img, centre, region, out_size, out);
  ASSERT_EQ(out.size(), out_size);
  ASSERT_EQ(out.type(), CV_32F);
  double max_err = 0;
  for (int v = 0; v < out_size.height; ++v)
    for (int u = 0; u < out_size.width; ++u)
      max_err = std::max(max_err, std::abs(out.at<float>(v, u) - expected(centre, region, out_size, u, v, a, b, c)));
  // cv::warpAffine interpolates at 1/32 of a source pixel (INTER_BITS = 5); the source is the image,
  // or the image reduced k times, so positions are exact to k/32 image pixels.
  const double ratio = std::min(region.width / out_size.width, region.height / out_size.height);
  const double k = ratio >= 2.0 ? std::floor(ratio) : 1.0;
  EXPECT_LT(max_err, (std::abs(a) + std::abs(b)) * k / 32.0 + 1e-3) << "region " << region << " -> " << out_size;
}

TEST(PatchSampler, SubPixelUpsampling) { check({150.3, 120.7}, {25.0, 20.0}, {96, 77}); }
TEST(PatchSampler, SubPixelMildDownsampling) { check({201.25, 144.5}, {150.0, 120.0}, {96, 80}); }
TEST(PatchSampler, AreaReducedDownsampling) {
  check({200.6, 150.2}, {290.0, 250.0}, {48, 40});  // factor ~6: integer area reduction path
  check({180.0, 140.0}, {200.0, 200.0}, {64, 64});  // factor 3.1
}

TEST(PatchSampler, ReplicatesBordersOutsideTheImage) {
  cv::Mat img(50, 50, CV_8U, cv::Scalar(10));
  img.col(0).setTo(200);
  PatchSampler sampler;
  cv::Mat out;
  sampler.sample(img, {0.0, 25.0}, {40.0, 40.0}, {40, 40}, out);
  EXPECT_EQ(out.at<unsigned char>(20, 0), 200);   // left of the image: the replicated first column
  EXPECT_EQ(out.at<unsigned char>(20, 39), 10);
  sampler.sample(img, {-100.0, 25.0}, {200.0, 100.0}, {20, 10}, out);  // wholly outside, area path
  EXPECT_EQ(out.at<unsigned char>(5, 0), 200);
  cv::Mat bgr(50, 50, CV_8UC3, cv::Scalar(1, 2, 3));
  sampler.sample(bgr, {25.0, 25.0}, {10.0, 10.0}, {20, 20}, out);
  EXPECT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(3, 3), cv::Vec3b(1, 2, 3));
}

}  // namespace
}  // namespace skytrack::vision

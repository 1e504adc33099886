// The DSST scale filter alone: its hand-written DFT against cv::dft, and its estimate on a synthetic zoom.
#include "skytrack/vision/scale_filter.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "skytrack/core/random.hpp"
#include "skytrack/core/simd.hpp"
#include "test_images.hpp"

namespace skytrack::vision {
namespace {

using test_images::centre_of;
using test_images::scene_with_object;
using test_images::warp;

// cv::dft of each column (the reference): transpose, DFT of each row as complex output, transpose back.
cv::Mat reference_dft_of_columns(const cv::Mat& x) {
  cv::Mat xt = x.t(), spectra_t;
  cv::dft(xt, spectra_t, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
  return spectra_t.t();
}

TEST(ScaleDft, MatchesOpenCvOnEveryLengthAndColumn) {
  Rng rng(7, "scale_dft");
  for (const int n : {1, 2, 3, 5, 8, 17, 33}) {
    for (const int d : {1, 7, 64, 1000}) {
      cv::Mat x(n, d, CV_32F);
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < d; ++c) x.at<float>(r, c) = float(rng.normal());
      ScaleDft dft(n);
      cv::Mat ours;
      dft.forward(x, ours);
      const cv::Mat ref = reference_dft_of_columns(x);
      ASSERT_EQ(ours.size(), ref.size());
      ASSERT_EQ(ours.type(), CV_32FC2);
      // Sums of n products of unit-size values: float rounding is a few 1e-7 of sqrt(n).
      EXPECT_LT(cv::norm(ours, ref, cv::NORM_INF), 1e-5 * std::sqrt(double(n))) << "n " << n << ", d " << d;
    }
  }
}

TEST(ScaleDft, ImpulseAndConstant) {
  // A unit impulse at m = 2 has X[k] = exp(-2 pi i 2 k / n); a constant column only X[0] = n.
  const int n = 17;
  cv::Mat x = cv::Mat::zeros(n, 2, CV_32F);
  x.at<float>(2, 0) = 1.0f;
  for (int m = 0; m < n; ++m) x.at<float>(m, 1) = 1.0f;
  ScaleDft dft(n);
  cv::Mat X;
  dft.forward(x, X);
  for (int k = 0; k < n; ++k) {
    const cv::Vec2f a = X.at<cv::Vec2f>(k, 0), b = X.at<cv::Vec2f>(k, 1);
    EXPECT_NEAR(a[0], std::cos(2.0 * M_PI * 2 * k / n), 1e-5);
    EXPECT_NEAR(a[1], -std::sin(2.0 * M_PI * 2 * k / n), 1e-5);
    EXPECT_NEAR(b[0], k == 0 ? n : 0.0, 1e-4);
    EXPECT_NEAR(b[1], 0.0, 1e-4);
  }
}

// A textured object zoomed about its centre by a known factor: the filter, trained on the first
// frame, estimates that factor (to a fraction of its 2% step), for growth and shrinkage alike.
TEST(ScaleFilter, EstimatesASyntheticZoom) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 40);
  const cv::Point2d c = centre_of(box);
  for (const double zoom : {0.94, 0.97, 1.0, 1.03, 1.06}) {
    ScaleFilter filter;
    filter.init(base, c, box.size());
    ASSERT_TRUE(filter.initialised());
    const double f = filter.estimate(warp(base, zoom, c, {0, 0}), c, box.size());
    EXPECT_NEAR(f, zoom, 0.01) << "zoom " << zoom;
    ASSERT_EQ(filter.last_response().cols, ScaleFilterParams{}.scale_count);
  }
}

// The aspect mode (issue 18 item 3e): the image stretched by a in x and shrunk by a in y about the
// target (a car turning, seen from above) gives an estimate of a; a plain zoom gives about 1.
TEST(ScaleFilter, AspectModeEstimatesAStretch) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 40);
  const cv::Point2d c = centre_of(box);
  const cv::Point2d cc(c.x - 0.5, c.y - 0.5);
  for (const double a : {0.95, 1.0, 1.04}) {
    ScaleFilter filter(ScaleFilterParams{}, true, true);
    filter.init(base, c, box.size());
    const cv::Matx23d M(a, 0, (1 - a) * cc.x, 0, 1 / a, (1 - 1 / a) * cc.y);
    cv::Mat img;
    cv::warpAffine(base, img, M, base.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    EXPECT_NEAR(filter.estimate(img, c, box.size()), a, 0.012) << "stretch " << a;
  }
  ScaleFilter filter(ScaleFilterParams{}, true, true);
  filter.init(base, c, box.size());
  EXPECT_NEAR(filter.estimate(warp(base, 1.03, c, {0, 0}), c, box.size()), 1.0, 0.012);
}

// Followed frame by frame (estimate, then update at the new size), a steady zoom of 1% a frame is
// tracked over 20 frames; an update standing for 2 frames forgets at the rate of two.
TEST(ScaleFilter, FollowsASteadyZoom) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 41);
  const cv::Point2d c = centre_of(box);
  for (const int frames : {1, 2}) {
    ScaleFilter filter;
    filter.init(base, c, box.size());
    double estimate = 1.0, truth = 1.0;
    for (int k = 1; k <= 20; ++k) {
      truth *= std::pow(1.01, frames);
      const cv::Mat img = warp(base, truth, c, {0, 0});
      const cv::Size2d size(box.width * estimate, box.height * estimate);
      estimate *= filter.estimate(img, c, size);
      filter.update(img, c, cv::Size2d(box.width * estimate, box.height * estimate), frames);
    }
    EXPECT_NEAR(estimate / truth, 1.0, 0.03) << "every " << frames << " frames, true zoom " << truth;
  }
}

// A textured blob on a noisy background, its size scaled by `scale`.
cv::Mat blob_scene(double scale) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, 40, 90);
  cv::GaussianBlur(img, img, cv::Size(), 1.5);
  const cv::Point2d c(160, 120);
  for (int k = 0; k < 6; ++k)
    cv::rectangle(img, cv::Rect(int(c.x - (30 - 5 * k) * scale), int(c.y - (20 - 3 * k) * scale), int(2 * (30 - 5 * k) * scale),
                                int(2 * (20 - 3 * k) * scale)),
                  cv::Scalar(40 * k, 255 - 30 * k, 20 * k), cv::FILLED);
  return img;
}

// The scale filter's DFT along the scales (and its fHOG) under every instruction-set level this host
// runs gives the portable version's response bit for bit, through training, detection and an update.
TEST(ScaleFilter, EveryIsaGivesThePortableResponse) {
  const cv::Point2d centre(160, 120);
  const cv::Size2d target(60, 40);
  auto run = [&](simd::Isa isa, double& estimate, cv::Mat& response) {
    const simd::ScopedIsaOverride o(isa);
    ScaleFilter f;
    f.init(blob_scene(1.0), centre, target);
    f.update(blob_scene(1.03), centre, target);
    estimate = f.estimate(blob_scene(1.06), centre, target);
    response = f.last_response().clone();
  };
  double want = 0.0;
  cv::Mat want_response;
  run(simd::Isa::kPortable, want, want_response);
  EXPECT_GT(want, 1.0);  // the blob grew
  for (const simd::Isa isa : simd::available_isas()) {
    double got = 0.0;
    cv::Mat response;
    run(isa, got, response);
    EXPECT_EQ(got, want) << simd::to_string(isa);
    ASSERT_EQ(response.size(), want_response.size());
    EXPECT_EQ(cv::norm(response, want_response, cv::NORM_INF), 0.0) << simd::to_string(isa);
  }
}

}  // namespace
}  // namespace skytrack::vision

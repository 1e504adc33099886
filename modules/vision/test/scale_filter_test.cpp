#include "skytrack/vision/scale_filter.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <string>

#include "skytrack/core/simd.hpp"

namespace skytrack::vision {
namespace {

// A textured blob on a noisy background, its size scaled by `scale`.
cv::Mat scene(double scale) {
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
    f.init(scene(1.0), centre, target);
    f.update(scene(1.03), centre, target);
    estimate = f.estimate(scene(1.06), centre, target);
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

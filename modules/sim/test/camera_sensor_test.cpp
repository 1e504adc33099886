#include "skytrack/sim/camera_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "skytrack/core/simd.hpp"

namespace skytrack::sim {
namespace {

TEST(ImageNoise, HasTheConfiguredSignalDependentSigma) {
  ImageNoise noise(640, 360, 5);
  ImageNoiseParams p;
  p.read_sigma_dn = 2.0;
  p.shot_gain_dn = 0.05;
  for (int level : {20, 100, 200}) {
    const cv::Mat flat(360, 640, CV_8UC4, cv::Scalar(level, level, level, 255));
    cv::Mat out;
    noise.apply(flat, 1.0, p, 11, out);
    cv::Scalar mu, sd;
    cv::meanStdDev(out.reshape(1), mu, sd);
    const double expect = std::sqrt(p.read_sigma_dn * p.read_sigma_dn + p.shot_gain_dn * level);
    EXPECT_NEAR(mu[0], level, 0.05) << level;
    EXPECT_NEAR(sd[0], expect, 0.04 * expect) << level;
  }
}

TEST(ImageNoise, ExposureGainAndSaturation) {
  ImageNoise noise(64, 48, 5);
  ImageNoiseParams off;
  off.read_sigma_dn = 0.0;
  off.shot_gain_dn = 0.0;
  const cv::Mat img(48, 64, CV_8UC4, cv::Scalar(10, 100, 200, 255));  // RGBA
  cv::Mat out;
  noise.apply(img, 1.5, off, 0, out);
  const cv::Vec3b px = out.at<cv::Vec3b>(5, 5);  // BGR
  EXPECT_EQ(px[0], 255);  // 300 saturates
  EXPECT_EQ(px[1], 150);
  EXPECT_EQ(px[2], 15);
}

TEST(ImageNoise, FramesAreReproducibleAndDiffer) {
  ImageNoise a(320, 240, 9), b(320, 240, 9);
  const cv::Mat img(240, 320, CV_8UC4, cv::Scalar(90, 90, 90, 255));
  cv::Mat a1, b1, a2;
  a.apply(img, 1.0, ImageNoiseParams{}, 42, a1);
  b.apply(img, 1.0, ImageNoiseParams{}, 42, b1);
  a.apply(img, 1.0, ImageNoiseParams{}, 43, a2);
  EXPECT_EQ(cv::norm(a1, b1, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a1, a2, cv::NORM_L1), 0.0);
}

// The noise pass under every instruction-set level this host runs (AVX-512 and AVX2 intrinsics, the
// portable loop) gives the portable bytes.
TEST(ImageNoise, EveryIsaGivesThePortableBytes) {
  // Every input level, odd widths (vector tails), gains that saturate, and the clipping at 0 and 255.
  cv::Mat img(37, 203, CV_8UC4);
  cv::randu(img, 0, 256);
  for (int x = 0; x < 256 && x < img.cols; ++x) img.at<cv::Vec4b>(0, x) = cv::Vec4b(uint8_t(x), uint8_t(255 - x), uint8_t(x), 255);
  ImageNoise n(img.cols, img.rows, 3);
  int compared = 0;
  for (const simd::Isa isa : simd::available_isas()) {
    SCOPED_TRACE(std::string(simd::to_string(isa)));
    for (const double gain : {0.3, 1.0, 1.37, 4.0}) {
      for (const ImageNoiseParams p : {ImageNoiseParams{}, ImageNoiseParams{8.0, 0.5}}) {
        for (uint64_t frame = 0; frame < 4; ++frame) {
          cv::Mat got, portable;
          {
            const simd::ScopedIsaOverride o(simd::Isa::kPortable);
            n.apply(img, gain, p, frame, portable);
          }
          {
            const simd::ScopedIsaOverride o(isa);
            n.apply(img, gain, p, frame, got);
          }
          ASSERT_EQ(cv::norm(got, portable, cv::NORM_INF), 0.0) << "gain " << gain << ", frame " << frame;
          ++compared;
        }
      }
    }
  }
  EXPECT_EQ(compared, 32 * static_cast<int>(simd::available_isas().size()));
  RecordProperty("isas", static_cast<int>(simd::available_isas().size()));
}

TEST(MotionBlur, KernelIsNormalisedAndAlongTheMotion) {
  EXPECT_EQ(motion_blur_kernel(Vec2(0.2, 0.1)).total(), 1u);
  const cv::Mat k = motion_blur_kernel(Vec2(6.0, 0.0));
  EXPECT_NEAR(cv::sum(k)[0], 1.0, 1e-6);
  const int c = k.rows / 2;
  double off_row = 0.0;
  for (int y = 0; y < k.rows; ++y)
    for (int x = 0; x < k.cols; ++x)
      if (std::abs(y - c) > 1) off_row += k.at<float>(y, x);
  EXPECT_LT(off_row, 1e-6);  // horizontal motion: a horizontal kernel
}

TEST(MotionBlur, FilterMatchesTheKernelConvolution) {
  cv::Mat img(37, 53, CV_8UC4);
  cv::randu(img, 0, 256);
  MotionBlurFilter filter;
  for (const Vec2& d : {Vec2(0.8, 0.1), Vec2(-2.5, 1.5), Vec2(0.3, -7.0), Vec2(12.0, 5.0)}) {
    const cv::Mat k = motion_blur_kernel(d);
    cv::Mat expect, got;
    cv::filter2D(img, expect, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    filter.apply(img, k, got);
    EXPECT_LE(cv::norm(expect, got, cv::NORM_INF), 1.0) << d.transpose();
  }
  // A flat image stays flat (the fixed-point weights sum to one).
  const cv::Mat flat(20, 30, CV_8UC3, cv::Scalar(255, 7, 128));
  cv::Mat got;
  filter.apply(flat, motion_blur_kernel(Vec2(3.3, 1.1)), got);
  EXPECT_EQ(cv::norm(flat, got, cv::NORM_INF), 0.0);
}

// Under every instruction-set level this host runs, the blur (AVX2 rows with every tap summed in
// registers, or the portable loop) gives the portable loop's bytes: 1 to 4 channels, widths around the
// 32-byte step, short and long kernels, saturated and dark images.
TEST(MotionBlur, EveryIsaGivesThePortableBytes) {
  MotionBlurFilter best, portable;
  int compared = 0;
  for (const simd::Isa isa : simd::available_isas())
  for (const int cn : {1, 3, 4})
    for (const int width : {5, 32, 43, 640})
      for (const Vec2& d : {Vec2(0.8, 0.1), Vec2(-2.5, 1.5), Vec2(0.3, -7.0), Vec2(12.0, 5.0)}) {
        cv::Mat img(23, width, CV_8UC(cn));
        cv::randu(img, 0, 256);
        img.rowRange(0, 4).setTo(cv::Scalar::all(255));
        img.rowRange(4, 8).setTo(cv::Scalar::all(0));
        const cv::Mat k = motion_blur_kernel(d);
        cv::Mat a, b;
        {
          const simd::ScopedIsaOverride o(isa);
          best.apply(img, k, a);
        }
        {
          const simd::ScopedIsaOverride o(simd::Isa::kPortable);
          portable.apply(img, k, b);
        }
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << simd::to_string(isa) << " " << cn << " " << width << " " << d.transpose();
        ++compared;
      }
  EXPECT_EQ(compared, 48 * static_cast<int>(simd::available_isas().size()));
}

// Blurring RGBA with the conversion written into the padded buffer gives the bytes of converting to
// BGR first, then blurring: every level, shifts (one tap) and long kernels, widths around the 32-byte step.
TEST(MotionBlur, FromRgbaGivesTheBytesOfConvertingFirst) {
  MotionBlurFilter direct, two_step;
  for (const int width : {1, 5, 43, 640})
    for (const Vec2& d : {Vec2(0.8, 0.1), Vec2(0.6, 0.0), Vec2(-2.5, 1.5), Vec2(0.3, -7.0), Vec2(12.0, 5.0)})
      for (const simd::Isa isa : simd::available_isas()) {
        const simd::ScopedIsaOverride o(isa);
        cv::Mat rgba(19, width, CV_8UC4);
        cv::randu(rgba, 0, 256);
        const cv::Mat k = motion_blur_kernel(d);
        cv::Mat bgr, want, got;
        cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
        two_step.apply(bgr, k, want);
        direct.apply_rgba(rgba, k, got);
        ASSERT_EQ(got.type(), CV_8UC3);
        ASSERT_EQ(got.size(), want.size());
        EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << width << " " << d.transpose();
      }
}

TEST(FrameLink, DropsInBurstsWithTheConfiguredRate) {
  FrameFaultParams p;
  p.drop_probability = 0.1;
  p.drop_burst_mean_frames = 3.0;
  FrameLink link(p, 3);
  int dropped = 0, bursts = 0;
  bool prev = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const bool d = link.drop_next();
    dropped += d;
    bursts += d && !prev;
    prev = d;
  }
  // Stationary dropped share p L / (1 - p + p L); bursts of mean length L, and a new burst starts right
  // after one ends with probability p, so observed runs of lost frames average L / (1 - p).
  EXPECT_NEAR(static_cast<double>(dropped) / n, 0.3 / 1.2, 0.01);
  EXPECT_NEAR(static_cast<double>(dropped) / bursts, 3.0 / 0.9, 0.1);
}

TEST(FrameLink, LatencyIsAddedToTheCaptureTimeAndMonotone) {
  FrameFaultParams p;
  p.latency_ms = 100.0;
  p.latency_jitter_ms = 50.0;
  FrameLink link(p, 3);
  int64_t last = 0;
  for (int i = 0; i < 1000; ++i) {
    const int64_t t = i * 33'333'333LL;
    const int64_t d = link.delivery_ns(t);
    EXPECT_GE(d - t, 100'000'000);
    EXPECT_LE(d - t, 150'000'000);
    EXPECT_GE(d, last);
    last = d;
  }
}

}  // namespace
}  // namespace skytrack::sim

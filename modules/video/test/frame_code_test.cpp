#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "skytrack/video/frame_code.hpp"

namespace skytrack::video {
namespace {

TEST(FrameCode, RoundTripsThroughBlurAndNoise) {
  cv::RNG rng(7);
  for (const cv::Size size : {cv::Size(128, 16), cv::Size(640, 360), cv::Size(1280, 720)}) {
    for (uint32_t n : {0u, 1u, 29u, 12345u, 0xFFFFFFu}) {
      cv::Mat img(size, CV_8UC3, cv::Scalar(90, 120, 150));
      ASSERT_TRUE(draw_frame_code(img, n));
      // What lossy coding does to it: blur the cell edges, add noise.
      cv::GaussianBlur(img, img, cv::Size(5, 5), 1.5);
      cv::Mat noise(size, CV_8UC3);
      rng.fill(noise, cv::RNG::NORMAL, 0, 12);
      cv::add(img, noise, img);
      EXPECT_EQ(read_frame_code(img), std::optional<uint32_t>(n)) << size << " " << n;
      cv::Mat grey;
      cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
      EXPECT_EQ(read_frame_code(grey), std::optional<uint32_t>(n));
    }
  }
}

TEST(FrameCode, NoCodeIsNoNumber) {
  for (int level : {0, 128, 255}) {
    EXPECT_EQ(read_frame_code(cv::Mat(360, 640, CV_8UC3, cv::Scalar::all(level))), std::nullopt) << level;
  }
  cv::Mat small(10, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_FALSE(draw_frame_code(small, 1));
  EXPECT_EQ(read_frame_code(small), std::nullopt);
  cv::Mat floats(64, 256, CV_32FC1, cv::Scalar::all(0));
  EXPECT_FALSE(draw_frame_code(floats, 1));
}

}  // namespace
}  // namespace skytrack::video

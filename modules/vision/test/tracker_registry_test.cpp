#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {
namespace {

// Capture times for the frames a test gives its trackers: 10 fps, one frame later at each call, so
// that they increase over every init() and update() of the test program.
Timestamp next_t() {
  static int64_t frame = 0;
  return Timestamp::from_ns(++frame * 100'000'000);
}

TEST(TrackerRegistry, UnknownNameListsKnownOnes) {
  TrackerRegistry reg;
  register_opencv_trackers(reg);
  auto t = reg.create("nope");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("opencv-csrt"), std::string::npos);
  for (const char* n : {"opencv-kcf", "opencv-csrt", "opencv-mosse", "opencv-medianflow", "opencv-mil", "opencv-tld", "opencv-boosting"})
    EXPECT_TRUE(reg.contains(n)) << n;
  EXPECT_FALSE(reg.add("opencv-kcf", "dup", nullptr).ok());
}

TEST(TrackerValidation, RejectsBadFramesAndBoxes) {
  const cv::Mat img(100, 120, CV_8UC3, cv::Scalar::all(0));
  EXPECT_TRUE(validate_init(img, {10, 10, 20, 20}).ok());
  EXPECT_FALSE(validate_init(img, {200, 10, 20, 20}).ok());
  EXPECT_FALSE(validate_init(img, {10, 10, 0, 20}).ok());
  EXPECT_FALSE(validate_init(cv::Mat(), {10, 10, 5, 5}).ok());
  EXPECT_FALSE(validate_frame(cv::Mat(10, 10, CV_32FC1)).ok());
}

TEST(OpenCvTrackers, EachFollowsAMovingSquare) {
  TrackerRegistry reg;
  register_opencv_trackers(reg);
  for (const auto& name : reg.names()) {
    auto t = reg.create(name);
    ASSERT_TRUE(t.ok()) << name;
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(40, 60, 50));
    cv::randu(img, cv::Scalar::all(30), cv::Scalar::all(90));
    cv::Mat bg = img.clone();
    auto draw = [&](int x) {
      cv::Mat f = bg.clone();
      cv::rectangle(f, cv::Rect(x, 100, 30, 30), cv::Scalar(250, 250, 250), cv::FILLED);
      cv::circle(f, {x + 15, 115}, 8, cv::Scalar(0, 0, 200), cv::FILLED);
      return f;
    };
    ASSERT_TRUE((*t)->init(draw(100), next_t(), {100, 100, 30, 30}).ok()) << name;
    EXPECT_FALSE(reg.create(name, YAML::Load("{a: 1}")).ok());
    TrackOutput out;
    for (int i = 1; i <= 10; ++i) {
      auto r = (*t)->update(draw(100 + 2 * i), next_t());
      ASSERT_TRUE(r.ok()) << name;
      out = *r;
    }
    EXPECT_EQ(out.status, TrackStatus::kTracking) << name;
    EXPECT_NEAR(out.box_px.x, 120, 8) << name;
  }
}

}  // namespace
}  // namespace skytrack::vision

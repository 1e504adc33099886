#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "skytrack/tinydrone/optical_flow_tracker.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"
#include "skytrack/core/random.hpp"
#include "synthetic_sequence.hpp"

namespace skytrack::tinydrone {
namespace {

using testing::centre_distance_px;
using testing::SceneParams;
using testing::SyntheticScene;

TEST(OpticalFlowTracker, FollowsASmallBlobOverAMovingBackgroundWithinOnePixel) {
  for (const uint64_t seed : {7u, 8u, 9u}) {
    SceneParams sp;
    sp.seed = seed;
    const SyntheticScene scene(sp);
    OpticalFlowTracker of;
    ASSERT_TRUE(of.init(to_grey(scene.frame(0)), scene.truth(0)).ok());
    ASSERT_FALSE(of.empty());
    double worst = 0.0;
    for (int k = 1; k <= 100; ++k) {
      const cv::Mat grey = to_grey(scene.frame(k));
      const auto box = of.track(grey);
      ASSERT_TRUE(box.has_value()) << "seed " << seed << " frame " << k;
      worst = std::max(worst, centre_distance_px(*box, scene.truth(k)));
      if (k % of.params().replenish_period_frames == 0) of.replenish(grey, *box);
    }
    EXPECT_LT(worst, 1.0) << "seed " << seed;
  }
}

TEST(OpticalFlowTracker, DropsThePointsThatMoveWithTheBackground) {
  // A box twice the blob's size also holds background corners; they move with the camera, far from
  // the target's motion, and must be dropped.
  SceneParams sp;
  sp.target_size_px = {16, 12};
  sp.background_contrast = 40.0;
  sp.background_blur_px = 2.0;  // fine texture: corners of the background inside the box
  const SyntheticScene scene(sp);
  OpticalFlowTracker of;
  const cv::Rect2d t0 = scene.truth(0);
  const cv::Rect2d loose(t0.x - 4, t0.y - 3, t0.width + 8, t0.height + 6);
  ASSERT_TRUE(of.init(to_grey(scene.frame(0)), loose).ok());
  const std::size_t before = of.points().size();
  const auto box = of.track(to_grey(scene.frame(1)));
  ASSERT_TRUE(box.has_value());
  EXPECT_LT(of.points().size(), before);
  EXPECT_NEAR(of.last_motion_px().x, sp.target_velocity_px.x, 0.3);
  EXPECT_NEAR(of.last_motion_px().y, sp.target_velocity_px.y, 0.3);
  for (const auto& p : of.points()) {
    const cv::Rect2d t1 = scene.truth(1);
    EXPECT_TRUE(cv::Rect2d(t1.x - 2, t1.y - 2, t1.width + 4, t1.height + 4).contains(cv::Point2d(p)));
  }
}

TEST(OpticalFlowTracker, FollowsAGrowingTargetsScale) {
  // A textured square zoomed by 1 % per frame: the box grows with the point spread.
  cv::Mat tex(64, 64, CV_8U);
  Rng rng(3, "texture");
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) tex.at<uchar>(y, x) = static_cast<uchar>(rng.uniform_int(0, 255));
  cv::GaussianBlur(tex, tex, cv::Size(), 1.0);
  auto render = [&](double s) {
    cv::Mat img(200, 200, CV_8U, cv::Scalar(128));
    const cv::Mat M = (cv::Mat_<double>(2, 3) << s, 0, 100 - 32 * s, 0, s, 100 - 32 * s);
    cv::warpAffine(tex, img, M, img.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
    return img;
  };
  OpticalFlowParams p;
  p.estimate_scale = true;  // off by default (tiny targets); the MedianFlow-style option is tested here
  OpticalFlowTracker of(p);
  ASSERT_TRUE(of.init(render(1.0), {76, 76, 48, 48}).ok());
  std::optional<cv::Rect2d> box;
  double s = 1.0;
  for (int k = 1; k <= 20; ++k) {
    s *= 1.01;
    box = of.track(render(s));
    ASSERT_TRUE(box.has_value());
  }
  EXPECT_NEAR(box->width, 48 * s, 48 * s * 0.03);
  EXPECT_NEAR(box->x + 0.5 * box->width, 100.0, 0.5);
}

TEST(OpticalFlowTracker, AFlatBoxHasNoPointsAndGivesNoBox) {
  const cv::Mat flat(120, 160, CV_8U, cv::Scalar(90));
  OpticalFlowTracker of;
  ASSERT_TRUE(of.init(flat, {40, 40, 20, 20}).ok());
  EXPECT_TRUE(of.empty());
  EXPECT_FALSE(of.track(flat).has_value());
}

TEST(OpticalFlowTracker, RejectsBadInput) {
  OpticalFlowTracker of;
  EXPECT_FALSE(of.init(cv::Mat(), {0, 0, 5, 5}).ok());
  EXPECT_FALSE(of.init(cv::Mat(50, 50, CV_8UC3), {0, 0, 5, 5}).ok());
  EXPECT_FALSE(of.init(cv::Mat(50, 50, CV_8UC1), {0, 0, 0, 5}).ok());
  // A frame of another size ends the track rather than reading outside the image.
  cv::Mat a(60, 60, CV_8U), b(40, 40, CV_8U);
  Rng rng(1, "noise");
  for (int i = 0; i < a.rows * a.cols; ++i) a.data[i] = static_cast<uchar>(rng.uniform_int(0, 255));
  ASSERT_TRUE(of.init(a, {20, 20, 10, 10}).ok());
  EXPECT_FALSE(of.track(b).has_value());
  EXPECT_TRUE(of.empty());
}

}  // namespace
}  // namespace skytrack::tinydrone

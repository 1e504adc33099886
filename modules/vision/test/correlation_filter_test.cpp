// The translation filter alone: a translated synthetic patch is found at its shift.
#include "skytrack/vision/correlation_filter.hpp"

#include <gtest/gtest.h>

#include "test_images.hpp"

namespace skytrack::vision {
namespace {

using test_images::centre_of;
using test_images::scene_with_object;
using test_images::warp;

// Shifts within the window (a fraction of the target's size), whole and sub-pixel, in every
// direction: the detection at the old position finds the new one to a fraction of a pixel, with a
// high, clear peak.
TEST(CorrelationFilter, FindsATranslatedPatchAtItsShift) {
  const cv::Rect box(170, 120, 40, 32);
  const cv::Mat base = scene_with_object({400, 300}, box, 50);
  const cv::Point2d c = centre_of(box);
  for (const bool colour : {false, true}) {
    KcfParams p;
    p.colour_features = colour;
    const cv::Mat frame = colour ? [&] {
      cv::Mat bgr;
      cv::cvtColor(base, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    }()
                                 : base;
    CorrelationFilter filter(p);
    filter.init(frame, c, box.size());
    ASSERT_TRUE(filter.trained());
    EXPECT_EQ(filter.channels(), 31 + (colour ? 3 : 0));
    for (const cv::Point2d shift : {cv::Point2d(0, 0), cv::Point2d(5, 0), cv::Point2d(0, -6), cv::Point2d(-7, 4),
                                    cv::Point2d(3.5, 2.25), cv::Point2d(-9.75, -8.5)}) {
      const CorrelationDetection d = filter.detect(warp(frame, 1.0, c, shift), c, 1.0);
      SCOPED_TRACE("colour " + std::to_string(colour) + ", shift " + std::to_string(shift.x) + "," + std::to_string(shift.y));
      EXPECT_LT(cv::norm(d.centre_px - (c + shift)), 0.6);
      EXPECT_EQ(d.window_centre_px, c);
      EXPECT_GT(d.peak, 0.5);
      EXPECT_GT(d.psr, 10.0);
      ASSERT_EQ(filter.response().size(), filter.cells());
    }
  }
}

// The response of the training image itself peaks at the zero shift, at about the label's peak (1).
TEST(CorrelationFilter, TrainingImageRespondsAtZeroShift) {
  const cv::Rect box(100, 80, 30, 24);
  const cv::Mat base = scene_with_object({300, 240}, box, 51);
  CorrelationFilter filter{KcfParams{}};
  filter.init(base, centre_of(box), box.size());
  const CorrelationDetection d = filter.detect(base, centre_of(box), 1.0);
  cv::Point best;
  cv::minMaxLoc(filter.response(), nullptr, nullptr, nullptr, &best);
  EXPECT_EQ(best, cv::Point(0, 0));
  EXPECT_NEAR(d.peak, 1.0, 0.05);
  EXPECT_LT(cv::norm(d.centre_px - centre_of(box)), 0.05);
}

// Training on the detection's own sample translated to the found position learns what extracting a
// fresh sample there learns: after it, the next detection of the moved patch agrees with the fresh one's.
TEST(CorrelationFilter, TrainingOnTheTranslatedDetectionSampleMatchesAFreshSample) {
  const cv::Rect box(170, 120, 40, 32);
  const cv::Mat base = scene_with_object({400, 300}, box, 52);
  const cv::Point2d c = centre_of(box), shift(4.0, -3.0);
  const cv::Mat moved = warp(base, 1.0, c, shift);
  CorrelationFilter fresh{KcfParams{}}, reused{KcfParams{}};
  fresh.init(base, c, box.size());
  reused.init(base, c, box.size());
  const CorrelationDetection d = reused.detect(moved, c, 1.0);
  const cv::Mat sample = reused.sample().clone();
  reused.train_on_detection(sample, d, d.centre_px, 0.5);
  fresh.train(moved, d.centre_px, 1.0, 0.5);
  const cv::Mat next = warp(base, 1.0, c, shift * 2.0);
  const CorrelationDetection a = fresh.detect(next, d.centre_px, 1.0), b = reused.detect(next, d.centre_px, 1.0);
  EXPECT_LT(cv::norm(a.centre_px - (c + shift * 2.0)), 0.6);
  EXPECT_LT(cv::norm(b.centre_px - (c + shift * 2.0)), 0.6);
  EXPECT_NEAR(a.peak, b.peak, 0.1);
}

}  // namespace
}  // namespace skytrack::vision

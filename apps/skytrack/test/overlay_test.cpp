// Unit tests of the overlay drawing of `skytrack track`.
#include <gtest/gtest.h>

#include <cmath>

#include "overlay.hpp"

namespace skytrack::app {
namespace {

bool near_colour(const cv::Vec3b& px, const cv::Scalar& c, int tol = 40) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(px[i] - static_cast<int>(c[i])) > tol) return false;
  return true;
}

TEST(Overlay, DrawsBoxInStatusColourAndBanner) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar::all(0));
  OverlayInfo info;
  info.frame_index = 7;
  info.tracker = "test";
  info.output.box_px = cv::Rect2d(100, 120, 60, 40);
  info.output.confidence = 0.8;
  info.output.status = vision::TrackStatus::kTracking;
  draw_track_overlay(img, info);
  const cv::Scalar green = status_colour(vision::TrackStatus::kTracking);
  EXPECT_TRUE(near_colour(img.at<cv::Vec3b>(140, 100), green));  // left edge, mid-height
  EXPECT_TRUE(near_colour(img.at<cv::Vec3b>(159, 130), green));  // bottom edge (last row inside the box)
  EXPECT_EQ(img.at<cv::Vec3b>(140, 130), cv::Vec3b(0, 0, 0));    // inside the box stays untouched
  EXPECT_TRUE(near_colour(img.at<cv::Vec3b>(110, 101), green, 60));  // label background above the box
  // The banner's text is drawn in the status colour on black at the top-left.
  const cv::Mat banner = img(cv::Rect(0, 0, 120, 20));
  EXPECT_GT(cv::countNonZero(banner.reshape(1)), 20);
}

TEST(Overlay, BannerMovesToTheBottomRatherThanHideTheTarget) {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar::all(0));
  OverlayInfo info;
  info.tracker = "test";
  info.output.box_px = cv::Rect2d(10, 2, 40, 30);  // under where the banner would be
  info.output.status = vision::TrackStatus::kTracking;
  draw_track_overlay(img, info);
  EXPECT_EQ(img.at<cv::Vec3b>(15, 30), cv::Vec3b(0, 0, 0));  // inside the box: not covered
  EXPECT_GT(cv::countNonZero(img(cv::Rect(0, 220, 120, 20)).reshape(1)), 20);  // banner text at the bottom
}

TEST(Overlay, LostIsDashedRedAndGreyInputBecomesColour) {
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(0));
  OverlayInfo info;
  info.output.box_px = cv::Rect2d(40, 100, 200, 80);
  info.output.status = vision::TrackStatus::kLost;
  info.groundtruth_px = cv::Rect2d(10, 60, 20, 20);
  draw_track_overlay(img, info);
  ASSERT_EQ(img.type(), CV_8UC3);
  const cv::Scalar red = status_colour(vision::TrackStatus::kLost);
  int on = 0;
  int off = 0;
  for (int x = 45; x < 235; ++x) (near_colour(img.at<cv::Vec3b>(179, x), red) ? on : off)++;  // bottom edge
  EXPECT_GT(on, 40);
  EXPECT_GT(off, 40);  // dashed: gaps along the edge
  EXPECT_TRUE(near_colour(img.at<cv::Vec3b>(70, 10), cv::Scalar(255, 255, 0)));  // ground truth, left edge
  EXPECT_NE(status_colour(vision::TrackStatus::kUncertain), status_colour(vision::TrackStatus::kTracking));
}

}  // namespace
}  // namespace skytrack::app

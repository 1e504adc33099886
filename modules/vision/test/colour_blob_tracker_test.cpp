// Seed 003's colour-blob tracker on synthetic frames (red_target_scene.hpp), against the known boxes.
#include "skytrack/vision/colour_blob_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "red_target_scene.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::vision {
namespace {

namespace scene = red_target_scene;
using Scenario = CentroidTracking::Scenario;
const cv::Size kSize(640, 360);

Timestamp next_t() {
  static int64_t frame = 0;
  return Timestamp::from_ns(++frame * 65'000'000);  // Ts = 0.065 s, seed 003 sec. 3.2.2
}

std::unique_ptr<ColourBlobTracker> make(const ColourBlobParams& p = {}) {
  auto t = ColourBlobTracker::create(p);
  EXPECT_TRUE(t.ok());
  return std::move(*t);
}

cv::Point2d box_centre(const cv::Rect2d& b) { return {b.x + b.width / 2.0, b.y + b.height / 2.0}; }

TEST(ColourBlobSegment, KeepsTheRedRectangleAndNothingOfTheFloor) {
  const cv::Rect target(200, 150, 60, 40);
  const auto s = scene::frame(kSize, target, {}, 3);
  const cv::Mat mask = segment_red(s.frame, {});
  EXPECT_EQ(cv::countNonZero(mask), target.area());
  EXPECT_EQ(cv::countNonZero(mask(target)), target.area());
  // Grey frames carry no colour.
  cv::Mat grey;
  cv::cvtColor(s.frame, grey, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(segment_red(grey, {})), 0);
}

TEST(ColourBlobSegment, HueRangeWrapsThroughZeroAndRejectsOtherHues) {
  cv::Mat img(10, 40, CV_8UC3, cv::Scalar(128, 128, 128));
  img(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(150, 20, 220));  // magenta-red, hue ~ 327 deg: in [300, 25]
  img(cv::Rect(10, 0, 10, 10)).setTo(cv::Scalar(20, 90, 230));  // orange, hue ~ 20 deg: in
  img(cv::Rect(20, 0, 10, 10)).setTo(cv::Scalar(20, 140, 230)); // orange-yellow, hue ~ 34 deg: out
  img(cv::Rect(30, 0, 10, 10)).setTo(cv::Scalar(230, 20, 170)); // violet, hue ~ 283 deg: out
  const cv::Mat mask = segment_red(img, {});
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(0, 0, 10, 10))), 100);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(10, 0, 10, 10))), 100);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(20, 0, 20, 10))), 0);
  ColourBlobParams no_wrap;
  no_wrap.hue_min_deg = 0;
  no_wrap.hue_max_deg = 25;
  EXPECT_EQ(cv::countNonZero(segment_red(img, no_wrap)(cv::Rect(0, 0, 10, 10))), 0);
}

TEST(ColourBlobSegment, OpeningRemovesSpecks) {
  const cv::Rect target(100, 100, 30, 30);
  auto s = scene::frame(kSize, target, {}, 5);
  for (int k = 0; k < 20; ++k) s.frame.at<cv::Vec3b>(20 + 7 * k, 400 + 5 * k) = {30, 20, 220};  // single red pixels
  ColourBlobParams none;
  none.opening_kernel_px = 1;
  EXPECT_EQ(cv::countNonZero(segment_red(s.frame, none)), target.area() + 20);
  EXPECT_EQ(cv::countNonZero(segment_red(s.frame, {})), target.area());
}

TEST(ColourBlobBlobs, AreaCentroidAndBoxOfEachBlobLargestFirst) {
  cv::Mat mask(kSize, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 20, 5, 4)).setTo(255);
  mask(cv::Rect(300, 200, 40, 30)).setTo(255);
  mask(cv::Rect(500, 50, 1, 1)).setTo(255);
  const auto blobs = find_blobs(mask, 2);
  ASSERT_EQ(blobs.size(), 2u);
  EXPECT_EQ(blobs[0].area_px, 1200);
  EXPECT_EQ(blobs[0].box_px, cv::Rect(300, 200, 40, 30));
  EXPECT_NEAR(blobs[0].centroid_px.x, 319.5, 1e-9);
  EXPECT_NEAR(blobs[0].centroid_px.y, 214.5, 1e-9);
  EXPECT_EQ(blobs[1].area_px, 20);
  EXPECT_TRUE(find_blobs(cv::Mat(kSize, CV_8UC1, cv::Scalar(0)), 1).empty());
}

// Appendix A, Algorithm 1, exhaustively over the scenarios of sec. 4.3.2.
TEST(CentroidTracking, TheThreeScenariosOfAppendixA) {
  CentroidTracking ct(50.0);
  ct.reset({100, 100});
  auto o = ct.step(cv::Point2d(105, 100));  // scenario 1
  EXPECT_EQ(o.scenario, Scenario::kInView);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(105, 100));
  o = ct.step(cv::Point2d(400, 300));  // scenario 2: a jump larger than X
  EXPECT_EQ(o.scenario, Scenario::kHoldPrevious);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(105, 100));
  o = ct.step(cv::Point2d(420, 300));  // still far from what was sent: keep sending it
  EXPECT_EQ(o.scenario, Scenario::kHoldSent);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(105, 100));
  o = ct.step(cv::Point2d(110, 102));  // back near the sent centroid: in view again
  EXPECT_EQ(o.scenario, Scenario::kInView);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(110, 102));
  o = ct.step(std::nullopt);  // scenario 3: out of view after a normal frame: the previous centroid
  EXPECT_EQ(o.scenario, Scenario::kHoldPrevious);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(110, 102));
  o = ct.step(std::nullopt);  // consecutively out: the previously sent one
  EXPECT_EQ(o.scenario, Scenario::kHoldSent);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(110, 102));
  o = ct.step(cv::Point2d(120, 105));  // comes back within X
  EXPECT_EQ(o.scenario, Scenario::kInView);
  // A glitch with no red at all (Figure 4.19) is the "Out" case: the previous centroid.
  o = ct.step(std::nullopt);
  EXPECT_EQ(o.scenario, Scenario::kHoldPrevious);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(120, 105));
  // Out after an exception: CentroidSentPrev.
  o = ct.step(std::nullopt);
  EXPECT_EQ(o.centroid_sent_px, cv::Point2d(120, 105));
}

TEST(ColourBlobTracker, FollowsAMovingRedRectangleAmongSmallerDistractors) {
  auto t = make();
  const std::vector<cv::Rect> distractors = {{40, 40, 20, 15}, {560, 280, 25, 25}, {500, 60, 12, 30}};
  cv::Rect target(150, 150, 60, 40);
  auto s = scene::frame(kSize, target, distractors, 7);
  ASSERT_TRUE(t->init(s.frame, next_t(), cv::Rect2d(target)).ok());
  for (int k = 1; k <= 40; ++k) {
    target.x = 150 + 6 * k;
    target.y = 150 + (k % 10) - 5;
    s = scene::frame(kSize, target, distractors, 7 + k);
    auto out = t->update(s.frame, next_t());
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(out->status, TrackStatus::kTracking) << k;
    EXPECT_EQ(out->box_px, cv::Rect2d(target)) << k;
    ASSERT_TRUE(t->last_blob());
    EXPECT_NEAR(t->last_blob()->centroid_px.x, scene::centre(target).x, 1e-9);
    EXPECT_NEAR(t->last_blob()->centroid_px.y, scene::centre(target).y, 1e-9);
  }
}

TEST(ColourBlobTracker, AGlitchedFrameHoldsThePreviousCentroidAndReportsLost) {
  auto t = make();
  const cv::Rect target(300, 260, 50, 40);
  const auto s = scene::frame(kSize, target, {{50, 300, 10, 10}}, 11);
  ASSERT_TRUE(t->init(s.frame, next_t(), cv::Rect2d(target)).ok());
  ASSERT_EQ(t->update(s.frame, next_t())->status, TrackStatus::kTracking);
  auto out = t->update(scene::glitched(s.frame), next_t());  // the red spreads over the top half
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->status, TrackStatus::kLost);
  EXPECT_EQ(t->last_scenario(), Scenario::kHoldPrevious);
  EXPECT_NEAR(box_centre(out->box_px).x, scene::centre(target).x, 0.5 + 1e-9);
  EXPECT_NEAR(box_centre(out->box_px).y, scene::centre(target).y, 0.5 + 1e-9);
  out = t->update(s.frame, next_t());
  EXPECT_EQ(out->status, TrackStatus::kTracking);
  EXPECT_EQ(out->box_px, cv::Rect2d(target));
}

TEST(ColourBlobTracker, OutOfViewPredictsThenReacquires) {
  auto t = make();
  cv::Rect target(560, 160, 50, 40);
  auto s = scene::frame(kSize, target, {}, 13);
  ASSERT_TRUE(t->init(s.frame, next_t(), cv::Rect2d(target)).ok());
  const cv::Point2d last = scene::centre(target);
  // Leaves to the right; the floor alone for 5 frames.
  for (int k = 0; k < 5; ++k) {
    auto out = t->update(scene::floor(kSize, 20 + k), next_t());
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(out->status, TrackStatus::kLost);
    EXPECT_EQ(t->last_scenario(), k == 0 ? Scenario::kHoldPrevious : Scenario::kHoldSent);
    EXPECT_NEAR(box_centre(out->box_px).x, last.x, 0.5 + 1e-9);
  }
  // Out of view with a distractor elsewhere (the third way of sec. 4.3.2): held, not jumped to.
  auto out = t->update(scene::frame(kSize, {60, 60, 20, 20}, {}, 30).frame, next_t());
  EXPECT_EQ(out->status, TrackStatus::kLost);
  EXPECT_NEAR(box_centre(out->box_px).x, last.x, 0.5 + 1e-9);
  // Back in view near where it left.
  target.x = 540;
  out = t->update(scene::frame(kSize, target, {}, 31).frame, next_t());
  EXPECT_EQ(out->status, TrackStatus::kTracking);
  EXPECT_EQ(out->box_px, cv::Rect2d(target));
}

TEST(ColourBlobTracker, RegistryParametersAreCheckedByName) {
  TrackerRegistry reg;
  register_colour_blob_tracker(reg);
  EXPECT_TRUE(reg.create("colour-blob").ok());
  auto bad = reg.create("colour-blob", YAML::Load("{hue_min_deg: 400}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("hue_min_deg"), std::string::npos) << bad.error().message;
  bad = reg.create("colour-blob", YAML::Load("{saturation_min: -0.1}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("saturation_min"), std::string::npos);
  bad = reg.create("colour-blob", YAML::Load("{opening_kernel_px: 4}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("opening_kernel_px"), std::string::npos);
  bad = reg.create("colour-blob", YAML::Load("{hue: 3}"));
  EXPECT_FALSE(bad.ok());
  ColourBlobParams p;
  p.value_min = 2.0;
  auto c = ColourBlobTracker::create(p);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("value_min"), std::string::npos);
}

TEST(ColourBlobTracker, GreyFramesAndBadCallsAreHandled) {
  auto t = make();
  const cv::Mat grey(kSize, CV_8UC1, cv::Scalar(100));
  EXPECT_FALSE(t->update(grey, next_t()).ok());  // before init
  ASSERT_TRUE(t->init(grey, next_t(), {100, 100, 30, 30}).ok());
  auto out = t->update(grey, next_t());
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->status, TrackStatus::kLost);
  const Timestamp same = next_t();
  ASSERT_TRUE(t->update(grey, same).ok());
  EXPECT_FALSE(t->update(grey, same).ok());  // time must increase
}

}  // namespace
}  // namespace skytrack::vision

namespace skytrack::vision {
namespace {

// The run-length labelling against OpenCV's pixel labelling (8-connectivity) on seeded random masks
// with diagonal contacts, holes and U shapes.
TEST(ColourBlobBlobs, AgreesWithOpenCvConnectedComponents) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rng rng(seed, "blob masks");
    cv::Mat mask(90, 130, CV_8UC1, cv::Scalar(0));
    for (int k = 0; k < 40; ++k) {
      const int x = int(rng.uniform(0, 125)), y = int(rng.uniform(0, 85));
      mask(cv::Rect(x, y, 1 + int(rng.uniform(0, 5)), 1 + int(rng.uniform(0, 5)))).setTo(255);
    }
    for (int k = 0; k < 200; ++k) mask.at<uint8_t>(int(rng.uniform(0, 90)), int(rng.uniform(0, 130))) = 255;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<std::tuple<int, int, int, int, int, double, double>> expected;
    for (int i = 1; i < n; ++i)
      expected.emplace_back(stats.at<int>(i, cv::CC_STAT_AREA), stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                            stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT), centroids.at<double>(i, 0),
                            centroids.at<double>(i, 1));
    std::vector<std::tuple<int, int, int, int, int, double, double>> got;
    for (const Blob& b : find_blobs(mask, 1))
      got.emplace_back(b.area_px, b.box_px.x, b.box_px.y, b.box_px.width, b.box_px.height, b.centroid_px.x, b.centroid_px.y);
    std::sort(expected.begin(), expected.end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got.size(), expected.size()) << seed;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(std::get<0>(got[i]), std::get<0>(expected[i]));
      EXPECT_EQ(std::get<1>(got[i]), std::get<1>(expected[i]));
      EXPECT_EQ(std::get<2>(got[i]), std::get<2>(expected[i]));
      EXPECT_EQ(std::get<3>(got[i]), std::get<3>(expected[i]));
      EXPECT_EQ(std::get<4>(got[i]), std::get<4>(expected[i]));
      EXPECT_NEAR(std::get<5>(got[i]), std::get<5>(expected[i]), 1e-9);
      EXPECT_NEAR(std::get<6>(got[i]), std::get<6>(expected[i]), 1e-9);
    }
  }
}

}  // namespace
}  // namespace skytrack::vision

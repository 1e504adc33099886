#include "skytrack/vision/kcf_tracker.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "skytrack/core/params.hpp"
#include "skytrack/core/random.hpp"
#include "skytrack/vision/kcf_variants.hpp"
#include "test_images.hpp"

namespace skytrack::vision {
namespace {

// Capture times for the frames a test gives its trackers: 10 fps, one frame later at each call, so
// that they increase over every init() and update() of the test program.
Timestamp next_t() {
  static int64_t frame = 0;
  return Timestamp::from_ns(++frame * 100'000'000);
}

// Frame k of a 30 Hz clock, as the simulator stamps its captures.
Timestamp at_30hz(int64_t k) { return Timestamp::from_ns(std::llround(static_cast<double>(k) * 1e9 / 30.0)); }

using test_images::texture;  // shared with the tests of the parts

cv::Point2d centre_of(const cv::Rect2d& b) { return {b.x + b.width / 2, b.y + b.height / 2}; }

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  return i / (a.area() + b.area() - i);
}

// Warps an image by x' = s (x - c) + c + t (scale s about point c, then translation t).
cv::Mat warp(const cv::Mat& img, double s, cv::Point2d c, cv::Point2d t) {
  // OpenCV pixel-centre coordinates are box coordinates minus 0.5: the map is the same affine map.
  const cv::Point2d cc(c.x - 0.5, c.y - 0.5);
  const cv::Matx23d M(s, 0, (1 - s) * cc.x + t.x, 0, s, (1 - s) * cc.y + t.y);
  cv::Mat out;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

// A textured image with a more contrasted textured object in `box`.
cv::Mat scene_with_object(cv::Size size, const cv::Rect& box, uint64_t seed) {
  cv::Mat img = texture(size, seed, 2.0, 30.0);
  texture(box.size(), seed + 1, 1.2, 60.0).copyTo(img(box));
  return img;
}

struct Track {
  std::vector<TrackOutput> out;
};

TEST(KcfTracker, SubPixelAccuracyOnTranslatedPattern) {
  const cv::Rect box(180, 130, 40, 32);
  const cv::Mat base = scene_with_object({400, 300}, box, 10);
  KcfTracker kcf;
  ASSERT_TRUE(kcf.init(base, next_t(), box).ok());
  double max_err = 0, sum_err = 0;
  int n = 0;
  for (int k = 1; k <= 20; ++k) {
    const cv::Point2d shift(0.37 * k, -0.23 * k);  // sub-pixel steps: never a whole pixel or cell
    auto r = kcf.update(warp(base, 1.0, {0, 0}, shift), next_t());
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, TrackStatus::kTracking) << "frame " << k;
    const cv::Point2d truth = centre_of(box) + shift;
    const double err = cv::norm(centre_of(r->box_px) - truth);
    max_err = std::max(max_err, err);
    sum_err += err;
    ++n;
  }
  EXPECT_LT(max_err, 0.5);
  EXPECT_LT(sum_err / n, 0.25);
}

TEST(KcfTracker, SubPixelAccuracyOnTinyUpsampledTarget) {
  // A 10 x 8 px target in a 320 x 256 frame: the template upsamples it about 3.8 times.
  const cv::Rect box(150, 120, 10, 8);
  const cv::Mat base = scene_with_object({320, 256}, box, 20);
  KcfTracker kcf;
  ASSERT_TRUE(kcf.init(base, next_t(), box).ok());
  double max_err = 0;
  for (int k = 1; k <= 20; ++k) {
    const cv::Point2d shift(-0.31 * k, 0.17 * k);
    auto r = kcf.update(warp(base, 1.0, {0, 0}, shift), next_t());
    ASSERT_TRUE(r.ok());
    EXPECT_NE(r->status, TrackStatus::kLost) << "frame " << k;
    max_err = std::max(max_err, cv::norm(centre_of(r->box_px) - (centre_of(box) + shift)));
  }
  EXPECT_LT(max_err, 0.5);
}

// At 30 Hz.
void check_scale(double step, double interval_s = 0.0) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 30);
  const cv::Point2d c = centre_of(box);
  KcfParams p;
  p.scale_interval_s = interval_s;
  KcfTracker kcf(p);
  ASSERT_TRUE(kcf.init(base, at_30hz(0), box).ok());
  double s = 1.0;
  for (int k = 1; k <= 25; ++k) {
    s *= step;
    auto r = kcf.update(warp(base, s, c, {0.2 * k, 0.1 * k}), at_30hz(k));
    ASSERT_TRUE(r.ok());
    ASSERT_NE(r->status, TrackStatus::kLost) << "frame " << k;
    EXPECT_LT(cv::norm(centre_of(r->box_px) - (c + cv::Point2d(0.2 * k, 0.1 * k))), 1.0) << "frame " << k;
  }
  EXPECT_NEAR(kcf.scale() / s, 1.0, 0.03) << "true scale " << s;
}

TEST(KcfTracker, ScaleEstimateOnGrowingPattern) { check_scale(1.01); }
TEST(KcfTracker, ScaleEstimateOnShrinkingPattern) { check_scale(1.0 / 1.01); }
// kcf-onboard's scale filter runs every 1/15 s, every second frame at 30 Hz (25 frames: the last
// frame, odd, has no estimate).
TEST(KcfTracker, ScaleEstimateEverySecondFrame) {
  check_scale(1.01, 1.0 / 15.0);
  check_scale(1.0 / 1.01, 1.0 / 15.0);
}

// The scale interval in seconds, on the frames the old count of frames chose: at 30 Hz with 1/15 s
// the 2nd, 4th, ... tracked frame after init, at 10 fps every frame, and the count goes on in
// delivered frames over a dropped one (frame 5 is never given).
TEST(KcfTracker, ScaleIntervalInSecondsPicksWholeFramesAtTheMeasuredRate) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 30);
  const cv::Point2d c = centre_of(box);
  struct Case {
    double hz;
    double interval_s;
    std::vector<int> delivered;  // frame numbers given to update() (init: frame 0)
    std::vector<int> scale_frames;  // those on which the scale filter ran
  };
  const std::vector<Case> cases = {
      {30.0, 1.0 / 15.0, {1, 2, 3, 4, 5, 6, 7, 8}, {2, 4, 6, 8}},
      {30.0, 0.0667, {1, 2, 3, 4, 6, 7, 8, 9}, {2, 4, 7, 9}},   // a drop: still every second frame given
      {30.0, 0.1, {1, 2, 3, 4, 5, 6, 7, 8}, {3, 6}},             // floor(0.1 x 30) = 3
      {25.0, 1.0 / 15.0, {1, 2, 3, 4}, {1, 2, 3, 4}},            // floor(25 / 15) = 1, as the closed loop gave
      {10.0, 1.0 / 15.0, {1, 2, 3, 4}, {1, 2, 3, 4}},            // the benchmark's 10 fps: every frame
      {30.0, 0.0, {1, 2, 3}, {1, 2, 3}},                         // kcf: every frame
  };
  for (const Case& tc : cases) {
    SCOPED_TRACE("hz " + std::to_string(tc.hz) + ", interval " + std::to_string(tc.interval_s) + " s");
    KcfParams p;
    p.scale_interval_s = tc.interval_s;
    KcfTracker kcf(p);
    auto t = [&](int k) { return Timestamp::from_ns(std::llround(k * 1e9 / tc.hz)); };
    ASSERT_TRUE(kcf.init(base, t(0), box).ok());
    std::vector<int> ran;
    double s = 1.0, last_scale = kcf.scale();
    for (const int k : tc.delivered) {
      s = std::pow(1.02, k);
      auto r = kcf.update(warp(base, s, c, {0.0, 0.0}), t(k));
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->status, TrackStatus::kTracking) << "frame " << k;
      if (kcf.scale() != last_scale) ran.push_back(k);  // the pattern grows every frame: each run moves the scale
      last_scale = kcf.scale();
    }
    EXPECT_EQ(ran, tc.scale_frames);
    EXPECT_NEAR(to_seconds(kcf.frame_period()), 1.0 / tc.hz, 1e-8);
  }
}

TEST(KcfTracker, CaptureTimesMustIncrease) {
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 30);
  KcfTracker kcf;
  ASSERT_TRUE(kcf.init(base, at_30hz(5), box).ok());
  EXPECT_FALSE(kcf.update(base, at_30hz(5)).ok());
  EXPECT_FALSE(kcf.update(base, at_30hz(4)).ok());
  EXPECT_TRUE(kcf.update(base, at_30hz(6)).ok());
  EXPECT_FALSE(kcf.update(base, at_30hz(6)).ok());
  // A new init starts a new clock.
  ASSERT_TRUE(kcf.init(base, at_30hz(0), box).ok());
  EXPECT_TRUE(kcf.update(base, at_30hz(1)).ok());
}

TEST(KcfTracker, DetectionSampleTrainingTracksScaleAndPositionAsFreshSamples) {
  // Training on the detection's sample (translated in the Fourier domain) against extracting a fresh
  // one at the found position and size (the KCF paper): the same growing, moving pattern, the same accuracy.
  const cv::Rect box(170, 120, 60, 48);
  const cv::Mat base = scene_with_object({400, 300}, box, 31);
  const cv::Point2d c = centre_of(box);
  for (const bool reuse : {false, true}) {
    KcfParams p;
    p.train_on_detection_sample = reuse;
    KcfTracker kcf(p);
    ASSERT_TRUE(kcf.init(base, next_t(), box).ok());
    double s = 1.0, max_err = 0.0;
    for (int k = 1; k <= 30; ++k) {
      s *= 1.008;
      const cv::Point2d t(0.7 * k, -0.4 * k);
      auto r = kcf.update(warp(base, s, c, t), next_t());
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->status, TrackStatus::kTracking) << "reuse " << reuse << " frame " << k;
      max_err = std::max(max_err, cv::norm(centre_of(r->box_px) - (c + t)));
    }
    EXPECT_LT(max_err, 1.0) << "reuse " << reuse;
    EXPECT_NEAR(kcf.scale() / s, 1.0, 0.03) << "reuse " << reuse << ", true scale " << s;
  }
}

TEST(KcfTracker, FullOcclusionIsLostAndTheBoxDoesNotDrift) {
  const cv::Size size(400, 300);
  const cv::Mat background = texture(size, 40, 2.0, 15.0);
  const cv::Mat object = texture({36, 30}, 41, 1.2, 60.0);
  const cv::Mat occluder = texture({80, 70}, 42, 2.0, 30.0);
  auto frame = [&](int k, bool occluded) {
    cv::Mat f = background.clone();
    object.copyTo(f(cv::Rect(150 + k / 2, 120, object.cols, object.rows)));
    if (occluded) occluder.copyTo(f(cv::Rect(130, 100, occluder.cols, occluder.rows)));
    return f;
  };
  KcfTracker kcf;
  ASSERT_TRUE(kcf.init(frame(0, false), next_t(), cv::Rect2d(150, 120, 36, 30)).ok());
  cv::Rect2d last_tracked;
  double last_peak = 0.0;
  for (int k = 1; k < 20; ++k) {
    auto r = kcf.update(frame(k, false), next_t());
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, TrackStatus::kTracking);
    EXPECT_LT(cv::norm(centre_of(r->box_px) - cv::Point2d(150 + k / 2 + 18, 135)), 3.0) << "frame " << k;
    last_tracked = r->box_px;
    last_peak = r->confidence;
  }
  std::optional<cv::Rect2d> lost_box;
  for (int k = 20; k < 40; ++k) {
    auto r = kcf.update(frame(k, true), next_t());
    ASSERT_TRUE(r.ok());
    if (k == 20) {
      EXPECT_EQ(r->status, TrackStatus::kLost) << "the target vanished under the occluder";
      // Under the paper's absolute threshold or, here, a sudden fall of the peak.
      EXPECT_TRUE(r->confidence < kcf.params().loss_threshold || r->confidence < kcf.params().relative_loss_factor * last_peak)
          << r->confidence;
    }
    if (r->status == TrackStatus::kLost) {
      if (!lost_box) lost_box = r->box_px;
      EXPECT_EQ(r->box_px, *lost_box) << "frame " << k << ": the box drifted while lost";
    } else {
      ADD_FAILURE() << "frame " << k << ": re-acquired on the occluder (peak " << r->confidence << ")";
    }
  }
  ASSERT_TRUE(lost_box.has_value());
  EXPECT_EQ(*lost_box, last_tracked) << "while lost, the box is the last one seen";
}

TEST(KcfTracker, PaperThresholdAloneDetectsAFullOcclusion) {
  // Seed 000's criterion on its own (no relative test): a flat occluder drives the peak under 0.17.
  const cv::Mat background = texture({400, 300}, 45, 2.0, 15.0);
  const cv::Mat object = texture({36, 30}, 46, 1.2, 60.0);
  auto frame = [&](bool occluded) {
    cv::Mat f = background.clone();
    object.copyTo(f(cv::Rect(150, 120, object.cols, object.rows)));
    if (occluded) f(cv::Rect(110, 80, 120, 110)).setTo(cv::Scalar(128));
    return f;
  };
  KcfParams p;
  p.relative_loss_factor = 0.0;
  KcfTracker kcf(p);
  ASSERT_TRUE(kcf.init(frame(false), next_t(), cv::Rect2d(150, 120, 36, 30)).ok());
  for (int k = 0; k < 5; ++k) ASSERT_EQ(kcf.update(frame(false), next_t())->status, TrackStatus::kTracking);
  auto r = kcf.update(frame(true), next_t());
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, TrackStatus::kLost);
  EXPECT_LT(r->confidence, 0.17);
}

TEST(KcfTracker, RedetectsReappearanceElsewhereWithCameraMotion) {
  // The camera pans (the background moves 3 px right and 1.5 px up per frame) while the target
  // crosses the frame to the right, leaves it, stays out of view for 10 frames and comes back in at
  // the other side of the frame, 400 px from where it left.
  const cv::Mat world = texture({900, 600}, 50, 2.0, 15.0);
  const cv::Mat object = texture({30, 26}, 51, 1.2, 60.0);
  const cv::Size frame_size(480, 360);
  auto target_at = [](int k) {  // frame coordinates of the target's top-left corner
    if (k < 35) return cv::Point2d(300 + 7.0 * k, 150 + 0.5 * k);
    return cv::Point2d(80 - 2.0 * (k - 35), 250 - 1.0 * (k - 35));
  };
  auto truth = [&](int k) {
    const cv::Point2d t = target_at(k);
    return cv::Rect2d(std::lround(t.x), std::lround(t.y), object.cols, object.rows);
  };
  auto frame = [&](int k) {
    const cv::Point2d cam(200 - 3.0 * k, 120 + 1.5 * k);  // world pixel at the frame's top-left
    cv::Mat f = world(cv::Rect(int(std::lround(cam.x)), int(std::lround(cam.y)), frame_size.width, frame_size.height)).clone();
    const cv::Rect box(truth(k));
    const cv::Rect visible = box & cv::Rect(0, 0, frame_size.width, frame_size.height);
    if (!visible.empty()) object(visible - box.tl()).copyTo(f(visible));
    return f;
  };
  auto in_view = [&](int k) { return (truth(k) & cv::Rect2d(0, 0, frame_size.width, frame_size.height)).area() > 0; };

  // The moving-object detector on every lost frame (seed 000), and every 1/15 s at 30 Hz, on every
  // second one (kcf-onboard): its difference then spans two frames, and the camera motion it carries
  // the search with too.
  for (const int interval : {1, 2}) {
  SCOPED_TRACE("detector every " + std::to_string(interval) + " frames");
  KcfParams p;
  p.redetect_motion_interval_s = interval == 1 ? 0.0 : 1.0 / 15.0;
  KcfTracker kcf(p);
  ASSERT_TRUE(kcf.init(frame(0), at_30hz(0), truth(0)).ok());
  int lost_at = -1, reacquired_at = -1;
  for (int k = 1; k < 50; ++k) {
    auto r = kcf.update(frame(k), at_30hz(k));
    ASSERT_TRUE(r.ok());
    const bool lost = r->status == TrackStatus::kLost;
    if (lost && lost_at >= 0 && k < 35) {
      // The detector ran (a foreground threshold) on the loss frame and every interval-th frame after.
      EXPECT_EQ(kcf.last_motion().threshold > 0.0, (k - lost_at) % interval == 0) << "frame " << k;
    }
    if (k < 20) {
      EXPECT_GT(iou(r->box_px, truth(k)), 0.6) << "frame " << k;
    }
    if (lost && lost_at < 0) lost_at = k;
    if (!in_view(k)) {
      EXPECT_TRUE(lost) << "frame " << k << ": the target is out of view";
    }
    if (k >= 35 && !lost && reacquired_at < 0) reacquired_at = k;
    if (reacquired_at >= 0) {
      EXPECT_GT(iou(r->box_px, truth(k)), 0.5) << "frame " << k;
    }
  }
  EXPECT_GE(lost_at, 20);
  EXPECT_GE(reacquired_at, 35);
  EXPECT_LE(reacquired_at, 37 + interval) << "the reappearance was not re-detected quickly";
  }
}

// A colour target walks behind an occluder whose texture has the same shapes in other colours (a
// building's edges): fHOG cannot tell them apart, so the response stays high and seed 000's loss test
// alone keeps "tracking" the occluder; the colour evidence falls to zero and reports the loss.
TEST(KcfTracker, ColourEvidenceReportsAnOccluderWithTheTargetsShapes) {
  const cv::Size size(400, 300);
  const cv::Mat ground_t = texture(size, 70, 2.0, 15.0);
  const cv::Mat shape = texture({40, 64}, 71, 1.2, 60.0);
  cv::Mat ground, target, occluder;
  {
    cv::Mat g3[] = {ground_t * 0.5, ground_t * 0.9, ground_t * 0.55};  // green grass
    cv::merge(g3, 3, ground);
    cv::Mat t3[] = {shape * 0.25, shape * 0.25, shape};  // red shirt
    cv::merge(t3, 3, target);
    cv::Mat o3[] = {shape * 0.85, shape * 0.9, shape * 0.95};  // a beige wall with the same edges
    cv::merge(o3, 3, occluder);
  }
  const cv::Rect box(180, 110, 40, 64);
  auto frame = [&](bool occluded) {
    cv::Mat f = ground.clone();
    (occluded ? occluder : target).copyTo(f(box));
    return f;
  };
  auto run = [&](const KcfParams& p) {
    KcfTracker kcf(p);
    EXPECT_TRUE(kcf.init(frame(false), next_t(), box).ok());
    for (int k = 0; k < 10; ++k) EXPECT_EQ(kcf.update(frame(false), next_t())->status, TrackStatus::kTracking);
    int lost_after = -1;
    for (int k = 1; k <= 30 && lost_after < 0; ++k)
      if (kcf.update(frame(true), next_t())->status == TrackStatus::kLost) lost_after = k;
    return lost_after;
  };
  KcfParams off;
  off.occlusion_evidence_factor = 0.0;
  EXPECT_EQ(run(off), -1) << "the response alone does not see this occlusion (else the test shows nothing)";
  const KcfParams on;
  const int lost_after = run(on);
  EXPECT_GE(lost_after, 1);
  EXPECT_LE(lost_after, on.occlusion_frames + 1) << "lost within occlusion_frames of the occlusion";
}

TEST(KcfTracker, ScaleHintBoundsAndPullsTheScale) {
  const cv::Rect box(100, 80, 30, 24);
  const cv::Mat grey = scene_with_object({300, 240}, box, 72);
  // At 1.8 times the object's size the peak is low enough for a loss now and then; without the scale
  // cycle a re-detection keeps the scale, which is what the last check looks at.
  KcfParams p;
  p.redetect_scale_levels = 0;
  KcfTracker kcf(p);
  ASSERT_TRUE(kcf.init(grey, next_t(), box).ok());
  TrackHint hint;
  hint.scale = 1.8;  // the range says the target is now 1.8 times as big as at the selection
  ASSERT_TRUE(kcf.update(grey, next_t(), hint).ok());
  EXPECT_GE(kcf.scale(), 1.8 / kcf.params().scale_hint_max_ratio - 1e-9);
  double previous = kcf.scale();
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(kcf.update(grey, next_t(), hint).ok());
    EXPECT_GE(kcf.scale(), previous - 0.02) << "frame " << k << ": pulled towards the hint";
    previous = kcf.scale();
  }
  EXPECT_NEAR(kcf.scale(), 1.8, 0.2);
  // Without hints the scale filter is on its own again: the image did not change, nor does the scale much.
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(kcf.update(grey, next_t()).ok());
  EXPECT_NEAR(kcf.scale(), previous, 0.1);
}

TEST(KcfTracker, PositionHintCentresTheSearchWhileLost) {
  // The target vanishes and comes back, static, 260 px away. With one candidate a frame (the search
  // centre), only the hint finds it there.
  const cv::Mat background = texture({480, 360}, 73, 2.0, 15.0);
  const cv::Mat object = texture({36, 30}, 74, 1.2, 60.0);
  auto frame = [&](int where) {  // 0: first place, 1: gone, 2: second place
    cv::Mat f = background.clone();
    if (where == 0) object.copyTo(f(cv::Rect(60, 60, 36, 30)));
    if (where == 2) object.copyTo(f(cv::Rect(300, 160, 36, 30)));
    return f;
  };
  auto run = [&](bool with_hint, std::optional<double> radius_px = std::nullopt) {
    KcfParams p;
    p.max_candidates = 1;
    KcfTracker kcf(p);
    EXPECT_TRUE(kcf.init(frame(0), next_t(), cv::Rect2d(60, 60, 36, 30)).ok());
    for (int k = 0; k < 5; ++k) EXPECT_NE(kcf.update(frame(0), next_t())->status, TrackStatus::kLost);
    EXPECT_EQ(kcf.update(frame(1), next_t())->status, TrackStatus::kLost);
    for (int k = 0; k < 5; ++k) {
      const auto prior =
          with_hint ? std::optional<TrackHint>(TrackHint{cv::Point2d(300 + 18 + 6, 160 + 15 - 4), std::nullopt, radius_px, std::nullopt, std::nullopt}) : std::nullopt;
      auto r = kcf.update(frame(2), next_t(), prior);
      if (r->status != TrackStatus::kLost) return iou(r->box_px, cv::Rect2d(300, 160, 36, 30));
    }
    return -1.0;
  };
  EXPECT_LT(run(false), 0.0) << "without the hint the search stays at the last place";
  EXPECT_GT(run(true), 0.7);
  EXPECT_GT(run(true, 20.0), 0.7) << "the target is 7 px from the hint, inside a 20 px gate";
  EXPECT_LT(run(true, 3.0), 0.0) << "outside a 3 px gate nothing re-acquires";
}

TEST(KcfTracker, RedetectionCyclesScalesWithoutAScaleHint) {
  // The target vanishes and comes back at the same place, 1 / 1.35 as big (it walked away while
  // hidden). No hint says how big: only the re-detection's scale cycle scores a window of its size.
  const cv::Mat background = texture({480, 360}, 75, 2.0, 15.0);
  const cv::Mat object = texture({54, 45}, 76, 1.2, 60.0);
  const cv::Rect2d first(200, 150, 54, 45);
  const cv::Size small_size(40, 33);
  const cv::Rect2d second(first.x + (first.width - small_size.width) / 2.0, first.y + (first.height - small_size.height) / 2.0,
                          small_size.width, small_size.height);
  cv::Mat small;
  cv::resize(object, small, small_size, 0, 0, cv::INTER_AREA);
  auto frame = [&](int where) {  // 0: as selected, 1: gone, 2: back, smaller
    cv::Mat f = background.clone();
    if (where == 0) object.copyTo(f(cv::Rect(first)));
    if (where == 2) small.copyTo(f(cv::Rect(second)));
    return f;
  };
  auto run = [&](int levels, int after_frames = 0) {
    KcfParams p;
    p.redetect_scale_levels = levels;
    p.redetect_scale_after_frames = after_frames;
    KcfTracker kcf(p);
    EXPECT_TRUE(kcf.init(frame(0), next_t(), first).ok());
    for (int k = 0; k < 5; ++k) EXPECT_NE(kcf.update(frame(0), next_t())->status, TrackStatus::kLost);
    EXPECT_EQ(kcf.update(frame(1), next_t())->status, TrackStatus::kLost);
    for (int k = 0; k < 2 * (2 * levels + 1); ++k) {
      auto r = kcf.update(frame(2), next_t());
      if (r->status != TrackStatus::kLost) return iou(r->box_px, second);
    }
    return -1.0;
  };
  EXPECT_LT(run(0), 0.6) << "at the last size only, no window fits the smaller target";
  EXPECT_GT(run(2), 0.75) << "the cycle's 1/1.35 size re-acquires it with its new size";
  EXPECT_LT(run(2, 1000), 0.6) << "the cycle starts only redetect_scale_after_frames after the loss";
}

TEST(KcfTracker, RedetectionNeedsConfirmationInConsecutiveFrames) {
  // The target vanishes; then, while it is away, a look-alike flickers between two far-apart places
  // (never twice in a row at one); then the target comes back and stays. Only a candidate that passes
  // in redetect_confirm_frames frames in a row at one place re-acquires.
  const cv::Mat background = texture({480, 360}, 77, 2.0, 15.0);
  const cv::Mat object = texture({36, 30}, 78, 1.2, 60.0);
  const cv::Rect home(200, 150, 36, 30);
  auto frame = [&](std::optional<cv::Rect> where) {
    cv::Mat f = background.clone();
    if (where) object.copyTo(f(*where));
    return f;
  };
  auto run = [&](int confirm_frames, int& flicker_hits) {
    KcfParams p;
    p.redetect_confirm_frames = confirm_frames;
    KcfTracker kcf(p);
    EXPECT_TRUE(kcf.init(frame(home), next_t(), home).ok());
    for (int k = 0; k < 5; ++k) EXPECT_NE(kcf.update(frame(home), next_t())->status, TrackStatus::kLost);
    EXPECT_EQ(kcf.update(frame(std::nullopt), next_t())->status, TrackStatus::kLost);
    flicker_hits = 0;
    for (int k = 0; k < 12; ++k) {
      const cv::Rect at = k % 2 == 0 ? cv::Rect(200 + 60, 150, 36, 30) : cv::Rect(200 - 60, 150 + 40, 36, 30);
      auto r = kcf.update(frame(at), next_t());
      if (r->status != TrackStatus::kLost) {
        ++flicker_hits;
        return -1;  // re-acquired on the flicker
      }
    }
    for (int k = 1; k <= 6; ++k) {
      auto r = kcf.update(frame(home), next_t());
      if (r->status != TrackStatus::kLost) return k;
    }
    return 0;
  };
  int hits = 0;
  EXPECT_EQ(run(1, hits), -1) << "without confirmation a flicker re-acquires";
  EXPECT_EQ(hits, 1);
  const int frames_to_reacquire = run(3, hits);
  EXPECT_EQ(hits, 0) << "with 3 frames the flicker never confirms";
  EXPECT_EQ(frames_to_reacquire, 3) << "the steady target confirms on its third frame";
}

TEST(KcfTracker, AcceptsGreyAndBgrAndExposesTheResponse) {
  const cv::Rect box(100, 80, 30, 24);
  const cv::Mat grey = scene_with_object({300, 240}, box, 60);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  for (const cv::Mat* f : std::initializer_list<const cv::Mat*>{&grey, &bgr}) {
    KcfTracker kcf;
    ASSERT_TRUE(kcf.init(*f, next_t(), box).ok());
    auto r = kcf.update(*f, next_t());
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, TrackStatus::kTracking);
    EXPECT_GT(r->confidence, 0.5);
    ASSERT_TRUE(r->psr.has_value());
    EXPECT_GT(*r->psr, 10.0);
    const cv::Mat resp = kcf.response_map();
    ASSERT_EQ(resp.size(), kcf.feature_cells());
    cv::Point peak;
    double max_value = 0;
    cv::minMaxLoc(resp, nullptr, &max_value, nullptr, &peak);
    EXPECT_EQ(peak, cv::Point(resp.cols / 2, resp.rows / 2));  // no motion: peak at the centre
    EXPECT_NEAR(max_value, r->confidence, 1e-6);
  }
}

TEST(KcfTracker, RejectsMisuse) {
  KcfTracker kcf;
  const cv::Mat f(100, 100, CV_8U, cv::Scalar(0));
  auto r = kcf.update(f, next_t());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kFailedPrecondition);
  EXPECT_FALSE(kcf.init(f, next_t(), cv::Rect2d(200, 200, 10, 10)).ok());
  EXPECT_FALSE(kcf.init(cv::Mat(), next_t(), cv::Rect2d(0, 0, 10, 10)).ok());
  ASSERT_TRUE(kcf.init(f, next_t(), cv::Rect2d(40, 40, 10, 10)).ok());
  EXPECT_FALSE(kcf.update(cv::Mat(100, 100, CV_16U), next_t()).ok());
}

TEST(KcfTracker, ParametersAreValidated) {
  KcfParams p;
  EXPECT_TRUE(validate(p).ok());
  p.uncertain_threshold = 0.1;  // below the loss threshold
  EXPECT_FALSE(validate(p).ok());
  p = {};
  p.scale.scale_count = 16;
  EXPECT_FALSE(validate(p).ok());
  p = {};
  p.padding = -1.0;
  auto s = validate(p);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("padding"), std::string::npos);
  EXPECT_FALSE(KcfTracker::create(p).ok());
}

// The variants are the YAML files of modules/vision/config, embedded at build time: each one parses,
// validates and is registered under its name.
TEST(KcfTracker, VariantsAreTheEmbeddedYamlFiles) {
  std::vector<std::string> names;
  for (const KcfVariant& v : kcf_variants()) {
    names.push_back(v.name);
    EXPECT_FALSE(v.description.empty()) << v.name;
    ASSERT_TRUE(v.params.IsMap()) << v.name;
    auto p = load_params<KcfParams>(v.params, v.name);
    ASSERT_TRUE(p.ok()) << v.name << ": " << p.error().message;
    EXPECT_TRUE(validate(*p).ok()) << v.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"kcf", "kcf-onboard", "kcf-no-evidence", "kcf-paper", "kcf-robust"}));
  TrackerRegistry registry;
  register_kcf_trackers(registry);
  for (const auto& n : names) {
    EXPECT_TRUE(registry.contains(n)) << n;
    EXPECT_FALSE(registry.description(n).empty()) << n;
  }
  // kcf is the defaults; kcf-paper switches the additions off.
  auto paper = registry.create("kcf-paper");
  ASSERT_TRUE(paper.ok());
  const KcfParams& pp = dynamic_cast<KcfTracker*>(paper->get())->params();
  EXPECT_FALSE(pp.colour_features);
  EXPECT_FALSE(pp.scale_adaptation);
  EXPECT_FALSE(pp.motion.compensate_motion);
  auto none = registry.create("kcf-no-evidence");
  ASSERT_TRUE(none.ok());
  EXPECT_EQ(dynamic_cast<KcfTracker*>(none->get())->params().occlusion_evidence_factor, 0.0);
}

TEST(KcfTracker, RegistryCreatesBothVariantsWithParameters) {
  TrackerRegistry registry;
  register_kcf_trackers(registry);
  ASSERT_TRUE(registry.contains("kcf"));
  ASSERT_TRUE(registry.contains("kcf-paper"));
  ASSERT_TRUE(registry.contains("kcf-no-evidence"));
  ASSERT_TRUE(registry.contains("kcf-onboard"));
  auto onboard = registry.create("kcf-onboard");
  ASSERT_TRUE(onboard.ok());
  const KcfParams& op = dynamic_cast<KcfTracker*>(onboard->get())->params();
  EXPECT_GT(op.colour_recentre_weight, 0.0);
  EXPECT_TRUE(op.keep_reference_peak);
  EXPECT_EQ(op.redetect_confirm_frames, 3);
  EXPECT_EQ(op.search_step_factor, 2.0);
  EXPECT_NEAR(op.redetect_motion_interval_s, 1.0 / 15.0, 1e-4);  // every second frame at 30 Hz, every frame at 10 fps
  EXPECT_NEAR(op.scale_interval_s, 1.0 / 15.0, 1e-4);
  EXPECT_EQ(op.motion.max_features, 200);
  EXPECT_EQ(op.motion.lk_window_px, 15);
  auto t = registry.create("kcf", YAML::Load("{loss_threshold: 0.2, uncertain_threshold: 0.3, motion: {diff_threshold: 20}}"));
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ((*t)->name(), "kcf");
  auto* k = dynamic_cast<KcfTracker*>(t->get());
  ASSERT_NE(k, nullptr);
  EXPECT_EQ(k->params().loss_threshold, 0.2);
  EXPECT_EQ(k->params().motion.diff_threshold, 20.0);
  auto paper = registry.create("kcf-paper", YAML::Load("{motion: {diff_threshold: 25}}"));
  ASSERT_TRUE(paper.ok()) << paper.error().message;
  auto* kp = dynamic_cast<KcfTracker*>(paper->get());
  EXPECT_FALSE(kp->params().scale_adaptation);
  EXPECT_FALSE(kp->params().motion.compensate_motion);
  EXPECT_EQ(kp->params().motion.diff_threshold, 25.0);
  auto bad = registry.create("kcf", YAML::Load("{no_such_key: 1}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no_such_key"), std::string::npos);
  EXPECT_FALSE(registry.create("kcf", YAML::Load("{loss_threshold: 0.5}")).ok());  // above uncertain_threshold
}

// The real-data check: UAV123@10fps person9 leaves the view for 12 frames (ground truth NaN)
// and comes back elsewhere; the tracker must report lost meanwhile and be back on it (IoU > 0.3)
// within 10 frames of its return.
TEST(KcfTracker, Person9ReportsLostWhileAbsentAndRecoversWithinTenFrames) {
  const std::string dir = std::string(SKYTRACK_SOURCE_DIR) + "/../shared/datasets/uav123_10fps/person9";
  if (!std::filesystem::exists(dir + "/groundtruth_rect.txt")) GTEST_SKIP() << "dataset not found at " << dir;
  std::vector<cv::Rect2d> gt;
  {
    std::ifstream f(dir + "/groundtruth_rect.txt");
    std::string line;
    while (std::getline(f, line)) {
      double v[4] = {NAN, NAN, NAN, NAN};
      std::replace(line.begin(), line.end(), ',', ' ');
      std::istringstream is(line);
      for (double& x : v) {
        std::string t;
        is >> t;
        x = (t == "NaN" || t.empty()) ? NAN : std::stod(t);
      }
      gt.emplace_back(v[0], v[1], v[2], v[3]);
    }
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/img")) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 60u);
  KcfTracker kcf;
  ASSERT_TRUE(kcf.init(cv::imread(files[0]), next_t(), gt[0]).ok());
  int first_absent = -1, last_absent = -1, back_at = -1;
  for (int i = 0; i < 60; ++i)
    if (std::isnan(gt[std::size_t(i)].x)) {
      if (first_absent < 0) first_absent = i;
      last_absent = i;
    }
  ASSERT_EQ(last_absent - first_absent + 1, 12);
  for (int i = 1; i < last_absent + 12; ++i) {
    auto r = kcf.update(cv::imread(files[std::size_t(i)]), next_t());
    ASSERT_TRUE(r.ok());
    if (i >= first_absent && i <= last_absent) {
      EXPECT_EQ(r->status, TrackStatus::kLost) << "frame " << i << ": the target is out of view";
    }
    if (i > last_absent && back_at < 0 && r->status != TrackStatus::kLost && iou(r->box_px, gt[std::size_t(i)]) > 0.3) back_at = i;
  }
  ASSERT_GE(back_at, 0) << "not back on the target within 10 frames of its return";
  EXPECT_LE(back_at - (last_absent + 1), 10);
}


// Tracker::declare_lost (issue 18 item 5, the pipeline's false-lock verdict): the tracker re-detects from the
// next frame on, never inside the hint's exclusion zone, and re-acquires the target where it is allowed to.
TEST(KcfTracker, DeclaredLostItRedetectsButNotInsideTheExclusionZone) {
  const cv::Rect box(180, 130, 40, 32);
  const cv::Mat base = scene_with_object({400, 300}, box, 12);
  KcfTracker kcf;
  EXPECT_FALSE(kcf.declare_lost(next_t()));  // nothing to drop before init
  ASSERT_TRUE(kcf.init(base, next_t(), box).ok());
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(kcf.update(base, next_t()).ok());
  ASSERT_TRUE(kcf.declare_lost(next_t()));
  EXPECT_TRUE(kcf.lost());
  TrackHint hint;
  hint.exclude_centre_px = centre_of(box);
  hint.exclude_radius_px = 30.0;
  for (int k = 0; k < 10; ++k) {
    auto r = kcf.update(base, next_t(), hint);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->status, TrackStatus::kLost) << "frame " << k;
  }
  bool back = false;
  for (int k = 0; k < 10 && !back; ++k) {
    auto r = kcf.update(base, next_t());
    ASSERT_TRUE(r.ok());
    back = r->status != TrackStatus::kLost && cv::norm(centre_of(r->box_px) - centre_of(box)) < 3.0;
  }
  EXPECT_TRUE(back);
}

}  // namespace
}  // namespace skytrack::vision

namespace skytrack::vision {
namespace {

// bench --variant: a YAML variant over a built-in one, registered beside the built-in trackers.
TEST(KcfTracker, RegistersAVariantFromYamlOverItsBase) {
  TrackerRegistry r;
  register_kcf_trackers(r);
  const YAML::Node doc = YAML::Load("name: kcf-test\nbase: kcf-onboard\nparams: {appearance_check: true}\n");
  ASSERT_TRUE(register_kcf_variant(r, doc, "test.yaml").ok());
  auto t = r.create("kcf-test");
  ASSERT_TRUE(t.ok());
  const auto* kcf = dynamic_cast<const KcfTracker*>(t->get());
  ASSERT_NE(kcf, nullptr);
  EXPECT_TRUE(kcf->params().appearance_check);
  EXPECT_EQ(kcf->params().redetect_confirm_frames, 3);  // from kcf-onboard
  EXPECT_FALSE(register_kcf_variant(r, doc, "test.yaml").ok());  // the name is taken
  const auto bad_base = register_kcf_variant(r, YAML::Load("name: x\nbase: nope\nparams: {}\n"), "x.yaml");
  ASSERT_FALSE(bad_base.ok());
  EXPECT_NE(bad_base.error().message.find("nope"), std::string::npos);
  const auto bad_key = register_kcf_variant(r, YAML::Load("name: y\nparams: {no_such_key: 1}\n"), "y.yaml");
  ASSERT_FALSE(bad_key.ok());
  EXPECT_NE(bad_key.error().message.find("no_such_key"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::vision

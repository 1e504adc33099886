// The re-detector alone: its candidate windows, its scale cycle, its confirmation, the prior's
// centre, and the cadence of its moving-object detector.
#include "skytrack/vision/redetector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "test_images.hpp"

namespace skytrack::vision {
namespace {

const cv::Size kImage(640, 480);
const cv::Size2d kTarget(20, 10);

const cv::Mat& still_frame() {
  static const cv::Mat frame = test_images::texture(kImage, 60, 2.0, 20.0);
  return frame;
}

TEST(Redetector, CandidatesStartAtTheLastPositionAndWidenInRings) {
  KcfParams p;
  p.max_candidates = 9;
  p.search_step_factor = 1.0;
  p.max_search_radius_factor = 2.0;  // rings of radius 1 and 2: 8 + 16 positions
  Redetector r(p);
  ASSERT_TRUE(r.reset(still_frame()).ok());
  r.start({320, 240});
  std::set<std::pair<int, int>> seen;
  for (int frame = 0; frame < 3; ++frame) {
    const auto c = r.candidates(kImage, kTarget);
    ASSERT_EQ(c.size(), 9u) << "the search centre and 8 ring positions a frame";
    EXPECT_EQ(c[0], cv::Point2d(320, 240));
    for (std::size_t i = 1; i < c.size(); ++i) {
      // On a ring: a whole number of target sizes from the centre, Chebyshev radius 1 or 2.
      const double i_steps = (c[i].x - 320) / kTarget.width, j_steps = (c[i].y - 240) / kTarget.height;
      EXPECT_DOUBLE_EQ(i_steps, std::round(i_steps));
      EXPECT_DOUBLE_EQ(j_steps, std::round(j_steps));
      const int m = int(std::max(std::abs(i_steps), std::abs(j_steps)));
      EXPECT_EQ(m, frame == 0 ? 1 : 2) << "frame " << frame << ": the inner ring first, then the outer one";
      seen.insert({int(i_steps), int(j_steps)});
    }
  }
  // 3 frames x 8 = 24 ring positions: every position of both rings once.
  EXPECT_EQ(seen.size(), 24u);
}

TEST(Redetector, CandidatesStayInsideTheImage) {
  KcfParams p;
  Redetector r(p);
  ASSERT_TRUE(r.reset(still_frame()).ok());
  r.start({-50, 500});  // the last position left the image
  for (int frame = 0; frame < 10; ++frame) {
    for (const auto& c : r.candidates(kImage, kTarget)) {
      EXPECT_GE(c.x, 0.0);
      EXPECT_LE(c.x, kImage.width - 1.0);
      EXPECT_GE(c.y, 0.0);
      EXPECT_LE(c.y, kImage.height - 1.0);
    }
  }
}

TEST(Redetector, ScaleCycleAfterItsDelayAndThePriorFirst) {
  KcfParams p;
  p.redetect_scale_levels = 2;
  p.redetect_scale_ratio = 1.5;
  p.redetect_scale_after_frames = 3;
  Redetector r(p);
  const cv::Mat& f = still_frame();
  ASSERT_TRUE(r.reset(f).ok());
  r.start({320, 240});
  std::vector<double> scales;
  for (int k = 0; k < 9; ++k) {
    r.begin_frame(f, TrackHint{}, 1);
    scales.push_back(r.candidate_scale(TrackHint{}, 1.0, 0.1, 10.0).scale);
  }
  // Lost frames 1, 2: the last size; from frame 3 on one step of 0, -1, +1, -2, +2 a frame.
  const std::vector<double> expected = {1.0, 1.0, 1.0, 1.0 / 1.5, 1.5, 1.0 / 2.25, 2.25, 1.0, 1.0 / 1.5};
  ASSERT_EQ(scales.size(), expected.size());
  for (std::size_t k = 0; k < scales.size(); ++k) EXPECT_NEAR(scales[k], expected[k], 1e-12) << "lost frame " << k + 1;
  // The prior's size wins, clamped to the limits.
  TrackHint prior;
  prior.scale = 20.0;
  const CandidateScale cs = r.candidate_scale(prior, 1.0, 0.1, 10.0);
  EXPECT_TRUE(cs.from_prior);
  EXPECT_EQ(cs.scale, 10.0);
}

TEST(Redetector, PriorCentreReplacesTheSearchCentre) {
  KcfParams p;
  Redetector r(p);
  const cv::Mat& f = still_frame();
  ASSERT_TRUE(r.reset(f).ok());
  r.start({100, 100});
  TrackHint prior;
  prior.centre_px = cv::Point2d(400, 300);
  r.begin_frame(f, prior, 1);
  EXPECT_EQ(r.search_centre(), cv::Point2d(400, 300));
  EXPECT_EQ(r.candidates(kImage, kTarget).front(), cv::Point2d(400, 300));
  // On a still camera without a prior the centre stays where it was.
  r.begin_frame(f, TrackHint{}, 1);
  EXPECT_NEAR(cv::norm(r.search_centre() - cv::Point2d(400, 300)), 0.0, 0.5);
}

// Every sequence of five frames of outcomes (a passing candidate near the one being confirmed, one
// elsewhere, none): a find is accepted exactly when redetect_confirm_frames frames in a row passed,
// each near the previous one.
TEST(Redetector, ConfirmationNeedsFramesInARowAtOnePlace) {
  for (const int needed : {1, 2, 3}) {
    KcfParams p;
    p.redetect_confirm_frames = needed;
    for (int code = 0; code < 243; ++code) {  // 3^5 sequences: 0 none, 1 elsewhere, 2 near
      Redetector r(p);  // (no frames: the confirmation alone)
      r.start({320, 240});
      int run = 0, c = code;
      for (int k = 0; k < 5; ++k, c /= 3) {
        const int outcome = c % 3;
        const bool near = outcome == 2 && r.confirm_count() > 0;  // "near" needs a candidate being confirmed
        const bool passed = outcome != 0;
        run = near ? run + 1 : (passed ? 1 : 0);
        EXPECT_EQ(r.confirm(near, passed), run);
        const bool accepted = r.accept({320.0 + k, 240.0}, 1.0);
        EXPECT_EQ(accepted, run >= needed && run > 0) << "needed " << needed << ", sequence " << code << ", frame " << k;
        if (accepted) {
          run = 0;
          EXPECT_EQ(r.confirm_count(), 0);
        } else if (run > 0) {
          EXPECT_EQ(r.confirm_centre(), cv::Point2d(320.0 + k, 240.0));
        }
      }
    }
  }
}

// The detector runs on the loss frame and every n-th lost frame after it.
TEST(Redetector, MotionDetectorCadence) {
  for (const int every : {1, 2, 3}) {
    KcfParams p;
    Redetector r(p);
    const cv::Mat& f = still_frame();
    ASSERT_TRUE(r.reset(f).ok());
    r.start({320, 240});
    for (int k = 0; k < 7; ++k) {
      r.begin_frame(f, TrackHint{}, every);
      EXPECT_EQ(r.motion().threshold > 0.0, k % every == 0) << "every " << every << ", lost frame " << k;
      EXPECT_EQ(r.lost_frames(), k + 1);
    }
  }
}

}  // namespace
}  // namespace skytrack::vision

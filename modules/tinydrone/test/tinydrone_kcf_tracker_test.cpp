#include <gtest/gtest.h>

#include "skytrack/tinydrone/tinydrone_kcf_tracker.hpp"
#include "synthetic_sequence.hpp"

namespace skytrack::tinydrone {
namespace {

using testing::centre_distance_px;
using testing::iou;
using testing::SceneParams;
using testing::SyntheticScene;

// Capture times for the frames a test gives its trackers: 10 fps, one frame later at each call, so
// that they increase over every init() and update() of the test program.
Timestamp next_t() {
  static int64_t frame = 0;
  return Timestamp::from_ns(++frame * 100'000'000);
}

TEST(TinyDroneKcfTracker, FollowsTheBlobOnKcfWithTheOthersAgreeing) {
  const SyntheticScene scene(SceneParams{});
  TinyDroneKcfTracker t;
  ASSERT_TRUE(t.init(scene.frame(0), next_t(), scene.truth(0)).ok());
  int from_kcf = 0;
  for (int k = 1; k <= 100; ++k) {
    auto out = t.update(scene.frame(k), next_t());
    ASSERT_TRUE(out.ok());
    EXPECT_GT(iou(out->box_px, scene.truth(k)), 0.6) << "frame " << k;
    EXPECT_LT(centre_distance_px(out->box_px, scene.truth(k)), 1.0) << "frame " << k;
    EXPECT_EQ(out->status, vision::TrackStatus::kTracking);
    const auto& tr = t.last_trace();
    from_kcf += tr.consensus.source == kKcfCandidate ? 1 : 0;
    EXPECT_TRUE(tr.consensus.agrees[kOpticalFlowCandidate]) << "frame " << k;
  }
  EXPECT_GE(from_kcf, 95);
}

// A dropout longer than max_mistracking_frames: the framework bridges while KCF reports lost, then
// declares the target lost and stays so while it is absent, and re-acquires it when it returns.
void check_dropout(TinyDroneKcfTracker& t, const char* what) {
  const SyntheticScene scene(SceneParams{});
  ASSERT_TRUE(t.init(scene.frame(0), next_t(), scene.truth(0)).ok());
  const int begin = 30, end = 70, frames = 100;
  int lost_from = -1, back_at = -1;
  for (int k = 1; k <= frames; ++k) {
    const bool visible = k < begin || k >= end;
    auto out = t.update(scene.frame(k, visible), next_t());
    ASSERT_TRUE(out.ok());
    if (k < begin) {
      EXPECT_EQ(out->status, vision::TrackStatus::kTracking) << what << " frame " << k;
    }
    if (!visible && lost_from < 0 && out->status == vision::TrackStatus::kLost) lost_from = k;
    if (!visible && lost_from > 0) {
      EXPECT_EQ(out->status, vision::TrackStatus::kLost) << what << " stays lost, frame " << k;
    }
    if (visible && k >= end && back_at < 0 && out->status != vision::TrackStatus::kLost && iou(out->box_px, scene.truth(k)) > 0.3)
      back_at = k;
  }
  ASSERT_GT(lost_from, 0) << what;
  EXPECT_LE(lost_from, begin + 16) << what;  // within max_kcf_lost_frames / max_mistracking_frames of the loss, plus KCF noticing it
  ASSERT_GT(back_at, 0) << what << ": never re-acquired";
  EXPECT_LE(back_at, end + 10) << what;
}

TEST(TinyDroneKcfTracker, DeclaresALongAbsenceLostAndReacquiresWithKcf) {
  TinyDroneKcfTracker t;
  check_dropout(t, "tinydrone-kcf");
}

TEST(TinyDroneKcfTracker, WithoutKcfTwoAgreeingTrackersReacquire) {
  TinyDroneKcfParams p;
  p.use_kcf = false;
  TinyDroneKcfTracker t(p, "tinydrone-kcf-no-kcf");
  check_dropout(t, "tinydrone-kcf-no-kcf");
}

TEST(TinyDroneKcfTracker, RegistryVariantsAndParameterErrors) {
  vision::TrackerRegistry reg;
  register_tinydrone_kcf_trackers(reg);
  for (const char* n : {"tinydrone-kcf", "tinydrone-kcf-no-kcf", "tinydrone-kcf-no-of", "tinydrone-kcf-no-histogram",
                        "tinydrone-kcf-no-predictor", "tinydrone-kcf-no-mutual", "tinydrone-kcf-no-kcf-reinit",
                        "tinydrone-kcf-fixed-size"}) {
    auto t = reg.create(n);
    ASSERT_TRUE(t.ok()) << n;
    EXPECT_EQ((*t)->name(), n);
  }
  auto bad = reg.create("tinydrone-kcf", YAML::Load("{kcf: {loss_threshold: 0.9, uncertain_threshold: 0.1}}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("kcf"), std::string::npos);
  auto none = reg.create("tinydrone-kcf", YAML::Load("{use_kcf: false, use_optical_flow: false, use_histogram: false}"));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("at least one"), std::string::npos);
  auto unknown = reg.create("tinydrone-kcf", YAML::Load("{refinement: {beta: 1}}"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("refinement.beta"), std::string::npos);
  TinyDroneKcfTracker t;
  EXPECT_FALSE(t.update(cv::Mat(50, 50, CV_8UC3, cv::Scalar::all(0)), next_t()).ok());
}

}  // namespace
}  // namespace skytrack::tinydrone

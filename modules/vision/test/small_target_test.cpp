// Issue 18 item 7: a small target leaves a fixed textured background patch; the tracker must follow
// it or report lost, never `tracking` on the background (small_target_scene.hpp). The KCF variants
// here; tinydrone-kcf in modules/tinydrone/test/small_target_test.cpp.
#include <gtest/gtest.h>
#include <cstdlib>

#include "skytrack/vision/kcf_tracker.hpp"
#include "small_target_scene.hpp"

namespace skytrack::vision {
namespace {

TrackerRegistry kcf_registry() {
  TrackerRegistry r;
  register_kcf_trackers(r);
  return r;
}

// Known failures of the trackers as they were before issue 18 (the plain, low-contrast target: fHOG
// sees only its edges, the window is mostly ground, and the model stays on the ground).
const std::set<std::string> kPlainTargetFailures = {"textured-ground/plain-12px", "textured-ground/plain-20px",
                                                    "patch-then-plain/plain-12px"};

TEST(SmallTargetLeavesTexture, Kcf) { small_target::check_tracker(kcf_registry(), "kcf", kPlainTargetFailures); }
TEST(SmallTargetLeavesTexture, KcfRobust) { small_target::check_tracker(kcf_registry(), "kcf-robust"); }
TEST(SmallTargetLeavesTexture, KcfOnboard) { small_target::check_tracker(kcf_registry(), "kcf-onboard", kPlainTargetFailures); }

}  // namespace
}  // namespace skytrack::vision
namespace skytrack::vision {
TEST(SmallTargetDebug, DISABLED_Trace) {
  KcfParams p;
  p.appearance_check = true;
  p.min_window_px = 48;
  if (const char* e = std::getenv("MINWIN")) p.min_window_px = std::atof(e);
  KcfTracker t(p, "dbg");
  auto sc = small_target::scenes()[std::getenv("SCENE") ? std::atoi(std::getenv("SCENE")) : 0].params;
  const small_target::Scene scene(sc);
  ASSERT_TRUE(t.init(scene.frame(0), Timestamp::from_ns(100000000), scene.truth(0)).ok());
  for (int k = 1; k <= sc.frames; ++k) {
    auto r = t.update(scene.frame(k), Timestamp::from_ns(int64_t(k + 1) * 100000000));
    std::cout << k << " " << to_string(r->status) << " peak " << r->confidence << " iou " << small_target::iou(r->box_px, scene.truth(k))
              << " sim " << t.appearance_similarity().value_or(-9) << "\n";
  }
}
}  // namespace skytrack::vision

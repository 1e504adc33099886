// Issue 18 item 7: a small target leaves a fixed textured background patch; the tracker must follow
// it or report lost, never `tracking` on the background (small_target_scene.hpp). The KCF variants
// here; tinydrone-kcf in modules/tinydrone/test/small_target_test.cpp.
#include <gtest/gtest.h>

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
TEST(SmallTargetLeavesTexture, KcfOnboard) { small_target::check_tracker(kcf_registry(), "kcf-onboard", kPlainTargetFailures); }

}  // namespace
}  // namespace skytrack::vision

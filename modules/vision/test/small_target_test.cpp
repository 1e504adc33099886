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

// Known failures of kcf and kcf-onboard, kept as they are (the closed loop and the historical
// benchmarks use them): the plain, low-contrast target, whose fHOG shows only its edges, in a window
// that is mostly ground; the model stays on the ground and the peak stays confident. kcf-robust,
// whose appearance check sees that the box is no more like the target than the ground around it,
// passes every scene.
const std::set<std::string> kPlainTargetFailures = {"textured-ground/plain-12px", "textured-ground/plain-20px",
                                                    "patch-then-plain/plain-12px"};

TEST(SmallTargetLeavesTexture, Kcf) { small_target::check_tracker(kcf_registry(), "kcf", kPlainTargetFailures); }
TEST(SmallTargetLeavesTexture, KcfRobust) { small_target::check_tracker(kcf_registry(), "kcf-robust"); }
TEST(SmallTargetLeavesTexture, KcfOnboard) { small_target::check_tracker(kcf_registry(), "kcf-onboard", kPlainTargetFailures); }

}  // namespace
}  // namespace skytrack::vision

// Issue 18 item 7 for tinydrone-kcf: the scene of modules/vision/test/small_target_scene.hpp.
#include <gtest/gtest.h>

#include "skytrack/tinydrone/tinydrone_kcf_tracker.hpp"
#include "small_target_scene.hpp"

namespace skytrack::tinydrone {
namespace {

// Known failures of tinydrone-kcf, whose KCF is kcf (see modules/vision/test/small_target_test.cpp).
const std::set<std::string> kPlainTargetFailures = {"textured-ground/plain-12px", "textured-ground/plain-20px",
                                                    "patch-then-plain/plain-12px"};

TEST(SmallTargetLeavesTexture, TinydroneKcf) {
  vision::TrackerRegistry r;
  register_tinydrone_kcf_trackers(r);
  vision::small_target::check_tracker(r, "tinydrone-kcf", kPlainTargetFailures);
}

}  // namespace
}  // namespace skytrack::tinydrone

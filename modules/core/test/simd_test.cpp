#include "skytrack/core/simd.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "skytrack/core/check.hpp"

namespace skytrack::simd {
namespace {

TEST(Simd, PortableIsAlwaysAvailableAndLevelsAreOrdered) {
  const std::vector<Isa> isas = available_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::kPortable);
  EXPECT_TRUE(std::is_sorted(isas.begin(), isas.end()));
  EXPECT_EQ(best_available(), isas.back());
  // A level the CPU runs implies every lower one.
  for (const Isa isa : kAllIsas) {
    if (!host_supports(isa)) continue;
    for (int lower = 0; lower < static_cast<int>(isa); ++lower) {
      EXPECT_TRUE(host_supports(static_cast<Isa>(lower)));
    }
  }
  for (const Isa isa : isas) std::printf("simd: available %s\n", std::string(to_string(isa)).c_str());
}

TEST(Simd, DefaultIsTheBestAvailableAndOverridesRestore) {
  const Isa before = active();
  EXPECT_EQ(before, best_available());
  for (const Isa isa : available_isas()) {
    ScopedIsaOverride o(isa);
    EXPECT_EQ(active(), isa);
    {
      ScopedIsaOverride inner(Isa::kPortable);
      EXPECT_EQ(active(), Isa::kPortable);
    }
    EXPECT_EQ(active(), isa);
  }
  EXPECT_EQ(active(), before);
}

TEST(Simd, UnavailableLevelIsRejected) {
  for (const Isa isa : kAllIsas) {
    if (!compiled(isa) || !host_supports(isa)) {
      EXPECT_THROW(set_active(isa), InvariantError) << to_string(isa);
    }
  }
  EXPECT_EQ(active(), best_available());
}

#if defined(SKYTRACK_PORTABLE)
TEST(Simd, PortableBuildHasOnlyThePortableLevel) {
  EXPECT_EQ(available_isas(), std::vector<Isa>{Isa::kPortable});
}
#endif

}  // namespace
}  // namespace skytrack::simd

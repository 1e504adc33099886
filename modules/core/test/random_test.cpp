#include <gtest/gtest.h>

#include "skytrack/core/random.hpp"

namespace skytrack {
namespace {

TEST(Rng, SameSeedAndPurposeSameStream) {
  Rng a(42, "noise"), b(42, "noise"), c(42, "world");
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs |= x != c.normal();
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace skytrack

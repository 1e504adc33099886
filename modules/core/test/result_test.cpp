#include "skytrack/core/result.hpp"

#include <gtest/gtest.h>

#include <string>

namespace skytrack {
namespace {

// The accessors are checked in every build type (SKYTRACK_CHECK, not assert): reading the wrong side of
// a Result is a broken invariant that throws, also in Release.
TEST(Result, WrongAccessorThrowsInEveryBuild) {
  const Result<int> good = 3;
  const Result<int> bad = make_error(ErrorCode::kNotFound, "no such key 'k'");
  EXPECT_EQ(good.value(), 3);
  EXPECT_EQ(bad.error().code, ErrorCode::kNotFound);
  EXPECT_THROW(good.error(), InvariantError);
  try {
    bad.value();
    ADD_FAILURE() << "value() of an error did not throw";
  } catch (const InvariantError& e) {
    EXPECT_NE(std::string(e.what()).find("no such key 'k'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(*bad, InvariantError);
  const Status ok = ok_status();
  EXPECT_THROW(ok.error(), InvariantError);
}

TEST(Result, CheckOkAndIgnoreFailure) {
  check_ok(ok_status(), "a success");
  EXPECT_THROW(check_ok(Status(make_error(ErrorCode::kInternal, "boom")), "cannot fail"), InvariantError);
  ignore_failure(Status(make_error(ErrorCode::kInternal, "boom")), "the test ignores it");
}

}  // namespace
}  // namespace skytrack

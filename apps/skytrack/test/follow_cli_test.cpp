// skytrack follow's command line: bad input is a usage error naming what was wrong; no autopilot is a
// clear error after the connection time-out, and nothing is left half-written.
#include "binary_test.hpp"

namespace {

using skytrack_test::RunResult;

class FollowCli : public skytrack_test::BinaryTest {
 protected:
  FollowCli() : BinaryTest("skytrack_follow_cli_") {}
};

TEST_F(FollowCli, ABadConnectionUrlIsAUsageError) {
  const RunResult r = run("follow --vehicle tcp:/nowhere --video 0 --output o");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--vehicle"), std::string::npos) << r.err;
  const RunResult roi = run("follow --vehicle udp://:14540 --video 0 --roi 1,2,3 --output o");
  EXPECT_EQ(roi.rc, 2) << roi.err;
  EXPECT_NE(roi.err.find("--roi"), std::string::npos) << roi.err;
  const RunResult tracker = run("follow --vehicle udp://:14540 --video 0 --tracker nope --output o");
  EXPECT_EQ(tracker.rc, 2) << tracker.err;
  EXPECT_NE(tracker.err.find("nope"), std::string::npos) << tracker.err;
}

TEST_F(FollowCli, SelectWithoutADisplayIsAUsageError) {
  const RunResult r = run("follow --vehicle udp://127.0.0.1:0 --video 0 --select --output o");
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--select needs a display"), std::string::npos) << r.err;
}

TEST_F(FollowCli, NoAutopilotIsAClearErrorAfterTheTimeout) {
  const RunResult r = run("follow --vehicle udp://127.0.0.1:0 --video 0 --connect-timeout 0.3 --output o -q");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("no autopilot heartbeat"), std::string::npos) << r.err;
}

}  // namespace

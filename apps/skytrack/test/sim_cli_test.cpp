// End-to-end tests of `skytrack sim`: the built binary runs short closed-loop simulations as a child
// process; the tests check its exit codes, messages and the files it writes.
#include <gtest/gtest.h>

#include "binary_test.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

using skytrack_test::quote;
using skytrack_test::read_text;
using skytrack_test::RunResult;

class SimCli : public skytrack_test::BinaryTest {
 protected:
  SimCli() : BinaryTest("skytrack_sim_cli_") {}

  [[nodiscard]] nlohmann::json json(const fs::path& p) const { return nlohmann::json::parse(read_text(dir_ / p)); }
};

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << "in: " << (haystack)

TEST_F(SimCli, OneShortRunWritesEveryOutput) {
  const RunResult r = run("sim --duration 3 --seed 4 --output o --quiet");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.out, "seed 4: target in view");
  const auto j = json("o/summary.json");
  for (const char* key :
       {"target_in_view_fraction", "frames_tracked_fraction", "following_distance_rmse_m", "target_position_rmse_m",
        "target_velocity_rmse_m_s", "occlusions", "reacquired_occlusions", "reacquisition_time_s",
        "command_total_variation", "realtime_factor"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["seed"], 4);
  EXPECT_EQ(j["controller"], "lyapunov");
  EXPECT_GT(j["target_in_view_fraction"].get<double>(), 0.9);
  EXPECT_TRUE(j["aggregate"]["target_in_view_fraction"].contains("mean"));
  for (const char* f : {"control.csv", "frames.csv", "scenario.yaml", "pipeline_params.yaml", "summary.txt", "table_i.md"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / f)) << f;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "onboard.mp4") || fs::is_regular_file(dir_ / "o" / "onboard.avi"));
  // 3 s at 10 Hz control: the header and about 30 rows.
  const std::string control = read_text(dir_ / "o" / "control.csv");
  EXPECT_GE(std::count(control.begin(), control.end(), '\n'), 30);
  // Plots need matplotlib; when it is missing the run still succeeds and says why.
  if (fs::is_regular_file(dir_ / "o" / "top_view.png")) {
    for (const char* png : {"velocity_commands.png", "image_error.png", "distance.png"})
      EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / png)) << png;
  } else {
    EXPECT_CONTAINS(r.err, "plotting failed");
  }
}

TEST_F(SimCli, SeveralRunsAreSummarisedWithTheirSpread) {
  const RunResult r = run("sim --duration 2 --runs 2 --seed 10 --controller pid --no-video --no-plots --output o -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = json("o/summary.json");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["seed"], 10);
  EXPECT_EQ(j["runs"][1]["seed"], 11);
  EXPECT_EQ(j["controller"], "pid");
  const auto& a = j["aggregate"]["command_total_variation"];
  EXPECT_LE(a["min"].get<double>(), a["mean"].get<double>());
  EXPECT_LE(a["mean"].get<double>(), a["max"].get<double>());
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "seed_10" / "summary.json"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "seed_11" / "control.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "o" / "seed_10" / "onboard.mp4"));
  EXPECT_CONTAINS(read_text(dir_ / "o" / "table_i.md"), "| all |");
}

TEST_F(SimCli, BadInputIsAUsageErrorNamingWhatWasWrong) {
  RunResult r = run("sim --tracker no-such-tracker --duration 1 --output o");
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "unknown tracker 'no-such-tracker'");
  EXPECT_CONTAINS(r.err, "kcf");
  {
    std::ofstream f(dir_ / "bad.yaml");
    f << "duration_s: 5\nvehicle:\n  initial:\n    altitude_mm: 5\n";
  }
  r = run("sim --scenario bad.yaml --output o");
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "altitude_mm");
  r = run("sim --controller mpc --output o");
  EXPECT_EQ(r.rc, 2);
}

TEST_F(SimCli, TheTruthTrackerRunsWithoutRendering) {
  RunResult r = run("sim --tracker truth --no-render --duration 20 --no-plots --output o -q");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = json("o/summary.json");
  EXPECT_EQ(j["tracker"], "truth");
  EXPECT_EQ(j["frames_rendered"], 0);
  EXPECT_GE(j["target_in_view_fraction"].get<double>(), 0.98);
  EXPECT_FALSE(fs::exists(dir_ / "o" / "onboard.mp4"));
  r = run("sim --no-render --duration 1 --output o2");  // KCF needs images
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "render");
}

// `sim --suite` on a 2-scenario manifest plus one scenario that cannot load: one table, a row per scenario
// and seed set, the failing scenario reported in its row and the others complete (issue 18 item 4).
TEST_F(SimCli, SuiteRunsEveryScenarioAndSeedIntoOneTable) {
  const std::string scenarios = SKYTRACK_SOURCE_DIR "/modules/sim/scenarios/";
  {
    std::ofstream f(dir_ / "broken.yaml");
    f << "vehicle: {model: blimp}\n";
  }
  {
    std::ofstream f(dir_ / "suite.yaml");
    f << "name: smoke\nscenarios:\n"
      << "  - {name: default, scenario: " << scenarios << "default.yaml, role: tune, tune_seeds: {first: 21, count: 3},"
      << " heldout_seeds: [1001, 1002]}\n"
      << "  - {name: car, scenario: " << scenarios << "car_asphalt_quadrotor_10m.yaml, role: report, seeds: {first: 1001, count: 5}}\n"
      << "  - {name: broken, scenario: broken.yaml, role: report, seeds: [7]}\n";
  }
  RunResult r = run("sim --suite suite.yaml --tracker truth --no-render --duration 2 --seeds-per-scenario 2 --output o -q");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.err, "1 of 7 suite runs failed");
  EXPECT_CONTAINS(r.out, "| default | tune | tune | 21-22 | 2 | 0 |");
  EXPECT_CONTAINS(r.out, "| default | tune | held-out | 1001-1002 | 2 | 0 |");
  EXPECT_CONTAINS(r.out, "| car | report | report | 1001-1002 | 2 | 0 |");
  EXPECT_CONTAINS(r.out, "| broken | report | report | 7 | 1 | 1 |");
  EXPECT_CONTAINS(r.out, "blimp");
  const std::string csv = read_text(dir_ / "o" / "suite.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 + 4);  // header, 4 rows, 4 roll-ups
  EXPECT_CONTAINS(csv, "rollup,all never tuned,");
  const auto j = json("o/suite.json");
  ASSERT_EQ(j["rows"].size(), 4u);
  EXPECT_EQ(j["runs"].size(), 7u);
  EXPECT_EQ(j["rows"][0]["runs"], 2);
  EXPECT_GE(j["rows"][2]["in_view_mean"].get<double>(), 0.9);  // the truth tracker keeps the car in view
  EXPECT_EQ(j["rows"][3]["failed_runs"], 1);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "suite.md"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "suite.png"));
  EXPECT_TRUE(fs::is_regular_file(dir_ / "o" / "runs" / "car" / "report_seed_1002" / "frames.csv"));
  // --suite-filter selects entries by name.
  r = run("sim --suite suite.yaml --suite-filter '^car$' --tracker truth --no-render --duration 1 --seeds-per-scenario 1 --output f -q");
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read_text(dir_ / "f" / "suite.json").find("\"default\""), std::string::npos);
}

TEST_F(SimCli, ABadSuiteManifestNamesTheFileAndKey) {
  {
    std::ofstream f(dir_ / "bad_suite.yaml");
    f << "scenarios:\n  - {name: a, scenario: " SKYTRACK_SOURCE_DIR "/modules/sim/scenarios/default.yaml, role: tune,"
         " tune_seeds: [1, 2], heldout_seed: [3]}\n";
  }
  RunResult r = run("sim --suite bad_suite.yaml --output o");
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "bad_suite.yaml");
  EXPECT_CONTAINS(r.err, "scenarios[0].heldout_seed");
  r = run("sim --suite bad_suite.yaml --seed 3 --output o");
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "--seed");
  r = run("sim --suite-filter x --output o");  // needs --suite
  EXPECT_NE(r.rc, 0);
}

TEST_F(SimCli, DistanceErrorMapIsWritten) {
  const RunResult r = run("sim --distance-error-map --map-samples 20 --no-plots --output o");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string csv = read_text(dir_ / "o" / "distance_error_map.csv");
  EXPECT_CONTAINS(csv, "pitch_deg,yaw_deg");
  // 21 pitches (20..70 deg by 2.5) x 25 yaws (-60..60 by 5) and the header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 21 * 25 + 1);
}

TEST_F(SimCli, AHardKillKeepsTheFinishedRunsWhole) {
  // SIGKILL while the second of three runs goes: the first run's files are whole (each written to a
  // temporary file and renamed), with no half-written summary anywhere.
  const auto status = run_and_signal({"sim", "--runs", "3", "--duration", "4", "--seed", "4", "--no-video", "--no-plots",
                                      "-q", "--output", (dir_ / "o").string()},
                                     [&] { return fs::exists(dir_ / "o/seed_4/summary.json"); }, SIGKILL, 12000);
  if (!status) GTEST_SKIP() << "the runs finished before the kill";
  const nlohmann::json first = json("o/seed_4/summary.json");
  EXPECT_EQ(first["seed"], 4);
  for (const char* csv : {"o/seed_4/frames.csv", "o/seed_4/control.csv"}) {
    std::ifstream in(dir_ / csv);
    std::string header, line;
    ASSERT_TRUE(std::getline(in, header)) << csv;
    const auto fields = std::count(header.begin(), header.end(), ',');
    int rows = 0;
    while (std::getline(in, line)) {
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << csv << " row " << rows;
      ++rows;
    }
    EXPECT_GT(rows, 10) << csv;
  }
  for (const char* summary : {"o/summary.json", "o/seed_5/summary.json"}) {
    if (fs::exists(dir_ / summary)) {
      nlohmann::json j;
      EXPECT_NO_THROW(j = json(summary)) << summary;
    }
  }
}

}  // namespace

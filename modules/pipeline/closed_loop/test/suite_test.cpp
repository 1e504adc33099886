// The scenario suite's manifest (parsing, the data-discipline checks, errors that name the file and the
// key), its plan, and the table built from run outcomes (closed_loop/suite.hpp).
#include "skytrack/closed_loop/suite.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/closed_loop/report.hpp"
#include "skytrack/core/params.hpp"

namespace fs = std::filesystem;

namespace skytrack::closed_loop {
namespace {

const fs::path kScenarios = fs::path(SKYTRACK_SOURCE_DIR) / "modules" / "sim" / "scenarios";

Result<SuiteManifest> parse(const std::string& yaml) {
  return parse_suite_manifest(YAML::Load(yaml), "m.yaml", kScenarios);
}

std::string error_of(const std::string& yaml) {
  auto m = parse(yaml);
  EXPECT_FALSE(m.ok()) << yaml;
  return m.ok() ? std::string() : m.error().message;
}

const char* kGood = R"(
name: t
scenarios:
  - {name: a, scenario: default.yaml, role: tune, tune_seeds: {first: 21, count: 3}, heldout_seeds: [1001, 1002]}
  - {name: b, scenario: drone_water_dusk.yaml, role: report, seeds: {first: 5, count: 4}}
)";

TEST(SuiteManifest, ParsesRolesAndSeedSets) {
  auto m = parse(kGood);
  ASSERT_TRUE(m.ok()) << m.error().describe();
  EXPECT_EQ(m->name, "t");
  ASSERT_EQ(m->entries.size(), 2u);
  EXPECT_EQ(m->entries[0].role, SuiteRole::kTune);
  EXPECT_EQ(m->entries[0].tune_seeds, (std::vector<uint64_t>{21, 22, 23}));
  EXPECT_EQ(m->entries[0].measure_seeds, (std::vector<uint64_t>{1001, 1002}));
  EXPECT_EQ(m->entries[1].role, SuiteRole::kReport);
  EXPECT_TRUE(m->entries[1].tune_seeds.empty());
  EXPECT_EQ(m->entries[1].measure_seeds, (std::vector<uint64_t>{5, 6, 7, 8}));
  EXPECT_EQ(fs::path(m->entries[1].scenario_file), kScenarios / "drone_water_dusk.yaml");
}

TEST(SuiteManifest, ErrorsNameTheFileAndTheKey) {
  const std::string head = "scenarios:\n  - {name: a, scenario: default.yaml, ";
  struct Case {
    std::string yaml, key, what;
  };
  const std::vector<Case> cases = {
      {"scenario: []", "scenario", "unknown key"},
      {"name: x", "scenarios", "missing"},
      {"scenarios: []", "scenarios", "non-empty"},
      {head + "role: tune, tune_seeds: [1], heldout_seeds: [2], colour: red}", "scenarios[0].colour", "unknown key"},
      {head + "role: tune, tune_seeds: [1]}", "scenarios[0].heldout_seeds", "missing"},
      {head + "role: report}", "scenarios[0].seeds", "missing"},
      {head + "role: tuned, seeds: [1]}", "scenarios[0].role", "not one of: tune, report"},
      {head + "role: report, seeds: [1], tune_seeds: [2]}", "scenarios[0].tune_seeds", "not allowed with role report"},
      {head + "role: tune, seeds: [1], tune_seeds: [2], heldout_seeds: [3]}", "scenarios[0].seeds", "not allowed"},
      {head + "role: tune, tune_seeds: [1, 2], heldout_seeds: [2, 3]}", "scenarios[0].heldout_seeds",
       "also a tuning seed"},
      {head + "role: report, seeds: {first: 1, count: 0}}", "scenarios[0].seeds.count", "[1, 100000]"},
      {head + "role: report, seeds: {first: 1}}", "scenarios[0].seeds", "first and count"},
      {head + "role: report, seeds: {first: 1, count: 2, step: 3}}", "scenarios[0].seeds.step", "unknown key"},
      {head + "role: report, seeds: [1, 1]}", "scenarios[0].seeds", "twice"},
      {head + "role: report, seeds: [one]}", "scenarios[0].seeds", "whole numbers"},
      {head + "role: report, seeds: 4}", "scenarios[0].seeds", "expected"},
      {"scenarios:\n  - {name: a, scenario: nowhere.yaml, role: report, seeds: [1]}", "scenarios[0].scenario",
       "no scenario file"},
      {"scenarios:\n  - {scenario: default.yaml, role: report, seeds: [1]}", "scenarios[0].name", "missing"},
      {"scenarios:\n  - {name: a, scenario: default.yaml, role: report, seeds: [1]}\n"
       "  - {name: a, scenario: default.yaml, role: report, seeds: [2]}",
       "scenarios[1].name", "used twice"},
      // A seed tuned on in one entry may not be measured in another entry of the same scenario file.
      {"scenarios:\n  - {name: a, scenario: default.yaml, role: tune, tune_seeds: [1, 2], heldout_seeds: [9]}\n"
       "  - {name: b, scenario: ./default.yaml, role: report, seeds: [2]}",
       "scenarios[1].seeds", "also a tuning seed"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(c.yaml);
    EXPECT_NE(msg.find("m.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.key), std::string::npos) << c.key << " in: " << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << c.what << " in: " << msg;
  }
  EXPECT_FALSE(load_suite_manifest("/nonexistent/suite.yaml").ok());
}

// The project's manifest: every scenario file of the folder is in it, at least half the scenarios are
// report scenarios, the default scenario keeps the shared seed sets (21-40 tuning, 1001-1020 held out).
TEST(SuiteManifest, TheProjectSuiteKeepsTheDataDiscipline) {
  auto m = load_suite_manifest((kScenarios / "suite.yaml").string());
  ASSERT_TRUE(m.ok()) << m.error().describe();
  int report = 0;
  std::set<std::string> files;
  for (const auto& e : m->entries) {
    report += e.role == SuiteRole::kReport ? 1 : 0;
    files.insert(fs::path(e.scenario_file).filename().string());
    if (e.name == "default") {
      EXPECT_EQ(e.role, SuiteRole::kTune);
      ASSERT_EQ(e.tune_seeds.size(), 20u);
      EXPECT_EQ(e.tune_seeds.front(), 21u);
      EXPECT_EQ(e.tune_seeds.back(), 40u);
      ASSERT_EQ(e.measure_seeds.size(), 20u);
      EXPECT_EQ(e.measure_seeds.front(), 1001u);
      EXPECT_EQ(e.measure_seeds.back(), 1020u);
    }
  }
  EXPECT_GE(m->entries.size(), 7u);
  EXPECT_GE(2 * report, static_cast<int>(m->entries.size()));
  for (const auto& f : fs::directory_iterator(kScenarios))
    if (f.path().extension() == ".yaml" && f.path().filename() != "suite.yaml") {
      EXPECT_TRUE(files.contains(f.path().filename().string())) << f.path() << " is not in suite.yaml";
    }
}

TEST(SuitePlan, FilterAndSeedsPerSet) {
  auto m = parse(kGood);
  ASSERT_TRUE(m.ok());
  auto all = plan_suite(*m, {});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 3u + 2u + 4u);
  EXPECT_EQ((*all)[0].set, SeedSet::kTune);
  EXPECT_EQ((*all)[3].set, SeedSet::kHeldOut);
  EXPECT_EQ((*all)[3].seed, 1001u);
  EXPECT_EQ((*all)[5].set, SeedSet::kReport);
  auto cut = plan_suite(*m, {"^b$", 2});
  ASSERT_TRUE(cut.ok());
  ASSERT_EQ(cut->size(), 2u);
  EXPECT_EQ((*cut)[0].entry, 1u);
  EXPECT_EQ((*cut)[1].seed, 6u);
  EXPECT_FALSE(plan_suite(*m, {"zzz", 0}).ok());   // selects nothing
  EXPECT_FALSE(plan_suite(*m, {"([", 0}).ok());    // not a regex
}

nlohmann::json run_with(double in_view, int occlusions, int reacquired, int64_t false_tracked) {
  RunMetrics m;
  m.target_in_view_fraction = in_view;
  m.occlusions = occlusions;
  m.reacquired_occlusions = reacquired;
  m.following_distance_rmse_m = 1.0;
  m.table_i.n_t = 100;
  m.table_i.n_td = 90;
  m.table_i.false_tracked = false_tracked;
  return metrics_json(m);
}

TEST(SuiteTable, RowsPerSeedSetAndRollUps) {
  auto m = parse(kGood);
  ASSERT_TRUE(m.ok());
  auto plan = plan_suite(*m, {"", 2});
  ASSERT_TRUE(plan.ok());
  ASSERT_EQ(plan->size(), 6u);
  std::vector<SuiteRunOutcome> out;
  const std::vector<std::tuple<double, int, int, int64_t>> metrics = {
      {1.0, 1, 1, 0}, {0.9, 2, 1, 5}, {0.99, 0, 0, 0}, {0.5, 1, 0, 40}, {1.0, 1, 1, 0}, {0.0, 0, 0, 0}};
  for (std::size_t k = 0; k < plan->size(); ++k) {
    SuiteRunOutcome o;
    o.spec = (*plan)[k];
    o.ok = k != 5;  // the last report run fails
    if (o.ok) o.run = std::apply(run_with, metrics[k]);
    else o.error = "renderer: gone";
    out.push_back(o);
  }
  const SuiteTable t = suite_table(*m, *plan, out);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].seeds, "tune");
  EXPECT_EQ(t.rows[0].seed_list, "21-22");
  EXPECT_DOUBLE_EQ(t.rows[0].in_view_mean, 0.95);
  EXPECT_DOUBLE_EQ(t.rows[0].in_view_min, 0.9);
  EXPECT_EQ(t.rows[0].occlusions, 3);
  EXPECT_EQ(t.rows[0].reacquired, 2);
  EXPECT_EQ(t.rows[0].runs_meeting_goal, 1);
  EXPECT_EQ(t.rows[0].false_tracked_frames, 5);
  EXPECT_EQ(t.rows[1].seeds, "held-out");
  EXPECT_EQ(t.rows[1].runs_meeting_goal, 1);
  EXPECT_EQ(t.rows[2].role, "report");
  EXPECT_EQ(t.rows[2].runs, 2);
  EXPECT_EQ(t.rows[2].failed_runs, 1);
  EXPECT_DOUBLE_EQ(t.rows[2].in_view_mean, 1.0);  // the failed run has no metrics
  ASSERT_EQ(t.rows[2].errors.size(), 1u);
  EXPECT_NE(t.rows[2].errors[0].find("renderer: gone"), std::string::npos);
  ASSERT_EQ(t.rollups.size(), 4u);
  EXPECT_EQ(t.rollups[3].scenario, "all never tuned");
  EXPECT_EQ(t.rollups[3].runs, 4);  // 2 held-out + 2 report
  EXPECT_EQ(t.rollups[3].failed_runs, 1);
  EXPECT_DOUBLE_EQ(t.rollups[3].in_view_min, 0.5);
  EXPECT_EQ(t.rollups[3].false_tracked_frames, 40);
  EXPECT_DOUBLE_EQ(t.rollups[3].tracked_accuracy, 0.9);

  const std::string md = suite_markdown(t, "Header line");
  EXPECT_EQ(md.rfind("Header line", 0), 0u);
  EXPECT_NE(md.find("| a | tune | tune | 21-22 | 2 | 0 | 95.0 | 90.0 | 1/2 | 2/3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| **all never tuned** |"), std::string::npos);
  EXPECT_NE(md.find("renderer: gone"), std::string::npos);
  const std::string csv = suite_csv(t);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3 + 4);
  const auto j = suite_json(t, out, *m, {{"command", "x"}});
  EXPECT_EQ(j["command"], "x");
  EXPECT_EQ(j["runs"].size(), 6u);
  EXPECT_EQ(j["runs"][5]["ok"], false);
  auto png = suite_plot_png(t, "title");
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png->substr(1, 3), "PNG");
}

// The named `skytrack sim --config` files all load; the paper's strategy and the default guards are what
// they say (issue 13 made hysteresis and dwell the default), and the shaper is reachable from YAML.
TEST(NamedConfigs, EveryPipelineConfigLoadsAndTheStrategyFilesSayWhatTheyAre) {
  const fs::path dir = fs::path(SKYTRACK_SOURCE_DIR) / "modules" / "pipeline" / "config";
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    auto p = load_params_file<ClosedLoopParams>(e.path().string());
    EXPECT_TRUE(p.ok()) << e.path() << ": " << (p.ok() ? "" : p.error().message);
  }
  EXPECT_GE(files, 6);
  auto paper = load_params_file<ClosedLoopParams>((dir / "strategy_paper.yaml").string());
  ASSERT_TRUE(paper.ok());
  EXPECT_EQ(paper->pipeline.follower.strategy.hysteresis_m, 0.0);
  EXPECT_EQ(paper->pipeline.follower.strategy.min_dwell_s, 0.0);
  auto guarded = load_params_file<ClosedLoopParams>((dir / "strategy_hysteresis.yaml").string());
  ASSERT_TRUE(guarded.ok());
  const control::StrategyParams defaults;  // the paper's rule
  EXPECT_EQ(defaults.hysteresis_m, 0.0);
  EXPECT_EQ(defaults.min_dwell_s, 0.0);
  EXPECT_EQ(guarded->pipeline.follower.strategy.hysteresis_m, 1.0);
  EXPECT_EQ(guarded->pipeline.follower.strategy.min_dwell_s, 1.0);
  auto shaper = load_params<ClosedLoopParams>(YAML::Load("{shaper: {enabled: false, max_jerk_m_s3: 4}}"), "c.yaml");
  ASSERT_TRUE(shaper.ok()) << shaper.error().message;
  EXPECT_FALSE(shaper->shaper.enabled);
  EXPECT_EQ(shaper->shaper.max_jerk_m_s3, 4.0);
  auto bad = load_params<ClosedLoopParams>(YAML::Load("{shaper: {max_accel_m_s2: 0}}"), "c.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("max_accel_m_s2"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace skytrack::closed_loop

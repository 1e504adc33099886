#pragma once
// The scenario suite (issue 18 item 4): a manifest lists scenarios, each with its role and its seeds, and
// `skytrack sim --suite` runs every scenario x seed and writes one table.
//
// Roles keep the data discipline of docs/BENCHMARKS.md ("tune on one set, report on another"):
//   tune    parameters may be tuned on the scenario's tuning seeds (tune_seeds); its held-out seeds
//           (heldout_seeds) are never tuned on and measure it
//   report  no parameter is ever tuned on the scenario; its seeds (seeds) only measure
// So each run belongs to one of three seed sets: tune, held-out (a tune scenario's held-out seeds) and
// report; the table rolls them up per set, and "never tuned" pools held-out and report.
//
// Manifest (YAML; modules/sim/scenarios/suite.yaml is the project's):
//   name: issue18                       # optional label
//   scenarios:
//     - name: default                   # unique; what --suite-filter matches
//       scenario: default.yaml          # scenario file, relative to the manifest's folder
//       role: tune
//       tune_seeds: {first: 21, count: 20}      # or a list: [21, 22, 23]
//       heldout_seeds: {first: 1001, count: 20}
//     - name: runner_trees_low_sun
//       scenario: runner_trees_low_sun.yaml
//       role: report
//       seeds: {first: 1001, count: 20}
// Checks (errors name the file and the key): known keys only, a role and the seed keys it needs (and no
// other), non-empty seed sets without repeats, unique names, existing scenario files, and no seed of a
// scenario file both in a tuning set and in a held-out or report set (over all entries of that file).
//
// Library code: it returns errors and prints nothing; a run that fails is an outcome with its error, not
// an exit, so one bad scenario loses none of the others.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/core/result.hpp"

namespace YAML {
class Node;
}

namespace skytrack::closed_loop {

enum class SuiteRole { kTune, kReport };
enum class SeedSet { kTune, kHeldOut, kReport };  // which seeds of an entry a run uses
const char* to_string(SuiteRole role);
const char* to_string(SeedSet set);

struct SuiteEntry {
  std::string name;
  std::string scenario_file;              // as resolved: the manifest's folder / the given path
  SuiteRole role = SuiteRole::kReport;
  std::vector<uint64_t> tune_seeds;       // role tune only
  std::vector<uint64_t> measure_seeds;    // tune: heldout_seeds; report: seeds
  [[nodiscard]] const std::vector<uint64_t>& seeds(SeedSet set) const {
    return set == SeedSet::kTune ? tune_seeds : measure_seeds;
  }
};

struct SuiteManifest {
  std::string source;  // the manifest file (or what the caller named it)
  std::string name;
  std::vector<SuiteEntry> entries;
};

// base_dir: where relative scenario paths start (the manifest's folder).
Result<SuiteManifest> parse_suite_manifest(const YAML::Node& root, const std::string& source,
                                           const std::filesystem::path& base_dir);
Result<SuiteManifest> load_suite_manifest(const std::string& path);

// One planned run.
struct SuiteRunSpec {
  std::size_t entry = 0;  // index into the manifest's entries
  SeedSet set = SeedSet::kReport;
  uint64_t seed = 0;
};

struct SuiteSelection {
  std::string filter;          // ECMAScript regex searched in entry names; empty: all
  int seeds_per_set = 0;       // > 0: only the first N seeds of each seed set
};

// The runs of the selected entries, in manifest order, tuning seeds before held-out seeds. Error: a bad
// filter regex, or a filter that selects nothing.
Result<std::vector<SuiteRunSpec>> plan_suite(const SuiteManifest& manifest, const SuiteSelection& selection);

struct SuiteRunOutcome {
  SuiteRunSpec spec;
  bool ok = false;
  std::string error;            // why the run failed (scenario does not load, simulator, tracker, ...)
  nlohmann::json run;           // run_json of the run when ok
};

struct SuiteRunConfig {
  ClosedLoopParams params;
  std::string controller = "lyapunov";   // recorded in the run JSON
  std::string tracker = "kcf-onboard";   // recorded in the run JSON
  double duration_s = 0.0;               // > 0: overrides every scenario's duration
  bool no_render = false;                // camera.render = false for every scenario
  // A fresh tracker for each run (the app's registry; TrackerChoice::truth() for the truth tracker).
  std::function<Result<TrackerChoice>()> make_tracker;
};

struct SuiteHooks {
  std::function<void(const SuiteRunSpec&, std::size_t index, std::size_t total)> on_start;
  std::function<void(double t_s, double duration_s)> on_progress;  // within a run
  // After each successful run, with its result (e.g. to write its files); an error marks the run failed.
  std::function<Status(const SuiteRunSpec&, const RunResult&, const sim::Scenario&)> on_result;
  // After each run, successful or not, with every outcome so far (e.g. to rewrite the table).
  std::function<void(const std::vector<SuiteRunOutcome>&)> on_done;
};

// The scenario of an entry as the suite runs it (duration and render overrides applied).
Result<sim::Scenario> load_suite_scenario(const SuiteEntry& entry, const SuiteRunConfig& config);

// Runs the plan in order, one run at a time.
std::vector<SuiteRunOutcome> run_suite(const SuiteManifest& manifest, const std::vector<SuiteRunSpec>& plan,
                                       const SuiteRunConfig& config, const SuiteHooks& hooks = {});

// One row of the table: an entry's seed set, or a roll-up over a kind of seed set.
struct SuiteRow {
  std::string scenario;      // entry name, or the roll-up's label ("all tune", "all never tuned", ...)
  std::string role;          // tune | report (roll-ups: the set's label)
  std::string seeds;         // tune | held-out | report
  std::string seed_list;     // e.g. "21-25"
  int runs = 0;              // planned
  int failed_runs = 0;       // runs that did not complete (their metrics are missing from the means)
  double in_view_mean = 0.0, in_view_min = 0.0;   // target_in_view_fraction over the completed runs
  int runs_meeting_goal = 0;  // in view >= 0.98 and every occlusion re-acquired (issue 18's closed-loop goal)
  double tracked_accuracy = 0.0;  // Table I accuracy, pooled N_td / N_t
  int occlusions = 0, reacquired = 0;
  double following_rmse_mean_m = 0.0;     // following_distance_rmse_m, mean over runs
  double target_position_rmse_mean_m = 0.0;
  int64_t false_tracked_frames = 0;       // Table I false-tracked frames, summed
  double lost_fraction_mean = 0.0;
  double hold_fraction_mean = 0.0;
  std::vector<std::string> errors;        // "seed N: message" of the failed runs
};

struct SuiteTable {
  std::vector<SuiteRow> rows;     // per entry and seed set, in plan order
  std::vector<SuiteRow> rollups;  // tune, held-out, report, never tuned (held-out + report); only non-empty ones
};

SuiteTable suite_table(const SuiteManifest& manifest, const std::vector<SuiteRunSpec>& plan,
                       const std::vector<SuiteRunOutcome>& outcomes);

// The table as Markdown (with `header` lines above it), CSV (rows then roll-ups, one header) and JSON
// (rows, roll-ups and every run's JSON).
std::string suite_markdown(const SuiteTable& table, const std::string& header);
std::string suite_csv(const SuiteTable& table);
nlohmann::json suite_json(const SuiteTable& table, const std::vector<SuiteRunOutcome>& outcomes,
                          const SuiteManifest& manifest, const nlohmann::json& meta);
// A bar plot of the table as PNG bytes: per row the mean target-in-view (bar, coloured by seed set), the
// minimum (a dark tick) and the share of occlusions re-acquired (a second bar). Error: encoding failed.
Result<std::string> suite_plot_png(const SuiteTable& table, const std::string& title);

}  // namespace skytrack::closed_loop

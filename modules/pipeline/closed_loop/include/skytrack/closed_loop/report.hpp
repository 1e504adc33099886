#pragma once
// What `skytrack sim` writes for a closed-loop run and a set of runs: the time series (control.csv,
// frames.csv), the metrics as JSON (summary.json), seed 000's Table I, the text summaries, and the plots
// (scripts/sim_plots.py). Library code: it returns errors, prints nothing.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/sim/scenario.hpp"

namespace skytrack::closed_loop {

// control.csv: one row per control step (header: t_s,active,phase,mode,uav_n,...,gimbal_yaw_deg).
Status write_control_csv(const std::filesystem::path& path, const std::vector<ControlRecord>& rows);
// frames.csv: one row per capture (header: index,t_capture_s,...,measured,correct).
Status write_frames_csv(const std::filesystem::path& path, const std::vector<FrameRecord>& rows);

// The metrics of a run (metrics.hpp) as JSON.
nlohmann::json metrics_json(const RunMetrics& m);
// Seed 000 Table I's "situation" of a run: FO full occlusion, PO partial occlusion, IV illumination change.
std::string situation(const RunResult& r, const sim::Scenario& scenario);
// One run's summary.json: the metrics, the seed, scenario, controller and tracker, timings, camera,
// the hardware overrides.
nlohmann::json run_json(const RunResult& r, const sim::Scenario& scenario, const std::string& controller,
                        const std::string& tracker);
// Mean, minimum and maximum of every scalar metric over runs, occlusions and Table I pooled.
nlohmann::json aggregate_json(const std::vector<nlohmann::json>& runs);
// Seed 000 Table I over runs, as Markdown.
std::string table_i_markdown(const std::vector<nlohmann::json>& runs);
// Human-readable summaries of one run and of a set of runs.
std::string human_summary(const RunResult& r);
std::string aggregate_summary(const nlohmann::json& aggregate, int runs, uint64_t first_seed);

// Writes control.csv, frames.csv, summary.json (with `extra` merged in) and pipeline_params.yaml of one
// run into dir; returns the run's JSON.
Result<nlohmann::json> write_run(const std::filesystem::path& dir, const RunResult& r, const sim::Scenario& scenario,
                                 const std::string& controller, const std::string& tracker,
                                 const nlohmann::json& extra = nlohmann::json::object());

// Draws a run's plots (sim_plots.py run DIR) or any other sim_plots.py command; output to log_path.
// Error when the script or matplotlib is missing. source_dir: where scripts/ is (the build's source tree).
Status run_sim_plots(const std::vector<std::string>& args, const std::string& log_path, const std::string& source_dir);

}  // namespace skytrack::closed_loop

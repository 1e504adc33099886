#pragma once
// Benchmark reports: Markdown, JSON and CSV tables, per-frame predictions, and OPE plots drawn by
// scripts/plot_bench.py (matplotlib) from a curves JSON written here.
//
// Files written in the output folder:
//   summary.md         overall tables (mean over sequences, frames pooled), per-sequence tables, failures
//   summary.json       everything in summary.md, with the curves, for scripts
//   overall.csv        one row per tracker and aggregation (mean, pooled)
//   per_sequence.csv   one row per (sequence, tracker)
//   curves.json        the overall success / precision / normalised precision curves (plot input)
//   success.png, precision.png, norm_precision.png   OPE plots (when python3 with matplotlib is available)
//   confident_wrong.png, recovery.png   bar charts per tracker: confident-wrong fraction, median time to
//                      recover (drawn when some tracker has a value)
//   results/<tracker>/<sequence>.csv   frame,x,y,w,h,confidence,status for every frame

#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/eval/runner.hpp"

namespace skytrack::eval {

struct ReportContext {
  std::string command;                  // the command line that produced the run
  std::string generated_utc;            // when, ISO 8601
  std::string machine;                  // describe_machine()
  int threads = 1;                      // OpenCV threads during the run
  std::string plot_script;              // path of plot_bench.py; empty = no plots
  std::vector<std::string> python;      // interpreters to try in order (e.g. "python3", "/usr/bin/python3")
  double frame_rate_hz = 10.0;          // converts time to recover to seconds; 10: the UAV123_10fps sequences
                                        // (the ground-truth formats carry no frame rate)
};


// Fills the confident-wrong metrics (which need per-frame statuses) of every run, and of the
// per-tracker mean and pooled summaries, from the runs' recorded frame states, where they are not
// filled yet (the runner passes its statuses, so this only fills results made without them). A run whose frames, predictions and ground
// truth differ in length is left as it is. write_report calls it on its copy of the result.
void fill_confident_wrong(BenchResult& result);

struct ReportOutcome {
  std::vector<std::string> files;     // paths written
  std::vector<std::string> warnings;  // e.g. plots not drawn, and why
};

// Writes every report file. Errors: the output folder or a file cannot be written. Plots that cannot
// be drawn are a warning (the tables are still written).
Result<ReportOutcome> write_report(const BenchResult& result, const ReportContext& context, const std::string& output_dir);

// Runs `interpreter script curves_json output_dir` for each interpreter in turn until one succeeds;
// its output goes to output_dir/plot.log. Error with the script's last message when none succeeds.
Status render_plots(const std::vector<std::string>& interpreters, const std::string& script, const std::string& curves_json,
                    const std::string& output_dir);

// One line about the machine: host, CPU model, logical CPUs, OS, OpenCV version, compiler.
std::string describe_machine();

// The current UTC time as 2024-01-31T12:34:56Z.
std::string utc_now_iso8601();

}  // namespace skytrack::eval

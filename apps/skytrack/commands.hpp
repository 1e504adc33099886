#pragma once
// The skytrack command line: one subcommand per file, wired in main.cpp. Apps are thin: they parse
// arguments (CLI11), open adapters (files, videos) and call the libraries.

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "skytrack/vision/tracker.hpp"

namespace skytrack::app {

// Every tracker of the project, registered by name (tracker_registry.cpp).
vision::TrackerRegistry make_tracker_registry();

// Each add_*_command registers a subcommand on the app and sets `run` to the function that executes
// it once parsing succeeded; run returns the process exit code (0 ok, 1 runtime error, 2 usage error).
using CommandRun = std::function<int()>;

void add_track_command(CLI::App& app, CommandRun& run);
void add_bench_command(CLI::App& app, CommandRun& run);
void add_trackers_command(CLI::App& app, CommandRun& run);
void add_sim_command(CLI::App& app, CommandRun& run);
void add_follow_command(CLI::App& app, CommandRun& run);
void add_tlog_command(CLI::App& app, CommandRun& run);
void add_delay_command(CLI::App& app, CommandRun& run);

// "x,y,w,h" in pixels with finite numbers and a positive size; nullopt otherwise.
std::optional<cv::Rect2d> parse_roi(const std::string& text);

}  // namespace skytrack::app

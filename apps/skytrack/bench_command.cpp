// skytrack bench: one-pass evaluation of trackers over annotated sequences (skytrack::eval).
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <tuple>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "skytrack/io/script.hpp"
#include "skytrack/eval/cross_validation.hpp"
#include "skytrack/eval/report.hpp"
#include "skytrack/eval/runner.hpp"
#include "skytrack/vision/kcf_tracker.hpp"

namespace fs = std::filesystem;

namespace skytrack::app {
namespace {

struct BenchCliOptions {
  std::string dataset;
  std::vector<std::string> trackers;
  std::vector<std::string> variants;  // extra KCF variant files (YAML), for parameter studies
  std::string output;
  int threads = 1;  // OpenCV threads: 1 so timings are single-core (issue 2: "on one thread")
  std::vector<std::string> sequences;
  int max_frames = 0;
  std::string lost_box = "empty";
  double fps = 10.0;  // frame rate of the sequences: the trackers are told frame i is at i / fps s, and the
                      // time to recover is reported in seconds (10: UAV123@10fps; the datasets record none)
  // Sequence splits (data/splits/*.txt: one sequence name a line).
  std::string split;          // only these sequences
  std::string exclude_split;  // never these (with --cv: never tuned on, reported separately)
  // Cross-validation (issue 18 item 1).
  bool cv = false;
  std::vector<std::string> cv_grids;  // grid files, one tracker each
  std::string cv_groups;              // grouping file; empty: the dataset folder
  std::string cv_cache;               // score cache (JSON lines)
  int jobs = 1;                       // configurations run at once per sequence (--cv)
};

std::string join(const std::vector<std::string>& v, const char* sep = ",") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_of(" \t\n'\"\\$`*?[]{}();&|<>!#~") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The effective command line, with defaults filled in, so the report says exactly how to reproduce it.
std::string command_line(const BenchCliOptions& o, const std::vector<std::string>& trackers) {
  std::string cmd = "skytrack bench --dataset " + shell_quote(o.dataset) + " --trackers " + shell_quote(join(trackers)) +
                    " --output " + shell_quote(o.output) + " --threads " + std::to_string(o.threads);
  if (!o.sequences.empty()) cmd += " --sequences " + shell_quote(join(o.sequences));
  if (o.max_frames > 0) cmd += " --max-frames " + std::to_string(o.max_frames);
  if (o.lost_box != "empty") cmd += " --lost-box " + o.lost_box;
  if (o.fps != 10.0) cmd += fmt::format(" --fps {}", o.fps);
  if (!o.split.empty()) cmd += " --split " + shell_quote(o.split);
  if (!o.exclude_split.empty()) cmd += " --exclude-split " + shell_quote(o.exclude_split);
  if (o.cv) {
    cmd += " --cv";
    for (const auto& g : o.cv_grids) cmd += " --cv-grid " + shell_quote(g);
    if (!o.cv_groups.empty()) cmd += " --cv-groups " + shell_quote(o.cv_groups);
    if (!o.cv_cache.empty()) cmd += " --cv-cache " + shell_quote(o.cv_cache);
    if (o.jobs != 1) cmd += " --jobs " + std::to_string(o.jobs);
  }
  return cmd;
}

class Progress {
 public:
  Progress() : tty_(::isatty(STDERR_FILENO) != 0) {}

  void operator()(const eval::ProgressEvent& e) {
    using Kind = eval::ProgressEvent::Kind;
    const std::string tag = "[" + std::to_string(e.sequence_index + 1) + "/" + std::to_string(e.sequence_count) + "] ";
    switch (e.kind) {
      case Kind::kSequenceLoaded:
        std::fprintf(stderr, "%s%s: %d frames %dx%d, decoded in %.0f ms\n", tag.c_str(), e.sequence.c_str(), e.frames,
                     e.run->size.width, e.run->size.height, e.decode_ms);
        break;
      case Kind::kSequenceFailed:
        std::fprintf(stderr, "%s%s: FAILED: %s\n", tag.c_str(), e.sequence.c_str(), e.message.c_str());
        break;
      case Kind::kTrackerProgress:
        if (tty_)
          std::fprintf(stderr, "\r%s  %-18s frame %d/%d  %.1f fps\033[K", tag.c_str(), e.tracker.c_str(), e.frame, e.frames,
                       e.running_fps);
        break;
      case Kind::kTrackerDone: {
        const auto& r = *e.tracker_run;
        if (tty_) std::fputs("\r\033[K", stderr);
        std::fprintf(stderr, "%s  %-18s %d frames  AUC %.3f  P@20 %.3f  SA %.3f  %.1f fps  lost %d%s%s\n", tag.c_str(),
                     e.tracker.c_str(), e.frames, r.metrics.auc, r.metrics.precision_20px, r.metrics.state_accuracy,
                     r.timing.tracker_fps, r.lost_frames, r.error ? "  ERROR: " : "", r.error ? r.error->c_str() : "");
        break;
      }
    }
    std::fflush(stderr);
  }

 private:
  bool tty_;
};

// Cross-validation over sequence groups (--cv), with the registry that --variant files extended.
int run_cv(const BenchCliOptions& o, const vision::TrackerRegistry& registry) {
  const auto usage = [](const std::string& m) {
    std::cerr << "skytrack bench: " << m << "\n";
    return 2;
  };
  eval::CvOptions opt;
  if (!o.trackers.empty()) {
    auto trackers = eval::resolve_trackers(registry, o.trackers);
    if (!trackers) return usage("--trackers: " + trackers.error().message);
    opt.trackers = *trackers;
  }
  for (const auto& g : o.cv_grids) {
    auto grid = eval::load_grid_file(g, registry);
    if (!grid) return usage("--cv-grid: " + grid.error().message);
    opt.grids.push_back(std::move(*grid));
  }
  if (opt.trackers.empty() && opt.grids.empty()) return usage("--cv needs --cv-grid FILE or --trackers");
  if (!o.cv_groups.empty()) {
    auto groups = eval::load_groups_file(o.cv_groups);
    if (!groups) return usage("--cv-groups: " + groups.error().message);
    opt.groups = std::move(*groups);
    opt.groups_file = o.cv_groups;
  }
  if (!o.exclude_split.empty()) {
    auto split = eval::load_split_file(o.exclude_split);
    if (!split) return usage("--exclude-split: " + split.error().message);
    opt.holdout = std::move(*split);
    opt.holdout_file = o.exclude_split;
  }
  opt.sequence_filters = o.sequences;
  opt.max_frames = o.max_frames;
  opt.lost_box = o.lost_box == "keep" ? eval::LostBoxPolicy::kKeep : eval::LostBoxPolicy::kEmpty;
  opt.fps = o.fps;
  opt.jobs = o.jobs;
  opt.cache_file = o.cv_cache;
  cv::setNumThreads(o.threads);

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](const eval::CvProgress& p) {
    const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string tag = fmt::format("[{}/{}] {}", p.sequence_index + 1, p.sequence_count, p.sequence);
    if (!p.config) {
      if (!p.message.empty()) std::fprintf(stderr, "%s: FAILED: %s\n", tag.c_str(), p.message.c_str());
      else std::fprintf(stderr, "%s: %d frames decoded\n", tag.c_str(), p.frames);
    } else if (!p.cached || tty) {
      std::string eta;
      if (p.done > 0 && p.done < p.total && !p.cached) eta = fmt::format("  ~{:.0f} s left", elapsed_s / p.done * (p.total - p.done));
      std::fprintf(stderr, "%s  %4d/%d  %-14s %-52s AUC %.3f%s%s\n", tag.c_str(), p.done, p.total, p.config->tracker.c_str(),
                   p.config->label.c_str(), p.score ? p.score->auc : 0.0, p.cached ? "  (cached)" : "", eta.c_str());
    }
    std::fflush(stderr);
  };
  auto run = eval::run_cross_validation(registry, o.dataset, opt, progress);
  if (!run) {
    std::cerr << "skytrack bench: " << run.error().message << "\n";
    return run.error().code == ErrorCode::kNotFound || run.error().code == ErrorCode::kInvalidArgument ||
                   run.error().code == ErrorCode::kParseError
               ? 2
               : 1;
  }
  eval::CvReportContext ctx;
  ctx.command = command_line(o, o.trackers);
  ctx.generated_utc = eval::utc_now_iso8601();
  ctx.machine = eval::describe_machine();
  ctx.plot_script = io::find_script("plot_cv.py", SKYTRACK_SOURCE_DIR);
  ctx.python = io::python_interpreters();
  std::vector<std::string> warnings = run->warnings;
  auto files = eval::write_cv_report(*run, ctx, o.output, warnings);
  if (!files) {
    std::cerr << "skytrack bench: cannot write the report: " << files.error().message << "\n";
    return 1;
  }
  for (const auto& w : warnings) std::cerr << "skytrack bench: warning: " << w << "\n";
  std::printf("%-16s %-7s %10s %10s %10s%s  %s\n", "tracker", "tuned", "all (in)", "cv (seq)", "cv (fold)",
              run->cv.holdout.empty() ? "" : "   holdout", "chosen on all");
  for (const auto& t : run->cv.trackers) {
    const auto fmt3 = [](const std::optional<double>& v) { return v ? fmt::format("{:.3f}", *v) : std::string("-"); };
    std::printf("%-16s %-7s %10.3f %10s %10s%s  %s\n", t.tracker.c_str(), t.grid >= 0 ? "grid" : "no", t.all_auc,
                fmt3(t.cv_auc_sequences).c_str(), fmt3(t.cv_auc_folds).c_str(),
                run->cv.holdout.empty() ? "" : fmt::format(" {:>9}", fmt3(t.holdout_auc)).c_str(),
                t.all_chosen >= 0 ? run->table.configs[static_cast<std::size_t>(t.all_chosen)].label.c_str() : "-");
  }
  std::printf("%zu folds over %zu sequences; report: %s/cv.md\n", run->cv.folds.size(), run->cv.cv_sequences.size(), o.output.c_str());
  return 0;
}

int run_bench(const BenchCliOptions& o) {
  auto registry = make_tracker_registry();
  for (const auto& file : o.variants) {
    YAML::Node doc;
    try {
      doc = YAML::LoadFile(file);
    } catch (const std::exception& e) {
      std::cerr << "skytrack bench: --variant " << file << ": " << e.what() << "\n";
      return 2;
    }
    if (auto s = vision::register_kcf_variant(registry, doc, file); !s) {
      std::cerr << "skytrack bench: --variant " << file << ": " << s.error().message << "\n";
      return 2;
    }
  }
  if (o.cv) return run_cv(o, registry);
  if (!o.cv_grids.empty() || !o.cv_groups.empty() || !o.cv_cache.empty() || o.jobs != 1) {
    std::cerr << "skytrack bench: --cv-grid, --cv-groups, --cv-cache and --jobs need --cv\n";
    return 2;
  }
  // Unknown tracker names fail before any work.
  auto trackers = eval::resolve_trackers(registry, o.trackers);
  if (!trackers) {
    std::cerr << "skytrack bench: --trackers: " << trackers.error().message << "\n";
    return 2;
  }
  cv::setNumThreads(o.threads);

  eval::BenchOptions opt;
  opt.trackers = *trackers;
  opt.sequence_filters = o.sequences;
  opt.max_frames = o.max_frames;
  opt.lost_box = o.lost_box == "keep" ? eval::LostBoxPolicy::kKeep : eval::LostBoxPolicy::kEmpty;
  opt.fps = o.fps;
  for (const auto& [file, names, flag] : {std::tuple{o.split, &opt.only_sequences, "--split"},
                                          std::tuple{o.exclude_split, &opt.excluded_sequences, "--exclude-split"}}) {
    if (file.empty()) continue;
    auto split = eval::load_split_file(file);
    if (!split) {
      std::cerr << "skytrack bench: " << flag << ": " << split.error().message << "\n";
      return 2;
    }
    *names = std::move(*split);
  }

  Progress progress;
  auto result = eval::run_benchmark(registry, o.dataset, opt, std::ref(progress));
  if (!result) {
    std::cerr << "skytrack bench: " << result.error().message << "\n";
    return result.error().code == ErrorCode::kNotFound || result.error().code == ErrorCode::kInvalidArgument ? 2 : 1;
  }

  eval::ReportContext ctx;
  ctx.command = command_line(o, *trackers);
  ctx.generated_utc = eval::utc_now_iso8601();
  ctx.machine = eval::describe_machine();
  ctx.threads = cv::getNumThreads();
  ctx.plot_script = io::find_script("plot_bench.py", SKYTRACK_SOURCE_DIR);
  ctx.python = io::python_interpreters();
  ctx.frame_rate_hz = o.fps;
  auto report = eval::write_report(*result, ctx, o.output);
  if (!report) {
    std::cerr << "skytrack bench: cannot write the report: " << report.error().message << "\n";
    return 1;
  }
  for (const auto& w : report->warnings) std::cerr << "skytrack bench: warning: " << w << "\n";

  const int failed = result->failed_sequences();
  const int evaluated = static_cast<int>(result->sequences.size()) - failed;
  if (failed > 0) std::cerr << "skytrack bench: warning: " << failed << " sequence(s) failed; see " << o.output << "/summary.md\n";

  std::printf("%-18s %7s %7s %7s %9s %8s %7s %9s %9s\n", "tracker", "AUC", "P@20", "NP@0.2", "CLE px", "SA", "med ms", "fps",
              "e2e fps");
  for (const auto& s : result->overall) {
    std::printf("%-18s %7.3f %7.3f %7.3f %9s %8.3f %7.2f %9.1f %9.1f%s\n", s.tracker.c_str(), s.mean.auc, s.mean.precision_20px,
                s.mean.norm_precision_0_2,
                s.mean.mean_centre_error_px ? fmt::format("{:.1f}", *s.mean.mean_centre_error_px).c_str() : "-",
                s.mean.state_accuracy, s.timing.median_update_ms, s.timing.tracker_fps, s.timing.end_to_end_fps,
                s.errors ? ("  (" + std::to_string(s.errors) + " errors)").c_str() : "");
  }
  std::printf("mean over %d sequences; report: %s/summary.md\n", evaluated, o.output.c_str());
  return evaluated > 0 ? 0 : 1;
}

}  // namespace

void add_bench_command(CLI::App& app, CommandRun& run) {
  auto opts = std::make_shared<BenchCliOptions>();
  auto* cmd = app.add_subcommand(
      "bench",
      "One-pass evaluation of trackers over annotated sequences: success AUC, precision, normalised precision, centre "
      "error, Anti-UAV state accuracy, tracker-only and end-to-end fps; Markdown/JSON/CSV tables and OPE plots");
  cmd->add_option("--dataset", opts->dataset,
                  "A sequence folder, a folder of sequences, or a folder of datasets (searched recursively); formats "
                  "detected per sequence: groundtruth_rect.txt (OTB/UAV123/DTB70, comma/tab/space), groundtruth_rect.N.txt "
                  "(OTB multi-target), groundtruth.txt (+ LaSOT/GOT-10k absence flags), IR_label.json/visible.json (Anti-UAV)")
      ->required();
  cmd->add_option("--trackers", opts->trackers, "Comma-separated tracker names (default: every registered tracker; see `skytrack trackers`)")
      ->delimiter(',');
  cmd->add_option("--variant", opts->variants,
                  "A KCF variant file (YAML: name, optional base = a built-in KCF variant, params), registered beside the "
                  "built-in trackers for --trackers to name; repeatable (parameter studies)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--output", opts->output, "Output folder for summary.md/.json, overall.csv, per_sequence.csv, plots, results/")
      ->required();
  cmd->add_option("--threads", opts->threads, "OpenCV threads (1 = single-threaded timings)")->check(CLI::Range(1, 256))->capture_default_str();
  cmd->add_option("--sequences", opts->sequences, "Only sequences whose name (path under --dataset) contains one of these substrings")
      ->delimiter(',');
  cmd->add_option("--max-frames", opts->max_frames, "Evaluate only the first N frames of each sequence (0 = all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--lost-box", opts->lost_box,
                  "A frame the tracker reports lost counts as no prediction (empty) or as its last box (keep)")
      ->check(CLI::IsMember({"empty", "keep"}))
      ->capture_default_str();
  cmd->add_option("--fps", opts->fps,
                  "Frame rate the trackers are told: frame i is captured at i / fps s (the datasets record none; "
                  "10 = UAV123@10fps)")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  cmd->add_option("--split", opts->split,
                  "Only the sequences a split file names (one path under --dataset a line, e.g. data/splits/holdout.txt)");
  cmd->add_option("--exclude-split", opts->exclude_split,
                  "Leave out the sequences a split file names; with --cv they are never tuned on and are reported separately");
  cmd->add_flag("--cv", opts->cv,
                "Cross-validate: leave-one-group-out over sequence groups (default: the dataset folder); each --cv-grid's "
                "point is chosen on the training groups by mean AUC and scored on the held-out group; --trackers run at "
                "their defaults. Writes cv.md, cv.json, cv.csv, cv_scores.csv, cv.png instead of summary.md");
  cmd->add_option("--cv-grid", opts->cv_grids,
                  "YAML grid: `tracker: NAME` and `params:` mapping each parameter to a list of values (repeatable)");
  cmd->add_option("--cv-groups", opts->cv_groups,
                  "Grouping file: `<group> <sequence>` a line (e.g. data/splits/cv_groups.txt); default: the dataset folder");
  cmd->add_option("--cv-cache", opts->cv_cache,
                  "Keep every (sequence, configuration) score in this file and reuse it on the next run (delete it after "
                  "changing a tracker's code)");
  cmd->add_option("--jobs", opts->jobs, "With --cv: configurations tracked at once on each sequence (threads)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->callback([&run, opts] { run = [opts] { return run_bench(*opts); }; });
}

}  // namespace skytrack::app

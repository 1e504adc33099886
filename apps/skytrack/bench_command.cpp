// skytrack bench: one-pass evaluation of trackers over annotated sequences (skytrack::eval).
#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "skytrack/io/script.hpp"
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
  cmd->callback([&run, opts] { run = [opts] { return run_bench(*opts); }; });
}

}  // namespace skytrack::app

// skytrack track: follow one target through a video, an image folder, a camera or a stream, and
// write an annotated video, a per-frame CSV and a summary.
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "overlay.hpp"
#include "stop_signals.hpp"
#include "track_pipeline.hpp"
#include "skytrack/core/logging.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/eval/ground_truth.hpp"
#include "skytrack/eval/metrics.hpp"
#include "skytrack/eval/track_log.hpp"
#include "skytrack/eval/track_run.hpp"
#include "skytrack/io/frame_source.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/video_writer.hpp"

namespace fs = std::filesystem;

namespace skytrack::app {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitError = 1;        // bad input data, I/O failure
constexpr int kExitUsage = 2;        // bad command line
constexpr int kExitInterrupted = 130;  // SIGINT/SIGTERM: outputs are complete up to the last frame

// The built-in demo clip: CC0 Halmstad drone video with its ground truth (data/fixtures/README).
constexpr const char* kFixtureDir = "data/fixtures/halmstad_V_DRONE_001";
constexpr const char* kFixtureVideo = "V_DRONE_001.mp4";
constexpr const char* kFixtureGroundtruth = "groundtruth_rect.txt";

struct TrackOptions {
  std::string input;           // video file, image folder, camera index or stream URL; empty: the built-in fixture
  std::string roi;             // "x,y,w,h" in pixels of the start frame
  bool select = false;         // draw the RoI with the mouse
  std::string tracker = "kcf-robust";  // issue 18: the recommended tracker (docs/BENCHMARKS.md)
  std::string tracker_config;  // YAML map of tracker parameters
  std::string output = "out/track";
  std::string groundtruth;     // groundtruth_rect.txt (or Anti-UAV JSON) to score against
  int start_frame = 0;
  int max_frames = 0;          // 0: all
  double folder_fps = 30.0;    // frame rate assumed for image folders
  bool no_video = false;
  bool show = false;
  bool quiet = false;
  bool pipeline = false;       // the whole onboard pipeline, not the tracker alone
  std::string pipeline_config; // YAML PipelineParams for --pipeline
  double altitude_m = 5.0;     // --pipeline: the camera's height above the ground
  double camera_pitch_deg = -45.0;
  double hfov_deg = 60.0;
};

bool has_display() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(var);
    if (v != nullptr && *v != '\0') return true;
  }
  return false;
}

int fail(const std::string& message, int code = kExitError) {
  std::cerr << "skytrack track: error: " << message << "\n";
  return code;
}

void warn(const std::string& message) { std::cerr << "skytrack track: warning: " << message << "\n"; }


// The fixture folder: from the source tree this binary was built from, else next to the executable
// (build/<preset>/apps/skytrack/ or an installed bin/), else the working directory.
std::optional<fs::path> find_fixture_dir() {
  std::vector<fs::path> candidates;
#ifdef SKYTRACK_SOURCE_DIR
  candidates.emplace_back(fs::path(SKYTRACK_SOURCE_DIR) / kFixtureDir);
#endif
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    fs::path dir = exe.parent_path();
    for (int up = 0; up < 5 && !dir.empty(); ++up, dir = dir.parent_path()) {
      candidates.emplace_back(dir / kFixtureDir);
      candidates.emplace_back(dir / "share/skytrack" / kFixtureDir);
    }
  }
  candidates.emplace_back(fs::current_path(ec) / kFixtureDir);
  for (const auto& c : candidates)
    if (fs::exists(c / kFixtureVideo, ec) && fs::exists(c / kFixtureGroundtruth, ec)) return c;
  return std::nullopt;
}


// Prints "frame k/N, fps" to stderr about once a second: in place on a terminal, one line otherwise.
class Progress {
 public:
  Progress(bool enabled, std::optional<int> total) : enabled_(enabled), total_(total), tty_(isatty(STDERR_FILENO) != 0) {}
  void update(int done) {
    if (!enabled_ || clock_.elapsed_s() < next_s_) return;
    next_s_ = clock_.elapsed_s() + 1.0;
    const double fps = done / std::max(1e-9, clock_.elapsed_s());
    char buf[128];
    if (total_) {
      std::snprintf(buf, sizeof buf, "frame %d/%d  %.1f fps", done, *total_, fps);
    } else {
      std::snprintf(buf, sizeof buf, "frame %d  %.1f fps", done, fps);
    }
    std::cerr << (tty_ ? "\r" : "") << "skytrack track: " << buf << (tty_ ? "   " : "\n") << std::flush;
    printed_ = true;
  }
  void finish() {
    if (printed_ && tty_) std::cerr << "\n";
  }

 private:
  bool enabled_;
  std::optional<int> total_;
  bool tty_;
  bool printed_ = false;
  double next_s_ = 1.0;
  Stopwatch clock_;
};

std::string fps_text(double frames, double seconds) {
  if (frames <= 0 || seconds <= 0) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f fps", frames / seconds);
  return buf;
}

int run_track(TrackOptions opt) {
  if (logger()->level() > spdlog::level::debug) {
    // Backend chatter while probing a bad file ("moov atom not found", GStreamer warnings) would bury
    // the one clear message below; --log-level debug keeps it. The user's own setting wins.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET, read when FFmpeg is first used
  }

  // --- Command line and defaults (usage errors: exit 2) ---
  std::optional<cv::Rect2d> roi;
  if (!opt.roi.empty()) {
    roi = parse_roi(opt.roi);
    if (!roi) return fail("--roi: expected x,y,w,h in pixels with w and h positive (e.g. 120,30,60,40), got '" + opt.roi + "'", kExitUsage);
  }
  const bool builtin = opt.input.empty();
  if (builtin) {
    const auto dir = find_fixture_dir();
    if (!dir) return fail(std::string("the built-in clip ") + kFixtureDir + "/" + kFixtureVideo +
                          " was not found next to the executable, in the source tree or in the working directory; pass --input");
    opt.input = (*dir / kFixtureVideo).string();
    if (opt.groundtruth.empty()) opt.groundtruth = (*dir / kFixtureGroundtruth).string();
  }
  if (!roi && !opt.select && opt.groundtruth.empty())
    return fail("--input needs the target: --roi x,y,w,h, --select, or --groundtruth FILE (its box on the start frame)", kExitUsage);
  if (opt.select && !has_display())
    return fail("--select needs a display to draw the RoI on, and there is none (DISPLAY and WAYLAND_DISPLAY are unset); pass --roi x,y,w,h instead");
  if (opt.show && !has_display()) {
    warn("--show: no display (DISPLAY and WAYLAND_DISPLAY are unset); running without a window");
    opt.show = false;
  }

  const auto registry = make_tracker_registry();
  if (!registry.contains(opt.tracker)) {
    std::string known;
    for (const auto& name : registry.names()) known += (known.empty() ? "" : ", ") + name;
    return fail("--tracker: unknown tracker '" + opt.tracker + "' (known trackers: " + known +
                    "; `skytrack trackers` describes them)",
                kExitUsage);
  }
  YAML::Node tracker_params;
  if (!opt.tracker_config.empty()) {
    auto node = load_yaml_file(opt.tracker_config);
    if (!node) return fail("--tracker-config: " + node.error().message);
    tracker_params = *node;
    if (tracker_params && !tracker_params.IsNull() && !tracker_params.IsMap())
      return fail("--tracker-config: " + opt.tracker_config + ": expected a YAML map of " + opt.tracker + " parameters");
  }
  auto created = registry.create(opt.tracker, tracker_params);
  if (!created) return fail("tracker " + opt.tracker + ": " + created.error().message);
  std::unique_ptr<vision::Tracker> tracker = std::move(*created);

  std::vector<eval::MaybeBox> groundtruth;
  if (!opt.groundtruth.empty()) {
    const bool json = fs::path(opt.groundtruth).extension() == ".json";
    auto gt = json ? eval::load_antiuav_json_file(opt.groundtruth) : eval::load_box_text_file(opt.groundtruth);
    if (!gt) return fail("--groundtruth: " + gt.error().message);
    groundtruth = std::move(gt->boxes);
    if (static_cast<int>(groundtruth.size()) <= opt.start_frame)
      return fail("--groundtruth: " + opt.groundtruth + " has " + std::to_string(groundtruth.size()) +
                  " boxes, none for the start frame " + std::to_string(opt.start_frame));
    if (!roi && !opt.select) {
      if (!groundtruth[opt.start_frame])
        return fail("--groundtruth: the target is absent on the start frame " + std::to_string(opt.start_frame) + " in " +
                    opt.groundtruth + "; pass --roi or another --start-frame");
      roi = groundtruth[opt.start_frame];
    }
  }

  // --- Input ---
  std::error_code ec;
  auto source_r = fs::is_directory(opt.input, ec) ? io::open_image_folder(opt.input, opt.folder_fps) : io::open_source(opt.input);
  if (!source_r) return fail("--input: " + source_r.error().message);
  std::unique_ptr<io::FrameSource> source = std::move(*source_r);
  const std::optional<int> source_frames = source->frame_count();
  if (source_frames && *source_frames <= 0) return fail("--input: " + source->describe() + " has no frames");
  std::optional<int> planned;  // rows the run will write, when the source length is known
  if (source_frames) {
    if (opt.start_frame >= *source_frames)
      return fail("--start-frame " + std::to_string(opt.start_frame) + ": " + source->describe() + " has only " +
                  std::to_string(*source_frames) + " frames");
    planned = *source_frames - opt.start_frame;
    if (opt.max_frames > 0) planned = std::min(*planned, opt.max_frames);
    if (!groundtruth.empty() && static_cast<int>(groundtruth.size()) < opt.start_frame + *planned)
      return fail("--groundtruth: " + opt.groundtruth + " has " + std::to_string(groundtruth.size()) +
                  " boxes but the run covers frames " + std::to_string(opt.start_frame) + " to " +
                  std::to_string(opt.start_frame + *planned - 1) + " (ground truth shorter than the frames)");
  }

  // --- Output directory: checked before any frame is processed ---
  const fs::path out_dir = opt.output;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir))
    return fail("--output: cannot create directory " + out_dir.string() + (ec ? ": " + ec.message() : ""));
  if (opt.pipeline) {
    if (opt.select) return fail("--select is not available with --pipeline yet; pass --roi or --groundtruth", kExitUsage);
    PipelineTrackInputs in;
    in.source = std::move(source);
    in.tracker = std::move(tracker);
    in.tracker_name = opt.tracker;
    in.roi_px = *roi;
    in.start_frame = opt.start_frame;
    in.max_frames = opt.max_frames;
    in.out_dir = out_dir;
    in.groundtruth = groundtruth;
    in.groundtruth_file = opt.groundtruth;
    in.pipeline_config = opt.pipeline_config;
    in.altitude_m = opt.altitude_m;
    in.camera_pitch_deg = opt.camera_pitch_deg;
    in.hfov_deg = opt.hfov_deg;
    in.fps = opt.folder_fps;
    if (in.source->fps()) in.fps = *in.source->fps();
    in.no_video = opt.no_video;
    in.quiet = opt.quiet;
    return run_track_pipeline(std::move(in));
  }
  const fs::path csv_path = out_dir / "track.csv";
  auto track_log_r = eval::TrackLog::open(csv_path.string());
  if (!track_log_r) return fail("--output: " + track_log_r.error().message);
  eval::TrackLog& track_log = *track_log_r;

  // --- The start frame and the target ---
  auto start_r = eval::read_to_start_frame(*source, opt.start_frame);
  if (!start_r) return fail(start_r.error().message);
  eval::StartFrame& start = *start_r;
  const double fps = source->fps().value_or(opt.folder_fps);
  if (opt.select) {
    const std::string window = "skytrack: drag a box around the target, then press Enter or Space (c cancels)";
    cv::Rect picked;
    try {
      picked = cv::selectROI(window, start.frame.image, true, false);
      cv::destroyWindow(window);
    } catch (const cv::Exception& e) {
      return fail(std::string("--select: cannot open a window (OpenCV built without GUI support?): ") + e.what());
    }
    if (picked.area() <= 0) return fail("--select: no RoI was selected");
    roi = cv::Rect2d(picked);
  }
  const int init_index = start.frame.index;
  if (auto st = eval::validate_roi(start.frame.image, *roi, init_index); !st) return fail(st.error().message);
  if (auto st = tracker->init(start.frame.image, start.frame.t, *roi); !st)
    return fail("tracker " + opt.tracker + " cannot start on frame " + std::to_string(init_index) + ": " + st.error().message);

  std::optional<io::VideoWriter> video;
  if (!opt.no_video) {
    auto w = io::VideoWriter::open((out_dir / "track").string(), start.frame.image.size(), fps);
    if (!w) return fail("--output: " + w.error().message + " (pass --no-video to skip the video)");
    video.emplace(std::move(*w));
  }
  const std::string show_window = "skytrack track (q or Esc stops)";

  // --- Per frame: one CSV row (flushed), one video frame, the live window ---
  std::string run_error;
  bool stopped_by_user = false;
  auto emit = [&](const eval::TrackedRow& r) -> bool {
    if (auto st = track_log.row(r.index, r.time_s, r.output); !st) {
      run_error = st.error().message;
      return false;
    }
    if (!video && !opt.show) return true;
    OverlayInfo info;
    info.frame_index = r.index;
    info.time_s = r.time_s;
    info.tracker = opt.tracker;
    info.output = r.output;
    info.note = r.note;
    if (r.index < static_cast<int>(groundtruth.size())) info.groundtruth_px = groundtruth[static_cast<std::size_t>(r.index)];
    cv::Mat canvas = r.image.clone();
    draw_track_overlay(canvas, info);
    if (video) {
      if (auto st = video->write(canvas); !st) {
        run_error = st.error().message;
        return false;
      }
    }
    if (opt.show) {
      try {
        cv::imshow(show_window, canvas);
        const int key = cv::waitKey(1);
        if (key == 'q' || key == 27) stopped_by_user = true;
      } catch (const cv::Exception& e) {
        warn(std::string("--show: cannot display (") + e.what() + "); continuing without a window");
        opt.show = false;
      }
    }
    return !stopped_by_user;
  };

  StopSignals signals;
  Progress progress(!opt.quiet, planned);
  eval::TrackLoopParams loop;
  loop.max_rows = opt.max_frames;
  loop.fps = fps;
  loop.known_length = source_frames.has_value();
  loop.tracker_name = opt.tracker;
  const eval::TrackLoopStats stats = eval::run_tracker_loop(
      *source, *tracker, std::move(start), *roi, loop, emit,
      [&] {
        progress.update(track_log.rows());
        return StopSignals::received() == 0;
      },
      warn);
  if (run_error.empty()) run_error = stats.error;
  progress.finish();
  const bool interrupted = StopSignals::received() != 0;
  track_log.close();
  if (video) video->close();
  if (opt.show) {
    try {
      cv::destroyWindow(show_window);
    } catch (const cv::Exception&) {
    }
  }

  // --- Summary ---
  // Scored as skytrack bench scores a sequence (eval/metrics.hpp): from the initialisation frame, a
  // lost frame counts as no prediction, absent ground truth stays in the denominator.
  const std::optional<eval::TrackScore> score = eval::score_track(groundtruth, init_index, track_log.predictions());
  if (score && score->covered < track_log.rows())
    warn("ground truth " + opt.groundtruth + " ends " + std::to_string(track_log.rows() - score->covered) +
         " frames before the input; the scores cover the first " + std::to_string(score->covered) + " frames");

  nlohmann::json j = eval::track_summary_json(track_log, score, opt.groundtruth);
  j["input"] = opt.input;
  j["source"] = source->describe();
  j["tracker"] = opt.tracker;
  j["tracker_params"] = opt.tracker_config.empty() ? nlohmann::json(nullptr) : nlohmann::json(opt.tracker_config);
  j["roi"] = {roi->x, roi->y, roi->width, roi->height};
  j["start_frame"] = init_index;
  j["corrupt_frames"] = stats.corrupt_frames;
  j["tracker_fps"] = stats.tracker_s > 0 && stats.updates > 0 ? nlohmann::json(stats.updates / stats.tracker_s) : nlohmann::json(nullptr);
  j["end_to_end_fps"] = stats.loop_s > 0 ? nlohmann::json(track_log.rows() / stats.loop_s) : nlohmann::json(nullptr);
  j["source_fps"] = fps;
  j["video"] = video ? nlohmann::json(video->path()) : nlohmann::json(nullptr);
  j["video_codec"] = video ? nlohmann::json(video->fourcc()) : nlohmann::json(nullptr);
  j["interrupted"] = interrupted;
  j["stopped_by_user"] = stopped_by_user;
  j["error"] = run_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(run_error);
  const fs::path summary_path = out_dir / "summary.json";
  if (auto st = io::write_file_atomic(summary_path.string(), j.dump(2) + "\n"); !st)
    run_error += (run_error.empty() ? "" : "; ") + st.error().message;

  std::cout << "skytrack track: " << opt.tracker << " on " << source->describe() << "\n";
  std::cout << "  frames " << track_log.rows() << " (from frame " << init_index << "): tracking " << track_log.tracking()
            << ", uncertain " << track_log.uncertain() << ", lost " << track_log.lost() << ", corrupt " << stats.corrupt_frames.size()
            << "\n";
  std::cout << "  speed: tracker " << fps_text(stats.updates, stats.tracker_s) << ", end-to-end "
            << fps_text(track_log.rows(), stats.loop_s) << "\n";
  if (score) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  vs ground truth (%d frames): mean IoU %.3f, success AUC %.3f, precision@20px %.3f\n",
                  score->metrics.frames, score->metrics.mean_iou, score->metrics.auc, score->metrics.precision_20px);
    std::cout << buf;
  }
  std::cout << "  wrote " << csv_path.string();
  if (video) std::cout << ", " << video->path() << " (" << video->fourcc() << ")";
  std::cout << ", " << summary_path.string() << "\n";
  if (stopped_by_user) std::cout << "  stopped by the user\n";

  if (!run_error.empty()) return fail(run_error + " (the outputs hold every frame up to there)");
  if (interrupted) {
    std::cerr << "skytrack track: interrupted; the outputs hold every frame up to there\n";
    return kExitInterrupted;
  }
  return kExitOk;
}

}  // namespace

void add_track_command(CLI::App& app, CommandRun& run) {
  auto opt = std::make_shared<TrackOptions>();  // shared by the option bindings and the run closure
  auto* cmd = app.add_subcommand(
      "track", "Track one target in a video, image folder, camera or stream; write video, CSV, summary");
  cmd->add_option("-i,--input", opt->input, "Video file, image folder, camera index or stream URL (default: built-in clip)");
  auto* roi = cmd->add_option("-r,--roi", opt->roi, "Target box on the start frame: x,y,w,h in pixels, top-left origin");
  auto* sel = cmd->add_flag("--select", opt->select, "Draw the target box with the mouse on the start frame (needs a display)");
  roi->excludes(sel);
  cmd->add_option("-t,--tracker", opt->tracker, "Tracker name (`skytrack trackers` lists them)")->capture_default_str();
  cmd->add_option("--tracker-config", opt->tracker_config, "YAML file: a map of parameters for the tracker");
  cmd->add_option("-o,--output", opt->output, "Output directory (created if needed)")->capture_default_str();
  cmd->add_option("--groundtruth", opt->groundtruth, "groundtruth_rect.txt to score against (gives the RoI if no --roi)");
  cmd->add_option("--start-frame", opt->start_frame, "Initialise on this 0-based input frame")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-frames", opt->max_frames, "Stop after this many frames (0: all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--fps", opt->folder_fps, "Frame rate of an image-folder input (videos use their own)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--no-video", opt->no_video, "Write no annotated video (CSV and summary only)");
  cmd->add_flag("--show", opt->show, "Show the annotated frames live (needs a display; q or Esc stops)");
  cmd->add_flag("-q,--quiet", opt->quiet, "No progress on stderr");
  cmd->add_flag("--pipeline", opt->pipeline,
                "Run the whole onboard pipeline (tracker, geolocation, IMM-EKF, gimbal and following outputs) with no "
                "vehicle; also writes pipeline_frames.csv and pipeline_control.csv");
  cmd->add_option("--pipeline-config", opt->pipeline_config, "--pipeline: YAML of pipeline parameters")
      ->check(CLI::ExistingFile);
  cmd->add_option("--altitude", opt->altitude_m, "--pipeline: the camera's height above the ground, m")
      ->check(CLI::Range(0.1, 1e4))
      ->capture_default_str();
  cmd->add_option("--camera-pitch", opt->camera_pitch_deg, "--pipeline: the camera's tilt, deg (-90: straight down)")
      ->check(CLI::Range(-90.0, 30.0))
      ->capture_default_str();
  cmd->add_option("--hfov", opt->hfov_deg, "--pipeline: the camera's horizontal field of view, deg")
      ->check(CLI::Range(1.0, 179.0))
      ->capture_default_str();
  cmd->footer(
      "With no --input, tracks the drone in the built-in CC0 Halmstad clip\n"
      "(" + std::string(kFixtureDir) + ") from its ground-truth box, and scores the run against it.\n"
      "--input: a video file; a folder of images (jpg, png, ...; or its img/ sub-folder), read in name\n"
      "  order at --fps; a camera index (0, 1, ...); a stream URL (rtsp://, http://, ...).\n"
      "--roi x,y,w,h: the target on the start frame; or --select to draw it, or --groundtruth to take it\n"
      "  from the ground truth. --tracker-config: a YAML map of parameters for --tracker.\n"
      "Outputs in --output:\n"
      "  track.mp4 (mp4v; track.avi with MJPG where mp4v is unavailable): box coloured by status\n"
      "    (green tracking, amber uncertain, red dashed lost), confidence, frame number\n"
      "  track.csv: frame,time_s,x,y,w,h,confidence,status, one row per frame from the start frame;\n"
      "    box in pixels, top-left origin; status tracking, uncertain or lost; a frame that cannot be\n"
      "    decoded is reported and gets a lost row at the last box\n"
      "  summary.json: counts, tracker-only and end-to-end fps, scores against --groundtruth\n"
      "Exit status: 0 done, 1 bad input or I/O error, 2 bad command line, 130 interrupted (outputs kept)\n"
      "Examples:\n"
      "  skytrack track\n"
      "  skytrack track -i flight.mp4 --roi 310,200,48,32 -t opencv-csrt -o out/flight\n"
      "  skytrack track -i seq/img --groundtruth seq/groundtruth_rect.txt --no-video");
  cmd->callback([&run, opt] {
    run = [opt] { return run_track(*opt); };
  });
}

}  // namespace skytrack::app

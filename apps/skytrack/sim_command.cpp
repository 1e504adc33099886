// skytrack sim: the seed-000 tracking-and-following system in the closed-loop simulator. Runs a scenario
// (the built-in default or a YAML file) for one or more seeds and writes, per run, the time series
// (control.csv, frames.csv), summary.json, the onboard video with the tracker's box and the mode, and the
// plots of seed 000's figures (scripts/sim_plots.py); over several runs, the mean, minimum and maximum of
// every metric. --distance-error-map writes the Fig. 8 map instead.
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "overlay.hpp"
#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/closed_loop/report.hpp"
#include "skytrack/closed_loop/suite.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/estimation/geolocation.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/video_writer.hpp"
#include "skytrack/sim/scenario.hpp"
#include "skytrack/sitl/sitl.hpp"
#include "skytrack/onboard/live_camera.hpp"
#include "skytrack/autopilot/mavlink_vehicle.hpp"
#include "stop_signals.hpp"
#include "video_sources.hpp"

namespace fs = std::filesystem;

namespace skytrack::app {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

struct SimOptions {
  std::string scenario;         // YAML file; empty: the built-in default scenario
  std::string controller = "lyapunov";
  std::optional<uint64_t> seed; // default: the scenario's
  int runs = 1;
  std::string tracker = "kcf-onboard";
  std::string tracker_config;   // YAML map of tracker parameters
  std::string config;           // YAML ClosedLoopParams (pipeline, nav, evaluation)
  double duration_s = 0.0;      // > 0: overrides the scenario's duration
  std::string output = "out/sim";
  bool no_video = false;
  bool video_all = false;
  bool no_plots = false;
  bool no_render = false;       // no images (only with --tracker truth): the control loop alone, fast
  bool quiet = false;
  bool distance_error_map = false;
  int map_samples = 400;
  int threads = 1;              // OpenCV worker threads (1: the loop on one core, plus the renderer's thread)
  // --suite [MANIFEST]: every scenario x seed of a suite manifest, one table.
  bool suite = false;
  std::string suite_manifest;   // empty: modules/sim/scenarios/suite.yaml of the source tree
  std::string suite_filter;     // regex on the entry names
  int seeds_per_scenario = 0;   // > 0: the first N seeds of each seed set
  bool seed_given = false, runs_given = false, scenario_given = false, video_given = false;
  // --mavlink URL: the simulator in real time as a MAVLink vehicle (sitl/sitl.hpp).
  std::string mavlink;
  std::string video_out;        // udp://HOST:PORT: the rendered camera as H.264 over RTP
  std::string autopilot = "px4";
  double real_time_factor = 1.0;
  std::string companion_log;    // a companion's output folder to join to the truth at the end
  bool no_operator = false;
};

// ---------------------------------------------------------------------------------------------------
// Progress on stderr, about once a second: in place on a terminal, one line otherwise.

class Progress {
 public:
  Progress(bool enabled, int runs) : enabled_(enabled), runs_(runs), tty_(isatty(STDERR_FILENO) != 0) {}
  void start_run(int run, uint64_t seed) {
    run_ = run;
    seed_ = seed;
    clock_.restart();
    next_s_ = 1.0;
  }
  void update(double t_s, double duration_s) {
    if (!enabled_ || clock_.elapsed_s() < next_s_) return;
    next_s_ = clock_.elapsed_s() + (tty_ ? 0.5 : 5.0);
    char buf[160];
    std::snprintf(buf, sizeof buf, "run %d/%d (seed %llu): %5.1f / %.0f s simulated, %.1fx real time", run_ + 1, runs_,
                  static_cast<unsigned long long>(seed_), t_s, duration_s, t_s / std::max(1e-9, clock_.elapsed_s()));
    std::cerr << (tty_ ? "\r" : "") << "skytrack sim: " << buf << (tty_ ? "\033[K" : "\n") << std::flush;
    printed_ = true;
  }
  void end_run() {
    if (printed_ && tty_) std::cerr << "\r\033[K" << std::flush;
    printed_ = false;
  }

 private:
  bool enabled_;
  int runs_;
  bool tty_;
  bool printed_ = false;
  int run_ = 0;
  uint64_t seed_ = 0;
  double next_s_ = 1.0;
  Stopwatch clock_;
};

std::string format_number(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Annotated onboard frame: the tracker's box (status colours), the truth box thin, the mode and distances.
void draw_frame(cv::Mat& image, const sim::SimFrame& f, const pipeline::FrameOutput* out, control::TrackingMode mode,
                const closed_loop::FrameRecord& rec, const std::string& tracker) {
  OverlayInfo info;
  info.frame_index = static_cast<int>(f.index);
  info.time_s = f.t_capture.seconds();
  info.tracker = tracker;
  if (rec.truth_box_px.area() > 0) info.groundtruth_px = rec.truth_box_px;
  if (out) {
    info.output = out->track;
    info.note = std::string("mode ") + control::to_string(mode) + (out->phase == pipeline::TrackPhase::kLost ? ", re-detecting" : "");
    if (out->phase == pipeline::TrackPhase::kLost && out->lost_stage != control::LostStage::kNone)
      info.note += std::string(" (") + control::to_string(out->lost_stage) + ")";
    if (out->false_lock.fired) info.note += std::string(", FALSE LOCK: ") + pipeline::to_string(out->false_lock.reason);
    if (out->relative) info.note += ", d " + format_number("%.1f", out->relative->distance_m) + " m";
  } else {
    info.output.status = vision::TrackStatus::kLost;
    info.output.box_px = cv::Rect2d();
    info.note = "waiting for the target selection";
  }
  draw_track_overlay(image, info);
  if (out && out->phase == pipeline::TrackPhase::kTracking) {
    // Where the gimbal's forecast (eq. 5) puts the target: a small cross.
    const cv::Point c(static_cast<int>(std::lround(out->gimbal.forecast_uv_px.x())),
                      static_cast<int>(std::lround(out->gimbal.forecast_uv_px.y())));
    cv::drawMarker(image, c, cv::Scalar(255, 255, 0), cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
  }
}

Result<sim::Scenario> load_scenario(const SimOptions& o) {
  sim::Scenario sc;
  if (!o.scenario.empty()) {
    auto loaded = sim::load_scenario(o.scenario);
    if (!loaded) return loaded.error();
    sc = *loaded;
  }
  if (o.duration_s > 0) sc.duration_s = o.duration_s;
  if (o.no_render) sc.camera.render = false;
  return sc;
}

int run_distance_error_map(const SimOptions& o) {
  auto sc = load_scenario(o);
  if (!sc) {
    std::cerr << "skytrack sim: " << sc.error().message << "\n";
    return kExitUsage;
  }
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack sim: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  const PinholeCamera camera =
      PinholeCamera::from_hfov(sc->camera.width_px, sc->camera.height_px, deg_to_rad(sc->camera.hfov_deg));
  // Seed 000 Fig. 8's ranges: pitch 20-70 deg from the vertical, yaw -60-60 deg.
  std::vector<double> pitch_deg, yaw_deg, pitch_rad, yaw_rad;
  for (double p = 20.0; p <= 70.0 + 1e-9; p += 2.5) pitch_deg.push_back(p);
  for (double y = -60.0; y <= 60.0 + 1e-9; y += 5.0) yaw_deg.push_back(y);
  for (double p : pitch_deg) pitch_rad.push_back(deg_to_rad(p));
  for (double y : yaw_deg) yaw_rad.push_back(deg_to_rad(y));
  estimation::DistanceErrorCase base;
  base.altitude_m = sc->vehicle.initial.altitude_m;
  const estimation::GeolocationNoise noise;
  const uint64_t seed = o.seed.value_or(static_cast<uint64_t>(sc->seed));
  auto cells = estimation::distance_error_map(camera, camera, pitch_rad, yaw_rad, base, noise, o.map_samples, seed);
  if (!cells) {
    std::cerr << "skytrack sim: " << cells.error().message << "\n";
    return kExitError;
  }
  const fs::path csv = fs::path(o.output) / "distance_error_map.csv";
  {
    std::ofstream f(csv);
    f << "pitch_deg,yaw_deg,true_distance_m,mean_relative,rms_relative,mean_abs_relative,linearized_rms_relative,samples\n";
    for (const auto& c : *cells)
      f << std::setprecision(6) << rad_to_deg(c.off_nadir_rad) << ',' << rad_to_deg(c.gimbal_yaw_rad) << ','
        << c.stats.true_distance_m << ',' << c.stats.mean_relative << ',' << c.stats.rms_relative << ','
        << c.stats.mean_abs_relative << ',' << c.stats.linearized_rms_relative << ',' << c.stats.samples << '\n';
    if (!f) {
      std::cerr << "skytrack sim: cannot write " << csv << "\n";
      return kExitError;
    }
  }
  double lo = 1e9, hi = 0;
  for (const auto& c : *cells) {
    lo = std::min(lo, c.stats.mean_abs_relative);
    hi = std::max(hi, c.stats.mean_abs_relative);
  }
  std::cout << "distance-estimation error map (seed 000 Fig. 8), altitude " << base.altitude_m << " m, "
            << o.map_samples << " samples per cell: mean |delta_d| from " << format_number("%.1f", 100 * lo) << " % to "
            << format_number("%.1f", 100 * hi) << " %\n  " << csv.string() << "\n";
  if (!o.no_plots) {
    const fs::path png = fs::path(o.output) / "distance_error_map.png";
    if (auto st = closed_loop::run_sim_plots({"error-map", csv.string(), png.string()},
                                             (fs::path(o.output) / "plot.log").string(), SKYTRACK_SOURCE_DIR);
        !st)
      std::cerr << "skytrack sim: " << st.error().message << "\n";
    else
      std::cout << "  " << png.string() << "\n";
  }
  return kExitOk;
}

// skytrack sim --suite: every scenario x seed of a manifest (closed_loop/suite.hpp), no video and no plots
// per run; writes suite.md, suite.csv, suite.json (rewritten after every run, so a stopped suite keeps what
// it finished), suite.png, and each run's files under runs/<scenario>/<seeds>_seed_<n>/.
// What --config, --controller, --tracker and --tracker-config give every run (a single run and the suite
// alike); nullopt with the message printed when one of them is wrong.
struct RunSetup {
  closed_loop::ClosedLoopParams params;
  vision::TrackerRegistry registry;
  YAML::Node tracker_params;
};

std::optional<RunSetup> load_run_setup(const SimOptions& o) {
  RunSetup r{closed_loop::ClosedLoopParams{}, make_tracker_registry(), YAML::Node()};
  if (!o.config.empty()) {
    auto p = load_params_file<closed_loop::ClosedLoopParams>(o.config);
    if (!p) {
      std::cerr << "skytrack sim: --config: " << p.error().message << "\n";
      return std::nullopt;
    }
    r.params = *p;
  }
  r.params.pipeline.follower.law = o.controller == "pid" ? control::FollowingLaw::kPid : control::FollowingLaw::kLyapunov;
  if (o.tracker != "truth" && !r.registry.contains(o.tracker)) {
    std::string known;
    for (const auto& n : r.registry.names()) known += (known.empty() ? "" : ", ") + n;
    std::cerr << "skytrack sim: --tracker: unknown tracker '" << o.tracker << "' (known: truth, " << known << ")\n";
    return std::nullopt;
  }
  if (!o.tracker_config.empty()) {
    auto node = load_yaml_file(o.tracker_config);
    if (!node) {
      std::cerr << "skytrack sim: --tracker-config: " << node.error().message << "\n";
      return std::nullopt;
    }
    r.tracker_params = *node;
  }
  return r;
}

int run_suite_command(const SimOptions& o) {
  cv::setNumThreads(o.threads);
  if (o.scenario_given || o.seed_given || o.runs_given || o.video_given || o.distance_error_map) {
    std::cerr << "skytrack sim: --suite runs the manifest's scenarios and seeds: --scenario, --seed, --runs, "
                 "--video-all and --distance-error-map do not apply (use --suite-filter and --seeds-per-scenario)\n";
    return kExitUsage;
  }
  const std::string manifest_path =
      o.suite_manifest.empty() ? std::string(SKYTRACK_SOURCE_DIR) + "/modules/sim/scenarios/suite.yaml" : o.suite_manifest;
  auto manifest = closed_loop::load_suite_manifest(manifest_path);
  if (!manifest) {
    std::cerr << "skytrack sim: --suite: " << manifest.error().message << "\n";
    return kExitUsage;
  }
  auto plan = closed_loop::plan_suite(*manifest, {o.suite_filter, o.seeds_per_scenario});
  if (!plan) {
    std::cerr << "skytrack sim: " << plan.error().message << "\n";
    return kExitUsage;
  }
  auto setup = load_run_setup(o);
  if (!setup) return kExitUsage;
  const auto& registry = setup->registry;
  const YAML::Node& tracker_params = setup->tracker_params;
  closed_loop::SuiteRunConfig cfg;
  cfg.params = setup->params;
  cfg.controller = o.controller;
  cfg.tracker = o.tracker;
  cfg.duration_s = o.duration_s;
  cfg.no_render = o.no_render;
  cfg.make_tracker = [&]() -> Result<closed_loop::TrackerChoice> {
    if (o.tracker == "truth") return closed_loop::TrackerChoice::truth();
    auto made = registry.create(o.tracker, tracker_params);
    if (!made) return made.error();
    return closed_loop::TrackerChoice::of(std::move(*made));
  };
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack sim: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  const std::string command = [&] {
    std::string c = "skytrack sim --suite " + manifest_path + " --controller " + o.controller + " --tracker " + o.tracker;
    if (!o.suite_filter.empty()) c += " --suite-filter '" + o.suite_filter + "'";
    if (o.seeds_per_scenario > 0) c += " --seeds-per-scenario " + std::to_string(o.seeds_per_scenario);
    if (o.duration_s > 0) c += " --duration " + format_number("%g", o.duration_s);
    if (o.no_render) c += " --no-render";
    if (!o.config.empty()) c += " --config " + o.config;
    if (!o.tracker_config.empty()) c += " --tracker-config " + o.tracker_config;
    return c + " --output " + o.output;
  }();
  const nlohmann::json meta = {{"command", command}, {"tracker", o.tracker}, {"controller", o.controller},
                               {"duration_override_s", o.duration_s}, {"planned_runs", plan->size()}};
  const std::string title = "skytrack sim --suite " + (manifest->name.empty() ? manifest_path : manifest->name) + ", tracker " +
                            o.tracker + ", controller " + o.controller;
  const std::string header = "Suite `" + manifest->name + "` (" + manifest_path + "), tracker `" + o.tracker + "`, controller `" +
                             o.controller + "`.\n\nCommand: `" + command + "`";
  std::vector<std::string> write_errors;
  auto write_tables = [&](const std::vector<closed_loop::SuiteRunOutcome>& outcomes, bool with_plot) {
    const closed_loop::SuiteTable table = closed_loop::suite_table(*manifest, *plan, outcomes);
    std::vector<std::pair<std::string, std::string>> files = {
        {"suite.md", closed_loop::suite_markdown(table, header)},
        {"suite.csv", closed_loop::suite_csv(table)},
        {"suite.json", closed_loop::suite_json(table, outcomes, *manifest, meta).dump(2) + "\n"}};
    if (with_plot) {
      auto png = closed_loop::suite_plot_png(table, title);
      if (png) files.emplace_back("suite.png", std::move(*png));
      else write_errors.push_back(png.error().message);
    }
    for (const auto& [name, text] : files)
      if (auto st = io::write_file_atomic((fs::path(o.output) / name).string(), text); !st) write_errors.push_back(st.error().message);
    return table;
  };
  Progress progress(!o.quiet, static_cast<int>(plan->size()));
  closed_loop::SuiteHooks hooks;
  hooks.on_start = [&](const closed_loop::SuiteRunSpec& s, std::size_t k, std::size_t total) {
    if (!o.quiet)
      std::cerr << "skytrack sim: suite run " << k + 1 << "/" << total << ": " << manifest->entries[s.entry].name << " ("
                << closed_loop::to_string(s.set) << " seeds), seed " << s.seed << "\n";
    progress.start_run(static_cast<int>(k), s.seed);
  };
  hooks.on_progress = [&](double t, double d) { progress.update(t, d); };
  hooks.on_result = [&](const closed_loop::SuiteRunSpec& s, const closed_loop::RunResult& r, const sim::Scenario& sc) -> Status {
    progress.end_run();
    const fs::path dir = fs::path(o.output) / "runs" / manifest->entries[s.entry].name /
                         (std::string(closed_loop::to_string(s.set)) + "_seed_" + std::to_string(s.seed));
    std::error_code e;
    fs::create_directories(dir, e);
    if (e) return make_error(ErrorCode::kIoError, "cannot create " + dir.string() + ": " + e.message());
    auto j = closed_loop::write_run(dir, r, sc, o.controller, o.tracker);
    if (!j) return j.error();
    if (!o.quiet) std::cerr << "skytrack sim: " << closed_loop::human_summary(r) << std::flush;
    return ok_status();
  };
  hooks.on_done = [&](const std::vector<closed_loop::SuiteRunOutcome>& outcomes) {
    progress.end_run();
    const auto& last = outcomes.back();
    if (!last.ok) std::cerr << "skytrack sim: seed " << last.spec.seed << " failed: " << last.error << "\n";
    write_tables(outcomes, false);
  };
  const auto outcomes = closed_loop::run_suite(*manifest, *plan, cfg, hooks);
  write_tables(outcomes, true);
  std::ifstream md(fs::path(o.output) / "suite.md");
  std::cout << md.rdbuf();
  for (const auto& e : write_errors) std::cerr << "skytrack sim: " << e << "\n";
  std::cout << "outputs in " << o.output << "\n";
  int failed = 0;
  for (const auto& r : outcomes) failed += r.ok ? 0 : 1;
  if (failed > 0) std::cerr << "skytrack sim: " << failed << " of " << outcomes.size() << " suite runs failed (see suite.md)\n";
  return write_errors.empty() ? kExitOk : kExitError;
}

// skytrack sim --mavlink URL: the scenario in real time as a PX4- or ArduCopter-like vehicle on URL, its
// camera as H.264 RTP on --video-out, a simulated ground station selecting the target; writes the truth
// (sitl_frames.csv, sitl_control.csv), companion.yaml (the set-up `skytrack follow --config` needs for this
// simulated hardware) and summary.json, joined to the companion's log when --companion-log names it.
int run_sitl(const SimOptions& o) {
  if (o.runs_given || o.suite || o.distance_error_map) {
    std::cerr << "skytrack sim: --mavlink runs one real-time flight: --runs, --suite and --distance-error-map do not apply\n";
    return kExitUsage;
  }
  cv::setNumThreads(o.threads);
  auto sc = load_scenario(o);
  if (!sc) {
    std::cerr << "skytrack sim: --scenario: " << sc.error().message << "\n";
    return kExitUsage;
  }
  auto setup = load_run_setup(o);
  if (!setup) return kExitUsage;
  auto url = mavlink::parse_connection_url(o.mavlink);
  if (!url) {
    std::cerr << "skytrack sim: --mavlink: " << url.error().message << "\n";
    return kExitUsage;
  }
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack sim: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  const uint64_t seed = o.seed.value_or(static_cast<uint64_t>(sc->seed));
  // What the companion needs to know of this simulated hardware.
  const sitl::CompanionProfile profile = sitl::companion_profile(*sc, setup->params);
  {
    YAML::Node y;
    y["pipeline"] = dump_params(profile.params.pipeline);
    y["nav"] = dump_params(profile.params.nav);
    onboard::RunnerParams runner;
    runner.control_hz = sc->rates.control_hz;
    y["runner"] = dump_params(runner);
    autopilot::MavlinkVehicleParams v;
    const onboard::VehicleInfo info = closed_loop::vehicle_info(*sc);
    v.max_speed_m_s = info.max_speed_m_s;
    v.max_yaw_rate_deg_s = info.max_yaw_rate_deg_s;
    v.hold_altitude_m = info.hold_altitude_m;
    v.max_distance_m = 1000.0;  // the scenario's ground is bigger than a real field's fence
    y["vehicle"] = dump_params(v);
    onboard::LiveCameraParams cam;
    cam.latency_s = profile.latency_s;
    cam.hfov_deg = profile.hfov_deg;
    y["camera"] = dump_params(cam);
    y["mount"] = dump_params(profile.mount);
    YAML::Emitter e;
    e << y;
    if (auto st = io::write_file_atomic((fs::path(o.output) / "companion.yaml").string(),
                                        std::string("# skytrack follow --config for scenario '") + sc->name + "'\n" + e.c_str() + "\n");
        !st) {
      std::cerr << "skytrack sim: " << st.error().message << "\n";
      return kExitError;
    }
  }
  auto transport = mavlink::open_transport(*url);
  if (!transport) {
    std::cerr << "skytrack sim: --mavlink " << o.mavlink << ": " << transport.error().message << "\n";
    return kExitError;
  }
  sitl::FrameSink sink;
  std::unique_ptr<VideoSink> video;
  if (!o.video_out.empty()) {
    auto v = open_video_sink(o.video_out, sc->camera.width_px, sc->camera.height_px, sc->rates.video_hz);
    if (!v) {
      std::cerr << "skytrack sim: --video-out " << o.video_out << ": " << v.error().message << "\n";
      return kExitError;
    }
    video = std::move(*v);
    sink = [&video](const cv::Mat& image, Timestamp t) { return video->send(image, t); };
  }
  sitl::SitlParams p;
  p.emulator.personality = o.autopilot == "ardupilot" ? autopilot::Autopilot::kArduPilot : autopilot::Autopilot::kPx4;
  p.real_time_factor = o.real_time_factor;
  p.operator_selects = !o.no_operator;
  p.selection.visible_fraction = setup->params.select_visible_fraction;
  p.selection.margin_px = setup->params.select_margin_px;
  p.selection.min_side_px = setup->params.select_min_side_px;
  auto session = sitl::SitlSession::create(*sc, seed, p, std::move(*transport), sink);
  if (!session) {
    std::cerr << "skytrack sim: " << session.error().message << "\n";
    return kExitError;
  }
  const StopSignals signals;
  if (!o.quiet)
    std::cerr << "skytrack sim: scenario '" << sc->name << "', seed " << seed << ", as a "
              << (o.autopilot == "ardupilot" ? "ArduCopter" : "PX4") << " vehicle on " << o.mavlink
              << (o.video_out.empty() ? "" : ", video on " + o.video_out) << "; companion set-up in "
              << (fs::path(o.output) / "companion.yaml").string() << "\n";
  const bool tty = isatty(STDERR_FILENO) != 0;
  sitl::SitlHooks hooks;
  hooks.on_progress = [&](double t, double d, const sitl::SitlStats& s) {
    if (o.quiet) return;
    char buf[240];
    std::snprintf(buf, sizeof buf, "%5.1f / %.0f s, %s%s, companion %s, %lld frames sent, selection %s, lag %.0f ms", t, d,
                  s.final_mode.c_str(), s.armed ? " armed" : "", s.companion_heard ? "heard" : "not heard",
                  static_cast<long long>(s.frames_sent), s.selection_acked ? "acknowledged" : s.selection_sent ? "sent" : "not yet",
                  1e3 * s.max_lag_s);
    std::cerr << (tty ? "\r" : "") << "skytrack sim: " << buf << (tty ? "\033[K" : "\n") << std::flush;
  };
  auto result = (*session)->run([] { return StopSignals::received() != 0; }, hooks);
  if (!o.quiet && tty) std::cerr << "\r\033[K";
  const sitl::SitlResult& r = result ? *result : (*session)->partial();
  if (auto st = sitl::write_sitl_result(o.output, r); !st) std::cerr << "skytrack sim: " << st.error().message << "\n";
  nlohmann::json j;
  j["scenario"] = sc->name;
  j["seed"] = seed;
  j["mode"] = "mavlink";
  j["autopilot"] = o.autopilot;
  j["mavlink"] = o.mavlink;
  j["video_out"] = o.video_out;
  const auto& s = r.stats;
  j["sitl"] = {{"duration_s", s.duration_s},   {"wall_s", s.wall_s},
               {"frames_sent", s.frames_sent}, {"mavlink_rx", s.frames_rx},
               {"mavlink_tx", s.frames_tx},    {"late_steps", s.late_steps},
               {"max_lag_s", s.max_lag_s},     {"failsafes", s.failsafes},
               {"final_mode", s.final_mode},   {"armed", s.armed},
               {"companion_heard", s.companion_heard}, {"last_companion_rx_s", s.last_companion_rx_s},
               {"selection_acked", s.selection_acked}, {"selection_t_s", s.selection_t_s}};
  // Truth-only figures: in view and the following distance need no companion log.
  std::vector<closed_loop::FrameRecord> frames;
  for (const auto& f : r.frames) frames.push_back(f.record);
  const closed_loop::RunMetrics truth_only = closed_loop::compute_metrics(frames, r.control, setup->params.evaluation);
  j["truth"] = {{"target_in_view_fraction", truth_only.target_in_view_fraction},
                {"following_distance_rmse_m", truth_only.following_distance_rmse_m},
                {"mean_distance_m", truth_only.mean_distance_m},
                {"occlusions", truth_only.occlusions}};
  if (!o.companion_log.empty()) {
    const fs::path log = fs::path(o.companion_log) / "pipeline_frames.csv";
    auto joined = sitl::evaluate_two_process(r, log.string(), profile.latency_s, setup->params.evaluation,
                                             PinholeCamera::from_hfov(sc->camera.width_px, sc->camera.height_px,
                                                                      deg_to_rad(sc->camera.hfov_deg)));
    if (joined) {
      j["two_process"] = closed_loop::metrics_json(joined->metrics);
      j["two_process"]["companion_frames"] = joined->companion_frames;
      j["two_process"]["matched_frames"] = joined->matched;
      j["two_process"]["scored_until_s"] = joined->t_end_s;
    } else {
      j["two_process_error"] = joined.error().message;
      std::cerr << "skytrack sim: --companion-log: " << joined.error().message << "\n";
    }
  }
  if (video) j["video"] = video->stats_json();
  if (!result) j["error"] = result.error().message;
  if (auto st = io::write_file_atomic((fs::path(o.output) / "summary.json").string(), j.dump(2) + "\n"); !st)
    std::cerr << "skytrack sim: " << st.error().message << "\n";
  if (!result) {
    std::cerr << "skytrack sim: " << result.error().message << "\n";
    return kExitError;
  }
  std::cout << "skytrack sim --mavlink: " << format_number("%.1f", s.duration_s) << " s flown, final mode " << s.final_mode
            << ", " << s.failsafes << " failsafe(s); target in view " << format_number("%.3f", truth_only.target_in_view_fraction)
            << ", following RMSE " << format_number("%.2f", truth_only.following_distance_rmse_m) << " m\n";
  if (j.contains("two_process"))
    std::cout << "  two-process: frames tracked " << format_number("%.3f", j["two_process"]["frames_tracked_fraction"].get<double>())
              << ", occlusions re-acquired " << j["two_process"]["reacquired_occlusions"] << "/" << j["two_process"]["occlusions"] << "\n";
  std::cout << "outputs in " << o.output << "\n";
  return kExitOk;
}

int run_sim(const SimOptions& o) {
  if (!o.mavlink.empty()) return run_sitl(o);
  if (o.suite) return run_suite_command(o);
  if (o.distance_error_map) return run_distance_error_map(o);
  cv::setNumThreads(o.threads);
  auto sc = load_scenario(o);
  if (!sc) {
    std::cerr << "skytrack sim: --scenario: " << sc.error().message << "\n";
    return kExitUsage;
  }
  auto setup = load_run_setup(o);
  if (!setup) return kExitUsage;
  const closed_loop::ClosedLoopParams& params = setup->params;
  const auto& registry = setup->registry;
  const YAML::Node& tracker_params = setup->tracker_params;
  const bool truth_tracker = o.tracker == "truth";
  // (No adaptation to the video rate: a tracker turns its intervals in seconds into frames itself.)
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack sim: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  if (auto st = io::write_file_atomic((fs::path(o.output) / "scenario.yaml").string(), sim::dump_scenario(*sc)); !st) {
    std::cerr << "skytrack sim: " << st.error().message << "\n";
    return kExitError;
  }

  const uint64_t first_seed = o.seed.value_or(static_cast<uint64_t>(sc->seed));
  const std::string controller = o.controller;
  Progress progress(!o.quiet, o.runs);
  std::vector<nlohmann::json> run_jsons;
  std::vector<std::string> plot_errors;
  std::string human;
  for (int i = 0; i < o.runs; ++i) {
    const uint64_t seed = first_seed + static_cast<uint64_t>(i);
    const fs::path dir = o.runs == 1 ? fs::path(o.output) : fs::path(o.output) / ("seed_" + std::to_string(seed));
    fs::create_directories(dir, ec);
    closed_loop::TrackerChoice tracker;
    if (truth_tracker) {
      tracker = closed_loop::TrackerChoice::truth();
    } else {
      auto made = registry.create(o.tracker, tracker_params);
      if (!made) {
        std::cerr << "skytrack sim: --tracker " << o.tracker << ": " << made.error().message << "\n";
        return kExitUsage;
      }
      tracker = closed_loop::TrackerChoice::of(std::move(*made));
    }
    // The onboard video: first run only unless --video-all.
    std::optional<io::VideoWriter> video;
    std::string video_error;
    if (!o.no_video && sc->camera.render && (i == 0 || o.video_all)) {
      auto w = io::VideoWriter::open((dir / "onboard").string(), cv::Size(sc->camera.width_px, sc->camera.height_px),
                                     sc->rates.video_hz);
      if (w)
        video.emplace(std::move(*w));
      else
        video_error = w.error().message;
    }
    closed_loop::RunHooks hooks;
    cv::Mat canvas;
    if (video) {
      hooks.on_frame = [&](const sim::SimFrame& f, const pipeline::FrameOutput* out, control::TrackingMode mode,
                           const closed_loop::FrameRecord& rec) {
        if (!video || !video->is_open()) return;
        f.image_bgr.copyTo(canvas);
        draw_frame(canvas, f, out, mode, rec, o.tracker);
        if (auto st = video->write(canvas); !st) {
          video_error = st.error().message;
          video->close();
        }
      };
    }
    hooks.on_progress = [&](double t, double d) { progress.update(t, d); };
    progress.start_run(i, seed);
    auto result = closed_loop::run_closed_loop(*sc, seed, params, tracker, hooks);
    progress.end_run();
    if (video) video->close();
    if (!result) {
      std::cerr << "skytrack sim: seed " << seed << ": " << result.error().message << "\n";
      return result.error().code == ErrorCode::kInvalidArgument ? kExitUsage : kExitError;
    }
    const closed_loop::RunResult& r = *result;
    nlohmann::json extra = nlohmann::json::object();
    if (video) extra["video"] = fs::path(video->path()).filename().string();
    if (!video_error.empty()) extra["video_error"] = video_error;
    auto j = closed_loop::write_run(dir, r, *sc, controller, o.tracker, extra);
    if (!j) {
      std::cerr << "skytrack sim: " << j.error().message << "\n";
      return kExitError;
    }
    if (!o.config.empty())
      for (const auto& ov : r.overrides) std::cerr << "skytrack sim: the scenario's hardware sets " << ov << "\n";
    if (!o.no_plots) {
      if (auto st = closed_loop::run_sim_plots({"run", dir.string()}, (dir / "plot.log").string(), SKYTRACK_SOURCE_DIR); !st)
        plot_errors.push_back(st.error().message);
    }
    const std::string text = closed_loop::human_summary(r);
    human += text;
    if (!o.quiet) std::cerr << "skytrack sim: " << text << std::flush;
    if (!video_error.empty()) std::cerr << "skytrack sim: video: " << video_error << "\n";
    run_jsons.push_back(*j);
  }

  nlohmann::json summary;
  if (o.runs == 1) {
    summary = run_jsons.front();
  } else {
    summary["scenario"] = sc->name;
    summary["controller"] = controller;
    summary["tracker"] = o.tracker;
  }
  summary["runs"] = run_jsons;
  const nlohmann::json agg = closed_loop::aggregate_json(run_jsons);
  summary["aggregate"] = agg;
  summary["command"] = [&] {
    std::string c = "skytrack sim";
    if (!o.scenario.empty()) c += " --scenario " + o.scenario;
    c += " --controller " + controller + " --seed " + std::to_string(first_seed) + " --runs " + std::to_string(o.runs) +
         " --tracker " + o.tracker;
    if (!o.config.empty()) c += " --config " + o.config;
    if (o.duration_s > 0) c += " --duration " + format_number("%g", o.duration_s);
    return c + " --output " + o.output;
  }();
  if (auto st = io::write_file_atomic((fs::path(o.output) / "summary.json").string(), summary.dump(2) + "\n"); !st) {
    std::cerr << "skytrack sim: " << st.error().message << "\n";
    return kExitError;
  }
  if (o.runs > 1) human += closed_loop::aggregate_summary(agg, o.runs, first_seed);
  for (const auto& [name, text] : {std::pair<const char*, std::string>{"summary.txt", human},
                                    {"table_i.md", closed_loop::table_i_markdown(run_jsons)}}) {
    if (auto st = io::write_file_atomic((fs::path(o.output) / name).string(), text); !st) {
      std::cerr << "skytrack sim: " << st.error().message << "\n";
      return kExitError;
    }
  }
  std::cout << human;
  for (const auto& e : plot_errors) std::cerr << "skytrack sim: " << e << "\n";
  std::cout << "outputs in " << o.output << "\n";
  return kExitOk;
}

}  // namespace

void add_sim_command(CLI::App& app, CommandRun& run) {
  auto opt = std::make_shared<SimOptions>();
  auto* cmd = app.add_subcommand(
      "sim", "Run the seed-000 tracking-and-following system in the closed-loop simulator (camera in the loop)");
  cmd->add_option("--scenario", opt->scenario, "Scenario YAML (default: the built-in default scenario)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--controller", opt->controller, "Following law: lyapunov (seed 000 eq. 11) or pid")
      ->check(CLI::IsMember({"lyapunov", "pid"}));
  cmd->add_option("--seed", opt->seed, "Seed of the first run (default: the scenario's seed)");
  cmd->add_option("--runs", opt->runs, "Number of runs, seeds seed .. seed + runs - 1")->check(CLI::Range(1, 100000));
  cmd->add_option("--tracker", opt->tracker,
                  "Tracker name (default kcf-onboard; see `skytrack trackers`), or truth: the simulator's ground-truth box (control alone)");
  cmd->add_option("--tracker-config", opt->tracker_config, "YAML map of tracker parameters")->check(CLI::ExistingFile);
  cmd->add_option("--config", opt->config, "YAML of pipeline, nav and evaluation parameters")->check(CLI::ExistingFile);
  cmd->add_option("--duration", opt->duration_s, "Override the scenario's duration, seconds")->check(CLI::Range(0.1, 1e6));
  cmd->add_option("-o,--output", opt->output, "Output folder")->capture_default_str();
  cmd->add_flag("--no-video", opt->no_video, "Do not write the onboard video");
  cmd->add_flag("--video-all", opt->video_all, "Write the onboard video of every run (default: the first)");
  cmd->add_flag("--no-plots", opt->no_plots, "Do not draw the plots");
  cmd->add_flag("--no-render", opt->no_render,
                "Render no images (with --tracker truth: the estimator and controllers alone, much faster)");
  cmd->add_flag("-q,--quiet", opt->quiet, "No progress on stderr");
  cmd->add_flag("--distance-error-map", opt->distance_error_map,
                "Write the seed 000 Fig. 8 distance-estimation error map instead of running the loop");
  cmd->add_option("--threads", opt->threads, "OpenCV worker threads (1: one core for the loop)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--map-samples", opt->map_samples, "Monte Carlo samples per map cell")->check(CLI::Range(1, 1000000));
  auto* suite = cmd->add_option("--suite", opt->suite_manifest,
                                "Run every scenario x seed of a suite manifest and write one table (suite.md, .csv, .json, .png); "
                                "default manifest: modules/sim/scenarios/suite.yaml")
                    ->expected(0, 1);
  cmd->add_option("--suite-filter", opt->suite_filter, "With --suite: only the entries whose name matches this regex")
      ->needs(suite);
  cmd->add_option("--seeds-per-scenario", opt->seeds_per_scenario,
                  "With --suite: only the first N seeds of each seed set (tuning, held-out, report)")
      ->check(CLI::Range(1, 100000))
      ->needs(suite);
  auto* mav = cmd->add_option("--mavlink", opt->mavlink,
                               "Run in real time as a MAVLink vehicle on this connection (e.g. udpout://127.0.0.1:14540, "
                               "udp://:14550), for `skytrack follow` or any offboard program");
  cmd->add_option("--video-out", opt->video_out, "With --mavlink: send the camera as H.264 over RTP to udp://HOST:PORT")
      ->needs(mav);
  cmd->add_option("--autopilot", opt->autopilot, "With --mavlink: behave like px4 or ardupilot (ArduCopter)")
      ->check(CLI::IsMember({"px4", "ardupilot"}))
      ->needs(mav);
  cmd->add_option("--real-time-factor", opt->real_time_factor,
                  "With --mavlink: simulated seconds per second (1 for `skytrack follow`, which dates telemetry by the "
                  "autopilot's clock)")
      ->check(CLI::Range(0.01, 100.0))
      ->needs(mav);
  cmd->add_option("--companion-log", opt->companion_log,
                  "With --mavlink: the companion's output folder (pipeline_frames.csv), joined to the truth at the end")
      ->needs(mav);
  cmd->add_flag("--no-operator", opt->no_operator, "With --mavlink: no simulated ground station selecting the target")
      ->needs(mav);
  cmd->callback([opt, cmd, &run] {
    opt->suite = cmd->count("--suite") > 0;
    opt->seed_given = cmd->count("--seed") > 0;
    opt->runs_given = cmd->count("--runs") > 0;
    opt->scenario_given = cmd->count("--scenario") > 0;
    opt->video_given = cmd->count("--video-all") > 0;
    run = [opt] { return run_sim(*opt); };
  });
}

}  // namespace skytrack::app

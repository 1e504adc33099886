// skytrack sim: the seed-000 tracking-and-following system in the closed-loop simulator. Runs a scenario
// (the built-in default or a YAML file) for one or more seeds and writes, per run, the time series
// (control.csv, frames.csv), summary.json, the onboard video with the tracker's box and the mode, and the
// plots of seed 000's figures (scripts/sim_plots.py); over several runs, the mean, minimum and maximum of
// every metric. --distance-error-map writes the Fig. 8 map instead.
#include <fcntl.h>
#include <malloc.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/wait.h>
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
#include "skytrack/core/params.hpp"
#include "skytrack/estimation/geolocation.hpp"
#include "skytrack/io/video_writer.hpp"
#include "skytrack/sim/scenario.hpp"

extern char** environ;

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
};

// ---------------------------------------------------------------------------------------------------
// Plots through scripts/sim_plots.py.

std::string find_plot_script() {
  std::vector<fs::path> candidates = {fs::path(SKYTRACK_SOURCE_DIR) / "scripts" / "sim_plots.py"};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "sim_plots.py");
    candidates.push_back(exe.parent_path() / ".." / "share" / "skytrack" / "sim_plots.py");
  }
  for (const auto& c : candidates)
    if (fs::is_regular_file(c, ec)) return c.string();
  return {};
}

// Runs the plot script with the first interpreter that has matplotlib ($SKYTRACK_PYTHON, python3 on PATH,
// /usr/bin/python3); its output goes to log_path. Returns an error message, empty on success.
std::string run_plot_script(const std::vector<std::string>& script_args, const std::string& log_path) {
  const std::string script = find_plot_script();
  if (script.empty()) return "scripts/sim_plots.py not found";
  std::vector<std::string> interpreters;
  if (const char* env = std::getenv("SKYTRACK_PYTHON"); env && *env) interpreters.emplace_back(env);
  interpreters.emplace_back("python3");
  interpreters.emplace_back("/usr/bin/python3");
  std::string failures;
  for (const auto& py : interpreters) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) return log_path + ": cannot open for writing";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
    posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<std::string> args = {py, script};
    args.insert(args.end(), script_args.begin(), script_args.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, py.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fd);
    if (rc != 0) {
      failures += " " + py + ": cannot start;";
      continue;
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    failures += " " + py + ": exit " + std::to_string(code) + (code == 3 ? " (no matplotlib)" : "") + ";";
    if (code != 3) break;  // the script ran and failed: another interpreter will not do better
  }
  return "plotting failed (see " + log_path + "):" + failures;
}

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

// ---------------------------------------------------------------------------------------------------
// Outputs.

const char* mode_name(control::TrackingMode m) { return control::to_string(m); }

Status write_control_csv(const fs::path& path, const std::vector<closed_loop::ControlRecord>& rows) {
  std::ofstream f(path);
  if (!f) return make_error(ErrorCode::kIoError, path.string() + ": cannot open for writing");
  f << "t_s,active,phase,mode,uav_n,uav_e,uav_yaw_deg,uav_alt_m,uav_vn,uav_ve,target_n,target_e,target_vn,target_ve,"
       "est_valid,est_n,est_e,est_vn,est_ve,nav_n,nav_e,true_d_m,est_d_m,d_min_m,d_max_m,cmd_vx,cmd_vy,"
       "cmd_yaw_rate_deg_s,gimbal_pitch_deg,gimbal_yaw_deg\n";
  f << std::setprecision(6) << std::fixed;
  for (const auto& c : rows) {
    f << c.t_s << ',' << (c.active ? 1 : 0) << ',' << pipeline::to_string(c.phase) << ',' << mode_name(c.mode) << ','
      << c.p_world_uav_m.x() << ',' << c.p_world_uav_m.y() << ',' << rad_to_deg(c.uav_yaw_rad) << ',' << c.uav_altitude_m
      << ',' << c.v_world_uav_m_s.x() << ',' << c.v_world_uav_m_s.y() << ',' << c.p_world_target_m.x() << ','
      << c.p_world_target_m.y() << ',' << c.v_world_target_m_s.x() << ',' << c.v_world_target_m_s.y() << ','
      << (c.estimate_valid ? 1 : 0) << ',' << c.p_world_target_est_m.x() << ',' << c.p_world_target_est_m.y() << ','
      << c.v_world_target_est_m_s.x() << ',' << c.v_world_target_est_m_s.y() << ',' << c.p_world_uav_nav_m.x() << ','
      << c.p_world_uav_nav_m.y() << ',' << c.true_distance_m << ',' << c.estimated_distance_m << ','
      << c.true_band.d_min_m << ',' << c.true_band.d_max_m << ',' << c.command.vx_m_s << ',' << c.command.vy_m_s << ','
      << rad_to_deg(c.command.yaw_rate_rad_s) << ',' << rad_to_deg(c.gimbal_pitch_rad) << ','
      << rad_to_deg(c.gimbal_yaw_rad) << '\n';
  }
  if (!f) return make_error(ErrorCode::kIoError, path.string() + ": write failed");
  return ok_status();
}

Status write_frames_csv(const fs::path& path, const std::vector<closed_loop::FrameRecord>& rows) {
  std::ofstream f(path);
  if (!f) return make_error(ErrorCode::kIoError, path.string() + ": cannot open for writing");
  f << "index,t_capture_s,t_delivered_s,dropped,processed,phase,status,confidence,box_x,box_y,box_w,box_h,"
       "truth_x,truth_y,truth_w,truth_h,truth_cu,truth_cv,truth_in_view,visible_fraction,measured,correct\n";
  f << std::setprecision(4) << std::fixed;
  for (const auto& r : rows) {
    f << r.index << ',' << r.t_capture_s << ',' << r.t_delivered_s << ',' << (r.dropped ? 1 : 0) << ','
      << (r.processed ? 1 : 0) << ',' << pipeline::to_string(r.phase) << ',' << vision::to_string(r.status) << ','
      << r.confidence << ',' << r.box_px.x << ',' << r.box_px.y << ',' << r.box_px.width << ',' << r.box_px.height << ','
      << r.truth_box_px.x << ',' << r.truth_box_px.y << ',' << r.truth_box_px.width << ',' << r.truth_box_px.height
      << ',' << r.truth_center_px.x() << ',' << r.truth_center_px.y() << ',' << (r.target_center_in_image ? 1 : 0)
      << ',' << r.visible_fraction << ',' << (r.measured ? 1 : 0) << ',' << (r.correct ? 1 : 0) << '\n';
  }
  if (!f) return make_error(ErrorCode::kIoError, path.string() + ": write failed");
  return ok_status();
}

// The metrics of issue 3 (and the extras) as JSON.
nlohmann::json metrics_json(const closed_loop::RunMetrics& m) {
  nlohmann::json j;
  j["target_in_view_fraction"] = m.target_in_view_fraction;
  j["frames_tracked_fraction"] = m.frames_tracked_fraction;
  j["following_distance_rmse_m"] = m.following_distance_rmse_m;
  j["target_position_rmse_m"] = m.target_position_rmse_m;
  j["target_velocity_rmse_m_s"] = m.target_velocity_rmse_m_s;
  j["occlusions"] = m.occlusions;
  j["reacquired_occlusions"] = m.reacquired_occlusions;
  j["reacquisition_time_s"] = m.reacquisition_time_s;
  j["command_total_variation"] = m.command_total_variation;
  j["realtime_factor"] = m.realtime_factor;
  j["realtime_factor_cpu"] = m.realtime_factor_cpu;
  j["yaw_rate_total_variation_rad_s"] = m.yaw_rate_total_variation_rad_s;
  j["relative_position_rmse_m"] = m.relative_position_rmse_m;
  j["distance_estimate_rmse_m"] = m.distance_estimate_rmse_m;
  j["mean_distance_m"] = m.mean_distance_m;
  j["min_distance_m"] = m.min_distance_m;
  j["max_distance_m"] = m.max_distance_m;
  j["lost_fraction"] = m.lost_fraction;
  j["observing_fraction"] = m.observing_fraction;
  j["following_fraction"] = m.following_fraction;
  j["hold_fraction"] = m.hold_fraction;
  j["frames_captured"] = m.frames_captured;
  j["frames_dropped"] = m.frames_dropped;
  j["duration_s"] = m.duration_s;
  j["table_i"] = {{"n_s", m.table_i.n_s},
                  {"n_t", m.table_i.n_t},
                  {"n_td", m.table_i.n_td},
                  {"accuracy", m.table_i.accuracy},
                  {"false_tracked", m.table_i.false_tracked}};
  return j;
}

// The scalar metrics that get a mean/min/max over runs.
const std::vector<std::string>& aggregated_keys() {
  static const std::vector<std::string> keys = {
      "target_in_view_fraction", "frames_tracked_fraction", "following_distance_rmse_m", "target_position_rmse_m",
      "target_velocity_rmse_m_s", "occlusions", "reacquired_occlusions", "command_total_variation", "realtime_factor",
      "realtime_factor_cpu", "yaw_rate_total_variation_rad_s", "relative_position_rmse_m", "distance_estimate_rmse_m", "mean_distance_m",
      "lost_fraction", "observing_fraction", "following_fraction", "hold_fraction"};
  return keys;
}

std::string format_number(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string human_summary(const closed_loop::RunResult& r) {
  const auto& m = r.metrics;
  std::ostringstream os;
  os << "seed " << r.seed << ": target in view " << format_number("%.1f", 100 * m.target_in_view_fraction) << " %, tracked "
     << format_number("%.1f", 100 * m.frames_tracked_fraction) << " % of the frames with the target (Table I: N_s " << m.table_i.n_s
     << ", N_t " << m.table_i.n_t << ", N_td " << m.table_i.n_td << "), occlusions re-acquired " << m.reacquired_occlusions
     << "/" << m.occlusions;
  if (!m.reacquisition_time_s.empty()) {
    os << " (after";
    for (double t : m.reacquisition_time_s) os << " " << format_number("%.2f", t);
    os << " s)";
  }
  os << "\n  distance " << format_number("%.1f", m.mean_distance_m) << " m mean [" << format_number("%.1f", m.min_distance_m) << ", "
     << format_number("%.1f", m.max_distance_m) << "], outside the band RMSE " << format_number("%.2f", m.following_distance_rmse_m)
     << " m; target position RMSE " << format_number("%.2f", m.target_position_rmse_m) << " m (relative to the vehicle "
     << format_number("%.2f", m.relative_position_rmse_m) << " m), velocity RMSE "
     << format_number("%.2f", m.target_velocity_rmse_m_s) << " m/s\n  modes: observing " << format_number("%.0f", 100 * m.observing_fraction)
     << " %, following " << format_number("%.0f", 100 * m.following_fraction) << " %, hover " << format_number("%.0f", 100 * m.hold_fraction)
     << " %; command total variation " << format_number("%.1f", m.command_total_variation) << " m/s; "
     << format_number("%.1f", m.realtime_factor) << "x real time (" << format_number("%.1f", m.realtime_factor_cpu) << "x by CPU time)\n";
  return os.str();
}

// Seed 000 Table I's "situation" of a run: FO full occlusion, PO partial occlusion, IV illumination variation.
std::string situation(const closed_loop::RunResult& r, const sim::Scenario& sc) {
  std::vector<std::string> tags;
  if (r.metrics.occlusions > 0) tags.emplace_back("FO");
  int64_t partial = 0;
  for (const auto& f : r.frames)
    if (f.processed && f.visible_fraction > 0.05 && f.visible_fraction < 0.9) ++partial;
  if (partial > 0) tags.emplace_back("PO");
  bool iv = false;
  for (const auto& k : sc.world.lighting.keyframes)
    if (k.t_s <= sc.duration_s && (k.sun_scale != 1.0 || k.ambient_scale != 1.0)) iv = true;
  if (iv) tags.emplace_back("IV");
  std::string out;
  for (const auto& t : tags) out += (out.empty() ? "" : ",") + t;
  return out.empty() ? "-" : out;
}

std::string table_i_markdown(const std::vector<nlohmann::json>& runs) {
  std::ostringstream os;
  os << "| Test (seed) | N_s | N_t | N_td | Situation | Accuracy | False-tracked frames |\n"
     << "|---|---|---|---|---|---|---|\n";
  int64_t s = 0, t = 0, td = 0, ft = 0;
  for (const auto& r : runs) {
    const auto& ti = r["table_i"];
    os << "| " << r["seed"].get<uint64_t>() << " | " << ti["n_s"].get<int64_t>() << " | " << ti["n_t"].get<int64_t>()
       << " | " << ti["n_td"].get<int64_t>() << " | " << r["situation"].get<std::string>() << " | "
       << format_number("%.2f", 100 * ti["accuracy"].get<double>()) << " % | " << ti["false_tracked"].get<int64_t>()
       << " |\n";
    s += ti["n_s"].get<int64_t>();
    t += ti["n_t"].get<int64_t>();
    td += ti["n_td"].get<int64_t>();
    ft += ti["false_tracked"].get<int64_t>();
  }
  if (runs.size() > 1)
    os << "| all | " << s << " | " << t << " | " << td << " | | "
       << format_number("%.2f", t > 0 ? 100.0 * td / t : 0.0) << " % | " << ft << " |\n";
  os << "\nN_s: frames processed; N_t: frames containing the target (visible share >= 0.3); N_td: frames where the "
        "tracker reports the target with its box centre on it (seed 000 Table I). FO: full occlusion, PO: partial "
        "occlusion, IV: illumination variation.\n";
  return os.str();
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
    info.note = std::string("mode ") + mode_name(mode) + (out->phase == pipeline::TrackPhase::kLost ? ", re-detecting" : "");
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
    const std::string err =
        run_plot_script({"error-map", csv.string(), png.string()}, (fs::path(o.output) / "plot.log").string());
    if (!err.empty())
      std::cerr << "skytrack sim: " << err << "\n";
    else
      std::cout << "  " << png.string() << "\n";
  }
  return kExitOk;
}

// Transparent huge pages for the heap that the run's big buffers come from. The start-up writes a few
// hundred megabytes once (the procedural ground's noise octaves, the texture atlas), and in a virtual
// machine each 4 KiB page's first-touch fault is slow: with 2 MiB pages the start-up (to the first
// frame) took 0.94 and 0.82 s instead of 1.26 and 1.24 s (alternating runs, seed 1). The kernel's
// default policy here is "madvise", so the range is advised: a block below the mmap threshold is taken
// from the heap untouched, advised and given back, and later blocks are carved from it (the trim
// threshold keeps it in the heap). What glibc's `glibc.malloc.hugetlb=1` tunable does, without an
// environment variable. Best effort: where the kernel has no THP or refuses, nothing changes.
void advise_huge_heap(std::size_t bytes) {
#if defined(MADV_HUGEPAGE)
  void* p = std::malloc(bytes);
  if (p == nullptr) return;
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(p);
#else
  (void)bytes;
#endif
}

int run_sim(const SimOptions& o) {
  if (o.distance_error_map) return run_distance_error_map(o);
  // Every frame is a fresh ~0.7 MB image (640x360 BGR) plus the tracker's buffers; with glibc's defaults
  // such blocks are mmapped or trimmed back to the OS and page-faulted in again on the next frame, which
  // costs about a fifth of the loop's CPU time. Keep them in the heap.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
  advise_huge_heap(std::size_t{240} << 20);
  cv::setNumThreads(o.threads);
  auto sc = load_scenario(o);
  if (!sc) {
    std::cerr << "skytrack sim: --scenario: " << sc.error().message << "\n";
    return kExitUsage;
  }
  closed_loop::ClosedLoopParams params;
  if (!o.config.empty()) {
    auto p = load_params_file<closed_loop::ClosedLoopParams>(o.config);
    if (!p) {
      std::cerr << "skytrack sim: --config: " << p.error().message << "\n";
      return kExitUsage;
    }
    params = *p;
  }
  params.pipeline.follower.law = o.controller == "pid" ? control::FollowingLaw::kPid : control::FollowingLaw::kLyapunov;
  const auto registry = make_tracker_registry();
  const bool truth_tracker = o.tracker == "truth";
  if (!truth_tracker && !registry.contains(o.tracker)) {
    std::string known;
    for (const auto& n : registry.names()) known += (known.empty() ? "" : ", ") + n;
    std::cerr << "skytrack sim: --tracker: unknown tracker '" << o.tracker << "' (known: truth, " << known << ")\n";
    return kExitUsage;
  }
  YAML::Node tracker_params;
  if (!o.tracker_config.empty()) {
    auto node = load_yaml_file(o.tracker_config);
    if (!node) {
      std::cerr << "skytrack sim: --tracker-config: " << node.error().message << "\n";
      return kExitUsage;
    }
    tracker_params = *node;
  }
  // (No adaptation to the video rate: a tracker turns its intervals in seconds into frames itself.)
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack sim: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  {
    std::ofstream f(fs::path(o.output) / "scenario.yaml");
    f << sim::dump_scenario(*sc);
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
    Result<std::unique_ptr<vision::Tracker>> tracker =
        truth_tracker ? Result<std::unique_ptr<vision::Tracker>>(std::make_unique<closed_loop::TruthTracker>())
                      : registry.create(o.tracker, tracker_params);
    if (!tracker) {
      std::cerr << "skytrack sim: --tracker " << o.tracker << ": " << tracker.error().message << "\n";
      return kExitUsage;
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
    auto result = closed_loop::run_closed_loop(*sc, seed, params, std::move(*tracker), hooks);
    progress.end_run();
    if (video) video->close();
    if (!result) {
      std::cerr << "skytrack sim: seed " << seed << ": " << result.error().message << "\n";
      return result.error().code == ErrorCode::kInvalidArgument ? kExitUsage : kExitError;
    }
    const closed_loop::RunResult& r = *result;
    if (auto st = write_control_csv(dir / "control.csv", r.control); !st) {
      std::cerr << "skytrack sim: " << st.error().message << "\n";
      return kExitError;
    }
    if (auto st = write_frames_csv(dir / "frames.csv", r.frames); !st) {
      std::cerr << "skytrack sim: " << st.error().message << "\n";
      return kExitError;
    }
    nlohmann::json j = metrics_json(r.metrics);
    j["seed"] = seed;
    j["scenario"] = sc->name;
    j["controller"] = controller;
    j["tracker"] = o.tracker;
    j["situation"] = situation(r, *sc);
    j["wall_s"] = r.wall_s;
    j["cpu_s"] = r.cpu_s;
    j["renderer"] = r.renderer;
    j["frames_rendered"] = r.sim_stats.frames_rendered;
    j["render_wall_s"] = r.sim_stats.render_wall_s;
    j["sim_wall_s"] = r.sim_wall_s;
    j["pipeline_wall_s"] = r.pipeline_wall_s;
    j["video_wall_s"] = r.hooks_wall_s;
    const CameraIntrinsics k = PinholeCamera::from_hfov(sc->camera.width_px, sc->camera.height_px, deg_to_rad(sc->camera.hfov_deg))
                        .intrinsics();
    j["camera"] = {{"width_px", k.width_px}, {"height_px", k.height_px}, {"cx_px", k.cx_px}, {"cy_px", k.cy_px}};
    if (video) j["video"] = fs::path(video->path()).filename().string();
    if (!video_error.empty()) j["video_error"] = video_error;
    {
      std::ofstream f(dir / "summary.json");
      f << j.dump(2) << "\n";
    }
    {
      std::ofstream f(dir / "pipeline_params.yaml");
      f << dump_params(r.pipeline_params) << "\n";
    }
    if (!o.no_plots) {
      const std::string err = run_plot_script({"run", dir.string()}, (dir / "plot.log").string());
      if (!err.empty()) plot_errors.push_back(err);
    }
    const std::string text = human_summary(r);
    human += text;
    if (!o.quiet) std::cerr << "skytrack sim: " << text << std::flush;
    if (!video_error.empty()) std::cerr << "skytrack sim: video: " << video_error << "\n";
    run_jsons.push_back(j);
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
  nlohmann::json agg;
  for (const auto& key : aggregated_keys()) {
    std::vector<double> v;
    for (const auto& r : run_jsons) v.push_back(r[key].get<double>());
    const closed_loop::Spread s = closed_loop::spread(v);
    agg[key] = {{"mean", s.mean}, {"min", s.min}, {"max", s.max}};
  }
  std::vector<double> reacq;
  int64_t n_t = 0, n_td = 0, n_s = 0, occ = 0, reocc = 0;
  for (const auto& r : run_jsons) {
    for (double t : r["reacquisition_time_s"]) reacq.push_back(t);
    n_s += r["table_i"]["n_s"].get<int64_t>();
    n_t += r["table_i"]["n_t"].get<int64_t>();
    n_td += r["table_i"]["n_td"].get<int64_t>();
    occ += r["occlusions"].get<int64_t>();
    reocc += r["reacquired_occlusions"].get<int64_t>();
  }
  agg["reacquisition_time_s"] = reacq;
  const closed_loop::Spread rs = closed_loop::spread(reacq);
  agg["reacquisition_time_s_spread"] = {{"mean", rs.mean}, {"min", rs.min}, {"max", rs.max}};
  agg["all_occlusions_reacquired"] = occ == reocc;
  agg["table_i"] = {{"n_s", n_s}, {"n_t", n_t}, {"n_td", n_td}, {"accuracy", n_t > 0 ? double(n_td) / n_t : 0.0}};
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
  {
    std::ofstream f(fs::path(o.output) / "summary.json");
    f << summary.dump(2) << "\n";
    if (!f) {
      std::cerr << "skytrack sim: cannot write " << (fs::path(o.output) / "summary.json") << "\n";
      return kExitError;
    }
  }
  if (o.runs > 1) {
    std::ostringstream os;
    os << "over " << o.runs << " seeds (" << first_seed << " .. " << first_seed + o.runs - 1 << "): target in view "
       << format_number("%.1f", 100 * agg["target_in_view_fraction"]["mean"].get<double>()) << " % mean ("
       << format_number("%.1f", 100 * agg["target_in_view_fraction"]["min"].get<double>()) << " % min), Table I accuracy "
       << format_number("%.1f", 100 * agg["table_i"]["accuracy"].get<double>()) << " %, occlusions re-acquired " << reocc << "/"
       << occ << ", following-distance RMSE " << format_number("%.2f", agg["following_distance_rmse_m"]["mean"].get<double>())
       << " m mean, target position RMSE " << format_number("%.2f", agg["target_position_rmse_m"]["mean"].get<double>())
       << " m mean, command total variation " << format_number("%.1f", agg["command_total_variation"]["mean"].get<double>())
       << " m/s mean, " << format_number("%.1f", agg["realtime_factor"]["mean"].get<double>()) << "x real time mean\n";
    human += os.str();
  }
  {
    std::ofstream f(fs::path(o.output) / "summary.txt");
    f << human;
  }
  {
    std::ofstream f(fs::path(o.output) / "table_i.md");
    f << table_i_markdown(run_jsons);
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
  cmd->callback([opt, &run] { run = [opt] { return run_sim(*opt); }; });
}

}  // namespace skytrack::app

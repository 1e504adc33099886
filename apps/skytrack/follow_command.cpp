// skytrack follow: the onboard job on a real vehicle. The one onboard runner (onboard/runner.hpp) with a
// PX4 or ArduPilot autopilot over MAVLink (autopilot::MavlinkVehicle) and a live camera (an RTP/H.264
// stream such as PX4 SITL's udp://:5600, a camera, or a video played at its rate: onboard::LiveCamera) on
// the steady clock. The operator's selection is --roi, or a ground station's MAV_CMD_CAMERA_TRACK_RECTANGLE.
// Writes pipeline_frames.csv, pipeline_control.csv, flight.tlog (every MAVLink frame sent and received,
// QGroundControl's telemetry-log format), onboard.mp4 (annotated) and summary.json; a status line on the
// terminal. Ctrl-C or SIGTERM: the autopilot is switched to hold before the process exits.
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "overlay.hpp"
#include "skytrack/autopilot/mavlink_vehicle.hpp"
#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/closed_loop/report.hpp"
#include "skytrack/core/logging.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/video_writer.hpp"
#include "skytrack/mavlink/gen/common.hpp"
#include "skytrack/mavlink/tlog.hpp"
#include "skytrack/onboard/csv_log.hpp"
#include "skytrack/onboard/live_camera.hpp"
#include "skytrack/onboard/runner.hpp"
#include "stop_signals.hpp"
#include "video_sources.hpp"

namespace fs = std::filesystem;

namespace skytrack::app {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

// What `--config` may set: the companion's whole set-up (`skytrack sim --mavlink` writes one for its
// simulated hardware as companion.yaml).
struct FollowConfig {
  pipeline::PipelineParams pipeline;
  pipeline::NavFilterParams nav;
  onboard::RunnerParams runner;
  autopilot::MavlinkVehicleParams vehicle;
  onboard::LiveCameraParams camera;
  onboard::CameraMount mount;
  template <class V>
  void visit(V& v) {
    v.section("pipeline", pipeline);
    v.section("nav", nav);
    v.section("runner", runner);
    v.section("vehicle", vehicle);
    v.section("camera", camera);
    v.section("mount", mount);
  }
};

struct FollowOptions {
  std::string vehicle_url;
  std::string video;
  std::string roi;
  bool select = false;
  std::string tracker = "kcf-onboard";
  std::string tracker_config;
  std::string config;
  std::string calibration;
  std::string autopilot = "auto";
  bool arm = false;
  double duration_s = 0.0;
  double connect_timeout_s = 10.0;
  std::string output = "out/follow";
  bool no_video = false;
  bool no_plots = false;
  bool quiet = false;
};

// The operator's box from a ground station (MAV_CMD_CAMERA_TRACK_RECTANGLE). The box is of the frame the
// station showed when it was drawn, which left it just before the command: it is applied to the first frame
// that arrives after the request (frames that arrived earlier are older than the box). A request that no
// frame followed within max_wait_s is answered TEMPORARILY_REJECTED, so the station sends a fresh one.
class LinkSelection final : public onboard::TargetSelector {
 public:
  LinkSelection(autopilot::MavlinkVehicle& v, double latency_s) : vehicle_(v), latency_s_(latency_s) {}
  std::optional<cv::Rect2d> select(const onboard::CameraFrame& frame) override {
    if (auto r = vehicle_.take_track_request(); r && !r->stop) pending_ = r;
    if (!pending_) return std::nullopt;
    const Timestamp arrival = frame.t_capture + from_seconds(latency_s_);
    if (arrival < pending_->t_received) return std::nullopt;  // an older frame than the box
    const autopilot::TrackRequest r = *std::exchange(pending_, std::nullopt);
    if (arrival - r.t_received > from_seconds(kMaxWaitS)) {
      (void)vehicle_.answer_track_request(r, mavlink::MAV_RESULT_TEMPORARILY_REJECTED);
      return std::nullopt;
    }
    (void)vehicle_.answer_track_request(r, mavlink::MAV_RESULT_ACCEPTED);
    const double w = frame.image.cols, h = frame.image.rows;
    return cv::Rect2d(r.x0 * w, r.y0 * h, (r.x1 - r.x0) * w, (r.y1 - r.y0) * h);
  }

 private:
  static constexpr double kMaxWaitS = 0.2;
  autopilot::MavlinkVehicle& vehicle_;
  double latency_s_;
  std::optional<autopilot::TrackRequest> pending_;
};

// --select: the live video in a window where the operator drags a box around the target; the box is
// taken for the frame shown when the mouse button is released (the window shows every frame as it
// comes, so that is the present one). Never blocks the runner: the link keeps streaming meanwhile.
class WindowSelection final : public onboard::TargetSelector {
 public:
  WindowSelection() {
    cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE);
    cv::setMouseCallback(kWindow, &WindowSelection::on_mouse, this);
  }
  ~WindowSelection() override { cv::destroyWindow(kWindow); }
  std::optional<cv::Rect2d> select(const onboard::CameraFrame& frame) override {
    frame.image.copyTo(shown_);
    if (dragging_) cv::rectangle(shown_, cv::Rect(start_, now_), cv::Scalar(0, 255, 255), 2);
    cv::putText(shown_, "drag a box around the target", cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7,
                cv::Scalar(0, 255, 255), 2);
    cv::imshow(kWindow, shown_);
    cv::waitKey(1);
    if (!done_) return std::nullopt;
    done_ = false;
    const cv::Rect2d box(cv::Rect(start_, now_));
    if (box.width < 4 || box.height < 4) return std::nullopt;  // a click, not a box
    return box;
  }

 private:
  static constexpr const char* kWindow = "skytrack follow: select the target";
  static void on_mouse(int event, int x, int y, int /*flags*/, void* self) {
    auto* w = static_cast<WindowSelection*>(self);
    if (event == cv::EVENT_LBUTTONDOWN) {
      w->dragging_ = true;
      w->start_ = w->now_ = cv::Point(x, y);
    } else if (event == cv::EVENT_MOUSEMOVE && w->dragging_) {
      w->now_ = cv::Point(x, y);
    } else if (event == cv::EVENT_LBUTTONUP && w->dragging_) {
      w->dragging_ = false;
      w->now_ = cv::Point(x, y);
      w->done_ = true;
    }
  }
  cv::Mat shown_;
  bool dragging_ = false, done_ = false;
  cv::Point start_, now_;
};

bool has_display() {
  for (const char* var : {"DISPLAY", "WAYLAND_DISPLAY"}) {
    const char* v = std::getenv(var);
    if (v != nullptr && *v != '\0') return true;
  }
  return false;
}

// The steady clock, ended by Ctrl-C/SIGTERM.
class FollowTimeline final : public onboard::Timeline {
 public:
  explicit FollowTimeline(double max_duration_s) : real_(from_seconds(0.002), from_seconds(max_duration_s)) {}
  [[nodiscard]] Timestamp now() const override { return real_.now(); }
  Result<bool> wait_until(Timestamp deadline) override {
    if (StopSignals::received() != 0) return false;
    return real_.wait_until(deadline);
  }
  void notify() { real_.notify(); }

 private:
  onboard::RealTimeline real_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Latency of each processed frame from its arrival to its gimbal set-point on the wire (the runner sends
// it before the observers see the frame), the annotated video, the terminal's status line, and the
// target's estimate to the autopilot as FOLLOW_TARGET at the control rate (for its own follow mode and
// for a ground station's map).
class FollowObserver final : public onboard::RunnerObserver {
 public:
  FollowObserver(const FollowOptions& o, autopilot::MavlinkVehicle& v, const onboard::LiveCamera& cam, double latency_s)
      : o_(o), vehicle_(v), camera_(cam), latency_s_(latency_s), tty_(isatty(STDERR_FILENO) != 0) {}
  std::optional<io::VideoWriter> video;
  std::string video_error;
  std::vector<double> latency_ms;
  int64_t targets_sent = 0;

  void on_frame(const onboard::FrameEvent& e) override {
    const Timestamp arrival = e.frame->t_capture + from_seconds(latency_s_);
    if (e.output) latency_ms.push_back(static_cast<double>((clock_.now() - arrival).count()) * 1e-6);
    if (e.output) {
      phase_ = pipeline::to_string(e.output->phase);
      if (e.output->relative) distance_m_ = e.output->relative->distance_m;
    } else if (e.selected_now) {
      phase_ = "selected";
    }
    ++frames_;
    if (video && video->is_open()) {
      e.frame->image.copyTo(canvas_);
      OverlayInfo info;
      info.frame_index = static_cast<int>(e.frame->index);
      info.time_s = e.frame->t_capture.seconds();
      info.tracker = o_.tracker;
      if (e.output) {
        info.output = e.output->track;
        info.note = std::string("mode ") + control::to_string(e.mode) + ", " + vehicle_.mode();
        if (e.output->relative) {
          char b[32];
          std::snprintf(b, sizeof b, ", d %.1f m", e.output->relative->distance_m);
          info.note += b;
        }
      } else {
        info.output.status = vision::TrackStatus::kLost;
        info.output.box_px = cv::Rect2d();
        info.note = "waiting for the target selection (" + vehicle_.mode() + ")";
      }
      draw_track_overlay(canvas_, info);
      if (auto st = video->write(canvas_); !st) {
        video_error = st.error().message;
        video->close();
      }
    }
    status_line();
  }
  void on_control(const onboard::ControlEvent& e) override {
    mode_ = e.output ? control::to_string(e.output->follower.mode) : "hold";
    if (e.output && e.output->estimate_valid) {
      const Vec2 p = e.output->estimate.p_world_m(), v = e.output->estimate.v_world_m_s();
      if (auto st = vehicle_.send_target(e.t, Vec3(p.x(), p.y(), 0.0), Vec3(v.x(), v.y(), 0.0)); st) ++targets_sent;
    }
    status_line();
  }
  void end() {
    if (printed_ && tty_) std::cerr << "\r\033[K" << std::flush;
  }

 private:
  void status_line() {
    if (o_.quiet || since_.elapsed_s() < (tty_ ? 0.5 : 5.0)) return;
    since_.restart();
    const auto& c = vehicle_.counters();
    const auto* s = vehicle_.parser().sender(1, 1);
    double loss = 0.0;
    if (s != nullptr && s->frames + s->lost > 0) loss = 100.0 * static_cast<double>(s->lost) / static_cast<double>(s->frames + s->lost);
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s %s%s | link %s, %llu rx, %.1f%% lost | video %lld frames, %lld dropped | %s, %s, d %.1f m",
                  autopilot::to_string(vehicle_.autopilot()), vehicle_.mode().c_str(), vehicle_.armed() ? " armed" : "",
                  vehicle_.connected() ? "up" : "DOWN", static_cast<unsigned long long>(c.received), loss,
                  static_cast<long long>(frames_), static_cast<long long>(camera_.stats().dropped), phase_.c_str(),
                  mode_.c_str(), distance_m_);
    std::cerr << (tty_ ? "\r" : "") << "skytrack follow: " << buf << (tty_ ? "\033[K" : "\n") << std::flush;
    printed_ = true;
  }

  const FollowOptions& o_;
  autopilot::MavlinkVehicle& vehicle_;
  const onboard::LiveCamera& camera_;
  double latency_s_;
  bool tty_;
  bool printed_ = false;
  SteadyClock clock_;
  Stopwatch since_;
  cv::Mat canvas_;
  int64_t frames_ = 0;
  std::string phase_ = "none", mode_ = "hold";
  double distance_m_ = 0.0;
};

int run_follow(const FollowOptions& o) {
  cv::setNumThreads(1);
  if (logger()->level() > spdlog::level::debug) {
    // OpenCV's GStreamer backend warns on every live open before the first frame ("cannot query video
    // width"); the status line and our own messages say what matters. --log-level debug keeps them.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  }
  FollowConfig cfg;
  if (!o.config.empty()) {
    auto c = load_params_file<FollowConfig>(o.config);
    if (!c) {
      std::cerr << "skytrack follow: --config: " << c.error().message << "\n";
      return kExitUsage;
    }
    cfg = *c;
  }
  if (o.autopilot == "px4") cfg.vehicle.autopilot = autopilot::Autopilot::kPx4;
  if (o.autopilot == "ardupilot") cfg.vehicle.autopilot = autopilot::Autopilot::kArduPilot;
  if (o.duration_s > 0) cfg.runner.max_duration_s = o.duration_s;
  std::optional<cv::Rect2d> roi;
  if (!o.roi.empty()) {
    roi = parse_roi(o.roi);
    if (!roi) {
      std::cerr << "skytrack follow: --roi: expected x,y,w,h in pixels with a positive size, got '" << o.roi << "'\n";
      return kExitUsage;
    }
  }
  if (o.select && !roi.has_value() && !has_display()) {
    std::cerr << "skytrack follow: --select needs a display to draw the box on, and there is none (DISPLAY and "
                 "WAYLAND_DISPLAY are unset); pass --roi x,y,w,h, or select from a ground station\n";
    return kExitUsage;
  }
  std::optional<PinholeCamera> calibration;
  if (!o.calibration.empty()) {
    auto c = load_camera(o.calibration);
    if (!c) {
      std::cerr << "skytrack follow: --calibration: " << c.error().message << "\n";
      return kExitUsage;
    }
    calibration = *c;
  }
  const auto registry = make_tracker_registry();
  YAML::Node tracker_params;
  if (!o.tracker_config.empty()) {
    auto node = load_yaml_file(o.tracker_config);
    if (!node) {
      std::cerr << "skytrack follow: --tracker-config: " << node.error().message << "\n";
      return kExitUsage;
    }
    tracker_params = *node;
  }
  auto tracker = registry.create(o.tracker, tracker_params);
  if (!tracker) {
    std::cerr << "skytrack follow: --tracker " << o.tracker << ": " << tracker.error().message << "\n";
    return kExitUsage;
  }
  auto url = mavlink::parse_connection_url(o.vehicle_url);
  if (!url) {
    std::cerr << "skytrack follow: --vehicle: " << url.error().message << "\n";
    return kExitUsage;
  }
  std::error_code ec;
  fs::create_directories(o.output, ec);
  if (ec) {
    std::cerr << "skytrack follow: cannot create " << o.output << ": " << ec.message() << "\n";
    return kExitError;
  }
  const StopSignals signals;
  const SteadyClock clock;
  auto transport = mavlink::open_transport(*url);
  if (!transport) {
    std::cerr << "skytrack follow: --vehicle " << o.vehicle_url << ": " << transport.error().message << "\n";
    return kExitError;
  }
  auto vehicle_r = autopilot::MavlinkVehicle::create(cfg.vehicle, std::move(*transport), clock);
  if (!vehicle_r) {
    std::cerr << "skytrack follow: " << vehicle_r.error().message << "\n";
    return kExitUsage;
  }
  autopilot::MavlinkVehicle& vehicle = **vehicle_r;
  auto tlog = mavlink::TlogWriter::open((fs::path(o.output) / "flight.tlog").string());
  if (!tlog) {
    std::cerr << "skytrack follow: " << tlog.error().message << "\n";
    return kExitError;
  }
  std::string tlog_error;
  vehicle.set_frame_logger([&](bool, std::span<const uint8_t> frame) {
    if (!tlog_error.empty()) return;
    if (auto st = tlog->write(mavlink::unix_time_us(), frame); !st) tlog_error = st.error().message;
  });
  if (!o.quiet) std::cerr << "skytrack follow: waiting for an autopilot on " << o.vehicle_url << "\n";
  if (!vehicle.wait_for_autopilot(from_seconds(o.connect_timeout_s))) {
    std::cerr << "skytrack follow: no autopilot heartbeat on " << o.vehicle_url << " within " << o.connect_timeout_s
              << " s (is the vehicle or the simulator sending to this port?)\n";
    return kExitError;
  }
  if (!o.quiet)
    std::cerr << "skytrack follow: " << autopilot::to_string(vehicle.autopilot()) << " found, mode " << vehicle.mode()
              << (vehicle.armed() ? ", armed" : ", disarmed") << "\n";
  auto source = open_video_source(o.video);
  if (!source) {
    std::cerr << "skytrack follow: --video " << o.video << ": " << source.error().message << "\n";
    return kExitError;
  }
  auto camera_r = onboard::LiveCamera::create(std::move(*source), calibration, [&] {
    onboard::LiveCameraParams p = cfg.camera;
    p.mount = cfg.mount;
    return p;
  }());
  if (!camera_r) {
    std::cerr << "skytrack follow: --video " << o.video << ": " << camera_r.error().message << "\n";
    return kExitError;
  }
  onboard::LiveCamera& camera = **camera_r;
  // Commanding: --arm arms and switches to OFFBOARD / GUIDED; without it the runner waits for the operator
  // to do both (nothing but heartbeats is sent before).
  if (o.arm) {
    const auto a = vehicle.arm(true);
    if (a != onboard::CommandResult::kAccepted) {
      std::cerr << "skytrack follow: --arm: the autopilot answered " << onboard::to_string(a) << "\n";
      return kExitError;
    }
    const auto m = vehicle.set_mode(onboard::FlightMode::kGuided);
    if (m != onboard::CommandResult::kAccepted) {
      std::cerr << "skytrack follow: switching to " << (vehicle.autopilot() == autopilot::Autopilot::kPx4 ? "OFFBOARD" : "GUIDED")
                << ": the autopilot answered " << onboard::to_string(m) << "\n";
      (void)vehicle.release();
      return kExitError;
    }
  } else if (!vehicle.commanding_enabled() && !o.quiet) {
    std::cerr << "skytrack follow: waiting for the operator to arm and switch to OFFBOARD/GUIDED (or pass --arm)\n";
  }
  std::unique_ptr<onboard::TargetSelector> selector;
  if (roi)
    selector = std::make_unique<onboard::FixedSelection>(*roi);
  else if (o.select)
    selector = std::make_unique<WindowSelection>();
  else
    selector = std::make_unique<LinkSelection>(vehicle, cfg.camera.latency_s);
  if (!roi && !o.quiet)
    std::cerr << "skytrack follow: waiting for the target's selection "
              << (o.select ? "in the video window\n" : "from the ground station\n");
  FollowTimeline timeline(cfg.runner.max_duration_s);
  camera.set_on_frame([&timeline] { timeline.notify(); });  // a frame is worked on as it arrives
  auto runner = onboard::OnboardRunner::create(cfg.runner, cfg.pipeline, cfg.nav, std::move(*tracker), timeline, camera,
                                               vehicle, *selector);
  if (!runner) {
    (void)vehicle.release();
    std::cerr << "skytrack follow: " << runner.error().message << "\n";
    return kExitUsage;
  }
  auto csv = onboard::CsvLog::open(o.output);
  if (!csv) {
    (void)vehicle.release();
    std::cerr << "skytrack follow: " << csv.error().message << "\n";
    return kExitError;
  }
  FollowObserver observer(o, vehicle, camera, cfg.camera.latency_s);
  if (!o.no_video) {
    auto w = io::VideoWriter::open((fs::path(o.output) / "onboard").string(),
                                   cv::Size(camera.camera().intrinsics().width_px, camera.camera().intrinsics().height_px), 30.0);
    if (w)
      observer.video.emplace(std::move(*w));
    else
      observer.video_error = w.error().message;
  }
  (*runner)->add_observer(csv->get());
  (*runner)->add_observer(&observer);
  for (const auto& ov : (*runner)->overrides()) std::cerr << "skytrack follow: the vehicle and camera set " << ov << "\n";
  auto stats = (*runner)->run();
  camera.set_on_frame({});  // the timeline goes before the camera
  observer.end();
  // Leave guided control whatever ended the run (its end, Ctrl-C, SIGTERM, an error): hold / loiter.
  const onboard::CommandResult released = vehicle.release();
  if (observer.video) observer.video->close();
  const int signal = StopSignals::received();
  nlohmann::json j;
  j["command"] = "skytrack follow --vehicle " + o.vehicle_url + " --video " + o.video;
  j["tracker"] = o.tracker;
  j["camera_latency_s"] = cfg.camera.latency_s;
  j["autopilot"] = autopilot::to_string(vehicle.autopilot());
  j["final_mode"] = vehicle.mode();
  j["released_to_hold"] = onboard::to_string(released);
  j["ended_by"] = !stats ? "error" : signal != 0 ? "signal " + std::to_string(signal) : "end";
  if (!stats) j["error"] = stats.error().message;
  const auto& c = vehicle.counters();
  j["link"] = {{"sent", c.sent},
               {"received", c.received},
               {"foreign", c.foreign},
               {"setpoints_sent", c.setpoints_sent},
               {"setpoints_gated", c.setpoints_gated},
               {"watchdog_stops", c.watchdog_stops},
               {"geofence_clamps", c.geofence_clamps},
               {"heartbeat_losses", c.heartbeat_losses},
               {"track_requests", c.track_requests},
               {"follow_target_sent", observer.targets_sent},
               {"bad_crc", vehicle.parser().stats().bad_crc},
               {"garbage_bytes", vehicle.parser().stats().garbage_bytes}};
  const auto cs = camera.stats();
  j["video"] = {{"source", camera.describe()}, {"delivered", cs.delivered}, {"dropped", cs.dropped}, {"errors", cs.errors}};
  if (stats) {
    j["frames"] = stats->frames;
    j["frames_processed"] = stats->frames_processed;
    j["control_steps"] = stats->control_steps;
    j["selected"] = stats->selected;
    j["duration_s"] = static_cast<double>((stats->t_end - stats->t_start).count()) * 1e-9;
  }
  j["latency_arrival_to_setpoint_ms"] = {{"median", percentile(observer.latency_ms, 0.5)},
                                         {"p99", percentile(observer.latency_ms, 0.99)},
                                         {"frames", observer.latency_ms.size()}};
  j["flight_log"] = "flight.tlog";
  j["flight_log_records"] = tlog->records();
  if (!tlog_error.empty()) j["flight_log_error"] = tlog_error;
  if (observer.video) j["video_file"] = fs::path(observer.video->path()).filename().string();
  if (!observer.video_error.empty()) j["video_error"] = observer.video_error;
  if (!o.no_plots && stats && stats->control_steps > 1) {
    if (auto st = closed_loop::run_sim_plots({"follow", o.output}, (fs::path(o.output) / "plot.log").string(), SKYTRACK_SOURCE_DIR); !st)
      j["plot_error"] = st.error().message;
    else
      j["plot"] = "follow.png";
  }
  if (auto st = io::write_file_atomic((fs::path(o.output) / "summary.json").string(), j.dump(2) + "\n"); !st)
    std::cerr << "skytrack follow: " << st.error().message << "\n";
  if (!stats) {
    std::cerr << "skytrack follow: " << stats.error().message << "\n";
    return kExitError;
  }
  std::cout << "skytrack follow: " << stats->frames << " frames (" << stats->frames_processed << " tracked), "
            << c.setpoints_sent << " set-points sent, latency median " << percentile(observer.latency_ms, 0.5)
            << " ms, p99 " << percentile(observer.latency_ms, 0.99) << " ms; hold on exit: " << onboard::to_string(released) << "\n"
            << "outputs in " << o.output << "\n";
  return kExitOk;
}

}  // namespace

void add_follow_command(CLI::App& app, CommandRun& run) {
  auto opt = std::make_shared<FollowOptions>();
  auto* cmd = app.add_subcommand("follow", "Fly a PX4 or ArduPilot vehicle over MAVLink: track the selected target in its video and follow it");
  cmd->add_option("--vehicle", opt->vehicle_url,
                  "MAVLink connection: udp://:14540 (listen), udpout://HOST:PORT, tcp://HOST:PORT, serial:///dev/ttyUSB0:921600")
      ->required();
  cmd->add_option("--video", opt->video,
                  "Video: udp://:5600 (H.264 over RTP), a camera index, a stream URL, or a file (played at its frame rate)")
      ->required();
  auto* roi = cmd->add_option("--roi", opt->roi,
                              "Target box x,y,w,h in pixels of the first frame (default: wait for a ground station's selection)");
  cmd->add_flag("--select", opt->select, "Drag a box around the target in a window showing the live video (needs a display)")
      ->excludes(roi);
  cmd->add_option("--tracker", opt->tracker, "Tracker name (see `skytrack trackers`)")->capture_default_str();
  cmd->add_option("--tracker-config", opt->tracker_config, "YAML map of tracker parameters")->check(CLI::ExistingFile);
  cmd->add_option("--config", opt->config,
                  "YAML of the companion's set-up: pipeline, nav, runner, vehicle (MAVLink ids, limits, geofence), camera "
                  "(latency_s, hfov_deg), mount")
      ->check(CLI::ExistingFile);
  cmd->add_option("--calibration", opt->calibration, "Camera calibration (YAML/XML); default: an ideal camera of camera.hfov_deg")
      ->check(CLI::ExistingFile);
  cmd->add_option("--autopilot", opt->autopilot, "px4, ardupilot or auto (from the heartbeat)")
      ->check(CLI::IsMember({"px4", "ardupilot", "auto"}))
      ->capture_default_str();
  cmd->add_flag("--arm", opt->arm, "Arm and switch to OFFBOARD (PX4) / GUIDED (ArduPilot); without it the operator must");
  cmd->add_option("--duration", opt->duration_s, "Stop after this many seconds (default: until Ctrl-C or the video ends)")
      ->check(CLI::Range(0.1, 1e7));
  cmd->add_option("--connect-timeout", opt->connect_timeout_s, "Seconds to wait for the autopilot's heartbeat")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  cmd->add_option("-o,--output", opt->output, "Output folder")->capture_default_str();
  cmd->add_flag("--no-video", opt->no_video, "Do not write the annotated video");
  cmd->add_flag("--no-plots", opt->no_plots, "Do not draw follow.png");
  cmd->add_flag("-q,--quiet", opt->quiet, "No status line");
  cmd->callback([opt, &run] { run = [opt] { return run_follow(*opt); }; });
}

}  // namespace skytrack::app

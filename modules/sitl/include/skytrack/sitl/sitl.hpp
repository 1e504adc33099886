#pragma once
// The simulator as a MAVLink vehicle (issue 13 item 4), the way PX4's SITL stands in for a flight
// controller: the lockstep simulator (sim::Simulator) is stepped in real time, its vehicle is flown by the
// autopilot emulator (autopilot::VehicleEmulator: PX4 or ArduCopter behaviour, heartbeats, arming checks,
// OFFBOARD/GUIDED rules and failsafes, message intervals, the gimbal manager) over a real transport, and
// its rendered camera goes to a FrameSink (the app's H.264 RTP sender). A companion computer (`skytrack
// follow`, or any MAVLink offboard program) flies it over the real protocol on loopback.
//
// The simulated operator: once the companion is heard and the target is fully in a delivered frame (the
// lockstep run's TruthSelector rule), a ground station (its own system id) sends the companion
// MAV_CMD_CAMERA_TRACK_RECTANGLE with the target's visible box, once a second until it is acknowledged.
//
// Time: the simulator's clock is the emulator's boot clock (time_boot_ms = simulated time), paced to the
// steady clock (real_time_factor 1: one simulated second per second). Every capture is recorded with the
// steady-clock time its frame was handed to the sink, so that a companion's log on the same machine can
// be joined to the truth (evaluate_two_process()).
//
// Threads: none inside; run() blocks until the scenario ends or `stop` is set. The FrameSink is called on
// the caller's thread.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "skytrack/autopilot/vehicle_emulator.hpp"
#include "skytrack/closed_loop/closed_loop.hpp"
#include "skytrack/closed_loop/lockstep.hpp"
#include "skytrack/closed_loop/metrics.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/mavlink/transport.hpp"
#include "skytrack/sim/scenario.hpp"

namespace skytrack::sitl {

struct SitlParams {
  autopilot::EmulatorParams emulator;
  double real_time_factor = 1.0;     // simulated seconds per steady-clock second
  bool operator_selects = true;      // the simulated operator sends the target's box (else: nobody does)
  int gcs_sysid = 255;               // the operator's ground station (QGroundControl's default id)
  int gcs_compid = 190;              // MAV_COMP_ID_MISSIONPLANNER
  closed_loop::SelectionParams selection;
  template <class V>
  void visit(V& v) {
    v.section("emulator", emulator);
    v.field("real_time_factor", real_time_factor, 0.01, 100.0);
    v.field("operator_selects", operator_selects);
    v.field("gcs_sysid", gcs_sysid, 1, 255);
    v.field("gcs_compid", gcs_compid, 1, 255);
  }
};

// Where the rendered frames go (H.264 over RTP in the app). t_capture is simulated time.
using FrameSink = std::function<Status(const cv::Mat& image_bgr, Timestamp t_capture)>;

// One capture with its truth, and when its frame left for the companion (steady clock).
struct SitlFrame {
  closed_loop::FrameRecord record;   // truth fields only; after_selection from the operator's selection
  double t_sent_steady_s = 0.0;      // 0: dropped by the simulated link, never sent
};

struct SitlStats {
  double duration_s = 0.0;           // simulated
  double wall_s = 0.0;
  int64_t frames_sent = 0;
  int64_t frames_rx = 0;             // MAVLink frames from the companion
  int64_t frames_tx = 0;
  int64_t late_steps = 0;            // advances that ended behind the real-time schedule by more than 50 ms
  double max_lag_s = 0.0;
  int failsafes = 0;                 // the emulator's offboard-loss / guided time-outs
  bool selection_sent = false;
  bool selection_acked = false;
  double selection_t_s = 0.0;        // simulated time of the selected frame's capture
  std::string final_mode;
  bool armed = false;
  bool companion_heard = false;
  double last_companion_rx_s = 0.0;  // simulated time the companion was last heard
};

struct SitlResult {
  SitlStats stats;
  std::vector<SitlFrame> frames;                   // every capture
  std::vector<closed_loop::ControlRecord> control; // the truth at each control tick (pipeline fields empty)
};

struct SitlHooks {
  std::function<void(double t_s, double duration_s, const SitlStats&)> on_progress;  // about once a second
};

class SitlSession {
 public:
  // Errors: the simulator cannot start (renderer, scenario), invalid parameters.
  static Result<std::unique_ptr<SitlSession>> create(const sim::Scenario& scenario, uint64_t seed, const SitlParams& params,
                                                     std::unique_ptr<mavlink::Transport> transport, FrameSink video);
  ~SitlSession();
  // Runs until the scenario's end or until `stop` returns true (asked before every step). Errors: the simulator, the transport or the sink failed
  // (what was recorded up to then is in partial()).
  Result<SitlResult> run(const std::function<bool()>& stop = {}, const SitlHooks& hooks = {});
  [[nodiscard]] const SitlResult& partial() const;

 private:
  SitlSession() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The pipeline configuration a companion needs to fly this scenario's hardware as the lockstep run does
// (closed_loop::adapt_pipeline_params: gimbal, camera offset, limits, heights), with the video's latency
// and the camera; written by `skytrack sim --mavlink` as companion.yaml for `skytrack follow --config`.
struct CompanionProfile {
  closed_loop::ClosedLoopParams params;   // pipeline adapted to the scenario; nav; evaluation
  onboard::CameraMount mount;
  double hfov_deg = 60.0;
  double latency_s = 0.0;                 // capture to arrival of a frame (the link's mean latency)
};
CompanionProfile companion_profile(const sim::Scenario& scenario, const closed_loop::ClosedLoopParams& params);

// The companion's per-frame log (onboard::CsvLog's pipeline_frames.csv, times on the same steady clock)
// joined to the simulator's captures: each companion frame is the latest capture sent no later than its
// arrival (t_capture + latency) and within max_gap_s of it. Gives the closed loop's metrics as the lockstep
// run computes them, over the time the companion flew (up to the capture of its last matched frame).
// Errors: a file is missing or malformed.
struct TwoProcessJoin {
  closed_loop::RunMetrics metrics;
  double t_end_s = 0.0;           // simulated time the scoring ends
  int64_t companion_frames = 0;
  int64_t matched = 0;
};
Result<TwoProcessJoin> evaluate_two_process(const SitlResult& sim, const std::string& companion_frames_csv,
                                            double companion_latency_s, const closed_loop::EvaluationParams& eval,
                                            const PinholeCamera& camera, double max_gap_s = 0.030);

// The truth of a run in `dir`: sitl_frames.csv (every capture: index, t_capture_s, dropped, t_sent_steady_s,
// after_selection, center_in_image, visible_fraction, truth box) and sitl_control.csv (every control tick:
// t_s, active, vehicle and target positions and velocities, gimbal, true distance).
Status write_sitl_result(const std::string& dir, const SitlResult& r);

}  // namespace skytrack::sitl

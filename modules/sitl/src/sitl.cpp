#include "skytrack/sitl/sitl.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/mavlink/gen/common.hpp"
#include "skytrack/sim/simulator.hpp"

namespace skytrack::sitl {

namespace ml = skytrack::mavlink;

namespace {

void fill_truth(const sim::TargetImageTruth& t, const PinholeCamera& camera, closed_loop::FrameRecord& r) {
  const auto& k = camera.intrinsics();
  r.visible_fraction = t.in_fov ? t.visible_fraction : 0.0;
  r.truth_box_px = t.box_px;
  r.target_center_in_image = false;
  if (t.center_px) {
    r.truth_center_px = *t.center_px;
    r.target_center_in_image = t.center_px->x() >= -0.5 && t.center_px->x() <= k.width_px - 0.5 &&
                               t.center_px->y() >= -0.5 && t.center_px->y() <= k.height_px - 0.5;
  }
}

// The simulated operator's rule: the lockstep run's TruthSelector (closed_loop/lockstep.hpp).
std::optional<cv::Rect2d> operator_box(const sim::TargetImageTruth& t, const PinholeCamera& camera,
                                       const closed_loop::SelectionParams& p) {
  if (!t.in_fov || t.visible_fraction < p.visible_fraction) return std::nullopt;
  const cv::Rect2d& b = t.visible_box_px;
  const auto& k = camera.intrinsics();
  const double m = p.margin_px;
  if (b.width >= p.min_side_px && b.height >= p.min_side_px && b.x >= m && b.y >= m && b.x + b.width <= k.width_px - m &&
      b.y + b.height <= k.height_px - m)
    return b;
  return std::nullopt;
}

}  // namespace

struct SitlSession::Impl {
  sim::Scenario scenario;
  SitlParams params;
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<ml::Transport> transport;
  FrameSink video;
  autopilot::VehicleEmulator emulator;
  ml::Parser parser{ml::Dialect::ardupilotmega()};
  ml::Encoder gcs;
  SteadyClock steady;
  SitlResult result;
  control::StrategyParams strategy;

  bool holding = false;
  double hold_altitude_m = 0.0;
  uint8_t companion_sysid = 0, companion_compid = 0;
  bool selection_sent = false;
  Timestamp last_selection_tx;
  Timestamp last_gimbal_rx;
  bool gimbal_heard = false;

  explicit Impl(const SitlParams& p)
      : params(p), emulator(p.emulator), gcs(static_cast<uint8_t>(p.gcs_sysid), static_cast<uint8_t>(p.gcs_compid)) {}

  void handle(const ml::Frame& f, Timestamp sim_now) {
    const bool own = f.sysid == params.emulator.sysid && f.compid == params.emulator.compid;
    const bool gcs_self = f.sysid == params.gcs_sysid && f.compid == params.gcs_compid;
    if (own || gcs_self) return;  // our own frames echoed back (a shared port): not the companion's
    ++result.stats.frames_rx;
    if (f.msgid == ml::Heartbeat::kId) {
      const auto hb = f.as<ml::Heartbeat>();
      if (hb.type == ml::MAV_TYPE_ONBOARD_CONTROLLER || companion_sysid == 0) {
        companion_sysid = f.sysid;
        companion_compid = f.compid;
      }
    }
    if (f.sysid == companion_sysid && f.compid == companion_compid) {
      result.stats.companion_heard = true;
      result.stats.last_companion_rx_s = sim_now.seconds();
    }
    if (f.msgid == ml::CommandAck::kId) {
      const auto a = f.as<ml::CommandAck>();
      if (a.command == ml::MAV_CMD_CAMERA_TRACK_RECTANGLE && a.target_system == params.gcs_sysid) {
        if (a.result == ml::MAV_RESULT_ACCEPTED) {
          result.stats.selection_acked = true;
        } else if (a.result != ml::MAV_RESULT_IN_PROGRESS) {
          selection_sent = false;  // rejected (too late for its frame, ...): a fresh box at the next frame
        }
        return;
      }
    }
    if (f.msgid == ml::GimbalManagerSetPitchyaw::kId) {
      last_gimbal_rx = sim_now;
      gimbal_heard = true;
    }
    emulator.receive(f, sim_now);
  }

  void send(const std::vector<uint8_t>& bytes) {
    // udp:// before the companion spoke has nowhere to send: the frame is lost, as on a radio link.
    if (transport->send(bytes).ok()) ++result.stats.frames_tx;
  }

  // Reads the transport until the steady clock reaches `deadline`.
  Status pump(Timestamp deadline, Timestamp sim_now) {
    do {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - steady.now());
      const auto wait = std::clamp(left, std::chrono::milliseconds(0), std::chrono::milliseconds(5));
      auto bytes = transport->receive(wait);
      if (!bytes) return bytes.error();
      if (!bytes->empty()) {
        std::vector<ml::Frame> frames;
        parser.feed(*bytes, frames);
        if (transport->datagrams()) parser.flush(frames);
        for (const ml::Frame& f : frames) handle(f, sim_now);
      }
    } while (steady.now() < deadline);
    return ok_status();
  }

  void maybe_select(const sim::SimFrame& f) {
    // The operator selects once the companion flies the vehicle (armed, in OFFBOARD / GUIDED), as one
    // would on a ground station; and sends again when no final answer came within a second.
    if (!params.operator_selects || result.stats.selection_acked || companion_sysid == 0) return;
    if (!emulator.armed() || !autopilot::is_guided(params.emulator.personality, emulator.custom_mode())) return;
    const Timestamp now = steady.now();
    if (selection_sent && now - last_selection_tx < std::chrono::seconds(1)) return;
    const auto box = operator_box(f.target, sim->camera(), params.selection);
    if (!box) return;
    const auto& k = sim->camera().intrinsics();
    ml::CommandLong c;
    c.target_system = companion_sysid;
    c.target_component = companion_compid;
    c.command = ml::MAV_CMD_CAMERA_TRACK_RECTANGLE;
    c.param1 = static_cast<float>(box->x / k.width_px);
    c.param2 = static_cast<float>(box->y / k.height_px);
    c.param3 = static_cast<float>((box->x + box->width) / k.width_px);
    c.param4 = static_cast<float>((box->y + box->height) / k.height_px);
    send(gcs.encode(c));
    selection_sent = true;
    last_selection_tx = now;
    result.stats.selection_sent = true;
    result.stats.selection_t_s = f.t_capture.seconds();
  }

  void apply_command(const sim::GroundTruth& truth, Timestamp sim_now) {
    const autopilot::EmulatorCommand& c = emulator.command();
    sim::VehicleCommand vc;
    vc.frame = sim::VelocityFrame::kWorld;
    if (c.kind == autopilot::EmulatorCommand::Kind::kVelocity) {
      holding = false;
      vc.velocity_m_s = c.v_ned_m_s;
      vc.yaw_rate_rad_s = c.yaw_rate_rad_s;
    } else {
      // Disarmed or holding: the vehicle hovers where it is (the scenario starts in the air).
      if (!holding) hold_altitude_m = truth.vehicle.altitude_m();
      holding = true;
      vc.altitude_m = hold_altitude_m;
    }
    sim->set_vehicle_command(vc);
    sim::GimbalCommand gc;
    gc.pitch_rad = c.gimbal_pitch_rad;
    gc.yaw_rad = c.gimbal_yaw_rad;
    // A rate command that is no longer renewed stops after 0.5 s: a companion that died leaves the
    // camera still, not spinning.
    const bool fresh = gimbal_heard && sim_now - last_gimbal_rx <= from_seconds(0.5);
    gc.pitch_rate_rad_s = fresh ? c.gimbal_pitch_rate_rad_s : 0.0;
    gc.yaw_rate_rad_s = fresh ? c.gimbal_yaw_rate_rad_s : 0.0;
    sim->set_gimbal_command(gc);
  }
};

SitlSession::~SitlSession() = default;

Result<std::unique_ptr<SitlSession>> SitlSession::create(const sim::Scenario& scenario, uint64_t seed,
                                                         const SitlParams& params,
                                                         std::unique_ptr<ml::Transport> transport, FrameSink video) {
  if (!transport) return make_error(ErrorCode::kInvalidArgument, "SitlSession: no transport");
  if (!(params.real_time_factor > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "SitlSession: real_time_factor must be positive");
  auto sim = sim::Simulator::create(scenario, seed);
  if (!sim) return sim.error();
  std::unique_ptr<SitlSession> s(new SitlSession());
  s->impl_ = std::make_unique<Impl>(params);
  Impl& m = *s->impl_;
  m.scenario = scenario;
  m.sim = std::move(*sim);
  m.transport = std::move(transport);
  m.video = std::move(video);
  m.strategy = closed_loop::ClosedLoopParams{}.pipeline.follower.strategy;
  m.hold_altitude_m = scenario.vehicle.initial.altitude_m;
  sim::VehicleCommand hover;
  hover.altitude_m = m.hold_altitude_m;
  m.sim->set_vehicle_command(hover);
  m.holding = true;
  return s;
}

const SitlResult& SitlSession::partial() const { return impl_->result; }

Result<SitlResult> SitlSession::run(const std::function<bool()>& stop, const SitlHooks& hooks) {
  Impl& m = *impl_;
  SitlStats& st = m.result.stats;
  const Timestamp wall0 = m.steady.now();
  const Timestamp sim0 = m.sim->now();
  const PinholeCamera& camera = m.sim->camera();
  double next_progress_s = 1.0;
  while (!m.sim->finished()) {
    if (stop && stop()) break;
    auto out = m.sim->advance();
    if (!out) return out.error();
    const Timestamp t = out->t;
    const Timestamp target =
        wall0 + Duration(static_cast<int64_t>(static_cast<double>((t - sim0).count()) / m.params.real_time_factor));
    if (auto s = m.pump(target, t); !s) return s.error();
    const double lag_s = static_cast<double>((m.steady.now() - target).count()) * 1e-9;
    st.max_lag_s = std::max(st.max_lag_s, lag_s);
    if (lag_s > 0.05) ++st.late_steps;
    for (const sim::CaptureRecord& c : out->captures) {
      SitlFrame f;
      f.record.index = c.index;
      f.record.t_capture_s = c.t_capture.seconds();
      f.record.dropped = c.dropped;
      fill_truth(c.target, camera, f.record);
      m.result.frames.push_back(f);
    }
    for (const sim::SimFrame& f : out->frames) {
      if (m.video) {
        if (auto s = m.video(f.image_bgr, f.t_capture); !s) return s.error();
      }
      ++st.frames_sent;
      auto it = std::find_if(m.result.frames.rbegin(), m.result.frames.rend(),
                             [&](const SitlFrame& r) { return r.record.index == f.index; });
      if (it != m.result.frames.rend()) {
        it->t_sent_steady_s = m.steady.now().seconds();
        it->record.t_delivered_s = f.t_image.seconds();
        fill_truth(f.target, camera, it->record);  // rendered visibility
      }
      m.maybe_select(f);
    }
    autopilot::EmulatedVehicleState s;
    const sim::GroundTruth& g = out->truth;
    s.t = t;
    s.p_ned_m = g.vehicle.T_world_body.translation();
    s.v_ned_m_s = g.vehicle.v_world_m_s;
    s.ypr_rad = g.vehicle.ypr_rad();
    s.omega_body_rad_s = g.vehicle.omega_body_rad_s;
    s.gimbal_pitch_rad = g.gimbal.pitch_rad;
    s.gimbal_yaw_rad = g.gimbal.yaw_rad;
    for (const auto& bytes : m.emulator.step(t, s)) m.send(bytes);
    m.apply_command(g, t);
    if (out->control_tick) {
      closed_loop::ControlRecord c;
      c.t_s = t.seconds();
      c.active = st.selection_acked;
      const Vec3 p_uav = g.vehicle.T_world_body.translation();
      c.p_world_uav_m = p_uav.head<2>();
      c.uav_yaw_rad = g.vehicle.ypr_rad().x();
      c.uav_altitude_m = g.vehicle.altitude_m();
      c.v_world_uav_m_s = g.vehicle.v_world_m_s.head<2>();
      c.p_world_target_m = g.target.p_world_m.head<2>();
      c.v_world_target_m_s = g.target.v_world_m_s.head<2>();
      c.gimbal_pitch_rad = g.gimbal.pitch_rad;
      c.gimbal_yaw_rad = g.gimbal.yaw_rad;
      c.true_distance_m = (c.p_world_target_m - c.p_world_uav_m).norm();
      c.true_band = control::distance_band(c.uav_altitude_m, m.strategy);
      c.mode = m.emulator.command().kind == autopilot::EmulatorCommand::Kind::kVelocity ? control::TrackingMode::kFollowing
                                                                                       : control::TrackingMode::kHold;
      m.result.control.push_back(c);
    }
    st.duration_s = static_cast<double>((t - sim0).count()) * 1e-9;
    st.wall_s = static_cast<double>((m.steady.now() - wall0).count()) * 1e-9;
    if (hooks.on_progress && st.wall_s >= next_progress_s) {
      next_progress_s = st.wall_s + 1.0;
      st.final_mode = m.emulator.mode();
      st.armed = m.emulator.armed();
      st.failsafes = m.emulator.failsafes();
      hooks.on_progress(st.duration_s, m.scenario.duration_s, st);
    }
  }
  st.final_mode = m.emulator.mode();
  st.armed = m.emulator.armed();
  st.failsafes = m.emulator.failsafes();
  if (st.selection_acked)
    for (SitlFrame& f : m.result.frames) f.record.after_selection = f.record.t_capture_s >= st.selection_t_s;
  return m.result;
}

CompanionProfile companion_profile(const sim::Scenario& sc, const closed_loop::ClosedLoopParams& params) {
  CompanionProfile p;
  p.params = params;
  if (params.adapt_to_scenario) p.params.pipeline = closed_loop::adapt_pipeline_params(params.pipeline, sc).params;
  p.params.adapt_to_scenario = false;
  p.mount = closed_loop::camera_mount(sc);
  p.hfov_deg = sc.camera.hfov_deg;
  p.latency_s = 1e-3 * (sc.camera.faults.latency_ms + 0.5 * sc.camera.faults.latency_jitter_ms);
  return p;
}

}  // namespace skytrack::sitl

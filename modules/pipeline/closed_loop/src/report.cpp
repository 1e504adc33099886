#include "skytrack/closed_loop/report.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "skytrack/core/params.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/script.hpp"

namespace fs = std::filesystem;

namespace skytrack::closed_loop {
namespace {

const char* mode_name(control::TrackingMode m) { return control::to_string(m); }

std::string format_number(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The scalar metrics that get a mean/min/max over runs.
const std::vector<std::string>& aggregated_keys() {
  static const std::vector<std::string> keys = {
      "target_in_view_fraction", "frames_tracked_fraction", "following_distance_rmse_m", "target_position_rmse_m",
      "target_velocity_rmse_m_s", "occlusions", "reacquired_occlusions", "command_total_variation", "realtime_factor",
      "realtime_factor_cpu", "yaw_rate_total_variation_rad_s", "command_total_variation_m_s2", "command_peak_accel_m_s2",
      "command_peak_jerk_m_s3", "relative_position_rmse_m", "distance_estimate_rmse_m", "mean_distance_m",
      "lost_fraction", "observing_fraction", "following_fraction", "hold_fraction", "false_lock_events",
      "false_lock_false_alarms", "await_operator_fraction"};
  return keys;
}

}  // namespace

Status write_control_csv(const fs::path& path, const std::vector<ControlRecord>& rows) {
  std::ostringstream f;
  f << "t_s,active,phase,mode,uav_n,uav_e,uav_yaw_deg,uav_alt_m,uav_vn,uav_ve,target_n,target_e,target_vn,target_ve,"
       "est_valid,est_n,est_e,est_vn,est_ve,nav_n,nav_e,true_d_m,est_d_m,d_min_m,d_max_m,cmd_vx,cmd_vy,"
       "cmd_yaw_rate_deg_s,gimbal_pitch_deg,gimbal_yaw_deg,lost_stage,altitude_setpoint_m,sent_vn,sent_ve,"
       "sent_yaw_rate_deg_s\n";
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
      << rad_to_deg(c.gimbal_yaw_rad) << ',' << control::to_string(c.lost_stage) << ',' << c.altitude_setpoint_m << ','
      << c.v_world_sent_m_s.x() << ',' << c.v_world_sent_m_s.y() << ',' << rad_to_deg(c.sent_yaw_rate_rad_s) << '\n';
  }
  return io::write_file_atomic(path.string(), f.str());
}

Status write_frames_csv(const fs::path& path, const std::vector<FrameRecord>& rows) {
  std::ostringstream f;
  f << "index,t_capture_s,t_delivered_s,dropped,processed,phase,status,confidence,box_x,box_y,box_w,box_h,"
       "truth_x,truth_y,truth_w,truth_h,truth_cu,truth_cv,truth_in_view,visible_fraction,measured,correct,false_lock\n";
  f << std::setprecision(4) << std::fixed;
  for (const auto& r : rows) {
    f << r.index << ',' << r.t_capture_s << ',' << r.t_delivered_s << ',' << (r.dropped ? 1 : 0) << ','
      << (r.processed ? 1 : 0) << ',' << pipeline::to_string(r.phase) << ',' << vision::to_string(r.status) << ','
      << r.confidence << ',' << r.box_px.x << ',' << r.box_px.y << ',' << r.box_px.width << ',' << r.box_px.height << ','
      << r.truth_box_px.x << ',' << r.truth_box_px.y << ',' << r.truth_box_px.width << ',' << r.truth_box_px.height
      << ',' << r.truth_center_px.x() << ',' << r.truth_center_px.y() << ',' << (r.target_center_in_image ? 1 : 0)
      << ',' << r.visible_fraction << ',' << (r.measured ? 1 : 0) << ',' << (r.correct ? 1 : 0) << ','
      << (r.false_lock_refused ? "refused" : pipeline::to_string(r.false_lock)) << '\n';
  }
  return io::write_file_atomic(path.string(), f.str());
}

// The metrics of issue 3 (and the extras) as JSON.
nlohmann::json metrics_json(const RunMetrics& m) {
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
  j["command_total_variation_m_s2"] = m.command_total_variation_m_s2;
  j["command_peak_accel_m_s2"] = m.command_peak_accel_m_s2;
  j["command_peak_jerk_m_s3"] = m.command_peak_jerk_m_s3;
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
  j["false_lock_events"] = m.false_lock_events;
  j["false_lock_false_alarms"] = m.false_lock_false_alarms;
  j["false_lock_refused_frames"] = m.false_lock_refused_frames;
  j["await_operator_fraction"] = m.await_operator_fraction;
  j["duration_s"] = m.duration_s;
  j["table_i"] = {{"n_s", m.table_i.n_s},
                  {"n_t", m.table_i.n_t},
                  {"n_td", m.table_i.n_td},
                  {"accuracy", m.table_i.accuracy},
                  {"false_tracked", m.table_i.false_tracked}};
  return j;
}

std::string human_summary(const RunResult& r) {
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
     << " %; false locks caught " << m.false_lock_events << " (false alarms " << m.false_lock_false_alarms
     << "), awaiting the operator " << format_number("%.0f", 100 * m.await_operator_fraction) << " %; command total variation " << format_number("%.1f", m.command_total_variation) << " m/s; "
     << format_number("%.1f", m.realtime_factor) << "x real time (" << format_number("%.1f", m.realtime_factor_cpu) << "x by CPU time)\n";
  return os.str();
}

// Seed 000 Table I's "situation" of a run: FO full occlusion, PO partial occlusion, IV illumination variation.
std::string situation(const RunResult& r, const sim::Scenario& sc) {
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

nlohmann::json run_json(const RunResult& r, const sim::Scenario& sc, const std::string& controller,
                        const std::string& tracker) {
  nlohmann::json j = metrics_json(r.metrics);
  j["seed"] = r.seed;
  j["scenario"] = sc.name;
  j["controller"] = controller;
  j["tracker"] = tracker;
  j["situation"] = situation(r, sc);
  j["wall_s"] = r.wall_s;
  j["cpu_s"] = r.cpu_s;
  j["renderer"] = r.renderer;
  j["frames_rendered"] = r.sim_stats.frames_rendered;
  j["render_wall_s"] = r.sim_stats.render_wall_s;
  j["sim_wall_s"] = r.sim_wall_s;
  j["pipeline_wall_s"] = r.pipeline_wall_s;
  j["video_wall_s"] = r.hooks_wall_s;
  const CameraIntrinsics k =
      PinholeCamera::from_hfov(sc.camera.width_px, sc.camera.height_px, deg_to_rad(sc.camera.hfov_deg)).intrinsics();
  j["camera"] = {{"width_px", k.width_px}, {"height_px", k.height_px}, {"cx_px", k.cx_px}, {"cy_px", k.cy_px}};
  j["overrides"] = r.overrides;
  return j;
}

nlohmann::json aggregate_json(const std::vector<nlohmann::json>& runs) {
  nlohmann::json agg;
  for (const auto& key : aggregated_keys()) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r[key].get<double>());
    const Spread s = spread(v);
    agg[key] = {{"mean", s.mean}, {"min", s.min}, {"max", s.max}};
  }
  std::vector<double> reacq;
  int64_t n_t = 0, n_td = 0, n_s = 0, occ = 0, reocc = 0;
  for (const auto& r : runs) {
    for (double t : r["reacquisition_time_s"]) reacq.push_back(t);
    n_s += r["table_i"]["n_s"].get<int64_t>();
    n_t += r["table_i"]["n_t"].get<int64_t>();
    n_td += r["table_i"]["n_td"].get<int64_t>();
    occ += r["occlusions"].get<int64_t>();
    reocc += r["reacquired_occlusions"].get<int64_t>();
  }
  agg["reacquisition_time_s"] = reacq;
  const Spread rs = spread(reacq);
  agg["reacquisition_time_s_spread"] = {{"mean", rs.mean}, {"min", rs.min}, {"max", rs.max}};
  agg["all_occlusions_reacquired"] = occ == reocc;
  agg["occlusions_total"] = occ;
  agg["reacquired_occlusions_total"] = reocc;
  int64_t fl = 0, fa = 0, failed = 0;
  for (const auto& r : runs) {
    fl += r["false_lock_events"].get<int64_t>();
    fa += r["false_lock_false_alarms"].get<int64_t>();
    if (r["target_in_view_fraction"].get<double>() < 0.98) ++failed;
  }
  agg["false_lock_events_total"] = fl;
  agg["false_lock_false_alarms_total"] = fa;
  agg["runs_in_view_below_0_98"] = failed;
  agg["table_i"] = {{"n_s", n_s}, {"n_t", n_t}, {"n_td", n_td}, {"accuracy", n_t > 0 ? double(n_td) / n_t : 0.0}};
  return agg;
}

std::string aggregate_summary(const nlohmann::json& agg, int runs, uint64_t first_seed) {
  std::ostringstream os;
  os << "over " << runs << " seeds (" << first_seed << " .. " << first_seed + static_cast<uint64_t>(runs) - 1
     << "): target in view " << format_number("%.1f", 100 * agg["target_in_view_fraction"]["mean"].get<double>())
     << " % mean (" << format_number("%.1f", 100 * agg["target_in_view_fraction"]["min"].get<double>())
     << " % min), Table I accuracy " << format_number("%.1f", 100 * agg["table_i"]["accuracy"].get<double>())
     << " %, occlusions re-acquired " << agg["reacquired_occlusions_total"].get<int64_t>() << "/"
     << agg["occlusions_total"].get<int64_t>() << ", runs in view < 98 %: " << agg["runs_in_view_below_0_98"].get<int64_t>()
     << ", false locks caught " << agg["false_lock_events_total"].get<int64_t>() << " (false alarms "
     << agg["false_lock_false_alarms_total"].get<int64_t>() << "), following-distance RMSE "
     << format_number("%.2f", agg["following_distance_rmse_m"]["mean"].get<double>()) << " m mean, target position RMSE "
     << format_number("%.2f", agg["target_position_rmse_m"]["mean"].get<double>()) << " m mean, command total variation "
     << format_number("%.1f", agg["command_total_variation"]["mean"].get<double>()) << " m/s mean (sent: "
     << format_number("%.2f", agg["command_total_variation_m_s2"]["mean"].get<double>()) << " m/s^2, peak jerk "
     << format_number("%.0f", agg["command_peak_jerk_m_s3"]["max"].get<double>()) << " m/s^3 max), "
     << format_number("%.1f", agg["realtime_factor"]["mean"].get<double>()) << "x real time mean\n";
  return os.str();
}

Result<nlohmann::json> write_run(const fs::path& dir, const RunResult& r, const sim::Scenario& sc,
                                 const std::string& controller, const std::string& tracker, const nlohmann::json& extra) {
  if (auto st = write_control_csv(dir / "control.csv", r.control); !st) return st.error();
  if (auto st = write_frames_csv(dir / "frames.csv", r.frames); !st) return st.error();
  nlohmann::json j = run_json(r, sc, controller, tracker);
  j.update(extra);
  if (auto st = io::write_file_atomic((dir / "summary.json").string(), j.dump(2) + "\n"); !st) return st.error();
  std::ostringstream params_yaml;
  params_yaml << dump_params(r.pipeline_params) << "\n";
  if (auto st = io::write_file_atomic((dir / "pipeline_params.yaml").string(), params_yaml.str()); !st) return st.error();
  return j;
}

Status run_sim_plots(const std::vector<std::string>& args, const std::string& log_path, const std::string& source_dir) {
  const std::string script = io::find_script("sim_plots.py", source_dir);
  if (script.empty()) return make_error(ErrorCode::kNotFound, "scripts/sim_plots.py not found");
  if (auto st = io::run_script(io::python_interpreters(), script, args, log_path); !st)
    return make_error(st.error().code, "plotting failed: " + st.error().message);
  return ok_status();
}

}  // namespace skytrack::closed_loop

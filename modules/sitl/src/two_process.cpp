// Joining a companion's log to the simulator's truth, and writing that truth.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "skytrack/sitl/sitl.hpp"

namespace skytrack::sitl {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

Result<TwoProcessJoin> evaluate_two_process(const SitlResult& sim, const std::string& companion_frames_csv,
                                            double companion_latency_s, const closed_loop::EvaluationParams& eval,
                                            const PinholeCamera& camera, double max_gap_s) {
  (void)camera;
  std::ifstream in(companion_frames_csv);
  if (!in) return make_error(ErrorCode::kNotFound, "cannot read the companion's log " + companion_frames_csv);
  std::string line;
  if (!std::getline(in, line)) return make_error(ErrorCode::kInvalidArgument, companion_frames_csv + ": empty");
  const auto header = split_csv(line);
  const auto col = [&](const char* name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int c_t = col("t_capture_s"), c_phase = col("phase"), c_status = col("status"), c_conf = col("confidence"),
            c_x = col("x"), c_y = col("y"), c_w = col("w"), c_h = col("h"), c_measured = col("measured");
  if (c_t < 0 || c_phase < 0 || c_status < 0 || c_x < 0 || c_h < 0)
    return make_error(ErrorCode::kInvalidArgument,
                      companion_frames_csv + ": not a pipeline_frames.csv (needs t_capture_s, phase, status, x, y, w, h)");
  std::vector<closed_loop::FrameRecord> frames;
  std::vector<double> sent;
  frames.reserve(sim.frames.size());
  for (const SitlFrame& f : sim.frames) {
    frames.push_back(f.record);
    sent.push_back(f.t_sent_steady_s);
  }
  TwoProcessJoin j;
  int64_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    if (static_cast<int>(cells.size()) < static_cast<int>(header.size()) - 1)
      return make_error(ErrorCode::kInvalidArgument,
                        companion_frames_csv + ":" + std::to_string(line_no) + ": too few columns");
    ++j.companion_frames;
    const auto t = number(cells[static_cast<std::size_t>(c_t)]);
    if (!t) return make_error(ErrorCode::kInvalidArgument, companion_frames_csv + ":" + std::to_string(line_no) + ": bad t_capture_s");
    const std::string& phase = cells[static_cast<std::size_t>(c_phase)];
    if (phase != "tracking" && phase != "lost" && phase != "idle") continue;  // before the selection
    const double arrival = *t + companion_latency_s;
    // The latest capture sent no later than the arrival (1 ms of slack for the two clocks' reads).
    std::size_t best = frames.size();
    for (std::size_t k = frames.size(); k-- > 0;) {
      if (sent[k] <= 0.0) continue;
      if (sent[k] <= arrival + 0.001) {
        best = k;
        break;
      }
    }
    if (best == frames.size() || arrival - sent[best] > max_gap_s) continue;
    closed_loop::FrameRecord& r = frames[best];
    r.processed = true;
    r.phase = phase == "tracking" ? pipeline::TrackPhase::kTracking
                                  : phase == "lost" ? pipeline::TrackPhase::kLost : pipeline::TrackPhase::kIdle;
    const std::string& status = cells[static_cast<std::size_t>(c_status)];
    r.status = status == "tracking" ? vision::TrackStatus::kTracking
                                    : status == "uncertain" ? vision::TrackStatus::kUncertain : vision::TrackStatus::kLost;
    r.confidence = c_conf >= 0 ? number(cells[static_cast<std::size_t>(c_conf)]).value_or(0.0) : 0.0;
    r.box_px = cv::Rect2d(number(cells[static_cast<std::size_t>(c_x)]).value_or(0.0),
                          number(cells[static_cast<std::size_t>(c_y)]).value_or(0.0),
                          number(cells[static_cast<std::size_t>(c_w)]).value_or(0.0),
                          number(cells[static_cast<std::size_t>(c_h)]).value_or(0.0));
    r.measured = c_measured >= 0 && cells[static_cast<std::size_t>(c_measured)] == "1";
    r.correct = closed_loop::output_on_target(r, eval);
    ++j.matched;
  }
  // Scored while the companion flew: up to the capture of its last matched frame (after it the vehicle
  // holds by itself, which is the failsafe's business, not the pipeline's).
  double t_end_s = 0.0;
  for (const auto& f : frames)
    if (f.processed) t_end_s = std::max(t_end_s, f.t_capture_s);
  std::vector<closed_loop::ControlRecord> control;
  for (const auto& c : sim.control)
    if (c.t_s <= t_end_s) control.push_back(c);
  frames.erase(std::remove_if(frames.begin(), frames.end(), [&](const auto& f) { return f.t_capture_s > t_end_s; }),
               frames.end());
  j.t_end_s = t_end_s;
  j.metrics = closed_loop::compute_metrics(frames, control, eval);
  return j;
}

Status write_sitl_result(const std::string& dir, const SitlResult& r) {
  const auto fpath = (std::filesystem::path(dir) / "sitl_frames.csv").string();
  const auto cpath = (std::filesystem::path(dir) / "sitl_control.csv").string();
  std::ofstream f(fpath, std::ios::trunc);
  if (!f) return make_error(ErrorCode::kIoError, "cannot write " + fpath);
  f << "index,t_capture_s,dropped,t_sent_steady_s,after_selection,center_in_image,visible_fraction,truth_x,truth_y,"
       "truth_w,truth_h\n";
  char row[320];
  for (const SitlFrame& s : r.frames) {
    const auto& x = s.record;
    std::snprintf(row, sizeof row, "%lld,%.6f,%d,%.6f,%d,%d,%.4f,%.2f,%.2f,%.2f,%.2f\n", static_cast<long long>(x.index),
                  x.t_capture_s, x.dropped ? 1 : 0, s.t_sent_steady_s, x.after_selection ? 1 : 0,
                  x.target_center_in_image ? 1 : 0, x.visible_fraction, x.truth_box_px.x, x.truth_box_px.y,
                  x.truth_box_px.width, x.truth_box_px.height);
    f << row;
  }
  std::ofstream c(cpath, std::ios::trunc);
  if (!c) return make_error(ErrorCode::kIoError, "cannot write " + cpath);
  c << "t_s,active,uav_n_m,uav_e_m,uav_yaw_deg,uav_altitude_m,uav_vn_m_s,uav_ve_m_s,target_n_m,target_e_m,target_vn_m_s,"
       "target_ve_m_s,gimbal_pitch_deg,gimbal_yaw_deg,true_distance_m\n";
  for (const auto& x : r.control) {
    std::snprintf(row, sizeof row, "%.4f,%d,%.4f,%.4f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f\n", x.t_s,
                  x.active ? 1 : 0, x.p_world_uav_m.x(), x.p_world_uav_m.y(), rad_to_deg(x.uav_yaw_rad), x.uav_altitude_m,
                  x.v_world_uav_m_s.x(), x.v_world_uav_m_s.y(), x.p_world_target_m.x(), x.p_world_target_m.y(),
                  x.v_world_target_m_s.x(), x.v_world_target_m_s.y(), rad_to_deg(x.gimbal_pitch_rad),
                  rad_to_deg(x.gimbal_yaw_rad), x.true_distance_m);
    c << row;
  }
  if (!f || !c) return make_error(ErrorCode::kIoError, "writing " + dir + "/sitl_*.csv failed");
  return ok_status();
}

}  // namespace skytrack::sitl

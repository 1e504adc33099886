#include "skytrack/onboard/csv_log.hpp"

#include <cstdio>
#include <filesystem>

#include "skytrack/core/geometry.hpp"

namespace skytrack::onboard {

Result<std::unique_ptr<CsvLog>> CsvLog::open(const std::string& dir) {
  std::unique_ptr<CsvLog> log(new CsvLog());
  log->frames_path_ = (std::filesystem::path(dir) / "pipeline_frames.csv").string();
  log->control_path_ = (std::filesystem::path(dir) / "pipeline_control.csv").string();
  log->frames_.open(log->frames_path_, std::ios::trunc);
  if (!log->frames_) return make_error(ErrorCode::kIoError, log->frames_path_ + ": cannot open for writing");
  log->control_.open(log->control_path_, std::ios::trunc);
  if (!log->control_) return make_error(ErrorCode::kIoError, log->control_path_ + ": cannot open for writing");
  log->frames_ << "index,t_capture_s,t_now_s,latency_ms,phase,status,confidence,x,y,w,h,measured,target_n_m,target_e_m,"
                  "distance_m,gimbal_pitch_rate_deg_s,gimbal_yaw_rate_deg_s,false_lock\n"
               << std::flush;
  log->control_ << "t_s,phase,mode,estimate_valid,est_n_m,est_e_m,est_vn_m_s,est_ve_m_s,distance_m,cmd_vx_m_s,cmd_vy_m_s,"
                   "cmd_yaw_rate_deg_s,altitude_setpoint_m,nav_n_m,nav_e_m,nav_yaw_deg,lost_stage\n"
                << std::flush;
  if (!log->frames_ || !log->control_) return make_error(ErrorCode::kIoError, dir + ": cannot write the CSV headers");
  return log;
}

void CsvLog::write(std::ofstream& f, const std::string& path, const char* row) {
  if (!error_.empty()) return;
  f << row << std::flush;
  if (!f) error_ = "writing " + path + " failed";
}

void CsvLog::on_frame(const FrameEvent& e) {
  char row[512];
  const double tc = e.frame->t_capture.seconds(), tn = e.t_now.seconds();
  if (const pipeline::FrameOutput* o = e.output) {
    const auto& b = o->track.box_px;
    std::snprintf(row, sizeof row, "%lld,%.6f,%.6f,%.3f,%s,%s,%.4f,%.2f,%.2f,%.2f,%.2f,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%s\n",
                  static_cast<long long>(e.frame->index), tc, tn, 1e3 * (tn - tc), pipeline::to_string(o->phase),
                  vision::to_string(o->track.status), o->track.confidence, b.x, b.y, b.width, b.height,
                  o->measured ? 1 : 0, o->measured_p_world_m.x(), o->measured_p_world_m.y(),
                  o->relative ? o->relative->distance_m : 0.0, rad_to_deg(o->gimbal.pitch_rate_rad_s),
                  rad_to_deg(o->gimbal.yaw_rate_rad_s),
                  o->excluded ? "refused" : pipeline::to_string(o->false_lock.fired ? o->false_lock.reason : pipeline::FalseLockReason::kNone));
  } else {
    std::snprintf(row, sizeof row, "%lld,%.6f,%.6f,%.3f,%s,,,,,,,0,,,,,,\n", static_cast<long long>(e.frame->index), tc,
                  tn, 1e3 * (tn - tc), e.selected_now ? "selected" : "none");
  }
  write(frames_, frames_path_, row);
}

void CsvLog::on_control(const ControlEvent& e) {
  char row[512];
  const VelocitySetpoint& s = e.setpoint;
  const pipeline::ControlOutput* o = e.output;
  const Vec2 est_p = o && o->estimate_valid ? o->estimate.p_world_m() : Vec2(0, 0);
  const Vec2 est_v = o && o->estimate_valid ? o->estimate.v_world_m_s() : Vec2(0, 0);
  std::snprintf(row, sizeof row, "%.6f,%s,%s,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.4f,%.4f,%.3f,%s\n",
                e.t.seconds(), o ? pipeline::to_string(o->phase) : "idle",
                o ? control::to_string(o->follower.mode) : "hold", o && o->estimate_valid ? 1 : 0, est_p.x(), est_p.y(),
                est_v.x(), est_v.y(), o ? o->follower.relative.distance_m : 0.0, s.v_m_s.x(), s.v_m_s.y(),
                rad_to_deg(s.yaw_rate_rad_s), s.altitude_m.value_or(0.0), e.nav ? e.nav->p_world_m.x() : 0.0,
                e.nav ? e.nav->p_world_m.y() : 0.0, e.nav ? rad_to_deg(e.nav->yaw_rad()) : 0.0,
                o ? control::to_string(o->lost_stage) : "none");
  write(control_, control_path_, row);
}

}  // namespace skytrack::onboard

#pragma once
// The runner's log as two CSV files, an observer: pipeline_frames.csv (one row per frame the camera
// delivered) and pipeline_control.csv (one row per control step). Each row is flushed as it is written,
// so a run that is killed keeps every row up to its last frame.
//
// pipeline_frames.csv: index,t_capture_s,t_now_s,latency_ms,phase,status,confidence,x,y,w,h,measured,
//   target_n_m,target_e_m,distance_m,gimbal_pitch_rate_deg_s,gimbal_yaw_rate_deg_s,false_lock
//   (phase "none" before the selection or while the vehicle state is unknown; target_* the located target)
// pipeline_control.csv: t_s,phase,mode,estimate_valid,est_n_m,est_e_m,est_vn_m_s,est_ve_m_s,distance_m,
//   cmd_vx_m_s,cmd_vy_m_s,cmd_yaw_rate_deg_s,altitude_setpoint_m,nav_n_m,nav_e_m,nav_yaw_deg,lost_stage
//   (false_lock: "none", the false-lock monitor's reason when it fired, "refused" when a re-acquisition in an
//   exclusion zone was refused; lost_stage: control/lost_behaviour.hpp, "await_operator" asks the operator)

#include <fstream>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/onboard/runner.hpp"

namespace skytrack::onboard {

class CsvLog final : public RunnerObserver {
 public:
  // Opens (truncates) both files in `dir`. Errors: a file cannot be written.
  static Result<std::unique_ptr<CsvLog>> open(const std::string& dir);

  void on_frame(const FrameEvent& event) override;
  void on_control(const ControlEvent& event) override;
  // The first write that failed (empty while all went well); later rows are not attempted.
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] const std::string& frames_path() const { return frames_path_; }
  [[nodiscard]] const std::string& control_path() const { return control_path_; }

 private:
  CsvLog() = default;
  void write(std::ofstream& f, const std::string& path, const char* row);
  std::ofstream frames_, control_;
  std::string frames_path_, control_path_, error_;
};

}  // namespace skytrack::onboard

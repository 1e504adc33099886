#include "skytrack/closed_loop/lockstep.hpp"

#include "skytrack/core/check.hpp"

namespace skytrack::closed_loop {

onboard::CameraMount camera_mount(const sim::Scenario& sc) {
  const sim::GimbalParams& g = sc.gimbal;
  onboard::CameraMount m;
  m.gimbal_stabilized = g.stabilized;
  m.p_body_cam_m = Vec3(g.mount_x_m, g.mount_y_m, g.mount_z_m);
  m.pitch_rate_max_deg_s = g.pitch_rate_max_deg_s;
  m.yaw_rate_max_deg_s = g.yaw_rate_max_deg_s;
  m.pitch_min_deg = g.pitch_min_deg;
  m.pitch_max_deg = g.pitch_max_deg;
  return m;
}

onboard::VehicleInfo vehicle_info(const sim::Scenario& sc) {
  const sim::VehicleParams& v = sc.vehicle;
  onboard::VehicleInfo i;
  const auto take = [&i](const char* name, const auto& model) {
    i.name = name;
    i.max_speed_m_s = model.speed_max_m_s;
    i.max_yaw_rate_deg_s = model.yaw_rate_max_deg_s;
  };
  switch (v.model) {
    case sim::VehicleModel::kPointMass:
      take("simulator (point mass)", v.point_mass);
      i.max_accel_m_s2 = v.point_mass.accel_max_m_s2;  // the other models state no acceleration limit
      break;
    case sim::VehicleModel::kQuadrotor: take("simulator (quadrotor)", v.quadrotor); break;
    case sim::VehicleModel::kArDroneHuang: take("simulator (AR.Drone, Huang)", v.ardrone_huang); break;
    case sim::VehicleModel::kArDronePereira: take("simulator (AR.Drone, Pereira)", v.ardrone_pereira); break;
  }
  i.hold_altitude_m = v.initial.altitude_m;
  return i;
}

Result<std::unique_ptr<LockstepSimulation>> LockstepSimulation::create(const sim::Scenario& scenario, uint64_t seed) {
  auto sim = sim::Simulator::create(scenario, seed);
  if (!sim) return sim.error();
  std::unique_ptr<LockstepSimulation> s(new LockstepSimulation(std::move(*sim)));
  s->last_altitude_m_ = scenario.vehicle.initial.altitude_m;
  s->truth_ = s->sim_->truth();
  sim::VehicleCommand hover;
  hover.altitude_m = s->last_altitude_m_;
  s->sim_->set_vehicle_command(hover);
  return s;
}

std::string LockstepSimulation::describe() const {
  const std::string r = sim_->renderer_description();
  return "simulator camera (scenario '" + sim_->scenario().name + "', seed " + std::to_string(sim_->seed()) +
         (r.empty() ? ", not rendered)" : ", " + r + ")");
}

Result<bool> LockstepSimulation::wait_until(Timestamp /*deadline*/) {
  // The simulator stops at every control tick and frame delivery by itself; the runner's control
  // schedule is the scenario's (control_hz), so its deadlines are among those stops.
  if (sim_->finished()) return false;
  const Stopwatch sw;
  auto out = sim_->advance();
  sim_wall_s_ += sw.elapsed_s();
  if (!out) return out.error();
  sensors_.append(out->sensors);
  for (auto& c : out->captures) captures_.push_back(std::move(c));
  for (auto& f : out->frames) frames_.push_back(std::move(f));
  truth_ = out->truth;
  return true;
}

Result<std::optional<onboard::CameraFrame>> LockstepSimulation::poll() {
  if (frames_.empty()) return std::optional<onboard::CameraFrame>();
  current_ = std::move(frames_.front());
  frames_.pop_front();
  onboard::CameraFrame f;
  f.index = current_.index;
  f.t_capture = current_.t_capture;
  f.image = current_.image_bgr;
  return std::optional<onboard::CameraFrame>(std::move(f));
}

onboard::Telemetry LockstepSimulation::poll_telemetry() {
  onboard::Telemetry t;
  for (const auto& a : sensors_.attitude) t.attitude.push_back({a.t, a.ypr_rad, a.omega_body_rad_s});
  for (const auto& a : sensors_.altitude) {
    onboard::AltitudeSample s;
    s.t = a.t;
    s.altitude_m = a.altitude_m;
    s.source = a.source == sim::AltitudeSample::Source::kBarometer ? onboard::AltitudeSample::Source::kBarometer
                                                                    : onboard::AltitudeSample::Source::kRangefinder;
    t.altitude.push_back(s);
  }
  for (const auto& g : sensors_.gps) t.position.push_back({g.t, g.p_world_m, g.v_world_m_s});
  for (const auto& v : sensors_.velocity) t.velocity.push_back({v.t, v.v_heading_m_s});
  for (const auto& g : sensors_.gimbal) t.gimbal.push_back({g.t, g.yaw_rad, g.pitch_rad});
  sensors_ = sim::SensorSamples{};
  return t;
}

Status LockstepSimulation::send_velocity(const onboard::VelocitySetpoint& s) {
  sim::VehicleCommand c;
  c.velocity_m_s = s.v_m_s;
  c.frame = s.frame == onboard::VelocityFrame::kHeading ? sim::VelocityFrame::kHeading : sim::VelocityFrame::kWorld;
  c.yaw_rate_rad_s = s.yaw_rate_rad_s;
  c.altitude_m = s.altitude_m;
  if (s.altitude_m) last_altitude_m_ = *s.altitude_m;
  sim_->set_vehicle_command(c);
  return ok_status();
}

Status LockstepSimulation::send_gimbal(const onboard::GimbalSetpoint& s) {
  sim::GimbalCommand c;
  c.pitch_rate_rad_s = s.pitch_rate_rad_s;
  c.yaw_rate_rad_s = s.yaw_rate_rad_s;
  c.pitch_rad = s.pitch_rad;
  c.yaw_rad = s.yaw_rad;
  sim_->set_gimbal_command(c);
  return ok_status();
}

Status LockstepSimulation::hold() {
  sim::VehicleCommand c;
  c.altitude_m = last_altitude_m_;
  sim_->set_vehicle_command(c);
  return ok_status();
}

std::vector<sim::CaptureRecord> LockstepSimulation::take_captures() {
  std::vector<sim::CaptureRecord> out;
  out.swap(captures_);
  return out;
}

std::optional<cv::Rect2d> TruthSelector::select(const onboard::CameraFrame& frame) {
  const sim::SimFrame& f = session_.current_frame();
  SKYTRACK_CHECK(f.index == frame.index, "TruthSelector: the frame is not the session's current one");
  const sim::TargetImageTruth& t = f.target;
  if (!t.in_fov || t.visible_fraction < params_.visible_fraction) return std::nullopt;
  const cv::Rect2d& b = t.visible_box_px;
  const auto& k = session_.camera().intrinsics();
  const double m = params_.margin_px;
  if (b.width >= params_.min_side_px && b.height >= params_.min_side_px && b.x >= m && b.y >= m &&
      b.x + b.width <= k.width_px - m && b.y + b.height <= k.height_px - m)
    return b;
  return std::nullopt;
}

}  // namespace skytrack::closed_loop

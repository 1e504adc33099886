#include "skytrack/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skytrack/core/random.hpp"

namespace skytrack::sim {

namespace {

int64_t period_ns(double hz) { return static_cast<int64_t>(std::llround(1e9 / hz)); }
int64_t tick_ns(int64_t k, double hz) { return static_cast<int64_t>(std::llround(static_cast<double>(k) * 1e9 / hz)); }

Pose3 interpolate(const Pose3& a, const Pose3& b, double s) {
  return {a.rotation().slerp(s, b.rotation()), a.translation() + s * (b.translation() - a.translation())};
}

Eigen::Matrix4f to_matrix(const Eigen::Affine3f& T) { return T.matrix(); }

}  // namespace

Simulator::~Simulator() = default;

Result<std::unique_ptr<Simulator>> Simulator::create(const Scenario& scenario, std::optional<uint64_t> seed) {
  std::unique_ptr<Simulator> sim(new Simulator());
  Simulator& S = *sim;
  S.scenario_ = scenario;
  S.seed_ = seed.value_or(static_cast<uint64_t>(scenario.seed));
  const Scenario& sc = S.scenario_;

  // Camera model.
  if (!sc.camera.calibration_file.empty()) {
    auto cam = load_camera(sc.camera.calibration_file);
    if (!cam) return cam.error();
    S.camera_ = *cam;
  } else {
    S.camera_ = PinholeCamera::from_hfov(sc.camera.width_px, sc.camera.height_px, deg_to_rad(sc.camera.hfov_deg));
  }
  if (sc.camera.near_m >= sc.camera.far_m)
    return make_error(ErrorCode::kInvalidArgument, "camera.near_m must be below camera.far_m");
  if (sc.gimbal.pitch_min_deg > sc.gimbal.pitch_max_deg || sc.gimbal.yaw_min_deg > sc.gimbal.yaw_max_deg)
    return make_error(ErrorCode::kInvalidArgument, "gimbal: an angle minimum is above its maximum");

  // World: trees keep clear of the starts and the forced passes.
  std::vector<Vec2> keep_clear = {Vec2(sc.target.start_n_m, sc.target.start_e_m),
                                  Vec2(sc.vehicle.initial.n_m, sc.vehicle.initial.e_m)};
  for (const auto& p : sc.target.random_waypoints.passes) {
    keep_clear.emplace_back(p.from_n_m, p.from_e_m);
    keep_clear.emplace_back(p.to_n_m, p.to_e_m);
    keep_clear.emplace_back(0.5 * (p.from_n_m + p.to_n_m), 0.5 * (p.from_e_m + p.to_e_m));
  }
  auto world = World::create(sc.world, S.seed_, keep_clear);
  if (!world) return world.error();
  S.world_ = std::move(*world);
  auto traj = TargetTrajectory::create(sc.target, S.world_, sc.duration_s, S.seed_);
  if (!traj) return traj.error();
  S.trajectory_ = std::move(*traj);
  S.target_model_ = TargetModel::make(sc.target.kind, sc.target.appearance);
  S.vehicle_ = make_vehicle(sc.vehicle);
  S.gimbal_ = Gimbal(sc.gimbal);
  S.sensors_ = std::make_unique<SensorSuite>(sc.sensors, S.seed_);
  S.link_ = std::make_unique<FrameLink>(sc.camera.faults, S.seed_);
  S.exposure_gain_ = sc.camera.exposure.gain;
  S.end_ns_ = static_cast<int64_t>(std::llround(sc.duration_s * 1e9));
  S.physics_step_ns_ = period_ns(sc.rates.physics_hz);

  if (sc.camera.render) {
    const CameraIntrinsics& k = S.camera_.intrinsics();
    int canvas_w = k.width_px, canvas_h = k.height_px;
    if (S.camera_.has_distortion()) {
      // Margins that the undistorted border of the image needs on the ideal canvas.
      double u0 = 0, u1 = k.width_px - 1.0, v0 = 0, v1 = k.height_px - 1.0;
      auto ideal = [&](double u, double v) {
        const Vec2 xy = S.camera_.undistort(Vec2((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px));
        return Vec2(k.fx_px * xy.x() + k.cx_px, k.fy_px * xy.y() + k.cy_px);
      };
      for (int i = 0; i <= 64; ++i) {
        const double a = i / 64.0;
        for (const Vec2& p : {ideal(a * (k.width_px - 1), 0), ideal(a * (k.width_px - 1), k.height_px - 1),
                              ideal(0, a * (k.height_px - 1)), ideal(k.width_px - 1, a * (k.height_px - 1))}) {
          u0 = std::min(u0, p.x());
          u1 = std::max(u1, p.x());
          v0 = std::min(v0, p.y());
          v1 = std::max(v1, p.y());
        }
      }
      S.margin_x_ = static_cast<int>(std::ceil(std::max(-u0, u1 - (k.width_px - 1)))) + 2;
      S.margin_y_ = static_cast<int>(std::ceil(std::max(-v0, v1 - (k.height_px - 1)))) + 2;
      canvas_w += 2 * S.margin_x_;
      canvas_h += 2 * S.margin_y_;
      cv::Mat mx(k.height_px, k.width_px, CV_32F), my(k.height_px, k.width_px, CV_32F);
      for (int v = 0; v < k.height_px; ++v)
        for (int u = 0; u < k.width_px; ++u) {
          const Vec2 p = ideal(u, v);
          mx.at<float>(v, u) = static_cast<float>(p.x() + S.margin_x_);
          my.at<float>(v, u) = static_cast<float>(p.y() + S.margin_y_);
        }
      cv::convertMaps(mx, my, S.remap1_, S.remap2_, CV_16SC2);
      S.distorted_ = true;
    }
    auto r = Renderer::create(canvas_w, canvas_h, sc.camera.renderer);
    if (!r) return r.error();
    S.renderer_ = std::move(*r);
    S.noise_ = std::make_unique<ImageNoise>(k.width_px, k.height_px, S.seed_);
    auto ground = S.world_.make_ground_texture(S.seed_);
    if (!ground) return ground.error();
    if (auto st = S.renderer_->set_ground(*ground); !st) return st.error();
    if (!S.world_.occluder_mesh().empty()) {
      auto id = S.renderer_->upload(S.world_.occluder_mesh());
      if (!id) return id.error();
      S.occluder_mesh_ = *id;
    }
    for (const Mesh& part : S.target_model_.parts()) {
      auto id = S.renderer_->upload(part);
      if (!id) return id.error();
      S.target_meshes_.push_back(*id);
    }
  }
  S.pose_history_.push_back({0, S.truth().T_world_cam});
  return sim;
}

std::string Simulator::renderer_description() const { return renderer_ ? renderer_->description() : std::string(); }

bool Simulator::finished() const { return now_ns_ >= end_ns_; }

GroundTruth Simulator::truth() const {
  GroundTruth g;
  g.t = Timestamp::from_ns(now_ns_);
  g.vehicle = vehicle_->state();
  g.gimbal = gimbal_.state();
  g.T_world_cam = g.vehicle.T_world_body * gimbal_.T_body_cam(g.vehicle.T_world_body.rotation_matrix(), g.gimbal);
  g.target = trajectory_.at(g.t);
  return g;
}

SensorTruth Simulator::sensor_truth() const {
  const VehicleState v = vehicle_->state();
  SensorTruth s;
  s.ypr_rad = v.ypr_rad();
  s.omega_body_rad_s = v.omega_body_rad_s;
  s.p_world_m = v.T_world_body.translation();
  s.v_world_m_s = v.v_world_m_s;
  s.v_heading_m_s = v.v_heading_m_s();
  const Vec3 down = v.T_world_body.rotation_matrix().col(2);
  s.ultrasonic_range_m = world_.ray_hit_with_ground(v.T_world_body.translation(), down, 1e3);
  s.gimbal_pitch_rad = gimbal_.state().pitch_rad;
  s.gimbal_yaw_rad = gimbal_.state().yaw_rad;
  return s;
}

Pose3 Simulator::camera_pose_at(int64_t t_ns) const {
  if (pose_history_.empty()) return truth().T_world_cam;
  if (t_ns <= pose_history_.front().t_ns) return pose_history_.front().T_world_cam;
  for (std::size_t i = 1; i < pose_history_.size(); ++i) {
    const auto& a = pose_history_[i - 1];
    const auto& b = pose_history_[i];
    if (t_ns <= b.t_ns) return interpolate(a.T_world_cam, b.T_world_cam, static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns));
  }
  return pose_history_.back().T_world_cam;
}

void Simulator::integrate_to(int64_t t_ns) {
  while (now_ns_ < t_ns) {
    const int64_t h = std::min(physics_step_ns_, t_ns - now_ns_);
    vehicle_->advance(Duration(h));
    gimbal_.advance(Duration(h));
    now_ns_ += h;
    pose_history_.push_back({now_ns_, truth().T_world_cam});
    while (pose_history_.size() > 2 && pose_history_[1].t_ns < now_ns_ - 500'000'000) pose_history_.pop_front();
  }
}

Eigen::Matrix4d Simulator::clip_from_world(const Pose3& T_world_cam) const {
  const CameraIntrinsics& k = camera_.intrinsics();
  const Eigen::Matrix4d P = clip_from_camera(k.fx_px, k.fy_px, k.cx_px + margin_x_, k.cy_px + margin_y_, renderer_->width(),
                                             renderer_->height(), scenario_.camera.near_m, scenario_.camera.far_m);
  return P * T_world_cam.inverse().isometry().matrix();
}

TargetImageTruth Simulator::project_target(const Pose3& T_world_cam, const TargetState& target) const {
  TargetImageTruth out;
  const Pose3 T_cam_world = T_world_cam.inverse();
  const CameraIntrinsics& k = camera_.intrinsics();
  const std::vector<Vec3> pts = target_model_.surface_points(target);
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : pts) centre += p;
  centre /= static_cast<double>(pts.size());
  if (auto c = camera_.project(T_cam_world * centre)) out.center_px = *c;
  int in_front = 0;
  for (const Vec3& p : pts) {
    const Vec3 pc = T_cam_world * p;
    if (pc.z() <= scenario_.camera.near_m) continue;
    const auto uv = camera_.project(pc);
    if (!uv) continue;
    ++in_front;
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  if (in_front == 0) return out;
  const cv::Rect2d full(u0, v0, u1 - u0, v1 - v0);
  const cv::Rect2d image(-0.5, -0.5, k.width_px, k.height_px);
  out.box_px = full & image;
  out.in_fov = out.box_px.area() > 0.0;
  if (!out.in_fov) return out;
  // Geometric visibility: rays to (up to 48) surface points that project into the image.
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 48);
  const Vec3 o = T_world_cam.translation();
  int seen = 0, tested = 0;
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    const Vec3 pc = T_cam_world * pts[i];
    const auto uv = pc.z() > 0 ? camera_.project(pc) : std::nullopt;
    if (!uv || !image.contains(cv::Point2d(uv->x(), uv->y()))) continue;
    ++tested;
    const Vec3 d = pts[i] - o;
    const double dist = d.norm();
    if (!world_.ray_hit(o, d / dist, dist - 0.02)) ++seen;
  }
  out.visible_fraction = tested > 0 ? static_cast<double>(seen) / tested : 0.0;
  out.visible_box_px = out.visible_fraction > 0.0 ? out.box_px : cv::Rect2d();
  return out;
}

Status Simulator::render_raw(const Pose3& T_world_cam, const TargetState& target, Timestamp t, const cv::Rect& roi,
                             cv::Mat& rgba, TargetCoverage* coverage) {
  std::vector<DrawItem> items;
  const auto poses = target_model_.part_poses(target);
  for (std::size_t i = 0; i < target_meshes_.size(); ++i) {
    DrawItem it;
    it.mesh = target_meshes_[i];
    it.role = DrawRole::kTarget;
    it.T_world_object = to_matrix(poses[i]);
    items.push_back(it);
  }
  if (occluder_mesh_ >= 0) {
    DrawItem it;
    it.mesh = occluder_mesh_;
    items.push_back(it);
  }
  return renderer_->render(clip_from_world(T_world_cam), items, world_.lighting_at(t), roi, rgba, coverage);
}

Status Simulator::render_frame(int64_t t_ns, const Pose3& T_world_cam, const TargetState& target, SimFrame& frame) {
  const Stopwatch sw;
  const Scenario& sc = scenario_;
  const Timestamp t = Timestamp::from_ns(t_ns);
  // Coverage region on the canvas: the ideal projection of the target, plus a margin.
  cv::Rect roi;
  {
    const Pose3 T_cam_world = T_world_cam.inverse();
    const CameraIntrinsics& k = camera_.intrinsics();
    double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
    for (const Vec3& p : target_model_.surface_points(target)) {
      const Vec3 pc = T_cam_world * p;
      if (pc.z() <= sc.camera.near_m) continue;
      const double u = k.fx_px * pc.x() / pc.z() + k.cx_px + margin_x_, v = k.fy_px * pc.y() / pc.z() + k.cy_px + margin_y_;
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
    if (u1 >= u0) {
      const cv::Rect2d r(u0 - 3, v0 - 3, u1 - u0 + 6, v1 - v0 + 6);
      const cv::Rect2d canvas(0, 0, renderer_->width(), renderer_->height());
      const cv::Rect2d c = r & canvas;
      if (c.area() > 0)
        roi = cv::Rect(static_cast<int>(std::floor(c.x)), static_cast<int>(std::floor(c.y)),
                       static_cast<int>(std::ceil(c.width)) + 1, static_cast<int>(std::ceil(c.height)) + 1);
    }
  }
  TargetCoverage cov;
  const MotionBlurParams& mb = sc.camera.motion_blur;
  const int64_t exposure_ns = static_cast<int64_t>(std::llround(mb.exposure_time_ms * 1e6));
  cv::Mat& rgba = scratch_rgba_;
  cv::Mat& bgr = scratch_bgr_;
  double raster_s = 0.0;
  if (mb.mode == MotionBlurMode::kSupersample && mb.samples > 1 && exposure_ns > 0) {
    cv::Mat acc = cv::Mat::zeros(renderer_->height(), renderer_->width(), CV_32FC4);
    for (int i = 0; i < mb.samples; ++i) {
      const int64_t ti = t_ns - exposure_ns + exposure_ns * (2 * i + 1) / (2 * mb.samples);
      const bool last = i + 1 == mb.samples;
      const Stopwatch sr;
      if (auto st = render_raw(camera_pose_at(ti), trajectory_.at(Timestamp::from_ns(ti)), Timestamp::from_ns(ti), roi, rgba,
                               last ? &cov : nullptr);
          !st)
        return st;
      raster_s += sr.elapsed_s();
      cv::accumulate(rgba, acc);
    }
    acc.convertTo(rgba, CV_8UC4, 1.0 / mb.samples);
    cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  } else {
    const Stopwatch sr;
    if (auto st = render_raw(T_world_cam, target, t, roi, rgba, &cov); !st) return st;
    raster_s = sr.elapsed_s();
    // The effects run on BGR, the camera's format: alpha would be a quarter of the blur's work. With a
    // blur, the conversion goes straight into the blur's padded input.
    bool converted = false;
    if (mb.mode == MotionBlurMode::kKernel && exposure_ns > 0) {
      // Image motion of the ground point at the image centre over the exposure.
      const Pose3 T_start = camera_pose_at(t_ns - exposure_ns);
      const Vec3 dir = T_world_cam.rotation() * Vec3::UnitZ();
      const Vec3 o = T_world_cam.translation();
      const Vec3 P = dir.z() > 0.05 ? Vec3(o - dir * (o.z() / dir.z())) : Vec3(o + 50.0 * dir);
      const CameraIntrinsics& k = camera_.intrinsics();
      const Vec3 pc = T_start.inverse() * P;
      if (pc.z() > 0.0) {
        const Vec2 start(k.fx_px * pc.x() / pc.z() + k.cx_px, k.fy_px * pc.y() / pc.z() + k.cy_px);
        const Vec2 disp = Vec2(k.cx_px, k.cy_px) - start;
        const cv::Mat kernel = motion_blur_kernel(disp);
        if (kernel.total() > 1) {
          blur_.apply_rgba(rgba, kernel, bgr);
          converted = true;
        }
      }
    }
    if (!converted) cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  }
  if (distorted_) {
    cv::remap(bgr, scratch_blur_, remap1_, remap2_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    std::swap(bgr, scratch_blur_);
  }
  const double gain = exposure_gain_;
  noise_->apply(bgr, gain, sc.camera.noise, static_cast<uint64_t>(frame.index), frame.image_bgr);
  frame.exposure_gain = gain;
  // Auto exposure: the gain follows target / raw mean with a first-order lag.
  const ExposureParams& ex = sc.camera.exposure;
  if (ex.mode == ExposureMode::kAuto) {
    const double raw = std::max(1.0, mean_level(bgr));
    const double want = std::clamp(ex.target_mean_dn / raw, ex.gain_min, ex.gain_max);
    const double a = ex.time_constant_s > 0 ? 1.0 - std::exp(-1.0 / (sc.rates.video_hz * ex.time_constant_s)) : 1.0;
    exposure_gain_ += a * (want - exposure_gain_);
  }
  // Coverage from the render.
  TargetImageTruth& tt = frame.target;
  tt.from_render = true;
  tt.visible_px = cov.visible_px;
  tt.visible_fraction = tt.in_fov && cov.unoccluded_px > 0 ? static_cast<double>(cov.visible_px) / cov.unoccluded_px : 0.0;
  if (tt.visible_fraction == 0.0) tt.visible_px = 0;
  if (!cov.visible_box_px.empty()) {
    cv::Rect2d vb(cov.visible_box_px.x - margin_x_ - 0.5, cov.visible_box_px.y - margin_y_ - 0.5, cov.visible_box_px.width,
                  cov.visible_box_px.height);
    if (distorted_) {
      // Distort the box outline (the box is a bound on the canvas; this is a bound of its image).
      const CameraIntrinsics& k = camera_.intrinsics();
      double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
      for (int i = 0; i <= 8; ++i) {
        const double a = i / 8.0;
        for (const Vec2& p : {Vec2(vb.x + a * vb.width, vb.y), Vec2(vb.x + a * vb.width, vb.y + vb.height),
                              Vec2(vb.x, vb.y + a * vb.height), Vec2(vb.x + vb.width, vb.y + a * vb.height)}) {
          const Vec2 d = camera_.distort(Vec2((p.x() - k.cx_px) / k.fx_px, (p.y() - k.cy_px) / k.fy_px));
          u0 = std::min(u0, k.fx_px * d.x() + k.cx_px);
          u1 = std::max(u1, k.fx_px * d.x() + k.cx_px);
          v0 = std::min(v0, k.fy_px * d.y() + k.cy_px);
          v1 = std::max(v1, k.fy_px * d.y() + k.cy_px);
        }
      }
      vb = cv::Rect2d(u0, v0, u1 - u0, v1 - v0);
    }
    tt.visible_box_px = vb & cv::Rect2d(-0.5, -0.5, camera_.intrinsics().width_px, camera_.intrinsics().height_px);
  } else {
    tt.visible_box_px = cv::Rect2d();
  }
  ++stats_.frames_rendered;
  const double total_s = sw.elapsed_s();
  stats_.render_wall_s += total_s;
  stats_.raster_wall_s += raster_s;
  stats_.effects_wall_s += total_s - raster_s;
  return ok_status();
}

Status Simulator::capture(int64_t t_ns, SimOutput& out) {
  const GroundTruth g = truth();
  SimFrame frame;
  frame.index = capture_index_;
  frame.t_capture = Timestamp::from_ns(t_ns);
  frame.truth = g;
  frame.target = project_target(g.T_world_cam, g.target);
  const bool dropped = link_->drop_next();
  ++stats_.frames_captured;
  if (dropped) ++stats_.frames_dropped;
  if (!dropped) {
    if (renderer_) {
      if (auto st = render_frame(t_ns, g.T_world_cam, g.target, frame); !st) return st;
    }
    frame.t_image = Timestamp::from_ns(link_->delivery_ns(t_ns));
  }
  CaptureRecord rec;
  rec.index = frame.index;
  rec.t_capture = frame.t_capture;
  rec.dropped = dropped;
  rec.target = frame.target;
  out.captures.push_back(rec);
  if (!dropped) in_flight_.emplace_back(frame.t_image.ns(), std::move(frame));
  return ok_status();
}

Result<SimOutput> Simulator::advance() {
  SimOutput out;
  const RatesParams& r = scenario_.rates;
  while (true) {
    // Events due now.
    while (next_capture_ns_ <= now_ns_ && next_capture_ns_ <= end_ns_) {
      if (auto st = capture(next_capture_ns_, out); !st) return st.error();
      next_capture_ns_ = tick_ns(++capture_index_, r.video_hz);
    }
    if (sensors_->next_sample_ns() <= now_ns_) sensors_->sample(now_ns_, sensor_truth());
    sensors_->deliver(now_ns_, out.sensors);
    while (!in_flight_.empty() && in_flight_.front().first <= now_ns_) {
      out.frames.push_back(std::move(in_flight_.front().second));
      in_flight_.pop_front();
    }
    if (next_control_ns_ <= now_ns_) {
      out.control_tick = true;
      next_control_ns_ = tick_ns(++control_index_, r.control_hz);
    }
    if (out.control_tick || !out.frames.empty() || now_ns_ >= end_ns_) break;
    // Next event.
    int64_t t = std::min({next_capture_ns_, next_control_ns_, sensors_->next_sample_ns(), sensors_->next_delivery_ns(), end_ns_});
    if (!in_flight_.empty()) t = std::min(t, in_flight_.front().first);
    integrate_to(std::max(t, now_ns_ + 1));
  }
  out.t = Timestamp::from_ns(now_ns_);
  out.truth = truth();
  return out;
}

}  // namespace skytrack::sim

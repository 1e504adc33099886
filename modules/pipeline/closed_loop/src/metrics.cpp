#include "skytrack/closed_loop/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skytrack::closed_loop {

bool output_on_target(const FrameRecord& f, const EvaluationParams& p) {
  if (!f.processed || f.phase != pipeline::TrackPhase::kTracking) return false;
  if (f.truth_box_px.area() <= 0.0) return false;
  const double m = p.correct_box_margin_px;
  const cv::Rect2d grown(f.truth_box_px.x - m, f.truth_box_px.y - m, f.truth_box_px.width + 2 * m,
                         f.truth_box_px.height + 2 * m);
  const cv::Point2d c(f.box_px.x + 0.5 * f.box_px.width, f.box_px.y + 0.5 * f.box_px.height);
  return grown.contains(c);
}

namespace {

double rms(double sum_sq, int64_t n) { return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0; }

double excursion_from_band(double d, const control::DistanceBand& b) {
  if (d < b.d_min_m) return d - b.d_min_m;
  if (d > b.d_max_m) return d - b.d_max_m;
  return 0.0;
}

}  // namespace

RunMetrics compute_metrics(const std::vector<FrameRecord>& frames, const std::vector<ControlRecord>& control,
                           const EvaluationParams& p) {
  RunMetrics m;
  // Captures.
  int64_t after = 0, in_view = 0, lost = 0;
  for (const FrameRecord& f : frames) {
    ++m.frames_captured;
    if (f.dropped) ++m.frames_dropped;
    if (!f.after_selection) continue;
    ++after;
    if (f.target_center_in_image) ++in_view;
    if (!f.processed) continue;
    TableIRow& t = m.table_i;
    ++t.n_s;
    if (f.phase == pipeline::TrackPhase::kLost) ++lost;
    const bool present = f.visible_fraction >= p.present_visible_fraction && f.truth_box_px.area() > 0.0;
    const bool on_target = f.correct;
    if (present) {
      ++t.n_t;
      if (on_target) ++t.n_td;
    }
    if (f.phase == pipeline::TrackPhase::kTracking && !on_target) ++t.false_tracked;
    if (f.false_lock != pipeline::FalseLockReason::kNone) {
      ++m.false_lock_events;
      if (f.false_lock_on_target) ++m.false_lock_false_alarms;
    }
    if (f.false_lock_refused) ++m.false_lock_refused_frames;
  }
  m.target_in_view_fraction = after > 0 ? static_cast<double>(in_view) / after : 0.0;
  m.table_i.accuracy = m.table_i.n_t > 0 ? static_cast<double>(m.table_i.n_td) / m.table_i.n_t : 0.0;
  m.frames_tracked_fraction = m.table_i.accuracy;
  m.lost_fraction = m.table_i.n_s > 0 ? static_cast<double>(lost) / m.table_i.n_s : 0.0;

  // Occlusions: hidden spells among the captures after selection.
  std::vector<const FrameRecord*> seq;
  for (const FrameRecord& f : frames)
    if (f.after_selection) seq.push_back(&f);
  std::size_t i = 0;
  while (i < seq.size()) {
    if (seq[i]->visible_fraction >= p.occlusion_visible_fraction) {
      ++i;
      continue;
    }
    const double start = seq[i]->t_capture_s;
    std::size_t j = i;
    while (j < seq.size() && seq[j]->visible_fraction < p.reappear_visible_fraction) ++j;
    // The hidden part of the spell: captures under the occlusion threshold.
    double hidden_end = start;
    for (std::size_t k = i; k < j; ++k)
      if (seq[k]->visible_fraction < p.occlusion_visible_fraction) hidden_end = seq[k]->t_capture_s;
    const double frame_dt = seq.size() > 1 ? (seq.back()->t_capture_s - seq.front()->t_capture_s) / (seq.size() - 1) : 0.0;
    if (hidden_end - start + frame_dt >= p.occlusion_min_s) {
      ++m.occlusions;
      if (j < seq.size()) {
        const double end = seq[j]->t_capture_s;
        for (std::size_t k = j; k < seq.size() && seq[k]->t_capture_s - end <= p.reacquire_timeout_s; ++k) {
          if (seq[k]->correct) {
            ++m.reacquired_occlusions;
            m.reacquisition_time_s.push_back(seq[k]->t_capture_s - end);
            break;
          }
        }
      }
    }
    i = std::max(j, i + 1);
  }

  // Control steps.
  double dist_sq = 0, pos_sq = 0, rel_sq = 0, vel_sq = 0, dest_sq = 0, dsum = 0;
  int64_t n_active = 0, n_est = 0, n_obs = 0, n_fol = 0, n_hold = 0, n_await = 0;
  m.min_distance_m = std::numeric_limits<double>::infinity();
  m.max_distance_m = 0.0;
  const ControlRecord* prev = nullptr;
  for (const ControlRecord& c : control) {
    if (!c.active) continue;
    ++n_active;
    if (c.lost_stage == control::LostStage::kAwaitOperator) ++n_await;
    const double e = excursion_from_band(c.true_distance_m, c.true_band);
    dist_sq += e * e;
    dsum += c.true_distance_m;
    m.min_distance_m = std::min(m.min_distance_m, c.true_distance_m);
    m.max_distance_m = std::max(m.max_distance_m, c.true_distance_m);
    if (c.estimate_valid) {
      ++n_est;
      pos_sq += (c.p_world_target_est_m - c.p_world_target_m).squaredNorm();
      rel_sq += ((c.p_world_target_est_m - c.p_world_uav_nav_m) - (c.p_world_target_m - c.p_world_uav_m)).squaredNorm();
      vel_sq += (c.v_world_target_est_m_s - c.v_world_target_m_s).squaredNorm();
      const double de = c.estimated_distance_m - c.true_distance_m;
      dest_sq += de * de;
    }
    switch (c.mode) {
      case control::TrackingMode::kObserving:
        ++n_obs;
        break;
      case control::TrackingMode::kFollowing:
        ++n_fol;
        break;
      case control::TrackingMode::kHold:
        ++n_hold;
        break;
    }
    if (prev) {
      m.command_total_variation +=
          std::hypot(c.command.vx_m_s - prev->command.vx_m_s, c.command.vy_m_s - prev->command.vy_m_s);
      m.yaw_rate_total_variation_rad_s += std::abs(c.command.yaw_rate_rad_s - prev->command.yaw_rate_rad_s);
    }
    prev = &c;
  }
  if (n_active == 0) m.min_distance_m = 0.0;
  {
    // The sent set-points in world NED: total variation per second, peak acceleration and jerk.
    double tv = 0.0, t_first = 0.0, t_last = 0.0;
    bool have_u = false, have_a = false;
    Vec2 u_prev{0, 0}, a_prev{0, 0};
    double t_prev = 0.0;
    for (const ControlRecord& c : control) {
      if (!c.active) continue;
      const Vec2 u = c.v_world_sent_m_s;
      if (have_u && c.t_s > t_prev) {
        const double dt = c.t_s - t_prev;
        tv += (u - u_prev).norm();
        const Vec2 a = (u - u_prev) / dt;
        m.command_peak_accel_m_s2 = std::max(m.command_peak_accel_m_s2, a.norm());
        if (have_a) m.command_peak_jerk_m_s3 = std::max(m.command_peak_jerk_m_s3, (a - a_prev).norm() / dt);
        a_prev = a;
        have_a = true;
      }
      if (!have_u) t_first = c.t_s;
      t_last = c.t_s;
      u_prev = u;
      t_prev = c.t_s;
      have_u = true;
    }
    if (t_last > t_first) m.command_total_variation_m_s2 = tv / (t_last - t_first);
  }
  m.following_distance_rmse_m = rms(dist_sq, n_active);
  m.target_position_rmse_m = rms(pos_sq, n_est);
  m.target_velocity_rmse_m_s = rms(vel_sq, n_est);
  m.relative_position_rmse_m = rms(rel_sq, n_est);
  m.distance_estimate_rmse_m = rms(dest_sq, n_est);
  m.mean_distance_m = n_active > 0 ? dsum / n_active : 0.0;
  if (n_active > 0) {
    m.observing_fraction = static_cast<double>(n_obs) / n_active;
    m.following_fraction = static_cast<double>(n_fol) / n_active;
    m.hold_fraction = static_cast<double>(n_hold) / n_active;
    m.await_operator_fraction = static_cast<double>(n_await) / n_active;
  }
  if (!control.empty()) m.duration_s = control.back().t_s - control.front().t_s;
  return m;
}

Spread spread(const std::vector<double>& values) {
  Spread s;
  if (values.empty()) return s;
  s.min = *std::min_element(values.begin(), values.end());
  s.max = *std::max_element(values.begin(), values.end());
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  return s;
}

}  // namespace skytrack::closed_loop

// The pipeline's false-lock monitor; see false_lock_monitor.hpp.
#include "skytrack/pipeline/false_lock_monitor.hpp"

namespace skytrack::pipeline {

const char* to_string(FalseLockReason r) {
  switch (r) {
    case FalseLockReason::kNone: return "none";
    case FalseLockReason::kStatic: return "static";
    case FalseLockReason::kStaticAppearance: return "static+appearance";
    case FalseLockReason::kStaticParallax: return "static+parallax";
    case FalseLockReason::kAppearance: return "appearance";
  }
  return "?";
}

void FalseLockMonitor::reset() {
  have_spell_ = false;
  outlier_ = false;
  low_ = false;
  n_ = 0;
  sum_p_ = Vec2(0, 0);
}

void FalseLockMonitor::start_spell(const FalseLockInput& in) {
  have_spell_ = true;
  spell_start_ = last_in_spell_ = in.t;
  sum_p_ = *in.p_world_m;
  n_ = 1;
  vehicle_start_ = in.p_world_vehicle_m;
  centred_ = in.image_error_px <= params_.centred_max_px;
  outlier_ = false;
}

FalseLockVerdict FalseLockMonitor::update(const FalseLockInput& in) {
  FalseLockVerdict v;
  if (!params_.enabled) return v;
  // (b) appearance.
  if (in.similarity) {
    if (*in.similarity < params_.appearance_min_similarity) {
      if (!low_) low_since_ = in.t;
      low_ = true;
    } else {
      low_ = false;
    }
  }
  // (a) static: a gap without frames ends the spell.
  if (have_spell_ && to_seconds(in.t - last_seen_) > params_.max_gap_s) have_spell_ = false;
  last_seen_ = in.t;
  if (in.p_world_m) {
    const bool slow = !in.v_world_est_m_s || in.v_world_est_m_s->norm() <= params_.static_speed_m_s;
    if (!have_spell_) {
      if (slow) start_spell(in);
    } else {
      const Vec2 mean = sum_p_ / n_;
      if (slow && (*in.p_world_m - mean).norm() <= params_.static_radius_m) {
        sum_p_ += *in.p_world_m;
        ++n_;
        last_in_spell_ = in.t;
        outlier_ = false;
        if (in.image_error_px > params_.centred_max_px) centred_ = false;
      } else {
        if (!outlier_) outlier_since_ = in.t;
        outlier_ = true;
        if (to_seconds(in.t - outlier_since_) >= params_.outlier_tolerance_s) {
          have_spell_ = false;
          if (slow) start_spell(in);
        }
      }
    }
  }
  v.appearance_low_s = low_ ? to_seconds(in.t - low_since_) : 0.0;
  if (have_spell_) {
    v.static_s = to_seconds(last_in_spell_ - spell_start_);
    v.vehicle_travel_m = (in.p_world_vehicle_m - vehicle_start_).norm();
    v.centred = centred_;
    v.p_world_m = sum_p_ / n_;
  }
  const bool appearance = low_ && v.appearance_low_s >= params_.appearance_low_s;
  const bool parallax = have_spell_ && v.centred && v.vehicle_travel_m >= params_.vehicle_travel_m;
  if (v.static_s >= params_.static_alone_s) {
    v.reason = FalseLockReason::kStatic;
  } else if (v.static_s >= params_.static_with_evidence_s && appearance) {
    v.reason = FalseLockReason::kStaticAppearance;
  } else if (v.static_s >= params_.static_with_evidence_s && parallax) {
    v.reason = FalseLockReason::kStaticParallax;
  } else if (params_.appearance_alone_s > 0.0 && low_ && v.appearance_low_s >= params_.appearance_alone_s) {
    v.reason = FalseLockReason::kAppearance;
  }
  v.fired = v.reason != FalseLockReason::kNone;
  if (v.fired) reset();
  return v;
}

}  // namespace skytrack::pipeline

// The loss state machine of skytrack's KCF; see loss_monitor.hpp.
#include "skytrack/vision/loss_monitor.hpp"

namespace skytrack::vision {

void LossMonitor::reset(double evidence) {
  lost_ = false;
  peak_average_ = 0.0;
  reference_peak_ = 0.0;
  evidence_ = evidence_average_ = evidence;
  low_evidence_frames_ = 0;
}

LossVerdict LossMonitor::assess(double peak, double evidence, double visible_fraction) {
  LossVerdict v;
  const bool sudden_drop = peak_average_ > 0.0 && peak < params_.relative_loss_factor * peak_average_;
  // Occlusion by colour: the target's colours leave the box (see kcf_tracker.hpp).
  v.colour_checks = colour_checks_active();
  const bool evidence_checks = v.colour_checks && (reference_peak_ <= 0.0 || peak < params_.occlusion_peak_factor * reference_peak_);
  evidence_ = evidence;
  const bool evidence_low = evidence_checks && evidence_ < params_.occlusion_evidence_factor * evidence_average_;
  low_evidence_frames_ = evidence_low ? low_evidence_frames_ + 1 : 0;
  const bool occluded = evidence_low && low_evidence_frames_ >= params_.occlusion_frames;
  v.hold = evidence_checks && evidence_ < params_.occlusion_hold_factor * evidence_average_;
  if (peak < params_.loss_threshold || sudden_drop || occluded || visible_fraction < params_.min_visible_fraction) {
    lost_ = true;
    v.status = TrackStatus::kLost;
    return v;
  }
  if (!v.hold) {
    const double a = params_.peak_average_rate;
    peak_average_ = peak_average_ > 0.0 ? (1.0 - a) * peak_average_ + a * peak : peak;
    reference_peak_ = reference_peak_ > 0.0 ? (1.0 - a) * reference_peak_ + a * peak : peak;
  }
  const bool uncertain = peak < params_.uncertain_threshold || v.hold;
  v.status = uncertain ? TrackStatus::kUncertain : TrackStatus::kTracking;
  if (!uncertain) {
    const double a = params_.evidence_average_rate;
    evidence_average_ = (1.0 - a) * evidence_average_ + a * evidence_;
  }
  return v;
}

void LossMonitor::reacquired(double peak) {
  lost_ = false;
  peak_average_ = peak;
  if (!params_.keep_reference_peak) reference_peak_ = peak;
  low_evidence_frames_ = 0;
}

}  // namespace skytrack::vision

#pragma once
// The loss state machine of skytrack's KCF: tracking, uncertain and lost, from the response peak and
// the box's colour evidence of each tracked frame (seed 000, section III-B, and the colour occlusion
// check of kcf_tracker.hpp's header).
//
// While not lost, each frame's assess():
//   lost       when the peak falls under loss_threshold, or under relative_loss_factor x its running
//              average (a sudden occlusion), or the box is less than min_visible_fraction inside the
//              image, or the colour evidence stayed under occlusion_evidence_factor x its running
//              average for occlusion_frames frames in a row (consecutive observations, hence frames);
//   uncertain  (hold) the evidence is under occlusion_hold_factor x its average: nothing learns;
//   uncertain  the peak is under uncertain_threshold;
//   tracking   otherwise.
// The colour checks count only while the evidence average reaches min_colour_evidence (the target's
// colours set it apart) and the peak is under occlusion_peak_factor x the reference peak (a running
// average of the peak that, with keep_reference_peak, survives a re-detection). The averages learn on
// frames that do not hold (peak) and on tracking frames (evidence). lost -> tracking/uncertain only by
// reacquired(), when the re-detector accepts a candidate.
//
// Reads the loss-detection and colour-evidence fields of KcfParams.

#include "skytrack/vision/kcf_params.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {

struct LossVerdict {
  TrackStatus status = TrackStatus::kTracking;  // this frame's status (kLost: the target was just lost)
  bool hold = false;                            // the colours say a partial occlusion: nothing learns
  bool colour_checks = false;                   // the colour checks ran this frame (colour_checks_active() before it)
};

class LossMonitor {
 public:
  explicit LossMonitor(const KcfParams& params) : params_(params) {}

  // A new target, whose box shows colour evidence `evidence` against its surroundings.
  void reset(double evidence);
  // One frame while not lost: the response peak at the found position, the evidence of the box there
  // and the share of the box inside the image. Not to be called while lost().
  LossVerdict assess(double peak, double evidence, double visible_fraction);
  // The re-detector accepted a candidate with response peak `peak`: tracking again.
  void reacquired(double peak);
  // Lost for a reason the monitor does not see itself (the appearance check, appearance_verifier.hpp).
  void lose() { lost_ = true; }
  // The caller rejected what the tracker follows (Tracker::declare_lost): lost, as after a loss of its own.
  void declare_lost() {
    lost_ = true;
    low_evidence_frames_ = 0;
  }

  [[nodiscard]] bool lost() const { return lost_; }
  // The colour checks apply: they are on and the evidence average shows the target's colours.
  [[nodiscard]] bool colour_checks_active() const {
    return params_.occlusion_evidence_factor > 0.0 && evidence_average_ >= params_.min_colour_evidence;
  }
  [[nodiscard]] double peak_average() const { return peak_average_; }      // 0: none yet
  [[nodiscard]] double reference_peak() const { return reference_peak_; }  // 0: none yet
  [[nodiscard]] double evidence() const { return evidence_; }              // of the last assessed box
  [[nodiscard]] double evidence_average() const { return evidence_average_; }
  [[nodiscard]] int low_evidence_frames() const { return low_evidence_frames_; }

 private:
  KcfParams params_;
  bool lost_ = false;
  double peak_average_ = 0.0;      // running average of the response peak while tracking (0: none yet)
  double reference_peak_ = 0.0;    // the same average, kept through a re-detection with keep_reference_peak
  double evidence_ = 0.0;          // the last box's evidence
  double evidence_average_ = 0.0;  // its running average while tracking
  int low_evidence_frames_ = 0;    // frames in a row under occlusion_evidence_factor x the average
};

}  // namespace skytrack::vision

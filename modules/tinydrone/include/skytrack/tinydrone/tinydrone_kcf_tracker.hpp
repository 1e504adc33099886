#pragma once
// Beyond seed 004: the project's KCF (skytrack::vision::KcfTracker, with its DSST scale, loss
// detection and re-detection) joins the framework's optical-flow and histogram trackers and Kalman
// predictor, under the refinement of Fig. 2 generalised in consensus.hpp. Registered as
// `tinydrone-kcf`, the project's recommended tracker for small targets.
//
// Why: seed 004's Table 2/3 show KCF with the lowest centre error and the fewest succeeded frames,
// the framework with the opposite. KCF anchors the position to an appearance model (no drift, a
// sub-pixel centre, a scale estimate) but loses a tiny target on clutter or a fast camera; the
// optical-flow tracker follows any motion but drifts; the histogram tracker re-finds a target that
// both lost near the prediction. The consensus keeps the best box that another source confirms and
// restarts the trackers that disagree with it.
//
// Each frame (all of it in the image's pixels):
//  - the predictor gives B_P; KCF, optical flow and histogram give their boxes (KCF none when it
//    reports lost);
//  - KCF confident (status tracking): its box is the output (sub-pixel, scaled, anchored to an
//    appearance model), unless optical flow and histogram agree with each other and with the
//    trajectory, away from KCF, for kcf_dissent_frames frames in a row: KCF drifted, the output is
//    the optical-flow box and KCF restarts there;
//  - KCF uncertain or lost: the consensus (consensus.hpp) decides between KCF's box, optical flow,
//    histogram and B_P. While KCF reports lost no frame is a confirmed one, and after
//    max_kcf_lost_frames such frames in a row (a short bridge over KCF's false alarms: a true
//    absence must read lost for the state-accuracy metric) the framework declares the target lost;
//  - the output updates the others: optical flow that disagrees with a confirmed output restarts on
//    it (Fig. 2 rule 2 generalised), otherwise its box moves to the output; the histogram model is
//    fine-tuned periodically from positive points that agree; the predictor is corrected with the
//    output, or restarted there when two trackers outvoted it;
//  - lost: status lost until KCF re-detects the target with a tracking-grade peak (optical flow and
//    luminance agree on background too easily to be trusted alone); without KCF (ablation), until
//    the optical-flow and histogram trackers agree, the histogram searching a region that widens
//    with the time the target has been unseen.

#include <memory>
#include <optional>
#include <string>

#include "skytrack/tinydrone/consensus.hpp"
#include "skytrack/tinydrone/histogram_tracker.hpp"
#include "skytrack/tinydrone/kalman_predictor.hpp"
#include "skytrack/tinydrone/optical_flow_tracker.hpp"
#include "skytrack/vision/kcf_tracker.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::tinydrone {

struct TinyDroneKcfParams {
  OpticalFlowParams optical_flow;  // seed 004 section 3.1 (same defaults as tinydrone)
  HistogramParams histogram;       // seed 004 section 3.2
  KalmanParams kalman;             // seed 004 section 3.3
  vision::KcfParams kcf;           // the project's KCF (vision/kcf_tracker.hpp), its own defaults
  ConsensusParams refinement;      // consensus.hpp
  bool use_kcf = true;             // ablation switches: each ingredient can be left out
  bool use_optical_flow = true;
  bool use_histogram = true;
  bool use_predictor = true;       // without it B_P is the last output
  bool reinit_kcf = true;          // a confident KCF outvoted by optical flow + histogram + trajectory restarts where they are
  int kcf_dissent_frames = 5;      // ... after this many frames in a row; chosen on: shared-15, issue 4 (c6be967)
  bool kcf_size = true;            // the output takes KCF's (DSST) size when KCF gives it; else the size stays the initial one
  int max_kcf_lost_frames = 5;     // frames in a row KCF may report lost while the others bridge (its false alarms), then the target is lost; tuned on: shared-15, issue 4 (2534bcb)
  double lost_search_growth = 0.2; // while lost, the histogram search region grows by this times its size per frame; implementation choice
  double lost_search_max_factor = 8.0;  // ... up to this times its tracking size

  template <class V>
  void visit(V& v) {
    v.section("optical_flow", optical_flow);
    v.section("histogram", histogram);
    v.section("kalman", kalman);
    v.section("kcf", kcf);
    v.section("refinement", refinement);
    v.field("use_kcf", use_kcf);
    v.field("use_optical_flow", use_optical_flow);
    v.field("use_histogram", use_histogram);
    v.field("use_predictor", use_predictor);
    v.field("reinit_kcf", reinit_kcf);
    v.field("kcf_dissent_frames", kcf_dissent_frames, 1, 100000);
    v.field("kcf_size", kcf_size);
    v.field("max_kcf_lost_frames", max_kcf_lost_frames, 1, 100000);
    v.field("lost_search_growth", lost_search_growth, 0.0, 100.0);
    v.field("lost_search_max_factor", lost_search_max_factor, 1.0, 1000.0);
  }
};

// Indices of the candidates in the consensus, in priority order.
enum CandidateIndex : int { kKcfCandidate = 0, kOpticalFlowCandidate = 1, kHistogramCandidate = 2 };

struct KcfFrameworkTrace {
  cv::Rect2d predicted_px;
  std::optional<cv::Rect2d> kcf, optical_flow, histogram;
  ConsensusResult consensus;
  bool lost_mode = false;     // the framework was searching for a lost target in this frame
  bool reacquired = false;    // ... and found it
};

class TinyDroneKcfTracker final : public vision::Tracker {
 public:
  // params.kcf must pass vision::validate() (an invariant check otherwise); use create() for untrusted params.
  explicit TinyDroneKcfTracker(const TinyDroneKcfParams& params = {}, std::string name = "tinydrone-kcf");
  static Result<std::unique_ptr<TinyDroneKcfTracker>> create(const TinyDroneKcfParams& params,
                                                             std::string name = "tinydrone-kcf");

  [[nodiscard]] std::string name() const override { return name_; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                                      const std::optional<vision::TrackHint>& prior = std::nullopt) override;
  [[nodiscard]] cv::Mat response_map() const override { return kcf_ ? kcf_->response_map() : cv::Mat(); }
  // The caller's false-lock verdict: the framework goes lost and searches (update_lost), its KCF
  // relearns the target and re-detects (KcfTracker::declare_lost). False before init().
  bool declare_lost(Timestamp t_capture) override;

  [[nodiscard]] const KcfFrameworkTrace& last_trace() const { return trace_; }
  [[nodiscard]] bool lost() const { return lost_; }

 private:
  Result<vision::TrackOutput> update_lost(const cv::Mat& frame, Timestamp t_capture, const cv::Mat& grey);
  void maintain(const cv::Mat& grey, const ConsensusResult& r);

  TinyDroneKcfParams params_;
  std::string name_;
  std::unique_ptr<vision::KcfTracker> kcf_;
  OpticalFlowTracker optical_flow_;
  HistogramTracker histogram_;
  KalmanPredictor predictor_;
  Consensus consensus_;
  bool histogram_ready_ = false;
  bool initialized_ = false;
  bool lost_ = false;
  int kcf_dissent_run_ = 0;     // frames in a row that optical flow + histogram outvoted a confident KCF
  long frames_ = 0;
  int lost_frames_ = 0;         // frames since the target was declared lost
  int kcf_lost_run_ = 0;        // frames in a row that KCF reported lost while the framework tracked
  cv::Size2d size0_px_;
  cv::Rect2d last_output_;
  cv::Rect2d last_confirmed_;
  KcfFrameworkTrace trace_;
};

// Registers `tinydrone-kcf` and its ablations (`tinydrone-kcf-no-kcf`, `-no-of`, `-no-histogram`,
// `-no-predictor`, `-no-mutual`, `-no-kcf-reinit`, `-fixed-size`). Each takes a TinyDroneKcfParams
// YAML map.
void register_tinydrone_kcf_trackers(vision::TrackerRegistry& registry);

}  // namespace skytrack::tinydrone

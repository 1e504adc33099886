#pragma once
// The tiny-drone tracking framework of seed 004 (Son et al. 2021), Fig. 1: an optical-flow tracker
// (section 3.1) and a histogram tracker (section 3.2), a Kalman predictor (section 3.3) and the
// refinement process that decides the target between them (section 3.4, Fig. 2), behind the
// project's Tracker interface as `tinydrone`.
//
// Each frame: the predictor gives B_P; the optical-flow tracker follows its points to B_OF; the
// histogram tracker searches around B_P for B_H; the refinement decides the output and orders the
// re-initialisations; the output then updates the predictor (measurement update) and the trackers
// (corner replenishment, model fine-tuning).
//
// Status: tracking when the output is a tracker's box that agrees with the trajectory (Fig. 2
// rules 1 and 2), uncertain on a mistracking decision (rules 3 and 4: one or both trackers disagree
// with the trajectory), lost on the frame where a run of mistracking decisions makes the framework
// declare a tracking failure and restart every process. Confidence: the share of the two trackers
// that agree with the prediction (1, 0.5 or 0).

#include <memory>
#include <optional>
#include <string>

#include "skytrack/tinydrone/histogram_tracker.hpp"
#include "skytrack/tinydrone/kalman_predictor.hpp"
#include "skytrack/tinydrone/optical_flow_tracker.hpp"
#include "skytrack/tinydrone/refinement.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::tinydrone {

struct TinyDroneParams {
  OpticalFlowParams optical_flow;  // section 3.1
  HistogramParams histogram;       // section 3.2
  KalmanParams kalman;             // section 3.3, eq. 7-12
  RefinementParams refinement;     // section 3.4, eq. 13-14, Fig. 2
  bool use_histogram = true;       // ablation switch: without it Fig. 2 keeps rules 1 and 4 (the paper's "OFKalman")
  bool use_predictor = true;       // ablation switch: without it B_P is the last output (no motion model)
  bool use_refinement = true;      // ablation switch: without it the output is B_OF alone (the paper's "OF"), lost when no point is left

  template <class V>
  void visit(V& v) {
    v.section("optical_flow", optical_flow);
    v.section("histogram", histogram);
    v.section("kalman", kalman);
    v.section("refinement", refinement);
    v.field("use_histogram", use_histogram);
    v.field("use_predictor", use_predictor);
    v.field("use_refinement", use_refinement);
  }
};

// What the framework did in the last frame, for tests and diagnostics.
struct FrameworkTrace {
  cv::Rect2d predicted_px;                 // B_P
  std::optional<cv::Rect2d> optical_flow;  // B_OF
  std::optional<cv::Rect2d> histogram;     // B_H
  RefinementResult refinement;             // decision, errors, threshold, re-initialisations
};

class TinyDroneTracker final : public vision::Tracker {
 public:
  explicit TinyDroneTracker(const TinyDroneParams& params = {}, std::string name = "tinydrone");

  [[nodiscard]] std::string name() const override { return name_; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                                      const std::optional<vision::TrackHint>& prior = std::nullopt) override;

  [[nodiscard]] const FrameworkTrace& last_trace() const { return trace_; }
  [[nodiscard]] const TinyDroneParams& params() const { return params_; }

 private:
  void restart(const cv::Mat& grey, const cv::Rect2d& box_px);

  TinyDroneParams params_;
  std::string name_;
  OpticalFlowTracker optical_flow_;
  HistogramTracker histogram_;
  KalmanPredictor predictor_;
  Refinement refinement_;
  bool histogram_ready_ = false;  // false when the target box offered no corner to model
  bool initialized_ = false;
  long frames_since_init_ = 0;
  cv::Rect2d last_output_;
  FrameworkTrace trace_;
};

// Converts a BGR or grey 8-bit frame to a grey image that the caller owns.
cv::Mat to_grey(const cv::Mat& frame);

// Registers `tinydrone` (seed 004's framework with its paper-faithful defaults) and its ablation
// variants (`tinydrone-of`, `tinydrone-no-histogram`, `tinydrone-no-predictor`). Every factory
// accepts a YAML map of TinyDroneParams overrides.
void register_tinydrone_trackers(vision::TrackerRegistry& registry);

}  // namespace skytrack::tinydrone

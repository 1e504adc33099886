#pragma once
// Refinement process of seed 004 (Son et al. 2021), section 3.4 and Fig. 2: the target decision
// between the optical-flow box B_OF, the histogram box B_H and the predicted box B_P, and the
// re-initialisations it orders.

#include <opencv2/core.hpp>

#include <optional>

namespace skytrack::tinydrone {

struct RefinementParams {
  double alpha = 1.5;                // eq. 14: threshold = alpha * diagonal of B_P; seed 004 gives no value (0.5-1 loses a jerking camera); tuned on: drones-7 of shared-15, issue 4 (c6be967)
  int max_mistracking_frames = 15;   // consecutive mistracking decisions (rules 3 and 4) that order a full re-initialisation; seed 004 gives no value (0.5 s at 30 fps: a 10-frame dropout is carried)

  template <class V>
  void visit(V& v) {
    v.field("alpha", alpha, 1e-3, 100.0);
    v.field("max_mistracking_frames", max_mistracking_frames, 1, 100000);
  }
};

// The four outcomes of Fig. 2, named after which trackers lie within the threshold of B_P.
enum class Decision {
  kBothAgree,       // E_OF < thr, E_H < thr: output B_OF
  kHistogramOnly,   // E_OF >= thr, E_H < thr: output B_H, the optical-flow tracker restarts on B_H
  kOpticalFlowOnly, // E_OF < thr, E_H >= thr: output B_OF; a mistracking decision
  kNeitherAgrees,   // E_OF >= thr, E_H >= thr: output B_P; a mistracking decision
};

const char* to_string(Decision decision);

// Eq. 13: Euclidean distance between the centres of two boxes, px.
double centre_error_px(const cv::Rect2d& a, const cv::Rect2d& b);
// Eq. 14: alpha times the diagonal of the predicted box, px.
double decision_threshold_px(const cv::Rect2d& predicted, double alpha);

struct RefinementResult {
  Decision decision = Decision::kNeitherAgrees;
  cv::Rect2d output_px;             // the framework's box for this frame
  bool reinit_optical_flow = false; // rule 2: restart the optical-flow tracker on output_px (= B_H)
  bool reinit_all = false;          // rules 3/4 repeated: restart every process on output_px
  double error_optical_flow_px = 0; // E_OF (infinite when the tracker gave no box)
  double error_histogram_px = 0;    // E_H (infinite when the tracker gave no box)
  double threshold_px = 0;          // eq. 14
  int mistracking_run = 0;          // consecutive mistracking decisions including this one (0 after a reset)
};

// Fig. 2 with its memory: the count of consecutive mistracking decisions.
class Refinement {
 public:
  explicit Refinement(const RefinementParams& params = {}) : params_(params) {}

  // One target decision. A tracker that produced no box (std::nullopt) counts as outside the
  // threshold (its error is infinite).
  RefinementResult decide(const cv::Rect2d& predicted, const std::optional<cv::Rect2d>& optical_flow,
                          const std::optional<cv::Rect2d>& histogram);
  void reset() { mistracking_run_ = 0; }
  [[nodiscard]] int mistracking_run() const { return mistracking_run_; }
  [[nodiscard]] const RefinementParams& params() const { return params_; }

 private:
  RefinementParams params_;
  int mistracking_run_ = 0;
};

}  // namespace skytrack::tinydrone

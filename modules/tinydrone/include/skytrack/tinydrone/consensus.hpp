#pragma once
// Beyond seed 004: the refinement of Fig. 2 generalised to any number of trackers (here KCF,
// optical flow and histogram), with one addition. Fig. 2 trusts the Kalman prediction B_P as the
// only judge: when the camera jerks or the target turns sharply, every tracker lands farther than
// the threshold from the prediction, the framework outputs B_P, the predictor is never corrected
// again, and the track is lost although the trackers were right. Here two trackers that agree with
// each other outvote the prediction.
//
// With thr = alpha * diagonal(B_P) (eq. 14) and the centre distance of eq. 13:
//  1. the trackers within thr of B_P agree with the trajectory. Two or more: the output is the first
//     of them in priority order (a confirmed decision). One: the output is that tracker's box; it is
//     confirmed when the tracker re-finds the target by appearance (KCF, histogram: Fig. 2 rule 2
//     counts "only the histogram agrees" as a good decision), a mistracking decision when it only
//     integrates motion (optical flow: Fig. 2 rule 3, which can drift along with the prediction).
//  2. none agrees with B_P, but two trackers lie within thr of each other: the output is the first of
//     that pair, confirmed, and the prediction is declared wrong (the predictor restarts there).
//  3. otherwise the output is B_P, a mistracking decision (Fig. 2 rule 4).
// A run of max_mistracking_frames mistracking decisions declares the target lost (Fig. 2's
// "tracking failure by mistracking").

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace skytrack::tinydrone {

struct ConsensusParams {
  double alpha = 1.5;                // eq. 14 threshold factor; tinydrone's value, tuned on: drones-7 of shared-15, issue 4 (c6be967)
  int max_mistracking_frames = 15;   // consecutive mistracking decisions that declare the target lost (as tinydrone)
  bool mutual_agreement = true;      // rule 2 above (ablation switch): two agreeing trackers outvote the prediction

  template <class V>
  void visit(V& v) {
    v.field("alpha", alpha, 1e-3, 100.0);
    v.field("max_mistracking_frames", max_mistracking_frames, 1, 100000);
    v.field("mutual_agreement", mutual_agreement);
  }
};

// One tracker's opinion for a frame.
struct Candidate {
  std::optional<cv::Rect2d> box_px;  // none when the tracker gave no box (lost, no point, no positive)
  bool appearance = false;           // re-finds the target by appearance (KCF, histogram) rather than integrating motion
};

enum class ConsensusDecision {
  kTrajectory,  // output from a tracker that agrees with the prediction
  kMutual,      // output from two trackers that agree with each other, not with the prediction
  kPrediction,  // output is the prediction
};

const char* to_string(ConsensusDecision decision);

struct ConsensusResult {
  ConsensusDecision decision = ConsensusDecision::kPrediction;
  int source = -1;                   // index of the candidate whose box is the output; -1 for the prediction
  cv::Rect2d output_px;
  bool confirmed = false;            // a good decision (ends a mistracking run)
  bool lost = false;                 // this decision completed a run of max_mistracking_frames mistracking decisions
  double threshold_px = 0.0;         // eq. 14
  std::vector<double> error_px;      // eq. 13 per candidate against B_P (infinite without a box)
  std::vector<bool> agrees;          // per candidate: within thr of the output (the output's own source included)
  int mistracking_run = 0;
};

class Consensus {
 public:
  explicit Consensus(const ConsensusParams& params = {}) : params_(params) {}
  // candidates in priority order (the first agreeing one gives the output box). With confirmable
  // false no decision of this frame is a confirmed one (the caller knows the target is unconfirmed,
  // e.g. its appearance tracker reports it lost): the mistracking run goes on.
  ConsensusResult decide(const cv::Rect2d& predicted, const std::vector<Candidate>& candidates, bool confirmable = true);
  void reset() { run_ = 0; }
  [[nodiscard]] int mistracking_run() const { return run_; }
  [[nodiscard]] const ConsensusParams& params() const { return params_; }

 private:
  ConsensusParams params_;
  int run_ = 0;
};

}  // namespace skytrack::tinydrone

#include "skytrack/tinydrone/consensus.hpp"

#include <limits>

#include "skytrack/tinydrone/refinement.hpp"

namespace skytrack::tinydrone {

const char* to_string(ConsensusDecision decision) {
  switch (decision) {
    case ConsensusDecision::kTrajectory: return "trajectory";
    case ConsensusDecision::kMutual: return "mutual";
    case ConsensusDecision::kPrediction: return "prediction";
  }
  return "prediction";
}

ConsensusResult Consensus::decide(const cv::Rect2d& predicted, const std::vector<Candidate>& candidates, bool confirmable) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t n = candidates.size();
  ConsensusResult r;
  r.threshold_px = decision_threshold_px(predicted, params_.alpha);  // eq. 14
  r.error_px.assign(n, kInf);
  r.agrees.assign(n, false);
  std::vector<std::size_t> with_trajectory;
  for (std::size_t i = 0; i < n; ++i) {
    if (!candidates[i].box_px) continue;
    r.error_px[i] = centre_error_px(predicted, *candidates[i].box_px);  // eq. 13
    if (r.error_px[i] < r.threshold_px) with_trajectory.push_back(i);
  }

  if (!with_trajectory.empty()) {
    const std::size_t s = with_trajectory.front();
    r.decision = ConsensusDecision::kTrajectory;
    r.source = static_cast<int>(s);
    r.output_px = *candidates[s].box_px;
    r.confirmed = with_trajectory.size() >= 2 || candidates[s].appearance;
  } else {
    int a = -1;
    if (params_.mutual_agreement) {
      for (std::size_t i = 0; i < n && a < 0; ++i) {
        if (!candidates[i].box_px) continue;
        for (std::size_t j = i + 1; j < n; ++j) {
          if (candidates[j].box_px && centre_error_px(*candidates[i].box_px, *candidates[j].box_px) < r.threshold_px) {
            a = static_cast<int>(i);
            break;
          }
        }
      }
    }
    if (a >= 0) {
      r.decision = ConsensusDecision::kMutual;
      r.source = a;
      r.output_px = *candidates[static_cast<std::size_t>(a)].box_px;
      r.confirmed = true;
    } else {
      r.decision = ConsensusDecision::kPrediction;
      r.source = -1;
      r.output_px = predicted;
      r.confirmed = false;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    r.agrees[i] = candidates[i].box_px && centre_error_px(r.output_px, *candidates[i].box_px) < r.threshold_px;

  r.confirmed = r.confirmed && confirmable;
  run_ = r.confirmed ? 0 : run_ + 1;
  r.mistracking_run = run_;
  if (run_ >= params_.max_mistracking_frames) {
    r.lost = true;
    run_ = 0;
  }
  return r;
}

}  // namespace skytrack::tinydrone

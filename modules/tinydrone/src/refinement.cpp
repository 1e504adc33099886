#include "skytrack/tinydrone/refinement.hpp"

#include <cmath>
#include <limits>

namespace skytrack::tinydrone {

const char* to_string(Decision decision) {
  switch (decision) {
    case Decision::kBothAgree: return "both-agree";
    case Decision::kHistogramOnly: return "histogram-only";
    case Decision::kOpticalFlowOnly: return "optical-flow-only";
    case Decision::kNeitherAgrees: return "neither-agrees";
  }
  return "neither-agrees";
}

double centre_error_px(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double dx = (a.x + 0.5 * a.width) - (b.x + 0.5 * b.width);
  const double dy = (a.y + 0.5 * a.height) - (b.y + 0.5 * b.height);
  return std::sqrt(dx * dx + dy * dy);
}

double decision_threshold_px(const cv::Rect2d& predicted, double alpha) {
  return std::sqrt(predicted.width * predicted.width + predicted.height * predicted.height) * alpha;
}

RefinementResult Refinement::decide(const cv::Rect2d& predicted, const std::optional<cv::Rect2d>& optical_flow,
                                    const std::optional<cv::Rect2d>& histogram) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  RefinementResult r;
  r.threshold_px = decision_threshold_px(predicted, params_.alpha);
  r.error_optical_flow_px = optical_flow ? centre_error_px(predicted, *optical_flow) : kInf;
  r.error_histogram_px = histogram ? centre_error_px(predicted, *histogram) : kInf;
  const bool of_ok = r.error_optical_flow_px < r.threshold_px;
  const bool h_ok = r.error_histogram_px < r.threshold_px;

  if (of_ok && h_ok) {
    r.decision = Decision::kBothAgree;
    r.output_px = *optical_flow;
  } else if (!of_ok && h_ok) {
    r.decision = Decision::kHistogramOnly;
    r.output_px = *histogram;
    r.reinit_optical_flow = true;
  } else if (of_ok && !h_ok) {
    r.decision = Decision::kOpticalFlowOnly;
    r.output_px = *optical_flow;
  } else {
    r.decision = Decision::kNeitherAgrees;
    r.output_px = predicted;
  }

  // Fig. 2: rules 3 and 4 are the mistracking decisions; when they occur continuously the framework
  // has failed and every process restarts. Seed 004 states the rule for each decision ("when this
  // decision occurs continuously", "likewise"); we count a run of either kind together, so that an
  // alternation of the two, which is just as much a failure, also ends in a restart.
  const bool mistracking = r.decision == Decision::kOpticalFlowOnly || r.decision == Decision::kNeitherAgrees;
  mistracking_run_ = mistracking ? mistracking_run_ + 1 : 0;
  r.mistracking_run = mistracking_run_;
  if (mistracking_run_ >= params_.max_mistracking_frames) {
    r.reinit_all = true;
    mistracking_run_ = 0;
  }
  return r;
}

}  // namespace skytrack::tinydrone

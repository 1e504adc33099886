#include "skytrack/tinydrone/tinydrone_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <utility>

#include "skytrack/core/params.hpp"

namespace skytrack::tinydrone {

cv::Mat to_grey(const cv::Mat& frame) {
  cv::Mat grey;
  if (frame.channels() == 3)
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else
    grey = frame.clone();  // a frame source may reuse its buffer: the trackers keep the previous frame
  return grey;
}

TinyDroneTracker::TinyDroneTracker(const TinyDroneParams& params, std::string name)
    : params_(params),
      name_(std::move(name)),
      optical_flow_(params.optical_flow),
      histogram_(params.histogram),
      predictor_(params.kalman),
      refinement_(params.refinement) {}

void TinyDroneTracker::restart(const cv::Mat& grey, const cv::Rect2d& box) {
  // Every process starts again on box: fresh corners, a fresh model, a predictor at rest.
  ignore_failure(optical_flow_.init(grey, box), "grey is CV_8UC1 and box has a positive size: it does not fail");
  if (params_.use_histogram) {
    // A box without corners keeps the previous model rather than none (an empty model finds nothing).
    histogram_ready_ = histogram_.init(grey, box).ok() || histogram_ready_;
  }
  ignore_failure(predictor_.init(box), "box has a positive size: it does not fail");
  refinement_.reset();
  frames_since_init_ = 0;
  last_output_ = box;
}

Status TinyDroneTracker::init(const cv::Mat& frame, Timestamp /*t_capture*/, const cv::Rect2d& box) {
  if (auto s = vision::validate_init(frame, box); !s) return s;
  const cv::Mat grey = to_grey(frame);
  histogram_ready_ = false;
  restart(grey, box);
  initialized_ = true;
  trace_ = {};
  return {};
}

Result<vision::TrackOutput> TinyDroneTracker::update(const cv::Mat& frame, Timestamp /*t_capture*/,
                                                     const std::optional<vision::TrackHint>& /*prior*/) {
  if (!initialized_) return make_error(ErrorCode::kFailedPrecondition, name_ + ": update() before init()");
  if (auto s = vision::validate_frame(frame); !s) return s.error();
  const cv::Mat grey = to_grey(frame);
  ++frames_since_init_;
  vision::TrackOutput out;

  // Fig. 1: prediction, then the two trackers.
  trace_ = {};
  trace_.predicted_px = params_.use_predictor ? predictor_.predict() : last_output_;
  trace_.optical_flow = optical_flow_.track(grey);

  if (!params_.use_refinement) {
    // Ablation "OF" (seed 004 Fig. 3): the optical-flow tracker alone.
    if (trace_.optical_flow) {
      last_output_ = *trace_.optical_flow;
      if (frames_since_init_ % params_.optical_flow.replenish_period_frames == 0)
        optical_flow_.replenish(grey, last_output_);
      out.status = vision::TrackStatus::kTracking;
      out.confidence = 1.0;
    } else {
      out.status = vision::TrackStatus::kLost;
      out.confidence = 0.0;
    }
    out.box_px = last_output_;
    return out;
  }

  if (params_.use_histogram && histogram_ready_) trace_.histogram = histogram_.track(grey, trace_.predicted_px);
  // Without the histogram tracker (ablation) the optical-flow box stands for both trackers, so that
  // Fig. 2 reduces to its rules 1 (output B_OF) and 4 (output B_P, restart when repeated).
  const std::optional<cv::Rect2d>& second = params_.use_histogram ? trace_.histogram : trace_.optical_flow;
  const RefinementResult r = refinement_.decide(trace_.predicted_px, trace_.optical_flow, second);
  trace_.refinement = r;

  if (r.reinit_all) {
    // Fig. 2: continuous mistracking is a tracking failure; all processes are initialised (on the
    // box decided for this frame, the only one the framework has).
    restart(grey, r.output_px);
    out.box_px = r.output_px;
    out.status = vision::TrackStatus::kLost;
    out.confidence = 0.0;
    return out;
  }

  if (r.reinit_optical_flow) ignore_failure(optical_flow_.init(grey, r.output_px), "Fig. 2 rule 2: restart on B_H; a degenerate one keeps the old flow");

  // The output updates the predictor (eq. 4-6 with z = output, eq. 8). On rule 4 the output is the
  // prediction itself: z = H x^- leaves the state unchanged, so we skip the update and let the
  // covariance grow with the time the target goes unobserved.
  if (params_.use_predictor && r.decision != Decision::kNeitherAgrees) predictor_.correct(r.output_px);

  // ...and the trackers (sections 3.1, 3.2): periodic corner replenishment and model fine-tuning, from
  // a box a tracker found (not from a bare prediction, which would teach them the background), the
  // model only from positive points that agreed with the trajectory.
  if (r.decision != Decision::kNeitherAgrees && frames_since_init_ % params_.optical_flow.replenish_period_frames == 0)
    optical_flow_.replenish(grey, r.output_px);
  if (params_.use_histogram && (r.decision == Decision::kBothAgree || r.decision == Decision::kHistogramOnly) &&
      frames_since_init_ % params_.histogram.update_period_frames == 0)
    histogram_.update_model(r.output_px);

  last_output_ = r.output_px;
  out.box_px = r.output_px;
  switch (r.decision) {
    case Decision::kBothAgree:
      out.status = vision::TrackStatus::kTracking;
      out.confidence = 1.0;
      break;
    case Decision::kHistogramOnly:
      out.status = vision::TrackStatus::kTracking;
      out.confidence = 0.5;
      break;
    case Decision::kOpticalFlowOnly:
      out.status = vision::TrackStatus::kUncertain;
      out.confidence = 0.5;
      break;
    case Decision::kNeitherAgrees:
      out.status = vision::TrackStatus::kUncertain;
      out.confidence = 0.0;
      break;
  }
  return out;
}

namespace {

void add_variant(vision::TrackerRegistry& registry, const std::string& name, const std::string& description,
                 TinyDroneParams base) {
  check_ok(registry.add(name, description, [name, base](const YAML::Node& node) -> Result<std::unique_ptr<vision::Tracker>> {
    // Overrides start from the variant's own settings, so an ablation stays an ablation.
    TinyDroneParams p = base;
    if (node && !node.IsNull()) {
      if (!node.IsMap()) return make_error(ErrorCode::kInvalidArgument, name + " parameters: expected a map");
      ParamReader reader(node, name + " parameters");
      p.visit(reader);
      reader.finish();
      if (!reader.errors().empty()) {
        std::string msg;
        for (const auto& e : reader.errors()) msg += (msg.empty() ? "" : "\n") + e;
        return make_error(ErrorCode::kInvalidArgument, msg);
      }
    }
    return std::unique_ptr<vision::Tracker>(std::make_unique<TinyDroneTracker>(p, name));
  }), "registering a built-in tinydrone tracker (a name taken twice is a bug)");
}

}  // namespace

void register_tinydrone_trackers(vision::TrackerRegistry& registry) {
  const TinyDroneParams paper;
  add_variant(registry, "tinydrone",
              "Seed 004 tiny-drone framework: optical flow + luminance histogram + Kalman predictor + refinement (Son et al. 2021)",
              paper);
  TinyDroneParams of_only = paper;
  of_only.use_refinement = false;
  add_variant(registry, "tinydrone-of", "Ablation of tinydrone: the optical-flow tracker alone (seed 004's OF)", of_only);
  TinyDroneParams no_hist = paper;
  no_hist.use_histogram = false;
  add_variant(registry, "tinydrone-no-histogram",
              "Ablation of tinydrone: optical flow + Kalman predictor + refinement (seed 004's OFKalman)", no_hist);
  TinyDroneParams no_pred = paper;
  no_pred.use_predictor = false;
  add_variant(registry, "tinydrone-no-predictor",
              "Ablation of tinydrone: both trackers and the refinement, with the last output in place of the Kalman prediction",
              no_pred);
}

}  // namespace skytrack::tinydrone

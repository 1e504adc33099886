#include "skytrack/tinydrone/tinydrone_kcf_tracker.hpp"

#include <utility>

#include "skytrack/core/check.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/tinydrone/refinement.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"

namespace skytrack::tinydrone {
namespace {

cv::Rect2d resized(const cv::Rect2d& b, const cv::Size2d& size) {
  return {b.x + 0.5 * (b.width - size.width), b.y + 0.5 * (b.height - size.height), size.width, size.height};
}

}  // namespace

TinyDroneKcfTracker::TinyDroneKcfTracker(const TinyDroneKcfParams& params, std::string name)
    : params_(params),
      name_(std::move(name)),
      optical_flow_(params.optical_flow),
      histogram_(params.histogram),
      predictor_(params.kalman),
      consensus_(params.refinement) {
  SKYTRACK_CHECK(vision::validate(params_.kcf).ok(), name_ + ": invalid KCF parameters (use create())");
}

Result<std::unique_ptr<TinyDroneKcfTracker>> TinyDroneKcfTracker::create(const TinyDroneKcfParams& params, std::string name) {
  if (auto s = vision::validate(params.kcf); !s) return make_error(s.error().code, name + ": kcf: " + s.error().message);
  if (!params.use_kcf && !params.use_optical_flow && !params.use_histogram)
    return make_error(ErrorCode::kInvalidArgument, name + ": at least one of use_kcf, use_optical_flow, use_histogram must be on");
  return std::make_unique<TinyDroneKcfTracker>(params, std::move(name));
}

Status TinyDroneKcfTracker::init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box) {
  if (auto s = vision::validate_init(frame, box); !s) return s;
  const cv::Mat grey = to_grey(frame);
  if (params_.use_kcf) {
    kcf_ = std::make_unique<vision::KcfTracker>(params_.kcf, name_ + ":kcf");
    if (auto s = kcf_->init(frame, t_capture, box); !s) return s;
  }
  check_ok(optical_flow_.init(grey, box), "optical flow after validate_init (a box without corners leaves it empty, which the consensus handles)");
  histogram_ready_ = params_.use_histogram && histogram_.init(grey, box).ok();
  check_ok(predictor_.init(box), "predictor after validate_init (a positive finite box)");
  consensus_.reset();
  size0_px_ = box.size();
  last_output_ = last_confirmed_ = box;
  lost_ = false;
  kcf_dissent_run_ = 0;
  kcf_lost_run_ = 0;
  frames_ = 0;
  trace_ = {};
  initialized_ = true;
  return {};
}

void TinyDroneKcfTracker::maintain(const cv::Mat& grey, const ConsensusResult& r) {
  const cv::Rect2d& out = r.output_px;
  const bool found = r.decision != ConsensusDecision::kPrediction;
  if (params_.use_optical_flow) {
    if (r.confirmed && !r.agrees[kOpticalFlowCandidate]) {
      ignore_failure(optical_flow_.init(grey, out), "Fig. 2 rule 2, generalised: restart on the confirmed output; a degenerate one keeps the old flow");
    } else if (r.agrees[kOpticalFlowCandidate]) {
      optical_flow_.set_box(out);
      if (frames_ % params_.optical_flow.replenish_period_frames == 0) optical_flow_.replenish(grey, out);
    }
  }
  if (params_.use_histogram && histogram_ready_ && found && r.agrees[kHistogramCandidate] &&
      frames_ % params_.histogram.update_period_frames == 0)
    histogram_.update_model(out);
  if (params_.use_predictor) {
    if (r.decision == ConsensusDecision::kMutual)
      ignore_failure(predictor_.init(out), "the prediction was wrong: restart the motion model where the trackers are; a degenerate box keeps it");
    else if (found)
      predictor_.correct(out);     // eq. 4-6; on a prediction output the state would not change (see tinydrone)
  }
}

Result<vision::TrackOutput> TinyDroneKcfTracker::update(const cv::Mat& frame, Timestamp t_capture,
                                                        const std::optional<vision::TrackHint>& /*prior*/) {
  if (!initialized_) return make_error(ErrorCode::kFailedPrecondition, name_ + ": update() before init()");
  if (auto s = vision::validate_frame(frame); !s) return s.error();
  const cv::Mat grey = to_grey(frame);
  ++frames_;
  if (lost_) return update_lost(frame, t_capture, grey);

  trace_ = {};
  trace_.predicted_px = params_.use_predictor ? predictor_.predict() : last_output_;
  vision::TrackStatus kcf_status = vision::TrackStatus::kLost;
  if (kcf_) {
    auto k = kcf_->update(frame, t_capture);
    if (!k) return k.error();
    kcf_status = k->status;
    if (k->status != vision::TrackStatus::kLost) trace_.kcf = k->box_px;
  }
  if (params_.use_optical_flow) trace_.optical_flow = optical_flow_.track(grey);
  if (histogram_ready_) trace_.histogram = histogram_.track(grey, trace_.predicted_px);

  ConsensusResult r;
  const double thr = decision_threshold_px(trace_.predicted_px, params_.refinement.alpha);  // eq. 14
  auto near = [thr](const std::optional<cv::Rect2d>& a, const cv::Rect2d& b) { return a && centre_error_px(*a, b) < thr; };
  if (kcf_ && kcf_status == vision::TrackStatus::kTracking) {
    // KCF is confident: its box (appearance-anchored, sub-pixel, scaled) is the output, unless the
    // optical-flow and histogram trackers agree with each other and with the trajectory, away from
    // KCF, for kcf_dissent_frames frames in a row: KCF then drifted onto something else and
    // restarts where they are.
    const bool dissent = near(trace_.optical_flow, trace_.predicted_px) && near(trace_.histogram, trace_.predicted_px) &&
                         centre_error_px(*trace_.optical_flow, *trace_.histogram) < thr &&
                         !near(trace_.kcf, *trace_.optical_flow) && !near(trace_.kcf, *trace_.histogram);
    kcf_dissent_run_ = dissent ? kcf_dissent_run_ + 1 : 0;
    const bool overrule = params_.reinit_kcf && kcf_dissent_run_ >= params_.kcf_dissent_frames;
    r.decision = ConsensusDecision::kTrajectory;
    r.source = overrule ? kOpticalFlowCandidate : kKcfCandidate;
    r.output_px = overrule ? *trace_.optical_flow : *trace_.kcf;
    r.confirmed = true;
    r.threshold_px = thr;
    consensus_.reset();
    if (overrule) {
      ignore_failure(kcf_->init(frame, t_capture, r.output_px), "a box mostly outside the image cannot be learnt: KCF keeps its state");
      kcf_dissent_run_ = 0;
    }
  } else {
    // KCF uncertain or lost: Fig. 2 generalised decides between the trackers and the prediction. An
    // uncertain KCF box counts as a motion-like opinion (it alone does not confirm), and a frame in
    // which KCF reports lost is never a confirmed one while KCF is on: after max_kcf_lost_frames of
    // them in a row the framework declares the target lost and waits for KCF's re-detection.
    kcf_dissent_run_ = 0;
    const std::vector<Candidate> candidates = {{trace_.kcf, false}, {trace_.optical_flow, false}, {trace_.histogram, true}};
    r = consensus_.decide(trace_.predicted_px, candidates, /*confirmable=*/!(kcf_ && kcf_status == vision::TrackStatus::kLost));
  }
  kcf_lost_run_ = kcf_ && kcf_status == vision::TrackStatus::kLost ? kcf_lost_run_ + 1 : 0;
  if (kcf_lost_run_ >= params_.max_kcf_lost_frames) {
    r.lost = true;
    kcf_lost_run_ = 0;
  }
  r.agrees.assign(3, false);
  r.agrees[kKcfCandidate] = near(trace_.kcf, r.output_px);
  r.agrees[kOpticalFlowCandidate] = near(trace_.optical_flow, r.output_px);
  r.agrees[kHistogramCandidate] = near(trace_.histogram, r.output_px);
  if (!params_.kcf_size) r.output_px = resized(r.output_px, size0_px_);
  trace_.consensus = r;

  vision::TrackOutput out;
  if (r.lost) {
    // A run of mistracking decisions: the target is gone. Report it and search.
    lost_ = true;
    lost_frames_ = 0;
    out.box_px = last_confirmed_;
    out.status = vision::TrackStatus::kLost;
    out.confidence = 0.0;
    return out;
  }
  maintain(grey, r);
  last_output_ = r.output_px;
  if (r.confirmed) last_confirmed_ = r.output_px;
  int agreeing = 0, enabled = 0;
  for (int i = 0; i < 3; ++i) {
    const bool on = i == kKcfCandidate ? params_.use_kcf : i == kOpticalFlowCandidate ? params_.use_optical_flow : params_.use_histogram;
    enabled += on ? 1 : 0;
    agreeing += on && r.agrees[static_cast<std::size_t>(i)] ? 1 : 0;
  }
  out.box_px = r.output_px;
  out.status = r.confirmed ? vision::TrackStatus::kTracking : vision::TrackStatus::kUncertain;
  out.confidence = static_cast<double>(agreeing) / enabled;  // share of the trackers that agree with the output
  return out;
}

Result<vision::TrackOutput> TinyDroneKcfTracker::update_lost(const cv::Mat& frame, Timestamp t_capture, const cv::Mat& grey) {
  trace_ = {};
  trace_.lost_mode = true;
  trace_.predicted_px = last_confirmed_;  // the last place the target was seen
  vision::TrackStatus kcf_status = vision::TrackStatus::kLost;
  if (kcf_) {
    auto k = kcf_->update(frame, t_capture);  // KCF's own re-detection runs while it reports lost
    if (!k) return k.error();
    kcf_status = k->status;
    if (k->status != vision::TrackStatus::kLost) trace_.kcf = k->box_px;
  }
  if (params_.use_optical_flow && !optical_flow_.empty()) trace_.optical_flow = optical_flow_.track(grey);
  // The target moved on while unseen: the histogram tracker searches a region that widens with time.
  ++lost_frames_;
  const double widen = std::min(params_.lost_search_max_factor, 1.0 + params_.lost_search_growth * lost_frames_);
  if (histogram_ready_) trace_.histogram = histogram_.track(grey, last_confirmed_, widen);

  // Re-acquisition. With KCF: its re-detection (or its own track) with a tracking-grade peak; the
  // motion and luminance trackers agree on background too easily to be trusted alone. Without KCF:
  // two trackers that agree with each other.
  const double thr = decision_threshold_px(last_confirmed_, params_.refinement.alpha);
  std::optional<cv::Rect2d> found;
  if (kcf_) {
    if (trace_.kcf && kcf_status == vision::TrackStatus::kTracking) found = trace_.kcf;
  } else if (trace_.optical_flow && trace_.histogram && centre_error_px(*trace_.optical_flow, *trace_.histogram) < thr) {
    found = trace_.optical_flow;
  }

  vision::TrackOutput out;
  if (!found) {
    // Keep looking: the optical-flow tracker follows what the histogram tracker found, so that the
    // next frame can tell a target (both agree) from a stray match.
    if (params_.use_optical_flow && trace_.histogram)
      ignore_failure(optical_flow_.init(grey, *trace_.histogram), "a degenerate histogram box keeps the old flow");
    out.box_px = last_confirmed_;
    out.status = vision::TrackStatus::kLost;
    out.confidence = 0.0;
    return out;
  }
  cv::Rect2d box = *found;
  if (!params_.kcf_size) box = resized(box, size0_px_);
  trace_.reacquired = true;
  lost_ = false;
  if (params_.use_optical_flow) ignore_failure(optical_flow_.init(grey, box), "a degenerate re-detection box keeps the old flow");
  ignore_failure(predictor_.init(box), "a degenerate re-detection box keeps the old motion model");
  consensus_.reset();
  last_output_ = last_confirmed_ = box;
  out.box_px = box;
  out.status = vision::TrackStatus::kTracking;
  out.confidence = 0.5;
  return out;
}

bool TinyDroneKcfTracker::declare_lost(Timestamp t_capture) {
  if (!initialized_) return false;
  if (kcf_ && !kcf_->declare_lost(t_capture)) return false;  // a KCF without re-detection could never re-acquire
  lost_ = true;
  lost_frames_ = 0;
  kcf_lost_run_ = 0;
  kcf_dissent_run_ = 0;
  return true;
}

namespace {

void add_variant(vision::TrackerRegistry& registry, const std::string& name, const std::string& description,
                 TinyDroneKcfParams base) {
  check_ok(registry.add(name, description, [name, base](const YAML::Node& node) -> Result<std::unique_ptr<vision::Tracker>> {
    TinyDroneKcfParams p = base;  // overrides start from the variant's settings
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
    auto t = TinyDroneKcfTracker::create(p, name);
    if (!t) return t.error();
    return std::unique_ptr<vision::Tracker>(std::move(*t));
  }), "registering a built-in tinydrone-kcf tracker (a name taken twice is a bug)");
}

}  // namespace

void register_tinydrone_kcf_trackers(vision::TrackerRegistry& registry) {
  const TinyDroneKcfParams full;
  add_variant(registry, "tinydrone-kcf",
              "Recommended for small targets: project KCF + seed-004 optical flow, histogram and Kalman predictor under a "
              "consensus refinement (Fig. 2 generalised)",
              full);
  struct Ablation {
    const char* suffix;
    const char* what;
    void (*apply)(TinyDroneKcfParams&);
  };
  const Ablation ablations[] = {
      {"-no-kcf", "without KCF", [](TinyDroneKcfParams& p) { p.use_kcf = false; }},
      {"-no-of", "without the optical-flow tracker", [](TinyDroneKcfParams& p) { p.use_optical_flow = false; }},
      {"-no-histogram", "without the histogram tracker", [](TinyDroneKcfParams& p) { p.use_histogram = false; }},
      {"-no-predictor", "without the Kalman predictor (B_P = last output)", [](TinyDroneKcfParams& p) { p.use_predictor = false; }},
      {"-no-mutual", "without mutual agreement (only the prediction judges, as Fig. 2)",
       [](TinyDroneKcfParams& p) { p.refinement.mutual_agreement = false; }},
      {"-no-kcf-reinit", "without restarting a confident KCF that optical flow and histogram outvote", [](TinyDroneKcfParams& p) { p.reinit_kcf = false; }},
      {"-fixed-size", "with the initial box size throughout (no KCF scale)", [](TinyDroneKcfParams& p) { p.kcf_size = false; }},
  };
  for (const auto& a : ablations) {
    TinyDroneKcfParams p = full;
    a.apply(p);
    add_variant(registry, std::string("tinydrone-kcf") + a.suffix, std::string("Ablation of tinydrone-kcf: ") + a.what, p);
  }
}

}  // namespace skytrack::tinydrone

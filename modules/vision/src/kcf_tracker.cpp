// KCF (Henriques et al. TPAMI 2015) with DSST scale, and seed 000's loss detection and re-detection:
// the composition of the correlation filter, the scale filter, the loss monitor, the re-detector and
// the colour models (see kcf_tracker.hpp).
#include "skytrack/vision/kcf_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/vision/kcf_variants.hpp"

namespace skytrack::vision {

KcfTracker::KcfTracker(KcfParams params, std::string name)
    : params_(params),
      name_(std::move(name)),
      filter_(params),
      scale_filter_(params.scale, params.grey_hog),
      loss_(params),
      redetector_(params),
      verifier_(params) {
  SKYTRACK_CHECK(validate(params_).ok(), "KcfTracker: invalid parameters (use KcfTracker::create to get the reason)");
}

Result<std::unique_ptr<KcfTracker>> KcfTracker::create(const KcfParams& params, std::string name) {
  if (auto s = validate(params); !s) return s.error();
  return std::make_unique<KcfTracker>(params, std::move(name));
}

cv::Rect2d KcfTracker::box_at(cv::Point2d centre, double scale) const {
  const cv::Size2d s = size_at(scale);
  return {centre.x - s.width / 2.0, centre.y - s.height / 2.0, s.width, s.height};
}

cv::Size2d KcfTracker::size_at(double scale) const {
  // aspect_ is 1 without aspect_adaptation (the same bits as the size times the scale).
  return {target0_px_.width * scale * aspect_, target0_px_.height * scale / aspect_};
}

double KcfTracker::visible_fraction(const cv::Rect2d& box, cv::Size image) const {
  const double area = box.area();
  return area > 0.0 ? (box & cv::Rect2d(0, 0, image.width, image.height)).area() / area : 0.0;
}

Status KcfTracker::init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box) {
  if (auto s = validate_init(frame, box); !s) return s;
  initialised_ = false;
  target0_px_ = box.size();
  centre_px_ = cv::Point2d(box.x + box.width / 2.0, box.y + box.height / 2.0);
  centre_px_.x = std::clamp(centre_px_.x, 0.0, double(frame.cols));
  centre_px_.y = std::clamp(centre_px_.y, 0.0, double(frame.rows));

  // Size and scale limits: the target stays at least min_target_side_px and at most the image.
  const double short_side = std::min(target0_px_.width, target0_px_.height);
  min_scale_ = std::min(1.0, params_.min_target_side_px / short_side);
  max_scale_ = std::max(1.0, std::min(frame.cols / target0_px_.width, frame.rows / target0_px_.height));
  scale_ = 1.0;

  filter_.init(frame, centre_px_, target0_px_);
  if (params_.scale_adaptation) {
    scale_filter_ = ScaleFilter(params_.scale, params_.grey_hog);
    scale_filter_.init(frame, centre_px_, target0_px_);
  }
  aspect_ = 1.0;
  if (params_.aspect_adaptation) {
    aspect_filter_ = ScaleFilter(params_.scale, params_.grey_hog, true);
    aspect_filter_.init(frame, centre_px_, target0_px_);
  }
  if (auto s = redetector_.reset(frame); !s) return s;
  last_box_px_ = box_at(centre_px_, scale_);
  colour_model_.reset();
  colour_model_.learn(frame, last_box_px_, 1.0);
  colour_score_average_ = colour_model_.score(frame, last_box_px_);
  evidence_model_.reset();
  evidence_model_.learn(frame, last_box_px_, 1.0);
  loss_.reset(evidence_model_.evidence(frame, last_box_px_));
  if (params_.appearance_check) verifier_.reset(frame, last_box_px_);
  low_similarity_frames_ = 0;
  similarity_.reset();
  similarity_average_ = 0.0;
  last_t_ = t_capture;
  frame_period_ = Duration(0);
  scale_phase_ = 0;
  velocity_px_ = {};
  frame.copyTo(init_frame_);  // declare_lost() relearns from it
  init_box_px_ = last_box_px_;
  initialised_ = true;
  return {};
}

CorrelationDetection KcfTracker::locate(const cv::Mat& frame) {
  CorrelationDetection best = filter_.detect(frame, centre_px_, scale_);
  const bool keep_sample = params_.train_on_detection_sample;
  if (keep_sample) filter_.sample().copyTo(best_sample_);
  const double tw = target0_px_.width * scale_, th = target0_px_.height * scale_;
  auto consider = [&](cv::Point2d p, bool need_psr) {
    const CorrelationDetection d = filter_.detect(frame, p, scale_);
    if (d.peak > best.peak && (!need_psr || d.psr >= params_.redetect_min_psr)) {
      best = d;
      filter_.response().copyTo(best_response_);
      if (keep_sample) filter_.sample().copyTo(best_sample_);
    }
  };
  filter_.response().copyTo(best_response_);
  // A fast target: also look where its recent image velocity puts it.
  if (params_.velocity_prediction && cv::norm(velocity_px_) > 0.2 * std::min(tw, th)) consider(centre_px_ + velocity_px_, false);
  // An uncertain peak (a jump of the camera, fast motion): look around, on a ring one step away.
  if (params_.local_search && best.peak < params_.uncertain_threshold) {
    const cv::Point2d c = centre_px_;
    const double sx = tw * params_.local_search_step_factor, sy = th * params_.local_search_step_factor;
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 1; ++i)
        if (i || j) consider(c + cv::Point2d(i * sx, j * sy), true);
  }
  best_response_.copyTo(response_);
  return best;
}

bool KcfTracker::redetect(const cv::Mat& frame, const TrackHint& prior, TrackOutput& out) {
  redetector_.begin_frame(frame, prior, frames_in(params_.redetect_motion_interval_s));
  // The prior's size (the range), else the re-detector's.
  const CandidateScale cs = redetector_.candidate_scale(prior, scale_, min_scale_, max_scale_);
  const double scale = cs.scale;
  if (cs.from_prior) scale_ = scale;
  const bool evidence_checks = loss_.colour_checks_active();
  const double evidence_average = loss_.evidence_average();

  // The best candidate by response peak among those whose response is a clear single peak; the
  // best one overall is what gets reported while nothing qualifies.
  // best_near: the best qualifying one near the candidate being confirmed.
  CorrelationDetection best, best_any, best_near;
  best.peak = best_any.peak = best_near.peak = -1.0;
  const double confirm_radius = params_.redetect_confirm_radius_factor * std::max(target0_px_.width, target0_px_.height) * scale;
  cv::Mat near_response;
  for (const auto& c : redetector_.candidates(frame.size(), cv::Size2d(target0_px_.width * scale, target0_px_.height * scale))) {
    const CorrelationDetection d = filter_.detect(frame, c, scale);
    const cv::Rect2d box = box_at(d.centre_px, scale);
    // The colour tests: the histogram (a person in another shirt) and the evidence against the
    // surroundings (an occluder's edges); a candidate the evidence clearly backs passes both, since
    // the histogram also counts the ground in the box, which changes as the vehicle moves.
    const double evidence = evidence_checks ? evidence_model_.evidence(frame, box) : 0.0;
    const bool evidence_backed = evidence_checks && params_.redetect_evidence_pass > 0.0 &&
                                 evidence >= params_.redetect_evidence_pass * evidence_average;
    // The estimator's gate: a window far outside where the prediction can be is not the target.
    const bool in_gate = (!prior.centre_px || !prior.radius_px || cv::norm(d.centre_px - *prior.centre_px) <= *prior.radius_px) &&
                         !prior.excludes(d.centre_px);  // a place the caller rejected (declare_lost)
    // The stored appearance: the background the filter learnt does not pass for the target.
    std::optional<double> sim;
    if (params_.appearance_check) sim = verifier_.similarity(frame, box);
    const bool appearance_ok = !sim || params_.appearance_redetect_factor <= 0.0 || *sim >= params_.appearance_redetect_factor * similarity_average_;
    const bool qualifies = appearance_ok && in_gate && d.psr >= params_.redetect_min_psr && visible_fraction(box, frame.size()) >= params_.min_visible_fraction &&
                           (params_.redetect_colour_factor <= 0.0 || evidence_backed ||
                            colour_model_.score(frame, box) >= params_.redetect_colour_factor * colour_score_average_) &&
                           (!evidence_checks || evidence >= params_.redetect_evidence_factor * evidence_average);
    if (qualifies && d.peak > best.peak) {
      best = d;
      filter_.response().copyTo(best_response_);
    }
    if (qualifies && redetector_.confirm_count() > 0 && cv::norm(d.centre_px - redetector_.confirm_centre()) <= confirm_radius &&
        d.peak > best_near.peak) {
      best_near = d;
      filter_.response().copyTo(near_response);
    }
    if (d.peak > best_any.peak) {
      best_any = d;
      if (best.peak < 0.0) filter_.response().copyTo(best_response_);
    }
  }
  const double needed = std::max(params_.redetect_threshold, params_.redetect_relative_factor * loss_.peak_average());
  // Confirmation: one near the candidate being confirmed goes on with it, else the best passing one
  // starts anew (redetector.hpp).
  const bool near_passed = best_near.peak >= needed;
  redetector_.confirm(near_passed, best.peak >= needed);
  if (near_passed) {
    best = best_near;
    near_response.copyTo(best_response_);
  }
  const bool best_qualifies = best.peak >= 0.0;
  if (!best_qualifies) best = best_any;
  best_response_.copyTo(response_);
  out.confidence = std::max(0.0, best.peak);
  out.psr = best.psr;
  const cv::Rect2d box = box_at(best.centre_px, scale);
  if (redetector_.accept(best.centre_px, scale)) {
    scale_ = scale;
    centre_px_ = best.centre_px;
    velocity_px_ = {};
    loss_.reacquired(best.peak);
    low_similarity_frames_ = 0;
    last_box_px_ = box;
    out.box_px = box;
    out.status = best.peak < params_.uncertain_threshold ? TrackStatus::kUncertain : TrackStatus::kTracking;
    redetector_.clear_motion();
    return true;
  }
  out.box_px = last_box_px_;
  out.status = TrackStatus::kLost;
  return false;
}

Result<TrackOutput> KcfTracker::update(const cv::Mat& frame, Timestamp t_capture, const std::optional<TrackHint>& prior) {
  if (!initialised_) return make_error(ErrorCode::kFailedPrecondition, name_ + ": update() before init()");
  if (auto s = validate_frame(frame); !s) return s.error();
  if (t_capture <= last_t_)
    return make_error(ErrorCode::kInvalidArgument, name_ + ": frame captured at " + std::to_string(t_capture.seconds()) +
                                                       " s is not after the previous one (" + std::to_string(last_t_.seconds()) + " s)");
  const Duration gap = t_capture - last_t_;
  if (frame_period_.count() == 0 || gap < frame_period_) frame_period_ = gap;
  last_t_ = t_capture;
  const TrackHint hint = prior.value_or(TrackHint{});
  TrackOutput out;
  bool detector_fed = false;
  if (!loss_.lost()) {
    const CorrelationDetection d = locate(frame);
    out.confidence = d.peak;
    out.psr = d.psr;
    const cv::Rect2d box = box_at(d.centre_px, scale_);
    const LossVerdict verdict = loss_.assess(d.peak, evidence_model_.evidence(frame, box), visible_fraction(box, frame.size()));
    // The stored appearance checks the filter's answer (appearance_verifier.hpp).
    similarity_.reset();
    bool appearance_hold = false, appearance_uncertain = false;
    if (params_.appearance_check && verdict.status != TrackStatus::kLost) {
      similarity_ = verifier_.similarity(frame, box);
      // The first measured similarity starts the average (the selection's own, 1, is no reference).
      if (similarity_ && similarity_average_ <= 0.0) similarity_average_ = std::max(*similarity_, 1e-3);
      // A factor of 0 switches its rule off.
      const bool low = similarity_ && params_.appearance_lost_factor > 0.0 && *similarity_ < params_.appearance_lost_factor * similarity_average_;
      low_similarity_frames_ = low ? low_similarity_frames_ + 1 : 0;
      appearance_hold = similarity_ && params_.appearance_hold_factor > 0.0 && *similarity_ < params_.appearance_hold_factor * similarity_average_;
      appearance_uncertain = similarity_ && params_.appearance_uncertain_factor > 0.0 &&
                             *similarity_ < params_.appearance_uncertain_factor * similarity_average_;
      if (low_similarity_frames_ >= params_.appearance_frames) loss_.lose();
    }
    if (loss_.lost()) {
      // Seed 000 III-B: the target is lost; freeze the model, keep the last box, start re-detecting.
      redetector_.start(centre_px_);
      velocity_px_ = {};
      out.box_px = last_box_px_;
      out.status = TrackStatus::kLost;
      if (params_.redetection) {
        const double peak = out.confidence;
        const auto psr = out.psr;
        redetect(frame, hint, out);
        detector_fed = true;
        if (out.status == TrackStatus::kLost) {  // report the tracker's own score on the frame it lost the target
          out.confidence = peak;
          out.psr = psr;
        }
      }
    } else {
      const bool hold = verdict.hold || appearance_hold;
      cv::Point2d found = d.centre_px;
      if (params_.colour_recentre_weight > 0.0 && verdict.colour_checks && !hold) {
        // A partial occlusion can leave the filter half on the occluder: the target's colours say where it is.
        if (auto c = evidence_model_.centroid(frame, box)) found += params_.colour_recentre_weight * (*c - found);
      }
      const double b = params_.velocity_smoothing;
      velocity_px_ = (1.0 - b) * velocity_px_ + b * (found - centre_px_);
      centre_px_ = found;
      const bool uncertain = verdict.status == TrackStatus::kUncertain || appearance_hold;
      out.status = uncertain || appearance_uncertain ? TrackStatus::kUncertain : verdict.status;
      const double rate = hold ? 0.0 : params_.interp_factor * (uncertain ? params_.uncertain_learning_factor : 1.0);
      const int scale_every = frames_in(params_.scale_interval_s);
      const bool scale_frame = params_.scale_adaptation && ++scale_phase_ >= scale_every;
      if (scale_frame) scale_phase_ = 0;
      if (scale_frame && !uncertain) {
        const double f = scale_filter_.estimate(frame, centre_px_, size_at(scale_));
        scale_ = std::clamp(scale_ * std::pow(f, params_.scale_damping), min_scale_, max_scale_);
        if (params_.aspect_adaptation) {
          // The width grows by the factor and the height shrinks by it (scale_filter.hpp, aspect).
          const double a = aspect_filter_.estimate(frame, centre_px_, size_at(scale_));
          const double lim = std::sqrt(params_.max_aspect_change);
          aspect_ = std::clamp(aspect_ * std::pow(a, params_.scale_damping), 1.0 / lim, lim);
        }
      }
      if (hint.scale && *hint.scale > 0.0) {
        // The range's word on the size: bounded, and a pull towards it (see the header).
        const double h = *hint.scale, r = params_.scale_hint_max_ratio;
        scale_ = std::clamp(scale_, h / r, h * r);
        scale_ = std::clamp(scale_ * std::pow(h / scale_, params_.scale_hint_weight), min_scale_, max_scale_);
      }
      if (rate > 0.0) {
        if (params_.train_on_detection_sample) {
          filter_.train_on_detection(best_sample_, d, centre_px_, rate);
        } else {
          filter_.train(frame, centre_px_, scale_, rate);
        }
        if (scale_frame) {
          scale_filter_.update(frame, centre_px_, size_at(scale_), scale_every);
          if (params_.aspect_adaptation) aspect_filter_.update(frame, centre_px_, size_at(scale_), scale_every);
        }
      }
      last_box_px_ = box_at(centre_px_, scale_);
      out.box_px = last_box_px_;
      if (!uncertain && params_.redetect_colour_factor > 0.0) {
        const double a = params_.peak_average_rate;
        colour_score_average_ = (1.0 - a) * colour_score_average_ + a * colour_model_.score(frame, last_box_px_);
        colour_model_.learn(frame, last_box_px_, params_.colour_model_rate);
      }
      // (The evidence's running average learnt in the loss monitor's assessment.)
      if (!uncertain) evidence_model_.learn(frame, last_box_px_, params_.colour_evidence_rate);
      // (Not on frames it doubts: a box left on the ground would teach the average the ground's.)
      if (params_.appearance_check && !appearance_hold && !appearance_uncertain && similarity_)
        similarity_average_ += params_.peak_average_rate * (*similarity_ - similarity_average_);
      if (params_.appearance_check && !uncertain && !appearance_uncertain) verifier_.learn(frame, last_box_px_);
    }
  } else if (params_.redetection) {
    redetect(frame, hint, out);
    detector_fed = true;
  } else {
    out.box_px = last_box_px_;
    out.status = TrackStatus::kLost;
  }
  if (params_.redetection && !detector_fed) {
    if (auto s = redetector_.remember(frame); !s) return s.error();
  }
  return out;
}

// The caller's false-lock verdict (Tracker::declare_lost). The models learnt the false target while it
// was followed, so they are learnt again from the selection frame; then the loss is as one of the
// tracker's own: frozen model, re-detection from the next frame on, starting at the last position.
bool KcfTracker::declare_lost(Timestamp /*t_capture*/) {
  if (!initialised_ || !params_.redetection) return false;
  const cv::Point2d c0(init_box_px_.x + init_box_px_.width / 2.0, init_box_px_.y + init_box_px_.height / 2.0);
  filter_.init(init_frame_, c0, target0_px_);
  if (params_.scale_adaptation) {
    scale_filter_ = ScaleFilter(params_.scale, params_.grey_hog);
    scale_filter_.init(init_frame_, c0, target0_px_);
  }
  colour_model_.reset();
  colour_model_.learn(init_frame_, init_box_px_, 1.0);
  colour_score_average_ = colour_model_.score(init_frame_, init_box_px_);
  evidence_model_.reset();
  evidence_model_.learn(init_frame_, init_box_px_, 1.0);
  if (params_.appearance_check) verifier_.reset(init_frame_, init_box_px_);  // its template too
  similarity_average_ = 0.0;
  loss_.reset(evidence_model_.evidence(init_frame_, init_box_px_));
  loss_.declare_lost();
  redetector_.start(centre_px_);
  velocity_px_ = {};
  return true;
}

int KcfTracker::frames_in(double interval_s) const {
  if (interval_s <= 0.0 || frame_period_.count() <= 0) return 1;
  // The 1e-6 absorbs the rounding of timestamps to whole nanoseconds (a 30 Hz clock's gaps alternate
  // between 33333333 and 33333334 ns) and of the interval to a decimal.
  const double frames = interval_s / to_seconds(frame_period_) + 1e-6;
  return std::max(1, int(std::min(frames, 1e6)));
}

cv::Mat KcfTracker::response_map() const {
  if (response_.empty()) return {};
  // fftshift: zero displacement to the centre cell.
  cv::Mat out(response_.size(), CV_32F);
  const int H = response_.rows, W = response_.cols;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) out.at<float>((r + H / 2) % H, (c + W / 2) % W) = response_.at<float>(r, c);
  return out;
}

namespace {

// The variant's parameters first, the caller's keys over them (one level of sections merged).
YAML::Node merge_params(const YAML::Node& defaults, const YAML::Node& params) {
  YAML::Node merged = YAML::Clone(defaults);
  for (const auto& kv : params) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && merged[key] && merged[key].IsMap()) {
      for (const auto& sub : kv.second) merged[key][sub.first.as<std::string>()] = YAML::Clone(sub.second);
    } else {
      merged[key] = YAML::Clone(kv.second);
    }
  }
  return merged;
}

}  // namespace

void register_kcf_trackers(TrackerRegistry& registry) {
  auto make = [](const std::string& name, const YAML::Node& defaults) {
    return [name, defaults](const YAML::Node& params) -> Result<std::unique_ptr<Tracker>> {
      // The variant's parameters first, the caller's keys over them.
      YAML::Node merged = YAML::Clone(defaults);
      if (params && !params.IsNull()) {
        if (!params.IsMap()) return make_error(ErrorCode::kInvalidArgument, name + ": parameters must be a YAML map");
        merged = merge_params(defaults, params);
      }
      auto p = load_params<KcfParams>(merged, name + " parameters");
      if (!p) return p.error();
      auto t = KcfTracker::create(*p, name);
      if (!t) return t.error();
      return std::unique_ptr<Tracker>(std::move(*t));
    };
  };
  for (const KcfVariant& v : kcf_variants())
    check_ok(registry.add(v.name, v.description, make(v.name, v.params)), "registering a built-in KCF variant (a name taken twice is a bug)");
}

Status register_kcf_variant(TrackerRegistry& registry, const YAML::Node& doc, const std::string& source) {
  if (!doc.IsMap() || !doc["name"] || !doc["params"] || !doc["params"].IsMap())
    return make_error(ErrorCode::kInvalidArgument, source + ": a KCF variant needs `name` and a `params` map");
  const std::string name = doc["name"].as<std::string>();
  YAML::Node params = doc["params"];
  std::string base = "kcf";
  if (doc["base"]) {
    base = doc["base"].as<std::string>();
    const auto& all = kcf_variants();
    const auto it = std::find_if(all.begin(), all.end(), [&](const KcfVariant& v) { return v.name == base; });
    if (it == all.end()) return make_error(ErrorCode::kInvalidArgument, source + ": base `" + base + "` is not a built-in KCF variant");
    params = merge_params(it->params, params);
  }
  // Checked now, so that a bad key fails before any work.
  if (auto p = load_params<KcfParams>(params, source + " params"); !p) return p.error();
  else if (auto s = validate(*p); !s) return make_error(ErrorCode::kInvalidArgument, source + ": " + s.error().message);
  const std::string description = doc["description"] ? doc["description"].as<std::string>() : "variant of " + base + " from " + source;
  // The factory of the built-in `kcf` (the defaults) with this file's parameters under the caller's.
  auto factory = [name, params](const YAML::Node& caller) -> Result<std::unique_ptr<Tracker>> {
    const YAML::Node merged = caller && !caller.IsNull() && caller.IsMap() ? merge_params(params, caller) : params;
    if (caller && !caller.IsNull() && !caller.IsMap()) return make_error(ErrorCode::kInvalidArgument, name + ": parameters must be a YAML map");
    auto p = load_params<KcfParams>(merged, name + " parameters");
    if (!p) return p.error();
    auto t = KcfTracker::create(*p, name);
    if (!t) return t.error();
    return std::unique_ptr<Tracker>(std::move(*t));
  };
  return registry.add(name, description, factory);
}

}  // namespace skytrack::vision

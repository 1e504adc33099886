#pragma once
// skytrack's own KCF tracker with scale adaptation, target-loss detection and re-detection.
//
// KcfTracker composes its parts, each in its own file with its own tests: the translation filter
// (correlation_filter.hpp), the scale filter (scale_filter.hpp), the loss state machine with its
// occlusion-evidence counters (loss_monitor.hpp), the re-detector (redetector.hpp) and the colour
// models (colour_model.hpp); it sequences them and owns the search while tracking (last position,
// velocity, local ring). Its parameters are KcfParams (kcf_params.hpp); its variants are YAML files
// (modules/vision/config/, kcf_variants.hpp). What follows describes the whole.
//
// Translation: the kernelized correlation filter of Henriques, Caseiro, Martins, Batista, "High-Speed
// Tracking with Kernelized Correlation Filters", TPAMI 2015, with 31-channel fHOG features (of the
// grey patch, as the authors' code does) and the Gaussian kernel (eq. 31), trained by kernel ridge
// regression in the Fourier domain (eq. 17), evaluated over all cyclic shifts at once (eq. 22) and
// updated by linear interpolation (sec. 7), with the paper's parameters (padding 1.5, lambda 1e-4,
// output sigma factor 0.1, interpolation 0.02, kernel sigma 0.5, cell 4).
// Additions, each a parameter, each measured on the 15 real sequences of ../shared/datasets (the
// `kcf-paper` variant switches them off):
//   - a fixed template size, so that tiny targets (10 x 8 px drones in 320 x 256 thermal video) are
//     upsampled and large ones downsampled to one cost; a sub-cell peak by a parabola through the
//     peak and its neighbours along each axis;
//   - per-cell colour (Lab; intensity for grey frames) beside fHOG, which is blind to colour and,
//     being contrast-normalised, to a bright dot on a dim sky;
//   - the cosine window narrowed by a Gaussian of the target's size (window_sigma_factor): with the
//     plain window the context (a treeline, a textured ground) outweighs a small target and the filter
//     follows the context;
//   - a second look where the target's smoothed image velocity puts it, and, when the peak is
//     uncertain (a jolt of the camera, fast motion), at the 8 windows one step around;
//   - the DSST scale filter (scale_filter.hpp).
//
// Loss and re-detection follow seed 000, section III-B: the target is lost when the response peak
// falls under loss_threshold (0.17 in the paper) or, a sudden occlusion, under relative_loss_factor
// times its running average; between that and uncertain_threshold the status is uncertain. While
// lost, the model is frozen and the reported box stays where the target was last seen (status lost),
// and each frame a frame-difference moving-object detector with camera-motion compensation
// (skytrack::detection::MotionDetector) proposes candidate windows of the target's size centred on
// its blobs; each is scored by the KCF regression function and the best one above the threshold
// re-acquires the target (redetect_threshold, and redetect_relative_factor times the running average
// before the loss), provided that its response is a clear single peak (peak-to-sidelobe ratio at
// least redetect_min_psr: on textured clutter the peak alone reaches 0.2-0.25 by chance, with a flat
// response around it) and that its colours match the target's (colour_model.hpp: a second person in
// another shirt matches the KCF model as well as the target does). The window at the last known
// position (carried along with the estimated camera motion) is scored every frame too, and when the
// blobs leave budget to spare, windows on square rings of growing radius around it are scored in turn
// ("a search that widens around the last known position"). The size of the candidates is the last
// tracked size (the paper's initial size, adapted by the scale filter).
//
// Occlusion by colour (skytrack, beyond seed 000): behind an occluder the response can stay high on
// its edges, with a clear single peak, and the filter then follows the occluder. The colours do not
// follow: the box's colour evidence against its surroundings (colour_model.hpp, ColourEvidence, DAT's
// object likelihood) falls from about its running average to nearly zero. Under
// occlusion_hold_factor times the average nothing learns (a partial occlusion does not enter the
// models); under occlusion_evidence_factor times the average for occlusion_frames frames the target
// is lost. Re-detection candidates must show redetect_evidence_factor times the average. The check
// runs only while the average reaches min_colour_evidence, i.e. when the target's colours set it
// apart from its surroundings (not for a grey target on grey ground), and acts only while the response
// peak also fell under occlusion_peak_factor times its running average (which stops adapting while
// nothing learns; with keep_reference_peak it is not restarted by a re-detection either, so that a
// target re-acquired half behind a tree does not let the filter settle on the tree, at the price of
// false losses after re-detections on the real sequences, hence on only in kcf-onboard): an occluder coming in lowers both, spray or a change of light around the target
// only its colours.
// Appearance check (issue 18, appearance_check; kcf-robust): a small target on textured ground can
// leave the filter on the ground it learnt, with a confident peak. A grey template of the target,
// learnt on frames the check did not doubt, is compared with the found box and with the 8 boxes
// around it (appearance_verifier.hpp); under appearance_uncertain_factor times the running average of
// that similarity the status is uncertain, and neither the template nor the average learns. Optional
// rules, off in kcf-robust: a hold (nothing learns), a loss after appearance_frames frames under
// appearance_lost_factor, and a gate on re-detection candidates. Two more options for small and
// turning targets, off in every variant: a minimum window in pixels (min_window_px) and an
// aspect-ratio filter (aspect_adaptation: a second DSST filter whose samples trade width for height).
// Intervals: what runs less often than every frame (the scale filter, the moving-object detector
// while lost) is given an interval in seconds, which the tracker turns into a whole number of frames
// k = floor(interval x rate + 1e-6), at least 1, at the frame rate it measures from the timestamps
// (1 / the shortest gap between two frames since init: a dropped frame then does not shift the
// cadence), and counts those frames. So the part runs at least once per interval, at every frame
// rate, and no caller adapts a tracker to its video rate.
// Priors (the prior of Tracker::update, from the onboard estimator and the camera geometry): a position hint
// replaces the camera-motion-carried last position as the centre of the re-detection search, and with
// a radius only candidates within it of the centre can re-acquire; a scale
// hint (the size the range predicts) sets the size of re-detection candidates and, while tracking,
// keeps the scale within scale_hint_max_ratio of it and pulls it there by scale_hint_weight a frame:
// on a textured ground the scale filter can grow the box to several times the target, after which
// the filter follows the ground.

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>

#include "skytrack/vision/appearance_verifier.hpp"
#include "skytrack/vision/colour_model.hpp"
#include "skytrack/vision/correlation_filter.hpp"
#include "skytrack/vision/kcf_params.hpp"
#include "skytrack/vision/loss_monitor.hpp"
#include "skytrack/vision/redetector.hpp"
#include "skytrack/vision/scale_filter.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {

class KcfTracker final : public Tracker {
 public:
  // params must pass validate() (an invariant check otherwise); use create() for untrusted params.
  explicit KcfTracker(KcfParams params = {}, std::string name = "kcf");
  static Result<std::unique_ptr<KcfTracker>> create(const KcfParams& params, std::string name = "kcf");

  [[nodiscard]] std::string name() const override { return name_; }
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  // Errors also: t_capture not after the previous frame's (init's or update's).
  Result<TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                             const std::optional<TrackHint>& prior = std::nullopt) override;
  // The last translation response (CV_32F, template cells), shifted so that the centre cell
  // (cols/2, rows/2) is the window's centre; the peak is at the found position. While lost: the
  // response of the best re-detection candidate.
  [[nodiscard]] cv::Mat response_map() const override;
  // The pipeline's false-lock verdict: relearns the target from the selection frame (its models followed
  // the false target for as long as the caller took to notice) and re-detects from the next frame on, as
  // after a loss; re-detection candidates inside the hint's exclusion zone are refused. False (nothing
  // done) before init() or with redetection off.
  bool declare_lost(Timestamp t_capture) override;

  [[nodiscard]] const KcfParams& params() const { return params_; }
  [[nodiscard]] double scale() const { return scale_; }          // current size / initial size
  [[nodiscard]] bool lost() const { return loss_.lost(); }
  // The box's colour evidence of the last frame and its running average (ColourEvidence).
  [[nodiscard]] double colour_evidence() const { return loss_.evidence(); }
  [[nodiscard]] double colour_evidence_average() const { return loss_.evidence_average(); }
  [[nodiscard]] cv::Size feature_cells() const { return filter_.cells(); }
  // The frame period measured from the timestamps (the shortest gap between two frames since init;
  // zero before the first update).
  [[nodiscard]] Duration frame_period() const { return frame_period_; }
  // Motion detection of the last frame while lost (empty otherwise): for inspection and tests.
  [[nodiscard]] const detection::MotionDetection& last_motion() const { return redetector_.motion(); }
  // The appearance check's similarity of the last tracked box (nullopt: off, or it did not apply).
  [[nodiscard]] std::optional<double> appearance_similarity() const { return similarity_; }

 private:
  // The translation search while tracking: the last position, where the velocity puts the target, and
  // around it when the peak is uncertain. best_sample_ and response_ then hold the best window's.
  CorrelationDetection locate(const cv::Mat& frame);
  // One lost frame: scores the re-detector's candidates; true when one is confirmed (out then tracks).
  bool redetect(const cv::Mat& frame, const TrackHint& prior, TrackOutput& out);
  [[nodiscard]] cv::Rect2d box_at(cv::Point2d centre, double scale) const;
  [[nodiscard]] cv::Size2d size_at(double scale) const;  // the box's size at scale (and the current aspect)
  [[nodiscard]] double visible_fraction(const cv::Rect2d& box, cv::Size image) const;
  // An interval in seconds as a whole number of frames at the measured frame rate (see "Intervals").
  [[nodiscard]] int frames_in(double interval_s) const;

  KcfParams params_;
  std::string name_;
  // The parts, each with its own reason to change.
  CorrelationFilter filter_;   // where the target is, near a given position
  ScaleFilter scale_filter_;   // how big it is
  ScaleFilter aspect_filter_{ScaleFilterParams{}, true, true};  // its aspect ratio (aspect_adaptation)
  LossMonitor loss_;           // whether it is still there (tracking, uncertain, lost)
  Redetector redetector_;      // where to look for it while lost, and when to believe a find
  ColourModel colour_model_;   // verifies re-detection candidates (colour_model.hpp)
  ColourEvidence evidence_model_;  // target colours against the surroundings (occlusion evidence)
  AppearanceVerifier verifier_;    // checks the filter's answer against a stored template (appearance_check)
  int low_similarity_frames_ = 0;  // tracked frames in a row under appearance_lost_factor x similarity_average_
  std::optional<double> similarity_;  // of the last tracked box
  double similarity_average_ = 0.0;   // running average of the similarity on frames it did not doubt (peak_average_rate; 0: none yet)

  bool initialised_ = false;
  cv::Size2d target0_px_;       // target size at init
  cv::Point2d centre_px_;       // target centre
  double scale_ = 1.0;          // size / initial size
  double aspect_ = 1.0;         // sqrt of aspect ratio / initial one: width x this, height / this (aspect_adaptation)
  double min_scale_ = 0.0, max_scale_ = 0.0;
  cv::Rect2d last_box_px_;      // last box while tracking (reported while lost)
  int scale_phase_ = 0;         // tracked frames since the scale filter last ran
  cv::Point2d velocity_px_;     // smoothed image displacement per frame while tracking
  double colour_score_average_ = 0.5;  // running average of the tracked box's colour score
  Timestamp last_t_;                  // capture time of the last frame given to init() or update()
  Duration frame_period_{0};          // shortest gap between two of those frames since init (0: none yet)
  cv::Mat best_sample_;               // spectra of the best detection of this frame (train_on_detection_sample)
  cv::Mat response_, best_response_;  // the reported response (response_map), and the best of a search
  // declare_lost(): the selection frame and box, to relearn the target from.
  cv::Mat init_frame_;
  cv::Rect2d init_box_px_;
};

// Registers the KCF variants, each a named parameter set in a YAML file of modules/vision/config/
// (embedded in the library at build time; kcf_variants.hpp): `kcf` (the defaults above),
// `kcf-onboard` (the closed loop's tracker: colour re-centring, keep_reference_peak, 3-frame
// confirmation, wider search, scale filter and motion detector at 15 Hz), `kcf-no-evidence` (kcf
// without the colour occlusion check) and `kcf-paper`, the ablation baseline: the paper's KCF (fHOG
// only, cosine window, no scale, search at the last position only) with seed 000's loss detection
// and re-detection by plain frame differencing (no camera-motion compensation); `kcf-robust` (kcf
// with issue 18's appearance check, appearance_verifier.hpp). Each takes a KcfParams YAML map over
// its variant's parameters.
void register_kcf_trackers(TrackerRegistry& registry);

// Registers one more KCF variant from a YAML document like those of modules/vision/config/ (name,
// optional description, params), whose optional `base` names the built-in variant its params go
// over (default kcf). For parameter studies (`skytrack bench --variant FILE`). source names the
// document in errors. Errors: a missing name or params, an unknown base, bad parameters, a name taken.
Status register_kcf_variant(TrackerRegistry& registry, const YAML::Node& doc, const std::string& source);

}  // namespace skytrack::vision

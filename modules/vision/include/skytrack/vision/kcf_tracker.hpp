#pragma once
// skytrack's own KCF tracker with scale adaptation, target-loss detection and re-detection.
//
// Translation: the kernelized correlation filter of Henriques, Caseiro, Martins, Batista, "High-Speed
// Tracking with Kernelized Correlation Filters", TPAMI 2015, with 31-channel fHOG features (of the
// grey patch, as the authors' code does) and the Gaussian kernel (eq. 31), trained by kernel ridge
// regression in the Fourier domain (eq. 17), evaluated over all cyclic shifts at once (eq. 22) and
// updated by linear interpolation (sec. 7), with the paper's parameters (padding 1.5, lambda 1e-4,
// output sigma factor 0.1, interpolation 0.02, kernel sigma 0.5, cell 4).
// Additions, each a parameter, each measured on the 15 real sequences of ../shared/datasets (the
// `kcf-paper` registration switches them off):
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
#include <vector>

#include "skytrack/detection/motion_detector.hpp"
#include "skytrack/vision/colour_model.hpp"
#include "skytrack/vision/fhog.hpp"
#include "skytrack/vision/patch.hpp"
#include "skytrack/vision/scale_filter.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {

struct KcfParams {
  // Translation filter: Henriques et al. TPAMI 2015, sec. 7 ("HOG" column of their parameters).
  double padding = 1.5;              // window = (1 + padding) x target size; TPAMI 2015 sec. 7
  double lambda = 1e-4;              // ridge regulariser, eq. 17; TPAMI 2015 sec. 7
  double output_sigma_factor = 0.1;  // label sigma = sqrt(target area) x this / cell; TPAMI 2015 sec. 7
  double interp_factor = 0.02;       // model interpolation rate per frame; TPAMI 2015 sec. 7 (HOG)
  // Train on the detection's own sample, translated in the Fourier domain to the found position,
  // instead of extracting a new one there: what C-COT and ECO do (Danelljan et al., ECCV 2016 sec.
  // 4.2; CVPR 2017), and half of the per-frame feature work (patch, fHOG, colour, FFTs). The sample
  // keeps the detection's size and its window moves with it; both change little between two frames.
  // false: extract at the found position and size, as the KCF paper does. skytrack
  bool train_on_detection_sample = true;
  double kernel_sigma = 0.5;         // Gaussian kernel bandwidth, eq. 31; TPAMI 2015 sec. 7 (HOG)
  int cell_size_px = 4;              // fHOG cell side, template pixels; TPAMI 2015 sec. 7
  int hog_orientations = 9;          // fHOG orientations (31 channels); Felzenszwalb TPAMI 2010
  bool grey_hog = true;              // fHOG of the grey image, as the KCF authors' code does (colour: max-gradient channel)
  bool colour_features = true;       // add per-cell Lab colour (grey frames: intensity) to fHOG; skytrack
  double colour_weight = 2.0;        // scale of the colour channels against fHOG's; skytrack, tuned
  double window_sigma_factor = 0.5;  // > 0: cosine window times a Gaussian of this x target size; 0: cosine only; tuned
  int template_size_px = 96;         // sqrt of the window's area once resampled, template pixels; skytrack
  int min_template_cells = 6;        // each template side spans at least this many cells; skytrack

  // Translation search while tracking.
  bool velocity_prediction = true;   // also search where the target's smoothed image velocity puts it; skytrack
  double velocity_smoothing = 0.5;   // exponential smoothing weight of the newest displacement
  bool local_search = true;          // an uncertain peak also searches the 8 windows one step around; skytrack
  double local_search_step_factor = 0.75;  // their spacing, in target sizes

  // Scale: DSST 1-D scale filter (Danelljan et al. TPAMI 2017).
  bool scale_adaptation = true;      // estimate the target's scale every frame; skytrack (the paper has none)
  double scale_damping = 1.0;        // each frame applies the estimated scale change to this power (1: DSST as is)
  double min_target_side_px = 4.0;   // the scale never shrinks the target's shorter side below this, image px
  ScaleFilterParams scale;           // DSST parameters (section "scale")
  // The scale filter estimates and learns at least every scale_interval_s of tracked time: every k-th
  // tracked frame, k = floor(scale_interval_s x the frame rate), at least 1 (see "Intervals" in the
  // header), its learning then standing for k frames. A walking person's size changes by a fraction
  // of a percent a frame at 30 fps, and the filter was 0.9 ms of a 2.7 ms tracked frame. 0: every
  // frame (DSST; kcf); kcf-onboard: 1/15 s, every second frame at 30 Hz, every frame at 10 fps
  // (uav123_10fps, where every frame counts). skytrack
  double scale_interval_s = 0.0;
  double scale_hint_max_ratio = 1.3; // a scale hint bounds the scale to [hint / this, hint x this]; skytrack
  double scale_hint_weight = 0.1;    // ... and pulls it this share of the way (in log scale) each frame

  // Loss detection: seed 000 sec. III-B.
  double loss_threshold = 0.17;      // response peak under which the target is lost; seed 000 III-B
  double relative_loss_factor = 0.4; // also lost when the peak falls under this x its running average (sudden occlusion); skytrack
  double peak_average_rate = 0.1;    // update rate of that running average of the peak
  double uncertain_threshold = 0.25; // peak under which the status is uncertain: no scale or colour update, local search
  double uncertain_learning_factor = 1.0;  // interp_factor is multiplied by this while uncertain (0: frozen); tuned
  double min_visible_fraction = 0.2; // a target box less visible than this in the image is lost
  int psr_exclusion_cells = 2;       // PSR side lobe excludes this many cells around the peak (Bolme et al. CVPR 2010)

  // Re-detection while lost: seed 000 sec. III-B.
  bool redetection = true;           // run the re-detection while lost (else stay lost)
  double redetect_threshold = 0.17;  // a candidate's response peak must reach this to re-acquire; seed 000 III-B
  double redetect_relative_factor = 0.5;  // ... and this x the running average peak before the loss; skytrack
  double redetect_colour_factor = 0.8;  // ... and its colour score (colour_model.hpp) this x the tracked average (0: off)
  double colour_model_rate = 0.02;   // learning rate of that colour model while tracking
  double redetect_min_psr = 10.0;    // ... and its peak-to-sidelobe ratio this: chance matches on clutter have flat responses; tuned
  double occlusion_evidence_factor = 0.3;  // lost when the colour evidence stays under this x its running average (0: off); skytrack
  int occlusion_frames = 3;          // ... for this many frames in a row (consecutive observations, hence frames)
  double occlusion_hold_factor = 0.6;  // under this x the average nothing learns and the status is uncertain; skytrack
  double min_colour_evidence = 0.15; // the colour checks run only while the average evidence reaches this; skytrack
  double occlusion_peak_factor = 0.85;  // ... and act only while the response peak is under this x its running average (1: always)
  bool keep_reference_peak = false;  // that average survives a re-detection (else it restarts at the candidate's peak); skytrack
  double redetect_evidence_factor = 0.25; // re-detection candidates need this x the average evidence (when the checks run)
  double redetect_evidence_pass = 1.0; // ... and with this x the average they pass the histogram check (redetect_colour_factor) too (0: never)
  double colour_evidence_rate = 0.02;  // learning rate of the evidence model (target and surroundings) while tracking
  double evidence_average_rate = 0.1;  // update rate of the evidence's running average
  double colour_recentre_weight = 0.0; // while the colour checks run, move the found centre this share towards the evidence centroid (0: off); skytrack
  int max_candidates = 8;            // windows scored per frame while lost (blobs first, then the widening search)
  double min_blob_area_ratio = 0.02; // blobs smaller than this x target area are ignored
  double max_blob_area_ratio = 16.0; // blobs larger than this x target area are ignored
  double search_step_factor = 1.0;   // widening search: ring spacing in target sizes (kcf-onboard: 2, see there)
  double max_search_radius_factor = 8.0;  // widening search: largest ring, in target sizes; then it restarts
  // Re-detection over scales: without a scale hint the size of a target seen again is unknown (it may
  // have walked far off while hidden), so frame k scores its candidates at the last size times
  // redetect_scale_ratio^j, j cycling 0, -1, +1, ..., -redetect_scale_levels, +redetect_scale_levels
  // over the frames (one size a frame: no extra cost), from redetect_scale_after_frames frames after
  // the loss on (a target back from a short occlusion has its old size, and other sizes only add
  // chances for a false re-detection). With a scale hint only the hinted size is scored. Levels 0:
  // the last size only (seed 000). skytrack
  int redetect_scale_levels = 2;
  double redetect_scale_ratio = 1.35;
  int redetect_scale_after_frames = 30;  // a count of re-detection attempts (one size each), hence frames
  // Confirmation: a re-detection is accepted after redetect_confirm_frames frames in a row with a
  // passing candidate within redetect_confirm_radius_factor target sizes of the last one (moved with
  // the camera), as a radar tracker confirms a new track; a chance match on clutter while the target is
  // hidden rarely passes twice in a row at one place. 1: the first passing candidate (seed 000; kcf,
  // whose 10 fps benchmark sequences lose more to the delay than they gain); kcf-onboard: 3. skytrack
  int redetect_confirm_frames = 1;
  double redetect_confirm_radius_factor = 0.5;
  // While lost, the moving-object detector runs at least every redetect_motion_interval_s: on the
  // frame of the loss and then every k-th lost frame, k = floor(redetect_motion_interval_s x the frame
  // rate), at least 1 (see "Intervals" in the header), differencing against the frame it last saw (so
  // the camera motion it reports spans the skipped frames); the candidates are scored every frame. It
  // is most of the cost of a lost frame (17 ms of 21 ms at 640x360). 0: every frame (seed 000; kcf);
  // kcf-onboard: 1/15 s, every second frame at 30 Hz, where a target's motion over two frames also
  // stands out better from the noise, and every frame at 10 fps, where skipping cost person9 and
  // wakeboard3 0.26 AUC each. skytrack
  double redetect_motion_interval_s = 0.0;
  detection::MotionDetectorParams motion;  // the moving-object detector (section "motion")

  template <class V>
  void visit(V& v) {
    v.field("padding", padding, 0.0, 10.0);
    v.field("lambda", lambda, 1e-10, 1.0);
    v.field("output_sigma_factor", output_sigma_factor, 0.001, 1.0);
    v.field("interp_factor", interp_factor, 0.0, 1.0);
    v.field("train_on_detection_sample", train_on_detection_sample);
    v.field("kernel_sigma", kernel_sigma, 0.01, 100.0);
    v.field("cell_size_px", cell_size_px, 1, 16);
    v.field("hog_orientations", hog_orientations, 2, 36);
    v.field("grey_hog", grey_hog);
    v.field("colour_features", colour_features);
    v.field("colour_weight", colour_weight, 0.0, 100.0);
    v.field("window_sigma_factor", window_sigma_factor, 0.0, 100.0);
    v.field("template_size_px", template_size_px, 16, 1024);
    v.field("min_template_cells", min_template_cells, 3, 256);
    v.field("velocity_prediction", velocity_prediction);
    v.field("velocity_smoothing", velocity_smoothing, 0.0, 1.0);
    v.field("local_search", local_search);
    v.field("local_search_step_factor", local_search_step_factor, 0.05, 10.0);
    v.field("scale_adaptation", scale_adaptation);
    v.field("scale_damping", scale_damping, 0.0, 1.0);
    v.field("min_target_side_px", min_target_side_px, 1.0, 1000.0);
    v.section("scale", scale);
    v.field("scale_hint_max_ratio", scale_hint_max_ratio, 1.0, 100.0);
    v.field("scale_hint_weight", scale_hint_weight, 0.0, 1.0);
    v.field("loss_threshold", loss_threshold, 0.0, 1.0);
    v.field("relative_loss_factor", relative_loss_factor, 0.0, 1.0);
    v.field("peak_average_rate", peak_average_rate, 0.0, 1.0);
    v.field("uncertain_threshold", uncertain_threshold, 0.0, 1.0);
    v.field("uncertain_learning_factor", uncertain_learning_factor, 0.0, 1.0);
    v.field("min_visible_fraction", min_visible_fraction, 0.0, 1.0);
    v.field("psr_exclusion_cells", psr_exclusion_cells, 0, 64);
    v.field("redetection", redetection);
    v.field("redetect_threshold", redetect_threshold, 0.0, 1.0);
    v.field("redetect_relative_factor", redetect_relative_factor, 0.0, 1.0);
    v.field("redetect_colour_factor", redetect_colour_factor, 0.0, 2.0);
    v.field("colour_model_rate", colour_model_rate, 0.0, 1.0);
    v.field("redetect_min_psr", redetect_min_psr, 0.0, 1000.0);
    v.field("occlusion_evidence_factor", occlusion_evidence_factor, 0.0, 1.0);
    v.field("occlusion_frames", occlusion_frames, 1, 1000);
    v.field("occlusion_hold_factor", occlusion_hold_factor, 0.0, 1.0);
    v.field("min_colour_evidence", min_colour_evidence, 0.0, 1.0);
    v.field("occlusion_peak_factor", occlusion_peak_factor, 0.0, 1e3);
    v.field("keep_reference_peak", keep_reference_peak);
    v.field("redetect_evidence_factor", redetect_evidence_factor, 0.0, 2.0);
    v.field("redetect_evidence_pass", redetect_evidence_pass, 0.0, 100.0);
    v.field("colour_evidence_rate", colour_evidence_rate, 0.0, 1.0);
    v.field("evidence_average_rate", evidence_average_rate, 0.0, 1.0);
    v.field("colour_recentre_weight", colour_recentre_weight, 0.0, 1.0);
    v.field("max_candidates", max_candidates, 1, 256);
    v.field("min_blob_area_ratio", min_blob_area_ratio, 0.0, 1e6);
    v.field("max_blob_area_ratio", max_blob_area_ratio, 0.0, 1e6);
    v.field("search_step_factor", search_step_factor, 0.1, 10.0);
    v.field("max_search_radius_factor", max_search_radius_factor, 0.0, 1000.0);
    v.field("redetect_scale_levels", redetect_scale_levels, 0, 10);
    v.field("redetect_scale_ratio", redetect_scale_ratio, 1.0, 4.0);
    v.field("redetect_scale_after_frames", redetect_scale_after_frames, 0, 1000000);
    v.field("redetect_confirm_frames", redetect_confirm_frames, 1, 1000);
    v.field("redetect_confirm_radius_factor", redetect_confirm_radius_factor, 0.0, 100.0);
    v.field("redetect_motion_interval_s", redetect_motion_interval_s, 0.0, 10.0);
    v.field("scale_interval_s", scale_interval_s, 0.0, 10.0);
    v.section("motion", motion);
  }
};

// Checks cross-field consistency (thresholds ordered, blob ratios ordered, odd scale count, ...).
Status validate(const KcfParams& params);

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

  [[nodiscard]] const KcfParams& params() const { return params_; }
  [[nodiscard]] double scale() const { return scale_; }          // current size / initial size
  [[nodiscard]] bool lost() const { return lost_; }
  // The box's colour evidence of the last frame and its running average (ColourEvidence).
  [[nodiscard]] double colour_evidence() const { return evidence_; }
  [[nodiscard]] double colour_evidence_average() const { return evidence_average_; }
  [[nodiscard]] cv::Size feature_cells() const { return cells_; }
  // The frame period measured from the timestamps (the shortest gap between two frames since init;
  // zero before the first update).
  [[nodiscard]] Duration frame_period() const { return frame_period_; }
  // Motion detection of the last frame while lost (empty otherwise): for inspection and tests.
  [[nodiscard]] const detection::MotionDetection& last_motion() const { return motion_; }

 private:
  struct Detection {
    double peak = 0.0;
    double psr = 0.0;
    cv::Point2d centre_px;  // where the target is (window centre + sub-cell displacement)
    cv::Point2d window_centre_px;  // where the window was
    double scale = 1.0;            // and its size
  };

  void extract(const cv::Mat& frame, cv::Point2d centre, double scale, cv::Mat& spectra);
  void colour_features(const cv::Mat& patch);
  void kernel_correlation(const cv::Mat& xf, const cv::Mat& yf, cv::Mat& kf);
  Detection detect(const cv::Mat& frame, cv::Point2d centre, double scale);
  Detection locate(const cv::Mat& frame);
  void train(const cv::Mat& frame, cv::Point2d centre, double scale, double rate);
  void train_on_sample(double rate);  // learns from the spectra in xf_
  // best_zf_ (the spectra of detection d), translated so that `centre` is the window's centre, into xf_.
  void translate_detection_sample(const Detection& d, cv::Point2d centre);
  [[nodiscard]] cv::Rect2d box_at(cv::Point2d centre, double scale) const;
  [[nodiscard]] cv::Rect2d window_at(cv::Point2d centre, double scale) const;
  [[nodiscard]] double visible_fraction(const cv::Rect2d& box, cv::Size image) const;
  std::vector<cv::Point2d> candidates(const cv::Mat& frame, double scale);
  bool redetect(const cv::Mat& frame, TrackOutput& out);
  [[nodiscard]] bool colour_checks_active() const;
  // An interval in seconds as a whole number of frames at the measured frame rate (see "Intervals").
  [[nodiscard]] int frames_in(double interval_s) const;

  KcfParams params_;
  std::string name_;
  Fhog fhog_;
  PatchSampler sampler_;
  ScaleFilter scale_filter_;
  detection::MotionDetector detector_;
  detection::MotionDetection motion_;

  bool initialised_ = false;
  cv::Size2d target0_px_;       // target size at init
  cv::Size2d window0_px_;       // window size at init, image px
  cv::Size template_px_;        // window once resampled
  cv::Size cells_;              // feature map size
  int colour_channels_ = 0;     // 3 (Lab), 1 (intensity) or 0
  int channels_ = 31;           // fHOG + colour channels
  cv::Point2d centre_px_;       // target centre
  double scale_ = 1.0;          // size / initial size
  double min_scale_ = 0.0, max_scale_ = 0.0;
  bool lost_ = false;
  cv::Rect2d last_box_px_;      // last box while tracking (reported while lost)
  cv::Point2d search_centre_px_;  // last known position, moved with the camera while lost
  int sweep_index_ = 0;         // position in the widening search
  int scale_cycle_ = 0;         // position in the re-detection's scale cycle
  int scale_phase_ = 0;         // tracked frames since the scale filter last ran
  int lost_frames_ = 0;         // frames re-detected since the loss
  int confirm_count_ = 0;       // frames in a row the candidate being confirmed passed (0: none)
  cv::Point2d confirm_centre_px_;  // where it is
  double confirm_scale_ = 1.0;     // at which size
  cv::Point2d velocity_px_;     // smoothed image displacement per frame while tracking
  double peak_average_ = 0.0;   // running average of the response peak while tracking (0: none yet)
  ColourModel colour_model_;    // verifies re-detection candidates
  double colour_score_average_ = 0.5;  // running average of the tracked box's colour score
  ColourEvidence evidence_model_;     // target colours against the surroundings (occlusion check)
  double evidence_ = 0.0;             // the last box's evidence
  double evidence_average_ = 0.0;     // its running average while tracking
  int low_evidence_frames_ = 0;       // frames in a row under occlusion_evidence_factor x the average
  double reference_peak_ = 0.0;       // running average of the peak like peak_average_, kept through a
                                      // re-detection with keep_reference_peak
  TrackHint hint_;                    // the prior passed with the frame being processed (empty if none)
  Timestamp last_t_;                  // capture time of the last frame given to init() or update()
  Duration frame_period_{0};          // shortest gap between two of those frames since init (0: none yet)

  // Model and constants.
  cv::Mat yf_;         // label spectrum, cells
  cv::Mat hann_;       // cosine window, cells
  cv::Mat model_xf_;   // feature spectra (channels x cells rows)
  cv::Mat model_alphaf_;
  double model_xx_ = 0.0;  // sum of squares of the model features
  // Buffers reused every frame.
  std::vector<cv::Mat> colour_planes_;
  cv::Mat colour_tmp_, lab_, labf_;
  cv::Mat best_zf_;     // spectra of the best detection of this frame (train_on_detection_sample)
  cv::Mat patch_, grey_patch_, hog_, windowed_, zf_, xf_, kf_, xyf_, xy_, k_, alphaf_, response_, best_response_, product_;
};

// Registers `kcf` (the defaults above), `kcf-onboard` (kcf with colour_recentre_weight 0.15,
// keep_reference_peak and its scale filter and motion detector at 15 Hz, the closed loop's tracker), `kcf-no-evidence` (kcf without the colour occlusion check) and `kcf-paper`,
// the ablation baseline: the paper's KCF (fHOG only, cosine window, no scale, search at the last
// position only) with seed 000's loss detection and re-detection by plain frame differencing (no
// camera-motion compensation). Each takes a KcfParams YAML map over its own defaults.
void register_kcf_trackers(TrackerRegistry& registry);

}  // namespace skytrack::vision

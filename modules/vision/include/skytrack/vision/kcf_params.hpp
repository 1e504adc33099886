#pragma once
// The parameters of skytrack's KCF tracker (kcf_tracker.hpp), shared by its parts: the correlation
// filter (correlation_filter.hpp), the scale filter (scale_filter.hpp), the loss monitor
// (loss_monitor.hpp) and the re-detector (redetector.hpp). One flat map, so that a variant's YAML
// (modules/vision/config/*.yaml) and a caller's overrides name each key once; each part reads the
// fields of its own section below.

#include "skytrack/core/result.hpp"
#include "skytrack/detection/motion_detector.hpp"
#include "skytrack/vision/scale_filter.hpp"

namespace skytrack::vision {

// Provenance of the tuned defaults ("tuned on:" / "chosen on:", the data that chose the value, the
// issue and commit): shared-15 = all 15 sequences of ../shared/datasets; drones-7 = their 7 drone
// sequences; loop seeds 1-20 = the default closed-loop scenario's tuning seeds. The table with the
// data each is reported on: docs/TUNING.md. Values from a paper name the paper instead.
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
  double colour_weight = 2.0;        // scale of the colour channels against fHOG's; skytrack; tuned on: shared-15, issue 2 (36ec3e7)
  double window_sigma_factor = 0.5;  // > 0: cosine window times a Gaussian of this x target size; 0: cosine only; tuned on: shared-15, issue 2 (fc02ebe)
  int template_size_px = 96;         // sqrt of the window's area once resampled, template pixels; skytrack; chosen on: shared-15, issue 2 (fc02ebe)
  int min_template_cells = 6;        // each template side spans at least this many cells; skytrack; chosen on: shared-15, issue 2 (fc02ebe)

  // Translation search while tracking.
  bool velocity_prediction = true;   // also search where the target's smoothed image velocity puts it; skytrack
  double velocity_smoothing = 0.5;   // exponential smoothing weight of the newest displacement; chosen on: shared-15, issue 2 (fc02ebe)
  bool local_search = true;          // an uncertain peak also searches the 8 windows one step around; skytrack
  double local_search_step_factor = 0.75;  // their spacing, in target sizes; chosen on: shared-15, issue 2 (fc02ebe)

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
  // Provenance: 0 chosen on shared-15 (person9, wakeboard3), issue 3.
  double scale_interval_s = 0.0;
  double scale_hint_max_ratio = 1.3; // a scale hint bounds the scale to [hint / this, hint x this]; skytrack; chosen on: loop seeds 1-20, issue 3 (0ec3eef)
  double scale_hint_weight = 0.1;    // ... and pulls it this share of the way (in log scale) each frame; chosen on: loop seeds 1-20, issue 3 (0ec3eef)

  // Loss detection: seed 000 sec. III-B.
  double loss_threshold = 0.17;      // response peak under which the target is lost; seed 000 III-B
  double relative_loss_factor = 0.4; // also lost when the peak falls under this x its running average (sudden occlusion); skytrack; chosen on: shared-15, issue 2 (fc02ebe)
  double peak_average_rate = 0.1;    // update rate of that running average of the peak
  double uncertain_threshold = 0.25; // peak under which the status is uncertain: no scale or colour update, local search; chosen on: shared-15, issue 2 (fc02ebe)
  double uncertain_learning_factor = 1.0;  // interp_factor is multiplied by this while uncertain (0: frozen); tuned on: shared-15, issue 2 (fc02ebe)
  double min_visible_fraction = 0.2; // a target box less visible than this in the image is lost
  int psr_exclusion_cells = 2;       // PSR side lobe excludes this many cells around the peak (Bolme et al. CVPR 2010)

  // Re-detection while lost: seed 000 sec. III-B.
  bool redetection = true;           // run the re-detection while lost (else stay lost)
  double redetect_threshold = 0.17;  // a candidate's response peak must reach this to re-acquire; seed 000 III-B
  double redetect_relative_factor = 0.5;  // ... and this x the running average peak before the loss; skytrack; chosen on: shared-15, issue 2 (fc02ebe)
  double redetect_colour_factor = 0.8;  // ... and its colour score (colour_model.hpp) this x the tracked average (0: off); tuned on: shared-15, issue 2 (36ec3e7)
  double colour_model_rate = 0.02;   // learning rate of that colour model while tracking
  double redetect_min_psr = 10.0;    // ... and its peak-to-sidelobe ratio this: chance matches on clutter have flat responses; tuned on: shared-15, issue 2 (33879fe)
  double occlusion_evidence_factor = 0.3;  // lost when the colour evidence stays under this x its running average (0: off); skytrack; tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
  int occlusion_frames = 3;          // ... for this many frames in a row (consecutive observations, hence frames); tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
  double occlusion_hold_factor = 0.6;  // under this x the average nothing learns and the status is uncertain; skytrack; tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
  double min_colour_evidence = 0.15; // the colour checks run only while the average evidence reaches this; skytrack; tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
  double occlusion_peak_factor = 0.85;  // ... and act only while the response peak is under this x its running average (1: always); tuned on: shared-15 (dtb70/Surfing06, uav123/wakeboard3), issue 3 (0ec3eef)
  bool keep_reference_peak = false;  // that average survives a re-detection (else it restarts at the candidate's peak); skytrack
  double redetect_evidence_factor = 0.25; // re-detection candidates need this x the average evidence (when the checks run); tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
  double redetect_evidence_pass = 1.0; // ... and with this x the average they pass the histogram check (redetect_colour_factor) too (0: never); tuned on: loop seeds 1-20 + shared-15, issue 3 (0ec3eef)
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
  // Provenance: chosen on loop seed 10 of seeds 1-20 and checked on shared-15, issue 3 (cedf1d7).
  int redetect_scale_levels = 2;
  double redetect_scale_ratio = 1.35;
  int redetect_scale_after_frames = 30;  // a count of re-detection attempts (one size each), hence frames
  // Confirmation: a re-detection is accepted after redetect_confirm_frames frames in a row with a
  // passing candidate within redetect_confirm_radius_factor target sizes of the last one (moved with
  // the camera), as a radar tracker confirms a new track; a chance match on clutter while the target is
  // hidden rarely passes twice in a row at one place. 1: the first passing candidate (seed 000; kcf,
  // whose 10 fps benchmark sequences lose more to the delay than they gain); kcf-onboard: 3. skytrack
  // Provenance: 1 and kcf-onboard's 3 chosen on shared-15 (person9) and loop seeds 1-20, issue 3 (2055cda).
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
  // Provenance: 0 chosen on shared-15 (person9, wakeboard3), issue 3.
  double redetect_motion_interval_s = 0.0;
  detection::MotionDetectorParams motion;  // the moving-object detector (section "motion")

  // Issue 18 item 3: what small targets in front of textured ground need (kcf-robust). Each is off in
  // kcf's defaults; docs/BENCHMARKS.md has each one's measurement and which sequences chose its value.
  // (b) A search window sized for tiny targets: the window's shorter side spans at least
  // min_window_px image px (the padding grows for a small target, up to max_padding), so that a
  // 12 px target that moves 5 px a frame stays inside it; the Gaussian narrowing of the cosine
  // window (window_sigma_factor) keeps the features weighted to the target, which makes the larger
  // window a masked filter on a larger sample, the cheap form of background-aware training
  // (BACF, Kiani Galoogahi, Fagg, Lucey ICCV 2017: a target-sized filter trained on all shifts of a
  // larger window). 0: off (the padding alone, as KCF). skytrack
  double min_window_px = 0.0;        // image px, [0, 2000]
  double max_padding = 4.0;          // the padding min_window_px may grow to, [0, 10]
  // (c) A stored appearance model checks the filter's answer (appearance_verifier.hpp): the found
  // box's similarity to a grey template from trusted frames, against the target's surroundings.
  bool appearance_check = false;     // on/off; skytrack
  int appearance_template_px = 12;   // template side, template px, [4, 64]
  double appearance_min_contrast = 0.04;   // the check applies only while the target differs from its surroundings by this (mean |grey| / 255), [0, 1]
  // Thresholds relative to the running average similarity (its rate peak_average_rate, from the
  // first frame after the selection, over the frames the check did not doubt): a patch of ground can
  // look like a plain target, if less than the target does. A factor of 0 switches its rule off.
  double appearance_uncertain_factor = 0.5;  // under this x the average the status is uncertain (nothing else changes), [0, 2]
  double appearance_hold_factor = 0.0;  // under this x the average: uncertain and nothing learns (0: never), [0, 2]
  double appearance_lost_factor = 0.3;  // under this x the average for appearance_frames frames in a row: lost, [0, 2]
  // Consecutive observations, hence frames: a target that turns changes its look for a second or two
  // (antiuav_ir/video_4: 20 frames) while a box left on the ground stays unlike it. [1, 1000]
  int appearance_frames = 10;
  double appearance_redetect_factor = 0.9;  // re-detection candidates need this x the average, [0, 2]
  double appearance_rate = 0.02;     // learning rate of the template (and the surroundings' reference) on verified frames, [0, 1]
  // (e) Aspect ratio: a second DSST filter (scale_filter.hpp, aspect mode, the "scale" section's
  // parameters) whose samples trade width for height at one area, run with the scale filter: a car
  // turning changes its box's aspect ratio, which one scale cannot follow (separate width and height
  // scales, as in fDSST's successors; Danelljan et al. TPAMI 2017 estimate one). skytrack
  bool aspect_adaptation = false;
  double max_aspect_change = 3.0;    // the aspect ratio stays within [1 / this, this] x the initial one, [1, 100]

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
    v.field("min_window_px", min_window_px, 0.0, 2000.0);
    v.field("max_padding", max_padding, 0.0, 10.0);
    v.field("appearance_check", appearance_check);
    v.field("appearance_template_px", appearance_template_px, 4, 64);
    v.field("appearance_min_contrast", appearance_min_contrast, 0.0, 1.0);
    v.field("appearance_uncertain_factor", appearance_uncertain_factor, 0.0, 2.0);
    v.field("appearance_hold_factor", appearance_hold_factor, 0.0, 2.0);
    v.field("appearance_lost_factor", appearance_lost_factor, 0.0, 2.0);
    v.field("appearance_frames", appearance_frames, 1, 1000);
    v.field("appearance_rate", appearance_rate, 0.0, 1.0);
    v.field("appearance_redetect_factor", appearance_redetect_factor, 0.0, 2.0);
    v.field("aspect_adaptation", aspect_adaptation);
    v.field("max_aspect_change", max_aspect_change, 1.0, 100.0);
  }
};

// Checks cross-field consistency (thresholds ordered, blob ratios ordered, odd scale count, ...).
Status validate(const KcfParams& params);

}  // namespace skytrack::vision

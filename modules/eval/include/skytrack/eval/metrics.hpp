#pragma once
// One-pass-evaluation (OPE) metrics, with pysot's conventions (pysot/toolkit/evaluation/ope_benchmark.py,
// which reproduce the OTB toolkit: Wu, Lim, Yang, "Object Tracking Benchmark", TPAMI 2015, section 4.1).
//
// Per frame, with the ground-truth box g and the tracker's box p (either may be missing):
//  - IoU = |g ∩ p| / |g ∪ p| on continuous boxes (no +1 pixel), 0 without overlap;
//  - centre error = |c(g) - c(p)| in pixels, c(b) = (x + w/2, y + h/2);
//  - normalised centre error (LaSOT, Fan et al. CVPR 2019, eq. 1; pysot eval_norm_precision):
//    the centre difference divided by the ground truth's width and height per axis;
//  - Anti-UAV state score (Jiang et al., "Anti-UAV: A Large-Scale Benchmark for Vision-based UAV
//    Tracking", IEEE T-MM 2021, eq. 1; the 2021 challenge's evaluation, github.com/ZhaoJ9014/Anti-UAV
//    Eval/test.py `eval`): SA = (1/T) sum_t [IoU_t * d(v_t > 0) + p_t * (1 - d(v_t > 0))], v_t the
//    ground truth's visibility flag (here: a ground-truth box exists), p_t = 1 when the tracker gives
//    no prediction on a frame where the target is absent, else 0. So: IoU when the target is present
//    (0 without a prediction); on an absent frame 1 without a prediction, 0 with one (a kept "lost"
//    box counts as a prediction). The sequence's SA is the mean over all its T frames; the overall SA
//    is the mean over sequences, as the challenge's `np.mean(overall_performance)`. Not included: the
//    penalty for empty predictions on visible frames that the 3rd Anti-UAV challenge (2023) added.
//  - output status (optional, when the caller passes one per frame): what the tracker claimed,
//    tracking / uncertain / lost.
// A frame where the target is absent or the tracker gives no box is a failure at every threshold of
// the success and precision curves, and stays in their denominator (UAV123 rule, Mueller et al.
// ECCV 2016). pysot's success_overlap does the same (IoU -1); its success_error gives absent frames
// distance -1, which counts as a precision hit (-1 <= d): we count them as misses in every curve, as
// the UAV123 rule asks, so precision is comparable with success.
//
// Per sequence:
//  - success curve S(t) = share of frames with IoU > t at t = 0, 0.05, ..., 1 (21 thresholds); success
//    AUC = mean of S over the thresholds (pysot "Success");
//  - precision curve P(d) = share of frames with centre error <= d at d = 0, 1, ..., 50 px; P(20);
//  - normalised precision curve N(r) at r = 0, 0.01, ..., 0.5; N(0.2);
//  - mean centre error over the frames that have both a ground-truth box and a prediction (seed 004,
//    section 4.1, "average center location error");
//  - succeeded frames: frames with IoU > 0.5 (seed 004, Table 3: "correctly tracked frames");
//  - state accuracy = mean state score over all frames;
//  - confident-wrong frames (needs the output status): frames where the target is present, the
//    tracker's status is `tracking` and IoU < 0.1 (kOffTargetIou; a `tracking` frame without a valid
//    box counts as IoU 0); their fraction is over the target-present frames (0 when there are none).
//    These are the frames a downstream consumer (estimator, gimbal, strategy) would act on a wrong box;
//  - failures and time to recover (no status needed). A frame is "on target" when the target is
//    present and the prediction has IoU >= 0.1 (kOffTargetIou), "off target" when the target is
//    present and there is no prediction or IoU < 0.1; absent frames are neither. A failure starts at
//    an off-target frame once the tracker has been on target at least once since the sequence start
//    (or since its last failure ended); it ends at the first later on-target frame, and its time to
//    recover is that frame's index minus the failure's first frame (>= 1), counting every frame in
//    between, absent ones included (elapsed time, the time a pursuer flies without the target). A
//    failure still open at the sequence end is "never recovered". Reported: failures, recovered,
//    never recovered, and the mean and median time to recover over the recovered failures, in frames;
//    seconds = frames / frame rate (the report's frame_rate_hz).

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "skytrack/eval/ground_truth.hpp"

namespace skytrack::eval {

inline constexpr int kSuccessThresholds = 21;         // IoU 0, 0.05, ..., 1
inline constexpr int kPrecisionThresholds = 51;       // centre error 0, 1, ..., 50 px
inline constexpr int kNormPrecisionThresholds = 51;   // normalised centre error 0, 0.01, ..., 0.5
inline constexpr int kPrecisionIndex = 20;            // 20 px (OTB)
inline constexpr int kNormPrecisionIndex = 20;        // 0.2 (LaSOT)
inline constexpr double kSucceededIou = 0.5;          // seed 004 Table 3 and PASCAL VOC overlap criterion
inline constexpr double kReacquiredIou = 0.3;         // "back on the target": issue 2's person9 criterion
inline constexpr double kOffTargetIou = 0.1;          // IoU < 0.1: off the target (confident-wrong, failures); issue 18

// Thresholds computed as numpy.arange computes them (start + i * step), so ties resolve as in pysot.
constexpr double success_threshold(int i) { return i * 0.05; }
constexpr double precision_threshold_px(int i) { return static_cast<double>(i); }
constexpr double norm_precision_threshold(int i) { return i / 100.0; }

double iou(const cv::Rect2d& a, const cv::Rect2d& b);
cv::Point2d box_centre(const cv::Rect2d& b);
double centre_error_px(const cv::Rect2d& gt, const cv::Rect2d& pred);
double normalised_centre_error(const cv::Rect2d& gt, const cv::Rect2d& pred);

// A box usable as a prediction: finite, positive width and height.
bool is_valid_box(const cv::Rect2d& b);

// What the tracker claimed about a frame, as the metrics see it. kUnknown: the caller gave no status.
enum class OutputStatus { kUnknown, kTracking, kUncertain, kLost };

struct FrameScore {
  bool sequence_start = false;         // first frame of a sequence (score_frames sets it on frame 0), so
                                       // a pooled span of several sequences keeps failures apart
  bool gt_present = false;
  bool predicted = false;
  double iou = 0.0;                    // valid when gt_present && predicted
  double centre_error_px = 0.0;        // valid when gt_present && predicted
  double norm_centre_error = 0.0;      // valid when gt_present && predicted
  double state_score = 0.0;            // Anti-UAV per-frame score
  OutputStatus status = OutputStatus::kUnknown;
  [[nodiscard]] bool both() const { return gt_present && predicted; }
  [[nodiscard]] bool on_target() const { return both() && iou >= kOffTargetIou; }
  [[nodiscard]] bool off_target() const { return gt_present && !on_target(); }
  [[nodiscard]] bool confident_wrong() const { return off_target() && status == OutputStatus::kTracking; }
};

// Scores each frame. gt and pred must have the same length (checked); statuses, when given, too
// (checked). Without statuses every frame's status is kUnknown.
std::vector<FrameScore> score_frames(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred);
std::vector<FrameScore> score_frames(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred,
                                     std::span<const OutputStatus> statuses);

struct Metrics {
  int frames = 0;              // frames evaluated (the denominator)
  int gt_present_frames = 0;   // frames with a ground-truth box
  int predicted_frames = 0;    // frames where the tracker gave a box
  std::array<double, kSuccessThresholds> success{};
  std::array<double, kPrecisionThresholds> precision{};
  std::array<double, kNormPrecisionThresholds> norm_precision{};
  double auc = 0.0;                                 // mean of `success`
  double precision_20px = 0.0;                      // precision[20]
  double norm_precision_0_2 = 0.0;                  // norm_precision[20]
  std::optional<double> mean_centre_error_px;       // none when no frame has both boxes
  int centre_error_frames = 0;                      // frames the mean centre error is over
  int succeeded_frames = 0;                         // frames with IoU > 0.5
  double succeeded_fraction = 0.0;                  // succeeded_frames / frames
  double state_accuracy = 0.0;                      // Anti-UAV SA
  int absent_frames_silent = 0;                     // absent frames without a prediction (tracker said "lost")
  double mean_iou = 0.0;                            // mean IoU over all frames (failures count 0)
  // Confident-wrong frames (target present, status tracking, IoU < 0.1); none unless every frame has a
  // known status.
  std::optional<int> confident_wrong_frames;
  std::optional<double> confident_wrong_fraction;   // confident_wrong_frames / gt_present_frames (0 without any)
  // Failures and time to recover (see the header comment).
  int failures = 0;                                 // failures started
  int recovered_failures = 0;                       // failures that ended back on target
  int unrecovered_failures = 0;                     // failures still open at the sequence end
  std::vector<int> recovery_frames;                 // time to recover of each recovered failure, frames, in order
  std::optional<double> mean_recovery_frames;       // none without a recovered failure
  std::optional<double> median_recovery_frames;     // none without a recovered failure
};

// A run of frames without the target after it had been seen (occlusion, out of view), and how the
// tracker handled it: how many of those frames it stayed silent on, and how many frames after the
// target's return it first overlapped it again with IoU > 0.3 (0 = on the frame of return).
struct AbsenceEpisode {
  int first_frame = 0;                 // first absent frame
  int frames = 0;                      // length of the absence
  int silent_frames = 0;               // absent frames without a prediction
  std::optional<int> reacquired_after; // none: never re-acquired (or the sequence ends absent)
  bool target_returns = false;         // the target is present again before the sequence ends
};
std::vector<AbsenceEpisode> absence_episodes(std::span<const FrameScore> frames);

Metrics summarise(std::span<const FrameScore> frames);
Metrics compute_metrics(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred);
// With the tracker's status per frame: also the confident-wrong frames.
Metrics compute_metrics(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred, std::span<const OutputStatus> statuses);

// Seconds from frames at a frame rate; none when frames is none or the rate is not positive.
std::optional<double> frames_to_s(const std::optional<double>& frames, double frame_rate_hz);

// The mean over sequences (the benchmark's primary overall figure, as pysot and the OTB toolkit
// average per-sequence curves): curves, AUC, P@20, NP@0.2, state accuracy, succeeded fraction and
// mean IoU are averaged with equal weight per sequence; the mean centre error averages the sequences
// that have one; frame counts are summed. Confident-wrong: counts summed, fraction averaged per
// sequence, none unless every sequence has it. Failures: counts summed, mean and median time to
// recover over all recovered failures of all sequences.
Metrics mean_over_sequences(std::span<const Metrics> per_sequence);

}  // namespace skytrack::eval

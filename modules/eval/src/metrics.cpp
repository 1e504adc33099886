#include "skytrack/eval/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"

namespace skytrack::eval {

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double left = std::max(a.x, b.x);
  const double right = std::min(a.x + a.width, b.x + b.width);
  const double top = std::max(a.y, b.y);
  const double bottom = std::min(a.y + a.height, b.y + b.height);
  const double inter = std::max(0.0, right - left) * std::max(0.0, bottom - top);
  const double uni = a.width * a.height + b.width * b.height - inter;
  if (!(uni > 0.0)) return 0.0;
  return std::clamp(inter / uni, 0.0, 1.0);
}

cv::Point2d box_centre(const cv::Rect2d& b) { return {b.x + 0.5 * b.width, b.y + 0.5 * b.height}; }

double centre_error_px(const cv::Rect2d& gt, const cv::Rect2d& pred) {
  const cv::Point2d d = box_centre(gt) - box_centre(pred);
  return std::hypot(d.x, d.y);
}

double normalised_centre_error(const cv::Rect2d& gt, const cv::Rect2d& pred) {
  const cv::Point2d d = box_centre(gt) - box_centre(pred);
  // pysot adds 1e-16 to the ground truth's size; ground-truth boxes here always have w, h > 0.
  return std::hypot(d.x / gt.width, d.y / gt.height);
}

bool is_valid_box(const cv::Rect2d& b) {
  return std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.width) && std::isfinite(b.height) && b.width > 0 &&
         b.height > 0;
}

std::vector<FrameScore> score_frames(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred) {
  SKYTRACK_CHECK(gt.size() == pred.size(), "score_frames: ground truth and predictions differ in length");
  std::vector<FrameScore> out(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    FrameScore& s = out[i];
    s.sequence_start = i == 0;
    s.gt_present = gt[i].has_value();
    s.predicted = pred[i].has_value() && is_valid_box(*pred[i]);
    if (s.both()) {
      s.iou = iou(*gt[i], *pred[i]);
      s.centre_error_px = centre_error_px(*gt[i], *pred[i]);
      s.norm_centre_error = normalised_centre_error(*gt[i], *pred[i]);
    }
    // Anti-UAV state accuracy (T-MM 2021, eq. 1): IoU_t * v_t + p_t * (1 - v_t).
    s.state_score = s.gt_present ? (s.predicted ? s.iou : 0.0) : (s.predicted ? 0.0 : 1.0);
  }
  return out;
}

std::vector<FrameScore> score_frames(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred,
                                     std::span<const OutputStatus> statuses) {
  SKYTRACK_CHECK(gt.size() == statuses.size(), "score_frames: ground truth and statuses differ in length");
  auto out = score_frames(gt, pred);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].status = statuses[i];
  return out;
}

namespace {

double median_of(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  const std::size_t mid = v.size() / 2;
  return v.size() % 2 == 1 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

void set_recovery_stats(Metrics& m) {
  if (m.recovery_frames.empty()) return;
  double sum = 0.0;
  for (int f : m.recovery_frames) sum += f;
  m.mean_recovery_frames = sum / static_cast<double>(m.recovery_frames.size());
  m.median_recovery_frames = median_of(m.recovery_frames);
}

// Failures and their time to recover (metrics.hpp): armed by an on-target frame, started by an
// off-target frame, ended by the next on-target frame; a sequence start closes an open failure as
// never recovered and disarms.
void count_failures(std::span<const FrameScore> frames, Metrics& m) {
  bool armed = false;
  std::optional<int> failure_start;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    const FrameScore& f = frames[static_cast<std::size_t>(i)];
    if (f.sequence_start) {
      if (failure_start) ++m.unrecovered_failures;
      failure_start.reset();
      armed = false;
    }
    if (f.on_target()) {
      if (failure_start) {
        m.recovery_frames.push_back(i - *failure_start);
        ++m.recovered_failures;
        failure_start.reset();
      }
      armed = true;
    } else if (f.off_target() && armed && !failure_start) {
      failure_start = i;
      ++m.failures;
    }
  }
  if (failure_start) ++m.unrecovered_failures;
  set_recovery_stats(m);
}

}  // namespace

std::optional<double> frames_to_s(const std::optional<double>& frames, double frame_rate_hz) {
  if (!frames || !(frame_rate_hz > 0.0)) return std::nullopt;
  return *frames / frame_rate_hz;
}

Metrics summarise(std::span<const FrameScore> frames) {
  Metrics m;
  m.frames = static_cast<int>(frames.size());
  if (frames.empty()) return m;
  std::array<int, kSuccessThresholds> s_count{};
  std::array<int, kPrecisionThresholds> p_count{};
  std::array<int, kNormPrecisionThresholds> n_count{};
  double cle_sum = 0.0, state_sum = 0.0, iou_sum = 0.0;
  int confident_wrong = 0;
  bool statuses_known = true;
  for (const auto& f : frames) {
    statuses_known = statuses_known && f.status != OutputStatus::kUnknown;
    confident_wrong += f.confident_wrong() ? 1 : 0;
    m.gt_present_frames += f.gt_present ? 1 : 0;
    m.predicted_frames += f.predicted ? 1 : 0;
    state_sum += f.state_score;
    m.absent_frames_silent += !f.gt_present && !f.predicted ? 1 : 0;
    if (!f.both()) continue;
    iou_sum += f.iou;
    for (int i = 0; i < kSuccessThresholds; ++i) s_count[i] += f.iou > success_threshold(i) ? 1 : 0;
    for (int i = 0; i < kPrecisionThresholds; ++i) p_count[i] += f.centre_error_px <= precision_threshold_px(i) ? 1 : 0;
    for (int i = 0; i < kNormPrecisionThresholds; ++i) n_count[i] += f.norm_centre_error <= norm_precision_threshold(i) ? 1 : 0;
    cle_sum += f.centre_error_px;
    ++m.centre_error_frames;
    m.succeeded_frames += f.iou > kSucceededIou ? 1 : 0;
  }
  const double n = static_cast<double>(m.frames);
  double auc = 0.0;
  for (int i = 0; i < kSuccessThresholds; ++i) {
    m.success[i] = s_count[i] / n;
    auc += m.success[i];
  }
  m.auc = auc / kSuccessThresholds;
  for (int i = 0; i < kPrecisionThresholds; ++i) m.precision[i] = p_count[i] / n;
  for (int i = 0; i < kNormPrecisionThresholds; ++i) m.norm_precision[i] = n_count[i] / n;
  m.precision_20px = m.precision[kPrecisionIndex];
  m.norm_precision_0_2 = m.norm_precision[kNormPrecisionIndex];
  if (m.centre_error_frames > 0) m.mean_centre_error_px = cle_sum / m.centre_error_frames;
  m.succeeded_fraction = m.succeeded_frames / n;
  m.state_accuracy = state_sum / n;
  m.mean_iou = iou_sum / n;
  if (statuses_known) {
    m.confident_wrong_frames = confident_wrong;
    m.confident_wrong_fraction = m.gt_present_frames > 0 ? confident_wrong / static_cast<double>(m.gt_present_frames) : 0.0;
  }
  count_failures(frames, m);
  return m;
}

std::vector<AbsenceEpisode> absence_episodes(std::span<const FrameScore> frames) {
  std::vector<AbsenceEpisode> out;
  const int n = static_cast<int>(frames.size());
  int i = 0;
  while (i < n && !frames[static_cast<std::size_t>(i)].gt_present) ++i;  // absent before the first sighting: not an episode
  while (i < n) {
    if (frames[static_cast<std::size_t>(i)].gt_present) {
      ++i;
      continue;
    }
    AbsenceEpisode e;
    e.first_frame = i;
    while (i < n && !frames[static_cast<std::size_t>(i)].gt_present) {
      e.silent_frames += frames[static_cast<std::size_t>(i)].predicted ? 0 : 1;
      ++e.frames;
      ++i;
    }
    e.target_returns = i < n;
    for (int j = i; j < n && frames[static_cast<std::size_t>(j)].gt_present; ++j) {
      const auto& f = frames[static_cast<std::size_t>(j)];
      if (f.both() && f.iou > kReacquiredIou) {
        e.reacquired_after = j - i;
        break;
      }
    }
    out.push_back(e);
  }
  return out;
}

Metrics compute_metrics(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred) {
  const auto scores = score_frames(gt, pred);
  return summarise(scores);
}

Metrics compute_metrics(std::span<const MaybeBox> gt, std::span<const MaybeBox> pred, std::span<const OutputStatus> statuses) {
  const auto scores = score_frames(gt, pred, statuses);
  return summarise(scores);
}

Metrics mean_over_sequences(std::span<const Metrics> per_sequence) {
  Metrics m;
  if (per_sequence.empty()) return m;
  const double n = static_cast<double>(per_sequence.size());
  double cle_sum = 0.0, confident_wrong_fraction_sum = 0.0;
  int cle_sequences = 0, confident_wrong = 0;
  bool confident_wrong_known = true;
  for (const auto& s : per_sequence) {
    confident_wrong_known = confident_wrong_known && s.confident_wrong_frames.has_value();
    if (s.confident_wrong_frames) {
      confident_wrong += *s.confident_wrong_frames;
      confident_wrong_fraction_sum += s.confident_wrong_fraction.value_or(0.0);
    }
    m.failures += s.failures;
    m.recovered_failures += s.recovered_failures;
    m.unrecovered_failures += s.unrecovered_failures;
    m.recovery_frames.insert(m.recovery_frames.end(), s.recovery_frames.begin(), s.recovery_frames.end());
    m.frames += s.frames;
    m.gt_present_frames += s.gt_present_frames;
    m.predicted_frames += s.predicted_frames;
    for (int i = 0; i < kSuccessThresholds; ++i) m.success[i] += s.success[i] / n;
    for (int i = 0; i < kPrecisionThresholds; ++i) m.precision[i] += s.precision[i] / n;
    for (int i = 0; i < kNormPrecisionThresholds; ++i) m.norm_precision[i] += s.norm_precision[i] / n;
    m.auc += s.auc / n;
    m.succeeded_frames += s.succeeded_frames;
    m.succeeded_fraction += s.succeeded_fraction / n;
    m.state_accuracy += s.state_accuracy / n;
    m.absent_frames_silent += s.absent_frames_silent;
    m.mean_iou += s.mean_iou / n;
    m.centre_error_frames += s.centre_error_frames;
    if (s.mean_centre_error_px) {
      cle_sum += *s.mean_centre_error_px;
      ++cle_sequences;
    }
  }
  m.precision_20px = m.precision[kPrecisionIndex];
  m.norm_precision_0_2 = m.norm_precision[kNormPrecisionIndex];
  if (cle_sequences > 0) m.mean_centre_error_px = cle_sum / cle_sequences;
  if (confident_wrong_known) {
    m.confident_wrong_frames = confident_wrong;
    m.confident_wrong_fraction = confident_wrong_fraction_sum / n;
  }
  set_recovery_stats(m);
  return m;
}

}  // namespace skytrack::eval

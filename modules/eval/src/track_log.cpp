#include "skytrack/eval/track_log.hpp"

#include <algorithm>
#include <cstdio>

namespace skytrack::eval {

Result<TrackLog> TrackLog::open(const std::string& path) {
  TrackLog log;
  log.path_ = path;
  log.csv_.open(path, std::ios::trunc);
  if (!log.csv_) return make_error(ErrorCode::kIoError, "cannot write " + path + " (directory not writable?)");
  log.csv_ << kTrackCsvHeader << "\n" << std::flush;
  if (!log.csv_) return make_error(ErrorCode::kIoError, "cannot write " + path);
  return log;
}

Status TrackLog::row(int64_t frame, double time_s, const vision::TrackOutput& out) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%lld,%.6f,%.2f,%.2f,%.2f,%.2f,%.4f,%s\n", static_cast<long long>(frame), time_s,
                out.box_px.x, out.box_px.y, out.box_px.width, out.box_px.height, out.confidence,
                vision::to_string(out.status));
  csv_ << buf << std::flush;
  if (!csv_) return make_error(ErrorCode::kIoError, "writing " + path_ + " failed at frame " + std::to_string(frame));
  ++rows_;
  if (out.status == vision::TrackStatus::kTracking) ++tracking_;
  if (out.status == vision::TrackStatus::kUncertain) ++uncertain_;
  if (out.status == vision::TrackStatus::kLost) ++lost_;
  confidence_sum_ += out.confidence;
  predictions_.push_back(out.status == vision::TrackStatus::kLost ? MaybeBox{} : MaybeBox{out.box_px});
  return ok_status();
}

std::optional<TrackScore> score_track(const std::vector<MaybeBox>& groundtruth, int first_frame,
                                      const std::vector<MaybeBox>& predictions) {
  if (groundtruth.empty() || first_frame < 0 || first_frame >= static_cast<int>(groundtruth.size())) return std::nullopt;
  const int available = std::clamp(static_cast<int>(groundtruth.size()) - first_frame, 0,
                                   static_cast<int>(predictions.size()));
  TrackScore s;
  s.covered = available;
  s.metrics = compute_metrics(std::span<const MaybeBox>(groundtruth.data() + first_frame, static_cast<std::size_t>(available)),
                              std::span<const MaybeBox>(predictions.data(), static_cast<std::size_t>(available)));
  return s;
}

nlohmann::json track_summary_json(const TrackLog& log, const std::optional<TrackScore>& score,
                                  const std::string& groundtruth_file) {
  nlohmann::json j;
  j["frames"] = log.rows();
  j["tracking"] = log.tracking();
  j["uncertain"] = log.uncertain();
  j["lost"] = log.lost();
  j["mean_confidence"] = log.mean_confidence();
  j["csv"] = log.path();
  if (score) {
    const Metrics& m = score->metrics;
    j["groundtruth"] = {{"file", groundtruth_file},
                        {"frames_scored", m.frames},
                        {"frames_target_present", m.gt_present_frames},
                        {"mean_iou", m.mean_iou},
                        {"success_auc", m.auc},
                        {"precision_20px", m.precision_20px},
                        {"norm_precision_0_2", m.norm_precision_0_2},
                        {"state_accuracy", m.state_accuracy},
                        {"mean_centre_error_px",
                         m.mean_centre_error_px ? nlohmann::json(*m.mean_centre_error_px) : nlohmann::json(nullptr)}};
  }
  return j;
}

}  // namespace skytrack::eval

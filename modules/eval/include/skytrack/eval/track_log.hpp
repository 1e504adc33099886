#pragma once
// What `skytrack track` writes, in both of its modes (the tracker alone, and --pipeline through the
// onboard runner): track.csv, one row per frame flushed as it is written, so a killed run keeps every row
// up to its last frame; the counts behind summary.json; and the scores against a ground truth, computed as
// `skytrack bench` computes them (a lost frame is no prediction; absent truth stays in the denominator).
//
// track.csv: frame,time_s,x,y,w,h,confidence,status (box in pixels, top-left origin; status tracking,
// uncertain or lost).

#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "skytrack/core/result.hpp"
#include "skytrack/eval/ground_truth.hpp"
#include "skytrack/eval/metrics.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::eval {

inline constexpr const char* kTrackCsvHeader = "frame,time_s,x,y,w,h,confidence,status";

class TrackLog {
 public:
  // Creates (truncates) path and writes the header. Errors: the file cannot be written.
  static Result<TrackLog> open(const std::string& path);
  // One row, flushed; counted. Errors: the write failed (the file holds every row before it).
  Status row(int64_t frame, double time_s, const vision::TrackOutput& out);
  void close() { csv_.close(); }

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int rows() const { return rows_; }
  [[nodiscard]] int tracking() const { return tracking_; }
  [[nodiscard]] int uncertain() const { return uncertain_; }
  [[nodiscard]] int lost() const { return lost_; }
  [[nodiscard]] double mean_confidence() const { return rows_ > 0 ? confidence_sum_ / rows_ : 0.0; }
  // One per row: the box, or none when lost (as skytrack bench scores them).
  [[nodiscard]] const std::vector<MaybeBox>& predictions() const { return predictions_; }

 private:
  std::ofstream csv_;
  std::string path_;
  int rows_ = 0, tracking_ = 0, uncertain_ = 0, lost_ = 0;
  double confidence_sum_ = 0.0;
  std::vector<MaybeBox> predictions_;
};

// The rows from ground-truth frame first_frame on, scored as skytrack bench does. The overlap is the
// shorter of the two; `covered` says how many rows were scored.
struct TrackScore {
  Metrics metrics;
  int covered = 0;
};
std::optional<TrackScore> score_track(const std::vector<MaybeBox>& groundtruth, int first_frame,
                                      const std::vector<MaybeBox>& predictions);

// summary.json's counts and scores (the caller adds what is particular to its run).
nlohmann::json track_summary_json(const TrackLog& log, const std::optional<TrackScore>& score,
                                  const std::string& groundtruth_file);

}  // namespace skytrack::eval

#pragma once
// The one-pass benchmark runner: every tracker is initialised on the first frame with a ground-truth
// box and run over the rest of the sequence; all trackers of a run see the same decoded frames.
//
// Timing: each sequence is decoded once into memory before any tracker runs (decode_ms). Tracker-only
// time is the wall time of each update() call (init excluded); end-to-end frames per second is
// frames / (decode + init + updates) of that sequence, i.e. what a pipeline that reads the files and
// tracks them would achieve.
//
// Failures: a sequence that cannot be read is recorded with its error and skipped by every tracker;
// a tracker that fails on a sequence (init or update error, or an exception) is recorded for that
// (tracker, sequence) pair, its frames from there on count as "no prediction", and the run goes on.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/eval/metrics.hpp"
#include "skytrack/eval/sequence.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::eval {

// What a frame the tracker reported "lost" counts as.
enum class LostBoxPolicy {
  kEmpty,  // no prediction (default: the Tracker contract says a lost box must not be used)
  kKeep,   // the box the tracker returned (its last known box), as if it had not reported lost
};

struct BenchOptions {
  std::vector<std::string> trackers;          // tracker names; empty = every registered tracker
  std::vector<std::string> sequence_filters;  // keep sequences whose name contains one of these; empty = all
  int max_frames = 0;                         // > 0: evaluate only the first N frames of each sequence
  LostBoxPolicy lost_box = LostBoxPolicy::kEmpty;
  // The frame rate the trackers are told: frame i of a sequence is captured at i / fps s. The
  // datasets record none; 10: UAV123@10fps's, the rate the trackers' defaults were measured at.
  double fps = 10.0;
  // Exact sequence names (paths under the dataset, as data/splits/*.txt list them): when not empty,
  // only these are evaluated (`--split`); these are left out (`--exclude-split`). Names that match no
  // sequence are an error.
  std::vector<std::string> only_sequences;
  std::vector<std::string> excluded_sequences;
};

// What the tracker said about one frame.
enum class FrameState {
  kNotStarted,  // before the initialisation frame (ground truth absent at the start)
  kInit,        // the initialisation frame: the ground-truth box (OTB/pysot convention: counted in the metrics)
  kTracking,
  kUncertain,
  kLost,
  kError,       // after a tracker error: no output
};
const char* to_string(FrameState state);

struct FrameRecord {
  cv::Rect2d box_px;          // the tracker's box (the last known box when lost); empty when none
  double confidence = 0.0;
  FrameState state = FrameState::kNotStarted;
  double update_ms = 0.0;     // update() wall time; 0 for frames without an update() call
};

// The metrics' view of the runner's per-frame states: init and tracking -> tracking (the init frame
// is the ground-truth box), uncertain -> uncertain, lost, not started and error -> lost (no output).
std::vector<OutputStatus> output_statuses(const std::vector<FrameRecord>& frames);

struct Timing {
  int updates = 0;               // update() calls timed
  double init_ms = 0.0;
  double total_update_ms = 0.0;
  double median_update_ms = 0.0;
  double mean_update_ms = 0.0;
  double tracker_fps = 0.0;      // updates / total update time
  double end_to_end_fps = 0.0;   // frames / (decode + init + updates)
};

struct TrackerRun {
  std::string tracker;
  std::vector<FrameRecord> frames;
  std::vector<MaybeBox> predictions;  // what the metrics saw, per frame (after the lost-box policy)
  Metrics metrics;
  Timing timing;
  int lost_frames = 0;                // frames reported lost
  int uncertain_frames = 0;           // frames reported uncertain
  std::vector<AbsenceEpisode> absences;  // target absences and the tracker's behaviour through them
  std::optional<std::string> error;   // tracker failure on this sequence (message names the frame)
};

struct SequenceRun {
  SequenceSpec spec;
  std::optional<std::string> error;   // the sequence could not be read (message names file and line/frame)
  GroundTruth gt;                     // as evaluated (truncated by max_frames)
  int frames = 0;                     // frames evaluated
  int total_frames = 0;               // frames in the sequence
  int init_frame = 0;                 // the first frame with a ground-truth box
  cv::Size size;
  double decode_ms = 0.0;
  std::vector<TrackerRun> runs;       // one per tracker, in BenchResult::trackers order
};

struct TrackerSummary {
  std::string tracker;
  int sequences = 0;          // sequences evaluated
  int errors = 0;             // sequences where the tracker failed
  Metrics mean;               // mean over sequences (primary)
  Metrics pooled;             // all frames of all sequences pooled
  Timing timing;              // over all frames of all sequences: median and mean update time, fps
};

struct BenchResult {
  std::string dataset;
  BenchOptions options;
  std::vector<std::string> trackers;
  std::vector<SequenceRun> sequences;   // evaluated and failed, sorted by name
  std::vector<TrackerSummary> overall;  // one per tracker
  [[nodiscard]] int failed_sequences() const;
};

struct ProgressEvent {
  enum class Kind { kSequenceLoaded, kSequenceFailed, kTrackerProgress, kTrackerDone };
  Kind kind = Kind::kSequenceLoaded;
  int sequence_index = 0;       // 0-based
  int sequence_count = 0;
  std::string sequence;
  std::string tracker;          // tracker events
  int frame = 0;                // frames processed so far (tracker events)
  int frames = 0;               // frames of the sequence
  double running_fps = 0.0;     // tracker-only fps so far (tracker events)
  double decode_ms = 0.0;       // kSequenceLoaded
  const SequenceRun* run = nullptr;         // kSequenceLoaded / kSequenceFailed
  const TrackerRun* tracker_run = nullptr;  // kTrackerDone
  std::string message;          // kSequenceFailed
};
using ProgressCallback = std::function<void(const ProgressEvent&)>;

// Checks the tracker names against the registry (empty = all registered). Error listing the known
// trackers for an unknown name; nothing is run.
Result<std::vector<std::string>> resolve_trackers(const vision::TrackerRegistry& registry, const std::vector<std::string>& names);

// Predictions the metrics see for a run's frames under a lost-box policy.
std::vector<MaybeBox> predictions_of(const std::vector<FrameRecord>& frames, LostBoxPolicy policy);

// Runs one tracker over a decoded sequence, starting at init_frame, as the closed loop runs it minus
// the prior: frame i is given with its capture time i / fps s (fps > 0). progress (may be empty) is
// called every few frames with kTrackerProgress, outside the timed calls.
TrackerRun run_tracker(const vision::TrackerRegistry& registry, const std::string& tracker, const LoadedSequence& sequence,
                       int init_frame, LostBoxPolicy policy, double fps,
                       const std::function<void(int frame, double running_fps)>& progress = {});
// The same with the tracker created from a YAML map of its parameters (empty: its defaults), as
// `skytrack track --tracker-config` does; an error creating it is recorded as the run's error.
TrackerRun run_tracker(const vision::TrackerRegistry& registry, const std::string& tracker, const YAML::Node& params,
                       const LoadedSequence& sequence, int init_frame, LostBoxPolicy policy, double fps,
                       const std::function<void(int frame, double running_fps)>& progress = {});

// Overall figures per tracker over the sequences that were read.
std::vector<TrackerSummary> summarise_benchmark(const std::vector<SequenceRun>& sequences, const std::vector<std::string>& trackers);

// Discovers, loads and evaluates. Errors (before any tracker runs): an unknown tracker, a missing
// dataset folder, no sequences found or none left after the filter. Everything else is recorded in
// the result.
Result<BenchResult> run_benchmark(const vision::TrackerRegistry& registry, const std::string& dataset_dir,
                                  const BenchOptions& options, const ProgressCallback& progress = {});

}  // namespace skytrack::eval

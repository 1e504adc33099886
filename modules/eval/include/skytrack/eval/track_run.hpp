#pragma once
// The tracker alone on a frame source, as `skytrack track` runs it: read to the start frame, check the
// initial box, then one update per frame; a frame that cannot be decoded becomes a lost row at the last
// box and the run goes on. What happens to each row (the CSV, the annotated video, a live window) is
// the caller's `emit`; the command only parses options and wires these calls.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/io/frame_source.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::eval {

struct StartFrame {
  io::Frame frame;       // the first decodable frame whose index is at least the start frame
  Timestamp t_first;     // the source's first frame time (row times count from it)
  int next_index = 0;    // index of the next frame the source will return
};
// Errors, naming the input: the start frame cannot be decoded, the source has no frames or fewer than
// start_frame + 1. Corrupt frames before the start frame are skipped.
Result<StartFrame> read_to_start_frame(io::FrameSource& source, int start_frame);

// The initial box on the start frame. Errors: fewer than half of it inside the image, or what
// vision::validate_init says, each naming the box and the frame.
Status validate_roi(const cv::Mat& image, const cv::Rect2d& roi_px, int frame_index);

struct TrackedRow {
  int index = 0;
  double time_s = 0.0;                // since the source's first frame
  vision::TrackOutput output;
  cv::Mat image;                      // the frame (the last decoded one for a corrupt frame)
  std::string note;                   // "init", "corrupt frame: not decoded", or empty
};

struct TrackLoopParams {
  int max_rows = 0;                   // stop after this many rows (0: all)
  double fps = 30.0;                  // the source's rate: a corrupt frame's time when its length is known
  bool known_length = false;          // the source knows its frame count (files, folders)
  std::string tracker_name;           // for messages
};

struct TrackLoopStats {
  int rows = 0;
  std::vector<int> corrupt_frames;
  int updates = 0;
  double tracker_s = 0.0;             // inside update() (tracker-only speed)
  double loop_s = 0.0;                // the whole loop, decoding and the caller's emit included
  std::string error;                  // a tracker failure (empty when none): the run stopped there
};

// Emits the start frame's row (the initial box, "init") and then one row per frame, until the source
// ends, max_rows, emit returns false (its own failure or a stop asked by the user) or keep_going()
// returns false (a signal). `tracker` has been initialised on start.frame with roi_px. warn() hears of
// each corrupt frame.
TrackLoopStats run_tracker_loop(io::FrameSource& source, vision::Tracker& tracker, StartFrame start,
                                const cv::Rect2d& roi_px, const TrackLoopParams& params,
                                const std::function<bool(const TrackedRow&)>& emit,
                                const std::function<bool()>& keep_going,
                                const std::function<void(const std::string&)>& warn);

}  // namespace skytrack::eval

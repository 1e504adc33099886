#include "skytrack/eval/track_run.hpp"

#include <cstdio>

namespace skytrack::eval {
namespace {

std::string format_box(const cv::Rect2d& b) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%g,%g,%g,%g", b.x, b.y, b.width, b.height);
  return buf;
}

}  // namespace

Result<StartFrame> read_to_start_frame(io::FrameSource& source, int start_frame) {
  std::optional<Timestamp> t_first;
  int next_index = 0;
  while (true) {
    auto f = source.next();
    const int index = next_index++;
    if (!f) {
      if (index == start_frame)
        return make_error(f.error().code, "frame " + std::to_string(index) +
                                              " (the frame to initialise the tracker on) cannot be decoded: " +
                                              f.error().message + "; pass another --start-frame");
      continue;  // a corrupt frame before the start frame
    }
    if (!f->has_value()) {
      if (index == 0) return make_error(ErrorCode::kInvalidArgument, "--input: " + source.describe() + " has no frames (empty video?)");
      return make_error(ErrorCode::kInvalidArgument, "--start-frame " + std::to_string(start_frame) + ": " +
                                                         source.describe() + " has only " + std::to_string(index) +
                                                         " frames");
    }
    io::Frame frame = std::move(**f);
    if (!t_first) t_first = frame.t;
    next_index = frame.index + 1;
    if (frame.index >= start_frame) return StartFrame{std::move(frame), *t_first, next_index};
  }
}

Status validate_roi(const cv::Mat& image, const cv::Rect2d& roi, int frame_index) {
  const auto s = vision::validate_init(image, roi);
  if (s) return s;
  const cv::Size size = image.size();
  const double inside = (roi & cv::Rect2d(0, 0, size.width, size.height)).area();
  if (inside < 0.5 * roi.area())
    return make_error(ErrorCode::kInvalidArgument, "--roi " + format_box(roi) + " lies outside the " +
                                                       std::to_string(size.width) + "x" + std::to_string(size.height) +
                                                       " image of frame " + std::to_string(frame_index) +
                                                       " (at least half of the box must be inside)");
  return make_error(s.error().code,
                    "--roi " + format_box(roi) + " on frame " + std::to_string(frame_index) + ": " + s.error().message);
}

TrackLoopStats run_tracker_loop(io::FrameSource& source, vision::Tracker& tracker, StartFrame start,
                                const cv::Rect2d& roi_px, const TrackLoopParams& params,
                                const std::function<bool(const TrackedRow&)>& emit,
                                const std::function<bool()>& keep_going,
                                const std::function<void(const std::string&)>& warn) {
  TrackLoopStats stats;
  const Stopwatch loop_clock;
  TrackedRow row;
  row.index = start.frame.index;
  row.time_s = to_seconds(start.frame.t - start.t_first);
  row.output.box_px = roi_px;
  row.output.confidence = 1.0;
  row.output.status = vision::TrackStatus::kTracking;
  row.image = start.frame.image;
  row.note = "init";
  bool ok = emit(row);
  ++stats.rows;
  int next_index = start.next_index;
  while (ok && keep_going() && (params.max_rows <= 0 || stats.rows < params.max_rows)) {
    auto f = source.next();
    const int index = next_index++;
    if (!f) {
      // A frame that cannot be decoded: reported, recorded as lost at the last box, and skipped.
      warn("frame " + std::to_string(index) + " skipped: " + f.error().message);
      stats.corrupt_frames.push_back(index);
      row.index = index;
      if (params.known_length) row.time_s = index / params.fps;
      row.output.status = vision::TrackStatus::kLost;
      row.output.confidence = 0.0;
      row.output.psr.reset();
      row.note = "corrupt frame: not decoded";
      ok = emit(row);
      ++stats.rows;
      continue;
    }
    if (!f->has_value()) break;
    io::Frame frame = std::move(**f);
    next_index = frame.index + 1;
    const Stopwatch t;
    std::optional<Result<vision::TrackOutput>> out;
    try {
      out.emplace(tracker.update(frame.image, frame.t));
    } catch (const std::exception& e) {
      out.emplace(make_error(ErrorCode::kInternal, std::string("exception: ") + e.what()));
    }
    stats.tracker_s += t.elapsed_s();
    ++stats.updates;
    if (!*out) {
      stats.error = "tracker " + params.tracker_name + " failed on frame " + std::to_string(frame.index) + ": " +
                    out->error().message;
      break;
    }
    row.index = frame.index;
    row.time_s = to_seconds(frame.t - start.t_first);
    row.output = **out;
    row.image = frame.image;
    row.note.clear();
    ok = emit(row);
    ++stats.rows;
  }
  stats.loop_s = loop_clock.elapsed_s();
  return stats;
}

}  // namespace skytrack::eval

#include "track_pipeline.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <span>

#include "overlay.hpp"
#include "stop_signals.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/eval/track_log.hpp"
#include "skytrack/io/atomic_file.hpp"
#include "skytrack/io/video_writer.hpp"
#include "skytrack/onboard/csv_log.hpp"
#include "skytrack/onboard/kinematic_vehicle.hpp"
#include "skytrack/onboard/replay.hpp"
#include "skytrack/onboard/runner.hpp"

namespace skytrack::app {
namespace {

// Stops the replay at a signal or after max_frames (the Timeline ends; everything so far is written).
class StoppableReplay final : public onboard::Timeline {
 public:
  StoppableReplay(onboard::ReplaySession& s, int max_frames, const eval::TrackLog& log)
      : s_(s), max_(max_frames), log_(log) {}
  [[nodiscard]] Timestamp now() const override { return s_.now(); }
  Result<bool> wait_until(Timestamp deadline) override {
    if (StopSignals::received() != 0 || (max_ > 0 && log_.rows() >= max_)) return false;
    return s_.wait_until(deadline);
  }

 private:
  onboard::ReplaySession& s_;
  int max_;
  const eval::TrackLog& log_;
};

// track.csv as `skytrack track` writes it, the annotated video, and the counts for the summary.
class TrackOutputs final : public onboard::RunnerObserver {
 public:
  TrackOutputs(const PipelineTrackInputs& in, eval::TrackLog& log, std::optional<io::VideoWriter>& video)
      : in_(in), log_(log), video_(video) {}
  void on_frame(const onboard::FrameEvent& e) override {
    if (e.frame->index < in_.start_frame) return;
    vision::TrackOutput out;
    std::string note;
    if (e.selected_now) {
      out.box_px = in_.roi_px;
      out.confidence = 1.0;
      out.status = vision::TrackStatus::kTracking;
      note = "init";
    } else if (e.output) {
      out = e.output->track;
      note = std::string(pipeline::to_string(e.output->phase)) + ", mode " + control::to_string(e.mode);
      if (e.output->relative) {
        char buf[64];
        std::snprintf(buf, sizeof buf, ", d %.1f m", e.output->relative->distance_m);
        note += buf;
      }
    } else {
      return;  // before the selection
    }
    last_box_ = out.box_px;
    row(e.frame->index, e.frame->t_capture.seconds(), out);
    if (video_ && video_->is_open()) {
      OverlayInfo info;
      info.frame_index = static_cast<int>(e.frame->index);
      info.time_s = e.frame->t_capture.seconds();
      info.tracker = in_.tracker_name + " + pipeline";
      info.output = out;
      info.note = note;
      if (e.frame->index < static_cast<int64_t>(in_.groundtruth.size()))
        info.groundtruth_px = in_.groundtruth[static_cast<std::size_t>(e.frame->index)];
      cv::Mat canvas = e.frame->image.clone();
      draw_track_overlay(canvas, info);
      if (auto st = video_->write(canvas); !st) {
        error = st.error().message;
        video_->close();
      }
    }
    last_index_ = e.frame->index;
  }
  void on_frame_error(Timestamp t, const Error& err) override {
    std::cerr << "skytrack track: warning: a frame was skipped: " << err.message << "\n";
    vision::TrackOutput out;
    out.box_px = last_box_;
    ++last_index_;
    corrupt.push_back(last_index_);
    row(last_index_, t.seconds(), out);
  }
  void row(int64_t index, double t_s, const vision::TrackOutput& out) {
    if (auto st = log_.row(index, t_s, out); !st && error.empty()) error = st.error().message;
  }
  std::vector<int64_t> corrupt;
  std::string error;

 private:
  const PipelineTrackInputs& in_;
  eval::TrackLog& log_;
  std::optional<io::VideoWriter>& video_;
  cv::Rect2d last_box_;
  int64_t last_index_ = -1;
};

int fail(const std::string& m, int code = 1) {
  std::cerr << "skytrack track: " << m << "\n";
  return code;
}

}  // namespace

int run_track_pipeline(PipelineTrackInputs in) {
  pipeline::PipelineParams pipeline_params;
  if (!in.pipeline_config.empty()) {
    auto p = load_params_file<pipeline::PipelineParams>(in.pipeline_config);
    if (!p) return fail("--pipeline-config: " + p.error().message, 2);
    pipeline_params = *p;
  }
  onboard::ReplayParams replay;
  replay.hfov_deg = in.hfov_deg;
  replay.mount.gimbal_controllable = false;  // a recorded video: nothing turns the camera
  replay.mount.p_body_cam_m = Vec3::Zero();
  auto session_r = onboard::ReplaySession::create(std::move(in.source), std::nullopt, replay);
  if (!session_r) return fail("--input: " + session_r.error().message);
  onboard::ReplaySession& session = **session_r;

  onboard::KinematicVehicleParams vp;
  vp.move = false;
  vp.altitude_m = in.altitude_m;
  vp.gimbal_pitch_deg = in.camera_pitch_deg;
  onboard::KinematicVehicle vehicle(vp, session);
  onboard::FixedSelection selector(in.roi_px, in.start_frame);

  const std::filesystem::path csv_path = in.out_dir / "track.csv";
  auto track_log = eval::TrackLog::open(csv_path.string());
  if (!track_log) return fail("--output: " + track_log.error().message);
  auto log = onboard::CsvLog::open(in.out_dir.string());
  if (!log) return fail("--output: " + log.error().message);
  std::optional<io::VideoWriter> video;
  if (!in.no_video) {
    const auto& k = session.camera().intrinsics();
    auto w = io::VideoWriter::open((in.out_dir / "track").string(), cv::Size(k.width_px, k.height_px), in.fps);
    if (!w) return fail("--output: " + w.error().message + " (pass --no-video to skip the video)");
    video.emplace(std::move(*w));
  }

  TrackOutputs outputs(in, *track_log, video);
  StoppableReplay timeline(session, in.max_frames, *track_log);
  onboard::RunnerParams rp;
  auto runner = onboard::OnboardRunner::create(rp, pipeline_params, {}, std::move(in.tracker), timeline, session,
                                               vehicle, selector);
  if (!runner) return fail("pipeline: " + runner.error().message, 2);
  for (const auto& o : (*runner)->overrides())
    if (!in.quiet) std::cerr << "skytrack track: the camera and vehicle set " << o << "\n";
  (*runner)->add_observer(&outputs);
  (*runner)->add_observer(log->get());

  std::optional<StopSignals> signals;
  signals.emplace();
  const Stopwatch sw;
  auto stats = (*runner)->run();
  const double wall_s = sw.elapsed_s();
  const bool interrupted = StopSignals::received() != 0;
  signals.reset();
  if (video) video->close();
  std::string run_error = !stats ? stats.error().message : outputs.error;
  if (run_error.empty() && !(*log)->error().empty()) run_error = (*log)->error();

  const std::optional<eval::TrackScore> score = eval::score_track(in.groundtruth, in.start_frame, track_log->predictions());
  nlohmann::json j = eval::track_summary_json(*track_log, score, in.groundtruth_file);
  j["mode"] = "pipeline";
  j["source"] = session.describe();
  j["tracker"] = in.tracker_name;
  j["roi"] = {in.roi_px.x, in.roi_px.y, in.roi_px.width, in.roi_px.height};
  j["start_frame"] = in.start_frame;
  j["corrupt_frames"] = outputs.corrupt;
  j["camera"] = {{"altitude_m", in.altitude_m}, {"pitch_deg", in.camera_pitch_deg}, {"hfov_deg", in.hfov_deg}};
  j["overrides"] = (*runner)->overrides();
  if (stats) {
    j["control_steps"] = stats->control_steps;
    j["pipeline_wall_s"] = stats->pipeline_wall_s;
    j["end_to_end_fps"] = wall_s > 0 ? track_log->rows() / wall_s : 0.0;
  }
  j["interrupted"] = interrupted;
  j["error"] = run_error.empty() ? nlohmann::json(nullptr) : nlohmann::json(run_error);
  if (auto st = io::write_file_atomic((in.out_dir / "summary.json").string(), j.dump(2) + "\n"); !st && run_error.empty())
    run_error = st.error().message;
  std::cout << "skytrack track --pipeline: " << in.tracker_name << " on " << session.describe() << "\n  frames "
            << track_log->rows() << ": tracking " << track_log->tracking() << ", uncertain " << track_log->uncertain()
            << ", lost " << track_log->lost() << "\n  wrote " << csv_path.string() << ", " << (*log)->frames_path() << ", "
            << (*log)->control_path() << (video ? ", " + video->path() : std::string()) << ", "
            << (in.out_dir / "summary.json").string() << "\n";
  if (score) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "  vs ground truth (%d frames): success AUC %.3f, precision@20px %.3f\n",
                  score->metrics.frames, score->metrics.auc, score->metrics.precision_20px);
    std::cout << buf;
  }
  if (!run_error.empty()) return fail(run_error + " (the outputs hold every frame up to there)");
  if (interrupted) return 130;
  return 0;
}

}  // namespace skytrack::app

#pragma once
// skytrack track --pipeline: the whole onboard pipeline (tracker, geolocation, IMM-EKF, gimbal and
// following outputs) on a video with no vehicle, through the same onboard runner that flies the simulator.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/eval/ground_truth.hpp"
#include "skytrack/io/frame_source.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::app {

struct PipelineTrackInputs {
  std::unique_ptr<io::FrameSource> source;
  std::unique_ptr<vision::Tracker> tracker;
  std::string tracker_name;
  cv::Rect2d roi_px;
  int start_frame = 0;
  int max_frames = 0;                     // 0: all
  std::filesystem::path out_dir;
  std::vector<eval::MaybeBox> groundtruth;  // for the overlay and the scores (may be empty)
  std::string groundtruth_file;
  std::string pipeline_config;            // YAML PipelineParams (may be empty)
  double altitude_m = 5.0;                // the camera's height above the ground
  double camera_pitch_deg = -45.0;        // its tilt (-90: nadir)
  double hfov_deg = 60.0;                 // its horizontal field of view
  double fps = 30.0;                      // of the source (for the video)
  bool no_video = false;
  bool quiet = false;
};

// Returns the process exit code (0, 1 error, 2 usage, 130 interrupted).
int run_track_pipeline(PipelineTrackInputs in);

}  // namespace skytrack::app

#pragma once
// The one visual-tracker interface of the project. Every tracker (our KCF, the seed-004 framework,
// OpenCV's baselines, ...) implements it and is created by name from a TrackerRegistry.
//
// Boxes are in pixels of the frame given to update(), top-left origin (x right, y down), as cv::Rect2d.
// Frames are 8-bit BGR (CV_8UC3) or grey (CV_8UC1); a tracker converts as it needs.

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::vision {

enum class TrackStatus {
  kTracking,   // confident: the box is on the target
  kUncertain,  // the box is the best guess but the score is low (partial occlusion, blur, ...)
  kLost,       // the target is not visible; box_px holds the last known box, and must not be used as a measurement
};

const char* to_string(TrackStatus status);  // "tracking", "uncertain", "lost"

struct TrackOutput {
  cv::Rect2d box_px;              // estimated box (last known box when lost)
  double confidence = 0.0;        // tracker score: KCF response peak; 1/0 for trackers that give none
  std::optional<double> psr;      // peak-to-sidelobe ratio of the response, where the tracker has one
  TrackStatus status = TrackStatus::kLost;
};

struct TrackHint {
  std::optional<cv::Point2d> centre_px;  // where the target's box centre is expected, image px
  std::optional<double> scale;           // its expected size over its size at init (from the range), > 0
  std::optional<double> radius_px;       // with centre_px: the target is within this distance of it, image px
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  [[nodiscard]] virtual std::string name() const = 0;
  // Learns the target in box_px of frame. Errors: empty frame, unsupported type, box not inside the frame.
  virtual Status init(const cv::Mat& frame, const cv::Rect2d& box_px) = 0;
  // Finds the target in the next frame. Errors: update before init, empty or wrong-type frame.
  virtual Result<TrackOutput> update(const cv::Mat& frame) = 0;
  // The last correlation response map (CV_32F, in feature cells, peak at the found position), for
  // trackers that have one; empty otherwise.
  [[nodiscard]] virtual cv::Mat response_map() const { return {}; }
  // What another source (the onboard estimator, from the camera geometry) expects of the target in the
  // next frame given to update(). Applies to that one frame; a tracker may use it or ignore it (the
  // default ignores it).
  virtual void hint_next(const TrackHint& hint) { (void)hint; }
};

// Checks a frame and an initial box the same way for every tracker: non-empty 8-bit 1- or 3-channel
// image, box of positive finite size overlapping the frame by at least half its area.
Status validate_init(const cv::Mat& frame, const cv::Rect2d& box_px);
Status validate_frame(const cv::Mat& frame);

// Creates a tracker from its parameters (a YAML map; empty means the defaults).
using TrackerFactory = std::function<Result<std::unique_ptr<Tracker>>(const YAML::Node& params)>;

class TrackerRegistry {
 public:
  // Registers a tracker under a unique name. Error when the name is taken.
  Status add(const std::string& name, const std::string& description, TrackerFactory factory);
  // Creates a tracker; unknown names get an error listing the known ones.
  [[nodiscard]] Result<std::unique_ptr<Tracker>> create(const std::string& name, const YAML::Node& params = {}) const;
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] std::string description(const std::string& name) const;
  [[nodiscard]] bool contains(const std::string& name) const { return entries_.count(name) != 0; }

 private:
  struct Entry {
    std::string description;
    TrackerFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

// OpenCV contrib trackers behind the same interface, as baselines: opencv-kcf, opencv-csrt,
// opencv-mosse, opencv-medianflow, opencv-mil, opencv-tld, opencv-boosting. They report tracking
// or lost from OpenCV's update() result and confidence 1 or 0 (OpenCV exposes no score).
void register_opencv_trackers(TrackerRegistry& registry);

}  // namespace skytrack::vision

#pragma once
// The one visual-tracker interface of the project. Every tracker (our KCF, the seed-004 framework,
// OpenCV's baselines, ...) implements it and is created by name from a TrackerRegistry.
//
// Boxes are in pixels of the frame given to update(), top-left origin (x right, y down), as cv::Rect2d.
// Frames are 8-bit BGR (CV_8UC3) or grey (CV_8UC1); a tracker converts as it needs.
//
// The contract holds no hidden state between calls: everything a tracker is told about a frame comes
// with it, as arguments of init() and update(): the image, its capture time (t_capture, on any one
// clock; strictly increasing from init() on, so that a tracker can turn intervals in seconds into
// frames) and, for update(), an optional prior of where the target is expected (TrackHint).

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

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

// A prior on the target in one frame, from another source than the image (the onboard estimator, from
// the camera geometry). It applies to the frame it is passed with; a tracker may use it or ignore it.
struct TrackHint {
  std::optional<cv::Point2d> centre_px;  // where the target's box centre is expected, image px
  std::optional<double> scale;           // its expected size over its size at init (from the range), > 0
  std::optional<double> radius_px;       // with centre_px: the target is within this distance of it, image px
  // A place the caller rejected (a false lock: pipeline/false_lock_monitor.hpp): a re-detection must not
  // re-acquire within exclude_radius_px of exclude_centre_px, image px. Both or neither.
  std::optional<cv::Point2d> exclude_centre_px;
  std::optional<double> exclude_radius_px;
  [[nodiscard]] bool excludes(const cv::Point2d& p) const {
    return exclude_centre_px && exclude_radius_px && std::hypot(p.x - exclude_centre_px->x, p.y - exclude_centre_px->y) <= *exclude_radius_px;
  }
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  [[nodiscard]] virtual std::string name() const = 0;
  // Learns the target in box_px of frame, captured at t_capture. Errors: empty frame, unsupported type,
  // box not inside the frame.
  virtual Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) = 0;
  // Finds the target in the next frame, captured at t_capture (after the previous frame's), with an
  // optional prior of where it is expected in this frame (nothing of it carries over to the next
  // call). Errors: update before init, empty or wrong-type frame, a t_capture not after the previous
  // frame's where the tracker uses time. Every override repeats the default argument (std::nullopt),
  // so that the call reads the same through the base class and through a concrete tracker.
  virtual Result<TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                                     const std::optional<TrackHint>& prior = std::nullopt) = 0;
  // The caller's word that what the tracker follows is not the target (the pipeline's false-lock monitor):
  // from the next frame on the tracker searches for the target as after a loss of its own (status lost
  // until it re-acquires; hints' exclusion zones keep it off the rejected place). Returns true when the
  // tracker did so; false when it cannot re-detect (the default): the caller then must not trust its boxes.
  virtual bool declare_lost(Timestamp /*t_capture*/) { return false; }
  // The last correlation response map (CV_32F, in feature cells, peak at the found position), for
  // trackers that have one; empty otherwise.
  [[nodiscard]] virtual cv::Mat response_map() const { return {}; }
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

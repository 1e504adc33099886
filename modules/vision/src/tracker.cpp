#include "skytrack/vision/tracker.hpp"

#include <cmath>

namespace skytrack::vision {

const char* to_string(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTracking: return "tracking";
    case TrackStatus::kUncertain: return "uncertain";
    case TrackStatus::kLost: return "lost";
  }
  return "lost";
}

Status validate_frame(const cv::Mat& frame) {
  if (frame.empty()) return make_error(ErrorCode::kInvalidArgument, "empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    return make_error(ErrorCode::kInvalidArgument, "frame must be 8-bit grey or BGR, got type " + cv::typeToString(frame.type()));
  return {};
}

Status validate_init(const cv::Mat& frame, const cv::Rect2d& box) {
  if (auto s = validate_frame(frame); !s) return s;
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) || !std::isfinite(box.height) ||
      box.width <= 0 || box.height <= 0)
    return make_error(ErrorCode::kInvalidArgument, "initial box must have a positive finite size, got " +
                                                       std::to_string(box.width) + "x" + std::to_string(box.height));
  const cv::Rect2d image(0, 0, frame.cols, frame.rows);
  const double inside = (box & image).area();
  if (inside < 0.5 * box.area())
    return make_error(ErrorCode::kInvalidArgument,
                      "initial box (" + std::to_string(box.x) + "," + std::to_string(box.y) + "," + std::to_string(box.width) +
                          "," + std::to_string(box.height) + ") lies mostly outside the " + std::to_string(frame.cols) + "x" +
                          std::to_string(frame.rows) + " image");
  return {};
}

Status TrackerRegistry::add(const std::string& name, const std::string& description, TrackerFactory factory) {
  if (entries_.count(name)) return make_error(ErrorCode::kInvalidArgument, "tracker '" + name + "' is already registered");
  entries_[name] = Entry{description, std::move(factory)};
  return {};
}

Result<std::unique_ptr<Tracker>> TrackerRegistry::create(const std::string& name, const YAML::Node& params) const {
  const auto it = entries_.find(name);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& [n, e] : entries_) known += (known.empty() ? "" : ", ") + n;
    return make_error(ErrorCode::kNotFound, "unknown tracker '" + name + "' (known trackers: " + known + ")");
  }
  return it->second.factory(params);
}

std::vector<std::string> TrackerRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [n, e] : entries_) out.push_back(n);
  return out;
}

std::string TrackerRegistry::description(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? std::string() : it->second.description;
}

}  // namespace skytrack::vision

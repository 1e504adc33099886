// OpenCV's contrib trackers as baselines behind skytrack's Tracker interface.
#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>
#include <opencv2/video/tracking.hpp>

#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {
namespace {

class OpenCvTracker final : public Tracker {
 public:
  using Maker = std::function<cv::Ptr<cv::Tracker>()>;
  OpenCvTracker(std::string name, Maker maker) : name_(std::move(name)), maker_(std::move(maker)) {}

  [[nodiscard]] std::string name() const override { return name_; }

  Status init(const cv::Mat& frame, Timestamp /*t_capture*/, const cv::Rect2d& box) override {
    if (auto s = validate_init(frame, box); !s) return s;
    // OpenCV's trackers take integer boxes clipped to the image.
    const cv::Rect ibox = cv::Rect(cv::Rect2d(std::round(box.x), std::round(box.y), std::max(1.0, std::round(box.width)),
                                              std::max(1.0, std::round(box.height)))) &
                          cv::Rect(0, 0, frame.cols, frame.rows);
    try {
      tracker_ = maker_();
      tracker_->init(as_bgr(frame), ibox);
    } catch (const cv::Exception& e) {
      tracker_.reset();
      return make_error(ErrorCode::kInternal, name_ + ": OpenCV init failed: " + e.what());
    }
    last_ = cv::Rect2d(ibox);
    return {};
  }

  Result<TrackOutput> update(const cv::Mat& frame, Timestamp /*t_capture*/,
                             const std::optional<TrackHint>& /*prior*/ = std::nullopt) override {
    if (!tracker_) return make_error(ErrorCode::kFailedPrecondition, name_ + ": update() before init()");
    if (auto s = validate_frame(frame); !s) return s.error();
    TrackOutput out;
    cv::Rect box;
    bool found = false;
    try {
      found = tracker_->update(as_bgr(frame), box);
    } catch (const cv::Exception& e) {
      found = false;  // some legacy trackers throw when the target leaves the image: that is a loss
    }
    if (found && box.width > 0 && box.height > 0) last_ = cv::Rect2d(box);
    out.box_px = last_;
    out.status = found ? TrackStatus::kTracking : TrackStatus::kLost;
    out.confidence = found ? 1.0 : 0.0;
    return out;
  }

 private:
  static cv::Mat as_bgr(const cv::Mat& frame) {
    if (frame.channels() == 3) return frame;
    cv::Mat bgr;
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

  std::string name_;
  Maker maker_;
  cv::Ptr<cv::Tracker> tracker_;
  cv::Rect2d last_;
};

template <class Legacy>
cv::Ptr<cv::Tracker> upgrade() {
  return cv::legacy::upgradeTrackingAPI(Legacy::create());
}

}  // namespace

void register_opencv_trackers(TrackerRegistry& registry) {
  struct Def {
    const char* name;
    const char* description;
    OpenCvTracker::Maker maker;
  };
  const Def defs[] = {
      {"opencv-kcf", "OpenCV contrib TrackerKCF (HOG+CN, no scale, no score)", [] { return cv::Ptr<cv::Tracker>(cv::TrackerKCF::create()); }},
      {"opencv-csrt", "OpenCV contrib TrackerCSRT (discriminative correlation filter with channel and spatial reliability)",
       [] { return cv::Ptr<cv::Tracker>(cv::TrackerCSRT::create()); }},
      {"opencv-mil", "OpenCV TrackerMIL (multiple-instance learning)", [] { return cv::Ptr<cv::Tracker>(cv::TrackerMIL::create()); }},
      {"opencv-mosse", "OpenCV contrib legacy TrackerMOSSE", [] { return upgrade<cv::legacy::TrackerMOSSE>(); }},
      {"opencv-medianflow", "OpenCV contrib legacy TrackerMedianFlow", [] { return upgrade<cv::legacy::TrackerMedianFlow>(); }},
      {"opencv-tld", "OpenCV contrib legacy TrackerTLD", [] { return upgrade<cv::legacy::TrackerTLD>(); }},
      {"opencv-boosting", "OpenCV contrib legacy TrackerBoosting", [] { return upgrade<cv::legacy::TrackerBoosting>(); }},
  };
  for (const auto& d : defs) {
    const std::string name = d.name;
    auto maker = d.maker;
    check_ok(registry.add(name, d.description,
                          [name, maker](const YAML::Node& params) -> Result<std::unique_ptr<Tracker>> {
                            if (params && !params.IsNull() && params.size() > 0)
                              return make_error(ErrorCode::kInvalidArgument, name + " takes no parameters (OpenCV defaults are used)");
                            return std::unique_ptr<Tracker>(std::make_unique<OpenCvTracker>(name, maker));
                          }),
             "registering a built-in OpenCV tracker (a name taken twice is a bug)");
  }
}

}  // namespace skytrack::vision

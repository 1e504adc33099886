#pragma once
// Scripted stand-ins for the runner's tests: a camera that draws a bright square where the script puts
// the target, a tracker that finds that square (so the runner, not a tracker, is under test), and a
// vehicle whose telemetry is an analytic function of time and which records every set-point.

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "skytrack/onboard/camera_source.hpp"
#include "skytrack/onboard/timeline.hpp"
#include "skytrack/onboard/vehicle_link.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::onboard::testing {

// Frames every 1 / fps from t = 0, each delivered latency_s after its capture; the square's top-left
// corner at box(t). error_every > 0: every error_every-th frame cannot be decoded.
class ScriptedCamera final : public CameraSource {
 public:
  ScriptedCamera(const Timeline& timeline, double fps, double latency_s, std::function<cv::Rect(double t_s)> box)
      : timeline_(timeline), fps_(fps), latency_s_(latency_s), box_(std::move(box)) {}
  int error_every = 0;
  double end_s = 1e9;

  Result<std::optional<CameraFrame>> poll() override {
    const Timestamp t_capture = capture_time(next_);
    if (t_capture.seconds() > end_s || t_capture + from_seconds(latency_s_) > timeline_.now())
      return std::optional<CameraFrame>();
    const int64_t index = next_++;
    if (error_every > 0 && index % error_every == error_every - 1)
      return make_error(ErrorCode::kParseError, "frame " + std::to_string(index) + ": cannot decode");
    CameraFrame f;
    f.index = index;
    f.t_capture = t_capture;
    f.image = cv::Mat(360, 640, CV_8UC3, cv::Scalar(60, 70, 80));
    cv::rectangle(f.image, box_(t_capture.seconds()), cv::Scalar(255, 255, 255), cv::FILLED);
    return std::optional<CameraFrame>(std::move(f));
  }
  [[nodiscard]] bool finished() const override { return capture_time(next_).seconds() > end_s; }
  [[nodiscard]] const PinholeCamera& camera() const override { return camera_; }
  [[nodiscard]] CameraMount mount() const override { return mount_; }
  [[nodiscard]] std::string describe() const override { return "scripted camera"; }
  CameraMount mount_;

 private:
  [[nodiscard]] Timestamp capture_time(int64_t k) const {
    return Timestamp::from_ns(std::llround(static_cast<double>(k) * 1e9 / fps_));
  }
  const Timeline& timeline_;
  double fps_, latency_s_;
  std::function<cv::Rect(double)> box_;
  PinholeCamera camera_ = PinholeCamera::from_hfov(640, 360, deg_to_rad(60.0));
  int64_t next_ = 0;
};

// The bounding box of the bright pixels: tracking while there are any, lost otherwise.
class SquareTracker final : public vision::Tracker {
 public:
  [[nodiscard]] std::string name() const override { return "square"; }
  Status init(const cv::Mat& frame, Timestamp /*t_capture*/, const cv::Rect2d& box_px) override {
    return vision::validate_init(frame, box_px);
  }
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp /*t_capture*/,
                                     const std::optional<vision::TrackHint>& /*prior*/ = std::nullopt) override {
    cv::Mat grey, mask;
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    cv::threshold(grey, mask, 200, 255, cv::THRESH_BINARY);
    vision::TrackOutput out;
    const cv::Rect b = cv::boundingRect(mask);
    if (b.area() > 0) {
      out.box_px = b;
      out.confidence = 1.0;
      out.status = vision::TrackStatus::kTracking;
    }
    return out;
  }
};

// Telemetry at telemetry_hz up to the Timeline's present: heading yaw(t), 5 m up, gimbal 45 deg down.
class ScriptedVehicle final : public VehicleLink {
 public:
  explicit ScriptedVehicle(const Timeline& timeline, std::function<double(double t_s)> yaw = [](double) { return 0.0; })
      : timeline_(timeline), yaw_(std::move(yaw)) {}
  double telemetry_hz = 100.0;
  VehicleInfo vehicle_info{"scripted", 3.0, 45.0, 5.0};

  Telemetry poll_telemetry() override {
    Telemetry out;
    while (true) {
      const Timestamp t = Timestamp::from_ns(std::llround(static_cast<double>(k_) * 1e9 / telemetry_hz));
      if (t > timeline_.now()) break;
      const double s = t.seconds();
      out.attitude.push_back(AttitudeSample{t, Vec3(yaw_(s), 0, 0), Vec3::Zero()});
      AltitudeSample a;
      a.t = t;
      a.altitude_m = 5.0;
      out.altitude.push_back(a);
      out.position.push_back(PositionSample{t, Vec3(0, 0, -5.0), Vec3::Zero()});
      out.gimbal.push_back(GimbalSample{t, 0.0, deg_to_rad(-45.0)});
      ++k_;
    }
    return out;
  }
  [[nodiscard]] VehicleInfo info() const override { return vehicle_info; }
  Status send_velocity(const VelocitySetpoint& s) override {
    velocity.push_back(s);
    return ok_status();
  }
  Status send_gimbal(const GimbalSetpoint& s) override {
    gimbal.push_back(s);
    return ok_status();
  }
  Status hold() override {
    ++holds;
    return ok_status();
  }
  CommandResult arm(bool) override { return CommandResult::kAccepted; }
  CommandResult set_mode(FlightMode) override { return CommandResult::kAccepted; }

  std::vector<VelocitySetpoint> velocity;
  std::vector<GimbalSetpoint> gimbal;
  int holds = 0;

 private:
  const Timeline& timeline_;
  std::function<double(double)> yaw_;
  int64_t k_ = 0;
};

}  // namespace skytrack::onboard::testing

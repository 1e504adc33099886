#pragma once
// The camera edge of the onboard runner (docs/ARCHITECTURE.md, "The onboard seam"). A CameraSource delivers
// frames with their capture time on the runner's clock (the Timeline), the camera model, and how the camera
// sits on the vehicle (CameraMount: what turns the gimbal angles of the telemetry into the camera's pose).
// Implementations: the lockstep simulator's camera (closed_loop::LockstepSimulation), files, cameras and
// streams (onboard::ReplaySession over io::FrameSource), and, as they land, RTP video of a MAVLink vehicle.
//
// Time: t_capture is when the image was exposed, on the same clock as the vehicle's telemetry; a source that
// only knows when a frame arrived stamps it t_capture = t_arrival - its latency (written where it is known).

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "skytrack/core/camera.hpp"
#include "skytrack/core/geometry.hpp"
#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::onboard {

struct CameraFrame {
  int64_t index = 0;     // position in the source, counting frames that were dropped or could not be decoded
  Timestamp t_capture;   // exposure time on the runner's clock
  cv::Mat image;         // 8-bit BGR or grey
};

// How the camera is carried: T_body_cam = translation(p_body_cam_m) * R_base_gimbal(angles) * R_gimbal_cam
// (estimation/gimbal.hpp); with a stabilised gimbal the angles are relative to the heading-level frame.
struct CameraMount {
  bool gimbal_stabilized = true;        // seed 000's DJI Zenmuse X3 is stabilised
  Vec3 p_body_cam_m{0.1, 0.0, 0.1};     // camera centre in the body frame (forward, right, down); m
  double pitch_rate_max_deg_s = 120.0;  // gimbal rate and range limits (Zenmuse X3); deg/s, deg
  double yaw_rate_max_deg_s = 180.0;
  double pitch_min_deg = -90.0;
  double pitch_max_deg = 30.0;
  bool gimbal_controllable = true;      // false: a fixed camera; the runner's gimbal set-points are dropped
  template <class V>
  void visit(V& v) {
    v.field("gimbal_stabilized", gimbal_stabilized);
    v.field("camera_x_m", p_body_cam_m.x(), -10.0, 10.0);
    v.field("camera_y_m", p_body_cam_m.y(), -10.0, 10.0);
    v.field("camera_z_m", p_body_cam_m.z(), -10.0, 10.0);
    v.field("pitch_rate_max_deg_s", pitch_rate_max_deg_s, 0.0, 10000.0);
    v.field("yaw_rate_max_deg_s", yaw_rate_max_deg_s, 0.0, 10000.0);
    v.field("pitch_min_deg", pitch_min_deg, -180.0, 180.0);
    v.field("pitch_max_deg", pitch_max_deg, -180.0, 180.0);
    v.field("gimbal_controllable", gimbal_controllable);
  }
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // The next frame delivered by the runner's present time, in capture order; std::nullopt when none is
  // waiting. An Error concerns one frame (an image that could not be decoded): the source has moved past
  // it and poll() may be called again.
  virtual Result<std::optional<CameraFrame>> poll() = 0;
  // True once no frame will come any more (end of a file, simulation over).
  [[nodiscard]] virtual bool finished() const = 0;
  [[nodiscard]] virtual const PinholeCamera& camera() const = 0;
  [[nodiscard]] virtual CameraMount mount() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

}  // namespace skytrack::onboard

#pragma once
// Scenarios: everything a simulation run needs, loaded from YAML through the one validating loader
// (core/params.hpp). A default-constructed Scenario is the documented default scenario of issue 3:
//   a person walks random way-points (seed 000 VI-D) for 3 minutes; the drone (a seed 000 point mass)
//   starts 6 m behind at 5 m altitude (seed 000 VI-E) with the gimbal 40 deg down; the first way-point
//   after 60 s leads the walk through a closed 7 m passage (at about 90-110 s, by seed), a full occlusion
//   of about 4.5 s (at least 3 s: the walk speed there is 1.3 m/s and the person, swinging legs
//   included, is wholly inside for about 5.8 m); random legs never enter the passage, so it is the only full occlusion by it; 24 random trees
//   and two buildings give partial occlusions; a cloud dims the sun between 130 and 154 s; video 30 Hz,
//   control 10 Hz (seed 000).
// modules/sim/scenarios/default.yaml writes the same scenario out in full.
//
// Lists of structures (world.occluders, world.lighting.keyframes, target.random_waypoints.passes,
// target.scripted) are YAML sequences of maps, each element validated by the same loader; a list given in
// a file replaces the default list (write `occluders: []` for none).

#include <cstdint>
#include <optional>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/sim/camera_sensor.hpp"
#include "skytrack/sim/gimbal.hpp"
#include "skytrack/sim/renderer.hpp"
#include "skytrack/sim/sensors.hpp"
#include "skytrack/sim/target.hpp"
#include "skytrack/sim/vehicle.hpp"
#include "skytrack/sim/world.hpp"

namespace YAML {
class Node;
}

namespace skytrack::sim {

struct RatesParams {
  double video_hz = 30.0;     // camera frame rate; seed 000 V-A (30 Hz video stream)
  double control_hz = 10.0;   // control loop rate; seed 000's simulation
  double physics_hz = 500.0;  // largest physics step is 1 / physics_hz
  template <class V>
  void visit(V& v) {
    v.field("video_hz", video_hz, 0.1, 1000.0);
    v.field("control_hz", control_hz, 0.1, 1000.0);
    v.field("physics_hz", physics_hz, 10.0, 100000.0);
  }
};

struct CameraParams {
  int width_px = 640;                 // issue 3: 640x360 rendering
  int height_px = 360;
  double hfov_deg = 60.0;             // ideal pinhole, principal point at the centre (ours)
  std::string calibration_file;       // optional OpenCV / ROS calibration (core load_camera): replaces size and hfov
  double near_m = 0.1;                // clipping planes
  double far_m = 800.0;
  bool render = true;                 // false: no images, only geometric truth (fast control-only runs)
  ImageNoiseParams noise;
  ExposureParams exposure;
  MotionBlurParams motion_blur;
  FrameFaultParams faults;
  RendererParams renderer;
  template <class V>
  void visit(V& v) {
    v.field("width_px", width_px, 16, 8192);
    v.field("height_px", height_px, 16, 8192);
    v.field("hfov_deg", hfov_deg, 1.0, 170.0);
    v.field("calibration_file", calibration_file);
    v.field("near_m", near_m, 0.001, 100.0);
    v.field("far_m", far_m, 1.0, 1e6);
    v.field("render", render);
    v.section("noise", noise);
    v.section("exposure", exposure);
    v.section("motion_blur", motion_blur);
    v.section("faults", faults);
    v.section("renderer", renderer);
  }
};

struct Scenario {
  std::string name = "default";
  int64_t seed = 1;                 // default seed; the command line may override it
  double duration_s = 180.0;        // 3 minutes (seed 000 VI-E flew about 3 minutes)
  RatesParams rates;
  WorldParams world = default_world();
  TargetParams target = default_target();
  VehicleParams vehicle;
  GimbalParams gimbal = default_gimbal();
  CameraParams camera;
  SensorsParams sensors;
  template <class V>
  void visit(V& v) {
    v.field("name", name);
    v.field("seed", seed, int64_t{0}, int64_t{1} << 53);
    v.field("duration_s", duration_s, 0.1, 1e6);
    v.section("rates", rates);
    v.section("world", world);
    v.section("target", target);
    v.section("vehicle", vehicle);
    v.section("gimbal", gimbal);
    v.section("camera", camera);
    v.section("sensors", sensors);
  }

  static WorldParams default_world();
  static TargetParams default_target();
  static GimbalParams default_gimbal();
};

// Parses a scenario from a YAML node; `source` names it in errors.
Result<Scenario> parse_scenario(const YAML::Node& root, const std::string& source);
Result<Scenario> load_scenario(const std::string& path);
// The effective scenario as YAML (loadable again).
std::string dump_scenario(const Scenario& scenario);

}  // namespace skytrack::sim

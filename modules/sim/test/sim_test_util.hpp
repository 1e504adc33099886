#pragma once
// Small scenarios for fast simulator tests.

#include "skytrack/sim/scenario.hpp"

namespace skytrack::sim::test {

// A short, light scenario: small ground texture, few trees, no sensor or image noise unless asked.
inline Scenario small_scenario(double duration_s = 2.0) {
  Scenario sc;
  sc.duration_s = duration_s;
  sc.world.ground.procedural_size_px = 512;
  sc.world.ground.procedural_size_m = 51.2;
  sc.world.ground.detail_size_px = 64;
  sc.world.random_trees.count = 4;
  return sc;
}

inline Scenario clean_image(Scenario sc) {
  sc.camera.noise.read_sigma_dn = 0.0;
  sc.camera.noise.shot_gain_dn = 0.0;
  sc.camera.motion_blur.mode = MotionBlurMode::kNone;
  sc.camera.exposure.mode = ExposureMode::kFixed;
  sc.camera.exposure.gain = 1.0;
  sc.camera.faults.drop_probability = 0.0;
  sc.camera.faults.latency_ms = 0.0;
  sc.camera.faults.latency_jitter_ms = 0.0;
  return sc;
}

}  // namespace skytrack::sim::test

// libFuzzer target: the camera calibration loader (OpenCV cv::FileStorage YAML and ROS camera_info) on
// any file content. The loader reads files, so each input goes to a per-process temporary file.
// Invariants: no crash, exception or sanitizer finding; a loaded camera has a finite, positive focal
// length and a positive image size.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "skytrack/core/camera.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/skytrack_fuzz_camera_" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto cam = skytrack::load_camera(path);
  if (cam.ok()) {
    const auto& k = cam->intrinsics();
    if (!(std::isfinite(k.fx_px) && k.fx_px > 0 && std::isfinite(k.fy_px) && k.fy_px > 0)) std::abort();
    if (k.width_px <= 0 || k.height_px <= 0) std::abort();
  }
  return 0;
}

#include "skytrack/video/gstreamer_check.hpp"

#include <dlfcn.h>

#include <opencv2/videoio/registry.hpp>

#include <string>
#include <utility>
#include <vector>

namespace skytrack::video {

Status check_gstreamer_receive() {
  if (!cv::videoio_registry::hasBackend(cv::CAP_GSTREAMER)) {
    return make_error(ErrorCode::kUnsupported,
                      "this OpenCV has no GStreamer video backend, which the H.264 RTP receiver needs (Debian's "
                      "libopencv-videoio406 has it)");
  }
  // OpenCV links GStreamer itself; its registry is asked through the C API found at run time, so the build
  // needs no GStreamer development package.
  void* lib = dlopen("libgstreamer-1.0.so.0", RTLD_NOW | RTLD_NOLOAD);
  if (lib == nullptr) lib = dlopen("libgstreamer-1.0.so.0", RTLD_NOW);
  if (lib == nullptr) {
    return make_error(ErrorCode::kUnsupported, "libgstreamer-1.0.so.0 cannot be loaded (Debian package libgstreamer1.0-0)");
  }
  using InitCheck = int (*)(int*, char***, void**);
  using FactoryFind = void* (*)(const char*);
  using Unref = void (*)(void*);
  auto init_check = reinterpret_cast<InitCheck>(dlsym(lib, "gst_init_check"));
  auto factory_find = reinterpret_cast<FactoryFind>(dlsym(lib, "gst_element_factory_find"));
  auto unref = reinterpret_cast<Unref>(dlsym(lib, "gst_object_unref"));
  if (init_check == nullptr || factory_find == nullptr || unref == nullptr) {
    dlclose(lib);
    return make_error(ErrorCode::kUnsupported, "libgstreamer-1.0.so.0 lacks gst_init_check / gst_element_factory_find");
  }
  if (init_check(nullptr, nullptr, nullptr) == 0) {
    dlclose(lib);
    return make_error(ErrorCode::kUnsupported, "GStreamer failed to initialise (gst_init_check)");
  }
  const std::vector<std::pair<const char*, const char*>> elements = {
      {"udpsrc", "gstreamer1.0-plugins-good"},    {"rtph264depay", "gstreamer1.0-plugins-good"},
      {"avdec_h264", "gstreamer1.0-libav"},       {"videoconvert", "gstreamer1.0-plugins-base"},
      {"appsink", "gstreamer1.0-plugins-base"},
  };
  std::string missing;
  std::string packages;
  for (const auto& [element, package] : elements) {
    void* factory = factory_find(element);
    if (factory != nullptr) {
      unref(factory);
      continue;
    }
    missing += std::string(missing.empty() ? "" : ", ") + element;
    if (packages.find(package) == std::string::npos) packages += std::string(packages.empty() ? "" : " ") + package;
  }
  dlclose(lib);
  if (!missing.empty()) {
    return make_error(ErrorCode::kUnsupported, "the GStreamer element(s) " + missing +
                                                   " of the H.264 RTP receiver are not installed (Debian: apt-get install " +
                                                   packages + ")");
  }
  return ok_status();
}

}  // namespace skytrack::video

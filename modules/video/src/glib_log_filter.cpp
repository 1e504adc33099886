#include "glib_log_filter.hpp"

#include <dlfcn.h>

#include <cstring>

namespace skytrack::video::detail {
namespace {

using LogFunc = void (*)(const char* domain, int level, const char* message, void* user_data);
using SetHandler = unsigned (*)(const char* domain, int levels, LogFunc func, void* user_data);
using RemoveHandler = void (*)(const char* domain, unsigned id);

constexpr int kLevelCritical = 1 << 3;  // G_LOG_LEVEL_CRITICAL

struct Glib {
  SetHandler set_handler = nullptr;
  RemoveHandler remove_handler = nullptr;
  LogFunc default_handler = nullptr;
};

const Glib& glib() {
  static const Glib g = [] {
    Glib out;
    void* lib = dlopen("libglib-2.0.so.0", RTLD_NOW | RTLD_NOLOAD);
    if (lib == nullptr) return out;
    out.set_handler = reinterpret_cast<SetHandler>(dlsym(lib, "g_log_set_handler"));
    out.remove_handler = reinterpret_cast<RemoveHandler>(dlsym(lib, "g_log_remove_handler"));
    out.default_handler = reinterpret_cast<LogFunc>(dlsym(lib, "g_log_default_handler"));
    if (out.set_handler == nullptr || out.remove_handler == nullptr || out.default_handler == nullptr) out = Glib{};
    return out;  // the library stays loaded (it is OpenCV's)
  }();
  return g;
}

void filter(const char* domain, int level, const char* message, void* /*user_data*/) {
  const bool known = message != nullptr &&
                     (std::strstr(message, "gst_caps_get_structure: assertion 'GST_IS_CAPS (caps)' failed") != nullptr ||
                      std::strstr(message, "gst_structure_get_int: assertion 'structure != NULL' failed") != nullptr ||
                      std::strstr(message, "gst_structure_get_fraction: assertion 'structure != NULL' failed") != nullptr);
  if (!known) glib().default_handler(domain, level, message, nullptr);
}

}  // namespace

ScopedCapsCriticalFilter::ScopedCapsCriticalFilter() {
  if (glib().set_handler != nullptr) handler_ = glib().set_handler("GStreamer", kLevelCritical, filter, nullptr);
}

ScopedCapsCriticalFilter::~ScopedCapsCriticalFilter() {
  if (handler_ != 0) glib().remove_handler("GStreamer", handler_);
}

}  // namespace skytrack::video::detail

#pragma once
// While alive, drops the three GStreamer-CRITICAL messages that OpenCV 4.6's GStreamer backend causes in
// VideoCapture::open() on a live pipeline that has no frame yet (it reads the caps of the appsink pad
// before any were negotiated: "gst_caps_get_structure: assertion 'GST_IS_CAPS (caps)' failed" and two
// "structure != NULL"); every other GStreamer message goes to GLib's default handler as before. GLib is
// reached through dlsym (OpenCV has loaded it), so the build needs no GLib development files.

namespace skytrack::video::detail {

class ScopedCapsCriticalFilter {
 public:
  ScopedCapsCriticalFilter();
  ~ScopedCapsCriticalFilter();
  ScopedCapsCriticalFilter(const ScopedCapsCriticalFilter&) = delete;
  ScopedCapsCriticalFilter& operator=(const ScopedCapsCriticalFilter&) = delete;

 private:
  unsigned handler_ = 0;
};

}  // namespace skytrack::video::detail

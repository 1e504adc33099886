#pragma once
// Whether this process can decode H.264 RTP with OpenCV's GStreamer backend: OpenCV built with it, and
// the GStreamer elements of the receive pipeline installed. Errors name the Debian package to install.

#include "skytrack/core/result.hpp"

namespace skytrack::video {

// Ok, or kUnsupported naming what is missing: OpenCV without GStreamer (libopencv-videoio406 from Debian
// has it), or an element: udpsrc and rtph264depay (gstreamer1.0-plugins-good), avdec_h264
// (gstreamer1.0-libav), videoconvert and appsink (gstreamer1.0-plugins-base).
Status check_gstreamer_receive();

}  // namespace skytrack::video

#pragma once
// Frame sources with the RTP stream: the app's one call for `--video SRC` / `--input SRC`.
// Layering: video depends on io (its receiver is an io::FrameSource), so io cannot know about it; this
// function serves udp:// and rtp:// itself and defers every other spec to io::open_source.

#include <memory>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/io/frame_source.hpp"
#include "skytrack/video/rtp_receiver.hpp"

namespace skytrack::video {

// udp://:PORT, udp://HOST:PORT, rtp://...: an RtpH264Receiver with `rtp` (its url replaced by the spec);
// anything else: io::open_source(spec) (file, folder, camera index, other stream URLs).
Result<std::unique_ptr<io::FrameSource>> open_source(const std::string& spec, const RtpReceiverParams& rtp = {});

}  // namespace skytrack::video

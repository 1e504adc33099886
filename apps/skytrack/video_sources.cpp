#include "video_sources.hpp"

namespace skytrack::app {

Result<std::unique_ptr<io::FrameSource>> open_video_source(const std::string& spec) {
  // (RTP/H.264 arrives with the video module.)
  return io::open_source(spec);
}

Result<std::unique_ptr<VideoSink>> open_video_sink(const std::string& url, int, int, double) {
  return make_error(ErrorCode::kUnsupported, "no video sender for " + url + " in this build");
}

}  // namespace skytrack::app

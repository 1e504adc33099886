#include "skytrack/video/open_source.hpp"

#include "skytrack/video/url.hpp"

namespace skytrack::video {

Result<std::unique_ptr<io::FrameSource>> open_source(const std::string& spec, const RtpReceiverParams& rtp) {
  if (!is_rtp_stream_url(spec)) return io::open_source(spec);
  RtpReceiverParams params = rtp;
  params.url = spec;
  auto receiver = RtpH264Receiver::open(params);
  if (!receiver) return receiver.error();
  return std::unique_ptr<io::FrameSource>(std::move(*receiver));
}

}  // namespace skytrack::video

#pragma once
// Video stream URLs, as PX4 and QGroundControl users write them:
//   udp://HOST:PORT   sender: send RTP to HOST:PORT (rtp://HOST:PORT is the same)
//   udp://:PORT       receiver: listen on every interface, PORT (PX4 SITL's camera: udp://:5600)
//   udp://HOST:PORT   receiver: listen on the local address HOST (or join the multicast group HOST)
// Numeric IPv4 hosts and names; no user, path or query.

#include <cstdint>
#include <string>
#include <string_view>

#include "skytrack/core/result.hpp"

namespace skytrack::video {

struct StreamUrl {
  std::string scheme;  // "udp" or "rtp"
  std::string host;    // may be empty (listen on all interfaces)
  uint16_t port = 0;   // 1..65535

  [[nodiscard]] std::string to_string() const { return scheme + "://" + host + ":" + std::to_string(port); }
};

// Errors (kInvalidArgument) name the URL and what is wrong: scheme, host, port, extra parts.
Result<StreamUrl> parse_stream_url(std::string_view url);

// True for a spec this module serves (udp:// or rtp://), so video::open_source knows what is its own.
bool is_rtp_stream_url(std::string_view spec);

}  // namespace skytrack::video

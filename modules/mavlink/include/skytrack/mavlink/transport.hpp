#pragma once
// Byte transports for MAVLink, named by connection URLs as MAVSDK users write them:
//   udp://[HOST]:PORT      listen on HOST (default 0.0.0.0) and PORT; replies go to the last sender
//                          (how PX4 SITL's offboard port 14540 and QGroundControl's 14550 work)
//   udpout://HOST:PORT     send to HOST:PORT from an ephemeral port; receive what comes back to it
// (tcp:// and serial:// follow with the vehicle adapter.) POSIX sockets; no threads; every receive is
// bounded by its time-out.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::mavlink {

struct ConnectionUrl {
  enum class Kind { kUdpListen, kUdpOut };
  Kind kind = Kind::kUdpListen;
  std::string host;  // numeric IPv4 or a name; udp:// may leave it empty (all interfaces)
  uint16_t port = 0;
};

// Errors name the URL and what is wrong with it (scheme, host, port).
Result<ConnectionUrl> parse_connection_url(std::string_view url);

class Transport {
 public:
  virtual ~Transport() = default;
  // Sends one datagram or chunk. Errors: nowhere to send yet (udp:// before anyone spoke), OS errors.
  virtual Status send(std::span<const uint8_t> bytes) = 0;
  // Waits up to timeout for bytes; an empty vector when none came. Errors: OS errors.
  virtual Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) = 0;
  // Each receive() returns whole datagrams (UDP): a parser may flush() after each.
  [[nodiscard]] virtual bool datagrams() const = 0;
  // The local port (useful with port 0, which lets the OS choose).
  [[nodiscard]] virtual uint16_t local_port() const = 0;
};

Result<std::unique_ptr<Transport>> open_transport(const ConnectionUrl& url);
Result<std::unique_ptr<Transport>> open_transport(std::string_view url);

}  // namespace skytrack::mavlink

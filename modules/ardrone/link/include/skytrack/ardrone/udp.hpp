#pragma once
// A thin POSIX UDP socket for the AR.Drone link (AT commands and navdata are datagrams). Numeric IPv4
// only; no threads; every receive is bounded by its time-out. Move-only; closes its descriptor.

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

struct Endpoint {
  std::string host;  // numeric IPv4, e.g. "192.168.1.1", "127.0.0.1"
  uint16_t port = 0;
  friend bool operator==(const Endpoint&, const Endpoint&) = default;
};

struct Datagram {
  std::vector<uint8_t> bytes;
  Endpoint from;
};

class UdpSocket {
 public:
  // Bound to host:port (port 0: the OS picks one). Errors name the address and the OS error.
  static Result<UdpSocket> open(const std::string& host, uint16_t port);

  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  Status send_to(const Endpoint& to, std::span<const uint8_t> bytes);
  // Waits up to `timeout` (0: only what is already there) for one datagram; nullopt when none came.
  Result<std::optional<Datagram>> receive(std::chrono::milliseconds timeout);
  [[nodiscard]] uint16_t local_port() const { return port_; }

 private:
  UdpSocket(int fd, uint16_t port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace skytrack::ardrone

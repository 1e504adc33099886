#pragma once
// Thin POSIX TCP for the AR.Drone video stream (TCP 5555): a client stream and, for an emulator, a
// listener (bind it to 127.0.0.1 unless a real network is meant). Numeric IPv4 only; no threads; every
// wait is bounded by its time-out. Move-only; each closes its descriptor.

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "skytrack/ardrone/udp.hpp"
#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

class TcpStream {
 public:
  // Errors name the address and the OS error (refused, unreachable, timed out).
  static Result<TcpStream> connect(const Endpoint& to, std::chrono::milliseconds timeout);

  TcpStream(TcpStream&& other) noexcept;
  TcpStream& operator=(TcpStream&& other) noexcept;
  TcpStream(const TcpStream&) = delete;
  TcpStream& operator=(const TcpStream&) = delete;
  ~TcpStream();

  // All of the bytes, or an error (the peer closed, ...).
  Status send_all(std::span<const uint8_t> bytes);
  // Waits up to `timeout` for bytes: what came (empty when none); kIoError "closed" at the end of the stream.
  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout, std::size_t max_bytes = 65536);

 private:
  friend class TcpListener;
  explicit TcpStream(int fd) : fd_(fd) {}
  int fd_ = -1;
};

class TcpListener {
 public:
  static Result<TcpListener> listen(const std::string& host, uint16_t port);

  TcpListener(TcpListener&& other) noexcept;
  TcpListener& operator=(TcpListener&& other) noexcept;
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  ~TcpListener();

  // The next connection, or nullopt after `timeout`.
  Result<std::optional<TcpStream>> accept(std::chrono::milliseconds timeout);
  [[nodiscard]] uint16_t local_port() const { return port_; }

 private:
  TcpListener(int fd, uint16_t port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  uint16_t port_ = 0;
};

}  // namespace skytrack::ardrone

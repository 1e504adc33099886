#include "skytrack/mavlink/transport.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>

namespace skytrack::mavlink {

namespace {

Error url_error(std::string_view url, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, "connection URL '" + std::string(url) + "': " + what +
                                                     " (expected udp://[HOST]:PORT or udpout://HOST:PORT)");
}

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

Result<sockaddr_in> resolve(const std::string& host, uint16_t port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (host.empty()) {
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    return addr;
  }
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) == 1) return addr;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr)
    return make_error(ErrorCode::kNotFound, "host '" + host + "' does not resolve to an IPv4 address");
  addr.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
  freeaddrinfo(res);
  return addr;
}

class UdpTransport final : public Transport {
 public:
  UdpTransport(int fd, std::optional<sockaddr_in> peer, bool follow_sender)
      : fd_(fd), peer_(peer), follow_sender_(follow_sender) {}
  ~UdpTransport() override { ::close(fd_); }
  UdpTransport(const UdpTransport&) = delete;
  UdpTransport& operator=(const UdpTransport&) = delete;

  Status send(std::span<const uint8_t> bytes) override {
    if (!peer_) return make_error(ErrorCode::kFailedPrecondition, "udp: no peer to send to yet (nothing received)");
    const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&*peer_), sizeof(*peer_));
    if (n < 0) return make_error(ErrorCode::kIoError, os_error("udp sendto"));
    return {};
  }

  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    if (r < 0) {
      if (errno == EINTR) return std::vector<uint8_t>{};
      return make_error(ErrorCode::kIoError, os_error("udp poll"));
    }
    if (r == 0) return std::vector<uint8_t>{};
    std::vector<uint8_t> buf(65536);
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      // ECONNREFUSED: an ICMP port-unreachable for an earlier send (the peer is not up yet); not fatal.
      if (errno == ECONNREFUSED || errno == EAGAIN || errno == EINTR) return std::vector<uint8_t>{};
      return make_error(ErrorCode::kIoError, os_error("udp recvfrom"));
    }
    if (follow_sender_) peer_ = from;
    buf.resize(static_cast<std::size_t>(n));
    return buf;
  }

  [[nodiscard]] bool datagrams() const override { return true; }

  [[nodiscard]] uint16_t local_port() const override {
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
    return ntohs(addr.sin_port);
  }

 private:
  int fd_;
  std::optional<sockaddr_in> peer_;
  bool follow_sender_;
};

}  // namespace

Result<ConnectionUrl> parse_connection_url(std::string_view url) {
  ConnectionUrl out;
  std::string_view rest;
  if (url.starts_with("udp://")) {
    out.kind = ConnectionUrl::Kind::kUdpListen;
    rest = url.substr(6);
  } else if (url.starts_with("udpout://")) {
    out.kind = ConnectionUrl::Kind::kUdpOut;
    rest = url.substr(9);
  } else {
    return url_error(url, "unknown scheme");
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string_view::npos) return url_error(url, "no port");
  out.host = std::string(rest.substr(0, colon));
  const std::string_view port = rest.substr(colon + 1);
  unsigned value = 0;
  const auto [ptr, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || ptr != port.data() + port.size() || value > 65535)
    return url_error(url, "port '" + std::string(port) + "' is not a number from 0 to 65535");
  out.port = static_cast<uint16_t>(value);
  if (out.kind == ConnectionUrl::Kind::kUdpOut && (out.host.empty() || out.port == 0))
    return url_error(url, "udpout needs a host and a non-zero port");
  return out;
}

Result<std::unique_ptr<Transport>> open_transport(const ConnectionUrl& url) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return make_error(ErrorCode::kIoError, os_error("udp socket"));
  if (url.kind == ConnectionUrl::Kind::kUdpListen) {
    auto addr = resolve(url.host, url.port);
    if (!addr.ok()) {
      ::close(fd);
      return addr.error();
    }
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&*addr), sizeof(*addr)) != 0) {
      const std::string msg = os_error("udp bind to " + (url.host.empty() ? std::string("0.0.0.0") : url.host) + ":" +
                                       std::to_string(url.port));
      ::close(fd);
      return make_error(ErrorCode::kIoError, msg);
    }
    return std::unique_ptr<Transport>(std::make_unique<UdpTransport>(fd, std::nullopt, true));
  }
  auto peer = resolve(url.host, url.port);
  if (!peer.ok()) {
    ::close(fd);
    return peer.error();
  }
  return std::unique_ptr<Transport>(std::make_unique<UdpTransport>(fd, *peer, false));
}

Result<std::unique_ptr<Transport>> open_transport(std::string_view url) {
  auto parsed = parse_connection_url(url);
  if (!parsed.ok()) return parsed.error();
  return open_transport(*parsed);
}

}  // namespace skytrack::mavlink

#include "skytrack/ardrone/udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace skytrack::ardrone {

namespace {

Result<sockaddr_in> address(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  if (inet_pton(AF_INET, e.host.c_str(), &a.sin_addr) != 1)
    return make_error(ErrorCode::kInvalidArgument, "'" + e.host + "' is not a numeric IPv4 address");
  return a;
}

Error os_error(const std::string& what) { return make_error(ErrorCode::kIoError, what + ": " + std::strerror(errno)); }

}  // namespace

Result<UdpSocket> UdpSocket::open(const std::string& host, uint16_t port) {
  Result<sockaddr_in> a = address(Endpoint{host, port});
  if (!a.ok()) return a.error();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return os_error("socket()");
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a.value()), sizeof(sockaddr_in)) != 0) {
    Error e = os_error("bind(" + host + ":" + std::to_string(port) + ")");
    ::close(fd);
    return e;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  return UdpSocket(fd, ntohs(bound.sin_port));
}

UdpSocket::UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_), port_(o.port_) { o.fd_ = -1; }
UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    port_ = o.port_;
    o.fd_ = -1;
  }
  return *this;
}
UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

Status UdpSocket::send_to(const Endpoint& to, std::span<const uint8_t> bytes) {
  Result<sockaddr_in> a = address(to);
  if (!a.ok()) return a.error();
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a.value()), sizeof(sockaddr_in));
  if (n < 0 || static_cast<std::size_t>(n) != bytes.size()) return os_error("sendto(" + to.host + ":" + std::to_string(to.port) + ")");
  return ok_status();
}

Result<std::optional<Datagram>> UdpSocket::receive(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r < 0) return errno == EINTR ? Result<std::optional<Datagram>>(std::optional<Datagram>{}) : Result<std::optional<Datagram>>(os_error("poll()"));
  if (r == 0) return std::optional<Datagram>{};
  Datagram d;
  d.bytes.resize(65536);
  sockaddr_in from{};
  socklen_t len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, d.bytes.data(), d.bytes.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return std::optional<Datagram>{};
    return os_error("recvfrom()");
  }
  d.bytes.resize(static_cast<std::size_t>(n));
  char host[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &from.sin_addr, host, sizeof host);
  d.from = Endpoint{host, ntohs(from.sin_port)};
  return std::optional<Datagram>(std::move(d));
}

}  // namespace skytrack::ardrone

#include "skytrack/ardrone/tcp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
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

Error os_error(const std::string& what, int err = errno) {
  return make_error(ErrorCode::kIoError, what + ": " + std::strerror(err));
}

int wait_for(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  int r = 0;
  do {
    r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (r < 0 && errno == EINTR);
  return r;
}

}  // namespace

Result<TcpStream> TcpStream::connect(const Endpoint& to, std::chrono::milliseconds timeout) {
  Result<sockaddr_in> a = address(to);
  if (!a.ok()) return a.error();
  const std::string name = to.host + ":" + std::to_string(to.port);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return os_error("socket()");
  TcpStream s(fd);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a.value()), sizeof(sockaddr_in)) != 0) {
    if (errno != EINPROGRESS) return os_error("connect(" + name + ")");
    if (wait_for(fd, POLLOUT, timeout) <= 0) return make_error(ErrorCode::kIoError, "connect(" + name + "): timed out");
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) return os_error("connect(" + name + ")", err);
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return s;
}

TcpStream::TcpStream(TcpStream&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
TcpStream& TcpStream::operator=(TcpStream&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}
TcpStream::~TcpStream() {
  if (fd_ >= 0) ::close(fd_);
}

Status TcpStream::send_all(std::span<const uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return os_error("send()");
    }
    done += static_cast<std::size_t>(n);
  }
  return ok_status();
}

Result<std::vector<uint8_t>> TcpStream::receive(std::chrono::milliseconds timeout, std::size_t max_bytes) {
  const int r = wait_for(fd_, POLLIN, timeout);
  if (r < 0) return os_error("poll()");
  if (r == 0) return std::vector<uint8_t>{};
  std::vector<uint8_t> out(max_bytes);
  ssize_t n = 0;
  do {
    n = ::recv(fd_, out.data(), out.size(), 0);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return os_error("recv()");
  if (n == 0) return make_error(ErrorCode::kIoError, "closed: the peer ended the stream");
  out.resize(static_cast<std::size_t>(n));
  return out;
}

Result<TcpListener> TcpListener::listen(const std::string& host, uint16_t port) {
  Result<sockaddr_in> a = address(Endpoint{host, port});
  if (!a.ok()) return a.error();
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return os_error("socket()");
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a.value()), sizeof(sockaddr_in)) != 0 || ::listen(fd, 4) != 0) {
    Error e = os_error("listen(" + host + ":" + std::to_string(port) + ")");
    ::close(fd);
    return e;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len);
  return TcpListener(fd, ntohs(bound.sin_port));
}

TcpListener::TcpListener(TcpListener&& o) noexcept : fd_(o.fd_), port_(o.port_) { o.fd_ = -1; }
TcpListener& TcpListener::operator=(TcpListener&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    port_ = o.port_;
    o.fd_ = -1;
  }
  return *this;
}
TcpListener::~TcpListener() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::optional<TcpStream>> TcpListener::accept(std::chrono::milliseconds timeout) {
  const int r = wait_for(fd_, POLLIN, timeout);
  if (r < 0) return os_error("poll()");
  if (r == 0) return std::optional<TcpStream>{};
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd < 0) return os_error("accept()");
  return std::optional<TcpStream>(TcpStream(fd));
}

}  // namespace skytrack::ardrone

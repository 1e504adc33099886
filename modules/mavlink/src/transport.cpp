#include "skytrack/mavlink/transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

namespace skytrack::mavlink {

namespace {

Error url_error(std::string_view url, const std::string& what) {
  return make_error(ErrorCode::kInvalidArgument, "connection URL '" + std::string(url) + "': " + what +
                                                     
                                                     " (expected udp://[HOST]:PORT, udpout://HOST:PORT, tcp://HOST:PORT, "
                                                     "tcpin://[HOST]:PORT or serial://PATH[:BAUD])");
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
  hints.ai_socktype = 0;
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

// --- Byte streams (TCP, serial): non-blocking descriptors, every wait bounded by poll() ---

using Clock = std::chrono::steady_clock;

int remaining_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left > 0 ? static_cast<int>(left) : 0;
}

bool set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

std::string endpoint(const sockaddr_in& a) {
  char buf[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &a.sin_addr, buf, sizeof(buf));
  return std::string(buf) + ":" + std::to_string(ntohs(a.sin_port));
}

enum class StreamRead { kData, kNothing, kClosed, kError };

// One read of what is there, waiting up to timeout. `name` goes into the error text.
StreamRead read_some(int fd, std::chrono::milliseconds timeout, std::vector<uint8_t>& out, std::string& error,
                     const std::string& name) {
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, timeout.count())));
  if (r < 0) {
    if (errno == EINTR) return StreamRead::kNothing;
    error = os_error(name + ": poll");
    return StreamRead::kError;
  }
  if (r == 0) return StreamRead::kNothing;
  out.resize(4096);
  const ssize_t n = ::read(fd, out.data(), out.size());
  if (n > 0) {
    out.resize(static_cast<std::size_t>(n));
    return StreamRead::kData;
  }
  out.clear();
  if (n == 0) return StreamRead::kClosed;  // orderly shutdown (TCP) or end of file
  if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) {
    // POLLHUP with nothing to read: the other side is gone.
    return (p.revents & POLLHUP) != 0 ? StreamRead::kClosed : StreamRead::kNothing;
  }
  // ECONNRESET (TCP) and EIO (a tty whose other side hung up) mean the same to us.
  if (errno == ECONNRESET || errno == EIO) return StreamRead::kClosed;
  error = os_error(name + ": read");
  return StreamRead::kError;
}

// Writes all of bytes within timeout. Sockets use send(MSG_NOSIGNAL), so a closed peer is EPIPE, not SIGPIPE.
Status write_all(int fd, bool socket, std::span<const uint8_t> bytes, std::chrono::milliseconds timeout,
                 const std::string& name, bool& closed) {
  const auto deadline = Clock::now() + timeout;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = socket ? ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL)
                             : ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const int left = remaining_ms(deadline);
      pollfd p{fd, POLLOUT, 0};
      if (left == 0 || ::poll(&p, 1, left) == 0)
        return make_error(ErrorCode::kIoError, name + ": no room to send within " + std::to_string(timeout.count()) +
                                                   " ms (" + std::to_string(done) + " of " +
                                                   std::to_string(bytes.size()) + " bytes sent)");
      continue;
    }
    if (n < 0 && (errno == EPIPE || errno == ECONNRESET || errno == EIO)) {
      closed = true;
      return make_error(ErrorCode::kIoError, name + ": the other side closed the connection");
    }
    return make_error(ErrorCode::kIoError, os_error(name + ": write"));
  }
  return {};
}

// A byte stream on one file descriptor (a TCP connection or a tty): whole writes within the send time-out,
// reads of what is there; once the other end closed, every call reports it (reopen the URL to reconnect).
class FdStreamTransport : public Transport {
 public:
  FdStreamTransport(int fd, std::string name, const OpenOptions& options, bool socket, std::string closed_text)
      : fd_(fd), name_(std::move(name)), options_(options), socket_(socket), closed_text_(std::move(closed_text)) {}
  ~FdStreamTransport() override { ::close(fd_); }
  FdStreamTransport(const FdStreamTransport&) = delete;
  FdStreamTransport& operator=(const FdStreamTransport&) = delete;

  Status send(std::span<const uint8_t> bytes) override {
    if (closed_) return closed_error();
    return write_all(fd_, socket_, bytes, options_.send_timeout, name_, closed_);
  }

  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    if (closed_) return closed_error();
    std::vector<uint8_t> buf;
    std::string error;
    switch (read_some(fd_, timeout, buf, error, name_)) {
      case StreamRead::kData: return buf;
      case StreamRead::kNothing: return std::vector<uint8_t>{};
      case StreamRead::kClosed: closed_ = true; return closed_error();
      case StreamRead::kError: break;
    }
    return make_error(ErrorCode::kIoError, error);
  }

  [[nodiscard]] bool datagrams() const override { return false; }

 protected:
  [[nodiscard]] int fd() const { return fd_; }

 private:
  [[nodiscard]] Error closed_error() const { return make_error(ErrorCode::kIoError, name_ + ": " + closed_text_); }
  int fd_;
  std::string name_;
  OpenOptions options_;
  bool socket_;
  std::string closed_text_;
  bool closed_ = false;
};

// tcp://HOST:PORT: one connection; once the peer closed, every call reports it (reopen to reconnect).
class TcpClientTransport final : public FdStreamTransport {
 public:
  TcpClientTransport(int fd, std::string name, const OpenOptions& options)
      : FdStreamTransport(fd, std::move(name), options, true, "the peer closed the connection (reopen the URL to reconnect)") {}
  [[nodiscard]] uint16_t local_port() const override {
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    if (::getsockname(fd(), reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
    return ntohs(addr.sin_port);
  }
};

// tcpin://[HOST]:PORT: accepts one client at a time; when it leaves, one Error, then the next client.
class TcpListenTransport final : public Transport {
 public:
  TcpListenTransport(int listen_fd, std::string name, const OpenOptions& options)
      : listen_fd_(listen_fd), name_(std::move(name)), options_(options) {}
  ~TcpListenTransport() override {
    drop_client();
    ::close(listen_fd_);
  }
  TcpListenTransport(const TcpListenTransport&) = delete;
  TcpListenTransport& operator=(const TcpListenTransport&) = delete;

  Status send(std::span<const uint8_t> bytes) override {
    if (client_fd_ < 0) return make_error(ErrorCode::kFailedPrecondition, name_ + ": no client connected yet");
    bool closed = false;
    auto st = write_all(client_fd_, true, bytes, options_.send_timeout, client_name_, closed);
    if (closed) drop_client();
    return st;
  }

  Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) override {
    const auto deadline = Clock::now() + timeout;
    if (client_fd_ < 0) {
      pollfd p{listen_fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, timeout.count())));
      if (r < 0 && errno != EINTR) return make_error(ErrorCode::kIoError, os_error(name_ + ": poll"));
      if (r <= 0) return std::vector<uint8_t>{};
      sockaddr_in from{};
      socklen_t len = sizeof(from);
      const int fd = ::accept(listen_fd_, reinterpret_cast<sockaddr*>(&from), &len);
      if (fd < 0) {
        if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR || errno == ECONNABORTED)
          return std::vector<uint8_t>{};
        return make_error(ErrorCode::kIoError, os_error(name_ + ": accept"));
      }
      if (!set_nonblocking(fd)) {
        ::close(fd);
        return make_error(ErrorCode::kIoError, os_error(name_ + ": fcntl"));
      }
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      client_fd_ = fd;
      client_name_ = name_ + " client " + endpoint(from);
    }
    std::vector<uint8_t> buf;
    std::string error;
    switch (read_some(client_fd_, std::chrono::milliseconds(remaining_ms(deadline)), buf, error, client_name_)) {
      case StreamRead::kData: return buf;
      case StreamRead::kNothing: return std::vector<uint8_t>{};
      case StreamRead::kClosed: {
        const std::string who = client_name_;
        drop_client();
        return make_error(ErrorCode::kIoError, who + " closed the connection (waiting for the next client)");
      }
      case StreamRead::kError: break;
    }
    return make_error(ErrorCode::kIoError, error);
  }

  [[nodiscard]] bool datagrams() const override { return false; }

  [[nodiscard]] uint16_t local_port() const override {
    sockaddr_in addr{};
    socklen_t len = sizeof(addr);
    if (::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
    return ntohs(addr.sin_port);
  }

 private:
  void drop_client() {
    if (client_fd_ >= 0) ::close(client_fd_);
    client_fd_ = -1;
  }
  int listen_fd_;
  int client_fd_ = -1;
  std::string name_, client_name_;
  OpenOptions options_;
};

// serial://PATH[:BAUD]: a tty in raw 8N1 without flow control.
class SerialTransport final : public FdStreamTransport {
 public:
  SerialTransport(int fd, std::string name, const OpenOptions& options)
      : FdStreamTransport(fd, std::move(name), options, false, "the device hung up (unplugged or closed on the other side)") {}
  [[nodiscard]] uint16_t local_port() const override { return 0; }
};

std::optional<speed_t> termios_speed(uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 576000: return B576000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 1152000: return B1152000;
    case 1500000: return B1500000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    default: return std::nullopt;
  }
}

Result<std::unique_ptr<Transport>> open_tcp_client(const ConnectionUrl& url, const OpenOptions& options) {
  const std::string name = "tcp://" + url.host + ":" + std::to_string(url.port);
  auto peer = resolve(url.host, url.port);
  if (!peer.ok()) return make_error(peer.error().code, name + ": " + peer.error().message);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return make_error(ErrorCode::kIoError, os_error(name + ": socket"));
  auto fail = [&](ErrorCode code, const std::string& msg) -> Error {
    ::close(fd);
    return make_error(code, msg);
  };
  if (!set_nonblocking(fd)) return fail(ErrorCode::kIoError, os_error(name + ": fcntl"));
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&*peer), sizeof(*peer)) != 0) {
    if (errno != EINPROGRESS) return fail(ErrorCode::kIoError, os_error(name + ": connect"));
    pollfd p{fd, POLLOUT, 0};
    int r = 0;
    const auto deadline = Clock::now() + options.connect_timeout;
    do {
      r = ::poll(&p, 1, remaining_ms(deadline));
    } while (r < 0 && errno == EINTR);
    if (r == 0)
      return fail(ErrorCode::kIoError,
                  name + ": connect timed out after " + std::to_string(options.connect_timeout.count()) + " ms");
    if (r < 0) return fail(ErrorCode::kIoError, os_error(name + ": poll"));
    int err = 0;
    socklen_t len = sizeof(err);
    ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      errno = err;
      return fail(ErrorCode::kIoError, os_error(name + ": connect"));
    }
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));  // set-points go out at once
  return std::unique_ptr<Transport>(std::make_unique<TcpClientTransport>(fd, name, options));
}

Result<std::unique_ptr<Transport>> open_tcp_listener(const ConnectionUrl& url, const OpenOptions& options) {
  const std::string name = "tcpin://" + url.host + ":" + std::to_string(url.port);
  auto addr = resolve(url.host, url.port);
  if (!addr.ok()) return make_error(addr.error().code, name + ": " + addr.error().message);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return make_error(ErrorCode::kIoError, os_error(name + ": socket"));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&*addr), sizeof(*addr)) != 0 || ::listen(fd, 1) != 0 ||
      !set_nonblocking(fd)) {
    const std::string msg = os_error(name + ": bind/listen");
    ::close(fd);
    return make_error(ErrorCode::kIoError, msg);
  }
  return std::unique_ptr<Transport>(std::make_unique<TcpListenTransport>(fd, name, options));
}

Result<std::unique_ptr<Transport>> open_serial(const ConnectionUrl& url, const OpenOptions& options) {
  const std::string name = "serial device '" + url.device + "'";
  const auto speed = termios_speed(url.baud);
  if (!speed) return make_error(ErrorCode::kInvalidArgument, name + ": unsupported baud rate " + std::to_string(url.baud));
  const int fd = ::open(url.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const ErrorCode code = errno == ENOENT ? ErrorCode::kNotFound : ErrorCode::kIoError;
    return make_error(code, os_error(name + ": cannot open"));
  }
  auto fail = [&](const std::string& msg) -> Error {
    ::close(fd);
    return make_error(ErrorCode::kIoError, msg);
  };
  if (::isatty(fd) != 1) return fail(name + " is not a terminal (a serial port or a pseudo-terminal)");
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) return fail(os_error(name + ": tcgetattr"));
  ::cfmakeraw(&tio);                                  // no echo, no line editing, no CR/LF translation
  tio.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;                // 8N1, ignore modem lines
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, *speed) != 0 || ::cfsetospeed(&tio, *speed) != 0)
    return fail(os_error(name + ": baud rate " + std::to_string(url.baud)));
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) return fail(os_error(name + ": tcsetattr"));
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from before we opened it
  return std::unique_ptr<Transport>(
      std::make_unique<SerialTransport>(fd, name + " at " + std::to_string(url.baud) + " baud", options));
}

}  // namespace

Result<ConnectionUrl> parse_connection_url(std::string_view url) {
  ConnectionUrl out;
  std::string_view rest;
  struct Scheme {
    std::string_view prefix;
    ConnectionUrl::Kind kind;
  };
  static constexpr Scheme kSchemes[] = {{"udp://", ConnectionUrl::Kind::kUdpListen},
                                        {"udpout://", ConnectionUrl::Kind::kUdpOut},
                                        {"tcp://", ConnectionUrl::Kind::kTcpClient},
                                        {"tcpin://", ConnectionUrl::Kind::kTcpListen},
                                        {"serial://", ConnectionUrl::Kind::kSerial}};
  bool known = false;
  for (const Scheme& s : kSchemes) {
    if (url.starts_with(s.prefix)) {
      out.kind = s.kind;
      rest = url.substr(s.prefix.size());
      known = true;
      break;
    }
  }
  if (!known) return url_error(url, "unknown scheme");
  const auto all_digits = [](std::string_view t) {
    return !t.empty() && std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (out.kind == ConnectionUrl::Kind::kSerial) {
    // serial://PATH[:BAUD]: the baud is what follows the last colon when that is all digits.
    std::string_view path = rest;
    const auto colon = rest.rfind(':');
    if (colon != std::string_view::npos && all_digits(rest.substr(colon + 1))) {
      path = rest.substr(0, colon);
      const std::string_view b = rest.substr(colon + 1);
      uint64_t value = 0;
      const auto [ptr, ec] = std::from_chars(b.data(), b.data() + b.size(), value);
      const bool listed = ec == std::errc() &&
                          std::find(kSerialBauds.begin(), kSerialBauds.end(), value) != kSerialBauds.end();
      if (!listed) {
        std::string rates;
        for (uint32_t r : kSerialBauds) rates += (rates.empty() ? "" : ", ") + std::to_string(r);
        return url_error(url, "unsupported baud rate '" + std::string(b) + "' (supported: " + rates + ")");
      }
      out.baud = static_cast<uint32_t>(value);
    } else if (colon != std::string_view::npos && colon + 1 == rest.size()) {
      return url_error(url, "empty baud rate after the last ':'");
    }
    if (path.empty() || path.front() != '/')
      return url_error(url, "serial needs an absolute device path (serial:///dev/ttyUSB0:921600)");
    out.device = std::string(path);
    return out;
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
  if (out.kind == ConnectionUrl::Kind::kTcpClient && (out.host.empty() || out.port == 0))
    return url_error(url, "tcp needs a host and a non-zero port");
  return out;
}

Result<std::unique_ptr<Transport>> open_transport(const ConnectionUrl& url, const OpenOptions& options) {
  switch (url.kind) {
    case ConnectionUrl::Kind::kTcpClient: return open_tcp_client(url, options);
    case ConnectionUrl::Kind::kTcpListen: return open_tcp_listener(url, options);
    case ConnectionUrl::Kind::kSerial: return open_serial(url, options);
    case ConnectionUrl::Kind::kUdpListen:
    case ConnectionUrl::Kind::kUdpOut: break;
  }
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

Result<std::unique_ptr<Transport>> open_transport(std::string_view url, const OpenOptions& options) {
  auto parsed = parse_connection_url(url);
  if (!parsed.ok()) return parsed.error();
  return open_transport(*parsed, options);
}

}  // namespace skytrack::mavlink

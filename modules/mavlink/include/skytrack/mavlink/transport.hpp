#pragma once
// Byte transports for MAVLink, named by connection URLs as MAVSDK users write them:
//   udp://[HOST]:PORT       listen on HOST (default 0.0.0.0) and PORT; replies go to the last sender
//                           (how PX4 SITL's offboard port 14540 and QGroundControl's 14550 work)
//   udpout://HOST:PORT      send to HOST:PORT from an ephemeral port; receive what comes back to it
//   tcp://HOST:PORT         connect to a TCP server (ArduPilot SITL's 5760, mavlink-router, a telemetry
//                           radio bridge); the connect waits at most OpenOptions::connect_timeout
//   tcpin://[HOST]:PORT     listen for TCP clients and serve one at a time (ours; handy on loopback)
//   serial://PATH[:BAUD]    a serial device, termios raw 8N1, no flow control; BAUD after the LAST colon,
//                           optional (57600, what telemetry radios and PX4's TELEM ports default to), one
//                           of kSerialBauds. A path that itself ends in ':digits' needs an explicit baud
//                           (serial:///dev/x:1:57600); any other colon stays in the path.
//
// Datagrams and streams: UDP's receive() returns whole datagrams, each holding whole frames, so a parser
// may flush() after each (datagrams() is true). TCP and serial are byte streams: a frame may be split
// across reads, so the parser must keep its pending bytes between reads and never flush (datagrams() is
// false).
//
// Closing and reconnecting: there is no automatic reconnect. When a tcp:// peer closes, receive() and
// send() return an Error naming the peer, and keep doing so; reopen the URL to reconnect. A tcpin://
// listener returns that Error once when its client leaves and then waits for the next client. A serial
// device that goes away (USB unplugged, the pty's other side closed) is an Error on every later call.
//
// POSIX sockets and termios; no threads; every receive is bounded by its time-out, every send by
// OpenOptions::send_timeout.

#include <array>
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

// The serial rates serial:// accepts (the termios B* constants Linux defines from 9600 up).
inline constexpr std::array<uint32_t, 15> kSerialBauds = {9600,   19200,  38400,   57600,   115200,
                                                          230400, 460800, 500000,  576000,  921600,
                                                          1000000, 1152000, 1500000, 2000000, 3000000};
inline constexpr uint32_t kDefaultSerialBaud = 57600;

struct ConnectionUrl {
  enum class Kind { kUdpListen, kUdpOut, kTcpClient, kTcpListen, kSerial };
  Kind kind = Kind::kUdpListen;
  std::string host;  // numeric IPv4 or a name; udp:// and tcpin:// may leave it empty (all interfaces)
  uint16_t port = 0;
  std::string device;                  // serial:// only: the device path
  uint32_t baud = kDefaultSerialBaud;  // serial:// only; bit/s
};

// Errors name the URL and what is wrong with it (scheme, host, port, device, baud).
Result<ConnectionUrl> parse_connection_url(std::string_view url);

struct OpenOptions {
  std::chrono::milliseconds connect_timeout{3000};  // tcp://: the longest a connect may take
  std::chrono::milliseconds send_timeout{1000};     // stream transports: the longest a send may wait for room
};

class Transport {
 public:
  virtual ~Transport() = default;
  // Sends all of bytes (a datagram, or a chunk of the stream). Errors: nowhere to send yet (udp:// before
  // anyone spoke, tcpin:// before a client came), the peer closed, no room within send_timeout, OS errors.
  virtual Status send(std::span<const uint8_t> bytes) = 0;
  // Waits up to timeout for bytes; an empty vector when none came. Errors: the peer closed, OS errors.
  virtual Result<std::vector<uint8_t>> receive(std::chrono::milliseconds timeout) = 0;
  // True: each receive() returns whole datagrams (UDP), so a parser may flush() after each. False: a
  // byte stream (TCP, serial), where a frame may straddle two reads and the parser must not flush.
  [[nodiscard]] virtual bool datagrams() const = 0;
  // The local port (useful with port 0, which lets the OS choose); 0 for serial.
  [[nodiscard]] virtual uint16_t local_port() const = 0;
};

Result<std::unique_ptr<Transport>> open_transport(const ConnectionUrl& url, const OpenOptions& options = {});
Result<std::unique_ptr<Transport>> open_transport(std::string_view url, const OpenOptions& options = {});

}  // namespace skytrack::mavlink

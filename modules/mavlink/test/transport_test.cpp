// Connection URLs, and every transport against a real peer: UDP and TCP on 127.0.0.1, serial on a
// pseudo-terminal pair (the test writes and reads the master side as a flight controller would).
#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "skytrack/mavlink/codec.hpp"
#include "skytrack/mavlink/gen/common.hpp"
#include "skytrack/mavlink/transport.hpp"

namespace skytrack::mavlink {
namespace {

TEST(MavlinkUrl, ParsesTheMavsdkForms) {
  auto a = parse_connection_url("udp://:14540");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->kind, ConnectionUrl::Kind::kUdpListen);
  EXPECT_EQ(a->host, "");
  EXPECT_EQ(a->port, 14540);
  auto b = parse_connection_url("udpout://127.0.0.1:14550");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->kind, ConnectionUrl::Kind::kUdpOut);
  EXPECT_EQ(b->host, "127.0.0.1");
  EXPECT_EQ(b->port, 14550);
  auto c = parse_connection_url("tcp://192.168.1.5:5760");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->kind, ConnectionUrl::Kind::kTcpClient);
  EXPECT_EQ(c->host, "192.168.1.5");
  EXPECT_EQ(c->port, 5760);
  auto d = parse_connection_url("tcpin://:5760");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->kind, ConnectionUrl::Kind::kTcpListen);
  EXPECT_EQ(d->host, "");
  EXPECT_EQ(d->port, 5760);
  auto e = parse_connection_url("serial:///dev/ttyUSB0:921600");
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->kind, ConnectionUrl::Kind::kSerial);
  EXPECT_EQ(e->device, "/dev/ttyUSB0");
  EXPECT_EQ(e->baud, 921600U);
}

TEST(MavlinkUrl, SerialBaudIsAfterTheLastColonAndOptional) {
  auto plain = parse_connection_url("serial:///dev/ttyACM0");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->device, "/dev/ttyACM0");
  EXPECT_EQ(plain->baud, kDefaultSerialBaud);
  EXPECT_EQ(kDefaultSerialBaud, 57600U);
  // A by-path name keeps its colons; the digits after the last colon, if any, are the baud.
  auto by_path = parse_connection_url("serial:///dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0");
  ASSERT_TRUE(by_path.ok());
  EXPECT_EQ(by_path->device, "/dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0");
  EXPECT_EQ(by_path->baud, 57600U);
  auto by_path_baud = parse_connection_url("serial:///dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0:1500000");
  ASSERT_TRUE(by_path_baud.ok());
  EXPECT_EQ(by_path_baud->device, "/dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0");
  EXPECT_EQ(by_path_baud->baud, 1500000U);
  for (uint32_t baud : {57600U, 115200U, 230400U, 460800U, 500000U, 921600U, 1500000U}) {
    auto r = parse_connection_url("serial:///dev/ttyS0:" + std::to_string(baud));
    ASSERT_TRUE(r.ok()) << baud;
    EXPECT_EQ(r->baud, baud);
  }
}

TEST(MavlinkUrl, BadStreamUrlsSayWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {"tcp://:5760", "tcp needs a host"},
      {"tcp://host:0", "tcp needs a host"},
      {"tcp://host", "no port"},
      {"tcpin://:99999", "port '99999'"},
      {"serial://ttyUSB0:57600", "absolute device path"},
      {"serial://", "absolute device path"},
      {"serial:///dev/ttyUSB0:12345", "unsupported baud rate '12345'"},
      {"serial:///dev/ttyUSB0:99999999999999999999", "unsupported baud rate"},
      {"serial:///dev/ttyUSB0:", "empty baud rate"},
      {"serial:/dev/ttyUSB0", "unknown scheme"},
  };
  for (const auto& [url, what] : cases) {
    auto r = parse_connection_url(url);
    ASSERT_FALSE(r.ok()) << url;
    EXPECT_NE(r.error().message.find(url), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  }
  // The unsupported-baud error lists what is supported.
  auto r = parse_connection_url("serial:///dev/ttyUSB0:12345");
  EXPECT_NE(r.error().message.find("921600"), std::string::npos) << r.error().message;
}

TEST(MavlinkUrl, BadUrlsSayWhatIsWrong) {
  for (const char* url : {"http://x:1", "udp://", "udp://:port", "udp://:70000", "udpout://:5", "udpout://h:0"}) {
    auto r = parse_connection_url(url);
    ASSERT_FALSE(r.ok()) << url;
    EXPECT_NE(r.error().message.find(url), std::string::npos) << r.error().message;
  }
}

TEST(MavlinkUdp, AListenerAnswersWhoeverSpokeToIt) {
  auto server = open_transport("udp://127.0.0.1:0");
  ASSERT_TRUE(server.ok()) << server.error().describe();
  // Before anyone spoke there is nowhere to send.
  const uint8_t hello[] = {1, 2, 3};
  EXPECT_FALSE((*server)->send(hello).ok());
  auto client = open_transport("udpout://127.0.0.1:" + std::to_string((*server)->local_port()));
  ASSERT_TRUE(client.ok()) << client.error().describe();
  ASSERT_TRUE((*client)->send(hello).ok());
  auto got = (*server)->receive(std::chrono::milliseconds(2000));
  ASSERT_TRUE(got.ok());
  EXPECT_EQ(*got, std::vector<uint8_t>(hello, hello + 3));
  const uint8_t reply[] = {9};
  ASSERT_TRUE((*server)->send(reply).ok());
  auto back = (*client)->receive(std::chrono::milliseconds(2000));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, std::vector<uint8_t>{9});
  // Nothing more: a bounded wait returns empty.
  auto none = (*client)->receive(std::chrono::milliseconds(20));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

// --- Streams: a MAVLink frame split across two reads is found only when the parser keeps its bytes ---

std::vector<uint8_t> heartbeat_frame(uint8_t sysid, uint32_t custom_mode) {
  Encoder enc(sysid, 1);
  Heartbeat hb;
  hb.type = MAV_TYPE_QUADROTOR;
  hb.autopilot = MAV_AUTOPILOT_PX4;
  hb.custom_mode = custom_mode;
  hb.system_status = MAV_STATE_ACTIVE;
  hb.mavlink_version = 3;
  return enc.encode(hb);
}

// Reads from `t` until `want` bytes came or 2 s passed.
std::vector<uint8_t> receive_n(Transport& t, std::size_t want) {
  std::vector<uint8_t> got;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    auto r = t.receive(std::chrono::milliseconds(50));
    EXPECT_TRUE(r.ok()) << r.error().describe();
    if (!r.ok()) break;
    got.insert(got.end(), r->begin(), r->end());
  }
  return got;
}

// Sends one frame in two pieces through `tx`, reading each piece at `rx` before the next is sent, so the
// reads split the frame; the parser finds it after the second read, and only then.
void expect_split_frame_arrives(Transport& tx, Transport& rx, uint8_t sysid) {
  ASSERT_FALSE(rx.datagrams());
  const auto frame = heartbeat_frame(sysid, 0x00060000U + sysid);
  const std::size_t cut = 7;  // inside the header
  Parser parser(Dialect::common());
  std::vector<Frame> frames;
  ASSERT_TRUE(tx.send(std::span<const uint8_t>(frame.data(), cut)).ok());
  const auto first = receive_n(rx, cut);
  ASSERT_EQ(first.size(), cut);
  parser.feed(first, frames);
  EXPECT_TRUE(frames.empty());
  ASSERT_TRUE(tx.send(std::span<const uint8_t>(frame.data() + cut, frame.size() - cut)).ok());
  const auto second = receive_n(rx, frame.size() - cut);
  ASSERT_EQ(second.size(), frame.size() - cut);
  parser.feed(second, frames);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].sysid, sysid);
  EXPECT_EQ(frames[0].as<Heartbeat>().custom_mode, 0x00060000U + sysid);
  EXPECT_EQ(parser.stats().bad_crc, 0U);
}

TEST(MavlinkTcp, FramesSplitAcrossReadsArriveBothWays) {
  auto server = open_transport("tcpin://127.0.0.1:0");
  ASSERT_TRUE(server.ok()) << server.error().describe();
  const uint8_t hello[] = {1};
  EXPECT_EQ((*server)->send(hello).error().code, ErrorCode::kFailedPrecondition);  // no client yet
  auto client = open_transport("tcp://127.0.0.1:" + std::to_string((*server)->local_port()));
  ASSERT_TRUE(client.ok()) << client.error().describe();
  EXPECT_FALSE((*client)->datagrams());
  // The server accepts on its first receive.
  auto none = (*server)->receive(std::chrono::milliseconds(200));
  ASSERT_TRUE(none.ok()) << none.error().describe();
  EXPECT_TRUE(none->empty());
  expect_split_frame_arrives(**client, **server, 1);
  expect_split_frame_arrives(**server, **client, 2);
}

TEST(MavlinkTcp, APeerThatClosesIsAnErrorNamingIt) {
  auto server = open_transport("tcpin://127.0.0.1:0");
  ASSERT_TRUE(server.ok()) << server.error().describe();
  const std::string url = "tcp://127.0.0.1:" + std::to_string((*server)->local_port());
  {
    auto client = open_transport(url);
    ASSERT_TRUE(client.ok()) << client.error().describe();
    ASSERT_TRUE((*server)->receive(std::chrono::milliseconds(200)).ok());
  }  // the client leaves
  auto gone = (*server)->receive(std::chrono::milliseconds(1000));
  ASSERT_FALSE(gone.ok());
  EXPECT_NE(gone.error().message.find("closed the connection"), std::string::npos) << gone.error().message;
  // ... and the listener serves the next client.
  auto client = open_transport(url);
  ASSERT_TRUE(client.ok()) << client.error().describe();
  ASSERT_TRUE((*server)->receive(std::chrono::milliseconds(200)).ok());
  expect_split_frame_arrives(**client, **server, 3);
  // The server goes: the client's receive says so, and keeps saying so.
  server->reset();
  auto closed = (*client)->receive(std::chrono::milliseconds(1000));
  ASSERT_FALSE(closed.ok());
  EXPECT_NE(closed.error().message.find(url), std::string::npos) << closed.error().message;
  EXPECT_NE(closed.error().message.find("closed"), std::string::npos) << closed.error().message;
  EXPECT_FALSE((*client)->receive(std::chrono::milliseconds(0)).ok());
  const uint8_t hello[] = {1};
  EXPECT_FALSE((*client)->send(hello).ok());
}

TEST(MavlinkTcp, NobodyListeningIsAnErrorNamingTheUrl) {
  // A port that was just free: bind one, note it, close it.
  uint16_t port = 0;
  {
    auto probe = open_transport("tcpin://127.0.0.1:0");
    ASSERT_TRUE(probe.ok());
    port = (*probe)->local_port();
  }
  const std::string url = "tcp://127.0.0.1:" + std::to_string(port);
  auto r = open_transport(url);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(url), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("connect"), std::string::npos) << r.error().message;
}

// --- Serial on a pseudo-terminal pair: our transport on the slave, the test on the master ---

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    if (const char* name = ::ptsname(master)) slave = name;
  }
  ~Pty() {
    if (master >= 0) ::close(master);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  [[nodiscard]] bool ok() const { return master >= 0 && !slave.empty(); }
  void write_all(std::span<const uint8_t> bytes) const {
    ASSERT_EQ(::write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  std::vector<uint8_t> read_n(std::size_t want) const {
    std::vector<uint8_t> got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      uint8_t buf[512];
      const ssize_t n = ::read(master, buf, sizeof(buf));
      if (n > 0) got.insert(got.end(), buf, buf + n);
    }
    return got;
  }
};

TEST(MavlinkSerial, FramesCrossAPseudoTerminalBothWaysUnchanged) {
  Pty pty;
  ASSERT_TRUE(pty.ok()) << "posix_openpt failed";
  auto serial = open_transport("serial://" + pty.slave + ":921600");
  ASSERT_TRUE(serial.ok()) << serial.error().describe();
  EXPECT_FALSE((*serial)->datagrams());
  EXPECT_EQ((*serial)->local_port(), 0);
  // Master -> our transport, split across reads. The frame holds 0x0A and 0x0D bytes (sequence, length or
  // CRC aside, custom_mode is chosen so): raw mode must pass them through untranslated.
  Encoder enc(7, 1);
  Heartbeat hb;
  hb.custom_mode = 0x0D0A110DU;  // CR, LF, XON (0x11), CR
  hb.type = MAV_TYPE_QUADROTOR;
  hb.mavlink_version = 3;
  const auto frame = enc.encode(hb);
  Parser parser(Dialect::common());
  std::vector<Frame> frames;
  pty.write_all(std::span<const uint8_t>(frame.data(), 5));
  const auto first = receive_n(**serial, 5);
  ASSERT_EQ(first.size(), 5U);
  parser.feed(first, frames);
  EXPECT_TRUE(frames.empty());
  pty.write_all(std::span<const uint8_t>(frame.data() + 5, frame.size() - 5));
  const auto second = receive_n(**serial, frame.size() - 5);
  ASSERT_EQ(second.size(), frame.size() - 5);
  parser.feed(second, frames);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].sysid, 7);
  EXPECT_EQ(frames[0].as<Heartbeat>(), hb);
  // Our transport -> master: the same bytes, in order.
  const auto out = heartbeat_frame(9, 0x0A0D0A0DU);
  ASSERT_TRUE((*serial)->send(out).ok());
  EXPECT_EQ(pty.read_n(out.size()), out);
}

TEST(MavlinkSerial, TheOtherSideHangingUpIsAnError) {
  auto pty = std::make_unique<Pty>();
  ASSERT_TRUE(pty->ok());
  auto serial = open_transport("serial://" + pty->slave);
  ASSERT_TRUE(serial.ok()) << serial.error().describe();
  pty.reset();  // the master closes
  auto r = (*serial)->receive(std::chrono::milliseconds(1000));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("hung up"), std::string::npos) << r.error().message;
}

TEST(MavlinkSerial, AMissingDeviceOrANonTerminalIsNamed) {
  auto missing = open_transport("serial:///dev/skytrack-no-such-device:115200");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  EXPECT_NE(missing.error().message.find("/dev/skytrack-no-such-device"), std::string::npos)
      << missing.error().message;
  auto not_tty = open_transport("serial:///dev/null");
  ASSERT_FALSE(not_tty.ok());
  EXPECT_NE(not_tty.error().message.find("not a terminal"), std::string::npos) << not_tty.error().message;
  // A baud outside the table, given through the struct rather than a URL, is named too.
  ConnectionUrl url;
  url.kind = ConnectionUrl::Kind::kSerial;
  url.device = "/dev/null";
  url.baud = 12345;
  auto bad = open_transport(url);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("12345"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace skytrack::mavlink

// The TCP helpers on 127.0.0.1: a listener and a client carry a PaVE stream written in odd pieces,
// and the reader finds every frame; a refused connection and the end of the stream are errors by name.
#include <gtest/gtest.h>

#include "skytrack/ardrone/pave.hpp"
#include "skytrack/ardrone/tcp.hpp"

namespace skytrack::ardrone {
namespace {

using std::chrono::milliseconds;

TEST(ArdroneTcp, PaveStreamOverLoopback) {
  auto listener = TcpListener::listen("127.0.0.1", 0);
  ASSERT_TRUE(listener.ok()) << listener.error().describe();
  auto client = TcpStream::connect({"127.0.0.1", listener->local_port()}, milliseconds(2000));
  ASSERT_TRUE(client.ok()) << client.error().describe();
  auto server = listener->accept(milliseconds(2000));
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(server->has_value());
  std::vector<uint8_t> stream;
  for (uint32_t f = 0; f < 10; ++f) {
    PaveHeader h;
    h.payload_size = 1000 + f * 999;
    h.frame_number = f;
    const auto hb = encode_pave_header(h).value();
    stream.insert(stream.end(), hb.begin(), hb.end());
    stream.insert(stream.end(), h.payload_size, static_cast<uint8_t>(f));
  }
  for (std::size_t i = 0; i < stream.size(); i += 1234)
    ASSERT_TRUE((*server)->send_all(std::span(stream).subspan(i, std::min<std::size_t>(1234, stream.size() - i))).ok());
  server->reset();  // the server closes: the client reads to the end
  PaveReader reader;
  std::vector<PaveFrame> frames;
  while (true) {
    auto bytes = client->receive(milliseconds(2000));
    if (!bytes.ok()) {
      EXPECT_NE(bytes.error().message.find("closed"), std::string::npos) << bytes.error().message;
      break;
    }
    ASSERT_FALSE(bytes->empty()) << "no bytes within 2 s";
    reader.feed(*bytes, frames);
  }
  ASSERT_EQ(frames.size(), 10u);
  EXPECT_EQ(frames[9].header.frame_number, 9u);
  EXPECT_EQ(frames[9].payload.size(), 1000u + 9u * 999u);
  EXPECT_EQ(reader.stats().bytes_in, stream.size());
}

TEST(ArdroneTcp, RefusedAndBadAddressesAreNamed) {
  uint16_t port = 0;
  {
    auto l = TcpListener::listen("127.0.0.1", 0);  // a port that was free, closed again
    ASSERT_TRUE(l.ok());
    port = l->local_port();
  }
  auto refused = TcpStream::connect({"127.0.0.1", port}, milliseconds(2000));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << refused.error().message;
  auto bad = TcpStream::connect({"drone.local", 5555}, milliseconds(100));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("drone.local"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::ardrone

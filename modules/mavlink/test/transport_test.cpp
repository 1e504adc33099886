// Connection URLs and the UDP transport on 127.0.0.1.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace skytrack::mavlink

#include <gtest/gtest.h>

#include "skytrack/video/url.hpp"

namespace skytrack::video {
namespace {

TEST(StreamUrl, ParsesSenderAndListenerForms) {
  auto a = parse_stream_url("udp://127.0.0.1:5600");
  ASSERT_TRUE(a.ok()) << a.error().describe();
  EXPECT_EQ(a->scheme, "udp");
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 5600);
  auto b = parse_stream_url("udp://:5600");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->host, "");
  auto c = parse_stream_url("rtp://camera.local:65535");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->scheme, "rtp");
  EXPECT_EQ(c->host, "camera.local");
  EXPECT_EQ(c->port, 65535);
  EXPECT_EQ(c->to_string(), "rtp://camera.local:65535");
}

TEST(StreamUrl, RejectsWhatItCannotServeNamingThePart) {
  const auto message = [](const char* url) { return parse_stream_url(url).error().message; };
  EXPECT_NE(message("tcp://1.2.3.4:5600").find("scheme 'tcp'"), std::string::npos);
  EXPECT_NE(message("udp://1.2.3.4").find("no port"), std::string::npos);
  EXPECT_NE(message("udp://1.2.3.4:0").find("outside 1..65535"), std::string::npos);
  EXPECT_NE(message("udp://1.2.3.4:70000").find("outside 1..65535"), std::string::npos);
  EXPECT_NE(message("udp://1.2.3.4:56x").find("port '56x'"), std::string::npos);
  EXPECT_NE(message("udp://1.2.3.4:5600/stream").find("no path"), std::string::npos);
  EXPECT_NE(message("udp://[::1]:5600").find("not supported"), std::string::npos);
  EXPECT_NE(message("5600").find("not a URL"), std::string::npos);
  EXPECT_EQ(parse_stream_url("udp://a b:1").error().code, ErrorCode::kInvalidArgument);
  EXPECT_TRUE(is_rtp_stream_url("udp://:5600"));
  EXPECT_TRUE(is_rtp_stream_url("rtp://h:1"));
  EXPECT_FALSE(is_rtp_stream_url("rtsp://h:554/x"));
  EXPECT_FALSE(is_rtp_stream_url("video.mp4"));
}

}  // namespace
}  // namespace skytrack::video

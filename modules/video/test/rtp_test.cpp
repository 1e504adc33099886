// The H.264 RTP link over loopback: RtpH264Sender (libavcodec/libavformat) to RtpH264Receiver (OpenCV's
// GStreamer backend). Every socket is on 127.0.0.1; every wait is bounded by a receiver time-out.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "skytrack/video/frame_code.hpp"
#include "skytrack/video/gstreamer_check.hpp"
#include "skytrack/video/open_source.hpp"
#include "skytrack/video/rtp_receiver.hpp"
#include "skytrack/video/rtp_sender.hpp"

namespace skytrack::video {
namespace {

#define SKIP_WITHOUT_GSTREAMER()                                                                       \
  do {                                                                                                 \
    if (auto gst = check_gstreamer_receive(); !gst) GTEST_SKIP() << gst.error().message;               \
  } while (0)

// A UDP port on 127.0.0.1 that nobody holds now (the OS picks it).
uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A moving scene: smooth gradients (what video coders are made for), a bright box crossing the frame,
// and the frame number drawn in.
cv::Mat scene(int width, int height, uint32_t n) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      row[x] = cv::Vec3b(static_cast<uint8_t>((x + 4 * n) * 200 / (width + 400)), static_cast<uint8_t>(y * 200 / height + 30),
                         static_cast<uint8_t>(120 + 60 * ((x / 80 + y / 80) % 2)));
    }
  }
  const int bx = static_cast<int>((n * 9) % static_cast<uint32_t>(width - 80));
  cv::rectangle(img, cv::Rect(bx, height / 2, 80, 60), cv::Scalar(40, 230, 250), cv::FILLED);
  draw_frame_code(img, n);
  return img;
}

RtpSenderParams sender_params(uint16_t port, int width = 640, int height = 360) {
  RtpSenderParams p;
  p.url = "udp://127.0.0.1:" + std::to_string(port);
  p.width_px = width;
  p.height_px = height;
  return p;
}

RtpReceiverParams receiver_params(uint16_t port) {
  RtpReceiverParams p;
  p.url = "udp://127.0.0.1:" + std::to_string(port);
  p.first_frame_timeout_s = 5.0;
  p.stall_timeout_s = 1.0;
  return p;
}

struct Received {
  std::vector<io::Frame> frames;
  std::vector<Error> errors;
};

// Collects frames with next() until `want` frames came, the frame numbered `last` came, or next()
// failed `max_errors` times.
Received collect(RtpH264Receiver& rx, size_t want, int max_errors = 1, std::optional<uint32_t> last = std::nullopt) {
  Received r;
  while (r.frames.size() < want && static_cast<int>(r.errors.size()) < max_errors &&
         (!last || r.frames.empty() || read_frame_code(r.frames.back().image) != last)) {
    auto f = rx.next();
    if (!f.ok()) {
      r.errors.push_back(f.error());
    } else if (!f->has_value()) {
      break;
    } else {
      r.frames.push_back(std::move(**f));
    }
  }
  return r;
}

// Sends frames first..last-1 at `fps`, paced on the steady clock.
void send_frames(RtpH264Sender& tx, uint32_t first, uint32_t last, double fps, std::vector<cv::Mat>* sent = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  SteadyClock clock;
  for (uint32_t n = first; n < last; ++n) {
    std::this_thread::sleep_until(start + std::chrono::duration<double>((n - first) / fps));
    cv::Mat img = scene(tx.params().width_px, tx.params().height_px, n);
    const Status s = tx.send(img, clock.now());
    ASSERT_TRUE(s.ok()) << s.error().describe();
    if (sent != nullptr) sent->push_back(img);
  }
}

TEST(RtpH264, SixtyFramesArriveInOrderWithTheirContent) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  auto rx = RtpH264Receiver::open(receiver_params(port));
  ASSERT_TRUE(rx.ok()) << rx.error().describe();
  auto tx = RtpH264Sender::open(sender_params(port));
  ASSERT_TRUE(tx.ok()) << tx.error().describe();

  constexpr uint32_t kFrames = 60;
  std::vector<cv::Mat> sent;
  Received got;
  const Timestamp before_sending = SteadyClock().now();
  std::thread receiver([&] { got = collect(**rx, kFrames, 1, kFrames - 1); });
  send_frames(**tx, 0, kFrames, 30.0, &sent);
  receiver.join();

  // Every frame that arrived is one we sent, in order, with its content. On loopback at 30 Hz all 60
  // arrive on a quiet machine; a loaded one (CTest -j4 on 2 cores) runs the collector late, and the
  // receiver then keeps only the newest frame (the others counted as dropped), hence 2/3.
  ASSERT_GE(got.frames.size(), kFrames * 2 / 3) << (got.errors.empty() ? "" : got.errors[0].describe());
  std::optional<uint32_t> previous_code;
  for (size_t i = 0; i < got.frames.size(); ++i) {
    const io::Frame& f = got.frames[i];
    ASSERT_EQ(f.image.size(), cv::Size(640, 360));
    ASSERT_EQ(f.image.type(), CV_8UC3);
    const auto code = read_frame_code(f.image);
    ASSERT_TRUE(code.has_value()) << "frame " << i << " has no readable frame number";
    ASSERT_LT(*code, kFrames);
    const double psnr = cv::PSNR(f.image, sent[*code]);
    EXPECT_GT(psnr, 30.0) << "frame " << *code;
    if (i > 0) {
      EXPECT_GT(*code, *previous_code);
      EXPECT_GT(f.t, got.frames[i - 1].t) << "arrival times must increase";
      EXPECT_GT(f.index, got.frames[i - 1].index);
    }
    previous_code = code;
  }
  // Arrival stamps are on SteadyClock (RealTimeline's clock): within the run, none before the sending.
  EXPECT_GE(got.frames.front().t, before_sending);
  EXPECT_LE(got.frames.back().t, SteadyClock().now());
  const RtpReceiverStats rs = (*rx)->stats();
  EXPECT_EQ(rs.frames_delivered, static_cast<int64_t>(got.frames.size()));
  EXPECT_EQ(rs.frames_received, rs.frames_delivered + rs.frames_dropped);
  const RtpSenderStats& ss = (*tx)->stats();
  EXPECT_EQ(ss.frames_sent, kFrames);
  EXPECT_GT(ss.encoded_bytes, 0);
  EXPECT_GT(ss.encode_wall.count(), 0);
  EXPECT_GE(ss.send_wall, ss.encode_wall);
}

TEST(RtpH264, LateReceiverStartsAtAKeyframeSoonAfterJoining) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  RtpSenderParams sp = sender_params(port, 320, 240);
  sp.gop_frames = 15;  // a keyframe every 0.5 s at 30 Hz: the test stays short
  auto tx = RtpH264Sender::open(sp);
  ASSERT_TRUE(tx.ok()) << tx.error().describe();
  send_frames(**tx, 0, 20, 30.0);  // mid-GOP: frame 20 is not a keyframe
  auto rx = RtpH264Receiver::open(receiver_params(port));
  ASSERT_TRUE(rx.ok()) << rx.error().describe();
  const auto sent_before_open = static_cast<uint32_t>((*tx)->stats().frames_sent);
  Received got;
  std::thread receiver([&] { got = collect(**rx, 10); });
  send_frames(**tx, 20, 20 + 45, 30.0);  // 1.5 s: three keyframes
  receiver.join();
  ASSERT_FALSE(got.frames.empty()) << (got.errors.empty() ? "" : got.errors[0].describe());
  const auto code = read_frame_code(got.frames.front().image);
  ASSERT_TRUE(code.has_value());
  // The first frame the reader got: the collector may have come late for it (a loaded machine), but the
  // index counts the frames it missed, and on loopback none is lost between.
  ASSERT_GE(static_cast<int64_t>(*code), got.frames.front().index);
  const auto first = static_cast<uint32_t>(*code - got.frames.front().index);
  // The decoder can only start at a keyframe (SPS and PPS come only with them, so without repeated
  // headers a late receiver would decode nothing): the first one after it joined, 15 frames apart. On
  // a quiet machine it is exactly a keyframe; a reader starved of CPU can miss frames inside GStreamer
  // (its appsink keeps one), which no index counts, so the bound is one GOP more.
  EXPECT_GE(first, sent_before_open);
  EXPECT_LE(first, sent_before_open + 15 + 15) << "more than a GOP after the receiver was ready (first collected " << *code << ")";
}

TEST(RtpH264, StallIsAnErrorThatNamesTheUrlAndANewSenderOfAnotherSizeIsReceived) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  RtpReceiverParams rp = receiver_params(port);
  rp.stall_timeout_s = 0.4;
  auto rx = RtpH264Receiver::open(rp);
  ASSERT_TRUE(rx.ok()) << rx.error().describe();
  {
    auto tx = RtpH264Sender::open(sender_params(port, 320, 240));
    ASSERT_TRUE(tx.ok());
    send_frames(**tx, 0, 10, 30.0);
  }  // the sender stops
  Received got = collect(**rx, 100, 1);
  EXPECT_FALSE(got.frames.empty());
  ASSERT_EQ(got.errors.size(), 1u);
  EXPECT_EQ(got.errors[0].code, ErrorCode::kIoError);
  EXPECT_NE(got.errors[0].message.find("no video on " + rp.url + " for 0.4 s"), std::string::npos) << got.errors[0].message;
  EXPECT_FALSE((*rx)->health().ok());
  // A new sender on the same port, at another size (a restarted camera): the source delivers again, at
  // the new size.
  auto tx2 = RtpH264Sender::open(sender_params(port, 640, 360));
  ASSERT_TRUE(tx2.ok());
  std::thread sender([&] { send_frames(**tx2, 100, 130, 30.0); });
  Received again = collect(**rx, 5, 3);
  sender.join();
  ASSERT_EQ(again.frames.size(), 5u);
  for (const io::Frame& f : again.frames) {
    EXPECT_EQ(f.image.size(), cv::Size(640, 360));
    const auto code = read_frame_code(f.image);
    ASSERT_TRUE(code.has_value());
    EXPECT_GE(*code, 100u);
  }
  EXPECT_GT(again.frames.front().index, got.frames.back().index);
  EXPECT_TRUE((*rx)->health().ok());
}

TEST(RtpH264, NoSenderTimesOutAndClosesWithoutHanging) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  RtpReceiverParams rp = receiver_params(port);
  rp.first_frame_timeout_s = 0.3;
  auto rx = RtpH264Receiver::open(rp);
  ASSERT_TRUE(rx.ok()) << rx.error().describe();
  EXPECT_EQ((*rx)->take_latest(), std::nullopt);  // never waits
  auto f = (*rx)->next();
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("since it was opened"), std::string::npos) << f.error().message;
  // The reader is blocked in GStreamer's read(); close() must get it back rather than abandon it.
  (*rx)->close();
  const RtpReceiverStats s = (*rx)->stats();
  EXPECT_TRUE(s.reader_ended);
  EXPECT_FALSE(s.reader_abandoned);
  EXPECT_EQ(s.frames_received, 0);
  auto after = (*rx)->next();
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE(after->has_value()) << "a closed source ends";
  rx->reset();  // the destructor after close() is a no-op
  // The port is free again.
  auto again = RtpH264Receiver::open(rp);
  EXPECT_TRUE(again.ok()) << again.error().describe();
}

// The path close() takes when it cannot wake the reader: the reader is left with what it owns, and
// when its read() returns at last (a sender comes), it ends and releases the pipeline and the port.
TEST(RtpH264, AnAbandonedReaderFinishesSafelyWhenItsReadReturns) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  RtpReceiverParams rp = receiver_params(port);
  rp.wake_on_close = false;
  rp.close_timeout_s = 0.1;
  auto rx = RtpH264Receiver::open(rp);
  ASSERT_TRUE(rx.ok()) << rx.error().describe();
  (*rx)->close();
  const RtpReceiverStats s = (*rx)->stats();
  EXPECT_TRUE(s.reader_abandoned);
  EXPECT_FALSE(s.reader_ended);
  rx->reset();  // the receiver is gone; its reader still waits inside GStreamer
  auto tx = RtpH264Sender::open(sender_params(port, 320, 240));
  ASSERT_TRUE(tx.ok());
  SteadyClock clock;
  bool port_free = false;
  for (uint32_t n = 0; n < 60 && !port_free; ++n) {  // at most ~3 s
    ASSERT_TRUE((*tx)->send(scene(320, 240, n), clock.now()).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    RtpReceiverParams probe = receiver_params(port);
    port_free = RtpH264Receiver::open(probe).ok();  // binds only once the old pipeline is released
  }
  EXPECT_TRUE(port_free) << "the abandoned reader did not release the port after frames came";
}

TEST(RtpH264, DestructorWithoutSenderJoinsTheReader) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  for (int i = 0; i < 3; ++i) {
    auto rx = RtpH264Receiver::open(receiver_params(port));
    ASSERT_TRUE(rx.ok()) << rx.error().describe();
  }  // each destructor must return, with the reader joined (the next open() binds the same port)
}

TEST(RtpH264, TakeLatestKeepsOnlyTheNewestFrameAndCountsTheRest) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  auto rx = RtpH264Receiver::open(receiver_params(port));
  ASSERT_TRUE(rx.ok());
  auto tx = RtpH264Sender::open(sender_params(port, 320, 240));
  ASSERT_TRUE(tx.ok());
  send_frames(**tx, 0, 20, 30.0);
  // Wait (bounded) until the last frame is in: it has number 19, or nothing came for 300 ms.
  for (int i = 0, quiet = 0; i < 150 && quiet < 15; ++i) {
    const int64_t before = (*rx)->stats().frames_received;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    quiet = (*rx)->stats().frames_received == before ? quiet + 1 : 0;
  }
  // Nobody took frames while they came: one is waiting, the newest; the others were dropped.
  std::optional<io::Frame> latest = (*rx)->take_latest();
  ASSERT_TRUE(latest.has_value());
  const RtpReceiverStats s = (*rx)->stats();
  EXPECT_EQ(s.frames_delivered, 1);
  EXPECT_EQ(s.frames_dropped, s.frames_received - 1);
  EXPECT_EQ(latest->index, s.frames_received - 1) << "the index counts the dropped frames";
  EXPECT_EQ(read_frame_code(latest->image), std::optional<uint32_t>(19));
  EXPECT_EQ((*rx)->take_latest(), std::nullopt);
  // Waiting for the next one: nothing comes within 0.1 s; a frame sent meanwhile is returned.
  EXPECT_EQ((*rx)->take_latest(std::chrono::milliseconds(100)), std::nullopt);
  std::thread sender([&] { send_frames(**tx, 20, 21, 30.0); });
  const std::optional<io::Frame> waited = (*rx)->take_latest(std::chrono::seconds(3));
  sender.join();
  ASSERT_TRUE(waited.has_value());
  EXPECT_EQ(read_frame_code(waited->image), std::optional<uint32_t>(20));
}

TEST(RtpH264, GreyFramesAndTheSdp) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  const auto sdp_path = std::filesystem::temp_directory_path() / ("skytrack_video_test_" + std::to_string(port) + ".sdp");
  RtpSenderParams sp = sender_params(port, 320, 240);
  sp.sdp_path = sdp_path.string();
  auto rx = RtpH264Receiver::open(receiver_params(port));
  ASSERT_TRUE(rx.ok());
  auto tx = RtpH264Sender::open(sp);
  ASSERT_TRUE(tx.ok()) << tx.error().describe();
  const std::string sdp = (*tx)->sdp();
  EXPECT_NE(sdp.find("m=video " + std::to_string(port) + " RTP/AVP 96"), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("a=rtpmap:96 H264/90000"), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("c=IN IP4 127.0.0.1"), std::string::npos) << sdp;
  EXPECT_NE(sdp.find("sprop-parameter-sets="), std::string::npos) << sdp;
  std::ifstream f(sdp_path);
  std::stringstream file;
  file << f.rdbuf();
  EXPECT_EQ(file.str(), sdp);
  std::filesystem::remove(sdp_path);

  Received got;
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    got = collect(**rx, 3);
    done = true;
  });
  SteadyClock clock;
  for (uint32_t n = 0; n < 90 && !done; ++n) {  // at most 3 s; the receiver ends it
    cv::Mat grey;
    cv::cvtColor(scene(320, 240, n), grey, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE((*tx)->send(grey, clock.now()).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  receiver.join();
  ASSERT_EQ(got.frames.size(), 3u);
  EXPECT_EQ(got.frames[0].image.type(), CV_8UC3);  // decoded as BGR whatever was sent
  EXPECT_TRUE(read_frame_code(got.frames[0].image).has_value());
}

TEST(RtpH264, BadInputsGetErrorsThatSayWhatIsWrong) {
  RtpSenderParams odd = sender_params(5600, 641, 360);
  auto r = RtpH264Sender::open(odd);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("even width and height"), std::string::npos) << r.error().message;

  RtpSenderParams no_host = sender_params(5600);
  no_host.url = "udp://:5600";
  EXPECT_NE(RtpH264Sender::open(no_host).error().message.find("destination host"), std::string::npos);
  RtpSenderParams bad_url = sender_params(5600);
  bad_url.url = "http://x:1";
  EXPECT_NE(RtpH264Sender::open(bad_url).error().message.find("scheme 'http'"), std::string::npos);
  RtpSenderParams bad_fps = sender_params(5600);
  bad_fps.fps = 0;
  EXPECT_NE(RtpH264Sender::open(bad_fps).error().message.find("fps"), std::string::npos);
  RtpSenderParams bad_preset = sender_params(5600);
  bad_preset.preset = "warp-speed";
  EXPECT_NE(RtpH264Sender::open(bad_preset).error().message.find("preset 'warp-speed'"), std::string::npos);

  auto tx = RtpH264Sender::open(sender_params(free_udp_port(), 320, 240));
  ASSERT_TRUE(tx.ok()) << tx.error().describe();
  const Timestamp t = Timestamp::from_seconds(1.0);
  const Status wrong_size = (*tx)->send(cv::Mat(240, 322, CV_8UC3, cv::Scalar::all(0)), t);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.error().message.find("expected an 8-bit BGR or grey image of 320x240, got 322x240"), std::string::npos)
      << wrong_size.error().message;
  EXPECT_FALSE((*tx)->send(cv::Mat(240, 320, CV_32FC3, cv::Scalar::all(0)), t).ok());
  ASSERT_TRUE((*tx)->send(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), t).ok());  // nobody listens: UDP does not care
  const Status same_time = (*tx)->send(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)), t);
  ASSERT_FALSE(same_time.ok());
  EXPECT_NE(same_time.error().message.find("not after the previous frame"), std::string::npos);
  EXPECT_EQ((*tx)->stats().frames_sent, 1);

  RtpReceiverParams bad_rx;
  bad_rx.url = "udp://127.0.0.1:99999";
  EXPECT_NE(RtpH264Receiver::open(bad_rx).error().message.find("outside 1..65535"), std::string::npos);
  bad_rx.url = "udp://127.0.0.1:5600";
  bad_rx.stall_timeout_s = -1;
  EXPECT_NE(RtpH264Receiver::open(bad_rx).error().message.find("stall_timeout_s"), std::string::npos);
}

TEST(RtpH264, APortInUseIsAnErrorNotASilentSecondListener) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  auto first = RtpH264Receiver::open(receiver_params(port));
  ASSERT_TRUE(first.ok()) << first.error().describe();
  auto second = RtpH264Receiver::open(receiver_params(port));
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.error().code, ErrorCode::kIoError);
  EXPECT_NE(second.error().message.find("in use"), std::string::npos) << second.error().message;
}

TEST(RtpH264, OpenSourceServesUdpAndDefersTheRestToIo) {
  SKIP_WITHOUT_GSTREAMER();
  const uint16_t port = free_udp_port();
  RtpReceiverParams rp;
  rp.fps = 30.0;
  auto src = open_source("udp://127.0.0.1:" + std::to_string(port), rp);
  ASSERT_TRUE(src.ok()) << src.error().describe();
  EXPECT_EQ((*src)->describe(), "H.264 RTP stream on udp://127.0.0.1:" + std::to_string(port));
  EXPECT_EQ((*src)->fps(), std::optional<double>(30.0));
  EXPECT_EQ((*src)->frame_count(), std::nullopt);
  auto file = open_source("/nonexistent/video.mp4");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().code, ErrorCode::kNotFound);
}

}  // namespace
}  // namespace skytrack::video

namespace skytrack::video {
namespace {

// An independent receiver: OpenCV's FFmpeg backend reads the stream from our SDP file alone (what
// QGroundControl-style FFmpeg receivers do), so the SDP is complete and the stream is standard RTP/H.264.
TEST(RtpH264, FfmpegBackendDecodesTheStreamFromTheSdp) {
  if (!cv::videoio_registry::hasBackend(cv::CAP_FFMPEG)) GTEST_SKIP() << "this OpenCV has no FFmpeg backend";
  const uint16_t port = free_udp_port();
  const auto sdp_path = std::filesystem::temp_directory_path() / ("skytrack_video_ffmpeg_" + std::to_string(port) + ".sdp");
  RtpSenderParams sp = sender_params(port, 320, 240);
  sp.sdp_path = sdp_path.string();
  sp.gop_frames = 10;
  auto tx = RtpH264Sender::open(sp);
  ASSERT_TRUE(tx.ok()) << tx.error().describe();
  setenv("OPENCV_FFMPEG_CAPTURE_OPTIONS", "protocol_whitelist;file,udp,rtp|fflags;nobuffer|flags;low_delay", 1);
  std::atomic<bool> done{false};
  std::vector<uint32_t> codes;
  std::thread receiver([&] {
    cv::VideoCapture cap;
    cap.open(sdp_path.string(), cv::CAP_FFMPEG,
             {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, 5000, cv::CAP_PROP_READ_TIMEOUT_MSEC, 2000});
    cv::Mat img;
    while (cap.isOpened() && codes.size() < 5 && cap.read(img)) {
      if (auto c = read_frame_code(img)) codes.push_back(*c);
    }
    done = true;
  });
  SteadyClock clock;
  for (uint32_t n = 0; n < 300 && !done; ++n) {  // at most 10 s; the receiver ends it
    ASSERT_TRUE((*tx)->send(scene(320, 240, n), clock.now()).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
  }
  receiver.join();
  std::filesystem::remove(sdp_path);
  ASSERT_EQ(codes.size(), 5u) << "FFmpeg decoded fewer than 5 numbered frames from the SDP";
  for (size_t i = 1; i < codes.size(); ++i) EXPECT_GT(codes[i], codes[i - 1]);
}

}  // namespace
}  // namespace skytrack::video

namespace skytrack::video {
namespace {

TEST(RtpH264, ThePipelineIsPlatformMdsWithTheListenAddressAndPayloadType) {
  RtpReceiverParams p;
  p.url = "udp://127.0.0.1:5602";
  p.payload_type = 97;
  auto pipeline = RtpH264Receiver::pipeline_for(p);
  ASSERT_TRUE(pipeline.ok());
  EXPECT_EQ(pipeline->rfind("udpsrc port=5602 address=127.0.0.1 reuse=false", 0), 0u) << *pipeline;
  EXPECT_NE(pipeline->find("encoding-name=H264,payload=97 ! rtph264depay ! avdec_h264 max-threads=1 ! videoconvert"),
            std::string::npos) << *pipeline;
  EXPECT_NE(pipeline->find("appsink sync=false async=false max-buffers=1 drop=true"), std::string::npos);
  p.url = "udp://:5600";
  EXPECT_EQ(RtpH264Receiver::pipeline_for(p)->find("address="), std::string::npos);
}

}  // namespace
}  // namespace skytrack::video

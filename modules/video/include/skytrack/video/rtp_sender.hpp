#pragma once
// H.264 over RTP on UDP, the way PX4 SITL's camera and most companion cameras send it (payload type 96,
// udp://HOST:5600). Encoded with libavcodec's libx264 (preset ultrafast, tune zerolatency: no B-frames,
// no look-ahead, so each frame leaves as it is sent), muxed by libavformat's RTP muxer (RFC 6184), sent
// by its rtp:// protocol (RTP to PORT, RTCP sender reports to PORT + 1). Every keyframe repeats SPS and
// PPS in-band and keyframes come every `gop_frames`, so a receiver that joins mid-stream starts within a
// GOP. Not thread-safe: one thread calls send().

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::video {

struct RtpSenderParams {
  std::string url = "udp://127.0.0.1:5600";  // where to send: udp://HOST:PORT or rtp://HOST:PORT
  int width_px = 640;                          // frame width; even (H.264 4:2:0); px
  int height_px = 360;                         // frame height; even (H.264 4:2:0); px
  double fps = 30.0;                           // nominal frame rate (rate control; SDP); Hz
  int bitrate_kbit_s = 4000;                   // target bit rate; kbit/s (4 Mbit/s: 720p30 without visible blocks)
  int gop_frames = 30;                         // a keyframe (with SPS/PPS) every this many frames: a late receiver starts within 1 s at 30 Hz
  std::string preset = "ultrafast";            // x264 preset (PLATFORM.md: ~3 ms loopback latency with this)
  std::string tune = "zerolatency";            // x264 tune: no frame buffering in the encoder
  int threads = 1;                             // encoder threads; 1: the companion's cores belong to the tracker
  int payload_type = 96;                       // RTP payload type; 96 is what PX4 and QGroundControl use
  int packet_bytes = 1200;                     // largest UDP payload; below any Ethernet or Wi-Fi MTU; bytes
  std::string sdp_path;                        // where to write the SDP (FFmpeg-style receivers need one); empty: nowhere

  template <class V>
  void visit(V& v) {
    v.field("url", url);
    v.field("width_px", width_px, 16, 8192);
    v.field("height_px", height_px, 16, 8192);
    v.field("fps", fps, 0.1, 1000.0);
    v.field("bitrate_kbit_s", bitrate_kbit_s, 50, 200000);
    v.field("gop_frames", gop_frames, 1, 600);
    v.field("preset", preset);
    v.field("tune", tune);
    v.field("threads", threads, 1, 16);
    v.field("payload_type", payload_type, 96, 127);
    v.field("packet_bytes", packet_bytes, 200, 65000);
    v.field("sdp_path", sdp_path);
  }
};

struct RtpSenderStats {
  int64_t frames_sent = 0;     // frames given to send() that were encoded and sent
  int64_t encoded_bytes = 0;   // H.264 bytes produced (RTP and UDP headers not counted); bytes
  Duration encode_wall{0};     // wall time in colour conversion + encoding, summed over frames
  Duration send_wall{0};       // wall time of whole send() calls (conversion, encoding, RTP, UDP), summed
  Duration encode_wall_max{0}; // the longest single conversion + encoding
};

class RtpH264Sender {
 public:
  // Errors: parameters out of range or an odd size (kInvalidArgument: H.264 4:2:0 needs an even width
  // and height; frames are not padded), a bad URL or no host (kInvalidArgument), libx264 missing from
  // libavcodec (kUnsupported, naming the Debian package), an encoder or socket that cannot be opened
  // (kIoError), an SDP file that cannot be written (kIoError).
  static Result<std::unique_ptr<RtpH264Sender>> open(const RtpSenderParams& params);
  ~RtpH264Sender();
  RtpH264Sender(const RtpH264Sender&) = delete;
  RtpH264Sender& operator=(const RtpH264Sender&) = delete;

  // Encodes one 8-bit BGR (or grey) image of exactly width_px x height_px and sends it, stamped with
  // `t` (RTP time = (t - first t) at 90 kHz). Returns once the packets are handed to the socket
  // (UDP: never waits for a receiver). Errors: wrong size or type, t not after the previous frame's t
  // (kInvalidArgument; nothing is sent), encoder or socket failures (kIoError).
  Status send(const cv::Mat& image, Timestamp t);

  // The session description (RFC 4566) of the stream, from av_sdp_create.
  [[nodiscard]] std::string sdp() const;
  [[nodiscard]] const RtpSenderStats& stats() const;
  [[nodiscard]] const RtpSenderParams& params() const;

 private:
  struct Impl;
  explicit RtpH264Sender(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace skytrack::video

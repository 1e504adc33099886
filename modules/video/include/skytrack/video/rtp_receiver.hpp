#pragma once
// Receives H.264 over RTP on UDP (what PX4 SITL's camera and most companion cameras send) as an
// io::FrameSource. OpenCV 4.6's GStreamer backend decodes it:
//   udpsrc port=PORT [address=HOST] reuse=false ! application/x-rtp,media=video,clock-rate=90000,
//   encoding-name=H264,payload=96 ! rtph264depay ! avdec_h264 ! videoconvert ! video/x-raw,format=BGR !
//   appsink sync=false async=false max-buffers=1 drop=true
// (async=false: open() returns at once when no sender runs yet; with a live source the sink would
// otherwise hold the state change to PLAYING, and OpenCV's open() with it, until the first frame)
// on a reader thread of its own, which keeps only the latest decoded frame: a frame nobody took before
// the next one arrived is dropped and counted (Frame::index counts it). A reader starved of CPU can
// also miss frames inside GStreamer (the appsink keeps one, for fresh arrival stamps); those no index
// counts. Each frame is stamped with its arrival time (when the
// decoded image reached the reader) on skytrack's SteadyClock, the clock of onboard::RealTimeline.
//
// Threads: the reader thread (started by open(), joined by close() or the destructor) and the caller's.
// OpenCV's GStreamer read() blocks until a frame comes and has no time-out in 4.6 (PLATFORM.md), so
// close() wakes the reader by sending it one tiny H.264 keyframe over loopback (RtpH264Sender, to
// 127.0.0.1:PORT or to the listening HOST), repeated every 50 ms until the reader has returned; if it
// has not within close_timeout_s, the reader is left to finish on its own (it owns everything it
// touches) and stats().reader_abandoned says so.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"
#include "skytrack/io/frame_source.hpp"

namespace skytrack::video {

struct RtpReceiverParams {
  std::string url = "udp://:5600";     // where to listen: udp://:PORT (all interfaces) or udp://HOST:PORT (rtp:// alike)
  int payload_type = 96;               // RTP payload type of the H.264 stream (PX4, QGroundControl: 96)
  double first_frame_timeout_s = 10.0; // next() fails when no frame came this long after open(); s (a sender may start later)
  double stall_timeout_s = 3.0;        // next() fails when no frame came this long after the last one; s
  double close_timeout_s = 2.0;        // how long close() waits for the reader thread to return; s
  bool wake_on_close = true;           // close() sends the reader wake-up keyframes; false only to test the abandonment path
  int decoder_threads = 1;             // avdec_h264 threads; 1: no frame-threading delay, the cores belong to the tracker
  int socket_buffer_bytes = 1 << 20;   // UDP receive buffer (udpsrc buffer-size): a 720p keyframe is ~100-200 kB; bytes
  double fps = 0.0;                    // the stream's nominal rate, reported by fps(); 0: unknown; Hz

  template <class V>
  void visit(V& v) {
    v.field("url", url);
    v.field("payload_type", payload_type, 96, 127);
    v.field("first_frame_timeout_s", first_frame_timeout_s, 0.01, 3600.0);
    v.field("stall_timeout_s", stall_timeout_s, 0.01, 3600.0);
    v.field("close_timeout_s", close_timeout_s, 0.1, 60.0);
    v.field("wake_on_close", wake_on_close);
    v.field("decoder_threads", decoder_threads, 0, 16);
    v.field("socket_buffer_bytes", socket_buffer_bytes, 0, 1 << 28);
    v.field("fps", fps, 0.0, 1000.0);
  }
};

struct RtpReceiverStats {
  int64_t frames_received = 0;   // decoded frames the reader got (the next frame's index)
  int64_t frames_delivered = 0;  // frames handed out by next() or take_latest()
  int64_t frames_dropped = 0;    // frames replaced by a newer one before anyone took them
  std::optional<Timestamp> last_arrival;  // SteadyClock time of the latest frame
  bool reader_ended = false;     // the pipeline stopped (or close() was called)
  bool reader_abandoned = false; // close() gave up waiting for the reader (see the header comment)
};

class RtpH264Receiver final : public io::FrameSource {
 public:
  // Starts listening. Errors: parameters out of range or a bad URL (kInvalidArgument), GStreamer or one of
  // its elements missing (kUnsupported, naming the Debian package), a pipeline that does not start, e.g.
  // the port already in use (kIoError).
  static Result<std::unique_ptr<RtpH264Receiver>> open(const RtpReceiverParams& params);
  ~RtpH264Receiver() override;
  RtpH264Receiver(const RtpH264Receiver&) = delete;
  RtpH264Receiver& operator=(const RtpH264Receiver&) = delete;

  // The next frame not yet handed out, waiting for it. Error (kIoError, "no video on udp://:5600 for
  // 3.0 s ...") when none came within first_frame_timeout_s of open() or stall_timeout_s of the last
  // frame (or of the last such error): the source stays open and next() may be called again. nullopt
  // once the source is closed or its pipeline stopped; the first call after the pipeline stopped by
  // itself returns an Error saying so.
  Result<std::optional<io::Frame>> next() override;

  // The latest frame not yet handed out; nullopt when there is none. Waits up to max_wait for one to
  // arrive (zero, the default: never waits), so a live loop can sleep on the video rather than poll it.
  // Never an Error: health() says whether the stream has stalled.
  std::optional<io::Frame> take_latest(Duration max_wait = Duration::zero());

  // Ok, or the Error next() would give now for a stall (no frame for the time-out) or a stopped pipeline.
  [[nodiscard]] Status health() const;

  // Stops the reader and joins it (see the header comment); idempotent, also done by the destructor.
  void close();

  [[nodiscard]] RtpReceiverStats stats() const;
  [[nodiscard]] const RtpReceiverParams& params() const;
  // The UDP port listened on.
  [[nodiscard]] uint16_t port() const;

  [[nodiscard]] std::optional<double> fps() const override;
  [[nodiscard]] std::optional<int> frame_count() const override { return std::nullopt; }
  [[nodiscard]] std::string describe() const override;

  // The GStreamer pipeline open() starts for these parameters (for the record and for gst-launch-1.0).
  static Result<std::string> pipeline_for(const RtpReceiverParams& params);

 private:
  struct Shared;
  RtpH264Receiver(RtpReceiverParams params, uint16_t port, std::string wake_host, std::shared_ptr<Shared> shared);
  RtpReceiverParams params_;
  uint16_t port_ = 0;
  std::string wake_host_;
  std::shared_ptr<Shared> shared_;  // shared with the reader thread, which may outlive us (reader_abandoned)
  bool closed_ = false;
};

}  // namespace skytrack::video

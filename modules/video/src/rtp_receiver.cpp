#include "skytrack/video/rtp_receiver.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

#include "glib_log_filter.hpp"
#include "skytrack/core/params.hpp"
#include "skytrack/video/gstreamer_check.hpp"
#include "skytrack/video/rtp_sender.hpp"
#include "skytrack/video/url.hpp"

namespace skytrack::video {
namespace {

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", s);
  return buf;
}

}  // namespace

// Everything the reader thread touches: owned jointly, so a reader left behind by close() stays valid.
struct RtpH264Receiver::Shared {
  std::unique_ptr<cv::VideoCapture> capture;
  std::thread reader;
  SteadyClock clock;

  mutable std::mutex mutex;
  std::condition_variable changed;
  std::optional<io::Frame> latest;  // not yet handed out
  bool stop = false;                // close() asked the reader to return
  bool ended = false;               // the reader returned
  bool end_reported = false;        // next() has said why the pipeline stopped
  std::string end_reason;           // why the reader returned by itself (empty after close())
  Timestamp quiet_since;            // open(), the last frame, or the last stall error
  RtpReceiverStats stats;

  void run() {
    for (;;) {
      cv::Mat image;
      bool got = false;
      std::string failure;
      try {
        got = capture->read(image);
      } catch (const cv::Exception& e) {
        failure = e.what();
      }
      const Timestamp arrival = clock.now();
      std::lock_guard lock(mutex);
      if (stop) break;
      if (!got || image.empty()) {
        end_reason = failure.empty() ? "the GStreamer pipeline stopped (end of stream or an element error)"
                                     : "the GStreamer pipeline failed: " + failure;
        break;
      }
      if (latest) ++stats.frames_dropped;
      io::Frame f;
      f.image = std::move(image);
      f.index = static_cast<int>(stats.frames_received);
      f.t = arrival;
      latest = std::move(f);
      ++stats.frames_received;
      stats.last_arrival = arrival;
      quiet_since = arrival;
      changed.notify_all();
    }
    std::lock_guard lock(mutex);
    ended = true;
    stats.reader_ended = true;
    changed.notify_all();
  }
};

Result<std::string> RtpH264Receiver::pipeline_for(const RtpReceiverParams& params) {
  auto url = parse_stream_url(params.url);
  if (!url) return url.error();
  std::string p = "udpsrc port=" + std::to_string(url->port);
  if (!url->host.empty()) p += " address=" + url->host;
  p += " reuse=false";
  if (params.socket_buffer_bytes > 0) p += " buffer-size=" + std::to_string(params.socket_buffer_bytes);
  p += " ! application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=" + std::to_string(params.payload_type);
  p += " ! rtph264depay ! avdec_h264 max-threads=" + std::to_string(params.decoder_threads);
  p += " ! videoconvert ! video/x-raw,format=BGR ! appsink sync=false async=false max-buffers=1 drop=true";
  return p;
}

RtpH264Receiver::RtpH264Receiver(RtpReceiverParams params, uint16_t port, std::string wake_host, std::shared_ptr<Shared> shared)
    : params_(std::move(params)), port_(port), wake_host_(std::move(wake_host)), shared_(std::move(shared)) {}

RtpH264Receiver::~RtpH264Receiver() { close(); }

Result<std::unique_ptr<RtpH264Receiver>> RtpH264Receiver::open(const RtpReceiverParams& params) {
  if (auto checked = load_params<RtpReceiverParams>(dump_params(params), "RtpReceiverParams"); !checked) return checked.error();
  auto pipeline = pipeline_for(params);
  if (!pipeline) return pipeline.error();
  const StreamUrl url = *parse_stream_url(params.url);
  if (auto gst = check_gstreamer_receive(); !gst) {
    return make_error(gst.error().code, params.url + ": " + gst.error().message);
  }

  auto shared = std::make_shared<Shared>();
  shared->capture = std::make_unique<cv::VideoCapture>();
  bool opened = false;
  std::string why;
  try {
    const detail::ScopedCapsCriticalFilter quiet;  // OpenCV 4.6 reads caps that no frame has set yet
    opened = shared->capture->open(*pipeline, cv::CAP_GSTREAMER);
  } catch (const cv::Exception& e) {
    why = std::string(": ") + e.what();
  }
  if (!opened) {
    return make_error(ErrorCode::kIoError, params.url + ": the GStreamer receive pipeline did not start: UDP port " +
                                               std::to_string(url.port) + " in use by another program, a port below 1024 without "
                                               "the privilege" +
                                               (url.host.empty() ? std::string() : ", or '" + url.host + "' not a local or multicast address") +
                                               why + " (pipeline: " + *pipeline + ")");
  }
  shared->quiet_since = shared->clock.now();
  const bool wildcard = url.host.empty() || url.host == "0.0.0.0";
  std::unique_ptr<RtpH264Receiver> receiver(
      new RtpH264Receiver(params, url.port, wildcard ? std::string("127.0.0.1") : url.host, shared));
  shared->reader = std::thread([s = shared] { s->run(); });
  return receiver;
}

void RtpH264Receiver::close() {
  if (closed_) return;
  closed_ = true;
  Shared& s = *shared_;
  {
    std::lock_guard lock(s.mutex);
    s.stop = true;
    s.changed.notify_all();
  }
  // Wake a read() blocked for want of frames: send the pipeline keyframes of its own until the reader has
  // returned (a sender that cannot be opened only means waiting for the stream or the time-out).
  const Timestamp deadline = s.clock.now() + from_seconds(params_.close_timeout_s);
  std::unique_ptr<RtpH264Sender> waker;
  Timestamp wake_t;
  std::unique_lock lock(s.mutex);
  while (!s.ended && s.clock.now() < deadline) {
    lock.unlock();
    if (!waker && params_.wake_on_close) {
      RtpSenderParams wp;
      wp.url = "udp://" + wake_host_ + ":" + std::to_string(port_);
      wp.width_px = 64;
      wp.height_px = 64;
      wp.gop_frames = 1;  // every frame a keyframe with SPS/PPS: each one alone decodes
      wp.bitrate_kbit_s = 100;
      wp.payload_type = params_.payload_type;
      if (auto w = RtpH264Sender::open(wp)) waker = std::move(*w);
    }
    if (waker) {
      wake_t = wake_t + std::chrono::milliseconds(50);
      ignore_failure(waker->send(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0)), wake_t),
                     "a wake-up frame that is not sent leaves the reader to the next one or to the time-out");
    }
    lock.lock();
    s.changed.wait_for(lock, std::chrono::milliseconds(50), [&] { return s.ended; });
  }
  const bool ended = s.ended;
  if (!ended) s.stats.reader_abandoned = true;
  lock.unlock();
  if (ended) {
    s.reader.join();
    s.capture.reset();
  } else {
    s.reader.detach();  // it holds `shared_` and finishes when its read() returns
  }
}

Result<std::optional<io::Frame>> RtpH264Receiver::next() {
  Shared& s = *shared_;
  std::unique_lock lock(s.mutex);
  for (;;) {
    if (s.latest) {
      std::optional<io::Frame> f = std::move(s.latest);
      s.latest.reset();
      ++s.stats.frames_delivered;
      return f;
    }
    if (s.stop) return std::optional<io::Frame>{};
    if (s.ended) {
      if (s.end_reported) return std::optional<io::Frame>{};
      s.end_reported = true;
      return make_error(ErrorCode::kIoError, params_.url + ": " + s.end_reason);
    }
    const bool first = !s.stats.last_arrival.has_value();
    const double timeout_s = first ? params_.first_frame_timeout_s : params_.stall_timeout_s;
    const Timestamp deadline = s.quiet_since + from_seconds(timeout_s);
    const Timestamp now = s.clock.now();
    if (now >= deadline) {
      s.quiet_since = now;
      return make_error(ErrorCode::kIoError,
                        "no video on " + params_.url + " for " + seconds_text(timeout_s) + " s" +
                            (first ? " since it was opened (is the sender running and sending H.264 RTP with payload type " +
                                         std::to_string(params_.payload_type) + " to port " + std::to_string(port_) + "?)"
                                   : " (the sender stopped or the link is down)"));
    }
    s.changed.wait_for(lock, deadline - now);
  }
}

std::optional<io::Frame> RtpH264Receiver::take_latest(Duration max_wait) {
  Shared& s = *shared_;
  std::unique_lock lock(s.mutex);
  if (!s.latest && max_wait > Duration::zero()) {
    s.changed.wait_for(lock, max_wait, [&] { return s.latest.has_value() || s.ended || s.stop; });
  }
  if (!s.latest) return std::nullopt;
  std::optional<io::Frame> f = std::move(s.latest);
  s.latest.reset();
  ++s.stats.frames_delivered;
  return f;
}

Status RtpH264Receiver::health() const {
  const Shared& s = *shared_;
  std::lock_guard lock(s.mutex);
  if (s.ended && !s.stop) return make_error(ErrorCode::kIoError, params_.url + ": " + s.end_reason);
  const bool first = !s.stats.last_arrival.has_value();
  const double timeout_s = first ? params_.first_frame_timeout_s : params_.stall_timeout_s;
  const Timestamp since = first ? s.quiet_since : *s.stats.last_arrival;
  if (s.clock.now() - since >= from_seconds(timeout_s)) {
    return make_error(ErrorCode::kIoError, "no video on " + params_.url + " for " + seconds_text(timeout_s) + " s");
  }
  return ok_status();
}

RtpReceiverStats RtpH264Receiver::stats() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->stats;
}

const RtpReceiverParams& RtpH264Receiver::params() const { return params_; }
uint16_t RtpH264Receiver::port() const { return port_; }

std::optional<double> RtpH264Receiver::fps() const {
  if (params_.fps > 0) return params_.fps;
  return std::nullopt;
}

std::string RtpH264Receiver::describe() const { return "H.264 RTP stream on " + params_.url; }

}  // namespace skytrack::video

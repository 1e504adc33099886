#include "skytrack/video/rtp_sender.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
}

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>

#include "skytrack/core/params.hpp"
#include "skytrack/video/url.hpp"

namespace skytrack::video {
namespace {

std::string av_error_text(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}

constexpr AVRational kRtpTimeBase{1, 90000};  // RFC 6184: H.264 RTP clock

}  // namespace

struct RtpH264Sender::Impl {
  RtpSenderParams params;
  std::string target;  // rtp://HOST:PORT?pkt_size=N, what libavformat opens
  AVFormatContext* mux = nullptr;
  AVStream* stream = nullptr;
  AVCodecContext* enc = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  bool header_written = false;
  bool have_t0 = false;
  Timestamp t0;
  int64_t last_pts = -1;
  RtpSenderStats stats;

  // Makes frame->buf[0] one contiguous I420 buffer that only we hold (Y, then U, then V, each row exactly
  // its width), so that cv::cvtColor's COLOR_BGR2YUV_I420 output is the frame itself. The encoder
  // normally lets go of it once its packet is out; if it has not, a new buffer is taken.
  bool writable_frame() {
    if (frame->buf[0] != nullptr && av_buffer_is_writable(frame->buf[0]) != 0) return true;
    av_buffer_unref(&frame->buf[0]);
    const size_t w = static_cast<size_t>(params.width_px);
    const size_t h = static_cast<size_t>(params.height_px);
    frame->buf[0] = av_buffer_alloc(w * h * 3 / 2);
    if (frame->buf[0] == nullptr) return false;
    uint8_t* base = frame->buf[0]->data;
    frame->data[0] = base;
    frame->data[1] = base + w * h;
    frame->data[2] = base + w * h * 5 / 4;
    frame->linesize[0] = static_cast<int>(w);
    frame->linesize[1] = static_cast<int>(w / 2);
    frame->linesize[2] = static_cast<int>(w / 2);
    return true;
  }

  ~Impl() {
    if (header_written) {
      // Drain the encoder (nothing is buffered with zerolatency, but be exact) and write the trailer.
      if (enc != nullptr && avcodec_send_frame(enc, nullptr) >= 0) {
        while (avcodec_receive_packet(enc, packet) >= 0) {
          av_packet_rescale_ts(packet, enc->time_base, stream->time_base);
          packet->stream_index = 0;
          av_write_frame(mux, packet);
          av_packet_unref(packet);
        }
      }
      av_write_trailer(mux);
    }
    if (mux != nullptr) {
      if (mux->pb != nullptr) avio_closep(&mux->pb);
      avformat_free_context(mux);
    }
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&enc);
  }
};

RtpH264Sender::RtpH264Sender(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RtpH264Sender::~RtpH264Sender() = default;

Result<std::unique_ptr<RtpH264Sender>> RtpH264Sender::open(const RtpSenderParams& params) {
  // The one validating loader checks every range (a round trip through its YAML form).
  if (auto checked = load_params<RtpSenderParams>(dump_params(params), "RtpSenderParams"); !checked) return checked.error();
  if (params.width_px % 2 != 0 || params.height_px % 2 != 0) {
    return make_error(ErrorCode::kInvalidArgument,
                      "RtpSenderParams: " + std::to_string(params.width_px) + "x" + std::to_string(params.height_px) +
                          " has an odd side; H.264 4:2:0 needs an even width and height (frames are not padded: crop or resize by one pixel)");
  }
  auto url = parse_stream_url(params.url);
  if (!url) return url.error();
  if (url->host.empty()) {
    return make_error(ErrorCode::kInvalidArgument, "'" + params.url + "': a sender needs a destination host (udp://HOST:PORT)");
  }

  auto impl = std::make_unique<Impl>();
  impl->params = params;
  impl->target = "rtp://" + url->host + ":" + std::to_string(url->port) + "?pkt_size=" + std::to_string(params.packet_bytes);

  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (codec == nullptr) {
    return make_error(ErrorCode::kUnsupported,
                      "the libx264 H.264 encoder is not in this libavcodec (Debian's libavcodec59 has it; a build without "
                      "GPL parts does not)");
  }

  int r = avformat_alloc_output_context2(&impl->mux, nullptr, "rtp", impl->target.c_str());
  if (r < 0 || impl->mux == nullptr) {
    return make_error(ErrorCode::kUnsupported, "libavformat has no RTP muxer: " + av_error_text(r));
  }
  impl->stream = avformat_new_stream(impl->mux, nullptr);
  impl->enc = avcodec_alloc_context3(codec);
  impl->frame = av_frame_alloc();
  impl->packet = av_packet_alloc();
  if (impl->stream == nullptr || impl->enc == nullptr || impl->frame == nullptr || impl->packet == nullptr) {
    return make_error(ErrorCode::kInternal, "out of memory while setting up the H.264 sender");
  }

  AVCodecContext* enc = impl->enc;
  enc->width = params.width_px;
  enc->height = params.height_px;
  enc->pix_fmt = AV_PIX_FMT_YUV420P;
  enc->time_base = kRtpTimeBase;
  enc->framerate = av_d2q(params.fps, 100000);
  enc->gop_size = params.gop_frames;
  enc->max_b_frames = 0;
  enc->bit_rate = static_cast<int64_t>(params.bitrate_kbit_s) * 1000;
  enc->rc_max_rate = enc->bit_rate;
  enc->rc_buffer_size = static_cast<int>(enc->bit_rate / std::max(1.0, params.fps) * 2);  // ~2 frames of VBV: no bursts
  enc->thread_count = params.threads;
  // SPS/PPS in the extradata too, so that the SDP carries sprop-parameter-sets for FFmpeg-style receivers.
  enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;

  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "preset", params.preset.c_str(), 0);
  av_dict_set(&opts, "tune", params.tune.c_str(), 0);
  // In-band SPS/PPS before every keyframe (a late receiver starts at the next one); no scene-cut
  // keyframes, so keyframes come exactly every gop_frames.
  av_dict_set(&opts, "x264-params", "repeat-headers=1:scenecut=0", 0);
  r = avcodec_open2(enc, codec, &opts);
  const bool unused_options = av_dict_count(opts) > 0;
  std::string unused;
  for (const AVDictionaryEntry* e = nullptr; (e = av_dict_get(opts, "", e, AV_DICT_IGNORE_SUFFIX)) != nullptr;) {
    unused += std::string(unused.empty() ? "" : ", ") + e->key + "=" + e->value;
  }
  av_dict_free(&opts);
  if (r < 0) {
    return make_error(ErrorCode::kInvalidArgument, "libx264 would not open with preset '" + params.preset + "', tune '" +
                                                       params.tune + "' at " + std::to_string(params.width_px) + "x" +
                                                       std::to_string(params.height_px) + ": " + av_error_text(r));
  }
  if (unused_options) return make_error(ErrorCode::kInternal, "libx264 ignored the options " + unused);

  r = avcodec_parameters_from_context(impl->stream->codecpar, enc);
  if (r < 0) return make_error(ErrorCode::kInternal, "codec parameters: " + av_error_text(r));
  impl->stream->time_base = kRtpTimeBase;
  impl->stream->avg_frame_rate = enc->framerate;

  r = avio_open2(&impl->mux->pb, impl->target.c_str(), AVIO_FLAG_WRITE, nullptr, nullptr);
  if (r < 0) {
    return make_error(ErrorCode::kIoError, "'" + params.url + "': cannot open the UDP socket: " + av_error_text(r));
  }
  AVDictionary* mux_opts = nullptr;
  av_dict_set_int(&mux_opts, "payload_type", params.payload_type, 0);
  r = avformat_write_header(impl->mux, &mux_opts);
  av_dict_free(&mux_opts);
  if (r < 0) return make_error(ErrorCode::kIoError, "'" + params.url + "': RTP muxer: " + av_error_text(r));
  impl->header_written = true;

  impl->frame->format = AV_PIX_FMT_YUV420P;
  impl->frame->width = params.width_px;
  impl->frame->height = params.height_px;
  if (!impl->writable_frame()) return make_error(ErrorCode::kInternal, "out of memory for the frame buffer");

  auto sender = std::unique_ptr<RtpH264Sender>(new RtpH264Sender(std::move(impl)));
  if (!params.sdp_path.empty()) {
    std::ofstream f(params.sdp_path, std::ios::binary | std::ios::trunc);
    f << sender->sdp();
    f.close();
    if (!f) return make_error(ErrorCode::kIoError, params.sdp_path + ": cannot write the SDP file");
  }
  return sender;
}

Status RtpH264Sender::send(const cv::Mat& image, Timestamp t) {
  Impl& s = *impl_;
  const Stopwatch whole;
  const int w = s.params.width_px;
  const int h = s.params.height_px;
  if (image.cols != w || image.rows != h || image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1)) {
    return make_error(ErrorCode::kInvalidArgument,
                      "RtpH264Sender::send: expected an 8-bit BGR or grey image of " + std::to_string(w) + "x" + std::to_string(h) +
                          ", got " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " with " +
                          std::to_string(image.channels()) + " channels of depth " + std::to_string(image.depth()));
  }
  if (!s.have_t0) {
    s.t0 = t;
    s.have_t0 = true;
  }
  const int64_t pts = av_rescale_q((t - s.t0).count(), AVRational{1, 1000000000}, kRtpTimeBase);
  if (pts <= s.last_pts) {
    return make_error(ErrorCode::kInvalidArgument,
                      "RtpH264Sender::send: frame time " + std::to_string(t.seconds()) +
                          " s is not after the previous frame's (at the 90 kHz RTP clock)");
  }

  const Stopwatch encode;
  if (!s.writable_frame()) return make_error(ErrorCode::kInternal, "out of memory for the frame buffer");
  // BGR -> YUV 4:2:0 (BT.601, limited range: what x264 signals by default and decoders assume) with
  // OpenCV's cvtColor, written straight into the frame's one contiguous buffer; 2x faster than swscale's
  // BGR24 -> YUV420P at 1280x720 (1.0 vs 2.3 ms, this machine, loaded).
  cv::Mat planes(h * 3 / 2, w, CV_8UC1, s.frame->data[0]);
  if (image.channels() == 3) {
    cv::cvtColor(image, planes, cv::COLOR_BGR2YUV_I420);
  } else {
    image.copyTo(planes.rowRange(0, h));
    planes.rowRange(h, h * 3 / 2).setTo(cv::Scalar::all(128));
  }
  SKYTRACK_CHECK(planes.data == s.frame->data[0], "cv::cvtColor reallocated the frame buffer it was given");
  s.frame->pts = pts;
  int r = avcodec_send_frame(s.enc, s.frame);
  if (r < 0) return make_error(ErrorCode::kIoError, "libx264: encoding failed: " + av_error_text(r));
  s.last_pts = pts;

  // Receive the packets (one per frame with zerolatency), timing the encoder alone, then send them.
  std::vector<AVPacket*> out;
  for (;;) {
    AVPacket* p = av_packet_alloc();
    r = avcodec_receive_packet(s.enc, p);
    if (r < 0) {
      av_packet_free(&p);
      break;
    }
    out.push_back(p);
  }
  const Duration encode_wall = encode.elapsed();
  Status status = ok_status();
  if (r != AVERROR(EAGAIN) && r != AVERROR_EOF) status = make_error(ErrorCode::kIoError, "libx264: encoding failed: " + av_error_text(r));
  for (AVPacket* p : out) {
    if (status) {
      s.stats.encoded_bytes += p->size;
      av_packet_rescale_ts(p, s.enc->time_base, s.stream->time_base);
      p->stream_index = 0;
      const int wr = av_write_frame(s.mux, p);
      if (wr < 0) status = make_error(ErrorCode::kIoError, "'" + s.params.url + "': sending RTP failed: " + av_error_text(wr));
    }
    av_packet_free(&p);
  }
  if (!status) return status;
  s.stats.frames_sent += 1;
  s.stats.encode_wall += encode_wall;
  s.stats.encode_wall_max = std::max(s.stats.encode_wall_max, encode_wall);
  s.stats.send_wall += whole.elapsed();
  return ok_status();
}

std::string RtpH264Sender::sdp() const {
  char buf[4096] = {0};
  AVFormatContext* ctx[1] = {impl_->mux};
  if (av_sdp_create(ctx, 1, buf, sizeof(buf)) < 0) return {};
  return buf;
}

const RtpSenderStats& RtpH264Sender::stats() const { return impl_->stats; }
const RtpSenderParams& RtpH264Sender::params() const { return impl_->params; }

}  // namespace skytrack::video

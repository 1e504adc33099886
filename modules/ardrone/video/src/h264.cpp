#include "skytrack/ardrone/h264.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libswscale/swscale.h>
}

namespace skytrack::ardrone {

struct H264Decoder::Impl {
  AVCodecContext* ctx = nullptr;
  AVPacket* packet = nullptr;
  AVFrame* frame = nullptr;
  SwsContext* sws = nullptr;
  ~Impl() {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&ctx);
  }
};

Result<std::unique_ptr<H264Decoder>> H264Decoder::create(const H264DecoderParams& params) {
  if (params.silence_libav_log) av_log_set_level(AV_LOG_FATAL);
  const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
  if (codec == nullptr) return make_error(ErrorCode::kUnsupported, "this libavcodec has no H.264 decoder");
  auto impl = std::make_unique<Impl>();
  impl->ctx = avcodec_alloc_context3(codec);
  impl->packet = av_packet_alloc();
  impl->frame = av_frame_alloc();
  if (impl->ctx == nullptr || impl->packet == nullptr || impl->frame == nullptr)
    return make_error(ErrorCode::kInternal, "libavcodec could not allocate the H.264 decoder");
  impl->ctx->thread_count = 1;  // one frame in, one picture out: no frame-threading delay
  impl->ctx->flags |= AV_CODEC_FLAG_LOW_DELAY;
  if (avcodec_open2(impl->ctx, codec, nullptr) < 0) return make_error(ErrorCode::kInternal, "avcodec_open2 failed for H.264");
  return std::unique_ptr<H264Decoder>(new H264Decoder(std::move(impl)));
}

H264Decoder::H264Decoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
H264Decoder::~H264Decoder() = default;

std::optional<DecodedFrame> H264Decoder::decode(const PaveFrame& in) {
  ++stats_.frames_in;
  if (in.header.video_codec != kPaveCodecH264) {
    ++stats_.not_h264;
    return std::nullopt;
  }
  if (!seen_idr_) {
    if (in.header.frame_type != static_cast<uint8_t>(PaveFrameType::kIdr)) {
      ++stats_.skipped_before_idr;
      return std::nullopt;
    }
    seen_idr_ = true;
  }
  // libavcodec wants AV_INPUT_BUFFER_PADDING_SIZE zero bytes after the data.
  std::vector<uint8_t> data(in.payload.size() + AV_INPUT_BUFFER_PADDING_SIZE, 0);
  std::copy(in.payload.begin(), in.payload.end(), data.begin());
  AVPacket* pkt = impl_->packet;
  pkt->data = data.data();
  pkt->size = static_cast<int>(in.payload.size());
  const int sent = avcodec_send_packet(impl_->ctx, pkt);
  pkt->data = nullptr;
  pkt->size = 0;
  if (sent < 0) {
    ++stats_.rejected;
    return std::nullopt;
  }
  std::optional<DecodedFrame> out;
  while (avcodec_receive_frame(impl_->ctx, impl_->frame) == 0) {
    AVFrame* f = impl_->frame;
    if (f->width <= 0 || f->height <= 0) continue;
    impl_->sws = sws_getCachedContext(impl_->sws, f->width, f->height, static_cast<AVPixelFormat>(f->format), f->width,
                                      f->height, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr);
    if (impl_->sws == nullptr) {
      ++stats_.rejected;
      continue;
    }
    DecodedFrame d;
    d.bgr.create(f->height, f->width, CV_8UC3);
    uint8_t* dst[4] = {d.bgr.data, nullptr, nullptr, nullptr};
    int dst_stride[4] = {static_cast<int>(d.bgr.step[0]), 0, 0, 0};
    sws_scale(impl_->sws, f->data, f->linesize, 0, f->height, dst, dst_stride);
    d.frame_number = in.header.frame_number;
    d.timestamp_ms = in.header.timestamp_ms;
    ++stats_.decoded;
    out = std::move(d);
  }
  return out;
}

}  // namespace skytrack::ardrone

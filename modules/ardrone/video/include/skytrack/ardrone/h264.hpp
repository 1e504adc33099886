#pragma once
// H.264 decoding of the AR.Drone 2.0's PaVE frames with FFmpeg's libavcodec (Debian's libavcodec-dev),
// to BGR images at the stream's display size (libavcodec applies the SPS cropping: 640x368 encoded,
// 640x360 shown). Frames before the first IDR frame (PaVE frame_type 1) are skipped and counted, since
// a P-frame without its reference decodes to garbage; a frame the codec rejects is counted and the
// decoder goes on with the next.

#include <cstdint>
#include <memory>
#include <optional>

#include <opencv2/core.hpp>

#include "skytrack/ardrone/pave.hpp"
#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

struct DecodedFrame {
  cv::Mat bgr;                 // CV_8UC3
  uint32_t frame_number = 0;   // PaVE frame_number of the access unit
  uint32_t timestamp_ms = 0;   // PaVE timestamp
};

struct H264DecoderStats {
  uint64_t frames_in = 0;
  uint64_t decoded = 0;
  uint64_t skipped_before_idr = 0;
  uint64_t rejected = 0;       // the codec returned an error for the access unit
  uint64_t not_h264 = 0;       // PaVE video_codec other than H.264
};

struct H264DecoderParams {
  // libavcodec prints every damaged slice to stderr; library code must not print, so create() lowers
  // libav's log level to AV_LOG_FATAL. That level is process-wide (FFmpeg has no per-decoder level):
  // false leaves it as it is.
  bool silence_libav_log = true;
  template <class V>
  void visit(V& v) {
    v.field("silence_libav_log", silence_libav_log);
  }
};

class H264Decoder {
 public:
  // Errors: this libavcodec has no H.264 decoder.
  static Result<std::unique_ptr<H264Decoder>> create(const H264DecoderParams& params = {});
  ~H264Decoder();
  H264Decoder(const H264Decoder&) = delete;
  H264Decoder& operator=(const H264Decoder&) = delete;

  // The picture this access unit completes (none while the codec buffers or skips).
  std::optional<DecodedFrame> decode(const PaveFrame& frame);
  [[nodiscard]] const H264DecoderStats& stats() const { return stats_; }

 private:
  struct Impl;
  explicit H264Decoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  H264DecoderStats stats_;
  bool seen_idr_ = false;
};

}  // namespace skytrack::ardrone

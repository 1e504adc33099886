#pragma once
// PaVE (Parrot Video Encapsulation) framing of the AR.Drone 2.0's video stream (TCP 5555): each H.264
// frame is preceded by a little-endian header (SDK 2.0, ARDroneLib/Soft/Common/video_encapsulation.h,
// parrot_video_encapsulation_t). Pure code: a stream reader (bytes in, frames out) and a header encoder.
//
//   off size field
//    0   4   signature "PaVE"
//    4   1   version
//    5   1   video_codec (4 = H.264 / MPEG-4 AVC)
//    6   2   header_size (bytes; 64 in SDK 2.0, 68 or more in later firmware: the reader skips the rest)
//    8   4   payload_size (bytes of the frame after the header)
//   12   2   encoded_stream_width, 14 2 encoded_stream_height (px)
//   16   2   display_width, 18 2 display_height (px)
//   20   4   frame_number
//   24   4   timestamp (ms)
//   28   1   total_chunks, 29 1 chunk_index
//   30   1   frame_type (1 IDR, 2 I, 3 P, 4 headers)
//   31   1   control (0 data, 1 advertisement, 2 last frame in stream)
//   32   4   stream_byte_position_lw, 36 4 stream_byte_position_uw
//   40   2   stream_id
//   42   1   total_slices, 43 1 slice_index
//   44   1   header1_size, 45 1 header2_size (SPS/PPS sizes in an IDR frame)
//   46   2   reserved
//   48   4   advertised_size
//   52  12   reserved (64 bytes in all)

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::ardrone {

inline constexpr uint16_t kVideoPort = 5555;
inline constexpr std::array<uint8_t, 4> kPaveSignature = {'P', 'a', 'V', 'E'};
inline constexpr std::size_t kPaveMinHeaderBytes = 64;
inline constexpr uint8_t kPaveCodecH264 = 4;

enum class PaveFrameType : uint8_t { kUnknown = 0, kIdr = 1, kI = 2, kP = 3, kHeaders = 4 };

struct PaveHeader {
  uint8_t version = 2;
  uint8_t video_codec = kPaveCodecH264;
  uint16_t header_size = kPaveMinHeaderBytes;  // bytes
  uint32_t payload_size = 0;                   // bytes
  uint16_t encoded_width_px = 0;
  uint16_t encoded_height_px = 0;
  uint16_t display_width_px = 0;
  uint16_t display_height_px = 0;
  uint32_t frame_number = 0;
  uint32_t timestamp_ms = 0;
  uint8_t total_chunks = 1;
  uint8_t chunk_index = 0;
  uint8_t frame_type = 0;                      // PaveFrameType
  uint8_t control = 0;
  uint32_t stream_byte_position_lw = 0;
  uint32_t stream_byte_position_uw = 0;
  uint16_t stream_id = 0;
  uint8_t total_slices = 1;
  uint8_t slice_index = 0;
  uint8_t header1_size = 0;
  uint8_t header2_size = 0;
  uint32_t advertised_size = 0;

  friend bool operator==(const PaveHeader&, const PaveHeader&) = default;
};

// header_size bytes (at least 64; bytes past 64 are zero). Error when header_size < 64.
Result<std::vector<uint8_t>> encode_pave_header(const PaveHeader& header);

// The header's fields from at least 64 bytes starting with the signature; nullopt otherwise.
std::optional<PaveHeader> decode_pave_header(std::span<const uint8_t> bytes);

struct PaveFrame {
  PaveHeader header;
  std::vector<uint8_t> payload;  // the H.264 access unit
};

struct PaveParams {
  int32_t max_payload_bytes = 1 << 20;  // bytes: a larger payload_size is taken as a corrupt header (a 720p I-frame is ~100 kB)
  int32_t max_header_bytes = 1024;      // bytes: a larger header_size is taken as a corrupt header (SDK firmware: 64-76)

  template <class V>
  void visit(V& v) {
    v.field("max_payload_bytes", max_payload_bytes, 1024, 64 << 20);
    v.field("max_header_bytes", max_header_bytes, 64, 65535);
  }
};

struct PaveStats {
  uint64_t frames = 0;
  uint64_t bytes_in = 0;
  uint64_t bytes_skipped = 0;   // garbage before a signature or inside a rejected header
  uint64_t resyncs = 0;         // times the reader had to scan for the next signature
  uint64_t bad_headers = 0;     // a signature whose header_size or payload_size is out of range
};

// Reads frames from a TCP byte stream fed in any pieces. After garbage it scans for the next "PaVE"
// signature; a header with an impossible size is skipped (one byte past its signature) and the scan
// goes on. It buffers at most one header and one payload (max_header_bytes + max_payload_bytes).
class PaveReader {
 public:
  explicit PaveReader(PaveParams params = {}) : params_(params) {}

  // Appends every frame completed by these bytes to `out`; returns how many.
  std::size_t feed(std::span<const uint8_t> bytes, std::vector<PaveFrame>& out);

  [[nodiscard]] const PaveStats& stats() const { return stats_; }
  [[nodiscard]] std::size_t buffered_bytes() const { return buffer_.size() - start_; }

 private:
  void compact();
  PaveParams params_;
  PaveStats stats_;
  std::vector<uint8_t> buffer_;
  std::size_t start_ = 0;  // first unread byte of buffer_
  bool in_sync_ = true;    // false after garbage until the next signature (counts resyncs once per gap)
};

}  // namespace skytrack::ardrone

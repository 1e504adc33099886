#include "skytrack/ardrone/pave.hpp"

#include <algorithm>

namespace skytrack::ardrone {

namespace {

uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
void set_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void set_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

bool is_signature(const uint8_t* p) { return std::equal(kPaveSignature.begin(), kPaveSignature.end(), p); }

}  // namespace

Result<std::vector<uint8_t>> encode_pave_header(const PaveHeader& h) {
  if (h.header_size < kPaveMinHeaderBytes)
    return make_error(ErrorCode::kInvalidArgument, "PaVE header_size " + std::to_string(h.header_size) + " is under the 64-byte header");
  std::vector<uint8_t> out(h.header_size, 0);
  uint8_t* p = out.data();
  std::copy(kPaveSignature.begin(), kPaveSignature.end(), p);
  p[4] = h.version;
  p[5] = h.video_codec;
  set_u16(p + 6, h.header_size);
  set_u32(p + 8, h.payload_size);
  set_u16(p + 12, h.encoded_width_px);
  set_u16(p + 14, h.encoded_height_px);
  set_u16(p + 16, h.display_width_px);
  set_u16(p + 18, h.display_height_px);
  set_u32(p + 20, h.frame_number);
  set_u32(p + 24, h.timestamp_ms);
  p[28] = h.total_chunks;
  p[29] = h.chunk_index;
  p[30] = h.frame_type;
  p[31] = h.control;
  set_u32(p + 32, h.stream_byte_position_lw);
  set_u32(p + 36, h.stream_byte_position_uw);
  set_u16(p + 40, h.stream_id);
  p[42] = h.total_slices;
  p[43] = h.slice_index;
  p[44] = h.header1_size;
  p[45] = h.header2_size;
  set_u32(p + 48, h.advertised_size);
  return out;
}

std::optional<PaveHeader> decode_pave_header(std::span<const uint8_t> bytes) {
  if (bytes.size() < kPaveMinHeaderBytes || !is_signature(bytes.data())) return std::nullopt;
  const uint8_t* p = bytes.data();
  PaveHeader h;
  h.version = p[4];
  h.video_codec = p[5];
  h.header_size = get_u16(p + 6);
  h.payload_size = get_u32(p + 8);
  h.encoded_width_px = get_u16(p + 12);
  h.encoded_height_px = get_u16(p + 14);
  h.display_width_px = get_u16(p + 16);
  h.display_height_px = get_u16(p + 18);
  h.frame_number = get_u32(p + 20);
  h.timestamp_ms = get_u32(p + 24);
  h.total_chunks = p[28];
  h.chunk_index = p[29];
  h.frame_type = p[30];
  h.control = p[31];
  h.stream_byte_position_lw = get_u32(p + 32);
  h.stream_byte_position_uw = get_u32(p + 36);
  h.stream_id = get_u16(p + 40);
  h.total_slices = p[42];
  h.slice_index = p[43];
  h.header1_size = p[44];
  h.header2_size = p[45];
  h.advertised_size = get_u32(p + 48);
  return h;
}

void PaveReader::compact() {
  if (start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  } else if (start_ > 65536 && start_ * 2 > buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
}

std::size_t PaveReader::feed(std::span<const uint8_t> bytes, std::vector<PaveFrame>& out) {
  stats_.bytes_in += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::size_t frames = 0;
  while (true) {
    const std::size_t avail = buffer_.size() - start_;
    if (avail < kPaveSignature.size()) break;
    const uint8_t* p = buffer_.data() + start_;
    if (!is_signature(p)) {
      // Garbage: skip to the next signature, or keep only the last 3 bytes (a signature's beginning).
      if (in_sync_) {
        ++stats_.resyncs;
        in_sync_ = false;
      }
      const uint8_t* end = p + avail;
      const uint8_t* found = std::search(p + 1, end, kPaveSignature.begin(), kPaveSignature.end());
      std::size_t skip = 0;
      if (found == end) {
        skip = avail - (kPaveSignature.size() - 1);
      } else {
        skip = static_cast<std::size_t>(found - p);
      }
      stats_.bytes_skipped += skip;
      start_ += skip;
      if (found == end) break;
      continue;
    }
    if (avail < kPaveMinHeaderBytes) break;
    const uint16_t header_size = get_u16(p + 6);
    const uint32_t payload_size = get_u32(p + 8);
    if (header_size < kPaveMinHeaderBytes || header_size > params_.max_header_bytes ||
        payload_size > static_cast<uint32_t>(params_.max_payload_bytes)) {
      ++stats_.bad_headers;
      if (in_sync_) {
        ++stats_.resyncs;
        in_sync_ = false;
      }
      ++stats_.bytes_skipped;
      ++start_;  // past this false signature; the scan above finds the next
      continue;
    }
    const std::size_t total = static_cast<std::size_t>(header_size) + payload_size;
    if (avail < total) break;
    PaveFrame frame;
    frame.header = *decode_pave_header(std::span(p, avail));
    frame.payload.assign(p + header_size, p + total);
    out.push_back(std::move(frame));
    ++frames;
    ++stats_.frames;
    in_sync_ = true;
    start_ += total;
  }
  compact();
  return frames;
}

}  // namespace skytrack::ardrone

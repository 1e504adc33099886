// PaVE framing: header round trip, frames found in any chunking, resynchronisation after garbage,
// impossible headers skipped, bounded buffering; a bounded mutation test over the reader.
#include <gtest/gtest.h>

#include <random>

#include "skytrack/ardrone/pave.hpp"

namespace skytrack::ardrone {
namespace {

PaveHeader header(uint32_t frame, uint32_t payload, uint16_t header_size = 64) {
  PaveHeader h;
  h.header_size = header_size;
  h.payload_size = payload;
  h.encoded_width_px = 640;
  h.encoded_height_px = 368;
  h.display_width_px = 640;
  h.display_height_px = 360;
  h.frame_number = frame;
  h.timestamp_ms = 1000 + 33 * frame;
  h.frame_type = static_cast<uint8_t>(frame % 30 == 0 ? PaveFrameType::kIdr : PaveFrameType::kP);
  h.stream_byte_position_lw = frame * 1000;
  h.header1_size = 14;
  h.header2_size = 4;
  h.advertised_size = payload;
  return h;
}

std::vector<uint8_t> stream(int frames, std::vector<PaveHeader>* headers = nullptr) {
  std::vector<uint8_t> out;
  for (int i = 0; i < frames; ++i) {
    const PaveHeader h = header(static_cast<uint32_t>(i), 100 + static_cast<uint32_t>(i) * 37, i % 2 == 0 ? 64 : 68);
    if (headers != nullptr) headers->push_back(h);
    auto bytes = encode_pave_header(h);
    out.insert(out.end(), bytes->begin(), bytes->end());
    for (uint32_t k = 0; k < h.payload_size; ++k) out.push_back(static_cast<uint8_t>(k * 7 + static_cast<uint32_t>(i)));
  }
  return out;
}

TEST(Pave, HeaderRoundTripAndLayout) {
  const PaveHeader h = header(7, 1234, 68);
  Result<std::vector<uint8_t>> bytes = encode_pave_header(h);
  ASSERT_TRUE(bytes.ok());
  ASSERT_EQ(bytes->size(), 68u);
  EXPECT_EQ(std::string(bytes->begin(), bytes->begin() + 4), "PaVE");
  EXPECT_EQ((*bytes)[6], 68);
  EXPECT_EQ((*bytes)[8] | ((*bytes)[9] << 8), 1234);
  EXPECT_EQ((*bytes)[20], 7);
  const std::optional<PaveHeader> back = decode_pave_header(*bytes);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, h);
  PaveHeader bad = h;
  bad.header_size = 10;
  EXPECT_FALSE(encode_pave_header(bad).ok());
}

TEST(Pave, FramesInAnyChunking) {
  std::vector<PaveHeader> headers;
  const std::vector<uint8_t> s = stream(20, &headers);
  for (std::size_t chunk : {std::size_t{1}, std::size_t{3}, std::size_t{64}, std::size_t{1000}, s.size()}) {
    PaveReader reader;
    std::vector<PaveFrame> frames;
    for (std::size_t i = 0; i < s.size(); i += chunk) reader.feed(std::span(s).subspan(i, std::min(chunk, s.size() - i)), frames);
    ASSERT_EQ(frames.size(), 20u) << chunk;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].header, headers[i]);
      EXPECT_EQ(frames[i].payload.size(), headers[i].payload_size);
      EXPECT_EQ(frames[i].payload[1], static_cast<uint8_t>(7 + i));
    }
    EXPECT_EQ(reader.stats().bytes_skipped, 0u);
    EXPECT_EQ(reader.stats().resyncs, 0u);
    EXPECT_EQ(reader.buffered_bytes(), 0u);
  }
}

TEST(Pave, ResynchronisesAfterGarbageAndImpossibleHeaders) {
  std::vector<uint8_t> s = {'x', 'P', 'a', 'V'};  // garbage incl. a partial signature
  const std::vector<uint8_t> a = stream(3);
  s.insert(s.end(), a.begin(), a.end());
  // A false signature whose payload_size is huge, then garbage, then more frames.
  PaveHeader huge = header(99, 0x7FFFFFFF);
  auto hb = encode_pave_header(huge);
  s.insert(s.end(), hb->begin(), hb->end());
  for (int i = 0; i < 500; ++i) s.push_back(static_cast<uint8_t>(i * 13));
  s.insert(s.end(), a.begin(), a.end());
  PaveReader reader;
  std::vector<PaveFrame> frames;
  for (std::size_t i = 0; i < s.size(); i += 5) reader.feed(std::span(s).subspan(i, std::min<std::size_t>(5, s.size() - i)), frames);
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(frames[3].header.frame_number, 0u);
  EXPECT_EQ(reader.stats().bad_headers, 1u);
  EXPECT_EQ(reader.stats().resyncs, 2u);
  EXPECT_EQ(reader.stats().bytes_skipped, 4u + 64u + 500u);
}

TEST(Pave, BufferStaysBoundedOnEndlessGarbage) {
  PaveReader reader;
  std::vector<PaveFrame> frames;
  std::vector<uint8_t> junk(4096);
  std::mt19937 rng(14);
  for (int i = 0; i < 200; ++i) {
    for (auto& b : junk) b = static_cast<uint8_t>(rng() % 0x50);  // never 'P' (0x50), so no signature
    reader.feed(junk, frames);
    EXPECT_LE(reader.buffered_bytes(), 3u);
  }
  EXPECT_TRUE(frames.empty());
}

TEST(Pave, BoundedMutationNeverCrashes) {
  std::mt19937 rng(14);
  const std::vector<uint8_t> good = stream(6);
  for (int i = 0; i < 3000; ++i) {
    std::vector<uint8_t> s = good;
    const int edits = 1 + static_cast<int>(rng() % 8);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[at] = static_cast<uint8_t>(rng()); break;
        case 1: s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), static_cast<uint8_t>(rng())); break;
        default: s.erase(s.begin() + static_cast<std::ptrdiff_t>(at)); break;
      }
    }
    PaveParams params;
    params.max_payload_bytes = 4096;
    PaveReader reader(params);
    std::vector<PaveFrame> frames;
    const std::size_t chunk = 1 + rng() % 200;
    for (std::size_t k = 0; k < s.size(); k += chunk) reader.feed(std::span(s).subspan(k, std::min(chunk, s.size() - k)), frames);
    for (const PaveFrame& f : frames) {
      EXPECT_EQ(f.payload.size(), f.header.payload_size);
      EXPECT_LE(f.payload.size(), 4096u);
    }
    EXPECT_LE(reader.buffered_bytes(), 1024u + 4096u);
    EXPECT_EQ(reader.stats().bytes_in, s.size());
  }
}

}  // namespace
}  // namespace skytrack::ardrone

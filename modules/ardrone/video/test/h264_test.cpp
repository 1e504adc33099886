// The H.264 decoder on the real captures of npm ar-drone 0.3.3 (read from its installed package, not
// copied into the tree; skipped without it), against OpenCV's FFmpeg video reader decoding the same
// elementary stream (the payloads from the first IDR frame on, written to a .h264 file); and garbage
// that must not crash it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "skytrack/ardrone/h264.hpp"
#include "skytrack/ardrone/pave.hpp"

namespace skytrack::ardrone {
namespace {

namespace fs = std::filesystem;
const fs::path kFixtures = fs::path(SKYTRACK_SOURCE_DIR) / "modules/ardrone/test/peer/node_modules/ar-drone/test/fixtures";

std::vector<PaveFrame> read_frames(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  PaveReader reader;
  std::vector<PaveFrame> frames;
  reader.feed(bytes, frames);
  return frames;
}

void check_capture(const std::string& name, std::size_t expect_skipped, std::size_t expect_decoded) {
  if (!fs::exists(kFixtures / name))
    GTEST_SKIP() << "npm ar-drone 0.3.3 is not installed (scripts/install-peers.sh); its capture " << name << " is needed";
  const std::vector<PaveFrame> frames = read_frames(kFixtures / name);
  auto decoder = H264Decoder::create();
  ASSERT_TRUE(decoder.ok()) << decoder.error().describe();
  std::vector<DecodedFrame> ours;
  std::vector<uint8_t> elementary;
  for (const PaveFrame& f : frames) {
    if (auto d = decoder.value()->decode(f)) ours.push_back(std::move(*d));
    if (decoder.value()->stats().frames_in > decoder.value()->stats().skipped_before_idr)
      elementary.insert(elementary.end(), f.payload.begin(), f.payload.end());
  }
  const H264DecoderStats& s = decoder.value()->stats();
  EXPECT_EQ(s.skipped_before_idr, expect_skipped);
  EXPECT_EQ(s.rejected, 0u);
  ASSERT_EQ(ours.size(), expect_decoded);
  for (const DecodedFrame& d : ours) {
    EXPECT_EQ(d.bgr.cols, 640);
    EXPECT_EQ(d.bgr.rows, 360);  // the PaVE display size: the SPS crops 368 to 360
    cv::Scalar mean, stddev;
    cv::meanStdDev(d.bgr, mean, stddev);
    EXPECT_GT(stddev[0], 5.0);  // a picture, not a flat grey frame
  }
  // The oracle: OpenCV's FFmpeg reader on the same elementary stream.
  const fs::path h264 = fs::temp_directory_path() / ("skytrack_ardrone_" + std::to_string(::getpid()) + ".h264");
  std::ofstream(h264, std::ios::binary).write(reinterpret_cast<const char*>(elementary.data()), static_cast<std::streamsize>(elementary.size()));
  cv::VideoCapture cap(h264.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) {
    fs::remove(h264);
    GTEST_SKIP() << "OpenCV has no FFmpeg reader here; the decode itself was checked above";
  }
  std::size_t k = 0;
  double worst_mean = 0.0;
  for (cv::Mat img; cap.read(img); ++k) {
    ASSERT_LT(k, ours.size());
    ASSERT_EQ(img.size(), ours[k].bgr.size());
    cv::Mat diff;
    cv::absdiff(img, ours[k].bgr, diff);
    const cv::Scalar m = cv::mean(diff);
    worst_mean = std::max(worst_mean, (m[0] + m[1] + m[2]) / 3.0);
  }
  fs::remove(h264);
  EXPECT_EQ(k, ours.size());
  // Both decode with libavcodec; only the YUV-to-BGR conversion's interpolation may differ.
  EXPECT_LT(worst_mean, 2.0);
  std::cout << name << ": " << ours.size() << " frames decoded, " << s.skipped_before_idr
            << " P-frames before the first IDR skipped; worst mean |ours - OpenCV| = " << worst_mean << " levels\n";
}

TEST(H264Decoder, PaveCaptureDecodesAsOpenCvDoes) { check_capture("pave.bin", 3, 17); }
TEST(H264Decoder, Pave68CaptureDecodesAsOpenCvDoes) { check_capture("pave-68.bin", 0, 5); }

TEST(H264Decoder, GarbagePayloadsNeverCrash) {
  auto decoder = H264Decoder::create();
  ASSERT_TRUE(decoder.ok());
  std::mt19937 rng(14);
  for (int i = 0; i < 200; ++i) {
    PaveFrame f;
    f.header.frame_type = static_cast<uint8_t>(i == 0 ? PaveFrameType::kIdr : PaveFrameType::kP);
    f.payload.resize(rng() % 4000);
    for (auto& b : f.payload) b = static_cast<uint8_t>(rng());
    if (i % 3 == 0 && f.payload.size() > 5) {  // a start code and a NAL header to reach the parser
      f.payload[0] = f.payload[1] = f.payload[2] = 0;
      f.payload[3] = 1;
      f.payload[4] = static_cast<uint8_t>(i % 2 == 0 ? 0x65 : 0x41);
    }
    (void)decoder.value()->decode(f);
  }
  PaveFrame other;
  other.header.video_codec = 3;  // MPEG-4 visual
  EXPECT_FALSE(decoder.value()->decode(other).has_value());
  EXPECT_EQ(decoder.value()->stats().not_h264, 1u);
  EXPECT_EQ(decoder.value()->stats().frames_in, 201u);
}

}  // namespace
}  // namespace skytrack::ardrone

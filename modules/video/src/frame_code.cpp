#include "skytrack/video/frame_code.hpp"

#include <algorithm>

namespace skytrack::video {
namespace {

constexpr int kBits = 32;

int cell_px(const cv::Mat& image) { return std::max(4, image.cols / 40); }

bool usable(const cv::Mat& image) {
  return !image.empty() && image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3) &&
         image.cols >= kBits * cell_px(image) && image.rows >= cell_px(image);
}

// 24 value bits then an 8-bit check that no all-black or all-white strip passes.
uint32_t with_check(uint32_t number) {
  const uint32_t v = number & 0xFFFFFFu;
  const uint32_t check = ((v ^ (v >> 8) ^ (v >> 16)) & 0xFFu) ^ 0xA5u;
  return (v << 8) | check;
}

}  // namespace

bool draw_frame_code(cv::Mat& image, uint32_t number) {
  if (!usable(image)) return false;
  const int c = cell_px(image);
  const uint32_t word = with_check(number);
  for (int i = 0; i < kBits; ++i) {
    const bool one = ((word >> (kBits - 1 - i)) & 1u) != 0;
    image(cv::Rect(i * c, 0, c, c)).setTo(cv::Scalar::all(one ? 255 : 0));
  }
  return true;
}

std::optional<uint32_t> read_frame_code(const cv::Mat& image) {
  if (!usable(image)) return std::nullopt;
  const int c = cell_px(image);
  const int m = std::max(1, c / 4);  // read the cell's inner part, away from coding ringing at its edges
  uint32_t word = 0;
  for (int i = 0; i < kBits; ++i) {
    const cv::Scalar mean = cv::mean(image(cv::Rect(i * c + m, m, c - 2 * m, c - 2 * m)));
    double level = 0;
    for (int ch = 0; ch < image.channels(); ++ch) level += mean[ch];
    level /= image.channels();
    word = (word << 1) | (level >= 128.0 ? 1u : 0u);
  }
  const uint32_t number = word >> 8;
  if (with_check(number) != word) return std::nullopt;
  return number;
}

}  // namespace skytrack::video

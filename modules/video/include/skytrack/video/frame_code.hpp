#pragma once
// A frame number drawn into an image so that it survives lossy coding: a strip of 32 black or white
// cells along the top-left edge (24 bits of the number, then an 8-bit check), each cell
// max(4, width / 40) pixels square. Used to match received frames to sent ones (tests, the latency
// benchmark, and any stream whose frames must be matched end to end).

#include <opencv2/core.hpp>

#include <cstdint>
#include <optional>

namespace skytrack::video {

// Draws `number` (only its low 24 bits) into an 8-bit BGR or grey image of at least 128 x 4 pixels;
// false (image untouched) when the image is smaller or of another type.
bool draw_frame_code(cv::Mat& image, uint32_t number);

// The number drawn by draw_frame_code, or nullopt when there is none (the check does not match).
std::optional<uint32_t> read_frame_code(const cv::Mat& image);

}  // namespace skytrack::video

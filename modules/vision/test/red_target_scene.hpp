#pragma once
// Synthetic bottom-camera frames for the colour-blob tracker (seed 003, Figure 4.14): a red rectangle
// on a seeded grey-brown textured floor, optional red distractor blobs (smaller than the target) and
// a glitched frame (the red spread over the image, Figure 4.19's distortion). Shared by the tests and
// the benchmark.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vector>

#include "test_images.hpp"

namespace skytrack::vision::red_target_scene {

// A textured floor, BGR: grey texture tinted slightly brown (R a little above G and B, well under the
// binarisation's 60 levels).
inline cv::Mat floor(cv::Size size, uint64_t seed) {
  const cv::Mat grey = test_images::texture(size, seed, 2.0, 30.0);
  std::vector<cv::Mat> ch = {grey - 12, grey - 4, grey + 10};
  cv::Mat bgr;
  cv::merge(ch, bgr);
  return bgr;
}

// The red of the target: BGR (40, 30, 200), with the floor's texture at a quarter contrast on it.
inline void draw_red(cv::Mat& bgr, const cv::Rect& box, uint64_t seed) {
  const cv::Rect r = box & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.empty()) return;
  const cv::Mat tex = test_images::texture(r.size(), seed, 1.0, 8.0);
  std::vector<cv::Mat> ch = {tex - 88, tex - 98, tex + 72};
  cv::Mat red;
  cv::merge(ch, red);
  red.copyTo(bgr(r));
}

struct Scene {
  cv::Mat frame;
  cv::Rect target_px;
};

inline Scene frame(cv::Size size, const cv::Rect& target, const std::vector<cv::Rect>& distractors, uint64_t seed) {
  Scene s{floor(size, seed), target};
  draw_red(s.frame, target, seed + 1);
  for (std::size_t i = 0; i < distractors.size(); ++i) draw_red(s.frame, distractors[i], seed + 2 + i);
  return s;
}

// A glitched frame: the image smeared, a wide band of red over half of it.
inline cv::Mat glitched(const cv::Mat& frame) {
  cv::Mat out = frame.clone();
  out(cv::Rect(0, 0, frame.cols, frame.rows / 2)).setTo(cv::Scalar(30, 20, 210));
  return out;
}

inline cv::Point2d centre(const cv::Rect& r) { return {r.x + (r.width - 1) / 2.0, r.y + (r.height - 1) / 2.0}; }

}  // namespace skytrack::vision::red_target_scene

#pragma once
// Drawing of tracking results onto frames, for annotated videos and live windows: the box coloured
// by status, a label with status and confidence beside it, and a banner with frame number, time and
// tracker. Sizes scale with the image so the text stays legible from 320x240 to 4K.

#include <opencv2/core.hpp>

#include <optional>
#include <string>

#include "skytrack/vision/tracker.hpp"

namespace skytrack::app {

struct OverlayInfo {
  int frame_index = 0;                      // 0-based frame number in the source
  double time_s = 0.0;                      // frame time, seconds since the source's first frame
  std::string tracker;                      // tracker name shown in the banner
  vision::TrackOutput output;               // box, confidence, status to draw
  std::optional<cv::Rect2d> groundtruth_px; // ground-truth box, drawn thin when given
  std::string note;                         // extra banner text ("init", "corrupt frame: not decoded", ...)
};

// BGR colour of a status: tracking green, uncertain amber, lost red.
cv::Scalar status_colour(vision::TrackStatus status);

// Draws the overlay in place on an 8-bit BGR image (a grey image is converted to BGR first).
void draw_track_overlay(cv::Mat& image, const OverlayInfo& info);

}  // namespace skytrack::app

#include "overlay.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skytrack::app {
namespace {

cv::Rect to_pixels(const cv::Rect2d& r) {
  return {static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)),
          static_cast<int>(std::lround(r.width)), static_cast<int>(std::lround(r.height))};
}

// Dashed rectangle: the lost box is only the last known position, so it must not look like a detection.
void dashed_rectangle(cv::Mat& img, const cv::Rect& r, const cv::Scalar& colour, int thickness, int dash) {
  // The same corners cv::rectangle(img, Rect) draws: the last pixel row and column are inside.
  const int right = r.x + r.width - 1;
  const int bottom = r.y + r.height - 1;
  const cv::Point corners[4] = {r.tl(), {right, r.y}, {right, bottom}, {r.x, bottom}};
  for (int side = 0; side < 4; ++side) {
    const cv::Point a = corners[side];
    const cv::Point b = corners[(side + 1) % 4];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    for (double s = 0; s < len; s += 2.0 * dash) {
      const double e = std::min(len, s + dash);
      const cv::Point p(static_cast<int>(a.x + (b.x - a.x) * s / len), static_cast<int>(a.y + (b.y - a.y) * s / len));
      const cv::Point q(static_cast<int>(a.x + (b.x - a.x) * e / len), static_cast<int>(a.y + (b.y - a.y) * e / len));
      cv::line(img, p, q, colour, thickness, cv::LINE_AA);
    }
  }
}

// Size of a label drawn by label(): the text plus its padding.
cv::Size label_size(const std::string& text, double scale, int thickness) {
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  const int pad = std::max(2, ts.height / 4);
  return {ts.width + 2 * pad, ts.height + baseline + 2 * pad};
}

// Text on a filled background box, clipped to the image; `anchor` is the box's top-left corner.
void label(cv::Mat& img, const std::string& text, cv::Point anchor, double scale, int thickness, const cv::Scalar& fg,
           const cv::Scalar& bg) {
  int baseline = 0;
  const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline);
  const int pad = std::max(2, ts.height / 4);
  cv::Rect box(anchor, label_size(text, scale, thickness));
  box.x = std::clamp(box.x, 0, std::max(0, img.cols - box.width));
  box.y = std::clamp(box.y, 0, std::max(0, img.rows - box.height));
  cv::rectangle(img, box & cv::Rect(0, 0, img.cols, img.rows), bg, cv::FILLED);
  cv::putText(img, text, {box.x + pad, box.y + pad + ts.height}, cv::FONT_HERSHEY_SIMPLEX, scale, fg, thickness,
              cv::LINE_AA);
}

}  // namespace

cv::Scalar status_colour(vision::TrackStatus status) {
  switch (status) {
    case vision::TrackStatus::kTracking: return {60, 200, 60};
    case vision::TrackStatus::kUncertain: return {0, 190, 255};
    case vision::TrackStatus::kLost: return {40, 40, 230};
  }
  return {40, 40, 230};
}

void draw_track_overlay(cv::Mat& image, const OverlayInfo& info) {
  if (image.empty()) return;
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  // 0.5 at 480 rows, proportional above, readable floor below.
  const double scale = std::max(0.4, 0.5 * image.rows / 480.0);
  const int thick = std::max(1, static_cast<int>(std::lround(scale * 2.0)));
  const auto& out = info.output;
  const cv::Scalar colour = status_colour(out.status);

  if (info.groundtruth_px && info.groundtruth_px->area() > 0)
    cv::rectangle(image, to_pixels(*info.groundtruth_px), cv::Scalar(255, 255, 0), 1, cv::LINE_AA);

  char conf[64];
  if (out.psr) {
    std::snprintf(conf, sizeof conf, "%.2f psr %.1f", out.confidence, *out.psr);
  } else {
    std::snprintf(conf, sizeof conf, "%.2f", out.confidence);
  }
  // Banner: frame, time, tracker, status, and the note on a second line; top-left, or bottom-left
  // when the box is under the top one (the banner must not hide the target).
  char banner[160];
  std::snprintf(banner, sizeof banner, "frame %d  t %.2fs  %s  %s %s", info.frame_index, info.time_s,
                info.tracker.c_str(), vision::to_string(out.status), conf);
  const cv::Size banner_size = label_size(banner, scale, 1);
  const cv::Size note_size = info.note.empty() ? cv::Size(0, 0) : label_size(info.note, scale, 1);
  const cv::Rect banner_area(0, 0, std::max(banner_size.width, note_size.width), banner_size.height + note_size.height);
  const bool banner_on_top = out.box_px.area() <= 0 || (to_pixels(out.box_px) & banner_area).area() == 0;
  const int banner_y = banner_on_top ? 0 : std::max(0, image.rows - banner_area.height);
  const int top_reserved = banner_on_top ? banner_area.height : 0;

  const std::string box_text = std::string(vision::to_string(out.status)) + " " + conf;
  if (out.box_px.area() > 0) {
    const cv::Rect r = to_pixels(out.box_px);
    if (out.status == vision::TrackStatus::kLost) {
      dashed_rectangle(image, r, colour, thick, std::max(4, 4 * thick));
    } else {
      cv::rectangle(image, r, colour, thick, cv::LINE_AA);
    }
    // Above the box when that is clear of the banner, below it otherwise.
    const int above = r.y - label_size(box_text, scale, 1).height - thick;
    label(image, box_text, {r.x, above >= top_reserved ? above : r.y + r.height + thick}, scale, 1, cv::Scalar(0, 0, 0),
          colour);
  }

  label(image, banner, {0, banner_y}, scale, 1, colour, cv::Scalar(0, 0, 0));
  if (!info.note.empty()) label(image, info.note, {0, banner_y + banner_size.height}, scale, 1, colour, cv::Scalar(0, 0, 0));
}

}  // namespace skytrack::app

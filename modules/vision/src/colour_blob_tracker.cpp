// Seed 003's colour-segmentation tracker; see colour_blob_tracker.hpp.
#include "skytrack/vision/colour_blob_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "skytrack/core/check.hpp"
#include "skytrack/core/params.hpp"

namespace skytrack::vision {
namespace {

class RangeCheck {
 public:
  template <class T>
  void field(const char* key, T& value, T lo, T hi) {
    if (error_.empty() && !(value >= lo && value <= hi))
      error_ = std::string("colour-blob: ") + key + " = " + std::to_string(value) + " is outside the allowed range [" +
               std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }
  std::string error_;
};

// HSV hue of an 8-bit BGR pixel in degrees [0, 360), the usual hexcone formula (Matlab's rgb2hsv, which
// the thesis uses). Greys (max == min) have hue 0 and saturation 0.
inline double hue_deg(int b, int g, int r, int mx, int mn) {
  const double d = mx - mn;
  if (d <= 0) return 0.0;
  double h;
  if (mx == r) h = 60.0 * (g - b) / d;
  else if (mx == g) h = 60.0 * ((b - r) / d + 2.0);
  else h = 60.0 * ((r - g) / d + 4.0);
  return h < 0.0 ? h + 360.0 : h;
}

}  // namespace

Status validate(const ColourBlobParams& params) {
  ColourBlobParams p = params;
  RangeCheck ranges;
  p.visit(ranges);
  if (!ranges.error_.empty()) return make_error(ErrorCode::kInvalidArgument, ranges.error_);
  if (p.opening_kernel_px % 2 == 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "colour-blob: opening_kernel_px must be odd, got " + std::to_string(p.opening_kernel_px));
  return ok_status();
}

cv::Mat segment_red(const cv::Mat& frame, const ColourBlobParams& p) {
  cv::Mat mask(frame.size(), CV_8UC1, cv::Scalar(0));
  if (frame.type() != CV_8UC3) return mask;  // no colour, no red
  const bool wraps = p.hue_min_deg > p.hue_max_deg;
  const int t = p.red_difference_min;
  const double s_min = p.saturation_min;
  const double v_min_levels = p.value_min * 255.0;
  for (int y = 0; y < frame.rows; ++y) {
    const uint8_t* in = frame.ptr<uint8_t>(y);
    uint8_t* out = mask.ptr<uint8_t>(y);
    for (int x = 0; x < frame.cols; ++x) {
      const int b = in[3 * x], g = in[3 * x + 1], r = in[3 * x + 2];
      // Binarisation first (sec. 4.3.2): it rejects nearly every background pixel with two subtractions.
      if (r - g < t || r - b < t) continue;
      const int mx = std::max(r, std::max(g, b));
      const int mn = std::min(r, std::min(g, b));
      if (mx < v_min_levels) continue;
      if (mx == 0 || static_cast<double>(mx - mn) < s_min * mx) continue;
      if (mx == mn) continue;  // a grey: the colour filter set its saturation to zero (sec. 4.3.2)
      const double h = hue_deg(b, g, r, mx, mn);
      const bool in_range = wraps ? (h >= p.hue_min_deg || h <= p.hue_max_deg) : (h >= p.hue_min_deg && h <= p.hue_max_deg);
      if (in_range) out[x] = 255;
    }
  }
  if (p.opening_kernel_px > 1) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {p.opening_kernel_px, p.opening_kernel_px});
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  }
  return mask;
}

// Run-length connected components (8-connectivity): the mask is sparse (a few red blobs), so the work
// is a scan of each row for runs of set pixels and a union-find over the runs, with each run's area,
// coordinate sums and extent folded into its root. cv::connectedComponentsWithStats labels every pixel
// and cost 6 times the segmentation at 640x360 (docs/BENCHMARKS.md); the test checks both agree.
std::vector<Blob> find_blobs(const cv::Mat& mask, int min_area_px) {
  std::vector<Blob> blobs;
  if (mask.empty()) return blobs;
  SKYTRACK_CHECK(mask.type() == CV_8UC1, "find_blobs: the mask must be CV_8UC1");
  struct Run {
    int x0, x1, y;  // [x0, x1) on row y
  };
  std::vector<Run> runs;
  std::vector<int> parent;
  const auto find = [&parent](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::size_t prev_begin = 0, prev_end = 0;  // the runs of the previous row
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    const std::size_t row_begin = runs.size();
    int x = 0;
    while (x < mask.cols) {
      // Skip zeros eight bytes at a time.
      while (x + 8 <= mask.cols) {
        uint64_t word;
        std::memcpy(&word, row + x, 8);
        if (word != 0) break;
        x += 8;
      }
      while (x < mask.cols && row[x] == 0) ++x;
      if (x >= mask.cols) break;
      const int x0 = x;
      while (x < mask.cols && row[x] != 0) ++x;
      const int id = static_cast<int>(runs.size());
      runs.push_back({x0, x, y});
      parent.push_back(id);
      // 8-connected to a run of the previous row that spans [x0 - 1, x] (x exclusive end).
      for (std::size_t j = prev_begin; j < prev_end; ++j) {
        if (runs[j].x1 < x0) continue;  // ends before x0 - 1
        if (runs[j].x0 > x) break;      // starts after x: the previous row's runs are sorted
        const int a = find(id), b = find(static_cast<int>(j));
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    prev_begin = row_begin;
    prev_end = runs.size();
  }
  struct Acc {
    int64_t area = 0;
    double sum_x = 0, sum_y = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive extent
  };
  std::vector<int> slot(runs.size(), -1);
  std::vector<Acc> acc;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const int root = find(static_cast<int>(i));
    if (slot[root] < 0) {
      slot[root] = static_cast<int>(acc.size());
      acc.push_back({0, 0, 0, runs[i].x0, runs[i].y, runs[i].x1 - 1, runs[i].y});
    }
    Acc& a = acc[slot[root]];
    const Run& r = runs[i];
    const int len = r.x1 - r.x0;
    a.area += len;
    a.sum_x += 0.5 * len * (r.x0 + r.x1 - 1);
    a.sum_y += static_cast<double>(len) * r.y;
    a.x0 = std::min(a.x0, r.x0);
    a.x1 = std::max(a.x1, r.x1 - 1);
    a.y0 = std::min(a.y0, r.y);
    a.y1 = std::max(a.y1, r.y);
  }
  for (const Acc& a : acc) {
    if (a.area < min_area_px) continue;
    blobs.push_back({static_cast<int>(a.area), {a.sum_x / a.area, a.sum_y / a.area}, {a.x0, a.y0, a.x1 - a.x0 + 1, a.y1 - a.y0 + 1}});
  }
  // Largest first; ties by position, so that the order does not depend on the labelling.
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) {
    if (a.area_px != b.area_px) return a.area_px > b.area_px;
    return std::make_pair(a.box_px.y, a.box_px.x) < std::make_pair(b.box_px.y, b.box_px.x);
  });
  return blobs;
}

void CentroidTracking::reset(const cv::Point2d& centroid_px) {
  out_ = false;
  target_is_out1_ = false;
  target_is_out2_ = false;
  centroid_ = centroid_px;
  centroid_sent_ = centroid_px;
}

CentroidTracking::Output CentroidTracking::step(const std::optional<cv::Point2d>& measured) {
  // Algorithm 1 of Appendix A, line by line; variable names as there.
  const bool out_prev = out_;
  const cv::Point2d centroid_prev = centroid_;
  centroid_ = measured.value_or(cv::Point2d(0, 0));
  out_ = !measured.has_value();  // "if Centroid = 0 then Out = 1"
  const bool out1_prev = target_is_out1_;
  const bool out2_prev = target_is_out2_;
  const double jump_prev = cv::norm(centroid_ - centroid_prev);
  const double jump_sent = cv::norm(centroid_ - centroid_sent_);
  if (jump_prev > x_px_ && !out_ && !out1_prev && !out2_prev) {  // scenario 2: a jump after a normal frame
    target_is_out1_ = true;
    target_is_out2_ = false;
  } else if (jump_sent > x_px_ && out1_prev) {  // still far from what was sent after an exception
    target_is_out1_ = true;
    target_is_out2_ = true;
  } else if (out_ && !out_prev && !out1_prev) {  // scenario 3: leaves the image after a normal frame
    target_is_out1_ = true;
    target_is_out2_ = false;
  } else if ((out_ && out_prev) || (out_ && !out_prev && out1_prev)) {  // consecutively out, or out after an exception
    target_is_out1_ = true;
    target_is_out2_ = true;
  } else {  // scenario 1
    target_is_out1_ = false;
    target_is_out2_ = false;
  }
  Output o;
  if (target_is_out1_ && target_is_out2_) {
    o = {centroid_sent_, Scenario::kHoldSent};
  } else if (target_is_out1_) {
    o = {centroid_prev, Scenario::kHoldPrevious};
  } else {
    o = {centroid_, Scenario::kInView};
  }
  centroid_sent_ = o.centroid_sent_px;  // the Memory block of Figure 4.17
  return o;
}

const char* to_string(CentroidTracking::Scenario s) {
  switch (s) {
    case CentroidTracking::Scenario::kInView: return "in-view";
    case CentroidTracking::Scenario::kHoldPrevious: return "hold-previous";
    case CentroidTracking::Scenario::kHoldSent: return "hold-sent";
  }
  return "?";
}

Result<std::unique_ptr<ColourBlobTracker>> ColourBlobTracker::create(const ColourBlobParams& params) {
  if (auto s = validate(params); !s) return s.error();
  return std::unique_ptr<ColourBlobTracker>(new ColourBlobTracker(params));
}

Status ColourBlobTracker::init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) {
  if (auto s = validate_init(frame, box_px); !s) return s;
  blob_.reset();
  size_px_ = box_px.size();
  cv::Point2d centre(box_px.x + box_px.width / 2.0, box_px.y + box_px.height / 2.0);
  for (const Blob& b : find_blobs(segment_red(frame, params_), params_.min_blob_area_px)) {
    if (box_px.contains(b.centroid_px)) {  // largest first
      blob_ = b;
      centre = b.centroid_px;
      size_px_ = b.box_px.size();
      break;
    }
  }
  centroid_tracking_.reset(centre);
  scenario_ = CentroidTracking::Scenario::kInView;
  t_last_ = t_capture;
  initialised_ = true;
  return ok_status();
}

Result<TrackOutput> ColourBlobTracker::update(const cv::Mat& frame, Timestamp t_capture, const std::optional<TrackHint>&) {
  if (!initialised_) return make_error(ErrorCode::kFailedPrecondition, "colour-blob: update before init");
  if (auto s = validate_frame(frame); !s) return s.error();
  if (t_capture <= t_last_)
    return make_error(ErrorCode::kInvalidArgument, "colour-blob: t_capture is not after the previous frame's");
  t_last_ = t_capture;
  mask_ = segment_red(frame, params_);
  const std::vector<Blob> blobs = find_blobs(mask_, params_.min_blob_area_px);
  blob_.reset();
  std::optional<cv::Point2d> centroid;
  if (!blobs.empty()) {
    blob_ = blobs.front();  // the largest blob is the target (sec. 4.3.2)
    centroid = blob_->centroid_px;
  }
  const CentroidTracking::Output o = centroid_tracking_.step(centroid);
  scenario_ = o.scenario;
  TrackOutput out;
  if (o.scenario == CentroidTracking::Scenario::kInView && blob_) {
    size_px_ = blob_->box_px.size();
    out.box_px = cv::Rect2d(blob_->box_px);
    out.confidence = 1.0;
    out.status = TrackStatus::kTracking;
  } else {
    out.box_px = cv::Rect2d(o.centroid_sent_px.x - size_px_.width / 2.0, o.centroid_sent_px.y - size_px_.height / 2.0,
                            size_px_.width, size_px_.height);
    out.confidence = 0.0;
    out.status = TrackStatus::kLost;
  }
  return out;
}

void register_colour_blob_tracker(TrackerRegistry& registry) {
  auto factory = [](const YAML::Node& node) -> Result<std::unique_ptr<Tracker>> {
    auto p = load_params<ColourBlobParams>(node, "colour-blob parameters");
    if (!p) return p.error();
    auto t = ColourBlobTracker::create(*p);
    if (!t) return t.error();
    return std::unique_ptr<Tracker>(std::move(*t));
  };
  check_ok(registry.add("colour-blob",
                        "seed 003's red-target colour segmentation (HSV hue [300, 25] deg), largest blob, Appendix A centroid tracking",
                        factory),
           "registering colour-blob (a name taken twice is a bug)");
}

}  // namespace skytrack::vision

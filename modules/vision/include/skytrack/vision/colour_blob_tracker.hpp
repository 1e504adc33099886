#pragma once
// The colour-segmentation tracker of seed 003 (Pereira, AR.Drone 2.0 visual servoing): a red target
// seen by the bottom camera, found by its colour alone. Three parts, each tested alone:
//
//   segment_red()      sections 4.2.2 and 4.3.2, "Image Processing Algorithm": a pixel is the
//                      target's when its HSV hue lies in [hue_min_deg, hue_max_deg] (the thesis's red
//                      filter keeps hues in [300, 25] degrees, wrapping through 0, and greys out the
//                      rest) and the binarisation on the red-minus-green and red-minus-blue differences
//                      passes; optional saturation and value floors; then a morphological opening
//                      (skytrack: removes single-pixel specks of sensor noise before the blob analysis).
//   find_blobs()       "Blob Analysis" (Figure 4.17): area, centroid and box of every 8-connected blob;
//                      the largest one is the target (section 4.3.2: "the centroid of the target will
//                      be selected as the one with the greatest area").
//   CentroidTracking   Appendix A, Algorithm 1: the three scenarios (target in view: the centroid; a
//                      distorted frame, i.e. no red or a jump larger than the threshold X: the previous
//                      centroid; target out of view: the previous or the previously sent centroid).
//
// ColourBlobTracker composes them behind vision::Tracker (registered as `colour-blob`). It reports
// `tracking` with the blob's box while Algorithm 1 sends the current centroid and `lost` while it
// predicts (sends a previous centroid); the box is then the last blob's size around the sent centroid.
// Grey frames have no colour: nothing is segmented and the tracker stays lost.
//
// One behaviour of Algorithm 1 kept as the thesis has it: after a jump larger than X the previously
// sent centroid is held until a blob comes back within X of it, so a real target that moves more than
// X px between two frames is never followed again (it is a glitch filter, not a tracker of fast motion).

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {

struct ColourBlobParams {
  // Red colour filter: section 4.3.2 ("hue values between the range [300 25], which corresponds to red").
  double hue_min_deg = 300.0;        // lowest target hue, degrees; seed 003 sec. 4.3.2
  double hue_max_deg = 25.0;         // highest target hue, degrees (below hue_min_deg: the range wraps through 0); seed 003 sec. 4.3.2
  double saturation_min = 0.0;       // HSV saturation floor, [0, 1]; 0: none, as the thesis (its filter is on hue only)
  double value_min = 0.0;            // HSV value floor, [0, 1]; 0: none, as the thesis
  // Binarisation: section 4.3.2 ("a threshold based on the difference between red and green channel
  // values and the red and blue channel values"); the thesis gives no number. skytrack: 60 keeps the
  // red of Figure 4.14 and rejects skin, wood and shadowed orange on the synthetic test scenes.
  int red_difference_min = 60;       // R - G and R - B must both reach this, 8-bit levels
  int opening_kernel_px = 3;         // side of the square opening's kernel, px; 1: no morphology; skytrack
  int min_blob_area_px = 4;          // blobs smaller than this are not blobs, px^2; skytrack
  // Appendix A's threshold X on the jump of the centroid between frames; the thesis gives no number.
  // skytrack: 80 px at 640x360, about a fifth of the image height (the thesis's target moves a few px
  // per 65 ms frame).
  double jump_threshold_px = 80.0;

  template <class V>
  void visit(V& v) {
    v.field("hue_min_deg", hue_min_deg, 0.0, 360.0);
    v.field("hue_max_deg", hue_max_deg, 0.0, 360.0);
    v.field("saturation_min", saturation_min, 0.0, 1.0);
    v.field("value_min", value_min, 0.0, 1.0);
    v.field("red_difference_min", red_difference_min, 0, 255);
    v.field("opening_kernel_px", opening_kernel_px, 1, 15);
    v.field("min_blob_area_px", min_blob_area_px, 1, 1 << 24);
    v.field("jump_threshold_px", jump_threshold_px, 0.0, 1e6);
  }
};

// Checks the ranges of visit() and that the opening's kernel side is odd; errors name the field.
Status validate(const ColourBlobParams& params);

// The binary target mask (CV_8UC1, 255 = target) of an 8-bit BGR frame; all zero for a grey frame.
cv::Mat segment_red(const cv::Mat& frame_bgr, const ColourBlobParams& params);

struct Blob {
  int area_px = 0;            // pixel count
  cv::Point2d centroid_px;    // mean of the pixel centres, image px
  cv::Rect box_px;            // bounding box, image px
};

// Every 8-connected blob of a mask of at least min_area_px pixels, largest first.
std::vector<Blob> find_blobs(const cv::Mat& mask, int min_area_px);

// Appendix A, Algorithm 1, step by step. step() takes the Blob Analysis centroid of the frame (nullopt:
// nothing segmented, the thesis's Centroid = 0) and returns CentroidSent.
class CentroidTracking {
 public:
  enum class Scenario {
    kInView,        // scenario 1: CentroidSent = Centroid
    kHoldPrevious,  // scenario 2 or 3, first frame: CentroidSent = CentroidPrev
    kHoldSent,      // scenario 2 or 3, consecutive: CentroidSent = CentroidSentPrev
  };
  struct Output {
    cv::Point2d centroid_sent_px;
    Scenario scenario = Scenario::kInView;
  };

  explicit CentroidTracking(double jump_threshold_px) : x_px_(jump_threshold_px) {}
  // "Assuming that on the first time ... the algorithm can identify the target centroid": starts at it.
  void reset(const cv::Point2d& centroid_px);
  Output step(const std::optional<cv::Point2d>& centroid_px);

 private:
  double x_px_;
  bool out_ = false;
  bool target_is_out1_ = false;
  bool target_is_out2_ = false;
  cv::Point2d centroid_;        // the last Blob Analysis centroid ((0, 0) when none, as the thesis)
  cv::Point2d centroid_sent_;   // CentroidSentPrev
};

const char* to_string(CentroidTracking::Scenario scenario);  // "in-view", "hold-previous", "hold-sent"

class ColourBlobTracker final : public Tracker {
 public:
  static Result<std::unique_ptr<ColourBlobTracker>> create(const ColourBlobParams& params);

  [[nodiscard]] std::string name() const override { return "colour-blob"; }
  // The target is the largest blob whose centroid lies in box_px; when none does (a target that is not
  // red), the box's centre and size stand for it and the first blob within X px is taken as it.
  Status init(const cv::Mat& frame, Timestamp t_capture, const cv::Rect2d& box_px) override;
  Result<TrackOutput> update(const cv::Mat& frame, Timestamp t_capture,
                             const std::optional<TrackHint>& prior = std::nullopt) override;

  [[nodiscard]] const ColourBlobParams& params() const { return params_; }
  [[nodiscard]] CentroidTracking::Scenario last_scenario() const { return scenario_; }
  [[nodiscard]] std::optional<Blob> last_blob() const { return blob_; }  // the largest blob of the last frame

 private:
  explicit ColourBlobTracker(const ColourBlobParams& params) : params_(params), centroid_tracking_(params.jump_threshold_px) {}

  ColourBlobParams params_;
  CentroidTracking centroid_tracking_;
  bool initialised_ = false;
  Timestamp t_last_{};
  cv::Size2d size_px_;
  std::optional<Blob> blob_;
  CentroidTracking::Scenario scenario_ = CentroidTracking::Scenario::kInView;
  cv::Mat mask_;  // reused between frames
};

// Registers `colour-blob` (parameters: ColourBlobParams' keys).
void register_colour_blob_tracker(TrackerRegistry& registry);

}  // namespace skytrack::vision

#pragma once
// Where skytrack's KCF looks for a lost target, and when it believes a find (seed 000, section III-B,
// and the additions in kcf_tracker.hpp's header): the moving-object detector with camera-motion
// compensation (skytrack::detection::MotionDetector), the last known position carried along with the
// camera's image motion (or the prior's centre), the candidate windows of a lost frame (that position,
// the candidate being confirmed, the moving blobs largest first, then square rings of growing radius
// around the position, one ring after the other over the frames), the size of the candidates (the
// prior's, the confirmed candidate's, or one step of a cycle of sizes a frame), and the confirmation of
// a find over redetect_confirm_frames frames in a row near one place. Scoring the candidates (the
// correlation filter, the colour models) is the tracker's.
//
// Reads the re-detection fields of KcfParams (redetection ... redetect_motion_interval_s, motion).

#include <opencv2/core.hpp>

#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/detection/motion_detector.hpp"
#include "skytrack/vision/kcf_params.hpp"
#include "skytrack/vision/tracker.hpp"

namespace skytrack::vision {

// The size candidates are scored at on one lost frame.
struct CandidateScale {
  double scale = 1.0;       // over the size at init
  bool from_prior = false;  // the prior's (the tracker adopts it as its scale)
};

class Redetector {
 public:
  explicit Redetector(const KcfParams& params);

  // A new target: forgets everything; with redetection on, the detector remembers frame.
  Status reset(const cv::Mat& frame);
  // A frame that is not searched (while tracking): the detector differences against it next.
  Status remember(const cv::Mat& frame) { return detector_.remember(frame); }
  // The target was just lost at last_centre_px: the search starts there, afresh.
  void start(cv::Point2d last_centre_px);
  // Starts a lost frame: runs the motion detector when this is the loss frame or one of every
  // detect_every_frames-th lost frame after it, carries the search centre (and the candidate being
  // confirmed) with the camera's image motion, takes the prior's centre as the search centre when it
  // has one, and counts the frame.
  void begin_frame(const cv::Mat& frame, const TrackHint& prior, int detect_every_frames);
  // The size of this frame's candidates: the prior's (clamped), else the candidate being confirmed's,
  // else, from redetect_scale_after_frames lost frames on, current x ratio^j with j cycling 0, -1, +1,
  // ... over the frames (one step a frame), else current.
  CandidateScale candidate_scale(const TrackHint& prior, double current, double min_scale, double max_scale);
  // This frame's candidate window centres for a target of target_px (at the candidates' size) in an
  // image of image_px: at most max_candidates, the search centre first.
  std::vector<cv::Point2d> candidates(cv::Size image_px, cv::Size2d target_px);
  // The frame's outcome: a passing candidate near the one being confirmed (near_passed) goes on with
  // it, else a passing one (best_passed) starts anew, else nothing is being confirmed. Returns the
  // count of frames in a row.
  int confirm(bool near_passed, bool best_passed);
  // The candidate the frame chose, at centre_px and scale: remembered while a confirmation runs;
  // true when it is confirmed (then the re-detection is over: the confirmation and the scale cycle restart).
  bool accept(cv::Point2d centre_px, double scale);

  [[nodiscard]] const detection::MotionDetection& motion() const { return motion_; }
  void clear_motion() { motion_ = {}; }
  [[nodiscard]] cv::Point2d search_centre() const { return search_centre_px_; }
  [[nodiscard]] int confirm_count() const { return confirm_count_; }
  [[nodiscard]] cv::Point2d confirm_centre() const { return confirm_centre_px_; }
  [[nodiscard]] int lost_frames() const { return lost_frames_; }

 private:
  KcfParams params_;
  detection::MotionDetector detector_;
  detection::MotionDetection motion_;  // of this lost frame (empty when the detector did not run)
  cv::Point2d search_centre_px_;       // last known position, moved with the camera while lost
  int sweep_index_ = 0;                // position in the widening search
  int scale_cycle_ = 0;                // position in the scale cycle
  int lost_frames_ = 0;                // lost frames begun since the loss
  int confirm_count_ = 0;              // frames in a row the candidate being confirmed passed (0: none)
  cv::Point2d confirm_centre_px_;      // where it is
  double confirm_scale_ = 1.0;         // at which size
};

}  // namespace skytrack::vision

#pragma once
// The pipeline's false-lock monitor (issue 18 item 5, ours): evidence, from outside the tracker, that the
// box the tracker reports as the target is on something else. A correlation tracker that re-detects a
// tree after an occlusion reports `tracking` with a confident score; the gimbal centres the tree and the
// loop makes the lock stable while the person walks away. Three kinds of evidence, each timed in seconds
// of the frames' capture times:
//
//   (a) static: the located ground positions of the box centre stay within static_radius_m of their
//       running mean (outliers are tolerated for outlier_tolerance_s) and the IMM-EKF's speed stays under
//       static_speed_m_s, for longer than a target of this kind plausibly stands still (the default
//       scenario's person pauses 1-4 s at a way-point);
//   (b) appearance: the box's colours no longer match the template stored at the selection (and refreshed
//       on frames that matched it well): similarity under appearance_min_similarity x the template's own
//       score at the selection, for appearance_low_s;
//   (c) parallax: during the static spell, the vehicle moved by at least vehicle_travel_m while the box
//       stayed within centred_max_px of the image centre: the gimbal keeps centring a point that is
//       fixed in the world while the vehicle moves (a person standing still is possible, but then (a)
//       alone must last longer).
//
// Combination (conservative: no false alarm on a true target that pauses): the monitor fires when
//   static >= static_alone_s, or
//   static >= static_with_evidence_s and ((b) or (c)), or
//   (b) alone for appearance_alone_s, when that is set (0: never; colours alone also drop during partial
//   occlusions and light changes).
// Frames without a located position (lost, uncertain without a measurement) pause the static spell;
// a gap of more than max_gap_s ends it. After firing, the monitor starts over (reset()).
//
// Pure: numbers in, a verdict out; the caller computes the located position, the colour similarity and
// the image error (pipeline.cpp), and acts on the verdict (Tracker::declare_lost, the exclusion zone).

#include <optional>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::pipeline {

struct FalseLockParams {
  bool enabled = true;                    // run the monitor at all
  double static_radius_m = 1.0;           // (a) located positions within this of their running mean are static; m (ours)
  double static_speed_m_s = 0.3;          // (a) ... and the IMM-EKF's speed under this; m/s (ours)
  double outlier_tolerance_s = 0.5;       // (a) positions outside the radius for this long end the static spell; s
  double max_gap_s = 2.0;                 // (a) no located position for longer than this ends it; s
  double static_alone_s = 15.0;           // fire on (a) alone after this long; s (ours: 3.75 x the scenario's longest pause, 4 s)
  double static_with_evidence_s = 6.0;    // fire on (a) with (b) or (c) after this long; s (ours: 1.5 x the longest pause)
  double appearance_min_similarity = 0.6; // (b) similarity under this x the selection's own is a mismatch (ours)
  double appearance_low_s = 2.0;          // (b) ... for this long, over the static spell; s (ours)
  double appearance_alone_s = 0.0;        // fire on (b) alone after this long (0: never); s
  double vehicle_travel_m = 4.0;          // (c) the vehicle moved this far during the static spell; m (ours)
  double centred_max_px = 40.0;           // (c) ... with the box centre within this of the image centre; px (ours)
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled);
    v.field("static_radius_m", static_radius_m, 0.01, 100.0);
    v.field("static_speed_m_s", static_speed_m_s, 0.0, 100.0);
    v.field("outlier_tolerance_s", outlier_tolerance_s, 0.0, 100.0);
    v.field("max_gap_s", max_gap_s, 0.0, 1e4);
    v.field("static_alone_s", static_alone_s, 0.1, 1e6);
    v.field("static_with_evidence_s", static_with_evidence_s, 0.1, 1e6);
    v.field("appearance_min_similarity", appearance_min_similarity, 0.0, 1.0);
    v.field("appearance_low_s", appearance_low_s, 0.0, 1e4);
    v.field("appearance_alone_s", appearance_alone_s, 0.0, 1e6);
    v.field("vehicle_travel_m", vehicle_travel_m, 0.0, 1e4);
    v.field("centred_max_px", centred_max_px, 0.0, 1e4);
  }
};

// One frame the tracker reported the target in (tracking or uncertain).
struct FalseLockInput {
  Timestamp t;                             // capture time
  std::optional<Vec2> p_world_m;           // the located box centre (none: no measurement this frame)
  std::optional<Vec2> v_world_est_m_s;     // the IMM-EKF's velocity after this frame (none: no estimate)
  Vec2 p_world_vehicle_m{0, 0};            // the vehicle at capture
  std::optional<double> similarity;        // the box's colours against the template, over the template's own score (1: as at the selection)
  double image_error_px = 0.0;             // distance of the box centre from the image centre
};

enum class FalseLockReason { kNone, kStatic, kStaticAppearance, kStaticParallax, kAppearance };
const char* to_string(FalseLockReason r);  // "none", "static", "static+appearance", "static+parallax", "appearance"

struct FalseLockVerdict {
  bool fired = false;
  FalseLockReason reason = FalseLockReason::kNone;
  double static_s = 0.0;              // length of the current static spell
  double appearance_low_s = 0.0;      // length of the current colour mismatch
  double vehicle_travel_m = 0.0;      // the vehicle's displacement since the static spell began
  bool centred = false;               // the box stayed centred through the spell
  Vec2 p_world_m{0, 0};               // the static spell's mean position (where the false target is)
};

class FalseLockMonitor {
 public:
  explicit FalseLockMonitor(const FalseLockParams& params = {}) : params_(params) {}
  // One frame with the target reported; frames where it is lost are not given (a pause, see above).
  FalseLockVerdict update(const FalseLockInput& in);
  void reset();
  [[nodiscard]] const FalseLockParams& params() const { return params_; }

 private:
  void start_spell(const FalseLockInput& in);

  FalseLockParams params_;
  bool have_spell_ = false;
  Timestamp spell_start_, last_in_spell_, last_seen_;
  Vec2 sum_p_{0, 0};
  int n_ = 0;
  Vec2 vehicle_start_{0, 0};
  bool centred_ = true;
  bool outlier_ = false;
  Timestamp outlier_since_;
  bool low_ = false;
  Timestamp low_since_;
};

}  // namespace skytrack::pipeline

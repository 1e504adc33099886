#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <map>

#include "skytrack/core/params.hpp"
#include "skytrack/tinydrone/tinydrone_tracker.hpp"
#include "synthetic_sequence.hpp"

namespace skytrack::tinydrone {
namespace {

using testing::centre_distance_px;
using testing::iou;
using testing::SceneParams;
using testing::SyntheticScene;

// Capture times for the frames a test gives its trackers: 10 fps, one frame later at each call, so
// that they increase over every init() and update() of the test program.
Timestamp next_t() {
  static int64_t frame = 0;
  return Timestamp::from_ns(++frame * 100'000'000);
}

struct SequenceRun {
  std::vector<vision::TrackOutput> outputs;       // index k - 1 for frame k
  std::vector<FrameworkTrace> traces;
  std::map<Decision, int> decisions;
};

SequenceRun run(TinyDroneTracker& t, const SyntheticScene& scene, int frames, int dropout_begin = -1, int dropout_end = -1) {
  SequenceRun r;
  EXPECT_TRUE(t.init(scene.frame(0), next_t(), scene.truth(0)).ok());
  for (int k = 1; k <= frames; ++k) {
    const bool visible = k < dropout_begin || k >= dropout_end;
    auto out = t.update(scene.frame(k, visible), next_t());
    EXPECT_TRUE(out.ok());
    r.outputs.push_back(*out);
    r.traces.push_back(t.last_trace());
    ++r.decisions[t.last_trace().refinement.decision];
  }
  return r;
}

TEST(TinyDroneTracker, FollowsTheBlobWithBothTrackersAgreeing) {
  const SyntheticScene scene(SceneParams{});
  TinyDroneTracker t;
  const SequenceRun r = run(t, scene, 100);
  for (int k = 1; k <= 100; ++k) {
    EXPECT_GT(iou(r.outputs[k - 1].box_px, scene.truth(k)), 0.6) << "frame " << k;
    EXPECT_EQ(r.outputs[k - 1].status, vision::TrackStatus::kTracking) << "frame " << k;
  }
  EXPECT_GE(r.decisions.at(Decision::kBothAgree), 95);  // Fig. 2 rule 1: output B_OF
  // The predictor learnt the constant velocity.
  const auto& last = r.traces.back();
  EXPECT_LT(centre_distance_px(last.predicted_px, scene.truth(100)), 1.0);
}

TEST(TinyDroneTracker, PredictorCarriesTheBoxThroughATenFrameDropoutAndTheHistogramRestartsOpticalFlow) {
  const SyntheticScene scene(SceneParams{});
  TinyDroneTracker t;
  const int begin = 40, end = 50;  // frames 40..49 without the target
  const SequenceRun r = run(t, scene, 80, begin, end);
  for (int k = begin; k < end; ++k) {
    const auto& tr = r.traces[k - 1];
    // Neither tracker finds the target near the prediction: Fig. 2 rule 4, output B_P ...
    EXPECT_EQ(tr.refinement.decision, Decision::kNeitherAgrees) << "frame " << k;
    EXPECT_EQ(r.outputs[k - 1].box_px, tr.predicted_px);
    EXPECT_EQ(r.outputs[k - 1].status, vision::TrackStatus::kUncertain);
    // ... which stays on the (invisible) target.
    EXPECT_LT(centre_distance_px(r.outputs[k - 1].box_px, scene.truth(k)), 1.5) << "frame " << k;
    EXPECT_FALSE(tr.refinement.reinit_all) << "a 10-frame dropout is no tracking failure";
  }
  // On its return the optical-flow points are gone (they followed the background) while the histogram
  // tracker finds the target near the prediction: rule 2, the optical-flow tracker restarts on B_H.
  bool restarted = false;
  for (int k = end; k < end + 5; ++k) restarted = restarted || r.traces[k - 1].refinement.decision == Decision::kHistogramOnly;
  EXPECT_TRUE(restarted);
  for (int k = end + 5; k <= 80; ++k) {
    EXPECT_GT(iou(r.outputs[k - 1].box_px, scene.truth(k)), 0.5) << "frame " << k;
    EXPECT_EQ(r.traces[k - 1].refinement.decision, Decision::kBothAgree) << "frame " << k;
  }
}

TEST(TinyDroneTracker, ALongDropoutIsATrackingFailureThatRestartsEverything) {
  const SyntheticScene scene(SceneParams{});
  TinyDroneParams p;
  p.refinement.max_mistracking_frames = 15;
  TinyDroneTracker t(p);
  const int begin = 40, end = 70;
  const SequenceRun r = run(t, scene, 60, begin, end);
  // Rule 4 fourteen times, then the fifteenth in a row is the tracking failure: status lost, every
  // process restarts on the decided box (the prediction), the predictor at rest.
  for (int k = begin; k < begin + 14; ++k) {
    EXPECT_EQ(r.traces[k - 1].refinement.decision, Decision::kNeitherAgrees) << "frame " << k;
    EXPECT_EQ(r.outputs[k - 1].status, vision::TrackStatus::kUncertain) << "frame " << k;
  }
  const int fail = begin + 14;
  EXPECT_TRUE(r.traces[fail - 1].refinement.reinit_all);
  EXPECT_EQ(r.outputs[fail - 1].status, vision::TrackStatus::kLost);
  EXPECT_EQ(r.outputs[fail - 1].confidence, 0.0);
  // Right after the restart the prediction is the restart box (zero velocity).
  EXPECT_EQ(r.traces[fail].predicted_px, r.outputs[fail - 1].box_px);
  EXPECT_EQ(r.traces[fail].refinement.mistracking_run <= 1, true);
}

TEST(TinyDroneTracker, OpticalFlowAloneAgreeingIsMistrackingAndEndsInARestart) {
  // A histogram tracker that accepts nothing (similarity 1 is out of reach): every frame the optical
  // flow agrees alone with the trajectory, Fig. 2 rule 3: output B_OF, a mistracking decision; the
  // run of them orders a full restart every max_mistracking_frames frames, and the track goes on.
  const SyntheticScene scene(SceneParams{});
  TinyDroneParams p;
  p.histogram.min_similarity = 1.0;
  p.refinement.max_mistracking_frames = 8;
  TinyDroneTracker t(p);
  const SequenceRun r = run(t, scene, 40);
  int restarts = 0;
  for (int k = 1; k <= 40; ++k) {
    const auto& tr = r.traces[k - 1];
    EXPECT_EQ(tr.refinement.decision, Decision::kOpticalFlowOnly) << "frame " << k;
    ASSERT_TRUE(tr.optical_flow.has_value());
    EXPECT_EQ(r.outputs[k - 1].box_px, *tr.optical_flow);
    EXPECT_LT(centre_distance_px(r.outputs[k - 1].box_px, scene.truth(k)), 1.0) << "frame " << k;
    if (tr.refinement.reinit_all) {
      ++restarts;
      EXPECT_EQ(k % 8, 0) << "restart on the 8th mistracking decision in a row";
      EXPECT_EQ(r.outputs[k - 1].status, vision::TrackStatus::kLost);
    } else {
      EXPECT_EQ(r.outputs[k - 1].status, vision::TrackStatus::kUncertain);
    }
  }
  EXPECT_EQ(restarts, 5);
}

TEST(TinyDroneTracker, AblationsBehaveAsNamed) {
  vision::TrackerRegistry reg;
  register_tinydrone_trackers(reg);
  for (const char* n : {"tinydrone", "tinydrone-of", "tinydrone-no-histogram", "tinydrone-no-predictor"}) {
    ASSERT_TRUE(reg.contains(n)) << n;
    auto t = reg.create(n);
    ASSERT_TRUE(t.ok()) << n;
    EXPECT_EQ((*t)->name(), n);
    const SyntheticScene scene(SceneParams{});
    ASSERT_TRUE((*t)->init(scene.frame(0), next_t(), scene.truth(0)).ok());
    for (int k = 1; k <= 30; ++k) {
      auto out = (*t)->update(scene.frame(k), next_t());
      ASSERT_TRUE(out.ok()) << n;
      EXPECT_GT(iou(out->box_px, scene.truth(k)), 0.6) << n << " frame " << k;
    }
  }
  // Without the histogram tracker only rules 1 and 4 remain.
  TinyDroneParams p;
  p.use_histogram = false;
  TinyDroneTracker t(p);
  const SequenceRun r = run(t, SyntheticScene(SceneParams{}), 60, 30, 40);
  for (const auto& [d, n] : r.decisions) EXPECT_TRUE(d == Decision::kBothAgree || d == Decision::kNeitherAgrees) << to_string(d);
}

TEST(TinyDroneTracker, ParametersAreValidatedAndOverridable) {
  vision::TrackerRegistry reg;
  register_tinydrone_trackers(reg);
  auto bad = reg.create("tinydrone", YAML::Load("{refinement: {alpha: -1}}"));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("refinement.alpha"), std::string::npos) << bad.error().message;
  auto unknown = reg.create("tinydrone", YAML::Load("{optical_flow: {windw: 3}}"));
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("optical_flow.windw"), std::string::npos) << unknown.error().message;
  EXPECT_FALSE(reg.create("tinydrone", YAML::Load("[1, 2]")).ok());
  EXPECT_TRUE(reg.create("tinydrone", YAML::Load("{refinement: {alpha: 2.0}, use_histogram: false}")).ok());
  // The defaults round-trip through the one loader.
  auto p = load_params<TinyDroneParams>(dump_params(TinyDroneParams{}), "defaults");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->refinement.alpha, TinyDroneParams{}.refinement.alpha);
}

TEST(TinyDroneTracker, RejectsBadUseAndAcceptsGreyFrames) {
  TinyDroneTracker t;
  EXPECT_FALSE(t.update(cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(0)), next_t()).ok());  // before init
  EXPECT_FALSE(t.init(cv::Mat(), next_t(), {1, 1, 5, 5}).ok());
  EXPECT_FALSE(t.init(cv::Mat(100, 100, CV_8UC3), next_t(), {200, 1, 5, 5}).ok());
  SceneParams sp;
  sp.colour = false;
  const SyntheticScene scene(sp);
  ASSERT_TRUE(t.init(scene.frame(0), next_t(), scene.truth(0)).ok());
  EXPECT_FALSE(t.update(cv::Mat(100, 100, CV_16UC1), next_t()).ok());
  for (int k = 1; k <= 20; ++k) {
    auto out = t.update(scene.frame(k), next_t());
    ASSERT_TRUE(out.ok());
    EXPECT_GT(iou(out->box_px, scene.truth(k)), 0.6);
  }
}

}  // namespace
}  // namespace skytrack::tinydrone

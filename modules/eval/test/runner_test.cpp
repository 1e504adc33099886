#include <gtest/gtest.h>

#include <functional>
#include <map>

#include "skytrack/eval/runner.hpp"
#include "test_util.hpp"

namespace skytrack::eval {
namespace fs = std::filesystem;
namespace {

using test::TempDir;
using test::write_text;

// A tracker that replays a script: frame i's output is script(i) (frame 0 = the first update()).
class ScriptedTracker final : public vision::Tracker {
 public:
  using Script = std::function<Result<vision::TrackOutput>(int update_index, const cv::Rect2d& init_box)>;
  ScriptedTracker(std::string name, Script script, bool fail_init = false)
      : name_(std::move(name)), script_(std::move(script)), fail_init_(fail_init) {}
  [[nodiscard]] std::string name() const override { return name_; }
  Status init(const cv::Mat& frame, Timestamp /*t_capture*/, const cv::Rect2d& box) override {
    if (fail_init_) return make_error(ErrorCode::kInvalidArgument, "scripted init failure");
    if (auto s = vision::validate_init(frame, box); !s) return s;
    init_box_ = box;
    updates_ = 0;
    return {};
  }
  Result<vision::TrackOutput> update(const cv::Mat& frame, Timestamp /*t_capture*/,
                                     const std::optional<vision::TrackHint>& /*prior*/ = std::nullopt) override {
    if (auto s = vision::validate_frame(frame); !s) return s.error();
    return script_(updates_++, init_box_);
  }

 private:
  std::string name_;
  Script script_;
  bool fail_init_;
  cv::Rect2d init_box_;
  int updates_ = 0;
};

vision::TrackOutput out(const cv::Rect2d& b, vision::TrackStatus s = vision::TrackStatus::kTracking) {
  vision::TrackOutput o;
  o.box_px = b;
  o.confidence = s == vision::TrackStatus::kLost ? 0.1 : 0.9;
  o.status = s;
  return o;
}

void add(vision::TrackerRegistry& r, const std::string& name, ScriptedTracker::Script script, bool fail_init = false) {
  ASSERT_TRUE(r.add(name, "scripted test tracker", [name, script, fail_init](const YAML::Node&) -> Result<std::unique_ptr<vision::Tracker>> {
                 return std::unique_ptr<vision::Tracker>(std::make_unique<ScriptedTracker>(name, script, fail_init));
               }).ok());
}

// Trackers: "still" keeps the initial box; "lost-after-2" reports lost from the 3rd update on (the
// box stays the initial one); "fails-at-3" returns an error on its 4th update; "throws" throws.
vision::TrackerRegistry test_registry() {
  vision::TrackerRegistry r;
  add(r, "still", [](int, const cv::Rect2d& b) -> Result<vision::TrackOutput> { return out(b); });
  add(r, "lost-after-2", [](int i, const cv::Rect2d& b) -> Result<vision::TrackOutput> {
    return out(b, i >= 2 ? vision::TrackStatus::kLost : vision::TrackStatus::kTracking);
  });
  add(r, "fails-at-3", [](int i, const cv::Rect2d& b) -> Result<vision::TrackOutput> {
    if (i == 3) return make_error(ErrorCode::kInternal, "scripted update failure");
    return out(b);
  });
  add(r, "throws", [](int i, const cv::Rect2d& b) -> Result<vision::TrackOutput> {
    if (i == 1) throw std::runtime_error("scripted exception");
    return out(b);
  });
  add(r, "bad-init", [](int, const cv::Rect2d& b) -> Result<vision::TrackOutput> { return out(b); }, true);
  return r;
}

std::string still_boxes(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "4,4,10,8\n";
  return s;
}

TEST(ResolveTrackers, UnknownNamesListTheKnownOnes) {
  const auto r = test_registry();
  auto all = resolve_trackers(r, {});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 5u);
  auto dup = resolve_trackers(r, {"still", "still", "throws"});
  ASSERT_TRUE(dup.ok());
  EXPECT_EQ(*dup, (std::vector<std::string>{"still", "throws"}));
  auto bad = resolve_trackers(r, {"still", "nope", "kcf2"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("unknown tracker 'nope', 'kcf2'"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("known trackers: bad-init, fails-at-3, lost-after-2, still, throws"), std::string::npos);
}

TEST(RunBenchmark, UnknownTrackerFailsBeforeAnyWork) {
  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"nope"};
  auto res = run_benchmark(r, "/nonexistent/dataset", opt);  // the tracker check comes first
  ASSERT_FALSE(res.ok());
  EXPECT_NE(res.error().message.find("unknown tracker 'nope'"), std::string::npos);
}

TEST(RunBenchmark, FailingSequencesAreReportedAndOthersKept) {
  TempDir dir("run_failures");
  test::write_plain_frames(dir.path() / "a_good" / "img", 6);
  write_text(dir.path() / "a_good" / "groundtruth_rect.txt", still_boxes(6));
  test::write_plain_frames(dir.path() / "b_short_gt" / "img", 6);
  write_text(dir.path() / "b_short_gt" / "groundtruth_rect.txt", still_boxes(5));
  test::write_plain_frames(dir.path() / "c_corrupt" / "img", 6);
  write_text(dir.path() / "c_corrupt" / "groundtruth_rect.txt", still_boxes(6));
  write_text(dir.path() / "c_corrupt" / "img" / "0004.jpg", "not a jpeg at all");
  write_text(dir.path() / "d_no_frames" / "groundtruth_rect.txt", still_boxes(6));

  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"still"};
  std::vector<ProgressEvent::Kind> events;
  std::vector<std::string> failed_messages;
  auto res = run_benchmark(r, dir.str(), opt, [&](const ProgressEvent& e) {
    events.push_back(e.kind);
    if (e.kind == ProgressEvent::Kind::kSequenceFailed) failed_messages.push_back(e.message);
    EXPECT_EQ(e.sequence_count, 4);
  });
  ASSERT_TRUE(res.ok()) << res.error().message;
  ASSERT_EQ(res->sequences.size(), 4u);
  EXPECT_EQ(res->failed_sequences(), 3);
  EXPECT_FALSE(res->sequences[0].error.has_value());
  ASSERT_TRUE(res->sequences[1].error.has_value());
  EXPECT_NE(res->sequences[1].error->find("has 5 boxes but"), std::string::npos) << *res->sequences[1].error;
  ASSERT_TRUE(res->sequences[2].error.has_value());
  EXPECT_NE(res->sequences[2].error->find("0004.jpg (frame 3)"), std::string::npos) << *res->sequences[2].error;
  ASSERT_TRUE(res->sequences[3].error.has_value());
  EXPECT_NE(res->sequences[3].error->find("no frames found"), std::string::npos);
  EXPECT_EQ(failed_messages.size(), 3u);
  // The good sequence is fully evaluated: a still target tracked by a still tracker.
  const auto& good = res->sequences[0];
  ASSERT_EQ(good.runs.size(), 1u);
  EXPECT_NEAR(good.runs[0].metrics.auc, 20.0 / 21.0, 1e-12);
  EXPECT_EQ(good.runs[0].timing.updates, 5);
  ASSERT_EQ(res->overall.size(), 1u);
  EXPECT_EQ(res->overall[0].sequences, 1);
  EXPECT_NEAR(res->overall[0].mean.auc, 20.0 / 21.0, 1e-12);
}

TEST(RunBenchmark, TrackerErrorsAreRecordedPerPair) {
  TempDir dir("run_tracker_errors");
  for (const char* s : {"s1", "s2"}) {
    test::write_plain_frames(dir.path() / s / "img", 8);
    write_text(dir.path() / s / "groundtruth_rect.txt", still_boxes(8));
  }
  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"still", "fails-at-3", "throws", "bad-init"};
  auto res = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(res.ok()) << res.error().message;
  ASSERT_EQ(res->sequences.size(), 2u);
  for (const auto& seq : res->sequences) {
    ASSERT_EQ(seq.runs.size(), 4u);
    EXPECT_FALSE(seq.runs[0].error.has_value());
    ASSERT_TRUE(seq.runs[1].error.has_value());
    EXPECT_NE(seq.runs[1].error->find("update on frame 4 (0005.jpg) failed: scripted update failure"), std::string::npos)
        << *seq.runs[1].error;
    // Frames 0-3 tracked (init + 3 updates), 4-7 count as no prediction.
    EXPECT_EQ(seq.runs[1].metrics.predicted_frames, 4);
    EXPECT_EQ(seq.runs[1].frames[4].state, FrameState::kError);
    ASSERT_TRUE(seq.runs[2].error.has_value());
    EXPECT_NE(seq.runs[2].error->find("scripted exception"), std::string::npos);
    ASSERT_TRUE(seq.runs[3].error.has_value());
    EXPECT_NE(seq.runs[3].error->find("init on frame 0"), std::string::npos);
    EXPECT_EQ(seq.runs[3].metrics.predicted_frames, 0);
  }
  EXPECT_EQ(res->overall[0].errors, 0);
  EXPECT_EQ(res->overall[1].errors, 2);
  EXPECT_EQ(res->overall[1].sequences, 2);
  EXPECT_NEAR(res->overall[1].mean.precision_20px, 0.5, 1e-12);
}

TEST(RunBenchmark, LostReportsAndStateAccuracy) {
  // 6 frames; the target is absent in frames 3-5; the tracker reports lost from frame 3 on.
  TempDir dir("run_lost");
  test::write_plain_frames(dir.path() / "img", 6);
  write_text(dir.path() / "groundtruth_rect.txt", "4,4,10,8\n4,4,10,8\n4,4,10,8\nNaN,NaN,NaN,NaN\nNaN,NaN,NaN,NaN\nNaN,NaN,NaN,NaN\n");
  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"lost-after-2", "still"};
  auto empty = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(empty.ok()) << empty.error().message;
  const auto& lost = empty->sequences[0].runs[0];
  EXPECT_EQ(lost.lost_frames, 3);
  EXPECT_DOUBLE_EQ(lost.metrics.state_accuracy, 1.0);  // exact on present frames, silent on absent ones
  EXPECT_EQ(lost.metrics.predicted_frames, 3);
  EXPECT_DOUBLE_EQ(lost.metrics.precision_20px, 0.5);  // absent frames stay in the denominator
  ASSERT_EQ(lost.absences.size(), 1u);
  EXPECT_EQ(lost.absences[0].first_frame, 3);
  EXPECT_EQ(lost.absences[0].silent_frames, 3);
  EXPECT_FALSE(lost.absences[0].target_returns);
  const auto& still = empty->sequences[0].runs[1];
  EXPECT_DOUBLE_EQ(still.metrics.state_accuracy, 0.5);  // a box on absent frames scores 0 there
  EXPECT_DOUBLE_EQ(still.metrics.precision_20px, 0.5);

  opt.lost_box = LostBoxPolicy::kKeep;
  auto keep = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(keep.ok());
  EXPECT_DOUBLE_EQ(keep->sequences[0].runs[0].metrics.state_accuracy, 0.5);
  EXPECT_EQ(keep->sequences[0].runs[0].metrics.predicted_frames, 6);
}

TEST(RunBenchmark, InitialisesOnTheFirstFrameWithAGroundTruthBox) {
  TempDir dir("run_late_init");
  test::write_plain_frames(dir.path() / "img", 5);
  write_text(dir.path() / "groundtruth_rect.txt", "0,0,0,0\nNaN,NaN,NaN,NaN\n4,4,10,8\n4,4,10,8\n4,4,10,8\n");
  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"still"};
  auto res = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(res.ok());
  const auto& seq = res->sequences[0];
  EXPECT_EQ(seq.init_frame, 2);
  EXPECT_EQ(seq.runs[0].frames[0].state, FrameState::kNotStarted);
  EXPECT_EQ(seq.runs[0].frames[2].state, FrameState::kInit);
  EXPECT_EQ(seq.runs[0].timing.updates, 2);
  EXPECT_DOUBLE_EQ(seq.runs[0].metrics.state_accuracy, 1.0);

  write_text(dir.path() / "groundtruth_rect.txt", "0,0,0,0\n0,0,0,0\n0,0,0,0\n0,0,0,0\n0,0,0,0\n");
  auto none = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(none.ok());
  ASSERT_TRUE(none->sequences[0].error.has_value());
  EXPECT_NE(none->sequences[0].error->find("no frame has a ground-truth box"), std::string::npos);
}

TEST(RunBenchmark, FiltersAndMaxFrames) {
  TempDir dir("run_filter");
  for (const char* s : {"ds/alpha", "ds/beta", "ds/gamma"}) {
    test::write_plain_frames(dir.path() / s / "img", 6);
    write_text(dir.path() / s / "groundtruth_rect.txt", still_boxes(6));
  }
  const auto r = test_registry();
  BenchOptions opt;
  opt.trackers = {"still"};
  opt.sequence_filters = {"alp", "gam"};
  opt.max_frames = 4;
  auto res = run_benchmark(r, dir.str(), opt);
  ASSERT_TRUE(res.ok()) << res.error().message;
  ASSERT_EQ(res->sequences.size(), 2u);
  EXPECT_EQ(res->sequences[0].spec.name, "ds/alpha");
  EXPECT_EQ(res->sequences[1].spec.name, "ds/gamma");
  EXPECT_EQ(res->sequences[0].frames, 4);
  EXPECT_EQ(res->sequences[0].total_frames, 6);
  opt.sequence_filters = {"zeta"};
  auto none = run_benchmark(r, dir.str(), opt);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no sequence name contains"), std::string::npos);
}

TEST(RunTracker, EveryTrackerSeesTheSameDecodedFrames) {
  TempDir dir("run_same_frames");
  test::write_plain_frames(dir.path() / "img", 4);
  write_text(dir.path() / "groundtruth_rect.txt", still_boxes(4));
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok());
  auto seq = load_sequence(d->sequences[0]);
  ASSERT_TRUE(seq.ok());
  std::vector<const uchar*> seen_a, seen_b;
  vision::TrackerRegistry r;
  for (auto* seen : {&seen_a, &seen_b}) {
    const std::string name = seen == &seen_a ? "a" : "b";
    ASSERT_TRUE(r.add(name, "records frame data pointers", [seen](const YAML::Node&) -> Result<std::unique_ptr<vision::Tracker>> {
                   class Recorder final : public vision::Tracker {
                    public:
                     explicit Recorder(std::vector<const uchar*>* s) : s_(s) {}
                     [[nodiscard]] std::string name() const override { return "recorder"; }
                     Status init(const cv::Mat& f, Timestamp t, const cv::Rect2d& b) override {
                       s_->push_back(f.data);
                       times_.push_back(t);
                       box_ = b;
                       return {};
                     }
                     Result<vision::TrackOutput> update(const cv::Mat& f, Timestamp t,
                                                        const std::optional<vision::TrackHint>& prior = std::nullopt) override {
                       s_->push_back(f.data);
                       times_.push_back(t);
                       // The benchmark runs a tracker as the closed loop does, minus the prior: frame
                       // i at i / fps s.
                       if (prior || t != Timestamp::from_ns(static_cast<int64_t>(times_.size() - 1) * 100'000'000))
                         return make_error(ErrorCode::kInternal, "unexpected prior or capture time");
                       return out(box_);
                     }

                    private:
                     std::vector<Timestamp> times_;
                     std::vector<const uchar*>* s_;
                     cv::Rect2d box_;
                   };
                   return std::unique_ptr<vision::Tracker>(std::make_unique<Recorder>(seen));
                 }).ok());
  }
  EXPECT_FALSE(run_tracker(r, "a", *seq, 0, LostBoxPolicy::kEmpty, 10.0).error);
  EXPECT_FALSE(run_tracker(r, "b", *seq, 0, LostBoxPolicy::kEmpty, 10.0).error);
  ASSERT_EQ(seen_a.size(), 4u);
  EXPECT_EQ(seen_a, seen_b);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(seen_a[i], seq->frames[i].data);
}

}  // namespace
}  // namespace skytrack::eval

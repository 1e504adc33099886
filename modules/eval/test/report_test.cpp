#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "skytrack/eval/report.hpp"
#include "test_util.hpp"

namespace skytrack::eval {
namespace fs = std::filesystem;
namespace {

using test::TempDir;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int count_lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

ReportContext context_for_tests() {
  ReportContext ctx;
  ctx.command = "skytrack bench --dataset synthetic --output out";
  ctx.generated_utc = utc_now_iso8601();
  ctx.machine = describe_machine();
  ctx.threads = 1;
  ctx.plot_script = std::string(SKYTRACK_SOURCE_DIR) + "/scripts/plot_bench.py";
  ctx.python = {"python3", "/usr/bin/python3"};
  return ctx;
}

// End to end on a tiny synthetic dataset (a textured square moving with known velocity; one sequence
// with the target absent for a few frames, one unreadable) with real OpenCV trackers: every output.
TEST(Report, EndToEndBenchOnASyntheticDataset) {
  TempDir data("report_data");
  test::write_moving_square(data.path() / "synthetic" / "right", 24, 1.5, 0.5, 7);
  test::write_moving_square(data.path() / "synthetic" / "down_absent", 24, 0.5, 1.0, 8, {10, 11, 12});
  test::write_text(data.path() / "synthetic" / "broken" / "groundtruth_rect.txt", "1,2,3,4\n");
  test::write_plain_frames(data.path() / "synthetic" / "broken" / "img", 3);

  vision::TrackerRegistry registry;
  vision::register_opencv_trackers(registry);
  BenchOptions opt;
  opt.trackers = {"opencv-kcf", "opencv-csrt", "opencv-mosse"};
  int progress_events = 0;
  auto res = run_benchmark(registry, data.str(), opt, [&](const ProgressEvent&) { ++progress_events; });
  ASSERT_TRUE(res.ok()) << res.error().message;
  EXPECT_GT(progress_events, 0);
  ASSERT_EQ(res->sequences.size(), 3u);
  EXPECT_EQ(res->failed_sequences(), 1);
  ASSERT_EQ(res->overall.size(), 3u);
  for (const auto& s : res->overall) {
    EXPECT_EQ(s.sequences, 2) << s.tracker;
    EXPECT_EQ(s.errors, 0) << s.tracker;
    EXPECT_EQ(s.timing.updates, 2 * 23) << s.tracker;
  }
  // CSRT follows a textured square translating by 1.6 px/frame on a static background.
  const auto& right = res->sequences[2];
  ASSERT_EQ(right.spec.name, "synthetic/right");
  EXPECT_GT(right.runs[1].metrics.auc, 0.5) << "opencv-csrt";

  TempDir out("report_out");
  const ReportContext ctx = context_for_tests();
  auto written = write_report(*res, ctx, out.str());
  ASSERT_TRUE(written.ok()) << written.error().message;

  for (const char* f : {"summary.md", "summary.json", "overall.csv", "per_sequence.csv", "curves.json"})
    EXPECT_TRUE(fs::is_regular_file(out.path() / f)) << f;
  if (test::python_has_matplotlib()) {
    EXPECT_TRUE(written->warnings.empty()) << written->warnings.front();
    for (const char* f : {"success.png", "precision.png", "norm_precision.png", "confident_wrong.png"}) {
      EXPECT_TRUE(fs::is_regular_file(out.path() / f)) << f;
      EXPECT_GT(fs::file_size(out.path() / f), 1000u) << f;
    }
  } else {
    ASSERT_FALSE(written->warnings.empty());
    EXPECT_NE(written->warnings[0].find("plots"), std::string::npos);
  }

  // Per-frame predictions: header + one row per frame, first row the initial box.
  for (const char* t : {"opencv-kcf", "opencv-csrt", "opencv-mosse"}) {
    const fs::path csv = out.path() / "results" / t / "synthetic" / "down_absent.csv";
    ASSERT_TRUE(fs::is_regular_file(csv)) << csv;
    EXPECT_EQ(count_lines(csv), 25);
    const std::string text = read(csv);
    EXPECT_EQ(text.rfind("frame,x,y,w,h,confidence,status\n0,20.000,20.000,16.000,16.000,1.0000,init\n", 0), 0u) << text.substr(0, 120);
  }
  EXPECT_FALSE(fs::exists(out.path() / "results" / "opencv-kcf" / "synthetic" / "broken.csv"));

  // CSV tables: overall has mean + pooled rows per tracker; per_sequence one row per pair.
  EXPECT_EQ(count_lines(out.path() / "overall.csv"), 1 + 2 * 3);
  EXPECT_EQ(count_lines(out.path() / "per_sequence.csv"), 1 + 3 * 3);
  const std::string per_seq = read(out.path() / "per_sequence.csv");
  EXPECT_NE(per_seq.find("sequence failed:"), std::string::npos);

  // JSON agrees with the in-memory result.
  const auto j = nlohmann::json::parse(read(out.path() / "summary.json"));
  EXPECT_EQ(j["sequences_evaluated"], 2);
  EXPECT_EQ(j["sequences_failed"], 1);
  EXPECT_EQ(j["overall"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["overall"][1]["mean"]["success_auc"].get<double>(), res->overall[1].mean.auc);
  EXPECT_EQ(j["overall"][0]["mean"]["curves"]["success"].size(), 21u);
  EXPECT_EQ(j["sequences"][1]["absent_frames"], 3);
  const auto curves = nlohmann::json::parse(read(out.path() / "curves.json"));
  EXPECT_EQ(curves["trackers"].size(), 3u);
  EXPECT_EQ(curves["thresholds"]["precision_px"].size(), 51u);

  // Markdown: the command, the overall table, the failure, per-sequence tables.
  const std::string md = read(out.path() / "summary.md");
  EXPECT_NE(md.find(ctx.command), std::string::npos);
  EXPECT_NE(md.find("## Overall, mean over 2 sequences"), std::string::npos);
  EXPECT_NE(md.find("| opencv-csrt |"), std::string::npos);
  EXPECT_NE(md.find("sequence `synthetic/broken`"), std::string::npos);
  EXPECT_NE(md.find("### Success AUC"), std::string::npos);
  EXPECT_NE(md.find("OpenCV threads: 1"), std::string::npos);
  EXPECT_NE(md.find("### Confident-wrong frames"), std::string::npos);
  EXPECT_NE(md.find("| Confident-wrong frames | Failures, time to recover |"), std::string::npos);
  // The runner records statuses, so the report fills the confident-wrong metrics of every run.
  EXPECT_TRUE(j["overall"][0]["mean"]["confident_wrong_fraction"].is_number());
  EXPECT_TRUE(j["sequences"][1]["runs"][0]["metrics"]["confident_wrong_frames"].is_number());
  // Every CSV row has as many fields as its header (no field here holds a comma).
  for (const char* f : {"overall.csv", "per_sequence.csv"}) {
    std::ifstream in(out.path() / f);
    std::string line;
    std::getline(in, line);
    const auto fields = std::count(line.begin(), line.end(), ',');
    while (std::getline(in, line)) {
      if (line.find('"') == std::string::npos) {
        EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << f << ": " << line;
      }
    }
  }
}

// A hand-built run with known answers: 6 present frames, init, then tracking on a wrong box (a
// confident-wrong frame, failure 1 starts), uncertain on it, lost, tracking on target (recovered
// after 3 frames), tracking on a wrong box to the end (confident-wrong, never recovered).
TEST(Report, ConfidentWrongAndTimeToRecoverOfAHandBuiltRun) {
  const cv::Rect2d g(10, 10, 20, 20), far(40, 40, 20, 20);  // IoU 0
  SequenceRun seq;
  seq.spec.name = "hand/built";
  seq.gt.boxes = std::vector<MaybeBox>(6, g);
  seq.frames = seq.total_frames = 6;
  seq.size = cv::Size(100, 100);
  TrackerRun run;
  run.tracker = "hand";
  const std::vector<std::pair<FrameState, cv::Rect2d>> frames = {{FrameState::kInit, g},       {FrameState::kTracking, far},
                                                                 {FrameState::kUncertain, far}, {FrameState::kLost, far},
                                                                 {FrameState::kTracking, g},    {FrameState::kTracking, far}};
  for (const auto& [state, box] : frames) {
    FrameRecord rec;
    rec.state = state;
    rec.box_px = box;
    run.frames.push_back(rec);
  }
  run.predictions = predictions_of(run.frames, LostBoxPolicy::kEmpty);
  run.metrics = compute_metrics(seq.gt.boxes, run.predictions);  // as the runner scores: no statuses
  EXPECT_FALSE(run.metrics.confident_wrong_frames.has_value());
  seq.runs.push_back(run);
  BenchResult result;
  result.dataset = "hand";
  result.trackers = {"hand"};
  result.sequences.push_back(seq);
  result.overall = summarise_benchmark(result.sequences, result.trackers);

  EXPECT_EQ(output_statuses(run.frames),
            (std::vector<OutputStatus>{OutputStatus::kTracking, OutputStatus::kTracking, OutputStatus::kUncertain,
                                       OutputStatus::kLost, OutputStatus::kTracking, OutputStatus::kTracking}));
  BenchResult filled = result;
  fill_confident_wrong(filled);
  const Metrics& m = filled.sequences[0].runs[0].metrics;
  ASSERT_TRUE(m.confident_wrong_frames.has_value());
  EXPECT_EQ(*m.confident_wrong_frames, 2);
  EXPECT_DOUBLE_EQ(*m.confident_wrong_fraction, 2.0 / 6.0);
  EXPECT_EQ(*filled.overall[0].mean.confident_wrong_frames, 2);
  EXPECT_DOUBLE_EQ(*filled.overall[0].pooled.confident_wrong_fraction, 2.0 / 6.0);
  // Failures come from the runner's own scoring (no status needed).
  EXPECT_EQ(m.failures, 2);
  EXPECT_EQ(m.recovered_failures, 1);
  EXPECT_EQ(m.unrecovered_failures, 1);
  EXPECT_EQ(m.recovery_frames, (std::vector<int>{3}));
  EXPECT_EQ(filled.overall[0].pooled.failures, 2);
  EXPECT_DOUBLE_EQ(*filled.overall[0].mean.median_recovery_frames, 3.0);

  TempDir out("report_hand_out");
  ReportContext ctx = context_for_tests();
  ctx.plot_script.clear();
  ctx.frame_rate_hz = 25.0;
  auto written = write_report(result, ctx, out.str());
  ASSERT_TRUE(written.ok()) << written.error().message;
  const auto j = nlohmann::json::parse(read(out.path() / "summary.json"));
  const auto& jm = j["sequences"][0]["runs"][0]["metrics"];
  EXPECT_EQ(jm["confident_wrong_frames"], 2);
  EXPECT_EQ(jm["failures"], 2);
  EXPECT_EQ(jm["unrecovered_failures"], 1);
  EXPECT_DOUBLE_EQ(jm["median_recovery_s"].get<double>(), 3.0 / 25.0);
  EXPECT_DOUBLE_EQ(j["overall"][0]["mean"]["confident_wrong_fraction"].get<double>(), 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(j["frame_rate_hz"].get<double>(), 25.0);
  const std::string md = read(out.path() / "summary.md");
  EXPECT_NE(md.find("| 2 (33.3%) | 2 (1 never), median 3.0 fr = 0.12 s |"), std::string::npos) << md;
  const std::string csv = read(out.path() / "per_sequence.csv");
  EXPECT_NE(csv.find(",2,0.333333,2,1,1,3.000,3.000,0.1200,0.1200,"), std::string::npos) << csv;
}

TEST(Report, MissingPlotScriptOrInterpreterIsAWarningNotAnError) {
  TempDir data("report_noplot_data");
  test::write_moving_square(data.path() / "seq", 6, 1.0, 0.0, 3);
  vision::TrackerRegistry registry;
  vision::register_opencv_trackers(registry);
  BenchOptions opt;
  opt.trackers = {"opencv-mosse"};
  auto res = run_benchmark(registry, data.str(), opt);
  ASSERT_TRUE(res.ok()) << res.error().message;

  TempDir out("report_noplot_out");
  ReportContext ctx = context_for_tests();
  ctx.python = {"/nonexistent/python3"};
  auto written = write_report(*res, ctx, out.str());
  ASSERT_TRUE(written.ok()) << written.error().message;
  ASSERT_EQ(written->warnings.size(), 1u);
  EXPECT_NE(written->warnings[0].find("/nonexistent/python3"), std::string::npos) << written->warnings[0];
  EXPECT_TRUE(fs::is_regular_file(out.path() / "summary.md"));
  EXPECT_NE(read(out.path() / "summary.md").find("Plots not drawn"), std::string::npos);

  ctx.plot_script = "/nonexistent/plot_bench.py";
  auto no_script = write_report(*res, ctx, out.str());
  ASSERT_TRUE(no_script.ok());
  ASSERT_EQ(no_script->warnings.size(), 1u);
  EXPECT_NE(no_script->warnings[0].find("plot script not found"), std::string::npos);

  auto unwritable = write_report(*res, ctx, "/proc/skytrack-cannot-write-here");
  EXPECT_FALSE(unwritable.ok());
}

}  // namespace
}  // namespace skytrack::eval

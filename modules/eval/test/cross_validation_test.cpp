// Cross-validation (issue 18 item 1): groups, folds, grid files, and the selection on the training
// groups alone, on fake score tables where the best training point is not the best held-out one.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "skytrack/core/params.hpp"
#include "skytrack/eval/cross_validation.hpp"
#include "test_util.hpp"

namespace skytrack::eval {
namespace fs = std::filesystem;
namespace {

using test::TempDir;
using test::write_text;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- groups, splits, folds --------------------------------------------------------------------

TEST(CvGroups, DefaultGroupIsTheDatasetFolder) {
  EXPECT_EQ(default_group_of("uav123_10fps/person9"), "uav123_10fps");
  EXPECT_EQ(default_group_of("antiuav/video_4/IR"), "antiuav");
  EXPECT_EQ(default_group_of("person9"), "person9");
}

TEST(CvGroups, GroupsFileParsesAndNamesTheBadLine) {
  TempDir dir("cv_groups");
  write_text(dir.path() / "ok.txt", "# comment\n\nA  ds/a1   # trailing\nA ds/a2\nB ds/b1\n");
  auto g = load_groups_file((dir.path() / "ok.txt").string());
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->size(), 3u);
  EXPECT_EQ(g->at("ds/a2"), "A");
  EXPECT_EQ(g->at("ds/b1"), "B");

  write_text(dir.path() / "three.txt", "A ds/a1\nA ds/a2 extra\n");
  auto bad = load_groups_file((dir.path() / "three.txt").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("three.txt:2"), std::string::npos) << bad.error().message;
  write_text(dir.path() / "twice.txt", "A ds/a1\nB ds/a1\n");
  auto twice = load_groups_file((dir.path() / "twice.txt").string());
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().message.find("twice.txt:2: sequence 'ds/a1' is already in group 'A'"), std::string::npos)
      << twice.error().message;
  EXPECT_FALSE(load_groups_file((dir.path() / "missing.txt").string()).ok());
}

TEST(CvGroups, SplitFileParsesAndRejectsDuplicates) {
  TempDir dir("cv_split");
  write_text(dir.path() / "h.txt", "# held out\nds/a1\n  ds/b1  \n");
  auto s = load_split_file((dir.path() / "h.txt").string());
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(*s, (std::vector<std::string>{"ds/a1", "ds/b1"}));
  write_text(dir.path() / "d.txt", "ds/a1\nds/a1\n");
  auto d = load_split_file((dir.path() / "d.txt").string());
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("d.txt:2"), std::string::npos);
  write_text(dir.path() / "e.txt", "# nothing\n");
  EXPECT_FALSE(load_split_file((dir.path() / "e.txt").string()).ok());
  auto unknown = check_names_known({"ds/a1", "ds/zz"}, {"ds/a1", "ds/b1"}, "--exclude-split h.txt");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("'ds/zz'"), std::string::npos) << unknown.error().message;
}

TEST(CvFolds, LeaveOneGroupOut) {
  const std::vector<std::string> names = {"x/a1", "x/a2", "y/b1", "z/c1", "z/c2"};
  SequenceGroups g;
  for (const auto& n : names) g[n] = default_group_of(n);
  auto folds = make_folds(names, {0, 1, 2, 3, 4}, g);
  ASSERT_TRUE(folds.ok()) << folds.error().message;
  ASSERT_EQ(folds->size(), 3u);
  EXPECT_EQ((*folds)[0].group, "x");
  EXPECT_EQ((*folds)[0].held_out, (std::vector<int>{0, 1}));
  EXPECT_EQ((*folds)[0].training, (std::vector<int>{2, 3, 4}));
  EXPECT_EQ((*folds)[1].held_out, (std::vector<int>{2}));
  EXPECT_EQ((*folds)[2].training, (std::vector<int>{0, 1, 2}));
  // Every sequence is held out exactly once and never trained on in its own fold.
  std::vector<int> count(names.size(), 0);
  for (const auto& f : *folds)
    for (int s : f.held_out) {
      ++count[static_cast<std::size_t>(s)];
      EXPECT_EQ(std::count(f.training.begin(), f.training.end(), s), 0);
    }
  EXPECT_EQ(count, std::vector<int>(names.size(), 1));
  // Sequences outside cv_sequences (a held-out split) are in no fold at all.
  auto without = make_folds(names, {0, 1, 3, 4}, g);
  ASSERT_TRUE(without.ok());
  ASSERT_EQ(without->size(), 2u);
  for (const auto& f : *without) {
    EXPECT_EQ(std::count(f.training.begin(), f.training.end(), 2), 0);
    EXPECT_EQ(std::count(f.held_out.begin(), f.held_out.end(), 2), 0);
  }
  auto one = make_folds(names, {0, 1}, g);
  ASSERT_FALSE(one.ok());
  EXPECT_NE(one.error().message.find("at least two sequence groups"), std::string::npos);
  g.erase("y/b1");
  auto missing = make_folds(names, {0, 1, 2, 3, 4}, g);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("'y/b1' is in no group"), std::string::npos);
}

// ---- grids ------------------------------------------------------------------------------------

// A tracker whose parameters load through the project's loader, so a grid is checked as
// `--tracker-config` would be. Its box is the initial box shifted right by `offset_px`.
struct FakeParams {
  double offset_px = 0.0;  // shift of the reported box
  bool lose = false;       // report lost on every update
  struct Inner {
    int k = 1;
    template <class V>
    void visit(V& v) {
      v.field("k", k, 0, 10);
    }
  } inner;
  template <class V>
  void visit(V& v) {
    v.field("offset_px", offset_px, 0.0, 100.0);
    v.field("lose", lose);
    v.section("inner", inner);
  }
};

class OffsetTracker final : public vision::Tracker {
 public:
  explicit OffsetTracker(FakeParams p) : p_(p) {}
  [[nodiscard]] std::string name() const override { return "offset"; }
  Status init(const cv::Mat& frame, Timestamp, const cv::Rect2d& box) override {
    if (auto s = vision::validate_init(frame, box); !s) return s;
    box_ = box;
    return {};
  }
  Result<vision::TrackOutput> update(const cv::Mat&, Timestamp, const std::optional<vision::TrackHint>& = std::nullopt) override {
    vision::TrackOutput o;
    o.box_px = box_ + cv::Point2d(p_.offset_px, 0.0);
    o.confidence = 0.9;
    o.status = p_.lose ? vision::TrackStatus::kLost : vision::TrackStatus::kTracking;
    return o;
  }

 private:
  FakeParams p_;
  cv::Rect2d box_;
};

vision::TrackerRegistry fake_registry() {
  vision::TrackerRegistry r;
  EXPECT_TRUE(r.add("offset", "test tracker", [](const YAML::Node& n) -> Result<std::unique_ptr<vision::Tracker>> {
                 auto p = load_params<FakeParams>(n ? n : YAML::Node(YAML::NodeType::Map), "offset parameters");
                 if (!p) return p.error();
                 return std::unique_ptr<vision::Tracker>(std::make_unique<OffsetTracker>(*p));
               }).ok());
  return r;
}

TEST(CvGrid, ExpandsFirstKeySlowestWithNestedKeys) {
  TempDir dir("cv_grid_ok");
  write_text(dir.path() / "g.yaml", "tracker: offset\nparams:\n  offset_px: [0, 2]\n  inner.k: [1, 3, 5]\n");
  const auto r = fake_registry();
  auto g = load_grid_file((dir.path() / "g.yaml").string(), r);
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_EQ(g->tracker, "offset");
  ASSERT_EQ(g->points.size(), 6u);
  EXPECT_EQ(g->points[0].label, "offset_px=0,inner.k=1");
  EXPECT_EQ(g->points[1].label, "offset_px=0,inner.k=3");
  EXPECT_EQ(g->points[3].label, "offset_px=2,inner.k=1");
  EXPECT_EQ(g->points[5].params["inner"]["k"].as<int>(), 5);
  EXPECT_EQ(g->points[5].params["offset_px"].as<double>(), 2.0);
}

TEST(CvGrid, BadFilesNameTheKey) {
  TempDir dir("cv_grid_bad");
  const auto r = fake_registry();
  const auto error_of = [&](const std::string& text) {
    write_text(dir.path() / "g.yaml", text);
    auto g = load_grid_file((dir.path() / "g.yaml").string(), r);
    return g.ok() ? std::string("(accepted)") : g.error().message;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"params:\n  offset_px: [1]\n", "key 'tracker'"},
      {"tracker: nosuch\nparams:\n  offset_px: [1]\n", "unknown tracker 'nosuch'"},
      {"tracker: offset\n", "key 'params'"},
      {"tracker: offset\nparams: [1, 2]\n", "key 'params'"},
      {"tracker: offset\nparams:\n  offset_px: 1\n", "key 'params.offset_px': expected a non-empty list"},
      {"tracker: offset\nparams:\n  offset_px: []\n", "key 'params.offset_px': expected a non-empty list"},
      {"tracker: offset\nparams:\n  offset_px: [1, 1]\n", "key 'params.offset_px': value 1 is listed twice"},
      {"tracker: offset\nparams:\n  offset_px: [[1]]\n", "key 'params.offset_px': every value must be a scalar"},
      {"tracker: offset\nparams:\n  offset_px: [1]\ngrid: 3\n", "unknown key 'grid'"},
      {"tracker: offset\nparams:\n  offset_pxx: [1]\n", "unknown key 'offset_pxx'"},
      {"tracker: offset\nparams:\n  offset_px: [1, 500]\n", "offset_px"},
      {"tracker: offset\nparams:\n  inner.k: [2, 11]\n", "inner.k"},
      {"tracker: offset\nparams:\n  lose: [true, maybe]\n", "lose"},
      {"tracker: [offset\n", "g.yaml"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string msg = error_of(text);
    EXPECT_NE(msg.find(expected), std::string::npos) << "grid:\n" << text << "message: " << msg;
    EXPECT_NE(msg.find("g.yaml"), std::string::npos) << msg;
  }
  // An out-of-range value also names the point it is in.
  EXPECT_NE(error_of("tracker: offset\nparams:\n  offset_px: [1, 500]\n").find("point {offset_px=500}"), std::string::npos);
}

// ---- selection --------------------------------------------------------------------------------

ScoreTable table_of(const std::vector<std::string>& sequences, const std::vector<std::vector<double>>& auc) {
  ScoreTable t;
  t.sequences = sequences;
  for (std::size_t c = 0; c < auc.size(); ++c) {
    t.configs.push_back(Config{"fake", 0, static_cast<int>(c), "p" + std::to_string(c), YAML::Node()});
    std::vector<std::optional<SequenceScore>> row;
    for (double a : auc[c]) {
      SequenceScore s;
      s.auc = a;
      row.push_back(s);
    }
    t.scores.push_back(row);
  }
  return t;
}

SequenceGroups groups_of(const std::vector<std::string>& names) {
  SequenceGroups g;
  for (const auto& n : names) g[n] = default_group_of(n);
  return g;
}

TEST(CvSelection, ChoosesOnTrainingGroupsOnlyNeverOnTheHeldOutOne) {
  // Sequences A/1 A/2 | B/1 | C/1 C/2. p1 is superb on group A only; p0 is steady everywhere; p2
  // is best on B and C. Held out A, the training groups B and C pick p2 although p1 would score
  // 0.95 on A; held out B, A and C pick p1 (A's two sequences outweigh), though p2 is best on B.
  const std::vector<std::string> seqs = {"A/1", "A/2", "B/1", "C/1", "C/2"};
  //                                       A/1   A/2   B/1   C/1   C/2
  const auto table = table_of(seqs, {{0.50, 0.50, 0.50, 0.50, 0.50},    // p0
                                     {0.95, 0.95, 0.10, 0.50, 0.50},    // p1
                                     {0.20, 0.20, 0.70, 0.60, 0.60}});  // p2
  auto cv = cross_validate(table, groups_of(seqs), {}, {{0, {0, 1, 2}}});
  ASSERT_TRUE(cv.ok()) << cv.error().message;
  ASSERT_EQ(cv->trackers.size(), 1u);
  const auto& t = cv->trackers[0];
  ASSERT_EQ(t.folds.size(), 3u);
  // Fold A: training B/1, C/1, C/2: p0 0.5, p1 0.367, p2 0.633 -> p2; on A it scores 0.2 (p1: 0.95).
  EXPECT_EQ(t.folds[0].group, "A");
  EXPECT_EQ(t.folds[0].chosen, 2);
  EXPECT_NEAR(t.folds[0].training_auc, (0.7 + 0.6 + 0.6) / 3, 1e-12);
  EXPECT_NEAR(*t.folds[0].held_out_auc, 0.20, 1e-12);
  // Fold B: training A and C: p0 0.5, p1 0.72, p2 0.36 -> p1; on B it scores 0.1 (p2: 0.7).
  EXPECT_EQ(t.folds[1].chosen, 1);
  EXPECT_NEAR(t.folds[1].training_auc, (0.95 * 2 + 0.5 * 2) / 4, 1e-12);
  EXPECT_NEAR(*t.folds[1].held_out_auc, 0.10, 1e-12);
  // Fold C: training A and B: p0 0.5, p1 0.667, p2 0.367 -> p1; on C 0.5 (p2: 0.6).
  EXPECT_EQ(t.folds[2].chosen, 1);
  EXPECT_NEAR(*t.folds[2].held_out_auc, 0.50, 1e-12);
  // Cross-validated: A/1 A/2 by p2, B/1 by p1, C/1 C/2 by p1.
  EXPECT_NEAR(*t.cv_auc_sequences, (0.2 + 0.2 + 0.1 + 0.5 + 0.5) / 5, 1e-12);
  EXPECT_NEAR(*t.cv_auc_folds, (0.2 + 0.1 + 0.5) / 3, 1e-12);
  // Tuned on everything: p1 (0.6) on all five, in-sample, well above the cross-validated 0.3.
  EXPECT_EQ(t.all_chosen, 1);
  EXPECT_NEAR(t.all_auc, 0.6, 1e-12);
  EXPECT_FALSE(t.holdout_auc.has_value());
}

TEST(CvSelection, HeldOutScoresNeverChangeAChoice) {
  // Whatever the held-out group scores, the fold's choice stays: rewrite one group's scores at a
  // time to favour each point in turn and check that its fold chooses the same.
  const std::vector<std::string> seqs = {"A/1", "A/2", "B/1", "C/1", "C/2", "H/1"};
  const std::vector<std::vector<double>> base = {
      {0.5, 0.4, 0.6, 0.5, 0.3, 0.5}, {0.6, 0.2, 0.4, 0.7, 0.6, 0.1}, {0.3, 0.8, 0.5, 0.2, 0.4, 0.9}};
  const std::vector<int> holdout = {5};  // H/1: a held-out split
  auto ref = cross_validate(table_of(seqs, base), groups_of(seqs), holdout, {{0, {0, 1, 2}}});
  ASSERT_TRUE(ref.ok()) << ref.error().message;
  ASSERT_EQ(ref->folds.size(), 3u);  // H is no fold
  for (std::size_t f = 0; f < ref->folds.size(); ++f) {
    for (int favour = 0; favour < 3; ++favour) {
      auto scores = base;
      for (int s : ref->folds[f].held_out)
        for (int c = 0; c < 3; ++c) scores[static_cast<std::size_t>(c)][static_cast<std::size_t>(s)] = c == favour ? 1.0 : 0.0;
      auto cv = cross_validate(table_of(seqs, scores), groups_of(seqs), holdout, {{0, {0, 1, 2}}});
      ASSERT_TRUE(cv.ok());
      EXPECT_EQ(cv->trackers[0].folds[f].chosen, ref->trackers[0].folds[f].chosen) << "fold " << f << " favour " << favour;
    }
  }
  // The held-out split reaches no selection either: neither a fold's nor the one on everything.
  for (int favour = 0; favour < 3; ++favour) {
    auto scores = base;
    for (int c = 0; c < 3; ++c) scores[static_cast<std::size_t>(c)][5] = c == favour ? 1.0 : 0.0;
    auto cv = cross_validate(table_of(seqs, scores), groups_of(seqs), holdout, {{0, {0, 1, 2}}});
    ASSERT_TRUE(cv.ok());
    EXPECT_EQ(cv->trackers[0].all_chosen, ref->trackers[0].all_chosen);
    for (std::size_t f = 0; f < ref->folds.size(); ++f)
      EXPECT_EQ(cv->trackers[0].folds[f].chosen, ref->trackers[0].folds[f].chosen);
    EXPECT_NEAR(*cv->trackers[0].holdout_auc, ref->trackers[0].all_chosen == favour ? 1.0 : 0.0, 1e-12);
  }
}

TEST(CvSelection, TiesGoToTheFirstPointInGridOrder) {
  const std::vector<std::string> seqs = {"A/1", "B/1"};
  const auto table = table_of(seqs, {{0.4, 0.4}, {0.6, 0.6}, {0.6, 0.6}});
  auto best = select_best(table, {0, 1, 2}, {0, 1});
  ASSERT_TRUE(best.ok());
  EXPECT_EQ(best->config, 1);
  auto reversed = select_best(table, {2, 1, 0}, {0, 1});
  ASSERT_TRUE(reversed.ok());
  EXPECT_EQ(reversed->config, 2);
}

TEST(CvSelection, UntunedTrackersKeepTheirDefaultsInEveryFold) {
  const std::vector<std::string> seqs = {"A/1", "B/1", "B/2"};
  const auto table = table_of(seqs, {{0.3, 0.6, 0.9}});
  auto cv = cross_validate(table, groups_of(seqs), {}, {{-1, {0}}});
  ASSERT_TRUE(cv.ok());
  const auto& t = cv->trackers[0];
  EXPECT_EQ(t.grid, -1);
  for (const auto& f : t.folds) EXPECT_EQ(f.chosen, 0);
  EXPECT_NEAR(*t.folds[0].held_out_auc, 0.3, 1e-12);
  EXPECT_NEAR(*t.folds[1].held_out_auc, 0.75, 1e-12);
  EXPECT_NEAR(*t.cv_auc_sequences, 0.6, 1e-12);
  EXPECT_NEAR(t.all_auc, 0.6, 1e-12);
}

// ---- the run, end to end on synthetic sequences -----------------------------------------------

TEST(RunCrossValidation, TracksEachPairOnceAndReusesTheCache) {
  TempDir dir("cv_run");
  for (const char* s : {"d1/a", "d1/b", "d2/c", "d3/e"}) {
    test::write_plain_frames(dir.path() / s / "img", 5, 64, 48);
    write_text(dir.path() / s / "groundtruth_rect.txt", "10,10,20,16\n10,10,20,16\n10,10,20,16\n10,10,20,16\n10,10,20,16\n");
  }
  write_text(dir.path() / "grid.yaml", "tracker: offset\nparams:\n  offset_px: [4, 0, 12]\n");
  write_text(dir.path() / "holdout.txt", "d3/e\n");
  const auto r = fake_registry();
  auto grid = load_grid_file((dir.path() / "grid.yaml").string(), r);
  ASSERT_TRUE(grid.ok()) << grid.error().message;
  CvOptions opt;
  opt.trackers = {"offset"};  // its defaults: offset 0, the same box as the point offset_px=0 but another key
  opt.grids = {*grid};
  opt.holdout = {"d3/e"};
  opt.holdout_file = "holdout.txt";
  opt.cache_file = (dir.path() / "cache.jsonl").string();
  opt.jobs = 2;
  int progress_calls = 0;
  auto run = run_cross_validation(r, dir.str(), opt, [&](const CvProgress&) { ++progress_calls; });
  ASSERT_TRUE(run.ok()) << run.error().message;
  EXPECT_EQ(run->table.sequences, (std::vector<std::string>{"d1/a", "d1/b", "d2/c", "d3/e"}));
  EXPECT_EQ(run->table.configs.size(), 4u);  // defaults + 3 points
  EXPECT_EQ(run->evaluated, 16);
  EXPECT_EQ(run->cached, 0);
  EXPECT_GT(progress_calls, 16);
  ASSERT_EQ(run->cv.folds.size(), 2u);  // d1, d2; d3 is the held-out split
  EXPECT_EQ(run->groups_of[3], "");
  ASSERT_EQ(run->cv.trackers.size(), 2u);
  const auto& tuned = run->cv.trackers[1];
  EXPECT_EQ(tuned.grid, 0);
  // offset 0 reproduces the ground truth: AUC 1 - 1/21 (IoU 1 passes every threshold but 1.0's "> 1").
  ASSERT_GE(tuned.all_chosen, 0);
  EXPECT_EQ(run->table.configs[static_cast<std::size_t>(tuned.all_chosen)].label, "offset_px=0");
  for (const auto& f : tuned.folds) EXPECT_EQ(run->table.configs[static_cast<std::size_t>(f.chosen)].label, "offset_px=0");
  ASSERT_TRUE(tuned.holdout_auc.has_value());
  EXPECT_NEAR(*tuned.holdout_auc, tuned.all_auc, 1e-12);
  EXPECT_NEAR(*run->cv.trackers[0].cv_auc_sequences, tuned.all_auc, 1e-12);

  // Again with the cache: nothing is tracked, the same numbers come out.
  auto again = run_cross_validation(r, dir.str(), opt);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->evaluated, 0);
  EXPECT_EQ(again->cached, 16);
  EXPECT_EQ(again->cv.trackers[1].all_chosen, tuned.all_chosen);
  EXPECT_DOUBLE_EQ(*again->cv.trackers[1].cv_auc_sequences, *tuned.cv_auc_sequences);

  // The report's files; no plot script is a warning, not an error.
  CvReportContext ctx;
  ctx.command = "skytrack bench --cv";
  std::vector<std::string> warnings;
  auto files = write_cv_report(*again, ctx, (dir.path() / "out").string(), warnings);
  ASSERT_TRUE(files.ok()) << files.error().message;
  for (const char* f : {"cv.md", "cv.json", "cv.csv", "cv_scores.csv", "cv_plot.json"}) EXPECT_TRUE(fs::exists(dir.path() / "out" / f)) << f;
  EXPECT_FALSE(warnings.empty());
  const std::string md = read_text(dir.path() / "out" / "cv.md");
  EXPECT_NE(md.find("held-out split AUC"), std::string::npos);
  EXPECT_NE(md.find("highest mean success AUC"), std::string::npos);
  const std::string csv = read_text(dir.path() / "out" / "cv.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "tracker,tuned,held_out_group,held_out_sequences,chosen,training_auc,held_out_auc");

  // A split naming an unknown sequence fails before any tracking.
  opt.holdout = {"d3/nosuch"};
  auto bad = run_cross_validation(r, dir.str(), opt);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("'d3/nosuch'"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace skytrack::eval

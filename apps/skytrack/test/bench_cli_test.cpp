// End-to-end tests of `skytrack bench --cv` (issue 18 item 1) and the split options: the binary runs
// as a child process on tiny datasets cut from the CC0 fixture clip (always) and on three shared
// sequences (skipped without ../shared), 10 frames each, so each test takes seconds.
#include <gtest/gtest.h>

#include "binary_test.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using skytrack_test::quote;
using skytrack_test::read_text;

const fs::path kFixtureDir = fs::path(SKYTRACK_SOURCE_DIR) / "data/fixtures/halmstad_V_DRONE_001";
const fs::path kShared = fs::path(SKYTRACK_SOURCE_DIR) / ".." / "shared" / "datasets";

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

class BenchCv : public skytrack_test::BinaryTest {
 protected:
  BenchCv() : BinaryTest("skytrack_bench_cv_") {}

  [[nodiscard]] std::string path(const std::string& name) const { return quote((dir_ / name).string()); }

  // dir/ds/<dataset>/<sequence>: the fixture's frames [first, first + n) as JPEGs and their ground truth.
  void make_dataset() const {
    std::vector<std::string> gt;
    {
      std::ifstream in(kFixtureDir / "groundtruth_rect.txt");
      for (std::string line; std::getline(in, line);) gt.push_back(line);
    }
    cv::VideoCapture cap((kFixtureDir / "V_DRONE_001.mp4").string());
    ASSERT_TRUE(cap.isOpened());
    std::vector<cv::Mat> frames;
    cv::Mat img;
    while (static_cast<int>(frames.size()) < 24 && cap.read(img)) frames.push_back(img.clone());
    ASSERT_EQ(frames.size(), 24u);
    const std::vector<std::pair<std::string, int>> seqs = {{"alpha/s1", 0}, {"alpha/s2", 8}, {"beta/s3", 4}, {"gamma/s4", 12}};
    for (const auto& [name, first] : seqs) {
      const fs::path d = dir_ / "ds" / name;
      fs::create_directories(d / "img");
      std::string text;
      for (int i = 0; i < 10; ++i) {
        char file[32];
        std::snprintf(file, sizeof(file), "%04d.jpg", i + 1);
        cv::imwrite((d / "img" / file).string(), frames[static_cast<std::size_t>(first + i)]);
        text += gt.at(static_cast<std::size_t>(first + i)) + "\n";
      }
      write(d / "groundtruth_rect.txt", text);
    }
  }
};

TEST_F(BenchCv, FixtureFoldsGridHoldoutAndCache) {
  make_dataset();
  write(dir_ / "grid.yaml", "tracker: kcf\nparams:\n  padding: [1.5, 2.5]\n  interp_factor: [0.02, 0.04]\n");
  write(dir_ / "holdout.txt", "# held out\ngamma/s4\n");
  const std::string args = "bench --dataset " + path("ds") + " --cv --cv-grid " + path("grid.yaml") + " --trackers opencv-mosse --cv-cache " +
                           path("cache.jsonl") + " --jobs 2";
  auto r = run(args + " --output " + path("all"));
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* f : {"cv.md", "cv.json", "cv.csv", "cv_scores.csv"}) EXPECT_TRUE(fs::exists(dir_ / "all" / f)) << f;
  auto j = nlohmann::json::parse(read_text(dir_ / "all" / "cv.json"));
  EXPECT_EQ(j["evaluated"].get<int>(), 4 * 5);  // 4 sequences x (mosse + 4 grid points)
  ASSERT_EQ(j["trackers"].size(), 2u);
  const auto& kcf = j["trackers"][1];
  EXPECT_EQ(kcf["tracker"], "kcf");
  EXPECT_TRUE(kcf["tuned"].get<bool>());
  ASSERT_EQ(kcf["folds"].size(), 3u);  // alpha, beta, gamma
  EXPECT_EQ(kcf["folds"][0]["held_out_group"], "alpha");
  EXPECT_EQ(kcf["folds"][0]["held_out_sequences"].size(), 2u);
  EXPECT_TRUE(kcf["holdout_auc"].is_null());
  const std::string md = read_text(dir_ / "all" / "cv.md");
  EXPECT_NE(md.find("leave-one-dataset-out"), std::string::npos);
  EXPECT_NE(md.find("padding="), std::string::npos);
  EXPECT_NE(r.out.find("report:"), std::string::npos);

  // The held-out split: out of every fold, reported apart; every score comes from the cache.
  r = run(args + " --exclude-split " + path("holdout.txt") + " --output " + path("held"));
  ASSERT_EQ(r.rc, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir_ / "held" / "cv.json"));
  EXPECT_EQ(j["evaluated"].get<int>(), 0);
  EXPECT_EQ(j["cached"].get<int>(), 20);
  ASSERT_EQ(j["trackers"][1]["folds"].size(), 2u);
  EXPECT_FALSE(j["trackers"][1]["holdout_auc"].is_null());
  for (const auto& f : j["trackers"][1]["folds"]) EXPECT_NE(f["held_out_group"], "gamma");
  EXPECT_NE(read_text(dir_ / "held" / "cv.md").find("held-out split AUC"), std::string::npos);

  // A grouping file instead of the dataset folders.
  write(dir_ / "groups.txt", "g1 alpha/s1\ng2 alpha/s2\ng1 beta/s3\ng2 gamma/s4\n");
  r = run(args + " --cv-groups " + path("groups.txt") + " --output " + path("grouped"));
  ASSERT_EQ(r.rc, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir_ / "grouped" / "cv.json"));
  ASSERT_EQ(j["trackers"][1]["folds"].size(), 2u);
  EXPECT_EQ(j["trackers"][1]["folds"][0]["held_out_group"], "g1");
}

TEST_F(BenchCv, BadInputGetsAClearErrorNamingWhatWasWrong) {
  make_dataset();
  const auto bench = [&](const std::string& extra) { return run("bench --dataset " + path("ds") + " --output " + path("o") + " " + extra); };
  write(dir_ / "typo.yaml", "tracker: kcf\nparams:\n  paddng: [1.5]\n");
  auto r = bench("--cv --cv-grid " + path("typo.yaml"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("unknown key 'paddng'"), std::string::npos) << r.err;
  write(dir_ / "range.yaml", "tracker: kcf\nparams:\n  padding: [1.5, 20]\n");
  r = bench("--cv --cv-grid " + path("range.yaml"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("padding"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("point {padding=20}"), std::string::npos) << r.err;
  write(dir_ / "scalar.yaml", "tracker: kcf\nparams:\n  padding: 1.5\n");
  r = bench("--cv --cv-grid " + path("scalar.yaml"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("key 'params.padding'"), std::string::npos) << r.err;
  r = bench("--cv-grid " + path("scalar.yaml"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("need --cv"), std::string::npos) << r.err;
  write(dir_ / "unknown.txt", "alpha/nosuch\n");
  r = bench("--cv --trackers opencv-mosse --exclude-split " + path("unknown.txt"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'alpha/nosuch'"), std::string::npos) << r.err;
  r = bench("--trackers opencv-mosse --split " + path("unknown.txt"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("--split"), std::string::npos) << r.err;
  write(dir_ / "one.txt", "g alpha/s1\ng alpha/s2\ng beta/s3\ng gamma/s4\n");
  r = bench("--cv --trackers opencv-mosse --cv-groups " + path("one.txt"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("at least two sequence groups"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o" / "cv.md"));
}

TEST_F(BenchCv, SplitAndExcludeSplitChooseTheSequencesOfAPlainBench) {
  make_dataset();
  write(dir_ / "h.txt", "beta/s3\ngamma/s4\n");
  auto r = run("bench --dataset " + path("ds") + " --trackers opencv-mosse --split " + path("h.txt") + " --output " + path("only"));
  ASSERT_EQ(r.rc, 0) << r.err;
  auto j = nlohmann::json::parse(read_text(dir_ / "only" / "summary.json"));
  std::string names;
  for (const auto& s : j["sequences"]) names += s["name"].get<std::string>() + " ";
  EXPECT_EQ(names, "beta/s3 gamma/s4 ");
  r = run("bench --dataset " + path("ds") + " --trackers opencv-mosse --exclude-split " + path("h.txt") + " --output " + path("rest"));
  ASSERT_EQ(r.rc, 0) << r.err;
  j = nlohmann::json::parse(read_text(dir_ / "rest" / "summary.json"));
  names.clear();
  for (const auto& s : j["sequences"]) names += s["name"].get<std::string>() + " ";
  EXPECT_EQ(names, "alpha/s1 alpha/s2 ");
  EXPECT_FALSE(fs::exists(dir_ / "rest" / "cv.md"));
}

TEST_F(BenchCv, SharedSequencesLeaveOneDatasetOut) {
  if (!fs::is_directory(kShared)) GTEST_SKIP() << "no ../shared/datasets next to the source tree (" << kShared << ")";
  write(dir_ / "grid.yaml", "tracker: kcf\nparams:\n  loss_threshold: [0.17, 0.22]\n");
  const auto r = run("bench --dataset " + quote(kShared.string()) +
                     " --sequences halmstad_drone/IR_DRONE_001,otb/Crossing,dtb70/Surfing06 --max-frames 10 --cv --cv-grid " +
                     path("grid.yaml") + " --trackers kcf-paper --output " + path("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(read_text(dir_ / "o" / "cv.json"));
  ASSERT_EQ(j["sequences"].size(), 3u);
  ASSERT_EQ(j["trackers"].size(), 2u);
  const auto& folds = j["trackers"][1]["folds"];
  ASSERT_EQ(folds.size(), 3u);
  EXPECT_EQ(folds[0]["held_out_group"], "dtb70");
  EXPECT_EQ(folds[1]["held_out_group"], "halmstad_drone");
  EXPECT_EQ(folds[2]["held_out_group"], "otb");
  for (const auto& f : folds) {
    EXPECT_FALSE(f["chosen"].is_null());
    EXPECT_GT(f["held_out_auc"].get<double>(), 0.0);
  }
}

}  // namespace

// track.csv and the scores of `skytrack track`: every row on disk as soon as it is written, lost rows as
// no prediction, and the scores over the overlap of rows and ground truth.
#include "skytrack/eval/track_log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace skytrack::eval {
namespace {

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(TrackLog, EachRowIsOnDiskAtOnceAndLostRowsAreNoPrediction) {
  const std::string path = (std::filesystem::temp_directory_path() / "skytrack_track_log_test.csv").string();
  auto log = TrackLog::open(path);
  ASSERT_TRUE(log) << log.error().message;
  vision::TrackOutput a;
  a.box_px = cv::Rect2d(10, 20, 30, 40);
  a.confidence = 0.5;
  a.status = vision::TrackStatus::kTracking;
  ASSERT_TRUE(log->row(0, 0.0, a));
  EXPECT_EQ(lines_of(path).size(), 2u);  // flushed: readable before close
  vision::TrackOutput b = a;
  b.status = vision::TrackStatus::kLost;
  b.confidence = 0.0;
  ASSERT_TRUE(log->row(1, 0.1, b));
  const auto lines = lines_of(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], kTrackCsvHeader);
  EXPECT_EQ(lines[1], "0,0.000000,10.00,20.00,30.00,40.00,0.5000,tracking");
  EXPECT_EQ(lines[2], "1,0.100000,10.00,20.00,30.00,40.00,0.0000,lost");
  EXPECT_EQ(log->rows(), 2);
  EXPECT_EQ(log->tracking(), 1);
  EXPECT_EQ(log->lost(), 1);
  EXPECT_DOUBLE_EQ(log->mean_confidence(), 0.25);
  ASSERT_EQ(log->predictions().size(), 2u);
  EXPECT_TRUE(log->predictions()[0].has_value());
  EXPECT_FALSE(log->predictions()[1].has_value());

  // Ground truth from frame 5 on; 3 boxes left, 2 rows: the overlap is 2.
  std::vector<MaybeBox> gt(8, MaybeBox{cv::Rect2d(10, 20, 30, 40)});
  const auto score = score_track(gt, 5, log->predictions());
  ASSERT_TRUE(score);
  EXPECT_EQ(score->covered, 2);
  EXPECT_EQ(score->metrics.frames, 2);
  EXPECT_NEAR(score->metrics.mean_iou, 0.5, 1e-12);  // 1 and 0 (lost)
  const auto j = track_summary_json(*log, score, "gt.txt");
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["groundtruth"]["frames_scored"], 2);
  EXPECT_FALSE(score_track({}, 0, log->predictions()));
  EXPECT_FALSE(score_track(gt, 8, log->predictions()));
  std::filesystem::remove(path);
}

TEST(TrackLog, AnUnwritablePathIsAnErrorNamingIt) {
  auto log = TrackLog::open("/nonexistent-dir/track.csv");
  ASSERT_FALSE(log);
  EXPECT_NE(log.error().message.find("/nonexistent-dir/track.csv"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::eval

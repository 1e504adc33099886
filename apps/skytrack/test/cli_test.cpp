// End-to-end tests of the skytrack command line: each runs the built binary as a child process
// (without a display) and checks its exit code, its messages and the files it writes.
#include <gtest/gtest.h>

#include "binary_test.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using skytrack_test::quote;
using skytrack_test::read_text;
using skytrack_test::RunResult;

const fs::path kFixtureDir = fs::path(SKYTRACK_SOURCE_DIR) / "data/fixtures/halmstad_V_DRONE_001";
const fs::path kFixtureVideo = kFixtureDir / "V_DRONE_001.mp4";
const fs::path kFixtureGt = kFixtureDir / "groundtruth_rect.txt";
constexpr const char* kHeader = "frame,time_s,x,y,w,h,confidence,status";
// A fast OpenCV tracker, so the tests run in seconds.
constexpr const char* kFastTracker = "opencv-mosse";

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, sep)) parts.push_back(part);
  return parts;
}

int count_video_frames(const fs::path& p) {
  cv::VideoCapture cap(p.string());
  if (!cap.isOpened()) return -1;
  int n = 0;
  cv::Mat img;
  while (cap.read(img)) ++n;
  return n;
}

// "x,y,w,h" of ground-truth line `index` of the fixture.
std::string fixture_gt_line(int index) {
  const auto lines = read_lines(kFixtureGt);
  return lines.at(static_cast<std::size_t>(index));
}

class Cli : public skytrack_test::BinaryTest {
 protected:
  Cli() : BinaryTest("skytrack_cli_") {}

  [[nodiscard]] std::string out(const std::string& name) const { return quote((dir_ / name).string()); }

  // The first n frames of the fixture as JPEG files f000.jpg, f001.jpg, ...
  fs::path make_image_folder(int n) const {
    const fs::path folder = dir_ / "frames";
    fs::create_directories(folder);
    cv::VideoCapture cap(kFixtureVideo.string());
    cv::Mat img;
    for (int i = 0; i < n && cap.read(img); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "f%03d.jpg", i);
      cv::imwrite((folder / name).string(), img);
    }
    return folder;
  }

};

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE((haystack).find(needle), std::string::npos) << "expected '" << (needle) << "' in:\n" << (haystack)

TEST_F(Cli, TrackersListsTheOpenCvBaselines) {
  const auto r = run("trackers");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* name : {"opencv-kcf", "opencv-csrt", "opencv-mosse", "opencv-medianflow", "opencv-mil", "opencv-tld",
                           "opencv-boosting"})
    EXPECT_CONTAINS(r.out, std::string(name) + "\t");
}

TEST_F(Cli, HelpDescribesTheCommands) {
  const auto top = run("--help");
  EXPECT_EQ(top.rc, 0);
  EXPECT_CONTAINS(top.out, "track");
  EXPECT_CONTAINS(top.out, "trackers");
  const auto track = run("track --help");
  EXPECT_EQ(track.rc, 0);
  for (const char* word : {"--input", "--roi", "--select", "--tracker", "--output", "--start-frame", "--max-frames",
                           "--tracker-config", "--no-video", "--show", "--groundtruth", "track.csv", "kcf", "Exit status"})
    EXPECT_CONTAINS(track.out, word);
}

TEST_F(Cli, DefaultRunTracksTheFixtureClip) {
  const auto r = run(std::string("track --quiet --tracker ") + kFastTracker + " --output " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.out << r.err;
  const auto lines = read_lines(dir_ / "o/track.csv");
  ASSERT_EQ(lines.size(), 302u);  // header + the clip's 301 frames
  EXPECT_EQ(lines[0], kHeader);
  // First row: frame 0, time 0, the ground-truth box of frame 0, status tracking.
  const auto first = split(lines[1], ',');
  ASSERT_EQ(first.size(), 8u);
  EXPECT_EQ(first[0], "0");
  EXPECT_DOUBLE_EQ(std::stod(first[1]), 0.0);
  const auto gt0 = split(fixture_gt_line(0), ',');
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(std::stod(first[2 + k]), std::stod(gt0[k]), 0.01);
  EXPECT_EQ(first[7], "tracking");
  // Every row: consecutive frames, 8 fields, increasing time, a known status.
  double last_t = -1;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split(lines[i], ',');
    ASSERT_EQ(f.size(), 8u) << lines[i];
    EXPECT_EQ(std::stoi(f[0]), static_cast<int>(i - 1));
    EXPECT_GT(std::stod(f[1]), last_t);
    last_t = std::stod(f[1]);
    EXPECT_TRUE(f[7] == "tracking" || f[7] == "uncertain" || f[7] == "lost") << f[7];
  }
  EXPECT_TRUE(fs::exists(dir_ / "o/track.mp4"));
  EXPECT_EQ(count_video_frames(dir_ / "o/track.mp4"), 301);
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_EQ(j["frames"], 301);
  EXPECT_EQ(j["tracking"].get<int>() + j["uncertain"].get<int>() + j["lost"].get<int>(), 301);
  EXPECT_EQ(j["corrupt_frames"].size(), 0u);
  EXPECT_EQ(j["video_codec"], "mp4v");
  ASSERT_TRUE(j.contains("groundtruth"));  // the built-in clip is scored against its ground truth
  EXPECT_EQ(j["groundtruth"]["frames_scored"], 301);
  for (const char* k : {"mean_iou", "success_auc", "precision_20px"}) {
    EXPECT_GE(j["groundtruth"][k].get<double>(), 0.0);
    EXPECT_LE(j["groundtruth"][k].get<double>(), 1.0);
  }
  EXPECT_GT(j["tracker_fps"].get<double>(), 0.0);
  EXPECT_GT(j["end_to_end_fps"].get<double>(), 0.0);
  EXPECT_CONTAINS(r.out, "frames 301");
  EXPECT_CONTAINS(r.out, "success AUC");
  EXPECT_CONTAINS(r.out, "end-to-end");
}

TEST_F(Cli, DefaultTrackerIsKcfRobust) {
  if (("\n" + run("trackers").out).find("\nkcf-robust\t") == std::string::npos)
    GTEST_SKIP() << "tracker 'kcf-robust' is not registered in this build yet";
  const auto r = run("track --quiet --max-frames 5 --no-video --output " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir_ / "o/summary.json"))["tracker"], "kcf-robust");
}

TEST_F(Cli, StartAndMaxFrames) {
  const auto r = run(std::string("track --quiet -t ") + kFastTracker + " --start-frame 10 --max-frames 5 -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto lines = read_lines(dir_ / "o/track.csv");
  ASSERT_EQ(lines.size(), 6u);
  const auto first = split(lines[1], ',');
  EXPECT_EQ(first[0], "10");
  EXPECT_NEAR(std::stod(first[1]), 10.0 / 30.0, 0.02);  // the clip is 30 fps
  const auto gt10 = split(fixture_gt_line(10), ',');
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(std::stod(first[2 + k]), std::stod(gt10[k]), 0.01);
  EXPECT_EQ(split(lines[5], ',')[0], "14");
  EXPECT_EQ(count_video_frames(dir_ / "o/track.mp4"), 5);
}

TEST_F(Cli, ExplicitInputRoiAndNoVideo) {
  const auto r = run("track -q -i " + quote(kFixtureVideo.string()) + " --roi " + fixture_gt_line(0) + " -t " + kFastTracker +
                     " --max-frames 3 --no-video -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read_lines(dir_ / "o/track.csv").size(), 4u);
  EXPECT_FALSE(fs::exists(dir_ / "o/track.mp4"));
  EXPECT_FALSE(fs::exists(dir_ / "o/track.avi"));
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_FALSE(j.contains("groundtruth"));  // an explicit input is scored only with --groundtruth
  EXPECT_TRUE(j["video"].is_null());
}

TEST_F(Cli, ImageFolderWithACorruptFrameContinues) {
  const fs::path folder = make_image_folder(12);
  std::ofstream(folder / "f005.jpg", std::ios::trunc) << "this is not a JPEG";
  const auto r = run("track -q -i " + quote(folder.string()) + " --roi " + fixture_gt_line(0) + " -t " + kFastTracker +
                     " -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.err, "warning");
  EXPECT_CONTAINS(r.err, "frame 5");
  EXPECT_CONTAINS(r.err, "f005.jpg");
  const auto lines = read_lines(dir_ / "o/track.csv");
  ASSERT_EQ(lines.size(), 13u);
  const auto before = split(lines[5], ',');  // frame 4
  const auto bad = split(lines[6], ',');     // frame 5
  EXPECT_EQ(bad[0], "5");
  EXPECT_EQ(bad[7], "lost");
  for (int k = 2; k < 6; ++k) EXPECT_EQ(bad[k], before[k]);  // the last box
  EXPECT_NEAR(std::stod(bad[1]), 5.0 / 30.0, 1e-4);         // image folders default to 30 fps
  EXPECT_EQ(split(lines[7], ',')[0], "6");                    // tracking goes on after it
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_EQ(j["corrupt_frames"], nlohmann::json::array({5}));
  EXPECT_EQ(count_video_frames(dir_ / "o/track.mp4"), 12);
}

TEST_F(Cli, PipelineRunsTheWholeOnboardPipelineOnAVideo) {
  // The same runner that flies the simulator, with a fixed camera 5 m up looking 45 degrees down.
  const fs::path folder = make_image_folder(12);
  std::ofstream(folder / "f005.jpg", std::ios::trunc) << "this is not a JPEG";
  const auto r = run("track -q --pipeline -i " + quote(folder.string()) + " --groundtruth " + quote(kFixtureGt.string()) +
                     " -t " + kFastTracker + " --altitude 5 --camera-pitch -45 -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.err, "f005.jpg");
  const auto track = read_lines(dir_ / "o/track.csv");
  ASSERT_EQ(track.size(), 13u);  // header + 12 frames, the corrupt one a lost row
  EXPECT_EQ(track[0], kHeader);
  EXPECT_EQ(split(track[6], ',')[0], "5");
  EXPECT_EQ(split(track[6], ',')[7], "lost");
  const auto frames = read_lines(dir_ / "o/pipeline_frames.csv");
  ASSERT_EQ(frames.size(), 12u);  // header + 11 decoded frames
  EXPECT_CONTAINS(frames[0], "latency_ms");
  EXPECT_EQ(split(frames[1], ',')[4], "selected");
  EXPECT_EQ(split(frames[2], ',')[4], "tracking");
  EXPECT_EQ(split(frames[2], ',')[11], "1");  // located on the ground: measured
  const auto control = read_lines(dir_ / "o/pipeline_control.csv");
  EXPECT_GE(control.size(), 12u);  // 30 Hz over 11 / 30 s
  EXPECT_CONTAINS(control[0], "cmd_yaw_rate_deg_s");
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_EQ(j["mode"], "pipeline");
  EXPECT_EQ(j["frames"], 12);
  EXPECT_EQ(j["corrupt_frames"], nlohmann::json::array({5}));
  EXPECT_EQ(j["groundtruth"]["frames_scored"], 12);
  EXPECT_EQ(count_video_frames(dir_ / "o/track.mp4"), 11);
}

TEST_F(Cli, GroundtruthScoresAnImageFolder) {
  const fs::path folder = make_image_folder(20);
  const auto r = run("track -q -i " + quote(folder.string()) + " --groundtruth " + quote(kFixtureGt.string()) + " -t " +
                     kFastTracker + " --no-video -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_EQ(j["groundtruth"]["frames_scored"], 20);
  // The RoI came from the ground truth, so frame 0 overlaps perfectly and the mean IoU is positive.
  EXPECT_GT(j["groundtruth"]["mean_iou"].get<double>(), 0.0);
  EXPECT_CONTAINS(r.out, "mean IoU");
}

TEST_F(Cli, GroundtruthShorterThanTheFrames) {
  std::ofstream(dir_ / "short_gt.txt") << fixture_gt_line(0) << "\n" << fixture_gt_line(1) << "\n";
  const auto r = run("track -q -i " + quote(kFixtureVideo.string()) + " --groundtruth " + out("short_gt.txt") + " -t " +
                     kFastTracker + " -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "shorter than the frames");
}

TEST_F(Cli, MissingInputFile) {
  const auto r = run("track -i /nonexistent/clip.mp4 --roi 1,2,30,40 -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "/nonexistent/clip.mp4");
  EXPECT_CONTAINS(r.err, "no such file");
}

TEST_F(Cli, EmptyFile) {
  std::ofstream(dir_ / "empty.mp4");
  const auto r = run("track -i " + out("empty.mp4") + " --roi 1,2,30,40 -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "empty file");
}

TEST_F(Cli, NotAVideo) {
  std::ofstream(dir_ / "notes.mp4") << "these are notes, not a video\n";
  const auto r = run("track -i " + out("notes.mp4") + " --roi 1,2,30,40 -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "notes.mp4");
  EXPECT_CONTAINS(r.err, "cannot be opened");
}

TEST_F(Cli, VideoWithNoFrames) {
  {
    cv::VideoWriter w((dir_ / "none.avi").string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    ASSERT_TRUE(w.isOpened());
  }  // released with no frame written
  const auto r = run("track -i " + out("none.avi") + " --roi 1,2,30,40 -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "none.avi");
  EXPECT_TRUE(r.err.find("no frames") != std::string::npos || r.err.find("cannot be opened") != std::string::npos) << r.err;
}

TEST_F(Cli, MalformedRoiIsAUsageError) {
  for (const char* roi : {"1,2,3", "a,b,c,d", "10,10,-5,5", "10,10,0,5", "1,2,3,4,5", "1,2,3,4,"}) {
    const auto r = run(std::string("track --roi ") + quote(roi) + " -t opencv-mosse -o " + out("o"));
    EXPECT_EQ(r.rc, 2) << roi;
    EXPECT_CONTAINS(r.err, "--roi");
  }
}

TEST_F(Cli, RoiOutsideTheImage) {
  const auto r = run("track --roi 2000,2000,50,50 -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "--roi 2000,2000,50,50 lies outside the 640x512 image of frame 0");
  EXPECT_FALSE(fs::exists(dir_ / "o/track.mp4"));
}

TEST_F(Cli, InputWithoutTarget) {
  const auto r = run("track -i " + quote(kFixtureVideo.string()) + " -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "--roi");
}

TEST_F(Cli, UnknownTrackerListsKnownOnes) {
  const auto r = run("track --tracker no-such-tracker -o " + out("o"));
  EXPECT_EQ(r.rc, 2);
  EXPECT_CONTAINS(r.err, "no-such-tracker");
  EXPECT_CONTAINS(r.err, "opencv-csrt");
  EXPECT_FALSE(fs::exists(dir_ / "o"));  // nothing written for a rejected command line
}

TEST_F(Cli, TrackerConfigErrors) {
  const auto missing = run("track -t opencv-mosse --tracker-config " + out("none.yaml") + " -o " + out("o"));
  EXPECT_EQ(missing.rc, 1);
  EXPECT_CONTAINS(missing.err, "none.yaml");
  std::ofstream(dir_ / "p.yaml") << "some_parameter: 3\n";
  const auto rejected = run("track -t opencv-mosse --tracker-config " + out("p.yaml") + " -o " + out("o"));
  EXPECT_EQ(rejected.rc, 1);
  EXPECT_CONTAINS(rejected.err, "takes no parameters");
  std::ofstream(dir_ / "bad.yaml") << "a: [1, 2\n";
  const auto syntax = run("track -t opencv-mosse --tracker-config " + out("bad.yaml") + " -o " + out("o"));
  EXPECT_EQ(syntax.rc, 1);
  EXPECT_CONTAINS(syntax.err, "bad.yaml");
}

TEST_F(Cli, UnwritableOutputDirectory) {
  std::ofstream(dir_ / "a_file") << "in the way\n";
  const auto r = run("track -q -t opencv-mosse --max-frames 2 -o " + out("a_file/sub"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "--output");
  EXPECT_CONTAINS(r.err, "a_file/sub");
}

TEST_F(Cli, SelectWithoutDisplayIsAClearError) {
  const auto r = run("track -i " + quote(kFixtureVideo.string()) + " --select -t opencv-mosse -o " + out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "--select");
  EXPECT_CONTAINS(r.err, "display");
}

TEST_F(Cli, ShowWithoutDisplayWarnsAndRuns) {
  const auto r = run(std::string("track -q --show -t ") + kFastTracker + " --max-frames 2 --no-video -o " + out("o"));
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.err, "--show");
  EXPECT_CONTAINS(r.err, "no display");
  EXPECT_EQ(read_lines(dir_ / "o/track.csv").size(), 3u);
}

TEST_F(Cli, StartFramePastTheEnd) {
  const auto r = run("track -t opencv-mosse --start-frame 400 -i " + quote(kFixtureVideo.string()) + " --roi 1,2,30,40 -o " +
                     out("o"));
  EXPECT_EQ(r.rc, 1);
  EXPECT_CONTAINS(r.err, "301 frames");
}

TEST_F(Cli, InterruptKeepsEverythingWritten) {
  // SIGINT mid-run: the CSV and the video hold the same frames, and the video is playable.
  const auto status = run_and_signal({"track", "-q", "-t", "opencv-csrt", "-o", (dir_ / "o").string()},
                                     [&] { return read_lines(dir_ / "o/track.csv").size() >= 6; }, SIGINT);
  if (!status) GTEST_SKIP() << "the run finished before the signal arrived";
  ASSERT_TRUE(WIFEXITED(*status));
  const int rc = WEXITSTATUS(*status);
  if (rc == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  EXPECT_EQ(rc, 130);
  const auto rows = static_cast<int>(read_lines(dir_ / "o/track.csv").size()) - 1;
  EXPECT_GE(rows, 5);
  EXPECT_LT(rows, 301);
  EXPECT_EQ(count_video_frames(dir_ / "o/track.mp4"), rows);
  const auto j = nlohmann::json::parse(read_text(dir_ / "o/summary.json"));
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["frames"], rows);
}

TEST_F(Cli, AHardKillLeavesEveryWrittenRowReadable) {
  // SIGKILL mid-run (no handler runs): track.csv holds whole rows up to the last frame, each flushed as
  // written; a summary.json, if there is one, is whole (written to a temporary file and renamed).
  const auto status = run_and_signal({"track", "-q", "-t", "opencv-csrt", "--no-video", "-o", (dir_ / "o").string()},
                                     [&] { return read_lines(dir_ / "o/track.csv").size() >= 6; }, SIGKILL);
  if (!status) GTEST_SKIP() << "the run finished before the kill";
  ASSERT_TRUE(WIFSIGNALED(*status));
  const auto lines = read_lines(dir_ / "o/track.csv");
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(lines[0], kHeader);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto f = split(lines[i], ',');
    ASSERT_EQ(f.size(), 8u) << "row " << i << " is cut: " << lines[i];
    EXPECT_EQ(f[0], std::to_string(i - 1));
  }
  if (fs::exists(dir_ / "o/summary.json")) {
    nlohmann::json summary;
    EXPECT_NO_THROW(summary = nlohmann::json::parse(read_text(dir_ / "o/summary.json")));
  }
}

}  // namespace

namespace {

// Seed 003's colour-blob tracker through `skytrack track`: a red rectangle moving over a grey floor
// in an image folder, its HSV parameters from --tracker-config, a bad hue rejected by name.
TEST_F(Cli, ColourBlobTracksARedRectangleAndRejectsABadHue) {
  const fs::path folder = dir_ / "red";
  fs::create_directories(folder);
  for (int i = 0; i < 6; ++i) {
    cv::Mat img(360, 640, CV_8UC3, cv::Scalar(110, 115, 120));
    img(cv::Rect(200 + 10 * i, 150, 60, 40)).setTo(cv::Scalar(40, 30, 200));
    img(cv::Rect(500, 300, 10, 10)).setTo(cv::Scalar(40, 30, 200));  // a smaller distractor
    char name[32];
    std::snprintf(name, sizeof name, "f%03d.png", i);
    cv::imwrite((folder / name).string(), img);
  }
  {
    std::ofstream(dir_ / "blob.yaml") << "hue_min_deg: 300\nhue_max_deg: 25\nred_difference_min: 60\n";
    std::ofstream(dir_ / "bad_blob.yaml") << "hue_min_deg: 400\n";
  }
  const auto r = run("track --quiet -t colour-blob --tracker-config " + out("blob.yaml") + " -i " + quote(folder.string()) +
                     " --roi 200,150,60,40 --no-video -o " + out("o"));
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto lines = read_lines(dir_ / "o/track.csv");
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0], kHeader);
  for (int i = 1; i < 6; ++i) {
    const auto f = split(lines[static_cast<std::size_t>(i) + 1], ',');
    ASSERT_EQ(f.size(), 8u);
    EXPECT_NEAR(std::stod(f[2]), 200 + 10 * i, 1e-6) << lines[static_cast<std::size_t>(i) + 1];
    EXPECT_NEAR(std::stod(f[3]), 150, 1e-6);
    EXPECT_EQ(f[7], "tracking");
  }
  const auto bad = run("track --quiet -t colour-blob --tracker-config " + out("bad_blob.yaml") + " -i " + quote(folder.string()) +
                       " --roi 200,150,60,40 --no-video -o " + out("o2"));
  EXPECT_NE(bad.rc, 0);
  EXPECT_CONTAINS(bad.err, "hue_min_deg");
}

}  // namespace

namespace {

// `skytrack delay` on a log whose image area is seen 61 samples after the altitude (seed 003 sec. 4.3.1).
TEST_F(Cli, DelayFindsTheLagBetweenTwoLoggedColumns) {
  {
    std::ofstream csv(dir_ / "log.csv");
    csv << "t_s,altitude_m,target_area_px\n";
    const auto h = [](double k) { return 1.5 + 0.4 * std::sin(k * 0.065 * 2 * M_PI / 8.0) + 0.15 * std::sin(k * 0.065 * 2 * M_PI / 3.1 + 0.7); };
    for (int k = 0; k < 500; ++k) csv << k * 0.065 << "," << h(k) << "," << 5000.0 / (h(k - 61) * h(k - 61)) << "\n";
  }
  const auto r = run("delay --csv " + out("log.csv") + " -a altitude_m -b target_area_px --invert-b --sample-period 0.065");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_CONTAINS(r.out, "lag_samples 61\n");
  EXPECT_CONTAINS(r.out, "lag_s 3.965");
  const auto missing = run("delay --csv " + out("log.csv") + " -a altitude_m -b area");
  EXPECT_EQ(missing.rc, 1);
  EXPECT_CONTAINS(missing.err, "no column 'area'");
}

}  // namespace

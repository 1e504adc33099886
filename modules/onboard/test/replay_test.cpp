// A folder of images as the runner's camera: frames at index / fps, the clock jumping between them and
// the control steps; the whole pipeline runs on them with a fixed camera and no vehicle.
#include "skytrack/onboard/replay.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <fstream>

#include "fakes.hpp"
#include "skytrack/onboard/kinematic_vehicle.hpp"
#include "skytrack/onboard/runner.hpp"

namespace fs = std::filesystem;

namespace skytrack::onboard {
namespace {

fs::path make_folder(int n, bool corrupt_third) {
  const fs::path dir = fs::temp_directory_path() / ("skytrack_replay_" + std::to_string(::getpid()) +
                                                   (corrupt_third ? "_c" : ""));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    cv::Mat img(360, 640, CV_8UC3, cv::Scalar(60, 70, 80));
    cv::rectangle(img, cv::Rect(300 + 4 * i, 160, 30, 30), cv::Scalar(255, 255, 255), cv::FILLED);
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", i);
    if (corrupt_third && i == 2) {
      std::ofstream(dir / name) << "not a png";
    } else {
      cv::imwrite((dir / name).string(), img);
    }
  }
  return dir;
}

TEST(ReplaySession, RunsThePipelineOnAFolderFrameByFrame) {
  const fs::path dir = make_folder(6, false);
  auto src = io::open_image_folder(dir.string(), 10.0);
  ASSERT_TRUE(src) << src.error().message;
  auto session = ReplaySession::create(std::move(*src), std::nullopt);
  ASSERT_TRUE(session) << session.error().message;
  ReplaySession& s = **session;
  KinematicVehicle vehicle({}, s);
  FixedSelection selector(cv::Rect2d(300, 160, 30, 30));
  RunnerParams params;
  auto runner = OnboardRunner::create(params, {}, {}, std::make_unique<testing::SquareTracker>(), s, s, vehicle, selector);
  ASSERT_TRUE(runner) << runner.error().message;
  EXPECT_EQ(s.camera().intrinsics().width_px, 640);  // from the first frame
  auto stats = (*runner)->run();
  ASSERT_TRUE(stats) << stats.error().message;
  EXPECT_EQ(stats->frames, 6);
  EXPECT_EQ(stats->frames_processed, 5);
  EXPECT_NEAR(stats->t_end.seconds(), 0.5, 1e-9);  // the last frame at 5 / 10 s
  EXPECT_EQ(stats->control_steps, 16);              // 30 Hz over 0 .. 0.5 s
  EXPECT_EQ(vehicle.gimbal_setpoints().size(), 5u);
  fs::remove_all(dir);
}

TEST(ReplaySession, AFrameThatCannotBeDecodedIsReportedAndTheNextOnesStillCome) {
  const fs::path dir = make_folder(5, true);
  auto src = io::open_image_folder(dir.string(), 10.0);
  ASSERT_TRUE(src) << src.error().message;
  auto session = ReplaySession::create(std::move(*src), std::nullopt);
  ASSERT_TRUE(session);
  ReplaySession& s = **session;
  int frames = 0, errors = 0;
  while (*s.wait_until(s.now() + from_seconds(1.0))) {
    while (true) {
      auto f = s.poll();
      if (!f) {
        ++errors;
        EXPECT_NE(f.error().message.find("0002"), std::string::npos) << f.error().message;
        continue;
      }
      if (!*f) break;
      EXPECT_NEAR((*f)->t_capture.seconds(), 0.1 * static_cast<double>((*f)->index), 1e-9);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 4);
  EXPECT_EQ(errors, 1);
  EXPECT_TRUE(s.finished());
  fs::remove_all(dir);
}

TEST(ReplaySession, RejectsAMissingSource) {
  EXPECT_FALSE(ReplaySession::create(nullptr, std::nullopt));
}

}  // namespace
}  // namespace skytrack::onboard

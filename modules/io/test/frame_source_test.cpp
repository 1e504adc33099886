#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include "skytrack/io/frame_source.hpp"

namespace fs = std::filesystem;

namespace skytrack::io {
namespace {

fs::path make_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("skytrack_io_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ImageFolder, ReadsSortedAndReportsCorruptFramesWithoutStopping) {
  const auto dir = make_dir("folder");
  for (int i : {2, 0, 1}) cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(i * 50)));
  std::ofstream(dir / "f1.png", std::ios::trunc) << "not a png";
  auto src = open_source(dir.string());
  ASSERT_TRUE(src.ok()) << src.error().message;
  EXPECT_EQ((*src)->frame_count(), 3);
  auto f0 = (*src)->next();
  ASSERT_TRUE(f0.ok());
  EXPECT_EQ((*f0)->name, "f0.png");
  auto f1 = (*src)->next();
  ASSERT_FALSE(f1.ok());
  EXPECT_NE(f1.error().message.find("f1.png"), std::string::npos);
  auto f2 = (*src)->next();
  ASSERT_TRUE(f2.ok());
  EXPECT_EQ((*f2)->index, 2);
  EXPECT_EQ((*f2)->image.at<cv::Vec3b>(0, 0)[0], 100);
  auto end = (*src)->next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST(OpenSource, ClearErrors) {
  EXPECT_EQ(open_source("/nonexistent/video.mp4").error().code, ErrorCode::kNotFound);
  const auto dir = make_dir("errors");
  EXPECT_NE(open_source(dir.string()).error().message.find("no image files"), std::string::npos);
  std::ofstream(dir / "empty.mp4");
  EXPECT_NE(open_source((dir / "empty.mp4").string()).error().message.find("empty file"), std::string::npos);
  std::ofstream(dir / "junk.mp4") << "this is not a video at all";
  EXPECT_FALSE(open_source((dir / "junk.mp4").string()).ok());
}

TEST(OpenSource, ReadsTheFixtureVideo) {
  auto src = open_source(std::string(SKYTRACK_SOURCE_DIR) + "/data/fixtures/halmstad_V_DRONE_001/V_DRONE_001.mp4");
  ASSERT_TRUE(src.ok()) << src.error().message;
  int n = 0;
  while (true) {
    auto f = (*src)->next();
    ASSERT_TRUE(f.ok());
    if (!f->has_value()) break;
    EXPECT_EQ((*f)->image.cols, 640);
    ++n;
  }
  EXPECT_EQ(n, 301);
}

}  // namespace
}  // namespace skytrack::io

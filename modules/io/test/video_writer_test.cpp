#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

#include "skytrack/io/video_writer.hpp"

namespace fs = std::filesystem;

namespace skytrack::io {
namespace {

fs::path make_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("skytrack_io_writer_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Frame i: a white 16x16 square at x = 8 + 4 i on black, so the read-back can be checked for order.
cv::Mat pattern(int i, cv::Size size) {
  cv::Mat img(size, CV_8UC3, cv::Scalar::all(0));
  cv::rectangle(img, cv::Rect(8 + 4 * i, 20, 16, 16), cv::Scalar::all(255), cv::FILLED);
  return img;
}

// Column of the brightest vertical stripe in row 28 (the square's middle row).
int square_left_edge(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  for (int x = 0; x < grey.cols; ++x)
    if (grey.at<uchar>(28, x) > 128) return x;
  return -1;
}

void expect_readable(const std::string& path, int frames, cv::Size size) {
  cv::VideoCapture cap(path);
  ASSERT_TRUE(cap.isOpened()) << path;
  int n = 0;
  cv::Mat img;
  while (cap.read(img)) {
    EXPECT_EQ(img.size(), size);
    EXPECT_NEAR(square_left_edge(img), 8 + 4 * n, 2) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, frames);
}

TEST(VideoWriter, WritesMp4ThatReadsBackInOrder) {
  const auto dir = make_dir("mp4");
  const cv::Size size(96, 64);
  auto writer = VideoWriter::open((dir / "clip").string(), size, 25.0);
  ASSERT_TRUE(writer.ok()) << writer.error().message;
  EXPECT_EQ(writer->fourcc(), "mp4v");
  EXPECT_EQ(writer->path(), (dir / "clip.mp4").string());
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer->write(pattern(i, size)).ok());
  EXPECT_EQ(writer->frames_written(), 10);
  writer->close();
  EXPECT_FALSE(writer->write(pattern(0, size)).ok());
  expect_readable((dir / "clip.mp4").string(), 10, size);
}

TEST(VideoWriter, FallsBackToTheNextCodec) {
  const auto dir = make_dir("fallback");
  const cv::Size size(96, 64);
  auto writer = VideoWriter::open((dir / "clip").string(), size, 10.0, {{"ZZZZ", ".zzz"}, {"MJPG", ".avi"}});
  ASSERT_TRUE(writer.ok()) << writer.error().message;
  EXPECT_EQ(writer->fourcc(), "MJPG");
  EXPECT_EQ(writer->path(), (dir / "clip.avi").string());
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(writer->write(pattern(i, size)).ok());
  writer->close();
  expect_readable((dir / "clip.avi").string(), 5, size);
  EXPECT_FALSE(fs::exists(dir / "clip.zzz"));
}

TEST(VideoWriter, ClosesOnDestructionAndConvertsGreyAndResizes) {
  const auto dir = make_dir("dtor");
  const cv::Size size(96, 64);
  {
    auto writer = VideoWriter::open((dir / "clip").string(), size, 10.0, {{"MJPG", ".avi"}});
    ASSERT_TRUE(writer.ok()) << writer.error().message;
    cv::Mat grey;
    cv::cvtColor(pattern(0, size), grey, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(writer->write(grey).ok());
    cv::Mat big;
    cv::resize(pattern(1, size), big, cv::Size(192, 128), 0, 0, cv::INTER_NEAREST);
    ASSERT_TRUE(writer->write(big).ok());
    EXPECT_EQ(writer->frames_resized(), 1);
  }  // no close(): the destructor must finish the file
  expect_readable((dir / "clip.avi").string(), 2, size);
}

TEST(VideoWriter, ClearErrors) {
  const auto dir = make_dir("errors");
  EXPECT_EQ(VideoWriter::open((dir / "a").string(), cv::Size(0, 10), 10.0).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(VideoWriter::open((dir / "a").string(), cv::Size(10, 10), 0.0).error().code, ErrorCode::kInvalidArgument);
  auto bad = VideoWriter::open((dir / "no_such_dir" / "a").string(), cv::Size(32, 32), 10.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("mp4v"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("MJPG"), std::string::npos) << bad.error().message;
  auto writer = VideoWriter::open((dir / "b").string(), cv::Size(32, 32), 10.0, {{"MJPG", ".avi"}});
  ASSERT_TRUE(writer.ok());
  EXPECT_FALSE(writer->write(cv::Mat()).ok());
  EXPECT_FALSE(writer->write(cv::Mat(32, 32, CV_32FC1, cv::Scalar(0))).ok());
}

}  // namespace
}  // namespace skytrack::io

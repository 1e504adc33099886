#pragma once
// Helpers for the eval tests: temporary folders, small files, synthetic sequences with known motion.

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "skytrack/core/random.hpp"

namespace skytrack::eval::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed when the object goes away.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = fs::temp_directory_path() / ("skytrack_eval_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

inline void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

// Plain grey frames (content irrelevant), named 0001.jpg ... in dir.
inline void write_plain_frames(const fs::path& dir, int n, int width = 32, int height = 24) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%04d.jpg", i + 1);
    cv::imwrite((dir / name).string(), cv::Mat(height, width, CV_8UC3, cv::Scalar::all(40 + i)));
  }
}

// A synthetic tracking sequence: a textured 16x16 square moving at (vx, vy) px/frame over a
// seeded noise background; frames in dir/img, ground truth (exact box) in dir/groundtruth_rect.txt.
// Frames listed in `absent` get a NaN ground-truth line and no square.
inline std::vector<cv::Rect2d> write_moving_square(const fs::path& dir, int n, double vx, double vy, uint64_t seed,
                                                   const std::vector<int>& absent = {}) {
  Rng rng(seed, "eval-test-background");
  const int w = 96, h = 80, size = 16;
  cv::Mat background(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) background.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<uint8_t>(rng.uniform_int(60, 110)));
  cv::GaussianBlur(background, background, cv::Size(5, 5), 1.5);
  cv::Mat texture(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      texture.at<cv::Vec3b>(y, x) = ((x / 4 + y / 4) % 2) ? cv::Vec3b(250, 240, 230) : cv::Vec3b(10, 20, 200);
  fs::create_directories(dir / "img");
  std::ofstream gt(dir / "groundtruth_rect.txt");
  std::vector<cv::Rect2d> boxes;
  for (int i = 0; i < n; ++i) {
    const int x = static_cast<int>(20 + vx * i), y = static_cast<int>(20 + vy * i);
    cv::Mat frame = background.clone();
    const bool is_absent = std::find(absent.begin(), absent.end(), i) != absent.end();
    if (!is_absent) texture.copyTo(frame(cv::Rect(x, y, size, size)));
    char name[32];
    std::snprintf(name, sizeof(name), "%05d.jpg", i + 1);
    cv::imwrite((dir / "img" / name).string(), frame, {cv::IMWRITE_JPEG_QUALITY, 95});
    if (is_absent) {
      gt << "NaN,NaN,NaN,NaN\n";
    } else {
      gt << x << "," << y << "," << size << "," << size << "\n";
    }
    boxes.emplace_back(x, y, size, size);
  }
  return boxes;
}

inline bool python_has_matplotlib() {
  for (const char* py : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(py) + " -c 'import matplotlib' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) == 0) return true;
  }
  return false;
}

}  // namespace skytrack::eval::test

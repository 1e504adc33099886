#include "skytrack/io/frame_source.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace fs = std::filesystem;

namespace skytrack::io {
namespace {

bool is_image_extension(std::string ext) {
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" ||
         ext == ".pgm" || ext == ".ppm";
}

class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(std::string dir, std::vector<std::string> files, double fps)
      : dir_(std::move(dir)), files_(std::move(files)), fps_(fps) {}

  Result<std::optional<Frame>> next() override {
    if (pos_ >= files_.size()) return std::optional<Frame>{};
    const int index = static_cast<int>(pos_);
    const std::string& path = files_[pos_++];
    cv::Mat img;
    try {
      img = cv::imread(path, cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      img.release();
    }
    if (img.empty()) return make_error(ErrorCode::kParseError, path + ": cannot decode image (corrupt or not an image)");
    Frame f;
    f.image = std::move(img);
    f.index = index;
    f.t = Timestamp{from_seconds(index / fps_)};
    f.name = fs::path(path).filename().string();
    return std::optional<Frame>(std::move(f));
  }
  [[nodiscard]] std::optional<double> fps() const override { return fps_; }
  [[nodiscard]] std::optional<int> frame_count() const override { return static_cast<int>(files_.size()); }
  [[nodiscard]] std::string describe() const override {
    return "image folder " + dir_ + " (" + std::to_string(files_.size()) + " images)";
  }

 private:
  std::string dir_;
  std::vector<std::string> files_;
  double fps_;
  std::size_t pos_ = 0;
};

class CaptureSource final : public FrameSource {
 public:
  CaptureSource(std::string what, std::unique_ptr<cv::VideoCapture> cap, bool live)
      : what_(std::move(what)), cap_(std::move(cap)), live_(live) {
    const double f = cap_->get(cv::CAP_PROP_FPS);
    if (f > 0 && f < 1000) fps_ = f;
    const double n = cap_->get(cv::CAP_PROP_FRAME_COUNT);
    if (!live_ && n > 0) count_ = static_cast<int>(n);
  }

  Result<std::optional<Frame>> next() override {
    cv::Mat img;
    bool got = false;
    try {
      got = cap_->read(img);
    } catch (const cv::Exception& e) {
      ++index_;
      return make_error(ErrorCode::kParseError, what_ + ": frame " + std::to_string(index_ - 1) + " cannot be decoded: " + e.what());
    }
    if (!got || img.empty()) return std::optional<Frame>{};
    Frame f;
    f.image = std::move(img);
    f.index = index_++;
    if (live_) {
      f.t = clock_.now();
    } else {
      const double msec = cap_->get(cv::CAP_PROP_POS_MSEC);
      f.t = msec > 0 || f.index == 0 ? Timestamp{from_seconds(msec * 1e-3)} : Timestamp{from_seconds(f.index / fps_.value_or(30.0))};
    }
    return std::optional<Frame>(std::move(f));
  }
  [[nodiscard]] std::optional<double> fps() const override { return fps_; }
  [[nodiscard]] std::optional<int> frame_count() const override { return count_; }
  [[nodiscard]] std::string describe() const override { return what_; }

 private:
  std::string what_;
  std::unique_ptr<cv::VideoCapture> cap_;
  bool live_;
  std::optional<double> fps_;
  std::optional<int> count_;
  int index_ = 0;
  SteadyClock clock_;
};

bool is_integer(const std::string& s) {
  return !s.empty() && s.size() < 4 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

Result<std::vector<std::string>> list_image_files(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return make_error(ErrorCode::kNotFound, dir + ": not a directory");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file() && is_image_extension(e.path().extension().string())) files.push_back(e.path().string());
  }
  if (ec) return make_error(ErrorCode::kIoError, dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

Result<std::unique_ptr<FrameSource>> open_image_folder(const std::string& dir, double fps) {
  std::string folder = dir;
  auto files = list_image_files(folder);
  if (!files) return files.error();
  if (files->empty() && fs::is_directory(fs::path(dir) / "img")) {
    folder = (fs::path(dir) / "img").string();
    files = list_image_files(folder);
    if (!files) return files.error();
  }
  if (files->empty()) return make_error(ErrorCode::kNotFound, dir + ": no image files (jpg, png, bmp, tif, pgm, ppm) in the folder");
  if (!(fps > 0)) return make_error(ErrorCode::kInvalidArgument, "fps must be positive");
  return std::unique_ptr<FrameSource>(std::make_unique<ImageFolderSource>(folder, std::move(*files), fps));
}

Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec) {
  if (spec.empty()) return make_error(ErrorCode::kInvalidArgument, "empty input");
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return open_image_folder(spec);
  auto cap = std::make_unique<cv::VideoCapture>();
  bool live = false;
  std::string what;
  try {
    if (is_integer(spec)) {
      live = true;
      what = "camera " + spec;
      cap->open(std::stoi(spec));
    } else if (spec.find("://") != std::string::npos) {
      live = true;
      what = "stream " + spec;
      cap->open(spec);
    } else {
      if (!fs::exists(spec, ec)) return make_error(ErrorCode::kNotFound, spec + ": no such file or directory");
      if (fs::file_size(spec, ec) == 0) return make_error(ErrorCode::kParseError, spec + ": empty file");
      what = "video " + spec;
      cap->open(spec);
    }
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIoError, spec + ": " + e.what());
  }
  if (!cap->isOpened()) return make_error(ErrorCode::kIoError, what + ": cannot be opened (not a video, unsupported codec, or device unavailable)");
  return std::unique_ptr<FrameSource>(std::make_unique<CaptureSource>(what, std::move(cap), live));
}

}  // namespace skytrack::io

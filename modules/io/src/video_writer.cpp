#include "skytrack/io/video_writer.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <filesystem>

namespace skytrack::io {

std::vector<VideoCodec> default_video_codecs() { return {{"mp4v", ".mp4"}, {"MJPG", ".avi"}}; }

Result<VideoWriter> VideoWriter::open(const std::string& path_stem, cv::Size frame_size_px, double fps,
                                      const std::vector<VideoCodec>& codecs) {
  if (frame_size_px.width <= 0 || frame_size_px.height <= 0)
    return make_error(ErrorCode::kInvalidArgument, "video frame size must be positive, got " +
                                                       std::to_string(frame_size_px.width) + "x" +
                                                       std::to_string(frame_size_px.height));
  if (!std::isfinite(fps) || fps <= 0)
    return make_error(ErrorCode::kInvalidArgument, "video fps must be positive and finite, got " + std::to_string(fps));
  if (codecs.empty()) return make_error(ErrorCode::kInvalidArgument, "no video codec to try");
  std::string tried;
  for (const auto& codec : codecs) {
    const std::string path = path_stem + codec.extension;
    tried += (tried.empty() ? "" : ", ") + codec.fourcc + " (" + path + ")";
    if (codec.fourcc.size() != 4) continue;
    auto writer = std::make_unique<cv::VideoWriter>();
    bool opened = false;
    try {
      const int fourcc = cv::VideoWriter::fourcc(codec.fourcc[0], codec.fourcc[1], codec.fourcc[2], codec.fourcc[3]);
      opened = writer->open(path, fourcc, fps, frame_size_px, true) && writer->isOpened();
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (opened) return VideoWriter(std::move(writer), path, codec.fourcc, frame_size_px, fps);
    // A failed open may leave an empty file behind; it would look like a broken video.
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) == 0) std::filesystem::remove(path, ec);
  }
  return make_error(ErrorCode::kIoError, "cannot open a video writer; tried " + tried);
}

VideoWriter::VideoWriter(std::unique_ptr<cv::VideoWriter> writer, std::string path, std::string fourcc, cv::Size size,
                         double fps)
    : writer_(std::move(writer)), path_(std::move(path)), fourcc_(std::move(fourcc)), size_(size), fps_(fps) {}

VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    close();
    writer_ = std::move(other.writer_);
    path_ = std::move(other.path_);
    fourcc_ = std::move(other.fourcc_);
    size_ = other.size_;
    fps_ = other.fps_;
    frames_ = other.frames_;
    resized_ = other.resized_;
  }
  return *this;
}

VideoWriter::~VideoWriter() { close(); }

bool VideoWriter::is_open() const { return writer_ && writer_->isOpened(); }

void VideoWriter::close() {
  if (!writer_) return;
  try {
    writer_->release();
  } catch (const cv::Exception&) {
    // Nothing more can be done for the file; the frames written so far are what the backend flushed.
  }
  writer_.reset();
}

Status VideoWriter::write(const cv::Mat& frame) {
  if (!is_open()) return make_error(ErrorCode::kFailedPrecondition, path_ + ": video writer is closed");
  if (frame.empty()) return make_error(ErrorCode::kInvalidArgument, path_ + ": empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    return make_error(ErrorCode::kInvalidArgument,
                      path_ + ": frame must be 8-bit grey or BGR, got type " + cv::typeToString(frame.type()));
  try {
    cv::Mat bgr;
    if (frame.channels() == 1) {
      cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
    } else {
      bgr = frame;
    }
    if (bgr.size() != size_) {
      cv::Mat resized;
      cv::resize(bgr, resized, size_, 0, 0, cv::INTER_AREA);
      bgr = resized;
      ++resized_;
    }
    writer_->write(bgr);
  } catch (const cv::Exception& e) {
    return make_error(ErrorCode::kIoError, path_ + ": writing frame " + std::to_string(frames_) + " failed: " + e.what());
  }
  ++frames_;
  return {};
}

}  // namespace skytrack::io

#pragma once
// Video writer for annotated output: an adapter over OpenCV's VideoWriter that picks a codec the
// build can actually open (mp4v in .mp4 first, Motion-JPEG in .avi as the fallback every OpenCV
// build has), keeps the frame size fixed and reports failures as Errors instead of writing nothing.

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"

namespace cv {
class VideoWriter;
}

namespace skytrack::io {

struct VideoCodec {
  std::string fourcc;     // four-character code, e.g. "mp4v"
  std::string extension;  // file extension with the dot, e.g. ".mp4"
};

// mp4v/.mp4 (plays everywhere), then MJPG/.avi (OpenCV's built-in encoder, always available).
std::vector<VideoCodec> default_video_codecs();

class VideoWriter {
 public:
  // Opens path_stem + extension with the first codec in `codecs` that the backend accepts.
  // Errors: frame size not positive, fps not positive and finite, empty codec list, or no codec opens
  // (the message names the path and every codec tried).
  static Result<VideoWriter> open(const std::string& path_stem, cv::Size frame_size_px, double fps,
                                  const std::vector<VideoCodec>& codecs = default_video_codecs());

  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  ~VideoWriter();  // closes the file (writes the container index), so an early return keeps the video playable

  // Appends one 8-bit grey or BGR frame. A frame of another size is resized to the opened size.
  // Errors: writer closed, empty frame, unsupported type, or the backend throws.
  Status write(const cv::Mat& frame);
  // Finishes the file. Idempotent; write() after close() is an error.
  void close();

  [[nodiscard]] bool is_open() const;
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& fourcc() const { return fourcc_; }
  [[nodiscard]] cv::Size frame_size_px() const { return size_; }
  [[nodiscard]] double fps() const { return fps_; }
  [[nodiscard]] int frames_written() const { return frames_; }
  // How many frames write() had to resize (frames of an image folder with mixed sizes).
  [[nodiscard]] int frames_resized() const { return resized_; }

 private:
  VideoWriter(std::unique_ptr<cv::VideoWriter> writer, std::string path, std::string fourcc, cv::Size size, double fps);

  std::unique_ptr<cv::VideoWriter> writer_;
  std::string path_;
  std::string fourcc_;
  cv::Size size_;
  double fps_ = 0.0;
  int frames_ = 0;
  int resized_ = 0;
};

}  // namespace skytrack::io

#pragma once
// Frame sources: where images come from (a video file, a folder of images, a camera, a stream URL).
// An adapter module: it owns the OpenCV video I/O so that trackers stay pure.

#include <opencv2/core.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/core/time.hpp"

namespace skytrack::io {

struct Frame {
  cv::Mat image;          // 8-bit BGR or grey
  int index = 0;          // 0-based position in the source (counts corrupt frames too)
  Timestamp t;            // capture time on the source's clock: index / fps for files, receive time for live sources
  std::string name;       // file name for image folders; empty otherwise
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame; std::nullopt at the end of the source. An Error (e.g. a corrupt image file)
  // concerns that frame only: the source has moved past it and next() may be called again.
  virtual Result<std::optional<Frame>> next() = 0;
  // Frames per second when the source knows it.
  [[nodiscard]] virtual std::optional<double> fps() const = 0;
  // Number of frames when known in advance (files and folders).
  [[nodiscard]] virtual std::optional<int> frame_count() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

// What the spec names: an existing directory -> image folder (or its img/ sub-folder); an integer ->
// camera index; a string with "://" -> stream URL; otherwise a video file.
Result<std::unique_ptr<FrameSource>> open_source(const std::string& spec);
Result<std::unique_ptr<FrameSource>> open_image_folder(const std::string& dir, double fps = 30.0);

// Image files (jpg, jpeg, png, bmp, tif, tiff, pgm, ppm) in a folder, sorted by name.
Result<std::vector<std::string>> list_image_files(const std::string& dir);

}  // namespace skytrack::io

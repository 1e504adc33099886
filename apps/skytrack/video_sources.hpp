#pragma once
// Video in and out for the live commands: RTP/H.264 URLs (udp://, rtp://) through the video module,
// everything else through io::open_source (files, folders, cameras, other stream URLs).
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "skytrack/core/result.hpp"
#include "skytrack/io/frame_source.hpp"

namespace skytrack::app {

Result<std::unique_ptr<io::FrameSource>> open_video_source(const std::string& spec);

// Where a live command's rendered frames go (skytrack sim --mavlink --video-out).
class VideoSink {
 public:
  virtual ~VideoSink() = default;
  virtual Status send(const cv::Mat& image_bgr, Timestamp t) = 0;
  [[nodiscard]] virtual nlohmann::json stats_json() const = 0;
};
Result<std::unique_ptr<VideoSink>> open_video_sink(const std::string& url, int width, int height, double fps);

}  // namespace skytrack::app

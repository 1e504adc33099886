#include "video_sources.hpp"

#include <algorithm>

#include "skytrack/video/open_source.hpp"
#include "skytrack/video/rtp_sender.hpp"

namespace skytrack::app {

Result<std::unique_ptr<io::FrameSource>> open_video_source(const std::string& spec) { return video::open_source(spec); }

namespace {

class RtpSink final : public VideoSink {
 public:
  explicit RtpSink(std::unique_ptr<video::RtpH264Sender> s) : s_(std::move(s)) {}
  Status send(const cv::Mat& image, Timestamp t) override { return s_->send(image, t); }
  [[nodiscard]] nlohmann::json stats_json() const override {
    const auto& st = s_->stats();
    const double n = static_cast<double>(std::max<int64_t>(1, st.frames_sent));
    return {{"url", s_->params().url},
            {"frames_sent", st.frames_sent},
            {"encoded_bytes", st.encoded_bytes},
            {"encode_ms_mean", static_cast<double>(st.encode_wall.count()) * 1e-6 / n},
            {"encode_ms_max", static_cast<double>(st.encode_wall_max.count()) * 1e-6}};
  }

 private:
  std::unique_ptr<video::RtpH264Sender> s_;
};

}  // namespace

Result<std::unique_ptr<VideoSink>> open_video_sink(const std::string& url, int width, int height, double fps) {
  video::RtpSenderParams p;
  p.url = url;
  p.width_px = width;
  p.height_px = height;
  p.fps = fps;
  auto s = video::RtpH264Sender::open(p);
  if (!s) return s.error();
  return std::unique_ptr<VideoSink>(std::make_unique<RtpSink>(std::move(*s)));
}

}  // namespace skytrack::app

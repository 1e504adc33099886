// Latency of the H.264 RTP video link on loopback: from the call of RtpH264Sender::send() to the decoded
// frame on RtpH264Receiver's reader thread (its arrival stamp), i.e. colour conversion + x264 encoding +
// RTP packetisation + UDP on loopback + depayloading + avdec_h264 + videoconvert + the hand-over.
// Frames are matched by the number drawn into each (frame_code.hpp). One process, one steady clock.
//
//   video_latency_bench [--frames N] [--fps F] [--sizes 1280x720,640x360] [--json FILE]
//
// Prints one line per size and, with --json, writes the figures (median, p99, max, encode time) as JSON.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "skytrack/video/frame_code.hpp"
#include "skytrack/video/rtp_receiver.hpp"
#include "skytrack/video/rtp_sender.hpp"

using namespace skytrack;
using namespace skytrack::video;

namespace {

uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// A camera-like moving scene: textured ground drifting, a target crossing it.
cv::Mat scene(int width, int height, int n) {
  cv::Mat img(height, width, CV_8UC3);
  const int shift = 3 * n;
  for (int y = 0; y < height; ++y) {
    auto* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < width; ++x) {
      const int u = x + shift;
      const int v = y + shift / 2;
      const int tex = ((u * 7 + v * 13) % 31) + ((u / 16 + v / 16) % 2) * 40;
      row[x] = cv::Vec3b(static_cast<uint8_t>(60 + tex), static_cast<uint8_t>(90 + tex + y * 40 / height),
                         static_cast<uint8_t>(70 + tex / 2));
    }
  }
  const int s = std::max(8, width / 24);
  const int bx = (n * width / 150) % (width - s);
  cv::rectangle(img, cv::Rect(bx, height / 2, s, s * 2 / 3), cv::Scalar(30, 30, 220), cv::FILLED);
  return img;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<size_t>(pos);
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

struct SizeResult {
  nlohmann::json json;
  bool ok = false;
};

SizeResult run_size(int width, int height, int frames, double fps) {
  SizeResult out;
  const uint16_t port = free_udp_port();
  RtpReceiverParams rp;
  rp.url = "udp://127.0.0.1:" + std::to_string(port);
  rp.stall_timeout_s = 2.0;
  auto rx = RtpH264Receiver::open(rp);
  if (!rx) {
    std::cerr << rx.error().describe() << "\n";
    return out;
  }
  RtpSenderParams sp;
  sp.url = rp.url;
  sp.width_px = width;
  sp.height_px = height;
  sp.fps = fps;
  auto tx = RtpH264Sender::open(sp);
  if (!tx) {
    std::cerr << tx.error().describe() << "\n";
    return out;
  }
  // Scenes drawn before the run, so that drawing is not timed; each frame gets its number on a copy.
  std::vector<cv::Mat> scenes;
  for (int i = 0; i < 30; ++i) scenes.push_back(scene(width, height, i));

  std::vector<int64_t> send_start_ns(static_cast<size_t>(frames), -1);
  std::vector<int64_t> send_end_ns(static_cast<size_t>(frames), -1);
  std::map<uint32_t, int64_t> arrival_ns;
  int unreadable = 0;
  std::thread reader([&] {
    for (;;) {
      auto f = (*rx)->next();
      if (!f.ok() || !f->has_value()) break;  // the stall after the last frame ends it
      const auto code = read_frame_code((*f)->image);
      if (!code) {
        ++unreadable;
        continue;
      }
      arrival_ns[*code] = (*f)->t.ns();
      if (static_cast<int>(*code) == frames - 1) break;
    }
  });
  SteadyClock clock;
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < frames; ++n) {
    std::this_thread::sleep_until(start + std::chrono::duration<double>(n / fps));
    cv::Mat img = scenes[static_cast<size_t>(n) % scenes.size()].clone();
    draw_frame_code(img, static_cast<uint32_t>(n));
    const Timestamp t0 = clock.now();
    const Status s = (*tx)->send(img, t0);
    send_end_ns[static_cast<size_t>(n)] = clock.now().ns();
    send_start_ns[static_cast<size_t>(n)] = t0.ns();
    if (!s.ok()) {
      std::cerr << s.error().describe() << "\n";
      break;
    }
  }
  reader.join();

  // The first GOP is left out: the decoder and the caches warm up on it.
  const int skip = std::min(sp.gop_frames, frames / 4);
  std::vector<double> latency_ms;
  std::vector<double> after_send_ms;
  std::vector<double> keyframe_ms;  // frames n with n % gop_frames == 0 (keyframes with SPS/PPS)
  std::vector<double> other_ms;
  for (const auto& [code, t] : arrival_ns) {
    if (static_cast<int>(code) < skip) continue;
    latency_ms.push_back(static_cast<double>(t - send_start_ns[code]) * 1e-6);
    (static_cast<int>(code) % sp.gop_frames == 0 ? keyframe_ms : other_ms).push_back(latency_ms.back());
    after_send_ms.push_back(static_cast<double>(t - send_end_ns[code]) * 1e-6);
  }
  const RtpSenderStats& ss = (*tx)->stats();
  const RtpReceiverStats rs = (*rx)->stats();
  const double encode_ms = ss.frames_sent > 0 ? to_seconds(ss.encode_wall) * 1e3 / static_cast<double>(ss.frames_sent) : 0;
  const double send_ms = ss.frames_sent > 0 ? to_seconds(ss.send_wall) * 1e3 / static_cast<double>(ss.frames_sent) : 0;
  out.json = {
      {"size", std::to_string(width) + "x" + std::to_string(height)},
      {"frames_sent", ss.frames_sent},
      {"frames_matched", latency_ms.size()},
      {"frames_left_out_warmup", skip},
      {"frames_received", rs.frames_received},
      {"frames_dropped_by_receiver", rs.frames_dropped},
      {"frames_unreadable", unreadable},
      {"latency_ms_median", percentile(latency_ms, 0.5)},
      {"latency_ms_p99", percentile(latency_ms, 0.99)},
      {"latency_ms_max", latency_ms.empty() ? 0.0 : *std::max_element(latency_ms.begin(), latency_ms.end())},
      {"after_send_ms_median", percentile(after_send_ms, 0.5)},
      {"keyframes_matched", keyframe_ms.size()},
      {"keyframe_latency_ms_median", percentile(keyframe_ms, 0.5)},
      {"other_frames_latency_ms_p99", percentile(other_ms, 0.99)},
      {"encode_ms_mean", encode_ms},
      {"encode_ms_max", to_seconds(ss.encode_wall_max) * 1e3},
      {"send_call_ms_mean", send_ms},
      {"bitrate_kbit_s", ss.frames_sent > 0 ? static_cast<double>(ss.encoded_bytes) * 8e-3 * fps / static_cast<double>(ss.frames_sent) : 0},
  };
  out.ok = !latency_ms.empty();
  std::printf("%s: %zu frames matched of %lld sent; latency median %.2f ms, p99 %.2f ms, max %.2f ms; encode %.2f ms/frame "
              "(max %.2f); send() %.2f ms; after send() returned: median %.2f ms; %.0f kbit/s; keyframes: median %.2f ms, "
              "other frames: p99 %.2f ms\n",
              out.json["size"].get<std::string>().c_str(), latency_ms.size(), static_cast<long long>(ss.frames_sent),
              out.json["latency_ms_median"].get<double>(), out.json["latency_ms_p99"].get<double>(),
              out.json["latency_ms_max"].get<double>(), encode_ms, to_seconds(ss.encode_wall_max) * 1e3, send_ms,
              out.json["after_send_ms_median"].get<double>(), out.json["bitrate_kbit_s"].get<double>(),
              percentile(keyframe_ms, 0.5), percentile(other_ms, 0.99));
  std::fflush(stdout);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300;
  double fps = 30.0;
  std::string sizes = "1280x720,640x360";
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--frames" && has_value) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--fps" && has_value) {
      fps = std::atof(argv[++i]);
    } else if (a == "--sizes" && has_value) {
      sizes = argv[++i];
    } else if (a == "--json" && has_value) {
      json_path = argv[++i];
    } else {
      std::cerr << "usage: video_latency_bench [--frames N] [--fps F] [--sizes WxH,WxH] [--json FILE]\n";
      return 2;
    }
  }
  if (frames < 2 || !(fps > 0)) {
    std::cerr << "--frames must be at least 2 and --fps positive\n";
    return 2;
  }
  nlohmann::json all = {{"frames", frames}, {"fps", fps}, {"hardware_threads", std::thread::hardware_concurrency()}, {"sizes", nlohmann::json::array()}};
  bool ok = true;
  std::stringstream list(sizes);
  for (std::string item; std::getline(list, item, ',');) {
    int w = 0;
    int h = 0;
    if (std::sscanf(item.c_str(), "%dx%d", &w, &h) != 2) {
      std::cerr << "--sizes: '" << item << "' is not WxH\n";
      return 2;
    }
    SizeResult r = run_size(w, h, frames, fps);
    ok = ok && r.ok;
    all["sizes"].push_back(r.json);
  }
  if (!json_path.empty()) {
    std::ofstream(json_path) << all.dump(2) << "\n";
  }
  return ok ? 0 : 1;
}

#pragma once
// The simulated onboard camera: what turns a rendered image into a sensor frame (motion blur, exposure,
// sensor noise) and the faults of the link that carries it (frame drops, latency).
//
// Times: a frame is exposed over [t_capture - exposure_time, t_capture]; it reaches the pipeline at
// t_image = t_capture + latency, where latency = latency_ms + jitter >= 0, and frames arrive in capture
// order (a frame never overtakes the one before it).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "skytrack/core/geometry.hpp"
#include "skytrack/core/random.hpp"

namespace skytrack::sim {

enum class ExposureMode { kFixed, kAuto };
enum class MotionBlurMode { kNone, kKernel, kSupersample };

struct ImageNoiseParams {
  double read_sigma_dn = 1.5;   // signal-independent noise (digital numbers, 8-bit)
  double shot_gain_dn = 0.04;   // shot noise: variance grows by this many DN^2 per DN of signal
  template <class V>
  void visit(V& v) {
    v.field("read_sigma_dn", read_sigma_dn, 0.0, 100.0);
    v.field("shot_gain_dn", shot_gain_dn, 0.0, 10.0);
  }
};

struct ExposureParams {
  ExposureMode mode = ExposureMode::kAuto;  // auto exposure follows the light with a lag
  double gain = 1.0;                        // fixed mode gain; auto mode starting gain
  double target_mean_dn = 115.0;            // auto: mean image level it steers to
  double time_constant_s = 0.8;             // auto: first-order lag of the gain
  double gain_min = 0.3;
  double gain_max = 4.0;
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {{"fixed", ExposureMode::kFixed}, {"auto", ExposureMode::kAuto}});
    v.field("gain", gain, 0.01, 100.0);
    v.field("target_mean_dn", target_mean_dn, 1.0, 254.0);
    v.field("time_constant_s", time_constant_s, 0.0, 100.0);
    v.field("gain_min", gain_min, 0.01, 100.0);
    v.field("gain_max", gain_max, 0.01, 100.0);
  }
};

struct MotionBlurParams {
  // kernel: one linear blur along the image motion of the ground point at the image centre during the
  // exposure (camera rotation and translation); supersample: the average of `samples` renders spread over
  // the exposure (exact, `samples` times the cost).
  MotionBlurMode mode = MotionBlurMode::kKernel;
  double exposure_time_ms = 8.0;   // shutter open time
  int samples = 4;                 // supersample mode
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode,
             {{"none", MotionBlurMode::kNone}, {"kernel", MotionBlurMode::kKernel}, {"supersample", MotionBlurMode::kSupersample}});
    v.field("exposure_time_ms", exposure_time_ms, 0.0, 1000.0);
    v.field("samples", samples, 1, 64);
  }
};

struct FrameFaultParams {
  double drop_probability = 0.01;     // chance that a frame starts a run of lost frames
  double drop_burst_mean_frames = 1.5;// mean length of such a run (geometric)
  double latency_ms = 60.0;           // capture-to-delivery delay (seed 003 measured 3956 ms over Wi-Fi)
  double latency_jitter_ms = 10.0;    // uniform jitter added to the latency, in [0, jitter]
  template <class V>
  void visit(V& v) {
    v.field("drop_probability", drop_probability, 0.0, 1.0);
    v.field("drop_burst_mean_frames", drop_burst_mean_frames, 1.0, 1e4);
    v.field("latency_ms", latency_ms, 0.0, 1e5);
    v.field("latency_jitter_ms", latency_jitter_ms, 0.0, 1e5);
  }
};

// Decides drops and latencies frame by frame from its own stream (Rng(seed, "frame_faults")).
class FrameLink {
 public:
  FrameLink(const FrameFaultParams& params, uint64_t seed) : p_(params), rng_(seed, "frame_faults") {}
  // Whether the frame captured now is lost.
  bool drop_next();
  // Delivery time of a frame captured at t_capture_ns (monotone over calls).
  int64_t delivery_ns(int64_t t_capture_ns);

 private:
  FrameFaultParams p_;
  Rng rng_;
  int burst_left_ = 0;
  int64_t last_delivery_ns_ = INT64_MIN;
};

// Linear motion-blur kernel for an image displacement over the exposure (pixels); 1x1 identity below
// half a pixel. Normalised, odd size, anti-aliased along the segment.
cv::Mat motion_blur_kernel(const Vec2& displacement_px);

// Correlates an 8-bit image (any channel count) with a motion_blur_kernel() and replicated borders, as
// cv::filter2D(in, out, -1, kernel, centre anchor, 0, BORDER_REPLICATE) does, within 1 DN of it: fixed
// point (weights in 1/65536 summing to exactly 1, sums in 1/256 DN) over the kernel's non-zero taps
// only. `out` must not be `in`.
class MotionBlurFilter {
 public:
  // With simd::active() at kAvx2 or above, rows of 32 bytes with every tap summed in registers; else the
  // portable loop (the same bytes; a test compares them under every level the host runs).
  void apply(const cv::Mat& in, const cv::Mat& kernel, cv::Mat& out);
  // apply() of cvtColor(rgba, COLOR_RGBA2BGR), the same bytes, with the conversion written straight
  // into the padded buffer (one pass over the frame less than converting, then padding).
  void apply_rgba(const cv::Mat& rgba, const cv::Mat& kernel, cv::Mat& bgr_out);

 private:
  void set_taps(const cv::Mat& kernel);  // taps_ and the padding ax_, ay_ of a kernel
  void run(cv::Size size, int channels, cv::Mat& out);  // the blur of padded_
  struct Tap {
    int dx, dy;   // offset of the source pixel from the output pixel
    uint32_t w;   // weight * 65536
  };
  std::vector<Tap> taps_;
  int ax_ = 0, ay_ = 0;  // padding: the kernel's half width and height
  std::vector<uint16_t> acc_;  // one row, in 1/256 DN
  std::vector<const uint8_t*> tap_rows_;  // per tap, its source row (the AVX2 path)
  std::vector<uint16_t> tap_weights_;
  cv::Mat padded_;
};

// Exposure and sensor noise: out = saturate(round(e + sigma(e) * z)), e = saturate(round(gain * in)), with
// sigma^2 = read^2 + shot_gain * e (the exposed signal) and z standard normal (quantised to 1/16, by
// inverse transform sampling of 16-bit uniforms, so |z| <= 4.2). z comes from a bank of 4 noise planes
// drawn once from Rng(seed, "camera_noise"); each frame
// reads a window of one plane chosen by a hash of (seed, frame index), so frames are reproducible one by
// one and their noise is independent up to the 1/4356 chance that two frames pick the same window.
// One fused pass after the colour conversion (about 0.1 ms at 640x360 with AVX-512, 0.35 ms with AVX2;
// the same bytes with any instruction set). RGBA or BGR in, BGR out.
class ImageNoise {
 public:
  ImageNoise(int width_px, int height_px, uint64_t seed);
  // The row pass for simd::active(): AVX-512 or AVX2 intrinsics, else the portable loop (the same bytes;
  // a test compares them under every level the host runs).
  void apply(const cv::Mat& rgba, double gain, const ImageNoiseParams& noise, uint64_t frame_index, cv::Mat& bgr_out);

 private:
  static constexpr int kPlanes = 4;
  static constexpr int kSlack = 32;   // window offsets 0..kSlack in each direction
  static constexpr double kZScale = 16.0;
  uint64_t seed_;
  std::vector<cv::Mat> planes_;  // CV_8SC3, z * 16
  cv::Mat bgr_;
};

// Mean level of an RGBA or BGR image on a sparse grid (for auto exposure).
double mean_level(const cv::Mat& rgba);

}  // namespace skytrack::sim

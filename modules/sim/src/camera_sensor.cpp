#include "skytrack/sim/camera_sensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace skytrack::sim {

namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Inverse of the standard normal CDF (Acklam's rational approximation, relative error < 1.2e-9).
double inverse_normal_cdf(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  const double pl = 0.02425;
  if (p < pl) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - pl) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// Standard-normal quantiles at the centres of 65536 equal-probability bins: a 16-bit uniform draws a
// normal value exactly distributed up to the bin width.
const std::array<float, 65536>& normal_table() {
  static const std::array<float, 65536> table = [] {
    std::array<float, 65536> t{};
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>(inverse_normal_cdf((static_cast<double>(i) + 0.5) / 65536.0));
    return t;
  }();
  return table;
}

}  // namespace

bool FrameLink::drop_next() {
  if (burst_left_ > 0) {
    --burst_left_;
    return true;
  }
  if (p_.drop_probability <= 0.0 || !rng_.bernoulli(p_.drop_probability)) return false;
  // Geometric burst length with the given mean (>= 1): this frame plus burst_left_ more.
  const double q = 1.0 - 1.0 / p_.drop_burst_mean_frames;
  while (q > 0.0 && rng_.bernoulli(q)) ++burst_left_;
  return true;
}

int64_t FrameLink::delivery_ns(int64_t t_capture_ns) {
  const double latency_ms = p_.latency_ms + (p_.latency_jitter_ms > 0.0 ? rng_.uniform(0.0, p_.latency_jitter_ms) : 0.0);
  const int64_t t = t_capture_ns + static_cast<int64_t>(std::llround(latency_ms * 1e6));
  last_delivery_ns_ = std::max(last_delivery_ns_, t);
  return last_delivery_ns_;
}

cv::Mat motion_blur_kernel(const Vec2& displacement_px) {
  const double len = displacement_px.norm();
  if (len < 0.5) return cv::Mat::ones(1, 1, CV_32F);
  const int half = static_cast<int>(std::ceil(0.5 * len)) + 1;
  cv::Mat k = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
  const int n = std::max(2, static_cast<int>(std::ceil(len * 4)));
  for (int i = 0; i < n; ++i) {  // bilinear splats of points spread evenly along the segment
    const double s = (static_cast<double>(i) + 0.5) / n - 0.5;
    const double x = half + s * displacement_px.x(), y = half + s * displacement_px.y();
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
    k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
    k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
    k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
  }
  return k / cv::sum(k)[0];
}

void apply_exposure_and_noise(const cv::Mat& rgba, double gain, const ImageNoiseParams& noise, uint64_t frame_seed,
                              cv::Mat& bgr_out) {
  CV_Assert(rgba.type() == CV_8UC4);
  bgr_out.create(rgba.rows, rgba.cols, CV_8UC3);
  float mean_lut[256], sigma_lut[256];
  for (int i = 0; i < 256; ++i) {
    const double s = std::min(gain * i, 255.0);
    mean_lut[i] = static_cast<float>(gain * i + 0.5);  // + 0.5: rounding when truncated below
    sigma_lut[i] = static_cast<float>(std::sqrt(noise.read_sigma_dn * noise.read_sigma_dn + noise.shot_gain_dn * s));
  }
  const auto& z = normal_table();
  const bool noiseless = noise.read_sigma_dn == 0.0 && noise.shot_gain_dn == 0.0;
  for (int y = 0; y < rgba.rows; ++y) {
    const uint8_t* in = rgba.ptr<uint8_t>(y);
    uint8_t* out = bgr_out.ptr<uint8_t>(y);
    for (int x = 0; x < rgba.cols; ++x) {
      const uint64_t h = noiseless ? 0 : splitmix64(frame_seed ^ (static_cast<uint64_t>(y) << 32 | static_cast<uint32_t>(x)));
      for (int c = 0; c < 3; ++c) {
        const uint8_t v = in[4 * x + (2 - c)];  // RGBA -> BGR
        float o = mean_lut[v];
        if (!noiseless) o += sigma_lut[v] * z[(h >> (16 * c)) & 0xFFFF];
        out[3 * x + c] = static_cast<uint8_t>(std::clamp(o, 0.0f, 255.0f));
      }
    }
  }
}

double mean_level(const cv::Mat& rgba) {
  double sum = 0.0;
  int n = 0;
  for (int y = 2; y < rgba.rows; y += 8) {
    const uint8_t* p = rgba.ptr<uint8_t>(y);
    for (int x = 2; x < rgba.cols; x += 8) {
      sum += (p[4 * x] + p[4 * x + 1] + p[4 * x + 2]) / 3.0;
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace skytrack::sim

#include "skytrack/sim/camera_sensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "skytrack/core/check.hpp"
#include "skytrack/core/simd.hpp"

#if defined(SKYTRACK_SIMD_X86)
#include <immintrin.h>
#endif

namespace skytrack::sim {

namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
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

namespace {

// acc[i] += (src[i] * w) >> 8: the tap's share in 1/256 DN, truncated (pmulhuw on the byte shifted up by
// 8 bits), so that 16-bit lanes hold the sum. (The portable row loop: the compiler vectorises it for its
// target; AVX2 hosts take blur_row_avx2.)
void accumulate_tap(const uint8_t* __restrict src, uint16_t w, uint16_t* __restrict acc, int n) {
  for (int i = 0; i < n; ++i)
    acc[i] = static_cast<uint16_t>(acc[i] + ((static_cast<uint32_t>(src[i]) << 8) * w >> 16));
}

// out[i] = acc[i] / 256, then acc[i] = the rounding constant for the next row.
void narrow_row(uint16_t* __restrict acc, uint8_t* __restrict out, int n, uint16_t init) {
  for (int i = 0; i < n; ++i) {
    out[i] = static_cast<uint8_t>(acc[i] >> 8);
    acc[i] = init;
  }
}

#if defined(SKYTRACK_SIMD_X86)
// One output row, 32 bytes at a time with every tap summed in registers: the row accumulator of the
// loop below never goes to memory (-?? % of the blur on an AVX2 AMD EPYC). The same sums, so the same
// bytes: unpacking a byte above a zero byte gives src << 8 in a 16-bit lane, and the unpack's lane
// order is undone by the pack.
__attribute__((target("avx2"))) void blur_row_avx2(const uint8_t* const* src, const uint16_t* w, std::size_t taps, uint16_t init,
                                                   uint8_t* out, int n) {
  const __m256i zero = _mm256_setzero_si256(), start = _mm256_set1_epi16(static_cast<int16_t>(init));
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    __m256i lo = start, hi = start;
    for (std::size_t t = 0; t < taps; ++t) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src[t] + i));
      const __m256i wt = _mm256_set1_epi16(static_cast<int16_t>(w[t]));
      lo = _mm256_add_epi16(lo, _mm256_mulhi_epu16(_mm256_unpacklo_epi8(zero, x), wt));
      hi = _mm256_add_epi16(hi, _mm256_mulhi_epu16(_mm256_unpackhi_epi8(zero, x), wt));
    }
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm256_packus_epi16(_mm256_srli_epi16(lo, 8), _mm256_srli_epi16(hi, 8)));
  }
  for (; i < n; ++i) {
    uint16_t a = init;
    for (std::size_t t = 0; t < taps; ++t) a = static_cast<uint16_t>(a + ((static_cast<uint32_t>(src[t][i]) << 8) * w[t] >> 16));
    out[i] = static_cast<uint8_t>(a >> 8);
  }
}
#endif

}  // namespace

void MotionBlurFilter::set_taps(const cv::Mat& kernel) {
  SKYTRACK_CHECK(kernel.type() == CV_32F && kernel.rows % 2 == 1 && kernel.cols % 2 == 1,
                 "MotionBlurFilter: the kernel must be CV_32F of odd size (motion_blur_kernel)");
  const int ax = ax_ = kernel.cols / 2, ay = ay_ = kernel.rows / 2;
  // Taps in 1/65536; the rounding error goes to the largest so that they sum to exactly 65536.
  taps_.clear();
  int64_t sum = 0;
  std::size_t largest = 0;
  for (int j = 0; j < kernel.rows; ++j)
    for (int i = 0; i < kernel.cols; ++i) {
      const auto w = static_cast<int64_t>(std::lround(static_cast<double>(kernel.at<float>(j, i)) * 65536.0));
      if (w <= 0) continue;
      if (!taps_.empty() && w > taps_[largest].w) largest = taps_.size();
      taps_.push_back({i - ax, j - ay, static_cast<uint32_t>(w)});
      sum += w;
    }
  SKYTRACK_CHECK(!taps_.empty(), "MotionBlurFilter: the kernel has no positive weight");
  taps_[largest].w = static_cast<uint32_t>(static_cast<int64_t>(taps_[largest].w) + (65536 - sum));
}

void MotionBlurFilter::apply(const cv::Mat& in, const cv::Mat& kernel, cv::Mat& out) {
  SKYTRACK_CHECK(in.depth() == CV_8U, "MotionBlurFilter::apply: the image must be 8-bit");
  SKYTRACK_CHECK(in.data != out.data, "MotionBlurFilter::apply: out must not be in");
  set_taps(kernel);
  cv::copyMakeBorder(in, padded_, ay_, ay_, ax_, ax_, cv::BORDER_REPLICATE);
  run(in.size(), in.channels(), out);
}

void MotionBlurFilter::apply_rgba(const cv::Mat& rgba, const cv::Mat& kernel, cv::Mat& bgr_out) {
  SKYTRACK_CHECK(rgba.type() == CV_8UC4, "MotionBlurFilter::apply_rgba: the image must be CV_8UC4");
  SKYTRACK_CHECK(rgba.data != bgr_out.data, "MotionBlurFilter::apply_rgba: bgr_out must not be rgba");
  set_taps(kernel);
  const int ax = ax_, ay = ay_, W = rgba.cols, H = rgba.rows;
  // The conversion straight into the padded buffer's interior, then its borders replicated as
  // copyMakeBorder(BORDER_REPLICATE) makes them: padded(y, x) = bgr(clamp(y - ay), clamp(x - ax)).
  padded_.create(H + 2 * ay, W + 2 * ax, CV_8UC3);
  cv::Mat inner = padded_(cv::Rect(ax, ay, W, H));
  const uchar* before = inner.data;
  cv::cvtColor(rgba, inner, cv::COLOR_RGBA2BGR);
  SKYTRACK_CHECK(inner.data == before, "MotionBlurFilter::apply_rgba: the conversion reallocated the padded interior");
  for (int y = ay; y < ay + H; ++y) {
    uint8_t* row = padded_.ptr<uint8_t>(y);
    for (int x = 0; x < ax; ++x) std::memcpy(row + 3 * x, row + 3 * ax, 3);
    for (int x = ax + W; x < W + 2 * ax; ++x) std::memcpy(row + 3 * x, row + 3 * (ax + W - 1), 3);
  }
  for (int y = 0; y < ay; ++y) padded_.row(ay).copyTo(padded_.row(y));
  for (int y = ay + H; y < H + 2 * ay; ++y) padded_.row(ay + H - 1).copyTo(padded_.row(y));
  run(rgba.size(), 3, bgr_out);
}

void MotionBlurFilter::run(cv::Size size, int cn, cv::Mat& out) {
  const int ax = ax_, ay = ay_;
  const int type = CV_MAKETYPE(CV_8U, cn);
  if (taps_.size() == 1) {  // all the weight on one tap: a shift
    padded_(cv::Rect(ax + taps_[0].dx, ay + taps_[0].dy, size.width, size.height)).copyTo(out);
    return;
  }
  // Each of the n taps (weights now < 65536) truncates at most 1/256 DN, so the sum of the shares is
  // within n/256 DN below the exact one: half of that is added back with the rounding. The accumulator
  // stays below 255 * 256 + 128 + 127 < 65536, and a flat image stays flat for n <= 256 taps.
  const auto init = static_cast<uint16_t>(128 + std::min<std::size_t>(taps_.size() / 2, 127));
  out.create(size, type);
  const int n = size.width * cn;
#if defined(SKYTRACK_SIMD_X86)
  if (simd::active() >= simd::Isa::kAvx2) {
    std::vector<const uint8_t*>& src = tap_rows_;
    std::vector<uint16_t>& w = tap_weights_;
    src.resize(taps_.size());
    w.resize(taps_.size());
    for (std::size_t t = 0; t < taps_.size(); ++t) w[t] = static_cast<uint16_t>(taps_[t].w);
    for (int y = 0; y < size.height; ++y) {
      for (std::size_t t = 0; t < taps_.size(); ++t)
        src[t] = padded_.ptr<uint8_t>(y + ay + taps_[t].dy) + static_cast<std::ptrdiff_t>(ax + taps_[t].dx) * cn;
      blur_row_avx2(src.data(), w.data(), taps_.size(), init, out.ptr<uint8_t>(y), n);
    }
    return;
  }
#endif
  acc_.assign(static_cast<std::size_t>(n), init);
  for (int y = 0; y < size.height; ++y) {
    for (const Tap& t : taps_)
      accumulate_tap(padded_.ptr<uint8_t>(y + ay + t.dy) + static_cast<std::ptrdiff_t>(ax + t.dx) * cn,
                     static_cast<uint16_t>(t.w), acc_.data(), n);
    narrow_row(acc_.data(), out.ptr<uint8_t>(y), n, init);
  }
}

ImageNoise::ImageNoise(int width_px, int height_px, uint64_t seed) : seed_(seed) {
  // z = round(16 x), x standard normal, by inverse transform sampling of 16-bit uniforms: value k of
  // z covers the uniforms in [Phi((k - 0.5) / 16), Phi((k + 0.5) / 16)). Exact up to the 2^-16
  // resolution (|x| <= 4.2), four values per 64-bit draw: 3 million values in a few milliseconds
  // instead of 150 ms of std::normal_distribution, and the same on every standard library.
  std::array<double, 254> upper{};  // Phi((k + 0.5) / 16) for k = -127..126
  for (int k = -127; k < 127; ++k) upper[static_cast<std::size_t>(k + 127)] = 0.5 * std::erfc(-((k + 0.5) / kZScale) / std::sqrt(2.0));
  std::array<int8_t, 65536> table{};
  for (int i = 0, k = -127; i < 65536; ++i) {
    const double u = (i + 0.5) / 65536.0;
    while (k < 127 && u >= upper[static_cast<std::size_t>(k + 127)]) ++k;
    table[static_cast<std::size_t>(i)] = static_cast<int8_t>(k);
  }
  Rng rng(seed, "camera_noise");
  auto& engine = rng.engine();
  for (int p = 0; p < kPlanes; ++p) {
    cv::Mat plane(height_px + kSlack, width_px + kSlack, CV_8SC3);
    SKYTRACK_CHECK(plane.isContinuous(), "ImageNoise: a new noise plane is not continuous");
    auto* z = plane.ptr<int8_t>();
    const std::size_t n = plane.total() * 3;
    for (std::size_t i = 0; i < n; i += 4) {
      uint64_t bits = engine();
      for (std::size_t k = i; k < std::min(n, i + 4); ++k, bits >>= 16) z[k] = table[static_cast<std::size_t>(bits & 0xFFFF)];
    }
    planes_.push_back(plane);
  }
}

namespace {

// The fused exposure-and-noise pass over one row of interleaved BGR bytes:
//   e = min(255, rint(gain * in)),  out = clamp(rint(e + sqrt(var0 + var_per_dn * e) * z / kZScale), 0, 255)
// in single precision. Every operation is an IEEE-exact one (mul, add, sqrt, round to nearest even by
// the 1.5 * 2^23 trick) and the file is compiled without FMA contraction, so the AVX-512, AVX2 and
// portable versions (and the scalar tails) give the same bytes: a seed gives the same frames on any CPU.
struct NoiseRow {
  const uint8_t* in;
  const int8_t* z;  // standard normal * kZScale
  uint8_t* out;
  int n;            // bytes
  float gain, var0, var_per_dn, z_unit;
};

constexpr float kRoundMagic = 12582912.0f;  // 1.5 * 2^23: (x + m) - m = rint(x) for |x| < 2^22

inline uint8_t noise_value(uint8_t in, int8_t z, float gain, float var0, float var_per_dn, float z_unit) {
  float e = (static_cast<float>(in) * gain + kRoundMagic) - kRoundMagic;
  e = e < 255.0f ? e : 255.0f;
  const float s = __builtin_sqrtf(var0 + var_per_dn * e);
  float o = (e + s * (static_cast<float>(z) * z_unit) + kRoundMagic) - kRoundMagic;
  o = o < 0.0f ? 0.0f : o;
  o = o > 255.0f ? 255.0f : o;
  return static_cast<uint8_t>(static_cast<int>(o));
}

// The portable version, a plain loop: GCC's vectoriser widens the bytes, converts, takes the square roots
// and narrows again for the compiler's target (8 bytes at a time with SSE2).
void noise_row(const NoiseRow& r) {
  const uint8_t* __restrict in = r.in;
  const int8_t* __restrict z = r.z;
  uint8_t* __restrict out = r.out;
  const float gain = r.gain, var0 = r.var0, var_per_dn = r.var_per_dn, z_unit = r.z_unit;
  const int n = r.n;
  for (int i = 0; i < n; ++i) out[i] = noise_value(in[i], z[i], gain, var0, var_per_dn, z_unit);
}

#if defined(SKYTRACK_SIMD_X86)
// The same operations, 16 bytes at a time, written out: GCC's vectorisation of the loop above spends
// much of its time on comparison masks (0.26 -> 0.19 ms a frame here; an AVX2 version written the same
// way gains nothing). min/max give `a < b ? a : b` here: there is no NaN.
// (GCC 12's AVX-512 conversion intrinsics trip -Wmaybe-uninitialized on their own undefined operand.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) void noise_row_avx512(const NoiseRow& r) {
  const __m512 gain = _mm512_set1_ps(r.gain), var0 = _mm512_set1_ps(r.var0), var_per_dn = _mm512_set1_ps(r.var_per_dn);
  const __m512 z_unit = _mm512_set1_ps(r.z_unit), magic = _mm512_set1_ps(kRoundMagic);
  const __m512 zero = _mm512_setzero_ps(), c255 = _mm512_set1_ps(255.0f);
  int i = 0;
  for (; i + 16 <= r.n; i += 16) {
    const __m512 x = _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r.in + i))));
    const __m512 zf = _mm512_cvtepi32_ps(_mm512_cvtepi8_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(r.z + i))));
    __m512 e = _mm512_sub_ps(_mm512_add_ps(_mm512_mul_ps(x, gain), magic), magic);
    e = _mm512_min_ps(e, c255);
    const __m512 sd = _mm512_sqrt_ps(_mm512_add_ps(var0, _mm512_mul_ps(var_per_dn, e)));
    __m512 o = _mm512_sub_ps(_mm512_add_ps(_mm512_add_ps(e, _mm512_mul_ps(sd, _mm512_mul_ps(zf, z_unit))), magic), magic);
    o = _mm512_min_ps(_mm512_max_ps(o, zero), c255);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(r.out + i), _mm512_cvtepi32_epi8(_mm512_cvttps_epi32(o)));
  }
  for (; i < r.n; ++i) r.out[i] = noise_value(r.in[i], r.z[i], r.gain, r.var0, r.var_per_dn, r.z_unit);
}
#pragma GCC diagnostic pop

// The same operations 8 at a time, 32 bytes an iteration. GCC's AVX2 clone of the loop above spends most
// of its time widening and narrowing one byte lane at a time (0.60 -> 0.35 ms a frame on an AVX2-only
// AMD EPYC). Packing with unsigned saturation is exact: every value is already in [0, 255].
__attribute__((target("avx2"))) inline __m256i noise_lanes_avx2(__m256i in32, __m256i z32, __m256 gain, __m256 var0, __m256 var_per_dn,
                                                              __m256 z_unit) {
  const __m256 magic = _mm256_set1_ps(kRoundMagic), c255 = _mm256_set1_ps(255.0f);
  const __m256 x = _mm256_cvtepi32_ps(in32), zf = _mm256_cvtepi32_ps(z32);
  __m256 e = _mm256_sub_ps(_mm256_add_ps(_mm256_mul_ps(x, gain), magic), magic);
  e = _mm256_min_ps(e, c255);
  const __m256 sd = _mm256_sqrt_ps(_mm256_add_ps(var0, _mm256_mul_ps(var_per_dn, e)));
  __m256 o = _mm256_sub_ps(_mm256_add_ps(_mm256_add_ps(e, _mm256_mul_ps(sd, _mm256_mul_ps(zf, z_unit))), magic), magic);
  o = _mm256_min_ps(_mm256_max_ps(o, _mm256_setzero_ps()), c255);
  return _mm256_cvttps_epi32(o);
}

__attribute__((target("avx2"))) void noise_row_avx2(const NoiseRow& r) {
  const __m256 gain = _mm256_set1_ps(r.gain), var0 = _mm256_set1_ps(r.var0), var_per_dn = _mm256_set1_ps(r.var_per_dn);
  const __m256 z_unit = _mm256_set1_ps(r.z_unit);
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
  int i = 0;
  for (; i + 32 <= r.n; i += 32) {
    const __m256i xin = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.in + i));
    const __m256i zin = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.z + i));
    const __m128i xl = _mm256_castsi256_si128(xin), xh = _mm256_extracti128_si256(xin, 1);
    const __m128i zl = _mm256_castsi256_si128(zin), zh = _mm256_extracti128_si256(zin, 1);
    const __m256i o0 = noise_lanes_avx2(_mm256_cvtepu8_epi32(xl), _mm256_cvtepi8_epi32(zl), gain, var0, var_per_dn, z_unit);
    const __m256i o1 = noise_lanes_avx2(_mm256_cvtepu8_epi32(_mm_srli_si128(xl, 8)), _mm256_cvtepi8_epi32(_mm_srli_si128(zl, 8)), gain,
                                        var0, var_per_dn, z_unit);
    const __m256i o2 = noise_lanes_avx2(_mm256_cvtepu8_epi32(xh), _mm256_cvtepi8_epi32(zh), gain, var0, var_per_dn, z_unit);
    const __m256i o3 = noise_lanes_avx2(_mm256_cvtepu8_epi32(_mm_srli_si128(xh, 8)), _mm256_cvtepi8_epi32(_mm_srli_si128(zh, 8)), gain,
                                        var0, var_per_dn, z_unit);
    // packs work within 128-bit halves: the result holds 4-byte groups in the order 0 2 4 6 1 3 5 7 ...
    const __m256i p = _mm256_packus_epi16(_mm256_packus_epi32(o0, o1), _mm256_packus_epi32(o2, o3));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(r.out + i), _mm256_permutevar8x32_epi32(p, order));
  }
  for (; i < r.n; ++i) r.out[i] = noise_value(r.in[i], r.z[i], r.gain, r.var0, r.var_per_dn, r.z_unit);
}
#endif

// The version for an instruction-set level: the best written for it or a lower one.
using NoiseRowFn = void (*)(const NoiseRow&);
NoiseRowFn noise_row_for([[maybe_unused]] simd::Isa isa) {
#if defined(SKYTRACK_SIMD_X86)
  if (isa >= simd::Isa::kAvx512) return &noise_row_avx512;
  if (isa >= simd::Isa::kAvx2) return &noise_row_avx2;
#endif
  return &noise_row;
}

}  // namespace

void ImageNoise::apply(const cv::Mat& rgba, double gain, const ImageNoiseParams& noise, uint64_t frame_index,
                       cv::Mat& bgr_out) {
  SKYTRACK_CHECK(rgba.type() == CV_8UC4 || rgba.type() == CV_8UC3, "ImageNoise::apply: the image must be CV_8UC4 or CV_8UC3");
  if (rgba.type() == CV_8UC4) cv::cvtColor(rgba, bgr_, cv::COLOR_RGBA2BGR);
  const cv::Mat& in = rgba.type() == CV_8UC4 ? bgr_ : rgba;
  SKYTRACK_CHECK(in.data != bgr_out.data, "ImageNoise::apply: bgr_out must not be the input");
  if (noise.read_sigma_dn == 0.0 && noise.shot_gain_dn == 0.0) {
    cv::Mat lut(1, 256, CV_8U);
    for (int i = 0; i < 256; ++i) lut.at<uint8_t>(i) = cv::saturate_cast<uint8_t>(gain * i);
    cv::LUT(in, lut, bgr_out);
    return;
  }
  const uint64_t h = splitmix64(seed_ ^ splitmix64(frame_index + 0x51ED5EEDull));
  const cv::Mat& plane = planes_[h % kPlanes];
  const int ox = static_cast<int>((h >> 8) % (kSlack + 1)), oy = static_cast<int>((h >> 24) % (kSlack + 1));
  SKYTRACK_CHECK(plane.cols >= rgba.cols + ox && plane.rows >= rgba.rows + oy,
                 "ImageNoise::apply: the image is larger than the size the noise was made for");
  bgr_out.create(rgba.rows, rgba.cols, CV_8UC3);
  NoiseRow r{nullptr, nullptr, nullptr, rgba.cols * 3,
             static_cast<float>(gain),
             static_cast<float>(noise.read_sigma_dn * noise.read_sigma_dn),
             static_cast<float>(noise.shot_gain_dn),
             static_cast<float>(1.0 / kZScale)};
  const NoiseRowFn row = noise_row_for(simd::active());
  for (int y = 0; y < rgba.rows; ++y) {
    r.in = in.ptr<uint8_t>(y);
    r.z = plane.ptr<int8_t>(y + oy) + 3 * ox;
    r.out = bgr_out.ptr<uint8_t>(y);
    row(r);
  }
}

double mean_level(const cv::Mat& rgba) {
  SKYTRACK_CHECK(rgba.type() == CV_8UC4 || rgba.type() == CV_8UC3, "mean_level: the image must be CV_8UC4 or CV_8UC3");
  const int cn = rgba.channels();
  double sum = 0.0;
  int n = 0;
  for (int y = 2; y < rgba.rows; y += 8) {
    const uint8_t* p = rgba.ptr<uint8_t>(y);
    for (int x = 2; x < rgba.cols; x += 8) {
      sum += (p[cn * x] + p[cn * x + 1] + p[cn * x + 2]) / 3.0;
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace skytrack::sim

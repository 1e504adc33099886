#include "ground_raster.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace skytrack::sim::detail {

namespace {

constexpr int kLanes = 8;
using f8 = float __attribute__((vector_size(32)));
using i8 = int32_t __attribute__((vector_size(32)));
const f8 kLane = {0, 1, 2, 3, 4, 5, 6, 7};
// Declares `dst` holding the bits of `src` (a statement, so that no vector value crosses a function
// boundary, whose ABI would depend on the instruction set).
#define SKYTRACK_BITCAST(type, dst, src) \
  type dst;                              \
  std::memcpy(&dst, &(src), sizeof dst)

int pow2_at_least(int n) {
  int p = 1;
  while (p < n && p < 8192) p *= 2;
  return p;
}

int log2_exact(int p) {
  int k = 0;
  while ((1 << k) < p) ++k;
  return k;
}

// Fixed-point position (7 fractional bits, already wrapped into a padded level) -> texel index and weights.
// Bilinear RGBA8: out = lerp_x(lerp_y(t00, t01), lerp_y(t10, t11)) * light, saturated.
inline uint32_t bilinear(const uint32_t* t, int stride, int32_t fxy, int light_q9) {
  const int fx = fxy & 0x7F, fy = fxy >> 16;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  const __m128i top = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(t)), zero);
  const __m128i bot = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(t + stride)), zero);
  const __m128i v = _mm_add_epi16(top, _mm_srai_epi16(_mm_mullo_epi16(_mm_sub_epi16(bot, top), _mm_set1_epi16(static_cast<int16_t>(fy))), 7));
  const __m128i right = _mm_srli_si128(v, 8);
  const __m128i h = _mm_add_epi16(v, _mm_srai_epi16(_mm_mullo_epi16(_mm_sub_epi16(right, v), _mm_set1_epi16(static_cast<int16_t>(fx))), 7));
  // h * light: (h << 7) * light_q9 >> 16.
  const __m128i lit = _mm_mulhi_epu16(_mm_slli_epi16(h, 7), _mm_set1_epi16(static_cast<int16_t>(light_q9)));
  return static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(lit, lit))) | 0xFF000000u;
#else
  uint32_t out = 0xFF000000u;
  for (int c = 0; c < 3; ++c) {
    auto ch = [&](uint32_t p) { return static_cast<int>((p >> (8 * c)) & 0xFF); };
    const int l = ch(t[0]) + (((ch(t[stride]) - ch(t[0])) * fy) >> 7);
    const int r = ch(t[1]) + (((ch(t[stride + 1]) - ch(t[1])) * fy) >> 7);
    const int h = l + (((r - l) * fx) >> 7);
    out |= static_cast<uint32_t>(std::min(255, ((h << 7) * light_q9) >> 16)) << (8 * c);
  }
  return out;
#endif
}

}  // namespace

GroundRaster::Atlas GroundRaster::build(const cv::Mat& bgr, bool mirror) {
  Atlas a;
  a.mirror = mirror;
  cv::Mat level;
  cv::cvtColor(bgr, level, cv::COLOR_BGR2RGBA);
  a.w0 = pow2_at_least(level.cols);
  a.h0 = pow2_at_least(level.rows);
  if (a.w0 != level.cols || a.h0 != level.rows) cv::resize(level, level, cv::Size(a.w0, a.h0), 0, 0, cv::INTER_CUBIC);
  a.levels = std::min(log2_exact(a.w0), log2_exact(a.h0)) + 1;
  a.stride = a.w0 + 2 + (a.levels > 1 ? a.w0 / 2 + 2 : 0);
  int rows = a.h0 + 2;
  if (a.levels > 1) rows = std::max(rows, static_cast<int>(a.origin(a.levels - 1) / a.stride) + (a.h0 >> (a.levels - 1)) + 1);
  a.texels.assign(static_cast<std::size_t>(a.stride) * rows, 0u);
  for (int l = 0; l < a.levels; ++l) {
    if (l > 0) {  // glGenerateMipmap: a 2x2 box filter
      cv::Mat next;
      cv::resize(level, next, cv::Size(level.cols / 2, level.rows / 2), 0, 0, cv::INTER_AREA);
      level = next;
    }
    cv::Mat pad;
    cv::copyMakeBorder(level, pad, 1, 1, 1, 1, mirror ? cv::BORDER_REFLECT : cv::BORDER_WRAP);
    const std::size_t o = a.origin(l) - a.stride - 1;
    for (int y = 0; y < pad.rows; ++y)
      std::memcpy(&a.texels[o + static_cast<std::size_t>(y) * a.stride], pad.ptr(y), static_cast<std::size_t>(pad.cols) * 4);
  }
  return a;
}

GroundRaster::GroundRaster(const GroundTexture& g)
    : macro_(build(g.macro_bgr, g.mirror)),
      north_max_m_(g.north_max_m),
      east_min_m_(g.east_min_m),
      extent_m_(g.extent_m) {
  texel_per_m_e_ = macro_.w0 / g.size_e_m;
  texel_per_m_n_ = macro_.h0 / g.size_n_m;
  // Whole periods (even ones for mirroring) that make every texel coordinate on the ground quad positive.
  const double span_e = (g.extent_m + std::abs(g.east_min_m)) * texel_per_m_e_;
  const double span_n = (g.extent_m + std::abs(g.north_max_m)) * texel_per_m_n_;
  offset_x_ = static_cast<float>(2.0 * macro_.w0 * std::ceil(span_e / (2.0 * macro_.w0) + 1.0));
  offset_y_ = static_cast<float>(2.0 * macro_.h0 * std::ceil(span_n / (2.0 * macro_.h0) + 1.0));
  if (!g.detail_bgr.empty()) {
    detail_ = build(g.detail_bgr, false);
    detail_texel_per_m_ = detail_.w0 / g.detail_tile_m;
    const double span = g.extent_m * detail_texel_per_m_;
    detail_offset_ = static_cast<float>(detail_.w0 * std::max(1.0, std::ceil(span / detail_.w0 + 1.0)));
  }
}

namespace {

// Everything one row of the macro pass needs (plain values: the function below is compiled once per
// instruction set and must call nothing that is not inlined or local to this file).
struct RowJob {
  float g0, g1, g2, zr;                    // g and z_ndc at u = 0 of this row
  float h00, h01, h10, h11, h20, h21, zs;  // their steps along u (and the v steps of g for derivatives)
  float sx, sy, ex0, ny0, ext, offx, offy;
  float fw0, fh0;
  int w0, h0, stride, max_level, mirror, light_q9, width;
  const uint32_t* tex;
  uint32_t* row;
  int32_t* idx;
  int32_t* fxy;
  float *nn, *ee, *rr;
};

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__has_attribute)
#if __has_attribute(target_clones)
// AVX-512 / AVX2 / SSE2 versions, picked once at load time: 0.8 / 1.1 / 2.7 ms a 640x360 frame here.
#define SKYTRACK_GROUND_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
#endif
#ifndef SKYTRACK_GROUND_CLONES
#define SKYTRACK_GROUND_CLONES
#endif

SKYTRACK_GROUND_CLONES void macro_row(const RowJob& j) {
  int32_t* __restrict idx = j.idx;
  int32_t* __restrict fxy = j.fxy;
  float* __restrict nn = j.nn;
  float* __restrict ee = j.ee;
  float* __restrict rr = j.rr;
  const float g0 = j.g0, g1 = j.g1, g2 = j.g2, zr = j.zr, zs = j.zs;
  const float h00 = j.h00, h01 = j.h01, h10 = j.h10, h11 = j.h11, h20 = j.h20, h21 = j.h21;
  const float sx = j.sx, sy = j.sy, ex0 = j.ex0, ny0 = j.ny0, ext = j.ext, offx = j.offx, offy = j.offy;
  const float fw0 = j.fw0, fh0 = j.fh0;
  const int w0 = j.w0, h0 = j.h0, stride = j.stride, max_level = j.max_level, mirror = j.mirror;
  const int W = j.width;
  // Pass 1, eight pixels at a time (GCC/Clang vector extensions): ground point, mip level, wrapped
  // fixed-point texel position.
  for (int u0 = 0; u0 < W; u0 += kLanes) {
    const f8 fu = kLane + static_cast<float>(u0);
    const f8 w = g2 + fu * h20;
    const f8 zn = zr + fu * zs;
    const f8 inv = 1.0f / w;
    const f8 n = (g0 + fu * h00) * inv, e = (g1 + fu * h10) * inv;
    // In front of the camera, inside the depth range and the ground's extent.
    const i8 valid = (w > 0.0f) & (zn >= -1.0f) & (zn <= 1.0f) & (n <= ext) & (n >= -ext) & (e <= ext) & (e >= -ext);
    // Texel-space derivatives along u and v: d(a / w) = (da - (a / w) dw) / w.
    const f8 dxu = (h10 - e * h20) * inv * sx, dyu = (h00 - n * h20) * inv * sy;
    const f8 dxv = (h11 - e * h21) * inv * sx, dyv = (h01 - n * h21) * inv * sy;
    const f8 ru = dxu * dxu + dyu * dyu, rv = dxv * dxv + dyv * dyv;
    const f8 rho2 = ru > rv ? ru : rv;
    // Nearest level floor(log2(rho) + 0.5) (spec eq. 8.7, section 8.14.3): floor(k / 2) for 2 rho^2 in [2^k, 2^(k+1)).
    const f8 rho2x2 = 2.0f * rho2;
    SKYTRACK_BITCAST(i8, rho_bits, rho2x2);
    const i8 k = ((rho_bits >> 23) & 0xFF) - 127;
    i8 L = k >> 1;
    L = L < 0 ? 0 : L;
    L = L > max_level ? max_level : L;
    const i8 scale_bits = (127 - L) << 23;
    SKYTRACK_BITCAST(f8, scale, scale_bits);  // 2^-L
    const i8 wl = __builtin_convertvector(fw0 * scale, i8), hl = __builtin_convertvector(fh0 * scale, i8);
    // Continuous level-L texel coordinates (plus whole periods, so positive), 7 fractional bits.
    const f8 cxf = ((e - ex0) * sx + offx) * scale * 128.0f, cyf = ((ny0 - n) * sy + offy) * scale * 128.0f;
    const i8 cx = __builtin_convertvector(valid ? cxf : 0.0f, i8), cy = __builtin_convertvector(valid ? cyf : 0.0f, i8);
    // Wrap (section 8.14.2): repeat folds into [0, size), mirrored repeat into [0, size]; the taps then sit
    // at c - 1/2, from texel -1 to texel size (the padding).
    const i8 pw = wl << 7, ph = hl << 7;
    i8 rx = cx & ((pw << mirror) - 1), ry = cy & ((ph << mirror) - 1);
    rx = rx < 2 * pw - rx ? rx : 2 * pw - rx;  // repeat: rx < pw already
    ry = ry < 2 * ph - ry ? ry : 2 * ph - ry;
    rx -= 64;
    ry -= 64;
    const i8 ox = L == 0 ? 1 : w0 + 3, oy = L == 0 ? 1 : h0 - 2 * hl + 2 * L - 1;
    const i8 id = valid ? (oy + (ry >> 7)) * stride + ox + (rx >> 7) : -1;
    const i8 f = (rx & 0x7F) | ((ry & 0x7F) << 16);
    std::memcpy(idx + u0, &id, sizeof id);
    std::memcpy(fxy + u0, &f, sizeof f);
    std::memcpy(nn + u0, &n, sizeof n);
    std::memcpy(ee + u0, &e, sizeof e);
    std::memcpy(rr + u0, &rho2, sizeof rho2);
  }
  // Pass 2: the bilinear fetch, lit.
  for (int u = 0; u < W; ++u) {
    if (idx[u] < 0) continue;
    if ((j.row[u] >> 24) != 0) {  // an object (alpha 1) in front of the ground
      idx[u] = -1;
      continue;
    }
    j.row[u] = bilinear(j.tex + idx[u], stride, fxy[u], j.light_q9);
  }
}

}  // namespace

void GroundRaster::draw(const Eigen::Matrix4d& M, float light, cv::Mat& rgba) const {
  if (macro_.empty()) return;
  CV_Assert(rgba.type() == CV_8UC4);
  const int W = rgba.cols, H = rgba.rows;
  // Ground (n, e, 1) -> (u, v, 1) * w_clip: the viewport transform of clip_from_world's x, y, w rows.
  Eigen::Matrix3d Hg;
  for (int c = 0; c < 3; ++c) {
    const int mc = c == 2 ? 3 : c;  // world column: n, e, translation (z = 0)
    Hg(0, c) = 0.5 * W * M(0, mc) + (0.5 * W - 0.5) * M(3, mc);
    Hg(1, c) = 0.5 * H * M(1, mc) + (0.5 * H - 0.5) * M(3, mc);
    Hg(2, c) = M(3, mc);
  }
  if (std::abs(Hg.determinant()) < 1e-12 * std::max(1.0, Hg.cwiseAbs().maxCoeff())) return;  // camera in the plane
  // g = Hg^-1 (u, v, 1): the ground point is (g0, g1) / g2 with w_clip = 1 / g2; z_clip / w_clip = Mz . g.
  const Eigen::Matrix3d Hi = Hg.inverse();
  const Eigen::RowVector3d z_row = Eigen::RowVector3d(M(2, 0), M(2, 1), M(2, 3)) * Hi;

  const float sx = static_cast<float>(texel_per_m_e_), sy = static_cast<float>(texel_per_m_n_);
  const float ex0 = static_cast<float>(east_min_m_), ny0 = static_cast<float>(north_max_m_);
  const float ext = static_cast<float>(extent_m_);
  const float h00 = static_cast<float>(Hi(0, 0)), h01 = static_cast<float>(Hi(0, 1));
  const float h10 = static_cast<float>(Hi(1, 0)), h11 = static_cast<float>(Hi(1, 1));
  const float h20 = static_cast<float>(Hi(2, 0)), h21 = static_cast<float>(Hi(2, 1));
  const float zs = static_cast<float>(z_row(0));
  const int max_level = macro_.levels - 1;
  const int w0 = macro_.w0, h0 = macro_.h0, stride = macro_.stride;
  const float fw0 = static_cast<float>(w0), fh0 = static_cast<float>(h0);
  const bool mirror = macro_.mirror;
  const float offx = offset_x_, offy = offset_y_;
  const int light_q9 = std::clamp(static_cast<int>(std::lround(light * 512.0f)), 0, 65535);
  const bool has_detail = !detail_.empty();
  const auto padded = static_cast<std::size_t>((W + kLanes - 1) / kLanes * kLanes);
  idx_.resize(padded);
  fxy_.resize(padded);
  n_.resize(padded);
  e_.resize(padded);
  rho2_.resize(padded);
  int32_t* __restrict idx = idx_.data();
  int32_t* __restrict fxy = fxy_.data();
  float* __restrict nn = n_.data();
  float* __restrict ee = e_.data();
  float* __restrict rr = rho2_.data();
  const uint32_t* tex = macro_.texels.data();

  for (int v = 0; v < H; ++v) {
    uint32_t* __restrict row = reinterpret_cast<uint32_t*>(rgba.ptr(v));
    const double vv = v;
    const float g0 = static_cast<float>(Hi(0, 1) * vv + Hi(0, 2)), g1 = static_cast<float>(Hi(1, 1) * vv + Hi(1, 2));
    const float g2 = static_cast<float>(Hi(2, 1) * vv + Hi(2, 2));
    const float zr = static_cast<float>(z_row(1) * vv + z_row(2));
    RowJob j{g0, g1, g2, zr, h00, h01, h10, h11, h20, h21, zs, sx, sy, ex0, ny0, ext, offx, offy, fw0, fh0,
             w0, h0, stride, max_level, mirror ? 1 : 0, has_detail ? 512 : light_q9, W, tex, row, idx, fxy, nn, ee, rr};
    macro_row(j);
    if (!has_detail) continue;
    // Optional detail: nearest texel of the nearest level, out = macro * 2 * detail * light.
    const float dscale = static_cast<float>(detail_texel_per_m_);
    const float drho = dscale * dscale / std::max(sx * sx, sy * sy);
    for (int u = 0; u < W; ++u) {
      if (idx[u] < 0) continue;
      const int k = static_cast<int>((std::bit_cast<uint32_t>(2.0f * rr[u] * drho) >> 23) & 0xFF) - 127;
      const int L = std::clamp(k >> 1, 0, detail_.levels - 1);
      const float scale = std::bit_cast<float>(static_cast<uint32_t>(127 - L) << 23);
      const int wl = detail_.w0 >> L, hl = detail_.h0 >> L;
      const int x = static_cast<int>((ee[u] * dscale + detail_offset_) * scale) & (wl - 1);
      const int y = static_cast<int>((-nn[u] * dscale + detail_offset_) * scale) & (hl - 1);
      const uint32_t d = detail_.texels[detail_.origin(L) + static_cast<std::size_t>(y) * detail_.stride + x];
      uint32_t out = 0xFF000000u;
      for (int c = 0; c < 3; ++c) {
        const uint32_t m = (row[u] >> (8 * c)) & 0xFF, dc = (d >> (8 * c)) & 0xFF;
        // m * dc * 2 / 255 * light_q9 / 512, rounded (fits 32 bits for light < 16).
        const uint32_t lit = (m * dc * 2 * static_cast<uint32_t>(light_q9) + 65280u) / 130560u;
        out |= std::min<uint32_t>(255u, lit) << (8 * c);
      }
      row[u] = out;
    }
  }
}

}  // namespace skytrack::sim::detail

#include "ground_raster.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "skytrack/core/check.hpp"
#include "skytrack/core/simd.hpp"

#if defined(SKYTRACK_SIMD_X86)
#include <immintrin.h>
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

// One ground pixel from its texel index and 7-bit fractions (fxy = fx | fy << 16, already wrapped into a
// padded level): bilinear RGBA8, h = lerp_x(lerp_y(t00, t01), lerp_y(t10, t11)) with each lerp
// a + floor((b - a) f / 128), then lit: min(255, floor(h * light_q9 / 512)), or with the detail texel
// d: min(255, floor(h * d * light_q9 / 65536)) (d = 128 leaves h as it is). Alpha 255.
// The portable version is what every vectorised one must reproduce exactly (tested).
// t is the footprint as the pairs atlas holds it: t(x, y), t(x, y + 1), t(x + 1, y), t(x + 1, y + 1).
inline uint32_t shade_portable(const uint32_t* t, int32_t fxy, int light_q9, const uint32_t* d) {
  const int fx = fxy & 0x7F, fy = fxy >> 16;
  uint32_t out = 0xFF000000u;
  for (int c = 0; c < 3; ++c) {
    auto ch = [&](uint32_t p) { return static_cast<int>((p >> (8 * c)) & 0xFF); };
    const int l = ch(t[0]) + (((ch(t[1]) - ch(t[0])) * fy) >> 7);
    const int r = ch(t[2]) + (((ch(t[3]) - ch(t[2])) * fy) >> 7);
    const auto h = static_cast<uint32_t>(l + (((r - l) * fx) >> 7));
    const auto q = static_cast<uint32_t>(light_q9);
    const uint32_t lit = d != nullptr ? (h * static_cast<uint32_t>(ch(*d)) * q) >> 16 : ((h << 7) * q) >> 16;
    out |= std::min(255u, lit) << (8 * c);
  }
  return out;
}

#if defined(SKYTRACK_SIMD_X86)
inline uint32_t shade_sse2(const uint32_t* t, int32_t fxy, int light_q9, const uint32_t* d) {
  const int fx = fxy & 0x7F, fy = fxy >> 16;
  const __m128i zero = _mm_setzero_si128();
  // (t00, t01, t10, t11) -> top (t00, t10), bottom (t01, t11)
  const __m128i q = _mm_shuffle_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(t)), 0xD8);
  const __m128i top = _mm_unpacklo_epi8(q, zero);
  const __m128i bot = _mm_unpackhi_epi8(q, zero);
  const __m128i v = _mm_add_epi16(top, _mm_srai_epi16(_mm_mullo_epi16(_mm_sub_epi16(bot, top), _mm_set1_epi16(static_cast<int16_t>(fy))), 7));
  const __m128i right = _mm_srli_si128(v, 8);
  const __m128i h = _mm_add_epi16(v, _mm_srai_epi16(_mm_mullo_epi16(_mm_sub_epi16(right, v), _mm_set1_epi16(static_cast<int16_t>(fx))), 7));
  // h * light: (h << 7) * light_q9 >> 16; with detail (h * d) * light_q9 >> 16 (h * d < 2^16).
  const __m128i hd = d != nullptr ? _mm_mullo_epi16(h, _mm_unpacklo_epi8(_mm_cvtsi32_si128(static_cast<int>(*d)), zero)) : _mm_slli_epi16(h, 7);
  const __m128i lit = _mm_mulhi_epu16(hd, _mm_set1_epi16(static_cast<int16_t>(light_q9)));
  // min(lit, 255) as unsigned (packus alone would read values above 32767 as negative).
  const __m128i lit8 = _mm_sub_epi16(lit, _mm_subs_epu16(lit, _mm_set1_epi16(255)));
  return static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(lit8, lit8))) | 0xFF000000u;
}
#endif

}  // namespace

GroundRaster::Atlas GroundRaster::build(const cv::Mat& bgr, bool mirror, bool with_pairs) {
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
  if (with_pairs) {
    const std::size_t n = a.texels.size(), stride = static_cast<std::size_t>(a.stride);
    a.pairs.assign(2 * n, 0u);
    for (std::size_t i = 0; i < n; ++i) {
      a.pairs[2 * i] = a.texels[i];
      a.pairs[2 * i + 1] = i + stride < n ? a.texels[i + stride] : 0u;
    }
    std::vector<uint32_t>().swap(a.texels);
  }
  return a;
}

GroundRaster::GroundRaster(const GroundTexture& g)
    : macro_(build(g.macro_bgr, g.mirror, true)),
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
    detail_ = build(g.detail_bgr, false, false);
    detail_texel_per_m_ = detail_.w0 / g.detail_tile_m;
    const double span = g.extent_m * detail_texel_per_m_;
    detail_offset_ = static_cast<float>(detail_.w0 * std::max(1.0, std::ceil(span / detail_.w0 + 1.0)));
  }
}

namespace {

// Everything one row of the coordinate pass needs (plain values: the function below is compiled once per
// instruction set and must call nothing that is not inlined or local to this file).
struct RowJob {
  float g0, g1, g2, zr;                    // g and z_ndc at u = 0 of this row
  float h00, h01, h10, h11, h20, h21, zs;  // their steps along u (and the v steps of g for derivatives)
  float sx, sy, ex0, ny0, ext, offx, offy;
  int w0, h0, stride, max_level, mirror, width;
  // Detail texture (used when didx != nullptr).
  float dscale, doff, drho;
  int dw0, dh0, dstride, dmax_level;
  int32_t* idx;
  int32_t* fxy;
  int32_t* didx;
  const uint32_t* row;  // the row's RGBA pixels: groups of eight that objects cover wholly are skipped
};

// The coordinate pass, compiled for each level from one body: the portable version, and on x86-64 the
// x86-64-v3 and v4 ones (GCC contracts its multiply-adds into FMA there: their indices may differ from the
// portable ones by a rounding: the test bounds how many pixels that changes).
namespace portable {
#include "ground_coordinate_row.inc"
}  // namespace portable
#if defined(SKYTRACK_SIMD_X86)
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v3")
namespace v3 {
#include "ground_coordinate_row.inc"
}  // namespace v3
#pragma GCC pop_options
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
namespace v4 {
#include "ground_coordinate_row.inc"
}  // namespace v4
#pragma GCC pop_options
#endif

// Everything one row of the shading pass needs.
struct ShadeJob {
  const uint32_t* tex;
  const uint32_t* dtex;  // nullptr: no detail
  int stride, light_q9, width;
  const int32_t* idx;
  const int32_t* fxy;
  const int32_t* didx;
  uint32_t* row;
};

// Shades pixel u if the ground shows there (the ray meets the quad and no object is in front).
template <bool kSse2>
inline void shade_pixel(const ShadeJob& j, int u) {
  if (j.idx[u] < 0 || (j.row[u] >> 24) != 0) return;  // alpha 1: an object in front of the ground
  const uint32_t* d = j.dtex != nullptr ? j.dtex + j.didx[u] : nullptr;
#if defined(SKYTRACK_SIMD_X86)
  if constexpr (kSse2) {
    j.row[u] = shade_sse2(j.tex + 2 * static_cast<std::ptrdiff_t>(j.idx[u]), j.fxy[u], j.light_q9, d);
    return;
  }
#endif
  j.row[u] = shade_portable(j.tex + 2 * static_cast<std::ptrdiff_t>(j.idx[u]), j.fxy[u], j.light_q9, d);
}

template <bool kSse2>
void shade_row_scalar(const ShadeJob& j) {
  for (int u = 0; u < j.width; ++u) shade_pixel<kSse2>(j, u);
}

#if defined(SKYTRACK_SIMD_X86)
// Inside the closed loop the ground's texels are no longer in the caches when a frame starts (llvmpipe,
// the image effects and the tracker run in between): the shading took 1.8 ms a frame there against
// 1.25 ms alone. The coordinate pass has the whole row's texel indices ready, so the shading prefetches
// the footprints 32 pixels ahead, one every second pixel (neighbours share lines): -10 to -18 % of the
// ground inside the loop (alternating runs), nothing alone.
constexpr int kPrefetchAhead = 32, kPrefetchStep = 2;
// Eight pixels at a time with AVX2 gathers. The bilinear lerps run on two 16-bit fields per 32-bit lane
// (R and B, then G and A): a (128 - f) + b f <= 255 * 128 fits a field, and a + floor((b - a) f / 128) =
// floor((a (128 - f) + b f) / 128), so this gives shade_portable's bytes.
__attribute__((target("avx2"))) void shade_row_avx2(const ShadeJob& j) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i none = _mm256_set1_epi32(-1);
  const __m256i fields = _mm256_set1_epi32(0x00FF00FF);
  const __m256i c128 = _mm256_set1_epi16(128);
  const __m256i c255 = _mm256_set1_epi16(255);
  const __m256i light = _mm256_set1_epi16(static_cast<int16_t>(j.light_q9));
  const __m256i alpha = _mm256_set1_epi32(static_cast<int>(0xFF000000u));
  const uint32_t* tp = j.tex;
  const int* dp = reinterpret_cast<const int*>(j.dtex);
// (Macros, not lambdas: a lambda would not inherit the AVX2 target.)
#define SKYTRACK_LERP16(a, b, g, f) _mm256_srli_epi16(_mm256_add_epi16(_mm256_mullo_epi16(a, g), _mm256_mullo_epi16(b, f)), 7)
#define SKYTRACK_FIELDS(t, shift) _mm256_and_si256(_mm256_srli_epi32(t, shift), fields)
#define SKYTRACK_FIELD_LERP(shift)                                                                               \
  SKYTRACK_LERP16(SKYTRACK_LERP16(SKYTRACK_FIELDS(t00, shift), SKYTRACK_FIELDS(t10, shift), gy2, fy2),          \
                  SKYTRACK_LERP16(SKYTRACK_FIELDS(t01, shift), SKYTRACK_FIELDS(t11, shift), gy2, fy2), gx2, fx2)
  int u = 0;
  for (; u + 8 <= j.width; u += 8) {
    if (u + kPrefetchAhead + 8 <= j.width)
      for (int k = 0; k < 8; k += kPrefetchStep)
        _mm_prefetch(reinterpret_cast<const char*>(tp + 2 * static_cast<std::ptrdiff_t>(j.idx[u + kPrefetchAhead + k])), _MM_HINT_T0);
    const __m256i id = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.idx + u));
    const __m256i px = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.row + u));
    const __m256i m = _mm256_and_si256(_mm256_cmpgt_epi32(id, none), _mm256_cmpeq_epi32(_mm256_srli_epi32(px, 24), zero));
    if (_mm256_testz_si256(m, m)) continue;
    // One 16-byte load per pixel from the pairs atlas brings its 2x2 footprint (t00, t10, t01, t11: x
    // major). Eight scalar-addressed loads beat AVX2 gathers here (-11 % of the ground on an AMD EPYC Zen 3),
    // and a 4x4 transpose within the 128-bit halves gives the pixels back in their order. Pixels that
    // show no ground read texel 0.
    alignas(32) int32_t ids[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(ids), _mm256_and_si256(id, m));
#define SKYTRACK_QUADS(a, b)                                                                                              \
  _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(tp + 2 * static_cast<std::ptrdiff_t>(ids[a])))), \
                          _mm_loadu_si128(reinterpret_cast<const __m128i*>(tp + 2 * static_cast<std::ptrdiff_t>(ids[b]))), 1)
    const __m256i q04 = SKYTRACK_QUADS(0, 4), q15 = SKYTRACK_QUADS(1, 5), q26 = SKYTRACK_QUADS(2, 6), q37 = SKYTRACK_QUADS(3, 7);
#undef SKYTRACK_QUADS
    const __m256i ab_l = _mm256_unpacklo_epi32(q04, q15), ab_r = _mm256_unpackhi_epi32(q04, q15);
    const __m256i cd_l = _mm256_unpacklo_epi32(q26, q37), cd_r = _mm256_unpackhi_epi32(q26, q37);
    const __m256i t00 = _mm256_unpacklo_epi64(ab_l, cd_l), t10 = _mm256_unpackhi_epi64(ab_l, cd_l);
    const __m256i t01 = _mm256_unpacklo_epi64(ab_r, cd_r), t11 = _mm256_unpackhi_epi64(ab_r, cd_r);
    const __m256i f = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.fxy + u));
    const __m256i fx = _mm256_and_si256(f, _mm256_set1_epi32(0x7F)), fy = _mm256_srli_epi32(f, 16);
    const __m256i fx2 = _mm256_or_si256(fx, _mm256_slli_epi32(fx, 16)), fy2 = _mm256_or_si256(fy, _mm256_slli_epi32(fy, 16));
    const __m256i gx2 = _mm256_sub_epi16(c128, fx2), gy2 = _mm256_sub_epi16(c128, fy2);
    __m256i rb = SKYTRACK_FIELD_LERP(0), ga = SKYTRACK_FIELD_LERP(8);
    if (dp != nullptr) {
      const __m256i did = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.didx + u));
      const __m256i d = _mm256_mask_i32gather_epi32(zero, dp, did, m, 4);
      rb = _mm256_mullo_epi16(rb, _mm256_and_si256(d, fields));
      ga = _mm256_mullo_epi16(ga, _mm256_and_si256(_mm256_srli_epi32(d, 8), fields));
    } else {
      rb = _mm256_slli_epi16(rb, 7);
      ga = _mm256_slli_epi16(ga, 7);
    }
    rb = _mm256_min_epu16(_mm256_mulhi_epu16(rb, light), c255);
    ga = _mm256_min_epu16(_mm256_mulhi_epu16(ga, light), c255);
    const __m256i out = _mm256_or_si256(_mm256_or_si256(rb, _mm256_slli_epi32(ga, 8)), alpha);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(j.row + u), _mm256_blendv_epi8(px, out, m));
  }
  for (; u < j.width; ++u) shade_pixel<true>(j, u);
}
#undef SKYTRACK_FIELD_LERP
#undef SKYTRACK_FIELDS
#undef SKYTRACK_LERP16
#endif

}  // namespace

void GroundRaster::draw(const Eigen::Matrix4d& M, float light, cv::Mat& rgba) const {
  draw(M, light, rgba, simd::active(), simd::active());
}

void GroundRaster::draw(const Eigen::Matrix4d& M, float light, cv::Mat& rgba, simd::Isa coordinate_isa, simd::Isa shade_isa) const {
  SKYTRACK_CHECK(simd::compiled(coordinate_isa) && simd::host_supports(coordinate_isa) && simd::compiled(shade_isa) &&
                     simd::host_supports(shade_isa),
                 "GroundRaster::draw: an instruction-set level this build or CPU does not have");
  if (macro_.empty()) return;
  SKYTRACK_CHECK(rgba.type() == CV_8UC4, "GroundRaster::draw: the image must be CV_8UC4");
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
  const bool has_detail = !detail_.empty();
  const float dscale = static_cast<float>(detail_texel_per_m_);
  const auto padded = static_cast<std::size_t>((W + kLanes - 1) / kLanes * kLanes);
  idx_.resize(padded);
  fxy_.resize(padded);
  didx_.resize(has_detail ? padded : 0);
  RowJob j{};
  j.h00 = static_cast<float>(Hi(0, 0));
  j.h01 = static_cast<float>(Hi(0, 1));
  j.h10 = static_cast<float>(Hi(1, 0));
  j.h11 = static_cast<float>(Hi(1, 1));
  j.h20 = static_cast<float>(Hi(2, 0));
  j.h21 = static_cast<float>(Hi(2, 1));
  j.zs = static_cast<float>(z_row(0));
  j.sx = sx;
  j.sy = sy;
  j.ex0 = static_cast<float>(east_min_m_);
  j.ny0 = static_cast<float>(north_max_m_);
  j.ext = static_cast<float>(extent_m_);
  j.offx = offset_x_;
  j.offy = offset_y_;
  j.w0 = macro_.w0;
  j.h0 = macro_.h0;
  j.stride = macro_.stride;
  j.max_level = macro_.levels - 1;
  j.mirror = macro_.mirror ? 1 : 0;
  j.width = W;
  if (has_detail) {
    j.dscale = dscale;
    j.doff = detail_offset_;
    j.drho = dscale * dscale / std::max(sx * sx, sy * sy);
    j.dw0 = detail_.w0;
    j.dh0 = detail_.h0;
    j.dstride = detail_.stride;
    j.dmax_level = detail_.levels - 1;
  }
  j.idx = idx_.data();
  j.fxy = fxy_.data();
  j.didx = has_detail ? didx_.data() : nullptr;
  ShadeJob s{macro_.pairs.data(), has_detail ? detail_.texels.data() : nullptr, macro_.stride,
             std::clamp(static_cast<int>(std::lround(light * 512.0f)), 0, 65535), W, idx_.data(), fxy_.data(),
             has_detail ? didx_.data() : nullptr, nullptr};
  // Each pass the best version written for its level or a lower one.
  void (*coordinates)(const RowJob&) = &portable::coordinate_row;
  void (*shade)(const ShadeJob&) = &shade_row_scalar<false>;
#if defined(SKYTRACK_SIMD_X86)
  if (coordinate_isa >= simd::Isa::kAvx512) coordinates = &v4::coordinate_row;
  else if (coordinate_isa >= simd::Isa::kAvx2) coordinates = &v3::coordinate_row;
  if (shade_isa >= simd::Isa::kAvx2) shade = &shade_row_avx2;
  else if (shade_isa >= simd::Isa::kSse2) shade = &shade_row_scalar<true>;
#endif

  for (int v = 0; v < H; ++v) {
    const double vv = v;
    j.g0 = static_cast<float>(Hi(0, 1) * vv + Hi(0, 2));
    j.g1 = static_cast<float>(Hi(1, 1) * vv + Hi(1, 2));
    j.g2 = static_cast<float>(Hi(2, 1) * vv + Hi(2, 2));
    j.zr = static_cast<float>(z_row(1) * vv + z_row(2));
    s.row = reinterpret_cast<uint32_t*>(rgba.ptr(v));
    j.row = s.row;
    coordinates(j);
    shade(s);
  }
}

}  // namespace skytrack::sim::detail

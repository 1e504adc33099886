// fHOG features (Felzenszwalb et al. TPAMI 2010, section 6); see fhog.hpp for the exact definition.
#include "skytrack/vision/fhog.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/simd.hpp"

namespace skytrack::vision {
namespace {

constexpr float kTruncation = 0.2f;      // TPAMI 2010 sec. 6.2, alpha = 0.2
constexpr float kTextureWeight = 0.2357f; // 1/sqrt(18), TPAMI 2010 sec. 6.3
constexpr float kNormEps = 1e-4f;

struct Directions {
  std::vector<float> c, s;  // bin boundaries (k + 0.5) pi / O, k = 0..O-1
};

Directions make_directions(int orientations) {
  Directions d;
  for (int o = 0; o < orientations; ++o) {
    const double a = (o + 0.5) * M_PI / orientations;
    d.c.push_back(float(std::cos(a)));
    d.s.push_back(float(std::sin(a)));
  }
  return d;
}

// Contrast-sensitive bin by counting the bin boundaries the gradient's angle has passed: fold the
// gradient into the upper half plane (remembering the flip: + O bins), then angle > boundary k
// <=> cross(boundary direction k, gradient) > 0. Branch-free, so the compiler vectorises it.
[[gnu::always_inline]] inline int boundary_bin(float dx, float dy, const float* bc, const float* bs, int orientations) {
  const bool flip = dy < 0.0f || (dy == 0.0f && dx < 0.0f);
  const float fx = flip ? -dx : dx, fy = flip ? -dy : dy;
  int passed = 0;
  for (int k = 0; k < orientations; ++k) passed += (bc[k] * fy - bs[k] * fx) > 0.0f;
  const int b = passed + (flip ? orientations : 0);
  return b >= 2 * orientations ? b - 2 * orientations : b;
}

// Gradient of row y with the strongest channel per pixel; T is uchar or float, C the channel count.
template <class T, int C>
[[gnu::always_inline]] inline void row_gradient(const cv::Mat& img, int y, float* gx, float* gy) {
  const int w = img.cols;
  const T* up = img.ptr<T>(std::max(y - 1, 0));
  const T* mid = img.ptr<T>(y);
  const T* down = img.ptr<T>(std::min(y + 1, img.rows - 1));
  if constexpr (C == 1) {
    // One channel: the interior without the border clamps, so that it vectorises.
    for (int x = 1; x + 1 < w; ++x) {
      gx[x] = float(mid[x + 1]) - float(mid[x - 1]);
      gy[x] = float(down[x]) - float(up[x]);
    }
    for (const int x : {0, w - 1}) {
      gx[x] = float(mid[std::min(x + 1, w - 1)]) - float(mid[std::max(x - 1, 0)]);
      gy[x] = float(down[x]) - float(up[x]);
    }
    return;
  }
  for (int x = 0; x < w; ++x) {
    const int xl = std::max(x - 1, 0) * C, xr = std::min(x + 1, w - 1) * C, xc = x * C;
    float bdx = float(mid[xr]) - float(mid[xl]);
    float bdy = float(down[xc]) - float(up[xc]);
    float bm = bdx * bdx + bdy * bdy;
    for (int k = 1; k < C; ++k) {
      const float dx = float(mid[xr + k]) - float(mid[xl + k]);
      const float dy = float(down[xc + k]) - float(up[xc + k]);
      const float m = dx * dx + dy * dy;
      if (m > bm) {
        bm = m;
        bdx = dx;
        bdy = dy;
      }
    }
    gx[x] = bdx;
    gy[x] = bdy;
  }
}

}  // namespace

int fhog_orientation_bin(float dx, float dy, int orientations) {
  SKYTRACK_CHECK(orientations > 0, "fhog_orientation_bin: orientations must be positive");
  if (dx == 0.0f && dy == 0.0f) return 0;
  const Directions d = make_directions(orientations);
  return boundary_bin(dx, dy, d.c.data(), d.s.data(), orientations);
}

Fhog::Fhog(int cell_size_px, int orientations) : cell_(cell_size_px), orientations_(orientations) {
  SKYTRACK_CHECK(cell_size_px >= 1 && orientations >= 1, "Fhog: cell size and orientations must be positive");
  const Directions d = make_directions(orientations);
  cos_ = d.c;
  sin_ = d.s;
}

namespace {

// Step 2 for one row, with the orientation count known at compile time (9: KCF's) so that the boundary
// loop unrolls and the row vectorises; any other count takes the generic loop.
template <int O>
[[gnu::always_inline]] inline void row_bins(const float* gx, const float* gy, float* mag, int* bin, int w, const float* cs,
                                            const float* sn, int orientations) {
  for (int x = 0; x < w; ++x) {
    const float dx = gx[x], dy = gy[x];
    mag[x] = std::sqrt(dx * dx + dy * dy);
    bin[x] = boundary_bin(dx, dy, cs, sn, O > 0 ? O : orientations);
  }
}

// Step 5 over all cells (distinct buffers, so that the loops vectorise): a contrast-sensitive channel,
// adding its truncated values to the four texture channels, and a contrast-insensitive one. `norm`
// holds the four normalisers of every cell one after the other, as does `tex` the texture sums.
[[gnu::always_inline]] inline void sensitive_channel(const float* __restrict h, const float* __restrict norm,
                                                     float* __restrict out, float* __restrict tex, std::size_t cells) {
  const float* __restrict n0 = norm;
  const float* __restrict n1 = norm + cells;
  const float* __restrict n2 = norm + 2 * cells;
  const float* __restrict n3 = norm + 3 * cells;
  float* __restrict t0 = tex;
  float* __restrict t1 = tex + cells;
  float* __restrict t2 = tex + 2 * cells;
  float* __restrict t3 = tex + 3 * cells;
  for (std::size_t c = 0; c < cells; ++c) {
    const float a0 = std::min(h[c] * n0[c], kTruncation), a1 = std::min(h[c] * n1[c], kTruncation);
    const float a2 = std::min(h[c] * n2[c], kTruncation), a3 = std::min(h[c] * n3[c], kTruncation);
    out[c] = 0.5f * (a0 + a1 + a2 + a3);
    t0[c] += a0;
    t1[c] += a1;
    t2[c] += a2;
    t3[c] += a3;
  }
}

[[gnu::always_inline]] inline void insensitive_channel(const float* __restrict ha, const float* __restrict hz,
                                                       const float* __restrict norm, float* __restrict out, std::size_t cells) {
  const float* __restrict n0 = norm;
  const float* __restrict n1 = norm + cells;
  const float* __restrict n2 = norm + 2 * cells;
  const float* __restrict n3 = norm + 3 * cells;
  for (std::size_t c = 0; c < cells; ++c) {
    const float v = ha[c] + hz[c];
    out[c] = 0.5f * (std::min(v * n0[c], kTruncation) + std::min(v * n1[c], kTruncation) + std::min(v * n2[c], kTruncation) +
                     std::min(v * n3[c], kTruncation));
  }
}

}  // namespace

// AVX2 and portable versions of the whole computation (compute_avx2, compute_portable below, picked by
// simd::active()): 1.3-1.4x on a 96x96 BGR patch. This body and the helpers above are always_inline so
// that GCC compiles them into each version for its target (a function of another target is not inlined,
// and called per row they ran scalar, at twice the time). "avx2" and not "arch=x86-64-v3", which would
// also allow FMA and keep them out for the arch mismatch; the file is compiled without FMA contraction
// anyway, and the vectorised loops only widen element-wise float operations, so both versions give the
// same bits.
[[gnu::always_inline]] inline Status Fhog::compute_body(const cv::Mat& image, cv::Mat& out) {
  const int type = image.type();
  if (type != CV_8UC1 && type != CV_8UC3 && type != CV_32FC1)
    return make_error(ErrorCode::kInvalidArgument, "fhog: image must be CV_8UC1, CV_8UC3 or CV_32FC1, got " + cv::typeToString(type));
  const cv::Size n = cells(image.size());
  if (n.width < 1 || n.height < 1)
    return make_error(ErrorCode::kInvalidArgument, "fhog: image of " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                                       " px is smaller than one " + std::to_string(cell_) + " px cell");
  const int w = image.cols, h = image.rows;
  const int O = orientations_;
  const int bins = 2 * O;
  const int ncells = n.width * n.height;
  // Votes go to a histogram padded by one cell before and two after each axis, so that pixels near
  // the border vote without bounds checks; the padding is dropped (step 3: votes outside are lost).
  const int pw = n.width + 3, ph = n.height + 3;
  const std::size_t row_len = std::size_t(pw) * bins;
  hist_.assign(row_len * ph, 0.0f);
  // Step 3 in two stages: a row's pixels vote horizontally into a one-row histogram, which then adds
  // into the two cell rows around it with the row's vertical weights. Even and odd pixels vote into
  // separate rows: neighbouring pixels often share a bin, and one accumulator would make each vote
  // wait for the previous one's store. (The same sums as voting pixel by pixel, in another order.)
  row_hist_.assign(2 * row_len, 0.0f);
  grad_.resize(std::size_t(3 * w));  // gx, gy and magnitude of the current row

  // Horizontal interpolation weights (step 3), the same for every row.
  col_cell_.resize(std::size_t(w));
  col_weight_.resize(std::size_t(w));
  int* ix = col_cell_.data();
  float* wx1 = col_weight_.data();
  for (int x = 0; x < w; ++x) {
    const float xp = (x + 0.5f) / float(cell_) - 0.5f;
    ix[x] = (int(std::floor(xp)) + 1) * bins;  // padded column, as an offset
    wx1[x] = xp - std::floor(xp);
  }

  float* gx = grad_.data();
  float* gy = gx + w;
  float* mag = gy + w;
  bin_.resize(std::size_t(w));
  int* bin = bin_.data();
  const float* cs = cos_.data();
  const float* sn = sin_.data();
  float* ra = row_hist_.data();
  float* rb = ra + row_len;
  for (int y = 0; y < h; ++y) {
    switch (type) {
      case CV_8UC1: row_gradient<unsigned char, 1>(image, y, gx, gy); break;
      case CV_8UC3: row_gradient<unsigned char, 3>(image, y, gx, gy); break;
      default: row_gradient<float, 1>(image, y, gx, gy); break;
    }
    // Step 2 (fhog_orientation_bin, inlined and vectorisable).
    if (O == 9) row_bins<9>(gx, gy, mag, bin, w, cs, sn, O);
    else row_bins<0>(gx, gy, mag, bin, w, cs, sn, O);
    // Step 3: horizontal votes of the row.
    int x = 0;
    for (; x + 1 < w; x += 2) {
      const float m0 = mag[x], m1 = mag[x + 1];
      const int a0 = ix[x] + bin[x], a1 = ix[x + 1] + bin[x + 1];
      const float u0 = wx1[x], u1 = wx1[x + 1];
      ra[a0] += m0 * (1.0f - u0);
      ra[a0 + bins] += m0 * u0;
      rb[a1] += m1 * (1.0f - u1);
      rb[a1 + bins] += m1 * u1;
    }
    if (x < w) {
      const int a0 = ix[x] + bin[x];
      ra[a0] += mag[x] * (1.0f - wx1[x]);
      ra[a0 + bins] += mag[x] * wx1[x];
    }
    // ... and vertical: into the cell rows above and below the row's centre.
    const float yp = (y + 0.5f) / float(cell_) - 0.5f;
    const int iy = int(std::floor(yp)) + 1;
    const float wy1 = yp - std::floor(yp), wy0 = 1.0f - wy1;
    float* h0 = hist_.data() + std::size_t(iy) * row_len;
    float* h1 = h0 + row_len;
    for (std::size_t i = 0; i < row_len; ++i) {
      const float v = ra[i] + rb[i];
      h0[i] += v * wy0;
      h1[i] += v * wy1;
      ra[i] = 0.0f;
      rb[i] = 0.0f;
    }
  }
  // Keep only the map's cells, bin-major (bin b of cell c at b * ncells + c): the rest runs over cells.
  const std::size_t plane = std::size_t(ncells);
  hist_bins_.resize(plane * bins);
  for (int cy = 0; cy < n.height; ++cy) {
    const float* src = hist_.data() + (std::size_t(cy + 1) * pw + 1) * bins;
    for (int cx = 0; cx < n.width; ++cx)
      for (int b = 0; b < bins; ++b) hist_bins_[std::size_t(b) * plane + std::size_t(cy) * n.width + cx] = src[std::size_t(cx) * bins + b];
  }
  const float* hb = hist_bins_.data();

  // Step 4: cell energies over the contrast-insensitive histogram, into a map padded by one cell with
  // the border cells repeated (neighbours beyond the border are the border cell).
  const int ew = n.width + 2, eh = n.height + 2;
  energy_.assign(std::size_t(ew) * eh, 0.0f);
  for (int cy = 0; cy < n.height; ++cy) {
    float* e = energy_.data() + std::size_t(cy + 1) * ew + 1;
    const std::size_t c0 = std::size_t(cy) * n.width;
    for (int cx = 0; cx < n.width; ++cx) {
      float acc = 0.0f;
      for (int o = 0; o < O; ++o) {
        const float v = hb[std::size_t(o) * plane + c0 + cx] + hb[std::size_t(o + O) * plane + c0 + cx];
        acc += v * v;
      }
      e[cx] = acc;
    }
    e[-1] = e[0];
    e[n.width] = e[n.width - 1];
  }
  std::copy_n(energy_.data() + ew, ew, energy_.data());
  std::copy_n(energy_.data() + std::size_t(n.height) * ew, ew, energy_.data() + std::size_t(n.height + 1) * ew);

  // The four normalisers of every cell, (+,+), (-,+), (+,-), (-,-).
  norm_.resize(4 * plane);
  float* n0 = norm_.data();
  float* n1 = n0 + plane;
  float* n2 = n1 + plane;
  float* n3 = n2 + plane;
  for (int cy = 0; cy < n.height; ++cy) {
    const float* e = energy_.data() + std::size_t(cy + 1) * ew + 1;
    const float* eu = e - ew;
    const float* ed = e + ew;
    const std::size_t c0 = std::size_t(cy) * n.width;
    for (int cx = 0; cx < n.width; ++cx) {
      n0[c0 + cx] = 1.0f / std::sqrt(e[cx] + e[cx + 1] + ed[cx] + ed[cx + 1] + kNormEps);
      n1[c0 + cx] = 1.0f / std::sqrt(e[cx] + e[cx - 1] + ed[cx] + ed[cx - 1] + kNormEps);
      n2[c0 + cx] = 1.0f / std::sqrt(e[cx] + e[cx + 1] + eu[cx] + eu[cx + 1] + kNormEps);
      n3[c0 + cx] = 1.0f / std::sqrt(e[cx] + e[cx - 1] + eu[cx] + eu[cx - 1] + kNormEps);
    }
  }

  // Step 5, channel by channel over all cells.
  const int nch = channels();
  out.create(nch * n.height, n.width, CV_32F);
  SKYTRACK_CHECK(out.isContinuous(), "fhog: output must be continuous");
  float* dst = out.ptr<float>();
  float* tex = dst + std::size_t(3 * O) * plane;  // the texture channels accumulate in place
  std::fill(tex, tex + 4 * plane, 0.0f);
  for (int b = 0; b < bins; ++b) sensitive_channel(hb + std::size_t(b) * plane, norm_.data(), dst + std::size_t(b) * plane, tex, plane);
  for (int o = 0; o < O; ++o)
    insensitive_channel(hb + std::size_t(o) * plane, hb + std::size_t(o + O) * plane, norm_.data(), dst + std::size_t(bins + o) * plane, plane);
  for (std::size_t c = 0; c < 4 * plane; ++c) tex[c] *= kTextureWeight;
  return {};
}

Status Fhog::compute_portable(const cv::Mat& image, cv::Mat& out) { return compute_body(image, out); }

#if defined(SKYTRACK_SIMD_X86)
__attribute__((target("avx2"))) Status Fhog::compute_avx2(const cv::Mat& image, cv::Mat& out) { return compute_body(image, out); }
#endif

Status Fhog::compute(const cv::Mat& image, cv::Mat& out) {
#if defined(SKYTRACK_SIMD_X86)
  if (simd::active() >= simd::Isa::kAvx2) return compute_avx2(image, out);
#endif
  return compute_portable(image, out);
}

}  // namespace skytrack::vision

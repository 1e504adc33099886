// fHOG features (Felzenszwalb et al. TPAMI 2010, section 6); see fhog.hpp for the exact definition.
#include "skytrack/vision/fhog.hpp"

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"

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
inline int boundary_bin(float dx, float dy, const float* bc, const float* bs, int orientations) {
  const bool flip = dy < 0.0f || (dy == 0.0f && dx < 0.0f);
  const float fx = flip ? -dx : dx, fy = flip ? -dy : dy;
  int passed = 0;
  for (int k = 0; k < orientations; ++k) passed += (bc[k] * fy - bs[k] * fx) > 0.0f;
  const int b = passed + (flip ? orientations : 0);
  return b >= 2 * orientations ? b - 2 * orientations : b;
}

// Gradient of row y with the strongest channel per pixel; T is uchar or float, C the channel count.
template <class T, int C>
void row_gradient(const cv::Mat& img, int y, float* gx, float* gy) {
  const int w = img.cols;
  const T* up = img.ptr<T>(std::max(y - 1, 0));
  const T* mid = img.ptr<T>(y);
  const T* down = img.ptr<T>(std::min(y + 1, img.rows - 1));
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

Status Fhog::compute(const cv::Mat& image, cv::Mat& out) {
  const int type = image.type();
  if (type != CV_8UC1 && type != CV_8UC3 && type != CV_32FC1)
    return make_error(ErrorCode::kInvalidArgument, "fhog: image must be CV_8UC1, CV_8UC3 or CV_32FC1, got " + cv::typeToString(type));
  const cv::Size n = cells(image.size());
  if (n.width < 1 || n.height < 1)
    return make_error(ErrorCode::kInvalidArgument, "fhog: image of " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                                                       " px is smaller than one " + std::to_string(cell_) + " px cell");
  const int w = image.cols, h = image.rows;
  const int bins = 2 * orientations_;
  const int ncells = n.width * n.height;
  // Votes go to a histogram padded by one cell before and two after each axis, so that pixels near
  // the border vote without bounds checks; the padding is dropped (step 3: votes outside are lost).
  const int pw = n.width + 3, ph = n.height + 3;
  hist_.assign(std::size_t(pw) * ph * bins, 0.0f);
  energy_.assign(std::size_t(ncells), 0.0f);
  grad_.resize(std::size_t(3 * w));  // gx, gy and magnitude of the current row

  // Horizontal interpolation weights (step 3), the same for every row.
  col_cell_.resize(std::size_t(w));
  col_weight_.resize(std::size_t(w));
  int* ix = col_cell_.data();
  float* wx1 = col_weight_.data();
  for (int x = 0; x < w; ++x) {
    const float xp = (x + 0.5f) / float(cell_) - 0.5f;
    ix[x] = int(std::floor(xp)) + 1;  // padded column
    wx1[x] = xp - std::floor(xp);
  }

  float* gx = grad_.data();
  float* gy = gx + w;
  float* mag = gy + w;
  bin_.resize(std::size_t(w));
  int* bin = bin_.data();
  const float* cs = cos_.data();
  const float* sn = sin_.data();
  for (int y = 0; y < h; ++y) {
    switch (type) {
      case CV_8UC1: row_gradient<unsigned char, 1>(image, y, gx, gy); break;
      case CV_8UC3: row_gradient<unsigned char, 3>(image, y, gx, gy); break;
      default: row_gradient<float, 1>(image, y, gx, gy); break;
    }
    // Step 2 (fhog_orientation_bin, inlined and vectorisable).
    for (int x = 0; x < w; ++x) {
      const float dx = gx[x], dy = gy[x];
      mag[x] = std::sqrt(dx * dx + dy * dy);
      bin[x] = boundary_bin(dx, dy, cs, sn, orientations_);
    }
    // Step 3: bilinear votes into the padded histogram.
    const float yp = (y + 0.5f) / float(cell_) - 0.5f;
    const int iy = int(std::floor(yp)) + 1;
    const float wy1 = yp - std::floor(yp), wy0 = 1.0f - wy1;
    float* h0 = hist_.data() + std::size_t(iy) * pw * bins;
    float* h1 = h0 + std::size_t(pw) * bins;
    for (int x = 0; x < w; ++x) {
      const float m = mag[x];
      const int o0 = ix[x] * bins + bin[x], o1 = o0 + bins;
      const float ax1 = wx1[x], ax0 = 1.0f - ax1;
      h0[o0] += m * ax0 * wy0;
      h0[o1] += m * ax1 * wy0;
      h1[o0] += m * ax0 * wy1;
      h1[o1] += m * ax1 * wy1;
    }
  }
  // Keep only the map's cells, in the compact layout the rest uses.
  for (int cy = 0; cy < n.height; ++cy)
    std::copy_n(hist_.data() + (std::size_t(cy + 1) * pw + 1) * bins, std::size_t(n.width) * bins,
                hist_.data() + std::size_t(cy) * n.width * bins);

  // Step 4: cell energies over the contrast-insensitive histogram.
  for (int c = 0; c < ncells; ++c) {
    const float* hc = hist_.data() + std::size_t(c) * bins;
    float e = 0.0f;
    for (int o = 0; o < orientations_; ++o) {
      const float v = hc[o] + hc[o + orientations_];
      e += v * v;
    }
    energy_[std::size_t(c)] = e;
  }

  const int nch = channels();
  out.create(nch * n.height, n.width, CV_32F);
  SKYTRACK_CHECK(out.isContinuous(), "fhog: output must be continuous");
  float* dst = out.ptr<float>();
  const std::size_t plane = std::size_t(ncells);
  auto E = [&](int cy, int cx) {
    cy = std::clamp(cy, 0, n.height - 1);
    cx = std::clamp(cx, 0, n.width - 1);
    return energy_[std::size_t(cy) * n.width + cx];
  };
  for (int cy = 0; cy < n.height; ++cy) {
    for (int cx = 0; cx < n.width; ++cx) {
      const float e = E(cy, cx);
      const float e_r = E(cy, cx + 1), e_l = E(cy, cx - 1), e_d = E(cy + 1, cx), e_u = E(cy - 1, cx);
      float norm[4];
      norm[0] = 1.0f / std::sqrt(e + e_r + e_d + E(cy + 1, cx + 1) + kNormEps);  // (+,+)
      norm[1] = 1.0f / std::sqrt(e + e_l + e_d + E(cy + 1, cx - 1) + kNormEps);  // (-,+)
      norm[2] = 1.0f / std::sqrt(e + e_r + e_u + E(cy - 1, cx + 1) + kNormEps);  // (+,-)
      norm[3] = 1.0f / std::sqrt(e + e_l + e_u + E(cy - 1, cx - 1) + kNormEps);  // (-,-)
      const std::size_t c = std::size_t(cy) * n.width + cx;
      const float* hc = hist_.data() + c * bins;
      float texture[4] = {0.0f, 0.0f, 0.0f, 0.0f};
      for (int b = 0; b < bins; ++b) {
        float sum = 0.0f;
        for (int k = 0; k < 4; ++k) {
          const float t = std::min(hc[b] * norm[k], kTruncation);
          sum += t;
          texture[k] += t;
        }
        dst[std::size_t(b) * plane + c] = 0.5f * sum;
      }
      for (int o = 0; o < orientations_; ++o) {
        const float v = hc[o] + hc[o + orientations_];
        float sum = 0.0f;
        for (int k = 0; k < 4; ++k) sum += std::min(v * norm[k], kTruncation);
        dst[std::size_t(bins + o) * plane + c] = 0.5f * sum;
      }
      for (int k = 0; k < 4; ++k) dst[std::size_t(3 * orientations_ + k) * plane + c] = kTextureWeight * texture[k];
    }
  }
  return {};
}

}  // namespace skytrack::vision

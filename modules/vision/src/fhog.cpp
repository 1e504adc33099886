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
  std::vector<float> c, s;
};

Directions make_directions(int orientations) {
  Directions d;
  for (int o = 0; o < orientations; ++o) {
    const double a = o * M_PI / orientations;
    d.c.push_back(float(std::cos(a)));
    d.s.push_back(float(std::sin(a)));
  }
  return d;
}

inline int best_bin(float dx, float dy, const float* c, const float* s, int orientations) {
  float best = 0.0f;
  int bin = 0;
  for (int o = 0; o < orientations; ++o) {
    const float dot = c[o] * dx + s[o] * dy;
    if (dot > best) {
      best = dot;
      bin = o;
    } else if (-dot > best) {
      best = -dot;
      bin = o + orientations;
    }
  }
  return bin;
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
  const Directions d = make_directions(orientations);
  return best_bin(dx, dy, d.c.data(), d.s.data(), orientations);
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
  hist_.assign(std::size_t(ncells) * bins, 0.0f);
  energy_.assign(std::size_t(ncells), 0.0f);
  grad_.resize(std::size_t(2 * w));  // gx then gy of the current row

  // Horizontal interpolation weights (step 3), the same for every row.
  col_cell_.resize(std::size_t(w));
  col_weight_.resize(std::size_t(w));
  int* ix = col_cell_.data();
  float* wx1 = col_weight_.data();
  for (int x = 0; x < w; ++x) {
    const float xp = (x + 0.5f) / float(cell_) - 0.5f;
    ix[x] = int(std::floor(xp));
    wx1[x] = xp - float(ix[x]);
  }

  float* gx = grad_.data();
  float* gy = grad_.data() + w;
  for (int y = 0; y < h; ++y) {
    switch (type) {
      case CV_8UC1: row_gradient<unsigned char, 1>(image, y, gx, gy); break;
      case CV_8UC3: row_gradient<unsigned char, 3>(image, y, gx, gy); break;
      default: row_gradient<float, 1>(image, y, gx, gy); break;
    }
    const float yp = (y + 0.5f) / float(cell_) - 0.5f;
    const int iy = int(std::floor(yp));
    const float wy1 = yp - float(iy), wy0 = 1.0f - wy1;
    const bool row0 = iy >= 0 && iy < n.height, row1 = iy + 1 >= 0 && iy + 1 < n.height;
    float* h0 = row0 ? hist_.data() + std::size_t(iy) * n.width * bins : nullptr;
    float* h1 = row1 ? hist_.data() + std::size_t(iy + 1) * n.width * bins : nullptr;
    for (int x = 0; x < w; ++x) {
      const float dx = gx[x], dy = gy[x];
      const float m = std::sqrt(dx * dx + dy * dy);
      if (m == 0.0f) continue;
      const int b = best_bin(dx, dy, cos_.data(), sin_.data(), orientations_);
      const int cx = ix[x];
      const float ax1 = wx1[x], ax0 = 1.0f - ax1;
      const bool col0 = cx >= 0 && cx < n.width, col1 = cx + 1 >= 0 && cx + 1 < n.width;
      if (h0) {
        if (col0) h0[cx * bins + b] += m * ax0 * wy0;
        if (col1) h0[(cx + 1) * bins + b] += m * ax1 * wy0;
      }
      if (h1) {
        if (col0) h1[cx * bins + b] += m * ax0 * wy1;
        if (col1) h1[(cx + 1) * bins + b] += m * ax1 * wy1;
      }
    }
  }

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

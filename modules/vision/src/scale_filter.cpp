// DSST scale filter (Danelljan et al. TPAMI 2017 sec. 3.2, BMVC 2014 eq. 3-5); see scale_filter.hpp.
#include "skytrack/vision/scale_filter.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/simd.hpp"
#include "skytrack/vision/fft.hpp"

namespace skytrack::vision {
namespace {
// The scale samples are taken from one base patch holding the largest scale at this many times the
// model resolution, so every sample is a mild (at most 1.5x) bilinear reduction of the same pixels.
constexpr double kBaseOversample = 1.5;
}  // namespace

ScaleFilter::ScaleFilter(ScaleFilterParams params, bool grey_hog, bool aspect)
    : params_(params), grey_hog_(grey_hog), aspect_(aspect), fhog_(params.cell_size_px, 9) {
  SKYTRACK_CHECK(params_.scale_count >= 3 && params_.scale_count % 2 == 1, "ScaleFilter: scale_count must be odd and >= 3");
  const int S = params_.scale_count, c = S / 2;
  factors_.resize(std::size_t(S));
  window_.resize(std::size_t(S));
  cv::Mat ys(1, S, CV_32F);
  const double sigma = std::sqrt(double(S)) * params_.sigma_factor;
  for (int n = 0; n < S; ++n) {
    factors_[std::size_t(n)] = std::pow(params_.scale_step, n - c);
    // Interior of a Hann window of S + 2 points: no scale sample gets weight zero.
    window_[std::size_t(n)] = float(0.5 * (1.0 - std::cos(2.0 * M_PI * (n + 1) / (S + 1))));
    ys.at<float>(0, n) = float(std::exp(-0.5 * (n - c) * (n - c) / (sigma * sigma)));
  }
  fft::forward(ys, yf_, true);
  dft_ = ScaleDft(S);
}

ScaleDft::ScaleDft(int n) {
  SKYTRACK_CHECK(n >= 1, "ScaleDft: the length must be positive");
  cos_.resize(std::size_t(n));
  sin_.resize(std::size_t(n));
  for (int j = 0; j < n; ++j) {
    cos_[std::size_t(j)] = float(std::cos(2.0 * M_PI * j / n));
    sin_[std::size_t(j)] = float(std::sin(2.0 * M_PI * j / n));
  }
}

namespace {

// Bilinear resampling of an axis-aligned region of a grey image (borders replicated): output pixel
// (u, v) is the image at pixel-centre coordinates (x0 + u sx, y0 + v sy). The scale samples need
// nothing more than this, and cv::warpAffine's set-up costs more than the few hundred pixels of a
// sample (9 of its 17 us per sample).
void resample_grey(const cv::Mat& img, double x0, double y0, double sx, double sy, cv::Size out_size, cv::Mat& out,
                   std::vector<int>& cols, std::vector<float>& weights) {
  out.create(out_size, CV_8UC1);
  const int W = img.cols, H = img.rows;
  cols.resize(std::size_t(2 * out_size.width));
  weights.resize(std::size_t(out_size.width));
  for (int u = 0; u < out_size.width; ++u) {
    const double x = x0 + u * sx, fx = std::floor(x);
    cols[std::size_t(2 * u)] = std::clamp(int(fx), 0, W - 1);
    cols[std::size_t(2 * u + 1)] = std::clamp(int(fx) + 1, 0, W - 1);
    weights[std::size_t(u)] = float(x - fx);
  }
  for (int v = 0; v < out_size.height; ++v) {
    const double y = y0 + v * sy, fy = std::floor(y);
    const uchar* r0 = img.ptr<uchar>(std::clamp(int(fy), 0, H - 1));
    const uchar* r1 = img.ptr<uchar>(std::clamp(int(fy) + 1, 0, H - 1));
    const float wy = float(y - fy);
    uchar* o = out.ptr<uchar>(v);
    for (int u = 0; u < out_size.width; ++u) {
      const int a = cols[std::size_t(2 * u)], b = cols[std::size_t(2 * u + 1)];
      const float wx = weights[std::size_t(u)];
      const float top = r0[a] + wx * (r0[b] - r0[a]), bottom = r1[a] + wx * (r1[b] - r1[a]);
      o[u] = cv::saturate_cast<uchar>(top + wy * (bottom - top));
    }
  }
}

}  // namespace

void ScaleFilter::sample(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  const int S = params_.scale_count;
  const double largest = factors_.back();
  const cv::Size base_px(std::max(1, int(std::lround(model_px_.width * largest * kBaseOversample))),
                         std::max(1, int(std::lround(model_px_.height * largest * kBaseOversample))));
  sampler_.sample(image, centre, cv::Size2d(target.width * largest, target.height * largest), base_px, base_);
  const cv::Mat* base = &base_;
  if (grey_hog_ && base_.channels() == 3) {
    cv::cvtColor(base_, grey_base_, cv::COLOR_BGR2GRAY);
    base = &grey_base_;
  }
  const cv::Point2d base_centre(base_px.width / 2.0, base_px.height / 2.0);
  // Base pixels per target pixel, per axis.
  const double bx = base_px.width / (target.width * largest), by = base_px.height / (target.height * largest);
  int d = 0;
  for (int n = 0; n < S; ++n) {
    const double f = factors_[std::size_t(n)];
    // The sample's region, base pixels (aspect: the width by f, the height by 1 / f, within the base
    // region too, since 1 / f <= the largest factor).
    const double rw = target.width * f * bx, rh = target.height * (aspect_ ? 1.0 / f : f) * by;
    if (base->type() == CV_8UC1) {
      const double sx = rw / model_px_.width, sy = rh / model_px_.height;
      resample_grey(*base, base_centre.x - rw / 2.0 + 0.5 * sx - 0.5, base_centre.y - rh / 2.0 + 0.5 * sy - 0.5, sx, sy, model_px_, patch_,
                    cols_, weights_);
    } else {
      sampler_.sample(*base, base_centre, cv::Size2d(rw, rh), model_px_, patch_);
    }
    check_ok(fhog_.compute(patch_, hog_), "scale filter: fHOG of a model patch, which holds at least one cell");
    if (n == 0) {
      d = int(hog_.total());
      features_.create(S, d, CV_32F);
    }
    // Row n of the S x d feature matrix: the sample's features, weighted by the scale window.
    const float* h = hog_.ptr<float>();
    const float w = window_[std::size_t(n)];
    float* row = features_.ptr<float>(n);
    for (int i = 0; i < d; ++i) row[i] = h[i] * w;
  }
  dft_.forward(features_, spectra_);
}

// The DFT along the scale axis of every feature (column); see scale_filter.hpp. AVX2 and portable
// versions below, picked by simd::active(); the same bits (no FMA: see fhog.cpp).
[[gnu::always_inline]] inline void ScaleDft::forward_body(const cv::Mat& x, cv::Mat& spectra) {
  const int S = x.rows, d = x.cols;
  SKYTRACK_CHECK(S == size() && x.type() == CV_32F, "ScaleDft::forward: an n x d CV_32F matrix");
  spectra.create(S, d, CV_32FC2);
  re_.assign(std::size_t(d), 0.0f);
  im_.assign(std::size_t(d), 0.0f);
  for (int k = 0; k <= S / 2; ++k) {
    std::fill(re_.begin(), re_.end(), 0.0f);
    std::fill(im_.begin(), im_.end(), 0.0f);
    float* __restrict re = re_.data();
    float* __restrict im = im_.data();
    for (int m = 0; m < S; ++m) {
      const float c = cos_[std::size_t((k * m) % S)], sn = sin_[std::size_t((k * m) % S)];
      const float* __restrict xm = x.ptr<float>(m);
      for (int i = 0; i < d; ++i) {
        re[i] += c * xm[i];
        im[i] -= sn * xm[i];
      }
    }
    cv::Vec2f* out = spectra.ptr<cv::Vec2f>(k);
    for (int i = 0; i < d; ++i) out[i] = cv::Vec2f(re[i], im[i]);
    if (k > 0) {
      cv::Vec2f* mirror = spectra.ptr<cv::Vec2f>(S - k);
      for (int i = 0; i < d; ++i) mirror[i] = cv::Vec2f(re[i], -im[i]);
    }
  }
}

void ScaleDft::forward_portable(const cv::Mat& x, cv::Mat& spectra) { forward_body(x, spectra); }

#if defined(SKYTRACK_SIMD_X86)
__attribute__((target("avx2"))) void ScaleDft::forward_avx2(const cv::Mat& x, cv::Mat& spectra) {
  forward_body(x, spectra);
}
#endif

void ScaleDft::forward(const cv::Mat& x, cv::Mat& spectra) {
#if defined(SKYTRACK_SIMD_X86)
  if (simd::active() >= simd::Isa::kAvx2) {
    forward_avx2(x, spectra);
    return;
  }
#endif
  forward_portable(x, spectra);
}

void ScaleFilter::learn(bool first, double rate) {
  const int S = spectra_.rows, d = spectra_.cols;
  cv::Mat& num = new_num_;
  cv::Mat& den = new_den_;
  num.create(S, d, CV_32FC2);
  den.create(1, S, CV_32FC2);
  const cv::Vec2f* y = yf_.ptr<cv::Vec2f>();
  cv::Vec2f* pd = den.ptr<cv::Vec2f>();
  for (int n = 0; n < S; ++n) {
    const cv::Vec2f* x = spectra_.ptr<cv::Vec2f>(n);
    cv::Vec2f* pn = num.ptr<cv::Vec2f>(n);
    const float yr = y[n][0], yi = y[n][1];
    float energy = 0.0f;
    for (int i = 0; i < d; ++i) {
      // Y conj(X)
      pn[i] = cv::Vec2f(yr * x[i][0] + yi * x[i][1], yi * x[i][0] - yr * x[i][1]);
      energy += x[i][0] * x[i][0] + x[i][1] * x[i][1];
    }
    pd[n] = cv::Vec2f(energy, 0.0f);
  }
  if (first || num_.size() != num.size()) {
    num.copyTo(num_);
    den.copyTo(den_);
  } else {
    fft::blend(num, rate, num_);
    fft::blend(den, rate, den_);
  }
}

void ScaleFilter::init(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  const double aspect = target.width / target.height;
  const int min_side = 2 * params_.cell_size_px;
  int w = int(std::lround(std::sqrt(params_.model_area_px * aspect)));
  int h = int(std::lround(std::sqrt(params_.model_area_px / aspect)));
  model_px_ = cv::Size(std::max(w, min_side), std::max(h, min_side));
  sample(image, centre, target);
  learn(true, 1.0);
}

double ScaleFilter::estimate(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  SKYTRACK_CHECK(initialised(), "ScaleFilter::estimate before init");
  const int S = params_.scale_count;
  sample(image, centre, target);
  const int d = spectra_.cols;
  row_sum_.create(1, S, CV_32FC2);
  cv::Vec2f* acc = row_sum_.ptr<cv::Vec2f>();
  for (int n = 0; n < S; ++n) {
    const cv::Vec2f* a = num_.ptr<cv::Vec2f>(n);
    const cv::Vec2f* z = spectra_.ptr<cv::Vec2f>(n);
    float re = 0.0f, im = 0.0f;
    for (int i = 0; i < d; ++i) {
      re += a[i][0] * z[i][0] - a[i][1] * z[i][1];
      im += a[i][0] * z[i][1] + a[i][1] * z[i][0];
    }
    acc[n] = cv::Vec2f(re, im);
  }
  fft::divide(row_sum_, den_, params_.lambda, quotient_);
  fft::inverse_real(quotient_, response_, true);
  const float* r = response_.ptr<float>();
  const int best = int(std::max_element(r, r + S) - r);
  double offset = 0.0;
  if (best > 0 && best < S - 1) {
    const double l = r[best - 1], m = r[best], rr = r[best + 1];
    const double den = l - 2.0 * m + rr;
    if (den < 0.0) offset = std::clamp(0.5 * (l - rr) / den, -0.5, 0.5);
  }
  return std::pow(params_.scale_step, best + offset - S / 2);
}

void ScaleFilter::update(const cv::Mat& image, cv::Point2d centre, cv::Size2d target, int frames) {
  sample(image, centre, target);
  learn(false, frames <= 1 ? params_.learning_rate : 1.0 - std::pow(1.0 - params_.learning_rate, frames));
}

}  // namespace skytrack::vision

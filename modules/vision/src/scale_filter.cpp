// DSST scale filter (Danelljan et al. TPAMI 2017 sec. 3.2, BMVC 2014 eq. 3-5); see scale_filter.hpp.
#include "skytrack/vision/scale_filter.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/vision/fft.hpp"

namespace skytrack::vision {
namespace {
// The scale samples are taken from one base patch holding the largest scale at this many times the
// model resolution, so every sample is a mild (at most 1.5x) bilinear reduction of the same pixels.
constexpr double kBaseOversample = 1.5;
}  // namespace

ScaleFilter::ScaleFilter(ScaleFilterParams params, bool grey_hog) : params_(params), grey_hog_(grey_hog), fhog_(params.cell_size_px, 9) {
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
}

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
    sampler_.sample(*base, base_centre, cv::Size2d(target.width * f * bx, target.height * f * by), model_px_, patch_);
    (void)fhog_.compute(patch_, hog_);  // model_px_ holds at least one cell: cannot fail
    if (n == 0) {
      d = int(hog_.total());
      features_.create(d, S, CV_32F);
    }
    const float* h = hog_.ptr<float>();
    const float w = window_[std::size_t(n)];
    for (int i = 0; i < d; ++i) features_.at<float>(i, n) = h[i] * w;
  }
  fft::forward(features_, spectra_, true);
}

void ScaleFilter::learn(bool first) {
  const int S = params_.scale_count, d = spectra_.rows;
  cv::Mat& num = new_num_;
  cv::Mat& den = new_den_;
  num.create(d, S, CV_32FC2);
  den.create(1, S, CV_32FC2);
  den.setTo(cv::Scalar::all(0));
  const cv::Vec2f* y = yf_.ptr<cv::Vec2f>();
  cv::Vec2f* pd = den.ptr<cv::Vec2f>();
  for (int i = 0; i < d; ++i) {
    const cv::Vec2f* x = spectra_.ptr<cv::Vec2f>(i);
    cv::Vec2f* pn = num.ptr<cv::Vec2f>(i);
    for (int n = 0; n < S; ++n) {
      // Y conj(X)
      pn[n] = cv::Vec2f(y[n][0] * x[n][0] + y[n][1] * x[n][1], y[n][1] * x[n][0] - y[n][0] * x[n][1]);
      pd[n][0] += x[n][0] * x[n][0] + x[n][1] * x[n][1];
    }
  }
  if (first || num_.size() != num.size()) {
    num.copyTo(num_);
    den.copyTo(den_);
  } else {
    fft::blend(num, params_.learning_rate, num_);
    fft::blend(den, params_.learning_rate, den_);
  }
}

void ScaleFilter::init(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  const double aspect = target.width / target.height;
  const int min_side = 2 * params_.cell_size_px;
  int w = int(std::lround(std::sqrt(params_.model_area_px * aspect)));
  int h = int(std::lround(std::sqrt(params_.model_area_px / aspect)));
  model_px_ = cv::Size(std::max(w, min_side), std::max(h, min_side));
  sample(image, centre, target);
  learn(true);
}

double ScaleFilter::estimate(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  SKYTRACK_CHECK(initialised(), "ScaleFilter::estimate before init");
  const int S = params_.scale_count, d = spectra_.rows;
  sample(image, centre, target);
  row_sum_.create(1, S, CV_32FC2);
  row_sum_.setTo(cv::Scalar::all(0));
  cv::Vec2f* acc = row_sum_.ptr<cv::Vec2f>();
  for (int i = 0; i < d; ++i) {
    const cv::Vec2f* a = num_.ptr<cv::Vec2f>(i);
    const cv::Vec2f* z = spectra_.ptr<cv::Vec2f>(i);
    for (int n = 0; n < S; ++n) {
      acc[n][0] += a[n][0] * z[n][0] - a[n][1] * z[n][1];
      acc[n][1] += a[n][0] * z[n][1] + a[n][1] * z[n][0];
    }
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

void ScaleFilter::update(const cv::Mat& image, cv::Point2d centre, cv::Size2d target) {
  sample(image, centre, target);
  learn(false);
}

}  // namespace skytrack::vision

// The kernelized correlation filter (Henriques et al. TPAMI 2015); see correlation_filter.hpp.
#include "skytrack/vision/correlation_filter.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/vision/fft.hpp"

namespace skytrack::vision {
namespace {

// Cyclic distance of index i from 0 on a ring of n.
inline int wrapped(int i, int n) { return i > n / 2 ? i - n : i; }

// Vertex of the parabola through (-1, l), (0, m), (1, r); 0 when the three points are not a maximum.
inline double parabola_peak(double l, double m, double r) {
  const double den = l - 2.0 * m + r;
  if (!(den < 0.0)) return 0.0;
  return std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

}  // namespace

CorrelationFilter::CorrelationFilter(const KcfParams& params)
    : params_(params), fhog_(params.cell_size_px, params.hog_orientations) {}

void CorrelationFilter::init(const cv::Mat& frame, cv::Point2d centre_px, cv::Size2d target_px) {
  // Fixed template: the padded window is resampled to about template_size_px^2 template pixels.
  // A tiny target's window spans at least min_window_px on its shorter side (kcf_params.hpp (b)).
  double padding = params_.padding;
  if (params_.min_window_px > 0.0) {
    const double short_side = std::min(target_px.width, target_px.height);
    padding = std::max(padding, std::min(params_.max_padding, params_.min_window_px / short_side - 1.0));
  }
  const double pw = target_px.width * (1.0 + padding), ph = target_px.height * (1.0 + padding);
  const double t = std::sqrt(pw * ph) / params_.template_size_px;  // image px per template px
  const int cell = params_.cell_size_px;
  auto cells_for = [&](double side_px) {
    return fft::optimal_size(std::max(params_.min_template_cells, int(std::lround(side_px / t / cell))));
  };
  cells_ = cv::Size(cells_for(pw), cells_for(ph));
  colour_channels_ = params_.colour_features ? (frame.channels() == 3 ? 3 : 1) : 0;
  channels_ = fhog_.channels() + colour_channels_;
  template_px_ = cv::Size(cells_.width * cell, cells_.height * cell);
  window0_px_ = cv::Size2d(template_px_.width * t, template_px_.height * t);

  // Gaussian regression target peaked at the zero shift (TPAMI 2015 sec. 7), and its spectrum.
  const double sigma = std::sqrt(target_px.area()) / t * params_.output_sigma_factor / cell;
  cv::Mat y(cells_, CV_32F);
  for (int r = 0; r < cells_.height; ++r)
    for (int c = 0; c < cells_.width; ++c) {
      const double dr = wrapped(r, cells_.height), dc = wrapped(c, cells_.width);
      y.at<float>(r, c) = float(std::exp(-0.5 * (dr * dr + dc * dc) / (sigma * sigma)));
    }
  fft::forward(y, yf_);
  cv::createHanningWindow(hann_, cells_, CV_32F);
  if (params_.window_sigma_factor > 0.0) {
    // Narrow the cosine window towards the target: a Gaussian of the target's size (in cells) times
    // window_sigma_factor, so that the context around a small target weighs less in the features.
    const double sx = target_px.width / t / cell * params_.window_sigma_factor;
    const double sy = target_px.height / t / cell * params_.window_sigma_factor;
    for (int r = 0; r < cells_.height; ++r)
      for (int c = 0; c < cells_.width; ++c) {
        const double dx = c - (cells_.width - 1) / 2.0, dy = r - (cells_.height - 1) / 2.0;
        hann_.at<float>(r, c) *= float(std::exp(-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy))));
      }
  }
  model_xf_.release();
  model_alphaf_.release();
  train(frame, centre_px, 1.0, 1.0);
}

void CorrelationFilter::extract(const cv::Mat& frame, cv::Point2d centre, double scale, cv::Mat& spectra) {
  sampler_.sample(frame, centre, cv::Size2d(window0_px_.width * scale, window0_px_.height * scale), template_px_, patch_);
  const cv::Mat* hog_input = &patch_;
  if (params_.grey_hog && patch_.channels() == 3) {
    cv::cvtColor(patch_, grey_patch_, cv::COLOR_BGR2GRAY);
    hog_input = &grey_patch_;
  }
  check_ok(fhog_.compute(*hog_input, hog_), "KCF: fHOG of the template, which holds min_template_cells cells");
  const int H = fhog_.channels();
  spectra.create(channels_ * cells_.height, cells_.width, CV_32FC2);
  if (channels_ > H) colour_features(patch_);
  for (int c = 0; c < channels_; ++c) {
    // The cosine window: a product per value, as cv::multiply computes it, without its per-call set-up
    // (34 calls a window).
    const cv::Mat src = c < H ? Fhog::plane(hog_, c, cells_) : colour_planes_[std::size_t(c - H)];
    windowed_.create(cells_, CV_32F);
    for (int r = 0; r < cells_.height; ++r) {
      const float* a = src.ptr<float>(r);
      const float* w = hann_.ptr<float>(r);
      float* o = windowed_.ptr<float>(r);
      for (int x = 0; x < cells_.width; ++x) o[x] = a[x] * w[x];
    }
    cv::Mat dst = spectra.rowRange(c * cells_.height, (c + 1) * cells_.height);
    fft::forward(windowed_, dst);
  }
}

// Per-cell colour: the mean CIE Lab colour of each cell (L relative to the patch's mean lightness,
// a and b as they are) for colour frames, the mean relative intensity for grey ones; in [-0.5, 0.5]
// times colour_weight. fHOG is blind to colour and, being contrast-normalised, to how bright the
// target is: a bright dot on a dim sky, a blue shirt on green grass.
void CorrelationFilter::colour_features(const cv::Mat& patch) {
  const double w = params_.colour_weight;
  if (colour_channels_ == 3) {
    const cv::Mat* bgr = &patch;
    if (patch.channels() == 1) {
      cv::cvtColor(patch, colour_tmp_, cv::COLOR_GRAY2BGR);
      bgr = &colour_tmp_;
    }
    cv::cvtColor(*bgr, lab_, cv::COLOR_BGR2Lab);
    // Cell means of the 8-bit Lab values, summed as integers (the template is a whole number of cells).
    const int cs = params_.cell_size_px;
    colour_planes_.resize(3);
    for (cv::Mat& m : colour_planes_) m.create(cells_, CV_32F);
    const float inv = 1.0f / (255.0f * float(cs * cs));
    double sum_l = 0.0;
    for (int cy = 0; cy < cells_.height; ++cy) {
      float* pl = colour_planes_[0].ptr<float>(cy);
      float* pa = colour_planes_[1].ptr<float>(cy);
      float* pb = colour_planes_[2].ptr<float>(cy);
      for (int cx = 0; cx < cells_.width; ++cx) {
        int l = 0, a = 0, b = 0;
        for (int dy = 0; dy < cs; ++dy) {
          const uchar* p = lab_.ptr<uchar>(cy * cs + dy) + 3 * cx * cs;
          for (int dx = 0; dx < cs; ++dx, p += 3) {
            l += p[0];
            a += p[1];
            b += p[2];
          }
        }
        pl[cx] = float(l) * inv;
        pa[cx] = float(a) * inv;
        pb[cx] = float(b) * inv;
        sum_l += pl[cx];
      }
    }
    const float mean_l = float(sum_l / double(cells_.area())), fw = float(w), mid = 128.0f / 255.0f;
    for (int cy = 0; cy < cells_.height; ++cy) {
      float* pl = colour_planes_[0].ptr<float>(cy);
      float* pa = colour_planes_[1].ptr<float>(cy);
      float* pb = colour_planes_[2].ptr<float>(cy);
      for (int cx = 0; cx < cells_.width; ++cx) {
        pl[cx] = fw * (pl[cx] - mean_l);
        pa[cx] = fw * (pa[cx] - mid);
        pb[cx] = fw * (pb[cx] - mid);
      }
    }
  } else {
    const cv::Mat* grey = &patch;
    if (patch.channels() == 3) {
      cv::cvtColor(patch, colour_tmp_, cv::COLOR_BGR2GRAY);
      grey = &colour_tmp_;
    }
    grey->convertTo(labf_, CV_32F, 1.0 / 255.0);
    colour_planes_.resize(1);
    cv::resize(labf_, colour_planes_[0], cells_, 0, 0, cv::INTER_AREA);
    const double mean = cv::mean(colour_planes_[0])[0];
    colour_planes_[0].convertTo(colour_planes_[0], CV_32F, w, -w * mean);
  }
}

// Gaussian kernel correlation over all cyclic shifts, TPAMI 2015 eq. 31:
//   k^{xy} = exp(-1/sigma^2 (|x|^2 + |y|^2 - 2 F^-1(sum_c x^_c . conj(y^_c))) / (N C))
// (normalised by the number of feature values, as the authors' code does), returned as a spectrum.
void CorrelationFilter::kernel_correlation(const cv::Mat& xf, const cv::Mat& yf, cv::Mat& kf) {
  const int C = channels_;
  const double N = double(cells_.area());
  const double xx = fft::energy(xf) / N;
  const double yy = (&xf == &yf) ? xx : (yf.data == model_xf_.data ? model_xx_ : fft::energy(yf) / N);
  xyf_.create(cells_, CV_32FC2);
  xyf_.setTo(cv::Scalar::all(0));
  for (int c = 0; c < C; ++c)
    fft::mul_conj_accumulate(xf.rowRange(c * cells_.height, (c + 1) * cells_.height), yf.rowRange(c * cells_.height, (c + 1) * cells_.height), xyf_);
  fft::inverse_real(xyf_, xy_);
  k_.create(cells_, CV_32F);
  const double inv = 1.0 / (params_.kernel_sigma * params_.kernel_sigma * N * C);
  for (int r = 0; r < cells_.height; ++r) {
    const float* pxy = xy_.ptr<float>(r);
    float* pk = k_.ptr<float>(r);
    for (int c = 0; c < cells_.width; ++c) pk[c] = float(std::exp(-std::max(0.0, xx + yy - 2.0 * pxy[c]) * inv));
  }
  fft::forward(k_, kf);
}

void CorrelationFilter::train(const cv::Mat& frame, cv::Point2d centre, double scale, double rate) {
  extract(frame, centre, scale, xf_);
  train_on_sample(rate);
}

void CorrelationFilter::train_on_detection(const cv::Mat& sample, const CorrelationDetection& d, cv::Point2d centre, double rate) {
  // The window's move in cells, sub-cell included.
  const double sx = (centre.x - d.window_centre_px.x) / (window0_px_.width * d.scale / cells_.width);
  const double sy = (centre.y - d.window_centre_px.y) / (window0_px_.height * d.scale / cells_.height);
  fft::translate(sample, cells_.height, sx, sy, xf_);
  train_on_sample(rate);
}

void CorrelationFilter::train_on_sample(double rate) {
  kernel_correlation(xf_, xf_, kf_);
  fft::divide(yf_, kf_, params_.lambda, alphaf_);  // eq. 17: alpha^ = y^ / (k^xx + lambda)
  if (model_xf_.empty() || rate >= 1.0) {
    xf_.copyTo(model_xf_);
    alphaf_.copyTo(model_alphaf_);
  } else {
    fft::blend(xf_, rate, model_xf_);
    fft::blend(alphaf_, rate, model_alphaf_);
  }
  model_xx_ = fft::energy(model_xf_) / double(cells_.area());
}

CorrelationDetection CorrelationFilter::detect(const cv::Mat& frame, cv::Point2d centre, double scale) {
  extract(frame, centre, scale, zf_);
  kernel_correlation(zf_, model_xf_, kf_);
  fft::mul(model_alphaf_, kf_, product_);  // eq. 22: f^(z) = k^xz . alpha^
  fft::inverse_real(product_, response_);

  CorrelationDetection d;
  d.window_centre_px = centre;
  d.scale = scale;
  cv::Point best;
  cv::minMaxLoc(response_, nullptr, &d.peak, nullptr, &best);
  const int H = cells_.height, W = cells_.width;
  auto at = [&](int r, int c) { return double(response_.at<float>((r + H) % H, (c + W) % W)); };
  const double ox = parabola_peak(at(best.y, best.x - 1), d.peak, at(best.y, best.x + 1));
  const double oy = parabola_peak(at(best.y - 1, best.x), d.peak, at(best.y + 1, best.x));
  const double dx_cells = wrapped(best.x, W) + ox, dy_cells = wrapped(best.y, H) + oy;
  const double px_per_cell_x = window0_px_.width * scale / W, px_per_cell_y = window0_px_.height * scale / H;
  d.centre_px = cv::Point2d(centre.x + dx_cells * px_per_cell_x, centre.y + dy_cells * px_per_cell_y);

  // Peak-to-sidelobe ratio (Bolme et al. CVPR 2010): side lobe = all cells but those near the peak.
  const int ex = params_.psr_exclusion_cells;
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int r = 0; r < H; ++r) {
    const int drr = std::abs(wrapped((r - best.y + H) % H, H));
    const float* p = response_.ptr<float>(r);
    for (int c = 0; c < W; ++c) {
      const int dcc = std::abs(wrapped((c - best.x + W) % W, W));
      if (drr <= ex && dcc <= ex) continue;
      sum += p[c];
      sum2 += double(p[c]) * p[c];
      ++n;
    }
  }
  if (n > 1) {
    const double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
    d.psr = (d.peak - mean) / std::max(std::sqrt(var), 1e-9);
  }
  return d;
}

}  // namespace skytrack::vision

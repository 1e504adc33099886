#include "skytrack/vision/fft.hpp"

#include <complex>
#include <utility>
#include <vector>

#include "skytrack/core/check.hpp"

namespace skytrack::vision::fft {

namespace {

// cv::dft into dst, which create() has sized: a view into a larger matrix (a channel's rows of the
// stacked spectra) stays one.
void run_dft(const cv::Mat& src, cv::Mat& dst, int flags, bool rows_only) {
  cv::Mat out = dst;
  cv::dft(src, out, flags | (rows_only ? cv::DFT_ROWS : 0));
  SKYTRACK_CHECK(out.data == dst.data, "fft: cv::dft reallocated its output");
}

}  // namespace

void forward(const cv::Mat& real, cv::Mat& spectrum, bool rows_only) {
  SKYTRACK_CHECK(real.type() == CV_32F, "fft::forward expects CV_32F");
  spectrum.create(real.size(), CV_32FC2);
  run_dft(real, spectrum, cv::DFT_COMPLEX_OUTPUT, rows_only);
}

void inverse_real(const cv::Mat& spectrum, cv::Mat& real, bool rows_only) {
  SKYTRACK_CHECK(spectrum.type() == CV_32FC2, "fft::inverse_real expects CV_32FC2");
  real.create(spectrum.size(), CV_32F);
  run_dft(spectrum, real, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, rows_only);
}

void inverse(const cv::Mat& spectrum, cv::Mat& complex_out, bool rows_only) {
  SKYTRACK_CHECK(spectrum.type() == CV_32FC2, "fft::inverse expects CV_32FC2");
  complex_out.create(spectrum.size(), CV_32FC2);
  run_dft(spectrum, complex_out, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT, rows_only);
}

void mul(const cv::Mat& a, const cv::Mat& b, cv::Mat& out) {
  SKYTRACK_CHECK(a.type() == CV_32FC2 && b.type() == CV_32FC2 && a.size() == b.size(), "fft::mul: operands must be equal-size CV_32FC2");
  out.create(a.size(), CV_32FC2);
  for (int y = 0; y < a.rows; ++y) {
    const cv::Vec2f* pa = a.ptr<cv::Vec2f>(y);
    const cv::Vec2f* pb = b.ptr<cv::Vec2f>(y);
    cv::Vec2f* po = out.ptr<cv::Vec2f>(y);
    for (int x = 0; x < a.cols; ++x) {
      const float re = pa[x][0] * pb[x][0] - pa[x][1] * pb[x][1];
      const float im = pa[x][0] * pb[x][1] + pa[x][1] * pb[x][0];
      po[x] = cv::Vec2f(re, im);
    }
  }
}

void mul_conj_accumulate(const cv::Mat& a, const cv::Mat& b, cv::Mat& acc) {
  SKYTRACK_CHECK(a.type() == CV_32FC2 && b.type() == CV_32FC2 && acc.type() == CV_32FC2 && a.size() == b.size() && a.size() == acc.size(),
                 "fft::mul_conj_accumulate: operands must be equal-size CV_32FC2");
  for (int y = 0; y < a.rows; ++y) {
    const cv::Vec2f* pa = a.ptr<cv::Vec2f>(y);
    const cv::Vec2f* pb = b.ptr<cv::Vec2f>(y);
    cv::Vec2f* po = acc.ptr<cv::Vec2f>(y);
    for (int x = 0; x < a.cols; ++x) {
      po[x][0] += pa[x][0] * pb[x][0] + pa[x][1] * pb[x][1];
      po[x][1] += pa[x][1] * pb[x][0] - pa[x][0] * pb[x][1];
    }
  }
}

void divide(const cv::Mat& a, const cv::Mat& b, double lambda, cv::Mat& out) {
  SKYTRACK_CHECK(a.type() == CV_32FC2 && b.type() == CV_32FC2 && a.size() == b.size(), "fft::divide: operands must be equal-size CV_32FC2");
  out.create(a.size(), CV_32FC2);
  for (int y = 0; y < a.rows; ++y) {
    const cv::Vec2f* pa = a.ptr<cv::Vec2f>(y);
    const cv::Vec2f* pb = b.ptr<cv::Vec2f>(y);
    cv::Vec2f* po = out.ptr<cv::Vec2f>(y);
    for (int x = 0; x < a.cols; ++x) {
      const double br = double(pb[x][0]) + lambda, bi = pb[x][1];
      const double d = br * br + bi * bi;
      const double re = (pa[x][0] * br + pa[x][1] * bi) / d;
      const double im = (pa[x][1] * br - pa[x][0] * bi) / d;
      po[x] = cv::Vec2f(float(re), float(im));
    }
  }
}

void blend(const cv::Mat& x, double rate, cv::Mat& out) {
  SKYTRACK_CHECK(x.depth() == CV_32F && out.type() == x.type() && out.size() == x.size(), "fft::blend: operands must be equal-size float");
  cv::addWeighted(out, 1.0 - rate, x, rate, 0.0, out);
}

double energy(const cv::Mat& spectrum) {
  SKYTRACK_CHECK(spectrum.type() == CV_32FC2, "fft::energy expects CV_32FC2");
  const double n = cv::norm(spectrum, cv::NORM_L2);
  return n * n;
}

int optimal_size(int n) { return cv::getOptimalDFTSize(n); }

void translate(const cv::Mat& spectra, int plane_rows, double dx, double dy, cv::Mat& out) {
  SKYTRACK_CHECK(spectra.type() == CV_32FC2 && plane_rows > 0 && spectra.rows % plane_rows == 0,
                 "fft::translate: CV_32FC2 spectra of whole planes expected");
  SKYTRACK_CHECK(out.data != spectra.data, "fft::translate: out must not alias the input");
  const int H = plane_rows, W = spectra.cols;
  auto signed_freq = [](int i, int n) { return i > n / 2 ? i - n : i; };
  std::vector<std::complex<float>> ramp_x(static_cast<std::size_t>(W)), ramp_y(static_cast<std::size_t>(H));
  for (int c = 0; c < W; ++c) ramp_x[static_cast<std::size_t>(c)] = std::polar(1.0f, static_cast<float>(2.0 * CV_PI * signed_freq(c, W) * dx / W));
  for (int r = 0; r < H; ++r) ramp_y[static_cast<std::size_t>(r)] = std::polar(1.0f, static_cast<float>(2.0 * CV_PI * signed_freq(r, H) * dy / H));
  // The 2-D ramp once, then one plain complex product per element of every plane (std::complex's
  // operator* would check each product for NaN, on the tracker's per-frame path).
  std::vector<std::complex<float>> ramp(static_cast<std::size_t>(H) * static_cast<std::size_t>(W));
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      ramp[static_cast<std::size_t>(r * W + c)] = ramp_x[static_cast<std::size_t>(c)] * ramp_y[static_cast<std::size_t>(r)];
  out.create(spectra.size(), CV_32FC2);
  for (int row = 0; row < spectra.rows; ++row) {
    const auto* in = spectra.ptr<cv::Vec2f>(row);
    auto* o = out.ptr<cv::Vec2f>(row);
    const std::complex<float>* rr = ramp.data() + static_cast<std::size_t>(row % H) * static_cast<std::size_t>(W);
    for (int c = 0; c < W; ++c) {
      const float a = in[c][0], b = in[c][1], x = rr[c].real(), y = rr[c].imag();
      o[c] = cv::Vec2f(a * x - b * y, a * y + b * x);
    }
  }
}

}  // namespace skytrack::vision::fft

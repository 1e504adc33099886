#include "skytrack/vision/fft.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "skytrack/core/random.hpp"

namespace skytrack::vision {
namespace {

using cd = std::complex<double>;

cv::Mat random_real(int rows, int cols, uint64_t seed) {
  Rng rng(seed, "fft");
  cv::Mat m(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<float>(r, c) = float(rng.uniform(-1.0, 1.0));
  return m;
}

cv::Mat random_complex(int rows, int cols, uint64_t seed) {
  Rng rng(seed, "fftc");
  cv::Mat m(rows, cols, CV_32FC2);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) m.at<cv::Vec2f>(r, c) = cv::Vec2f(float(rng.uniform(-1.0, 1.0)), float(rng.uniform(-1.0, 1.0)));
  return m;
}

cd at(const cv::Mat& m, int r, int c) {
  const cv::Vec2f v = m.at<cv::Vec2f>(r, c);
  return {v[0], v[1]};
}

// X[k, l] = sum_{y, x} x[y, x] exp(-2 pi i (k y / R + l x / C)), summed directly.
cd naive_dft(const cv::Mat& x, int k, int l) {
  cd sum = 0;
  for (int y = 0; y < x.rows; ++y)
    for (int c = 0; c < x.cols; ++c)
      sum += double(x.at<float>(y, c)) * std::exp(cd(0, -2.0 * M_PI * (double(k) * y / x.rows + double(l) * c / x.cols)));
  return sum;
}

// fft:: gives cv::dft's bytes, written into the caller's view: every transform the tracker uses, sizes
// of both parities, whole matrices and row ranges of a taller one, each size twice.
TEST(Fft, GivesCvDftsBytesIntoViews) {
  int compared = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Size size : {cv::Size(24, 24), cv::Size(17, 1), cv::Size(15, 40), cv::Size(32, 18), cv::Size(1, 9)})
      for (const bool rows : {false, true}) {
        const cv::Mat x = random_real(size.height, size.width, 7u + static_cast<uint64_t>(size.area()));
        cv::Mat tall(3 * size.height, size.width, CV_32FC2, cv::Scalar::all(0));
        cv::Mat X = tall.rowRange(size.height, 2 * size.height), expect;
        fft::forward(x, X, rows);
        cv::dft(x, expect, cv::DFT_COMPLEX_OUTPUT | (rows ? cv::DFT_ROWS : 0));
        EXPECT_EQ(cv::norm(X, expect, cv::NORM_INF), 0.0) << size << rows;
        cv::Mat back, expect_back, complex_back, expect_complex;
        fft::inverse_real(X, back, rows);
        cv::dft(expect, expect_back, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT | (rows ? cv::DFT_ROWS : 0));
        EXPECT_EQ(cv::norm(back, expect_back, cv::NORM_INF), 0.0) << size << rows;
        const cv::Mat z = random_complex(size.height, size.width, 11u + static_cast<uint64_t>(size.area()));
        fft::inverse(z, complex_back, rows);
        cv::dft(z, expect_complex, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_COMPLEX_OUTPUT | (rows ? cv::DFT_ROWS : 0));
        EXPECT_EQ(cv::norm(complex_back, expect_complex, cv::NORM_INF), 0.0) << size << rows;
        ++compared;
      }
  EXPECT_EQ(compared, 20);
}

TEST(Fft, ForwardMatchesNaiveDft) {
  for (auto [rows, cols] : {std::pair{6, 10}, std::pair{5, 7}, std::pair{1, 9}, std::pair{12, 12}}) {
    const cv::Mat x = random_real(rows, cols, uint64_t(rows * 100 + cols));
    cv::Mat X;
    fft::forward(x, X);
    ASSERT_EQ(X.type(), CV_32FC2);
    ASSERT_EQ(X.size(), x.size());
    for (int k = 0; k < rows; ++k)
      for (int l = 0; l < cols; ++l) EXPECT_LT(std::abs(at(X, k, l) - naive_dft(x, k, l)), 1e-4) << rows << "x" << cols << " at " << k << "," << l;
  }
}

TEST(Fft, RowTransformsMatchNaiveDftOfEachRow) {
  const cv::Mat x = random_real(4, 17, 3);
  cv::Mat X;
  fft::forward(x, X, true);
  for (int r = 0; r < x.rows; ++r) {
    const cv::Mat row = x.row(r).clone();
    for (int l = 0; l < x.cols; ++l) EXPECT_LT(std::abs(at(X, r, l) - naive_dft(row, 0, l)), 1e-4);
  }
  cv::Mat back;
  fft::inverse_real(X, back, true);
  EXPECT_LT(cv::norm(back, x, cv::NORM_INF), 1e-5);
}

TEST(Fft, InverseRoundTripsAndParseval) {
  const cv::Mat x = random_real(9, 8, 4);
  cv::Mat X, back, cback;
  fft::forward(x, X);
  fft::inverse_real(X, back);
  EXPECT_LT(cv::norm(back, x, cv::NORM_INF), 1e-5);
  fft::inverse(X, cback);
  for (int r = 0; r < x.rows; ++r)
    for (int c = 0; c < x.cols; ++c) {
      EXPECT_NEAR(at(cback, r, c).real(), x.at<float>(r, c), 1e-5);
      EXPECT_NEAR(at(cback, r, c).imag(), 0.0, 1e-5);
    }
  const double sum2 = x.dot(x);
  EXPECT_NEAR(fft::energy(X), x.total() * sum2, 1e-3);
}

TEST(Fft, ElementwiseComplexOperations) {
  const cv::Mat a = random_complex(3, 5, 5), b = random_complex(3, 5, 6);
  cv::Mat prod, quot, acc(3, 5, CV_32FC2, cv::Scalar::all(0));
  fft::mul(a, b, prod);
  fft::divide(a, b, 0.5, quot);
  fft::mul_conj_accumulate(a, b, acc);
  fft::mul_conj_accumulate(a, b, acc);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) {
      EXPECT_LT(std::abs(at(prod, r, c) - at(a, r, c) * at(b, r, c)), 1e-6);
      EXPECT_LT(std::abs(at(quot, r, c) - at(a, r, c) / (at(b, r, c) + 0.5)), 1e-5);
      EXPECT_LT(std::abs(at(acc, r, c) - 2.0 * at(a, r, c) * std::conj(at(b, r, c))), 1e-5);
    }
  cv::Mat model = a.clone();
  fft::blend(b, 0.25, model);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) EXPECT_LT(std::abs(at(model, r, c) - (0.75 * at(a, r, c) + 0.25 * at(b, r, c))), 1e-6);
}

TEST(Fft, CorrelationTheoremGivesCyclicCrossCorrelation) {
  // F^-1(X . conj(Y))[d] = sum_t x[t + d] y[t]: the identity the KCF kernel relies on.
  const cv::Mat x = random_real(6, 8, 7), y = random_real(6, 8, 8);
  cv::Mat X, Y, acc(6, 8, CV_32FC2, cv::Scalar::all(0)), xy;
  fft::forward(x, X);
  fft::forward(y, Y);
  fft::mul_conj_accumulate(X, Y, acc);
  fft::inverse_real(acc, xy);
  for (int dr = 0; dr < 6; ++dr)
    for (int dc = 0; dc < 8; ++dc) {
      double sum = 0;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 8; ++c) sum += double(x.at<float>((r + dr) % 6, (c + dc) % 8)) * y.at<float>(r, c);
      EXPECT_NEAR(xy.at<float>(dr, dc), sum, 1e-4);
    }
}

TEST(Fft, TranslateShiftsEachPlaneCyclically) {
  // Two stacked 6 x 8 planes, shifted by whole samples: the inverse is the cyclic shift, exactly.
  cv::Mat planes(12, 8, CV_32F);
  cv::randu(planes, -1.0, 1.0);
  cv::Mat spectra(12, 8, CV_32FC2), shifted, back;
  for (int p = 0; p < 2; ++p) {
    cv::Mat dst = spectra.rowRange(6 * p, 6 * p + 6);
    fft::forward(planes.rowRange(6 * p, 6 * p + 6), dst);
  }
  fft::translate(spectra, 6, 3.0, -2.0, shifted);
  for (int p = 0; p < 2; ++p) {
    fft::inverse_real(shifted.rowRange(6 * p, 6 * p + 6), back);
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 8; ++x)
        EXPECT_NEAR(back.at<float>(y, x), planes.at<float>(6 * p + (y - 2 + 6) % 6, (x + 3) % 8), 1e-5) << p << " " << y << " " << x;
  }
  // Half a sample there and back is the identity.
  cv::Mat half, again;
  fft::translate(spectra, 6, 0.5, 0.25, half);
  fft::translate(half, 6, -0.5, -0.25, again);
  EXPECT_LT(cv::norm(again, spectra, cv::NORM_INF), 1e-4);
}

TEST(Fft, OptimalSizesAreSmooth) {
  for (int n : {1, 7, 19, 23, 61, 97}) {
    int m = fft::optimal_size(n);
    EXPECT_GE(m, n);
    for (int p : {2, 3, 5})
      while (m % p == 0) m /= p;
    EXPECT_EQ(m, 1) << n;
  }
}

}  // namespace
}  // namespace skytrack::vision

#include "skytrack/vision/fhog.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "skytrack/core/random.hpp"
#include "skytrack/core/simd.hpp"

namespace skytrack::vision {
namespace {

cv::Mat random_image(cv::Size size, uint64_t seed, int type = CV_8UC1, double blur = 1.0) {
  Rng rng(seed, "fhog");
  cv::Mat f(size, CV_32FC(CV_MAT_CN(type)));
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width * f.channels(); ++x) f.ptr<float>(y)[x] = float(rng.uniform(0.0, 255.0));
  if (blur > 0) cv::GaussianBlur(f, f, cv::Size(), blur);
  cv::Mat out;
  f.convertTo(out, type);
  return out;
}

// Direct, slow transcription of the definition in fhog.hpp (double precision), written independently
// of the implementation: bilinear voting as a "hat" kernel over every (pixel, cell) pair.
std::vector<double> reference_fhog(const cv::Mat& img, int s, int O) {
  const int W = img.cols, H = img.rows, C = img.channels();
  const int cw = W / s, ch = H / s, B = 2 * O;
  auto I = [&](int y, int x, int c) {
    y = std::clamp(y, 0, H - 1);
    x = std::clamp(x, 0, W - 1);
    if (img.depth() == CV_8U) return double(img.ptr<unsigned char>(y)[x * C + c]);
    return double(img.ptr<float>(y)[x * C + c]);
  };
  std::vector<double> hist(std::size_t(cw * ch * B), 0.0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      double gx = 0, gy = 0, best = -1;
      for (int c = 0; c < C; ++c) {
        const double dx = I(y, x + 1, c) - I(y, x - 1, c), dy = I(y + 1, x, c) - I(y - 1, x, c);
        if (dx * dx + dy * dy > best) {
          best = dx * dx + dy * dy;
          gx = dx;
          gy = dy;
        }
      }
      const double m = std::sqrt(gx * gx + gy * gy);
      if (m == 0) continue;
      const int b = fhog_orientation_bin(float(gx), float(gy), O);
      for (int i = 0; i < ch; ++i)
        for (int j = 0; j < cw; ++j) {
          const double wx = 1.0 - std::abs((x + 0.5) - (j + 0.5) * s) / s;
          const double wy = 1.0 - std::abs((y + 0.5) - (i + 0.5) * s) / s;
          if (wx > 0 && wy > 0) hist[std::size_t((i * cw + j) * B + b)] += m * wx * wy;
        }
    }
  auto h = [&](int i, int j, int b) { return hist[std::size_t((i * cw + j) * B + b)]; };
  auto E = [&](int i, int j) {
    i = std::clamp(i, 0, ch - 1);
    j = std::clamp(j, 0, cw - 1);
    double e = 0;
    for (int o = 0; o < O; ++o) e += (h(i, j, o) + h(i, j, o + O)) * (h(i, j, o) + h(i, j, o + O));
    return e;
  };
  const int nch = 3 * O + 4;
  std::vector<double> out(std::size_t(nch * ch * cw), 0.0);
  const int dxs[4] = {+1, -1, +1, -1}, dys[4] = {+1, +1, -1, -1};
  for (int i = 0; i < ch; ++i)
    for (int j = 0; j < cw; ++j) {
      double N[4];
      for (int k = 0; k < 4; ++k)
        N[k] = 1.0 / std::sqrt(E(i, j) + E(i, j + dxs[k]) + E(i + dys[k], j) + E(i + dys[k], j + dxs[k]) + 1e-4);
      auto put = [&](int c, double v) { out[std::size_t((c * ch + i) * cw + j)] = v; };
      for (int b = 0; b < B; ++b) {
        double sum = 0;
        for (double n : N) sum += std::min(h(i, j, b) * n, 0.2);
        put(b, 0.5 * sum);
      }
      for (int o = 0; o < O; ++o) {
        double sum = 0;
        for (double n : N) sum += std::min((h(i, j, o) + h(i, j, o + O)) * n, 0.2);
        put(B + o, 0.5 * sum);
      }
      for (int k = 0; k < 4; ++k) {
        double sum = 0;
        for (int b = 0; b < B; ++b) sum += std::min(h(i, j, b) * N[k], 0.2);
        put(3 * O + k, 0.2357 * sum);
      }
    }
  return out;
}

void expect_matches_reference(const cv::Mat& img, int cell, int orientations) {
  Fhog fhog(cell, orientations);
  cv::Mat f;
  ASSERT_TRUE(fhog.compute(img, f).ok());
  const cv::Size n = fhog.cells(img.size());
  ASSERT_EQ(f.rows, fhog.channels() * n.height);
  ASSERT_EQ(f.cols, n.width);
  const auto ref = reference_fhog(img, cell, orientations);
  ASSERT_EQ(ref.size(), f.total());
  double max_err = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) max_err = std::max(max_err, std::abs(ref[i] - f.ptr<float>()[i]));
  EXPECT_LT(max_err, 2e-5) << "cell " << cell << ", " << orientations << " orientations";
}

TEST(Fhog, HasThirtyOneChannelsOnFloorCells) {
  Fhog fhog;
  EXPECT_EQ(fhog.channels(), 31);
  cv::Mat f;
  ASSERT_TRUE(fhog.compute(random_image({50, 37}, 1), f).ok());
  EXPECT_EQ(f.cols, 12);       // floor(50 / 4)
  EXPECT_EQ(f.rows, 31 * 9);   // floor(37 / 4) = 9
  EXPECT_TRUE(f.isContinuous());
  EXPECT_EQ(f.type(), CV_32F);
}

TEST(Fhog, MatchesDirectReferenceGrey) {
  expect_matches_reference(random_image({48, 40}, 2), 4, 9);
  expect_matches_reference(random_image({23, 29}, 3, CV_8UC1, 0.0), 4, 9);  // not a multiple of the cell, no blur
}

TEST(Fhog, MatchesDirectReferenceColourFloatAndOtherCells) {
  expect_matches_reference(random_image({36, 28}, 4, CV_8UC3), 4, 9);
  expect_matches_reference(random_image({30, 30}, 5, CV_32FC1), 4, 9);
  expect_matches_reference(random_image({40, 24}, 6), 6, 9);
  expect_matches_reference(random_image({32, 32}, 7), 4, 6);
}

TEST(Fhog, OrientationBinsFollowTheAngle) {
  // Away from bin boundaries (+-10 degrees around each centre for 9 orientations), the bin is the
  // nearest multiple of 20 degrees over the full circle.
  for (int deg = 0; deg < 360; ++deg) {
    const double rem = std::fmod(deg, 20.0);
    if (std::abs(rem - 10.0) < 0.5) continue;
    const double a = deg * M_PI / 180.0;
    const int expected = int(std::lround(deg / 20.0)) % 18;
    EXPECT_EQ(fhog_orientation_bin(float(100 * std::cos(a)), float(100 * std::sin(a))), expected) << deg << " deg";
  }
  EXPECT_EQ(fhog_orientation_bin(0.0f, 0.0f), 0);
}

// Channel c of cell (i, j).
float at(const cv::Mat& f, const Fhog& fhog, cv::Size cells, int c, int i, int j) {
  (void)fhog;
  return Fhog::plane(f, c, cells).at<float>(i, j);
}

TEST(Fhog, VerticalEdgeLightsTheHorizontalGradientBins) {
  // Dark left half, bright right half: the gradient points along +x (0 degrees): contrast-sensitive
  // bin 0 and contrast-insensitive bin 0 (channel 18); every other orientation channel stays 0.
  cv::Mat img(32, 32, CV_8U, cv::Scalar(20));
  img(cv::Rect(16, 0, 16, 32)).setTo(220);
  Fhog fhog;
  cv::Mat f;
  ASSERT_TRUE(fhog.compute(img, f).ok());
  const cv::Size n = fhog.cells(img.size());
  for (int i = 0; i < n.height; ++i) {
    for (int j : {3, 4}) {  // the cells beside x = 16
      EXPECT_GT(at(f, fhog, n, 0, i, j), 0.1f);
      EXPECT_GT(at(f, fhog, n, 18, i, j), 0.1f);
      for (int c = 1; c < 27; ++c)
        if (c != 18) {
          EXPECT_EQ(at(f, fhog, n, c, i, j), 0.0f) << "channel " << c;
        }
    }
    EXPECT_EQ(at(f, fhog, n, 0, i, 0), 0.0f);  // flat region far from the edge
  }
  // The mirrored edge (bright left) points along -x: sensitive bin 9, the same insensitive bin 0.
  cv::Mat mirrored;
  cv::flip(img, mirrored, 1);
  ASSERT_TRUE(fhog.compute(mirrored, f).ok());
  EXPECT_GT(at(f, fhog, n, 9, 2, 3), 0.1f);
  EXPECT_EQ(at(f, fhog, n, 0, 2, 3), 0.0f);
  EXPECT_GT(at(f, fhog, n, 18, 2, 3), 0.1f);
}

TEST(Fhog, DiagonalEdgeLightsTheFortyDegreeBin) {
  // Brightness growing along (1, 1): gradient at 45 degrees, nearest bin centre 40 degrees = bin 2.
  cv::Mat img(32, 32, CV_8U);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) img.at<unsigned char>(y, x) = (x + y) < 32 ? 30 : 200;
  Fhog fhog;
  cv::Mat f;
  ASSERT_TRUE(fhog.compute(img, f).ok());
  const cv::Size n = fhog.cells(img.size());
  EXPECT_GT(at(f, fhog, n, 2, 3, 4), 0.1f);
  EXPECT_GT(at(f, fhog, n, 18 + 2, 3, 4), 0.1f);
  for (int c = 0; c < 18; ++c)
    if (c != 2) {
      EXPECT_EQ(at(f, fhog, n, c, 3, 4), 0.0f) << "channel " << c;
    }
}

TEST(Fhog, UniformImageHasNoFeatures) {
  Fhog fhog;
  cv::Mat f;
  ASSERT_TRUE(fhog.compute(cv::Mat(20, 20, CV_8U, cv::Scalar(77)), f).ok());
  EXPECT_EQ(cv::countNonZero(f), 0);
}

TEST(Fhog, InvariantToContrastAndColourOfGreyImages) {
  const cv::Mat grey = random_image({40, 40}, 8);
  cv::Mat half, bgr;
  grey.convertTo(half, CV_32F, 0.5);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  Fhog fhog;
  cv::Mat a, b, c;
  ASSERT_TRUE(fhog.compute(grey, a).ok());
  ASSERT_TRUE(fhog.compute(half, b).ok());
  ASSERT_TRUE(fhog.compute(bgr, c).ok());
  EXPECT_LT(cv::norm(a, b, cv::NORM_INF), 1e-4);
  EXPECT_EQ(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(Fhog, RejectsBadInput) {
  Fhog fhog;
  cv::Mat f;
  auto s = fhog.compute(cv::Mat(3, 20, CV_8U, cv::Scalar(0)), f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("smaller than one"), std::string::npos);
  s = fhog.compute(cv::Mat(20, 20, CV_16U, cv::Scalar(0)), f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("CV_8UC1"), std::string::npos);
}

// Under every instruction-set level this host runs (the AVX2 version, the portable one), the same bits:
// grey, colour and float images, 9 and other orientation counts, sizes that leave vector tails.
TEST(Fhog, EveryIsaGivesThePortableBits) {
  int compared = 0;
  for (const simd::Isa isa : simd::available_isas())
    for (const int type : {CV_8UC1, CV_8UC3, CV_32FC1})
      for (const cv::Size size : {cv::Size(96, 96), cv::Size(37, 53), cv::Size(8, 9)})
        for (const int orientations : {9, 7}) {
          cv::Mat img = random_image(size, 17 + compared, type);
          Fhog a(4, orientations), b(4, orientations);
          cv::Mat fa, fb;
          {
            const simd::ScopedIsaOverride o(isa);
            ASSERT_TRUE(a.compute(img, fa).ok());
          }
          {
            const simd::ScopedIsaOverride o(simd::Isa::kPortable);
            ASSERT_TRUE(b.compute(img, fb).ok());
          }
          ASSERT_EQ(fa.size(), fb.size());
          EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0) << simd::to_string(isa) << " type " << type << " " << size << " O " << orientations;
          EXPECT_GT(cv::norm(fa, cv::NORM_L1), 0.0);
          ++compared;
        }
  EXPECT_EQ(compared, 18 * static_cast<int>(simd::available_isas().size()));
}

}  // namespace
}  // namespace skytrack::vision

#include "corners.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace skytrack::detection::detail {

void good_features(const cv::Mat& grey, int max_corners, double quality, double min_distance, std::vector<cv::Point2f>& out,
                   CornerScratch scratch) {
  CV_Assert(grey.type() == CV_8UC1 && quality > 0.0 && min_distance >= 0.0 && max_corners >= 0);
  out.clear();
  if (grey.empty()) return;
  cv::Mat& eig = *scratch.eig;
  cv::cornerMinEigenVal(grey, eig, 3, 3);
  double max_val = 0.0;
  cv::minMaxLoc(eig, nullptr, &max_val);
  // cv::threshold(THRESH_TOZERO) compares against the threshold as a float.
  const float t = static_cast<float>(max_val * quality);
  auto thr = [t](float v) { return v > t ? v : 0.0f; };

  // Local maxima of the thresholded map over 3x3 (what == dilate() tests), interior pixels only.
  auto& cand = *scratch.candidates;
  cand.clear();
  const int W = eig.cols, H = eig.rows;
  for (int y = 1; y < H - 1; ++y) {
    const float* up = eig.ptr<float>(y - 1);
    const float* mid = eig.ptr<float>(y);
    const float* down = eig.ptr<float>(y + 1);
    for (int x = 1; x < W - 1; ++x) {
      const float v = thr(mid[x]);
      if (v == 0.0f) continue;
      if (thr(up[x - 1]) > v || thr(up[x]) > v || thr(up[x + 1]) > v || thr(mid[x - 1]) > v || thr(mid[x + 1]) > v ||
          thr(down[x - 1]) > v || thr(down[x]) > v || thr(down[x + 1]) > v)
        continue;
      cand.emplace_back(v, y * W + x);
    }
  }
  if (cand.empty()) return;
  // OpenCV's greaterThanPtr: larger value first, equal values by the larger address (raster index).
  auto before = [](const std::pair<float, int32_t>& a, const std::pair<float, int32_t>& b) {
    return a.first > b.first || (!(a.first < b.first) && a.second > b.second);
  };

  const bool spaced = min_distance >= 1.0;
  const int cell = spaced ? static_cast<int>(std::lrint(min_distance)) : 1;  // cvRound: halves to even
  const int gw = spaced ? (grey.cols + cell - 1) / cell : 0, gh = spaced ? (grey.rows + cell - 1) / cell : 0;
  auto& grid = *scratch.grid;
  if (spaced) {
    grid.resize(std::size_t(gw) * std::size_t(gh));
    for (auto& g : grid) g.clear();
  }
  const double min_d2 = min_distance * min_distance;

  // Walk the candidates in order, sorting a chunk at a time.
  std::size_t sorted = 0;
  const std::size_t total = cand.size();
  std::size_t chunk = std::max<std::size_t>(4 * std::size_t(std::max(max_corners, 1)), 256);
  for (std::size_t i = 0; i < total; ++i) {
    if (i == sorted) {
      const std::size_t end = std::min(total, sorted + chunk);
      std::partial_sort(cand.begin() + long(sorted), cand.begin() + long(end), cand.end(), before);
      sorted = end;
      chunk *= 2;
    }
    const int idx = cand[i].second;
    const int y = idx / W, x = idx - y * W;
    if (spaced) {
      const int xc = x / cell, yc = y / cell;
      const int x1 = std::max(0, xc - 1), y1 = std::max(0, yc - 1), x2 = std::min(gw - 1, xc + 1), y2 = std::min(gh - 1, yc + 1);
      bool good = true;
      for (int yy = y1; yy <= y2 && good; ++yy)
        for (int xx = x1; xx <= x2 && good; ++xx)
          for (const cv::Point2f& m : grid[std::size_t(yy) * std::size_t(gw) + std::size_t(xx)]) {
            const float dx = float(x) - m.x, dy = float(y) - m.y;
            if (dx * dx + dy * dy < min_d2) {
              good = false;
              break;
            }
          }
      if (!good) continue;
      grid[std::size_t(yc) * std::size_t(gw) + std::size_t(xc)].emplace_back(float(x), float(y));
    }
    out.emplace_back(float(x), float(y));
    if (max_corners > 0 && int(out.size()) == max_corners) break;
  }
}

}  // namespace skytrack::detection::detail

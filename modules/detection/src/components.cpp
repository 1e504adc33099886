#include "components.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace skytrack::detection::detail {

void foreground_components(const cv::Mat& mask, std::vector<Component>& out, cv::Mat& labels_scratch,
                           cv::Mat& stats_scratch, cv::Mat& centroids_scratch) {
  CV_Assert(mask.type() == CV_8UC1);
  out.clear();
  std::vector<uchar> columns;
  const int rows = mask.rows, cols = mask.cols;
  auto row_has_foreground = [&](int y) {
    const uchar* p = mask.ptr<uchar>(y);
    // OR of 8-byte words: vectorised by the compiler, a few ns a row.
    uint64_t acc = 0;
    int x = 0;
    for (; x + 8 <= cols; x += 8) {
      uint64_t w;
      std::memcpy(&w, p + x, 8);
      acc |= w;
    }
    for (; x < cols; ++x) acc |= p[x];
    return acc != 0;
  };
  int y = 0;
  while (y < rows) {
    if (!row_has_foreground(y)) {
      ++y;
      continue;
    }
    int end = y + 1;
    while (end < rows && row_has_foreground(end)) ++end;
    // Rows y..end-1 hold foreground, row end (if any) is empty. Even-aligned: the band starts on the
    // row pair of the whole mask's scan; its end rounded up stays clear of the next band, which starts
    // after the empty row.
    const int r0 = y & ~1, r1 = std::min(rows, (end + 1) & ~1);
    const cv::Mat band = mask.rowRange(r0, r1);
    // The band's columns: the OR of its rows (not cv::boundingRect, which in OpenCV 4.6 misses
    // columns of a mask that is a view into a larger one).
    columns.assign(std::size_t(cols), 0);
    for (int r = y; r < end; ++r) {
      const uchar* p = mask.ptr<uchar>(r);
      for (int x = 0; x < cols; ++x) columns[std::size_t(x)] |= p[x];
    }
    int first = 0, last = cols - 1;
    while (!columns[std::size_t(first)]) ++first;
    while (!columns[std::size_t(last)]) --last;
    const int c0 = first & ~1, c1 = std::min(cols, (last + 2) & ~1);
    const cv::Mat crop = band.colRange(c0, c1);
    const int n = cv::connectedComponentsWithStats(crop, labels_scratch, stats_scratch, centroids_scratch, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      const int* s = stats_scratch.ptr<int>(i);
      Component c;
      c.left = s[cv::CC_STAT_LEFT] + c0;
      c.top = s[cv::CC_STAT_TOP] + r0;
      c.width = s[cv::CC_STAT_WIDTH];
      c.height = s[cv::CC_STAT_HEIGHT];
      c.area = s[cv::CC_STAT_AREA];
      // OpenCV's centroid is (sum of x) / area with the sum an integer: recover the crop's sum, shift
      // it to the whole mask's coordinates and divide as OpenCV does.
      const double area = double(c.area);
      const double* m = centroids_scratch.ptr<double>(i);
      const auto sum_x = static_cast<uint64_t>(std::llround(m[0] * area)) + uint64_t(c0) * uint64_t(c.area);
      const auto sum_y = static_cast<uint64_t>(std::llround(m[1] * area)) + uint64_t(r0) * uint64_t(c.area);
      c.centroid = cv::Point2d(double(sum_x) / area, double(sum_y) / area);
      out.push_back(c);
    }
    y = end + 1;
  }
}

void opencv_components(const cv::Mat& mask, std::vector<Component>& out, cv::Mat& labels_scratch, cv::Mat& stats_scratch,
                       cv::Mat& centroids_scratch) {
  CV_Assert(mask.type() == CV_8UC1);
  out.clear();
  const int n = cv::connectedComponentsWithStats(mask, labels_scratch, stats_scratch, centroids_scratch, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const int* s = stats_scratch.ptr<int>(i);
    const double* m = centroids_scratch.ptr<double>(i);
    Component c;
    c.left = s[cv::CC_STAT_LEFT];
    c.top = s[cv::CC_STAT_TOP];
    c.width = s[cv::CC_STAT_WIDTH];
    c.height = s[cv::CC_STAT_HEIGHT];
    c.area = s[cv::CC_STAT_AREA];
    c.centroid = cv::Point2d(m[0], m[1]);
    out.push_back(c);
  }
}

}  // namespace skytrack::detection::detail

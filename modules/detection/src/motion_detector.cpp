#include "skytrack/detection/motion_detector.hpp"

#include "components.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace skytrack::detection {
namespace {

// Scale matrix from full-resolution to working pixels.
cv::Matx33d scaling(double s) { return cv::Matx33d(s, 0, 0, 0, s, 0, 0, 0, 1); }

// A homography is accepted only if it keeps the image roughly the same size and orientation: a
// drone's camera does not mirror or collapse the scene between consecutive frames.
bool plausible_homography(const cv::Matx33d& H, const cv::Size& size) {
  if (std::abs(H(2, 2)) < 1e-12) return false;
  const cv::Matx33d Hn = H * (1.0 / H(2, 2));
  const double det = Hn(0, 0) * Hn(1, 1) - Hn(0, 1) * Hn(1, 0);
  if (!(det > 0.5 && det < 2.0)) return false;
  const double perspective = std::abs(Hn(2, 0)) * size.width + std::abs(Hn(2, 1)) * size.height;
  return perspective < 0.3;
}

}  // namespace

const char* to_string(MotionModel model) {
  switch (model) {
    case MotionModel::kHomography: return "homography";
    case MotionModel::kSimilarity: return "similarity";
    case MotionModel::kTranslation: return "translation";
    case MotionModel::kIdentity: return "identity";
  }
  return "identity";
}

MotionDetector::MotionDetector(MotionDetectorParams params) : params_(params) {}

Status MotionDetector::validate(const MotionDetectorParams& p) {
  if (p.max_working_width_px < 32) return make_error(ErrorCode::kInvalidArgument, "motion detector: max_working_width_px must be >= 32");
  if (p.lk_window_px < 5 || p.lk_window_px % 2 == 0)
    return make_error(ErrorCode::kInvalidArgument, "motion detector: lk_window_px must be odd and >= 5, got " + std::to_string(p.lk_window_px));
  if (p.min_similarity_inliers > p.min_homography_inliers)
    return make_error(ErrorCode::kInvalidArgument, "motion detector: min_similarity_inliers (" + std::to_string(p.min_similarity_inliers) +
                                                       ") must not exceed min_homography_inliers (" + std::to_string(p.min_homography_inliers) + ")");
  if (p.max_blob_area_fraction <= 0.0) return make_error(ErrorCode::kInvalidArgument, "motion detector: max_blob_area_fraction must be > 0");
  return {};
}

void MotionDetector::reset() {
  prev_.release();
  pending_.release();
  pending_valid_ = false;
  prev_full_size_ = {};
  prev_pyramid_in_cur_ = false;
}

Status MotionDetector::to_working(const cv::Mat& frame, cv::Mat& grey_out) {
  if (frame.empty()) return make_error(ErrorCode::kInvalidArgument, "motion detector: empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    return make_error(ErrorCode::kInvalidArgument, "motion detector: frame must be 8-bit grey or BGR, got " + cv::typeToString(frame.type()));
  scale_ = frame.cols > params_.max_working_width_px ? double(params_.max_working_width_px) / frame.cols : 1.0;
  // Downscale first (area filter: no aliasing), then convert: both cost in proportion to their input.
  const cv::Mat* src = &frame;
  if (scale_ < 1.0) {
    const cv::Size size(params_.max_working_width_px, std::max(1, int(std::lround(frame.rows * scale_))));
    cv::resize(frame, grey_, size, 0, 0, cv::INTER_AREA);
    src = &grey_;
  }
  if (src->channels() == 3) {
    cv::cvtColor(*src, grey_out, cv::COLOR_BGR2GRAY);
  } else {
    src->copyTo(grey_out);
  }
  return {};
}

Status MotionDetector::remember(const cv::Mat& frame) {
  if (frame.empty()) return make_error(ErrorCode::kInvalidArgument, "motion detector: empty frame");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    return make_error(ErrorCode::kInvalidArgument, "motion detector: frame must be 8-bit grey or BGR, got " + cv::typeToString(frame.type()));
  // Kept as it is (a copy: the caller may reuse its buffer) and converted only if detect() needs it:
  // while a tracker tracks, that is never (a copy costs a third of the grey conversion).
  prev_pyramid_in_cur_ = false;
  frame.copyTo(pending_);
  pending_valid_ = true;
  prev_full_size_ = frame.size();
  return {};
}

void MotionDetector::estimate_motion(const cv::Mat& prev, const cv::Mat& cur, MotionDetection& out, cv::Matx33d& H_work) {
  H_work = cv::Matx33d::eye();
  out.model = MotionModel::kIdentity;
  if (!params_.compensate_motion) return;
  const int octaves = params_.motion_octaves;
  if (octaves == 0) {
    fit_motion(prev, cur, 1.0, out, H_work);
    return;
  }
  // The motion on the images halved `octaves` times (each cv::pyrDown): pixel u of the small image is
  // centred on working pixel 2^octaves u, so H_work = D H_small D^-1 with D = diag(2^o, 2^o, 1).
  auto shrink = [octaves](const cv::Mat& src, cv::Mat& dst) {
    cv::pyrDown(src, dst);
    for (int i = 1; i < octaves; ++i) cv::pyrDown(dst, dst);
  };
  if (prev_pyramid_in_cur_ && !cur_small_.empty()) {
    std::swap(prev_small_, cur_small_);
  } else {
    shrink(prev, prev_small_);
  }
  shrink(cur, cur_small_);
  const double f = double(1 << octaves);
  cv::Matx33d H_small;
  fit_motion(prev_small_, cur_small_, 1.0 / f, out, H_small);
  const cv::Matx33d D(f, 0, 0, 0, f, 0, 0, 0, 1), D_inv(1.0 / f, 0, 0, 0, 1.0 / f, 0, 0, 0, 1);
  H_work = D * H_small * D_inv;
}

// px: image pixels per working pixel (the thresholds are in working pixels).
void MotionDetector::fit_motion(const cv::Mat& prev, const cv::Mat& cur, double px, MotionDetection& out, cv::Matx33d& H_work) {
  H_work = cv::Matx33d::eye();

  pts_prev_.clear();
  cv::goodFeaturesToTrack(prev, pts_prev_, params_.max_features, params_.feature_quality, params_.feature_min_distance_px * px);
  if (pts_prev_.size() < 3) return;  // blank scene: plain frame difference

  const cv::Size win(params_.lk_window_px, params_.lk_window_px);
  // On consecutive detections the previous frame's pyramid was built as the current one last time.
  int levels = prev_pyramid_levels_;
  if (prev_pyramid_in_cur_) {
    std::swap(pyr_prev_, pyr_cur_);
  } else {
    levels = cv::buildOpticalFlowPyramid(prev, pyr_prev_, win, std::max(0, params_.lk_pyramid_levels - params_.motion_octaves));
  }
  cv::buildOpticalFlowPyramid(cur, pyr_cur_, win, levels);
  pyramid_built_ = true;
  prev_pyramid_levels_ = levels;
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
  cv::calcOpticalFlowPyrLK(pyr_prev_, pyr_cur_, pts_prev_, pts_cur_, status_, err_, win, levels, term);
  pts_back_ = pts_prev_;
  cv::calcOpticalFlowPyrLK(pyr_cur_, pyr_prev_, pts_cur_, pts_back_, status_back_, err_, win, levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);

  std::vector<cv::Point2f> p, c;
  p.reserve(pts_prev_.size());
  c.reserve(pts_prev_.size());
  const double fb2 = params_.fb_max_error_px * px * params_.fb_max_error_px * px;
  for (std::size_t i = 0; i < pts_prev_.size(); ++i) {
    if (!status_[i] || !status_back_[i]) continue;
    const cv::Point2f d = pts_back_[i] - pts_prev_[i];
    if (d.dot(d) > fb2) continue;
    p.push_back(pts_prev_[i]);
    c.push_back(pts_cur_[i]);
  }
  out.tracked_features = int(p.size());

  if (int(p.size()) < params_.min_similarity_inliers) return;  // a handful of corners: likely all on one object

  // A model is accepted only when its inliers spread over the image: corners clustered in one spot
  // may all lie on the moving object itself, and compensating its motion would hide it.
  const cv::Size size = cur.size();
  auto spread_ok = [&](const std::vector<unsigned char>& mask) {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      x0 = std::min(x0, p[i].x);
      x1 = std::max(x1, p[i].x);
      y0 = std::min(y0, p[i].y);
      y1 = std::max(y1, p[i].y);
    }
    return (x1 - x0) >= params_.min_feature_spread * size.width || (y1 - y0) >= params_.min_feature_spread * size.height;
  };

  std::vector<unsigned char> inlier_mask;
  if (int(p.size()) >= params_.min_homography_inliers) {
    const cv::Mat H = cv::findHomography(p, c, cv::RANSAC, params_.ransac_threshold_px * px, inlier_mask, 2000, 0.995);
    if (!H.empty()) {
      const int inliers = cv::countNonZero(inlier_mask);
      const cv::Matx33d Hm(H);
      if (inliers >= params_.min_homography_inliers && plausible_homography(Hm, size) && spread_ok(inlier_mask)) {
        H_work = Hm * (1.0 / Hm(2, 2));
        out.model = MotionModel::kHomography;
        out.inliers = inliers;
        return;
      }
    }
  }
  {
    const cv::Mat A = cv::estimateAffinePartial2D(p, c, inlier_mask, cv::RANSAC, params_.ransac_threshold_px * px);
    if (!A.empty()) {
      const int inliers = cv::countNonZero(inlier_mask);
      const cv::Matx23d a(A);
      const cv::Matx33d H(a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1);
      if (inliers >= params_.min_similarity_inliers && plausible_homography(H, size) && spread_ok(inlier_mask)) {
        H_work = H;
        out.model = MotionModel::kSimilarity;
        out.inliers = inliers;
        return;
      }
    }
  }
  // Median displacement: robust to up to half the features being on moving objects.
  std::vector<float> dx(p.size()), dy(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    dx[i] = c[i].x - p[i].x;
    dy[i] = c[i].y - p[i].y;
  }
  const auto mid = dx.size() / 2;
  std::nth_element(dx.begin(), dx.begin() + long(mid), dx.end());
  std::nth_element(dy.begin(), dy.begin() + long(mid), dy.end());
  const double tx = dx[mid], ty = dy[mid];
  int inliers = 0;
  const double thr2 = params_.ransac_threshold_px * px * params_.ransac_threshold_px * px;
  inlier_mask.assign(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double ex = c[i].x - p[i].x - tx, ey = c[i].y - p[i].y - ty;
    inlier_mask[i] = (ex * ex + ey * ey) <= thr2;
    inliers += inlier_mask[i];
  }
  if (inliers < params_.min_similarity_inliers || !spread_ok(inlier_mask)) return;
  H_work = cv::Matx33d(1, 0, tx, 0, 1, ty, 0, 0, 1);
  out.model = MotionModel::kTranslation;
  out.inliers = inliers;
}

Result<MotionDetection> MotionDetector::detect(const cv::Mat& frame) {
  MotionDetection out;
  if (pending_valid_) {
    pending_valid_ = false;
    if (auto s = to_working(pending_, prev_); !s) return s.error();
  }
  if (auto s = to_working(frame, cur_); !s) return s.error();
  if (prev_.empty() || prev_full_size_ != frame.size()) {
    std::swap(prev_, cur_);
    prev_full_size_ = frame.size();
    prev_pyramid_in_cur_ = false;
    return out;
  }

  cv::Matx33d H_work;
  pyramid_built_ = false;
  estimate_motion(prev_, cur_, out, H_work);
  out.H_cur_prev = scaling(1.0 / scale_) * H_work * scaling(scale_);

  // Align the previous frame with the current one, and mark where the aligned frame has data.
  const cv::Size size = cur_.size();
  const cv::Mat* aligned = &prev_;
  valid_.create(size, CV_8U);
  if (out.model == MotionModel::kIdentity) {
    valid_.setTo(255);
  } else {
    cv::warpPerspective(prev_, warped_, cv::Mat(H_work), size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
    aligned = &warped_;
    ones_.create(prev_.size(), CV_8U);
    ones_.setTo(255);
    cv::warpPerspective(ones_, valid_, cv::Mat(H_work), size, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    if (params_.border_margin_px > 0)
      cv::erode(valid_, valid_, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * params_.border_margin_px + 1, 2 * params_.border_margin_px + 1)));
  }

  // Seed 000 Fig. 4(b)-(c): difference, then Gaussian blur against the noise.
  cv::absdiff(cur_, *aligned, diff_);
  cv::bitwise_and(diff_, valid_, diff_);  // valid_ is 0 or 255: zero where the warp has no data
  if (params_.blur_sigma_px > 0.0) cv::GaussianBlur(diff_, diff_, cv::Size(), params_.blur_sigma_px);

  // Robust noise level: median of the blurred difference over valid pixels (most pixels are background).
  // Four interleaved counts, invalid pixels in the upper half of each: no branch, and neighbouring
  // pixels (mostly of the same few small values) do not wait on each other's increments.
  std::array<std::array<int, 512>, 4> counts{};
  for (int y = 0; y < size.height; ++y) {
    const unsigned char* d = diff_.ptr<unsigned char>(y);
    const unsigned char* v = valid_.ptr<unsigned char>(y);
    int x = 0;
    for (; x + 4 <= size.width; x += 4)
      for (int k = 0; k < 4; ++k) ++counts[std::size_t(k)][std::size_t(d[x + k] | (v[x + k] ? 0 : 256))];
    for (; x < size.width; ++x) ++counts[0][std::size_t(d[x] | (v[x] ? 0 : 256))];
  }
  std::array<int, 256> hist{};
  int n_valid = 0;
  for (std::size_t i = 0; i < 256; ++i) {
    hist[i] = counts[0][i] + counts[1][i] + counts[2][i] + counts[3][i];
    n_valid += hist[i];
  }
  int median = 0;
  for (int acc = 0; median < 255; ++median) {
    acc += hist[median];
    if (2 * acc >= n_valid) break;
  }
  const double sigma = 1.4826 * median;
  out.threshold = std::max(params_.diff_threshold, params_.noise_threshold_factor * sigma);
  cv::threshold(diff_, fg_, out.threshold, 255, cv::THRESH_BINARY);
  cv::bitwise_and(fg_, valid_, fg_);
  if (params_.closing_radius_px > 0) {
    const int k = 2 * params_.closing_radius_px + 1;
    cv::morphologyEx(fg_, fg_, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  }

  // Seed 000 Fig. 4(d): foreground blobs.
  std::vector<detail::Component> components;
  if (params_.use_opencv_components) {
    detail::opencv_components(fg_, components, labels_, stats_, centroids_);
  } else {
    detail::foreground_components(fg_, components, labels_, stats_, centroids_);
  }
  const double inv = 1.0 / scale_;
  const double max_area = params_.max_blob_area_fraction * double(frame.cols) * frame.rows;
  for (const detail::Component& c : components) {
    const double area = c.area * inv * inv;
    if (area < params_.min_blob_area_px || area > max_area) continue;
    Blob b;
    b.area_px = area;
    b.centroid_px = cv::Point2d(c.centroid.x * inv, c.centroid.y * inv);
    b.box_px = cv::Rect2d(c.left * inv, c.top * inv, c.width * inv, c.height * inv);
    out.blobs.push_back(b);
  }
  std::sort(out.blobs.begin(), out.blobs.end(), [](const Blob& a, const Blob& b) { return a.area_px > b.area_px; });
  if (int(out.blobs.size()) > params_.max_blobs) out.blobs.resize(std::size_t(params_.max_blobs));

  std::swap(prev_, cur_);
  prev_full_size_ = frame.size();
  prev_pyramid_in_cur_ = pyramid_built_;
  return out;
}

}  // namespace skytrack::detection

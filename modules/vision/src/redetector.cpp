// Where skytrack's KCF looks for a lost target, and when it believes a find; see redetector.hpp.
#include "skytrack/vision/redetector.hpp"

#include <algorithm>
#include <cmath>

namespace skytrack::vision {

Redetector::Redetector(const KcfParams& params) : params_(params), detector_(params.motion) {}

Status Redetector::reset(const cv::Mat& frame) {
  detector_.reset();
  if (params_.redetection) {
    if (auto s = detector_.remember(frame); !s) return s;
  }
  motion_ = {};
  sweep_index_ = 0;
  scale_cycle_ = 0;
  lost_frames_ = 0;
  confirm_count_ = 0;
  return {};
}

void Redetector::start(cv::Point2d last_centre_px) {
  search_centre_px_ = last_centre_px;
  sweep_index_ = 0;
  scale_cycle_ = 0;
  lost_frames_ = 0;
  confirm_count_ = 0;
}

void Redetector::begin_frame(const cv::Mat& frame, const TrackHint& prior, int detect_every_frames) {
  motion_ = {};
  // On the frames in between, the detector neither detects nor remembers: its next difference (and the
  // camera motion carried below) spans them.
  if (lost_frames_ % detect_every_frames == 0) {
    if (auto det = detector_.detect(frame); det) motion_ = std::move(*det);
  }
  // Carry the last known position (and a candidate being confirmed) along with the camera's image motion.
  auto carry = [&H = motion_.H_cur_prev](cv::Point2d& pt) {
    const cv::Vec3d p = H * cv::Vec3d(pt.x, pt.y, 1.0);
    if (std::abs(p[2]) > 1e-9) pt = cv::Point2d(p[0] / p[2], p[1] / p[2]);
  };
  carry(search_centre_px_);
  if (confirm_count_ > 0) carry(confirm_centre_px_);
  // The estimator knows better where a target that walked on behind an occluder is now.
  if (prior.centre_px) search_centre_px_ = *prior.centre_px;
  ++lost_frames_;
}

CandidateScale Redetector::candidate_scale(const TrackHint& prior, double current, double min_scale, double max_scale) {
  // The prior's size; without it, one size of the scale cycle a frame.
  CandidateScale out{current, false};
  if (prior.scale && *prior.scale > 0.0) {
    out.scale = std::clamp(*prior.scale, min_scale, max_scale);
    out.from_prior = true;
  } else if (confirm_count_ > 0) {
    out.scale = confirm_scale_;  // a candidate being confirmed keeps its size
  } else if (params_.redetect_scale_levels > 0 && lost_frames_ >= params_.redetect_scale_after_frames) {
    const int n = 2 * params_.redetect_scale_levels + 1;
    const int k = scale_cycle_ % n;
    scale_cycle_ = (scale_cycle_ + 1) % n;
    const int j = k == 0 ? 0 : (k % 2 == 1 ? -(k + 1) / 2 : k / 2);  // 0, -1, +1, -2, +2, ...
    out.scale = std::clamp(current * std::pow(params_.redetect_scale_ratio, j), min_scale, max_scale);
  }
  return out;
}

std::vector<cv::Point2d> Redetector::candidates(cv::Size image_px, cv::Size2d target_px) {
  std::vector<cv::Point2d> out;
  const int budget = params_.max_candidates;
  const double tw = target_px.width, th = target_px.height;
  const cv::Rect2d image(0, 0, image_px.width, image_px.height);
  auto inside = [&](cv::Point2d p) { return image.contains(p); };
  auto near_existing = [&](cv::Point2d p) {
    for (const auto& q : out)
      if (std::abs(p.x - q.x) < 0.5 * tw && std::abs(p.y - q.y) < 0.5 * th) return true;
    return false;
  };
  // The last known position (carried along with the camera motion), every frame.
  out.emplace_back(std::clamp(search_centre_px_.x, 0.0, image_px.width - 1.0), std::clamp(search_centre_px_.y, 0.0, image_px.height - 1.0));
  // The candidate being confirmed, every frame until it is.
  if (confirm_count_ > 0 && inside(confirm_centre_px_) && !near_existing(confirm_centre_px_)) out.push_back(confirm_centre_px_);
  // Seed 000: windows of the target's size centred on the moving blobs, largest blobs first.
  const double area = tw * th;
  for (const auto& b : motion_.blobs) {
    if (int(out.size()) >= budget) break;
    if (b.area_px < params_.min_blob_area_ratio * area || b.area_px > params_.max_blob_area_ratio * area) continue;
    if (!near_existing(b.centroid_px)) out.push_back(b.centroid_px);
  }
  // The widening search: square rings of windows around the last known position, one ring after the
  // other over the frames, restarting after the largest ring.
  const double sx = tw * params_.search_step_factor, sy = th * params_.search_step_factor;
  const int rings = std::max(1, int(std::ceil(params_.max_search_radius_factor / params_.search_step_factor)));
  const int total = 4 * rings * (rings + 1);  // sum of 8 m for m = 1..rings
  for (int tries = 0; int(out.size()) < budget && tries < total; ++tries) {
    int k = sweep_index_;
    sweep_index_ = (sweep_index_ + 1) % total;
    int m = 1;
    while (k >= 8 * m) k -= 8 * m++;
    // Position k on the ring of Chebyshev radius m, walking its perimeter from the top-left corner.
    int i = 0, j = 0;
    const int side = 2 * m;
    if (k < side) { i = -m + k; j = -m; }
    else if (k < 2 * side) { i = m; j = -m + (k - side); }
    else if (k < 3 * side) { i = m - (k - 2 * side); j = m; }
    else { i = -m; j = m - (k - 3 * side); }
    const cv::Point2d p(search_centre_px_.x + i * sx, search_centre_px_.y + j * sy);
    if (inside(p) && !near_existing(p)) out.push_back(p);
  }
  return out;
}

int Redetector::confirm(bool near_passed, bool best_passed) {
  if (near_passed) {
    ++confirm_count_;
  } else if (best_passed) {
    confirm_count_ = 1;
  } else {
    confirm_count_ = 0;
  }
  return confirm_count_;
}

bool Redetector::accept(cv::Point2d centre_px, double scale) {
  if (confirm_count_ <= 0) return false;
  confirm_centre_px_ = centre_px;
  confirm_scale_ = scale;
  if (confirm_count_ < params_.redetect_confirm_frames) return false;
  confirm_count_ = 0;
  scale_cycle_ = 0;
  return true;
}

}  // namespace skytrack::vision

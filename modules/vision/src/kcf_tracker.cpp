// KCF (Henriques et al. TPAMI 2015) with DSST scale, and seed 000's loss detection and re-detection.
#include "skytrack/vision/kcf_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "skytrack/core/check.hpp"
#include "skytrack/core/params.hpp"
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

// Checks every field against the range its visit() declares (for parameters built in code).
class RangeCheck {
 public:
  template <class T>
  void field(const char* key, T& value, T lo, T hi) {
    if (!(value >= lo && value <= hi))
      errors_.push_back(prefix_ + key + " = " + std::to_string(value) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  void field(const char*, bool&) {}
  template <class P>
  void section(const char* key, P& sub) {
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    sub.visit(*this);
    prefix_ = saved;
  }
  [[nodiscard]] const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::string prefix_;
  std::vector<std::string> errors_;
};

}  // namespace

Status validate(const KcfParams& params) {
  KcfParams p = params;
  RangeCheck ranges;
  p.visit(ranges);
  if (!ranges.errors().empty()) return make_error(ErrorCode::kInvalidArgument, "kcf: " + ranges.errors().front());
  if (p.uncertain_threshold < p.loss_threshold)
    return make_error(ErrorCode::kInvalidArgument, "kcf: uncertain_threshold (" + std::to_string(p.uncertain_threshold) +
                                                       ") must be >= loss_threshold (" + std::to_string(p.loss_threshold) + ")");
  if (p.min_blob_area_ratio > p.max_blob_area_ratio)
    return make_error(ErrorCode::kInvalidArgument, "kcf: min_blob_area_ratio must not exceed max_blob_area_ratio");
  if (p.scale.scale_count % 2 == 0)
    return make_error(ErrorCode::kInvalidArgument, "kcf: scale.scale_count must be odd, got " + std::to_string(p.scale.scale_count));
  if (p.template_size_px < p.cell_size_px * p.min_template_cells / 2)
    return make_error(ErrorCode::kInvalidArgument, "kcf: template_size_px is too small for cell_size_px x min_template_cells");
  return detection::MotionDetector::validate(p.motion);
}

KcfTracker::KcfTracker(KcfParams params, std::string name)
    : params_(params),
      name_(std::move(name)),
      fhog_(params.cell_size_px, params.hog_orientations),
      scale_filter_(params.scale, params.grey_hog),
      detector_(params.motion) {
  SKYTRACK_CHECK(validate(params_).ok(), "KcfTracker: invalid parameters (use KcfTracker::create to get the reason)");
}

Result<std::unique_ptr<KcfTracker>> KcfTracker::create(const KcfParams& params, std::string name) {
  if (auto s = validate(params); !s) return s.error();
  return std::make_unique<KcfTracker>(params, std::move(name));
}

cv::Rect2d KcfTracker::window_at(cv::Point2d centre, double scale) const {
  const double w = window0_px_.width * scale, h = window0_px_.height * scale;
  return {centre.x - w / 2.0, centre.y - h / 2.0, w, h};
}

cv::Rect2d KcfTracker::box_at(cv::Point2d centre, double scale) const {
  const double w = target0_px_.width * scale, h = target0_px_.height * scale;
  return {centre.x - w / 2.0, centre.y - h / 2.0, w, h};
}

double KcfTracker::visible_fraction(const cv::Rect2d& box, cv::Size image) const {
  const double area = box.area();
  return area > 0.0 ? (box & cv::Rect2d(0, 0, image.width, image.height)).area() / area : 0.0;
}

Status KcfTracker::init(const cv::Mat& frame, const cv::Rect2d& box) {
  if (auto s = validate_init(frame, box); !s) return s;
  initialised_ = false;
  target0_px_ = box.size();
  centre_px_ = cv::Point2d(box.x + box.width / 2.0, box.y + box.height / 2.0);
  centre_px_.x = std::clamp(centre_px_.x, 0.0, double(frame.cols));
  centre_px_.y = std::clamp(centre_px_.y, 0.0, double(frame.rows));

  // Fixed template: the padded window is resampled to about template_size_px^2 template pixels.
  const double pw = target0_px_.width * (1.0 + params_.padding), ph = target0_px_.height * (1.0 + params_.padding);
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
  const double sigma = std::sqrt(target0_px_.area()) / t * params_.output_sigma_factor / cell;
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
    const double sx = target0_px_.width / t / cell * params_.window_sigma_factor;
    const double sy = target0_px_.height / t / cell * params_.window_sigma_factor;
    for (int r = 0; r < cells_.height; ++r)
      for (int c = 0; c < cells_.width; ++c) {
        const double dx = c - (cells_.width - 1) / 2.0, dy = r - (cells_.height - 1) / 2.0;
        hann_.at<float>(r, c) *= float(std::exp(-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy))));
      }
  }
  // Size and scale limits: the target stays at least min_target_side_px and at most the image.
  const double short_side = std::min(target0_px_.width, target0_px_.height);
  min_scale_ = std::min(1.0, params_.min_target_side_px / short_side);
  max_scale_ = std::max(1.0, std::min(frame.cols / target0_px_.width, frame.rows / target0_px_.height));
  scale_ = 1.0;

  model_xf_.release();
  model_alphaf_.release();
  train(frame, centre_px_, scale_, 1.0);
  if (params_.scale_adaptation) {
    scale_filter_ = ScaleFilter(params_.scale, params_.grey_hog);
    scale_filter_.init(frame, centre_px_, target0_px_);
  }
  detector_.reset();
  if (params_.redetection) {
    if (auto s = detector_.remember(frame); !s) return s;
  }
  motion_ = {};
  lost_ = false;
  last_box_px_ = box_at(centre_px_, scale_);
  colour_model_.reset();
  colour_model_.learn(frame, last_box_px_, 1.0);
  colour_score_average_ = colour_model_.score(frame, last_box_px_);
  evidence_model_.reset();
  evidence_model_.learn(frame, last_box_px_, 1.0);
  evidence_ = evidence_average_ = evidence_model_.evidence(frame, last_box_px_);
  low_evidence_frames_ = 0;
  reference_peak_ = 0.0;
  hint_ = {};
  search_centre_px_ = centre_px_;
  sweep_index_ = 0;
  scale_cycle_ = 0;
  scale_phase_ = 0;
  lost_frames_ = 0;
  confirm_count_ = 0;
  velocity_px_ = {};
  peak_average_ = 0.0;
  initialised_ = true;
  return {};
}

void KcfTracker::extract(const cv::Mat& frame, cv::Point2d centre, double scale, cv::Mat& spectra) {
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
void KcfTracker::colour_features(const cv::Mat& patch) {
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
void KcfTracker::kernel_correlation(const cv::Mat& xf, const cv::Mat& yf, cv::Mat& kf) {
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

void KcfTracker::train(const cv::Mat& frame, cv::Point2d centre, double scale, double rate) {
  extract(frame, centre, scale, xf_);
  train_on_sample(rate);
}

void KcfTracker::translate_detection_sample(const Detection& d, cv::Point2d centre) {
  // The window's move in cells, sub-cell included.
  const double sx = (centre.x - d.window_centre_px.x) / (window0_px_.width * d.scale / cells_.width);
  const double sy = (centre.y - d.window_centre_px.y) / (window0_px_.height * d.scale / cells_.height);
  fft::translate(best_zf_, cells_.height, sx, sy, xf_);
}

void KcfTracker::train_on_sample(double rate) {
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

KcfTracker::Detection KcfTracker::detect(const cv::Mat& frame, cv::Point2d centre, double scale) {
  extract(frame, centre, scale, zf_);
  kernel_correlation(zf_, model_xf_, kf_);
  fft::mul(model_alphaf_, kf_, product_);  // eq. 22: f^(z) = k^xz . alpha^
  fft::inverse_real(product_, response_);

  Detection d;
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

std::vector<cv::Point2d> KcfTracker::candidates(const cv::Mat& frame, double scale) {
  std::vector<cv::Point2d> out;
  const int budget = params_.max_candidates;
  const double tw = target0_px_.width * scale, th = target0_px_.height * scale;
  const cv::Rect2d image(0, 0, frame.cols, frame.rows);
  auto inside = [&](cv::Point2d p) { return image.contains(p); };
  auto near_existing = [&](cv::Point2d p) {
    for (const auto& q : out)
      if (std::abs(p.x - q.x) < 0.5 * tw && std::abs(p.y - q.y) < 0.5 * th) return true;
    return false;
  };
  // The last known position (carried along with the camera motion), every frame.
  out.emplace_back(std::clamp(search_centre_px_.x, 0.0, frame.cols - 1.0), std::clamp(search_centre_px_.y, 0.0, frame.rows - 1.0));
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

KcfTracker::Detection KcfTracker::locate(const cv::Mat& frame) {
  Detection best = detect(frame, centre_px_, scale_);
  const bool keep_sample = params_.train_on_detection_sample;
  if (keep_sample) zf_.copyTo(best_zf_);
  const double tw = target0_px_.width * scale_, th = target0_px_.height * scale_;
  auto consider = [&](cv::Point2d p, bool need_psr) {
    const Detection d = detect(frame, p, scale_);
    if (d.peak > best.peak && (!need_psr || d.psr >= params_.redetect_min_psr)) {
      best = d;
      response_.copyTo(best_response_);
      if (keep_sample) zf_.copyTo(best_zf_);
    }
  };
  response_.copyTo(best_response_);
  // A fast target: also look where its recent image velocity puts it.
  if (params_.velocity_prediction && cv::norm(velocity_px_) > 0.2 * std::min(tw, th)) consider(centre_px_ + velocity_px_, false);
  // An uncertain peak (a jump of the camera, fast motion): look around, on a ring one step away.
  if (params_.local_search && best.peak < params_.uncertain_threshold) {
    const cv::Point2d c = centre_px_;
    const double sx = tw * params_.local_search_step_factor, sy = th * params_.local_search_step_factor;
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 1; ++i)
        if (i || j) consider(c + cv::Point2d(i * sx, j * sy), true);
  }
  best_response_.copyTo(response_);
  return best;
}

bool KcfTracker::redetect(const cv::Mat& frame, TrackOutput& out) {
  motion_ = {};
  // On the frames in between, the detector neither detects nor remembers: its next difference (and the
  // camera motion carried below) spans them.
  if (lost_frames_ % params_.redetect_motion_interval_frames == 0) {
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
  if (hint_.centre_px) search_centre_px_ = *hint_.centre_px;
  // ... and how big it is now: candidates at that size. Without it, one size of the scale cycle a frame.
  ++lost_frames_;
  double scale = scale_;
  if (hint_.scale && *hint_.scale > 0.0) {
    scale_ = scale = std::clamp(*hint_.scale, min_scale_, max_scale_);
  } else if (confirm_count_ > 0) {
    scale = confirm_scale_;  // a candidate being confirmed keeps its size
  } else if (params_.redetect_scale_levels > 0 && lost_frames_ >= params_.redetect_scale_after_frames) {
    const int n = 2 * params_.redetect_scale_levels + 1;
    const int k = scale_cycle_ % n;
    scale_cycle_ = (scale_cycle_ + 1) % n;
    const int j = k == 0 ? 0 : (k % 2 == 1 ? -(k + 1) / 2 : k / 2);  // 0, -1, +1, -2, +2, ...
    scale = std::clamp(scale_ * std::pow(params_.redetect_scale_ratio, j), min_scale_, max_scale_);
  }
  const bool evidence_checks = colour_checks_active();

  // The best candidate by response peak among those whose response is a clear single peak; the
  // best one overall is what gets reported while nothing qualifies.
  // best_near: the best qualifying one near the candidate being confirmed.
  Detection best, best_any, best_near;
  best.peak = best_any.peak = best_near.peak = -1.0;
  const double confirm_radius = params_.redetect_confirm_radius_factor * std::max(target0_px_.width, target0_px_.height) * scale;
  cv::Mat near_response;
  for (const auto& c : candidates(frame, scale)) {
    const Detection d = detect(frame, c, scale);
    const cv::Rect2d box = box_at(d.centre_px, scale);
    // The colour tests: the histogram (a person in another shirt) and the evidence against the
    // surroundings (an occluder's edges); a candidate the evidence clearly backs passes both, since
    // the histogram also counts the ground in the box, which changes as the vehicle moves.
    const double evidence = evidence_checks ? evidence_model_.evidence(frame, box) : 0.0;
    const bool evidence_backed = evidence_checks && params_.redetect_evidence_pass > 0.0 &&
                                 evidence >= params_.redetect_evidence_pass * evidence_average_;
    // The estimator's gate: a window far outside where the prediction can be is not the target.
    const bool in_gate = !hint_.centre_px || !hint_.radius_px || cv::norm(d.centre_px - *hint_.centre_px) <= *hint_.radius_px;
    const bool qualifies = in_gate && d.psr >= params_.redetect_min_psr && visible_fraction(box, frame.size()) >= params_.min_visible_fraction &&
                           (params_.redetect_colour_factor <= 0.0 || evidence_backed ||
                            colour_model_.score(frame, box) >= params_.redetect_colour_factor * colour_score_average_) &&
                           (!evidence_checks || evidence >= params_.redetect_evidence_factor * evidence_average_);
    if (qualifies && d.peak > best.peak) {
      best = d;
      response_.copyTo(best_response_);
    }
    if (qualifies && confirm_count_ > 0 && cv::norm(d.centre_px - confirm_centre_px_) <= confirm_radius && d.peak > best_near.peak) {
      best_near = d;
      response_.copyTo(near_response);
    }
    if (d.peak > best_any.peak) {
      best_any = d;
      if (best.peak < 0.0) response_.copyTo(best_response_);
    }
  }
  const double needed = std::max(params_.redetect_threshold, params_.redetect_relative_factor * peak_average_);
  // Confirmation: redetect_confirm_frames frames in a row with a passing candidate at about the same
  // place (carried along with the camera motion); one near the candidate being confirmed goes on with
  // it, else the best passing one starts anew.
  if (best_near.peak >= needed) {
    best = best_near;
    near_response.copyTo(best_response_);
    ++confirm_count_;
  } else if (best.peak >= needed) {
    confirm_count_ = 1;
  } else {
    confirm_count_ = 0;
  }
  const bool best_qualifies = best.peak >= 0.0;
  if (!best_qualifies) best = best_any;
  best_response_.copyTo(response_);
  out.confidence = std::max(0.0, best.peak);
  out.psr = best.psr;
  const cv::Rect2d box = box_at(best.centre_px, scale);
  if (confirm_count_ > 0) {
    confirm_centre_px_ = best.centre_px;
    confirm_scale_ = scale;
  }
  if (confirm_count_ > 0 && confirm_count_ >= params_.redetect_confirm_frames) {
    confirm_count_ = 0;
    lost_ = false;
    scale_ = scale;
    scale_cycle_ = 0;
    centre_px_ = best.centre_px;
    velocity_px_ = {};
    peak_average_ = best.peak;
    if (!params_.keep_reference_peak) reference_peak_ = best.peak;
    low_evidence_frames_ = 0;
    last_box_px_ = box;
    out.box_px = box;
    out.status = best.peak < params_.uncertain_threshold ? TrackStatus::kUncertain : TrackStatus::kTracking;
    motion_ = {};
    return true;
  }
  out.box_px = last_box_px_;
  out.status = TrackStatus::kLost;
  return false;
}

Result<TrackOutput> KcfTracker::update(const cv::Mat& frame) {
  if (!initialised_) return make_error(ErrorCode::kFailedPrecondition, name_ + ": update() before init()");
  if (auto s = validate_frame(frame); !s) return s.error();
  TrackOutput out;
  bool detector_fed = false;
  if (!lost_) {
    const Detection d = locate(frame);
    out.confidence = d.peak;
    out.psr = d.psr;
    const cv::Rect2d box = box_at(d.centre_px, scale_);
    const bool sudden_drop = peak_average_ > 0.0 && d.peak < params_.relative_loss_factor * peak_average_;
    // Occlusion by colour: the target's colours leave the box (see the header).
    const bool evidence_checks = colour_checks_active() && (reference_peak_ <= 0.0 || d.peak < params_.occlusion_peak_factor * reference_peak_);
    evidence_ = evidence_model_.evidence(frame, box);
    const bool evidence_low = evidence_checks && evidence_ < params_.occlusion_evidence_factor * evidence_average_;
    low_evidence_frames_ = evidence_low ? low_evidence_frames_ + 1 : 0;
    const bool occluded = evidence_low && low_evidence_frames_ >= params_.occlusion_frames;
    const bool hold = evidence_checks && evidence_ < params_.occlusion_hold_factor * evidence_average_;
    if (d.peak < params_.loss_threshold || sudden_drop || occluded ||
        visible_fraction(box, frame.size()) < params_.min_visible_fraction) {
      // Seed 000 III-B: the target is lost; freeze the model, keep the last box, start re-detecting.
      lost_ = true;
      search_centre_px_ = centre_px_;
      sweep_index_ = 0;
      scale_cycle_ = 0;
      lost_frames_ = 0;
      confirm_count_ = 0;
      velocity_px_ = {};
      out.box_px = last_box_px_;
      out.status = TrackStatus::kLost;
      if (params_.redetection) {
        const double peak = out.confidence;
        const auto psr = out.psr;
        redetect(frame, out);
        detector_fed = true;
        if (out.status == TrackStatus::kLost) {  // report the tracker's own score on the frame it lost the target
          out.confidence = peak;
          out.psr = psr;
        }
      }
    } else {
      if (!hold) {
        const double a = params_.peak_average_rate;
        peak_average_ = peak_average_ > 0.0 ? (1.0 - a) * peak_average_ + a * d.peak : d.peak;
        reference_peak_ = reference_peak_ > 0.0 ? (1.0 - a) * reference_peak_ + a * d.peak : d.peak;
      }
      cv::Point2d found = d.centre_px;
      if (params_.colour_recentre_weight > 0.0 && colour_checks_active() && !hold) {
        // A partial occlusion can leave the filter half on the occluder: the target's colours say where it is.
        if (auto c = evidence_model_.centroid(frame, box)) found += params_.colour_recentre_weight * (*c - found);
      }
      const double b = params_.velocity_smoothing;
      velocity_px_ = (1.0 - b) * velocity_px_ + b * (found - centre_px_);
      centre_px_ = found;
      const bool uncertain = d.peak < params_.uncertain_threshold || hold;
      out.status = uncertain ? TrackStatus::kUncertain : TrackStatus::kTracking;
      const double rate = hold ? 0.0 : params_.interp_factor * (uncertain ? params_.uncertain_learning_factor : 1.0);
      const bool scale_frame = params_.scale_adaptation && ++scale_phase_ >= params_.scale_interval_frames;
      if (scale_frame) scale_phase_ = 0;
      if (scale_frame && !uncertain) {
        const double f = scale_filter_.estimate(frame, centre_px_, cv::Size2d(target0_px_.width * scale_, target0_px_.height * scale_));
        scale_ = std::clamp(scale_ * std::pow(f, params_.scale_damping), min_scale_, max_scale_);
      }
      if (hint_.scale && *hint_.scale > 0.0) {
        // The range's word on the size: bounded, and a pull towards it (see the header).
        const double h = *hint_.scale, r = params_.scale_hint_max_ratio;
        scale_ = std::clamp(scale_, h / r, h * r);
        scale_ = std::clamp(scale_ * std::pow(h / scale_, params_.scale_hint_weight), min_scale_, max_scale_);
      }
      if (rate > 0.0) {
        if (params_.train_on_detection_sample) {
          translate_detection_sample(d, centre_px_);
          train_on_sample(rate);
        } else {
          train(frame, centre_px_, scale_, rate);
        }
        if (scale_frame)
          scale_filter_.update(frame, centre_px_, cv::Size2d(target0_px_.width * scale_, target0_px_.height * scale_),
                               params_.scale_interval_frames);
      }
      last_box_px_ = box_at(centre_px_, scale_);
      out.box_px = last_box_px_;
      if (!uncertain && params_.redetect_colour_factor > 0.0) {
        const double a = params_.peak_average_rate;
        colour_score_average_ = (1.0 - a) * colour_score_average_ + a * colour_model_.score(frame, last_box_px_);
        colour_model_.learn(frame, last_box_px_, params_.colour_model_rate);
      }
      if (!uncertain) {
        const double a = params_.evidence_average_rate;
        evidence_average_ = (1.0 - a) * evidence_average_ + a * evidence_;
        evidence_model_.learn(frame, last_box_px_, params_.colour_evidence_rate);
      }
    }
  } else if (params_.redetection) {
    redetect(frame, out);
    detector_fed = true;
  } else {
    out.box_px = last_box_px_;
    out.status = TrackStatus::kLost;
  }
  if (params_.redetection && !detector_fed) {
    if (auto s = detector_.remember(frame); !s) return s.error();
  }
  hint_ = {};
  return out;
}

bool KcfTracker::colour_checks_active() const {
  return params_.occlusion_evidence_factor > 0.0 && evidence_average_ >= params_.min_colour_evidence;
}

cv::Mat KcfTracker::response_map() const {
  if (response_.empty()) return {};
  // fftshift: zero displacement to the centre cell.
  cv::Mat out(response_.size(), CV_32F);
  const int H = response_.rows, W = response_.cols;
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) out.at<float>((r + H / 2) % H, (c + W / 2) % W) = response_.at<float>(r, c);
  return out;
}

void register_kcf_trackers(TrackerRegistry& registry) {
  auto make = [](const std::string& name, const YAML::Node& defaults) {
    return [name, defaults](const YAML::Node& params) -> Result<std::unique_ptr<Tracker>> {
      // The variant's defaults first, the caller's keys over them.
      YAML::Node merged = YAML::Clone(defaults);
      if (params && !params.IsNull()) {
        if (!params.IsMap()) return make_error(ErrorCode::kInvalidArgument, name + ": parameters must be a YAML map");
        for (const auto& kv : params) {
          const std::string key = kv.first.as<std::string>();
          if (kv.second.IsMap() && merged[key] && merged[key].IsMap()) {
            for (const auto& sub : kv.second) merged[key][sub.first.as<std::string>()] = YAML::Clone(sub.second);
          } else {
            merged[key] = YAML::Clone(kv.second);
          }
        }
      }
      auto p = load_params<KcfParams>(merged, name + " parameters");
      if (!p) return p.error();
      auto t = KcfTracker::create(*p, name);
      if (!t) return t.error();
      return std::unique_ptr<Tracker>(std::move(*t));
    };
  };
  YAML::Node none(YAML::NodeType::Map);
  check_ok(registry.add("kcf",
                     "skytrack KCF (Henriques TPAMI 2015): fHOG + colour, Gaussian kernel, sub-cell peak, DSST scale, seed-000 "
                     "loss detection with a colour-evidence occlusion check, and frame-difference re-detection with "
                     "camera-motion compensation",
                     make("kcf", none)), "registering kcf");
  YAML::Node no_evidence(YAML::NodeType::Map);
  no_evidence["occlusion_evidence_factor"] = 0.0;
  check_ok(registry.add("kcf-no-evidence",
                     "ablation of kcf: without the colour-evidence occlusion check (loss from the response alone, as seed 000)",
                     make("kcf-no-evidence", no_evidence)), "registering kcf-no-evidence");
  YAML::Node onboard(YAML::NodeType::Map);
  onboard["colour_recentre_weight"] = 0.15;
  onboard["keep_reference_peak"] = true;
  onboard["redetect_confirm_frames"] = 3;
  // Rings two target sizes apart: the window spans 2.5 (1 + padding), so they still cover the plane,
  // and the same windows reach twice as far. A small target that walked on while the estimate went
  // stale (seed 10 of the default scenario: 8 x 22 px, 150-230 px from its last place) is found.
  onboard["search_step_factor"] = 2.0;
  // The motion detector's global motion from 200 corners in 15 px windows (not 400 in 21): a hovering
  // camera's frame-to-frame motion is a few pixels, and Lucas-Kanade was 9.6 of the detector's 17 ms.
  onboard["motion"]["max_features"] = 200;
  onboard["motion"]["lk_window_px"] = 15;
  check_ok(registry.add("kcf-onboard",
                     "kcf for the onboard closed loop (skytrack sim's default): also re-centres the box on the target's "
                     "colours and keeps the occlusion check's reference peak through a re-detection, which stop the "
                     "drift after partial occlusions, confirms a re-detection over 3 frames and searches twice as far; "
                     "below kcf on the real sequences (docs/BENCHMARKS.md)",
                     make("kcf-onboard", onboard)), "registering kcf-onboard");
  YAML::Node paper(YAML::NodeType::Map);
  paper["colour_features"] = false;
  paper["window_sigma_factor"] = 0.0;
  paper["velocity_prediction"] = false;
  paper["local_search"] = false;
  paper["scale_adaptation"] = false;
  paper["redetect_scale_levels"] = 0;
  paper["train_on_detection_sample"] = false;
  paper["motion"]["compensate_motion"] = false;
  check_ok(registry.add("kcf-paper",
                     "ablation of kcf: the paper's KCF (fHOG, cosine window, no scale) with seed 000's loss detection and "
                     "plain frame-difference re-detection",
                     make("kcf-paper", paper)), "registering kcf-paper");
}

}  // namespace skytrack::vision

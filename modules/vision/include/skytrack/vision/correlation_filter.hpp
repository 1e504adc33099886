#pragma once
// The translation part of skytrack's KCF: the kernelized correlation filter of Henriques, Caseiro,
// Martins, Batista, "High-Speed Tracking with Kernelized Correlation Filters", TPAMI 2015. Its
// features (31-channel fHOG of the grey patch, plus per-cell colour), its cosine window narrowed by a
// Gaussian of the target's size, its Gaussian kernel (eq. 31), its training by kernel ridge regression
// in the Fourier domain (eq. 17), its detection over all cyclic shifts at once (eq. 22) with a
// sub-cell peak and the peak-to-sidelobe ratio, and its model update by linear interpolation (sec. 7).
// It knows one window around one position at a time; where to look and whether to believe the answer
// is the tracker's (kcf_tracker.hpp).
//
// Reads the translation-filter fields of KcfParams (padding ... min_template_cells, psr_exclusion_cells).

#include <opencv2/core.hpp>

#include <vector>

#include "skytrack/vision/fhog.hpp"
#include "skytrack/vision/kcf_params.hpp"
#include "skytrack/vision/patch.hpp"

namespace skytrack::vision {

// One evaluation of the filter on a window.
struct CorrelationDetection {
  double peak = 0.0;             // response peak (the regression's output there, about 1 on the training sample)
  double psr = 0.0;              // peak-to-sidelobe ratio (Bolme et al. CVPR 2010)
  cv::Point2d centre_px;         // where the target is (window centre + sub-cell displacement), image px
  cv::Point2d window_centre_px;  // where the window was, image px
  double scale = 1.0;            // and its size over the size at init
};

class CorrelationFilter {
 public:
  explicit CorrelationFilter(const KcfParams& params);

  // Fixes the geometry for a target of size target_px (window, template, cells, label, window
  // function) from frame's type and learns the target centred at centre_px (rate 1).
  void init(const cv::Mat& frame, cv::Point2d centre_px, cv::Size2d target_px);
  // The filter on the window centred at centre_px of scale x the size at init. response() and
  // sample() then hold this detection's response and feature spectra.
  CorrelationDetection detect(const cv::Mat& frame, cv::Point2d centre_px, double scale);
  // Learns the window centred at centre_px of scale x the size at init, with interpolation rate (1: replace).
  void train(const cv::Mat& frame, cv::Point2d centre_px, double scale, double rate);
  // Learns from the feature spectra `sample` of detection d (a copy of sample() after it), translated
  // in the Fourier domain so that centre_px is the window's centre (C-COT/ECO's reuse of the
  // detection's sample): no new feature extraction.
  void train_on_detection(const cv::Mat& sample, const CorrelationDetection& d, cv::Point2d centre_px, double rate);

  // The last detection's response (CV_32F, cells; the zero shift at (0, 0), cyclic).
  [[nodiscard]] const cv::Mat& response() const { return response_; }
  // The last detection's feature spectra (channels x cells rows, CV_32FC2).
  [[nodiscard]] const cv::Mat& sample() const { return zf_; }
  [[nodiscard]] cv::Size cells() const { return cells_; }
  [[nodiscard]] cv::Size2d window0_px() const { return window0_px_; }  // window size at init, image px
  [[nodiscard]] int channels() const { return channels_; }              // fHOG + colour channels
  [[nodiscard]] bool trained() const { return !model_xf_.empty(); }

 private:
  void extract(const cv::Mat& frame, cv::Point2d centre, double scale, cv::Mat& spectra);
  void colour_features(const cv::Mat& patch);
  void kernel_correlation(const cv::Mat& xf, const cv::Mat& yf, cv::Mat& kf);
  void train_on_sample(double rate);  // learns from the spectra in xf_

  KcfParams params_;
  Fhog fhog_;
  PatchSampler sampler_;
  cv::Size2d window0_px_;       // window size at init, image px
  cv::Size template_px_;        // window once resampled
  cv::Size cells_;              // feature map size
  int colour_channels_ = 0;     // 3 (Lab), 1 (intensity) or 0
  int channels_ = 31;           // fHOG + colour channels

  // Model and constants.
  cv::Mat yf_;         // label spectrum, cells
  cv::Mat hann_;       // cosine window, cells
  cv::Mat model_xf_;   // feature spectra (channels x cells rows)
  cv::Mat model_alphaf_;
  double model_xx_ = 0.0;  // sum of squares of the model features
  // Buffers reused every frame.
  std::vector<cv::Mat> colour_planes_;
  cv::Mat colour_tmp_, lab_, labf_;
  cv::Mat patch_, grey_patch_, hog_, windowed_, zf_, xf_, kf_, xyf_, xy_, k_, alphaf_, response_, product_;
};

}  // namespace skytrack::vision

#pragma once
// One-dimensional discriminative scale filter (DSST: Danelljan, Hager, Shahbaz Khan, Felsberg,
// "Discriminative Scale Space Tracking", TPAMI 2017, section 3.2; BMVC 2014).
//
// Around the target's position, S patches of sizes target * step^n, n = -(S-1)/2 .. (S-1)/2, are
// resampled to one fixed model size and described by fHOG; each patch's features, weighted by a Hann
// window over n, form one column of a d x S matrix. A correlation filter along the scale dimension
// (one independent 1-D filter per feature row, a shared denominator, eq. 3-5 of the BMVC paper) is
// trained to give a Gaussian over n peaked at n = 0; at detection its response peaks at the scale
// change (refined to a fraction of a step by a parabola through the peak and its neighbours).

#include <opencv2/core.hpp>

#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/vision/fhog.hpp"
#include "skytrack/vision/patch.hpp"

namespace skytrack::vision {

struct ScaleFilterParams {
  int scale_count = 17;              // S, scales sampled per frame; fDSST (TPAMI 2017) uses 17
  double scale_step = 1.02;          // ratio between neighbouring scales; DSST
  double sigma_factor = 0.25;        // Gaussian label width = sqrt(S) * sigma_factor scale steps; DSST
  double lambda = 0.01;              // regulariser of the scale filter; DSST
  double learning_rate = 0.025;      // model interpolation rate per frame; DSST
  int model_area_px = 512;           // patches resampled to this area (aspect kept); DSST's scale_model_max_area
  int cell_size_px = 4;              // fHOG cell of the scale samples; DSST

  template <class V>
  void visit(V& v) {
    v.field("scale_count", scale_count, 3, 65);
    v.field("scale_step", scale_step, 1.001, 1.5);
    v.field("sigma_factor", sigma_factor, 0.01, 10.0);
    v.field("lambda", lambda, 1e-8, 10.0);
    v.field("learning_rate", learning_rate, 0.0, 1.0);
    v.field("model_area_px", model_area_px, 64, 16384);
    v.field("cell_size_px", cell_size_px, 1, 16);
  }
};

// The discrete Fourier transform along the columns of a real n x d matrix (each column's n values:
// X[k] = sum_m x[m] exp(-2 pi i k m / n)), computed directly: n is small and odd in the scale filter
// (17), where cv::dft on d rows of n values cost 136 us a call (16 us here). Real input, so
// X[n - k] = conj(X[k]). AVX2 and SSE2 versions, picked at load time; the same bits (no FMA).
class ScaleDft {
 public:
  explicit ScaleDft(int n = 1);
  // x: n x d CV_32F; spectra: n x d CV_32FC2 (row k: frequency k of every column).
  // With the code for simd::active(): compiled for AVX2 at kAvx2 and above, else portable (the same
  // bits; a test compares them).
  void forward(const cv::Mat& x, cv::Mat& spectra);
  [[nodiscard]] int size() const { return int(cos_.size()); }

 private:
  void forward_body(const cv::Mat& x, cv::Mat& spectra);  // inlined into each version below
  void forward_portable(const cv::Mat& x, cv::Mat& spectra);
  void forward_avx2(const cv::Mat& x, cv::Mat& spectra);  // x86-64 builds only
  std::vector<float> cos_, sin_;  // cos and sin of 2 pi j / n
  std::vector<float> re_, im_;    // one frequency of every column
};

class ScaleFilter {
 public:
  // grey_hog: describe colour patches by the fHOG of their grey version (else the max-gradient channel).
  // aspect: the filter's samples change the width by step^n and the height by step^-n (the same area,
  // another aspect ratio), and estimate() returns the change of the aspect ratio's square root: the
  // width grows by it and the height shrinks by it (issue 18 item 3e: a car turning). Otherwise DSST.
  explicit ScaleFilter(ScaleFilterParams params = {}, bool grey_hog = true, bool aspect = false);

  // Learns the scale model of a target of size target_px centred at centre_px. The model patch size
  // is fixed here from the target's aspect ratio.
  void init(const cv::Mat& image, cv::Point2d centre_px, cv::Size2d target_px);
  // Scale change of the target (factor, 1 = unchanged) given its current size estimate.
  [[nodiscard]] double estimate(const cv::Mat& image, cv::Point2d centre_px, cv::Size2d target_px);
  // Updates the model with the target's new position and size (interpolation with learning_rate). An
  // update that stands for `frames` frames (the filter runs every frames-th frame) interpolates with
  // 1 - (1 - learning_rate)^frames, so that the model forgets at the same rate per second.
  void update(const cv::Mat& image, cv::Point2d centre_px, cv::Size2d target_px, int frames = 1);

  [[nodiscard]] bool initialised() const { return !num_.empty(); }
  [[nodiscard]] const cv::Mat& last_response() const { return response_; }  // 1 x S, centre index = no change

 private:
  void sample(const cv::Mat& image, cv::Point2d centre_px, cv::Size2d target_px);  // fills features_ (S x d) and spectra_
  void learn(bool first, double rate);

  ScaleFilterParams params_;
  bool grey_hog_ = true;
  bool aspect_ = false;
  Fhog fhog_;
  PatchSampler sampler_;
  std::vector<double> factors_;  // step^n, n = -(S-1)/2 .. (S-1)/2
  std::vector<float> window_;    // Hann over the S scales
  cv::Size model_px_;            // model patch size
  cv::Mat yf_;                   // 1 x S label spectrum
  cv::Mat num_;                  // S x d numerator spectrum (Y conj(X)), one row per scale frequency
  cv::Mat den_;                  // 1 x S denominator spectrum (sum |X|^2)
  cv::Mat base_, grey_base_, patch_, hog_, features_, spectra_, row_sum_, quotient_, response_, new_num_, new_den_;
  ScaleDft dft_;                                  // along the scale axis
  std::vector<int> cols_;                         // resampling: source columns of each output column
  std::vector<float> weights_;                    // ... and the second one's weight
};

}  // namespace skytrack::vision

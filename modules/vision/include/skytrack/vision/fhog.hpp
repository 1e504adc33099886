#pragma once
// Felzenszwalb's HOG ("fHOG"): the 31-channel histogram-of-gradients feature of Felzenszwalb,
// Girshick, McAllester, Ramanan, "Object Detection with Discriminatively Trained Part-Based Models",
// TPAMI 2010, section 6, which KCF uses (Henriques et al. TPAMI 2015, section 6.2).
//
// Written here rather than taken from a third-party copy (Piotr Dollar's toolbox, dlib, the KCF
// authors' MATLAB/mex code): we control the memory layout (all channels in one contiguous float
// matrix, channel-major, ready for per-channel FFTs and for the flattened scale-filter samples), we
// reuse every buffer across frames, and we define the border and tie rules below exactly, so that the
// tests can check the features against a direct re-implementation of the definition.
//
// Definition, for an image of W x H pixels and cell size s, O orientations (s = 4, O = 9 in KCF):
//   1. Gradient by centred differences [-1 0 1] (borders replicated); for colour images the channel
//      with the largest gradient magnitude at each pixel is used (TPAMI 2010 sec. 6.1).
//   2. Contrast-sensitive orientation bin b in 0..2O-1 of the gradient: the direction k*pi/O nearest
//      to its angle (fhog_orientation_bin; an angle on a bin boundary, to float precision, goes to
//      the lower bin).
//   3. Each pixel adds its gradient magnitude to bin b of the four cells around it, weighted bilinearly
//      by its distance to the cell centres (cell (i, j) centred at ((j + 0.5) s, (i + 0.5) s)). The map
//      has floor(H / s) x floor(W / s) cells; votes outside it are dropped.
//   4. Cell energy E = sum_{o < O} (h_o + h_{o+O})^2. Each cell has four normalisers
//      N_{dx,dy} = (E(c) + E(c + dx) + E(c + dy) + E(c + dx + dy) + 1e-4)^(-1/2), dx, dy in {-1, +1},
//      over the 2x2 blocks containing the cell (neighbours beyond the map border are the border cell),
//      in the order (dx, dy) = (+,+), (-,+), (+,-), (-,-).
//   5. With T(v) = min(v, 0.2) (TPAMI 2010 eq. 14's truncation), the 31 channels are
//        0..2O-1   contrast-sensitive: 0.5 * sum_N T(h_b N)
//        2O..3O-1  contrast-insensitive: 0.5 * sum_N T((h_o + h_{o+O}) N)
//        3O..3O+3  texture, one per normaliser: 0.2357 * sum_b T(h_b N)    (0.2357 = 1/sqrt(18))
//      i.e. the analytic projection of the 4 x 2O truncated histogram (TPAMI 2010 sec. 6.3).

#include <opencv2/core.hpp>

#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::vision {

// Contrast-sensitive orientation bin of a gradient (0..2*orientations-1); bin k is centred on the
// angle k*pi/orientations, measured from +x towards +y (image y down). Zero gradients give bin 0.
// Zero-magnitude pixels vote nothing, so their bin does not matter to the features.
int fhog_orientation_bin(float dx, float dy, int orientations = 9);

class Fhog {
 public:
  explicit Fhog(int cell_size_px = 4, int orientations = 9);

  [[nodiscard]] int cell_size_px() const { return cell_; }
  [[nodiscard]] int orientations() const { return orientations_; }
  [[nodiscard]] int channels() const { return 3 * orientations_ + 4; }  // 31 for 9 orientations
  // Feature map size for an image size: floor(width / cell) x floor(height / cell).
  [[nodiscard]] cv::Size cells(cv::Size image_px) const { return {image_px.width / cell_, image_px.height / cell_}; }

  // Computes the features of an 8-bit grey or BGR image, or a float grey image (any value scale).
  // `out` becomes a continuous CV_32F matrix of (channels() * cells.height) rows and cells.width
  // columns: channel c is the row range [c * cells.height, (c + 1) * cells.height) (see plane()).
  // Errors: an unsupported type, or an image smaller than one cell.
  // The code for simd::active(): compiled for AVX2 at kAvx2 and above, else portable (the same bits; a
  // test compares them under every level the host runs).
  Status compute(const cv::Mat& image, cv::Mat& out);

  // The rows of channel c in a feature matrix computed for `cells`.
  static cv::Mat plane(const cv::Mat& features, int c, cv::Size cells) { return features.rowRange(c * cells.height, (c + 1) * cells.height); }

 private:
  Status compute_body(const cv::Mat& image, cv::Mat& out);  // compute(), inlined into each version below
  Status compute_portable(const cv::Mat& image, cv::Mat& out);
  Status compute_avx2(const cv::Mat& image, cv::Mat& out);  // x86-64 builds only
  int cell_;
  int orientations_;
  std::vector<float> cos_, sin_;
  std::vector<float> hist_;   // (padded) cells x 2O, bilinear votes
  std::vector<float> row_hist_;  // two one-row histograms (even and odd pixels), horizontal votes
  std::vector<float> hist_bins_; // the map's cells, bin-major: 2O x cells
  std::vector<float> energy_; // cells, padded by one repeated border cell
  std::vector<float> norm_;   // the four normalisers, 4 x cells
  std::vector<float> grad_;   // gradient x, y and magnitude of the current row
  std::vector<int> bin_;      // orientation bin of each pixel of the current row
  std::vector<int> col_cell_;     // per column: first cell it votes into
  std::vector<float> col_weight_; // per column: bilinear weight of the second cell
};

}  // namespace skytrack::vision

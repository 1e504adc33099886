#pragma once
// A colour model of the target, used to verify re-detection candidates.
//
// A coarse colour histogram of the target's box is learned while tracking (8 x 8 x 8 bins over B, G,
// R for colour images, 32 over intensity for grey ones); a box's score is the Bhattacharyya
// coefficient between its histogram and the model (1: same colours, 0: none in common), the
// similarity of mean-shift tracking (Comaniciu, Ramesh, Meer, TPAMI 2003, eq. 17). The KCF response
// can match an object of similar shape in other colours (a second person in another shirt): fHOG
// is blind to colour, and the colour channels of the correlation filter weigh little against its 31
// shape channels; the histogram is not fooled by that.
//
// Large boxes are sampled on a regular grid of at most max_samples pixels, so the cost does not grow
// with the target.

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace skytrack::vision {

class ColourModel {
 public:
  explicit ColourModel(int max_samples = 4096) : max_samples_(max_samples) {}

  // Learns the colours of the box (image pixels; the part outside the image is ignored). rate 1
  // replaces the model; smaller rates blend the new histogram in.
  void learn(const cv::Mat& image, const cv::Rect2d& box, double rate);
  // Similarity of the box's colours to the model, in [0, 1]; 0.5 before anything was learned or for
  // an image of another channel count than the model's.
  [[nodiscard]] double score(const cv::Mat& image, const cv::Rect2d& box) const;
  [[nodiscard]] bool empty() const { return target_.empty(); }
  void reset();

 private:
  [[nodiscard]] int bin(const cv::Mat& image, int x, int y) const;
  void histogram(const cv::Mat& image, const cv::Rect& region, std::vector<double>& out) const;

  int max_samples_;
  int channels_ = 0;
  std::vector<double> target_;  // normalised histogram
  mutable std::vector<double> scratch_t_;
};

// The target's colour against its surroundings: the object likelihood of distractor-aware tracking
// (Possegger, Mauthner, Bischof, "In Defense of Color-based Model-free Tracking", CVPR 2015, eq. 2),
//   P(target | colour c) = H_O(c) / (H_O(c) + H_S(c)),
// with H_O the colour histogram of the target's box and H_S that of the ring around it (the box grown
// surround_factor times in each direction, less the box), both as pixel counts; colours seen in neither
// get 1/2. A box's evidence is the mean over its pixels of max(0, 2 P - 1): the share of pixels that look
// like the target and not like its surroundings (0 when the box holds only background or colours never
// seen). The response of a correlation filter stays high on an occluder's edges; the target's colours do
// not: a person walking behind a building takes the evidence from about its running average to zero.
class ColourEvidence {
 public:
  explicit ColourEvidence(int max_samples = 2048, double surround_factor = 2.0)
      : max_samples_(max_samples), surround_factor_(surround_factor) {}

  // Learns the box's colours as the target's and the ring's as its surroundings' (image px; parts outside
  // the image are ignored). rate 1 replaces the model; smaller rates blend the new histograms in.
  void learn(const cv::Mat& image, const cv::Rect2d& box, double rate);
  // Mean of max(0, 2 P(target | colour) - 1) over the box, in [0, 1]; 0 before anything was learned.
  [[nodiscard]] double evidence(const cv::Mat& image, const cv::Rect2d& box) const;
  // Centroid of the evidence over the box (one mean-shift step with a flat kernel, Comaniciu et al.
  // TPAMI 2003): where the target's colours in the box are; none when the box holds no evidence.
  [[nodiscard]] std::optional<cv::Point2d> centroid(const cv::Mat& image, const cv::Rect2d& box) const;
  [[nodiscard]] bool empty() const { return target_.empty(); }
  void reset();

 private:
  void count(const cv::Mat& image, const cv::Rect& region, const cv::Rect& hole, std::vector<double>& out) const;
  [[nodiscard]] double weight(const cv::Mat& image, int x, int y) const;

  int max_samples_;
  double surround_factor_;
  int channels_ = 0;
  std::vector<double> target_, surround_;  // pixel counts (blended)
  mutable std::vector<double> scratch_o_, scratch_s_;
};

}  // namespace skytrack::vision

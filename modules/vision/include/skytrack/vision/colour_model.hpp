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

}  // namespace skytrack::vision

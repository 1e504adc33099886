// Cross-field checks of KcfParams; see kcf_params.hpp.
#include "skytrack/vision/kcf_params.hpp"

#include <string>
#include <vector>

namespace skytrack::vision {
namespace {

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
  if (p.appearance_lost_factor > p.appearance_uncertain_factor)
    return make_error(ErrorCode::kInvalidArgument, "kcf: appearance_lost_factor (" + std::to_string(p.appearance_lost_factor) +
                                                       ") must be <= appearance_uncertain_factor (" +
                                                       std::to_string(p.appearance_uncertain_factor) + ")");
  return detection::MotionDetector::validate(p.motion);
}

}  // namespace skytrack::vision

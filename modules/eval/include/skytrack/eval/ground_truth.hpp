#pragma once
// Ground-truth parsers for the single-object tracking datasets the benchmark reads.
//
// Boxes are kept exactly as the files write them (x, y, w, h; OTB/UAV123 use 1-based pixels): the
// tracker is initialised from the same numbers, so a constant offset cancels in every metric.
// A frame whose target is absent (fully occluded, out of view, no drone) has std::nullopt.
//
// Formats:
//  - text, one box per line, separated by commas, tabs, spaces or semicolons (OTB, UAV123, DTB70,
//    LaSOT, GOT-10k, converted Anti-UAV/Halmstad); a line of NaN (UAV123), an all-zero box or a box
//    with a non-positive width or height means "absent" (pysot counts those as failures the same way);
//  - Anti-UAV JSON (IR_label.json, visible.json, visible_label.json): {"exist": [0|1...],
//    "gt_rect": [[x,y,w,h] | [] ...]}; exist 0 or an empty rect means "absent";
//  - absence flags next to a text file: LaSOT full_occlusion.txt and out_of_view.txt (one line of
//    comma-separated 0/1), GOT-10k absence.label (one 0/1 per line); 1 means absent.

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "skytrack/core/result.hpp"

namespace skytrack::eval {

// One frame of ground truth (or of a tracker's output): a box, or nothing.
using MaybeBox = std::optional<cv::Rect2d>;

struct GroundTruth {
  std::vector<MaybeBox> boxes;     // one entry per frame, in frame order
  std::string file;                // the file the boxes came from
  std::string format;              // human-readable format, e.g. "x,y,w,h text, comma-separated"
  std::vector<std::string> notes;  // choices made while reading (file picked, flags applied, odd lines)

  [[nodiscard]] int frames() const { return static_cast<int>(boxes.size()); }
  [[nodiscard]] int absent_frames() const;
};

// Parses x,y,w,h boxes, one per line. `source` names the file in errors and notes ("line 17: ...").
// Errors: an empty line before the last box, a value that is not a number, a line without exactly
// 4 values (8 values are named as a VOT polygon, which this benchmark does not evaluate), no boxes.
Result<GroundTruth> parse_box_text(std::string_view text, const std::string& source);

// Parses Anti-UAV JSON labels. Errors: JSON syntax (with line), missing "gt_rect", "exist" of another
// length, a rect that is neither empty nor 4 numbers.
Result<GroundTruth> parse_antiuav_json(std::string_view text, const std::string& source);

// Parses 0/1 flags separated by commas, whitespace or newlines. Errors name the position of a bad token.
Result<std::vector<bool>> parse_flags(std::string_view text, const std::string& source);

// Marks frames absent where flags[i] is true. Error when the lengths differ.
Status apply_absence_flags(GroundTruth& gt, const std::vector<bool>& flags, const std::string& source);

// Reads a whole file; errors name the file.
Result<std::string> read_text_file(const std::string& path);

Result<GroundTruth> load_box_text_file(const std::string& path);
Result<GroundTruth> load_antiuav_json_file(const std::string& path);
Result<std::vector<bool>> load_flags_file(const std::string& path);

}  // namespace skytrack::eval

#pragma once
// Benchmark sequences: finding them under a folder, reading their ground truth, decoding their frames.
//
// A sequence is a folder with frames and a ground-truth file. Frames are the images of an `img/`
// sub-folder, or the images in the folder itself (GOT-10k, Anti-UAV-410), sorted in natural order
// (so 2.jpg comes before 10.jpg), or for Anti-UAV an `IR/`/`visible/` sub-folder or `IR.mp4`/`visible.mp4`;
// without images, the one video file in the folder (.mp4, .avi, .mkv, .mov) is decoded instead.
// Ground truth, detected per sequence in this order:
//   1. Anti-UAV JSON: IR_label.json, visible.json, visible_label.json (a folder with both an IR and a
//      visible label gives two sequences, <name>/IR and <name>/visible);
//   2. groundtruth_rect.txt (OTB, UAV123, DTB70, ...); in an OTB multi-target folder
//      (groundtruth_rect.1.txt, .2.txt, ...) groundtruth_rect.txt if present, else target 1;
//   3. groundtruth.txt (LaSOT, GOT-10k), with LaSOT full_occlusion.txt / out_of_view.txt or GOT-10k
//      absence.label marking absent frames when present.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "skytrack/core/result.hpp"
#include "skytrack/eval/ground_truth.hpp"

namespace skytrack::eval {

enum class GroundTruthFormat {
  kBoxText,         // groundtruth_rect.txt / groundtruth.txt without flags
  kOtbMultiTarget,  // groundtruth_rect.N.txt files: one target chosen
  kLasot,           // groundtruth.txt + full_occlusion.txt / out_of_view.txt
  kGot10k,          // groundtruth.txt + absence.label
  kAntiUavJson,     // IR_label.json / visible.json
};

const char* to_string(GroundTruthFormat format);

struct SequenceSpec {
  std::string name;                     // path relative to the dataset root ('/'-separated), e.g. uav123_10fps/person9
  std::string dir;                      // the sequence folder
  std::string frames;                   // folder holding the frames, or a video file
  bool frames_are_video = false;        // frames is a video file (Anti-UAV IR.mp4)
  std::string gt_file;                  // the ground-truth file used
  GroundTruthFormat format = GroundTruthFormat::kBoxText;
  std::vector<std::string> flag_files;  // absence flags applied on top of gt_file
  std::vector<std::string> notes;       // choices made while detecting (e.g. which target of a multi-target folder)
};

// A folder that looks like a sequence but cannot be used (e.g. ground truth without frames).
struct SequenceProblem {
  std::string name;     // relative to the dataset root
  std::string dir;
  std::string message;  // what is wrong, naming the file
};

struct Discovery {
  std::vector<SequenceSpec> sequences;  // sorted by name
  std::vector<SequenceProblem> problems;
};

// Finds the sequences under root: root itself may be one sequence, a folder of sequences or a folder
// of datasets; folders are searched recursively (hidden folders skipped, at most 8 levels deep).
// Errors: root missing or not a folder, or no sequence and no problem found under it.
Result<Discovery> discover_sequences(const std::string& root);

// Keeps the sequences whose name contains any of the substrings (all when the list is empty).
std::vector<SequenceSpec> filter_sequences(const std::vector<SequenceSpec>& sequences, const std::vector<std::string>& substrings);

// The frame image files of a folder in natural order.
Result<std::vector<std::string>> list_frame_files(const std::string& dir);

// Reads the ground truth of a sequence (its file and flags), without touching the frames.
Result<GroundTruth> load_ground_truth(const SequenceSpec& spec);

struct LoadedSequence {
  SequenceSpec spec;
  GroundTruth gt;                        // one entry per frame in `frames`
  std::vector<cv::Mat> frames;           // decoded 8-bit BGR frames, shared by every tracker
  std::vector<std::string> frame_names;  // file name of each frame (or "frame N" for videos)
  double decode_ms = 0.0;                // wall time spent reading and decoding the frames
  cv::Size size;                         // frame size (all frames have it)
  int total_frames = 0;                  // frames in the sequence before --max-frames truncation
};

// Reads the ground truth and decodes every frame into memory. max_frames > 0 keeps only the first
// max_frames frames (the length check still uses the whole sequence). Errors name the file and the
// line or frame: unreadable or malformed ground truth, ground truth shorter or longer than the
// frames, a missing or corrupt frame, frames of different sizes, no frames.
Result<LoadedSequence> load_sequence(const SequenceSpec& spec, int max_frames = 0);

}  // namespace skytrack::eval

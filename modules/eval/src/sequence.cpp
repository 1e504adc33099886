#include "skytrack/eval/sequence.hpp"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <set>

#include "skytrack/io/frame_source.hpp"

namespace fs = std::filesystem;

namespace skytrack::eval {
namespace {

constexpr int kMaxDepth = 8;  // folder levels searched under the dataset root

// Natural order: digit runs compare as numbers, so frame 2 sorts before frame 10 without zero padding.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::size_t is = i, js = j;  // skip leading zeros
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      const std::size_t la = ie - is, lb = je - js;
      if (la != lb) return la < lb;
      const int c = a.compare(is, la, b, js, lb);
      if (c != 0) return c < 0;
      if ((ie - i) != (je - j)) return (ie - i) < (je - j);  // "01" before "1" only as a tie-break
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool exists_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

bool has_images(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  auto files = io::list_image_files(dir.string());
  return files && !files->empty();
}

std::string relative_name(const fs::path& root, const fs::path& dir) {
  std::error_code ec;
  fs::path rel = fs::relative(dir, root, ec);
  if (ec || rel.empty() || rel == ".") {
    fs::path canon = fs::weakly_canonical(dir, ec);
    return (ec ? dir : canon).filename().string();
  }
  return rel.generic_string();
}

// The first existing source of frames among sub-folders (or "." for the folder itself) and videos.
bool find_frames(const fs::path& dir, const std::vector<std::string>& folders, const std::vector<std::string>& videos,
                 std::string& frames, bool& is_video) {
  for (const auto& f : folders) {
    const fs::path p = f == "." ? dir : dir / f;
    if (has_images(p)) {
      frames = p.string();
      is_video = false;
      return true;
    }
  }
  for (const auto& v : videos) {
    if (exists_file(dir / v)) {
      frames = (dir / v).string();
      is_video = true;
      return true;
    }
  }
  // Else the one video file of the folder (e.g. a Halmstad clip next to its converted labels).
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file(ec) && (ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov")) found.push_back(e.path());
  }
  if (found.size() == 1) {
    frames = found.front().string();
    is_video = true;
    return true;
  }
  return false;
}

// groundtruth_rect.N.txt files of an OTB multi-target folder, by target number.
std::vector<std::pair<int, fs::path>> multi_target_files(const fs::path& dir) {
  std::vector<std::pair<int, fs::path>> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const std::string prefix = "groundtruth_rect.", suffix = ".txt";
    if (n.size() <= prefix.size() + suffix.size() || n.rfind(prefix, 0) != 0 || n.substr(n.size() - suffix.size()) != suffix) continue;
    const std::string mid = n.substr(prefix.size(), n.size() - prefix.size() - suffix.size());
    if (mid.empty() || !std::all_of(mid.begin(), mid.end(), [](unsigned char c) { return std::isdigit(c); }) || mid.size() > 6) continue;
    out.emplace_back(std::stoi(mid), e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool same_content(const fs::path& a, const fs::path& b) {
  auto ta = read_text_file(a.string());
  auto tb = read_text_file(b.string());
  return ta && tb && *ta == *tb;
}

// Inspects one folder. Returns true when it is a sequence folder (usable or not), so the search stops there.
bool inspect(const fs::path& root, const fs::path& dir, Discovery& out) {
  const std::string name = relative_name(root, dir);
  const char* frames_hint = "an img/ sub-folder, images in the folder, or one video file in it";

  // 1. Anti-UAV JSON labels.
  struct Modality {
    std::string tag, label;
    std::vector<std::string> folders, videos;
  };
  std::vector<Modality> modalities;
  if (exists_file(dir / "IR_label.json")) modalities.push_back({"IR", "IR_label.json", {"IR", "img", "."}, {"IR.mp4", "IR.avi"}});
  for (const char* vis : {"visible.json", "visible_label.json"}) {
    if (exists_file(dir / vis)) {
      modalities.push_back({"visible", vis, {"visible", "img", "."}, {"visible.mp4", "visible.avi"}});
      break;
    }
  }
  if (!modalities.empty()) {
    std::vector<SequenceSpec> found;
    for (const auto& m : modalities) {
      SequenceSpec s;
      s.name = modalities.size() > 1 ? name + "/" + m.tag : name;
      s.dir = dir.string();
      s.gt_file = (dir / m.label).string();
      s.format = GroundTruthFormat::kAntiUavJson;
      if (!find_frames(dir, m.folders, m.videos, s.frames, s.frames_are_video)) {
        out.problems.push_back({s.name, s.dir,
                                s.gt_file + ": no frames found (looked for " + m.tag + "/, img/, images in the folder, " +
                                    m.videos.front() + " or one video file)"});
        continue;
      }
      if (exists_file(dir / "groundtruth_rect.txt"))
        s.notes.push_back("Anti-UAV JSON " + m.label + " used; groundtruth_rect.txt in the same folder ignored");
      found.push_back(std::move(s));
    }
    if (found.size() == 2 && found[0].frames == found[1].frames) {
      out.problems.push_back({name, dir.string(),
                              "both IR and visible labels but one set of frames (" + found[0].frames +
                                  "); put them in IR/ and visible/ sub-folders"});
      return true;
    }
    for (auto& s : found) out.sequences.push_back(std::move(s));
    return true;
  }

  // 2. OTB-style groundtruth_rect.txt, possibly multi-target.
  const auto multi = multi_target_files(dir);
  if (exists_file(dir / "groundtruth_rect.txt") || !multi.empty()) {
    SequenceSpec s;
    s.name = name;
    s.dir = dir.string();
    if (exists_file(dir / "groundtruth_rect.txt")) {
      s.gt_file = (dir / "groundtruth_rect.txt").string();
      if (!multi.empty()) {
        s.format = GroundTruthFormat::kOtbMultiTarget;
        std::string list;
        for (const auto& [n, p] : multi) list += (list.empty() ? "" : ", ") + p.filename().string();
        const bool same_as_first = same_content(dir / "groundtruth_rect.txt", multi.front().second);
        s.notes.push_back("multi-target folder (" + list + "): evaluated groundtruth_rect.txt" +
                          (same_as_first ? " (identical to " + multi.front().second.filename().string() + ")"
                                         : " (differs from " + multi.front().second.filename().string() + ")"));
      }
    } else {
      s.gt_file = multi.front().second.string();
      s.format = GroundTruthFormat::kOtbMultiTarget;
      s.notes.push_back("multi-target folder with " + std::to_string(multi.size()) + " targets and no groundtruth_rect.txt: evaluated target " +
                        std::to_string(multi.front().first) + " (" + multi.front().second.filename().string() + ")");
    }
    if (!find_frames(dir, {"img", "."}, {}, s.frames, s.frames_are_video)) {
      out.problems.push_back({s.name, s.dir, s.gt_file + ": no frames found (looked for " + frames_hint + ")"});
      return true;
    }
    out.sequences.push_back(std::move(s));
    return true;
  }

  // 3. LaSOT / GOT-10k groundtruth.txt.
  if (exists_file(dir / "groundtruth.txt")) {
    SequenceSpec s;
    s.name = name;
    s.dir = dir.string();
    s.gt_file = (dir / "groundtruth.txt").string();
    for (const char* f : {"full_occlusion.txt", "out_of_view.txt"}) {
      if (exists_file(dir / f)) {
        s.flag_files.push_back((dir / f).string());
        s.format = GroundTruthFormat::kLasot;
      }
    }
    if (exists_file(dir / "absence.label")) {
      s.flag_files.push_back((dir / "absence.label").string());
      if (s.format == GroundTruthFormat::kBoxText) s.format = GroundTruthFormat::kGot10k;
    }
    if (!find_frames(dir, {"img", "."}, {}, s.frames, s.frames_are_video)) {
      out.problems.push_back({s.name, s.dir, s.gt_file + ": no frames found (looked for " + frames_hint + ")"});
      return true;
    }
    out.sequences.push_back(std::move(s));
    return true;
  }
  return false;
}

void search(const fs::path& root, const fs::path& dir, int depth, Discovery& out) {
  if (inspect(root, dir, out) || depth >= kMaxDepth) return;
  std::vector<fs::path> subdirs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.empty() || n[0] == '.') continue;
    std::error_code ec2;
    if (e.is_directory(ec2)) subdirs.push_back(e.path());
  }
  std::sort(subdirs.begin(), subdirs.end());
  for (const auto& d : subdirs) search(root, d, depth + 1, out);
}

}  // namespace

const char* to_string(GroundTruthFormat format) {
  switch (format) {
    case GroundTruthFormat::kBoxText: return "box text";
    case GroundTruthFormat::kOtbMultiTarget: return "OTB multi-target";
    case GroundTruthFormat::kLasot: return "LaSOT (with occlusion/out-of-view flags)";
    case GroundTruthFormat::kGot10k: return "GOT-10k (with absence.label)";
    case GroundTruthFormat::kAntiUavJson: return "Anti-UAV JSON";
  }
  return "unknown";
}

Result<Discovery> discover_sequences(const std::string& root) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return make_error(ErrorCode::kNotFound, root + ": no such directory");
  if (!fs::is_directory(root, ec)) return make_error(ErrorCode::kInvalidArgument, root + ": not a directory");
  Discovery out;
  search(fs::path(root), fs::path(root), 0, out);
  std::sort(out.sequences.begin(), out.sequences.end(), [](const SequenceSpec& a, const SequenceSpec& b) { return a.name < b.name; });
  if (out.sequences.empty() && out.problems.empty())
    return make_error(ErrorCode::kNotFound,
                      root + ": no sequences found (a sequence is a folder with frames, in img/ or directly, and a ground-truth "
                             "file: groundtruth_rect.txt, groundtruth_rect.1.txt, groundtruth.txt, IR_label.json or visible.json)");
  return out;
}

std::vector<SequenceSpec> filter_sequences(const std::vector<SequenceSpec>& sequences, const std::vector<std::string>& substrings) {
  if (substrings.empty()) return sequences;
  std::vector<SequenceSpec> out;
  for (const auto& s : sequences) {
    if (std::any_of(substrings.begin(), substrings.end(), [&](const std::string& sub) { return s.name.find(sub) != std::string::npos; }))
      out.push_back(s);
  }
  return out;
}

Result<std::vector<std::string>> list_frame_files(const std::string& dir) {
  auto files = io::list_image_files(dir);
  if (!files) return files.error();
  std::sort(files->begin(), files->end(), [](const std::string& a, const std::string& b) {
    return natural_less(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  return files;
}

Result<GroundTruth> load_ground_truth(const SequenceSpec& spec) {
  auto gt = spec.format == GroundTruthFormat::kAntiUavJson ? load_antiuav_json_file(spec.gt_file) : load_box_text_file(spec.gt_file);
  if (!gt) return gt.error();
  for (const auto& f : spec.flag_files) {
    auto flags = load_flags_file(f);
    if (!flags) return flags.error();
    if (auto s = apply_absence_flags(*gt, *flags, f); !s) return s.error();
  }
  for (const auto& n : spec.notes) gt->notes.insert(gt->notes.begin(), n);
  return gt;
}

Result<LoadedSequence> load_sequence(const SequenceSpec& spec, int max_frames) {
  auto gt = load_ground_truth(spec);
  if (!gt) return gt.error();
  LoadedSequence seq;
  seq.spec = spec;
  seq.gt = std::move(*gt);
  const auto t0 = std::chrono::steady_clock::now();
  const auto check_size = [&](const cv::Mat& img, const std::string& where) -> Status {
    if (seq.frames.empty()) {
      seq.size = img.size();
    } else if (img.size() != seq.size) {
      return make_error(ErrorCode::kParseError, where + ": frame is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                                    " but the first frame is " + std::to_string(seq.size.width) + "x" +
                                                    std::to_string(seq.size.height));
    }
    return {};
  };
  const std::size_t gt_count = seq.gt.boxes.size();
  if (spec.frames_are_video) {
    auto source = io::open_source(spec.frames);
    if (!source) return source.error();
    int index = 0;
    while (true) {
      auto f = (*source)->next();
      const std::string where = spec.frames + " frame " + std::to_string(index);
      if (!f) return make_error(f.error().code, where + ": " + f.error().message);
      if (!f->has_value()) break;
      if (max_frames <= 0 || index < max_frames) {
        if (auto s = check_size((*f)->image, where); !s) return s.error();
        seq.frames.push_back(std::move((*f)->image));
        seq.frame_names.push_back("frame " + std::to_string(index));
      }
      ++index;
    }
    seq.total_frames = index;
  } else {
    auto files = list_frame_files(spec.frames);
    if (!files) return files.error();
    seq.total_frames = static_cast<int>(files->size());
    if (files->size() != gt_count)
      return make_error(ErrorCode::kParseError, seq.gt.file + " has " + std::to_string(gt_count) + " boxes but " + spec.frames +
                                                    " has " + std::to_string(files->size()) + " frames (ground truth " +
                                                    (gt_count < files->size() ? "shorter" : "longer") + " than the frames)");
    const std::size_t n = max_frames > 0 ? std::min<std::size_t>(files->size(), static_cast<std::size_t>(max_frames)) : files->size();
    seq.frames.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::string& path = (*files)[i];
      const std::string where = path + " (frame " + std::to_string(i) + ")";
      cv::Mat img;
      try {
        img = cv::imread(path, cv::IMREAD_COLOR);
      } catch (const cv::Exception&) {
        img.release();
      }
      if (img.empty()) return make_error(ErrorCode::kParseError, where + ": cannot decode image (missing, corrupt or not an image)");
      if (auto s = check_size(img, where); !s) return s.error();
      seq.frames.push_back(std::move(img));
      seq.frame_names.push_back(fs::path(path).filename().string());
    }
  }
  seq.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (seq.frames.empty()) return make_error(ErrorCode::kParseError, spec.frames + ": no frames");
  if (spec.frames_are_video && static_cast<std::size_t>(seq.total_frames) != gt_count)
    return make_error(ErrorCode::kParseError, seq.gt.file + " has " + std::to_string(gt_count) + " boxes but " + spec.frames + " has " +
                                                  std::to_string(seq.total_frames) + " frames (ground truth " +
                                                  (gt_count < static_cast<std::size_t>(seq.total_frames) ? "shorter" : "longer") +
                                                  " than the frames)");
  seq.gt.boxes.resize(seq.frames.size());
  return seq;
}

}  // namespace skytrack::eval

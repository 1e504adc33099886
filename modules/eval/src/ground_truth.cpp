#include "skytrack/eval/ground_truth.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace skytrack::eval {
namespace {

// Splits text into lines, dropping '\r' of CRLF files, a UTF-8 byte-order mark, and trailing
// whitespace on each line.
std::vector<std::string_view> split_lines(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    lines.push_back(line);
    if (end == text.size()) break;
    start = end + 1;
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

bool is_separator(char c) { return c == ',' || c == ';' || c == ' ' || c == '\t'; }

// Tokens of a line separated by commas, semicolons, tabs or spaces; a comma with spaces around it
// counts as one separator. Records which separators the line used, and whether a value is empty
// (two commas in a row, or a leading comma; a trailing comma is tolerated).
std::vector<std::string_view> split_tokens(std::string_view line, bool& comma, bool& tab, bool& space, bool& empty_field) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    int commas = 0;
    while (i < line.size() && is_separator(line[i])) {
      commas += line[i] == ',' || line[i] == ';' ? 1 : 0;
      tab |= line[i] == '\t';
      space |= line[i] == ' ';
      ++i;
    }
    comma |= commas > 0;
    if (i >= line.size()) break;
    if (commas > 1 || (commas == 1 && tokens.empty())) empty_field = true;
    const std::size_t begin = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    tokens.push_back(line.substr(begin, i - begin));
  }
  return tokens;
}

std::optional<double> parse_number(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || ptr != token.data() + token.size()) return std::nullopt;
  if (std::isinf(v)) return std::nullopt;
  return v;
}

std::string line_ref(const std::string& source, std::size_t line) { return source + " line " + std::to_string(line); }

}  // namespace

int GroundTruth::absent_frames() const {
  return static_cast<int>(std::count_if(boxes.begin(), boxes.end(), [](const MaybeBox& b) { return !b.has_value(); }));
}

Result<GroundTruth> parse_box_text(std::string_view text, const std::string& source) {
  GroundTruth gt;
  gt.file = source;
  const auto lines = split_lines(text);
  if (lines.empty()) return make_error(ErrorCode::kParseError, source + ": no boxes (the file is empty)");
  bool comma = false, tab = false, space = false;
  int partial_nan = 0, zero_boxes = 0, degenerate = 0;
  gt.boxes.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t line_no = i + 1;
    if (lines[i].empty())
      return make_error(ErrorCode::kParseError, line_ref(source, line_no) + " is empty (only trailing empty lines are allowed)");
    bool empty_field = false;
    const auto tokens = split_tokens(lines[i], comma, tab, space, empty_field);
    if (empty_field)
      return make_error(ErrorCode::kParseError, line_ref(source, line_no) + " has an empty value ('" + std::string(lines[i]) + "')");
    if (tokens.size() == 8)
      return make_error(ErrorCode::kUnsupported, line_ref(source, line_no) +
                                                     " has 8 values (a VOT rotated-box polygon); only x,y,w,h boxes are supported");
    if (tokens.size() != 4)
      return make_error(ErrorCode::kParseError, line_ref(source, line_no) + ": expected 4 values x,y,w,h, got " +
                                                    std::to_string(tokens.size()) + " ('" + std::string(lines[i]) + "')");
    double v[4];
    int nans = 0;
    for (int k = 0; k < 4; ++k) {
      const auto parsed = parse_number(tokens[k]);
      if (!parsed)
        return make_error(ErrorCode::kParseError,
                          line_ref(source, line_no) + ": '" + std::string(tokens[k]) + "' is not a finite number or NaN");
      v[k] = *parsed;
      if (std::isnan(v[k])) ++nans;
    }
    if (nans > 0) {
      if (nans < 4) ++partial_nan;
      gt.boxes.emplace_back(std::nullopt);
    } else if (v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0) {
      ++zero_boxes;
      gt.boxes.emplace_back(std::nullopt);
    } else if (v[2] <= 0 || v[3] <= 0) {
      ++degenerate;
      gt.boxes.emplace_back(std::nullopt);
    } else {
      gt.boxes.emplace_back(cv::Rect2d(v[0], v[1], v[2], v[3]));
    }
  }
  std::string seps;
  if (comma) seps += "comma";
  if (tab) seps += std::string(seps.empty() ? "" : "/") + "tab";
  if (space) seps += std::string(seps.empty() ? "" : "/") + "space";
  gt.format = "x,y,w,h text (" + (seps.empty() ? std::string("single value") : seps) + "-separated)";
  if (zero_boxes) gt.notes.push_back(std::to_string(zero_boxes) + " all-zero boxes read as target absent");
  if (degenerate) gt.notes.push_back(std::to_string(degenerate) + " boxes with width or height <= 0 read as target absent");
  if (partial_nan) gt.notes.push_back(std::to_string(partial_nan) + " partly-NaN lines read as target absent");
  return gt;
}

Result<GroundTruth> parse_antiuav_json(std::string_view text, const std::string& source) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t byte = std::min<std::size_t>(e.byte, text.size());
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte > 0 ? byte - 1 : 0), '\n');
    return make_error(ErrorCode::kParseError, source + " line " + std::to_string(line) + ": JSON syntax error: " + e.what());
  } catch (const nlohmann::json::exception& e) {
    // A number too large for a double ("2e8888") is an out_of_range, not a parse_error (found by fuzzing).
    return make_error(ErrorCode::kParseError, source + ": JSON value out of range: " + e.what());
  }
  if (!doc.is_object() || !doc.contains("gt_rect") || !doc["gt_rect"].is_array())
    return make_error(ErrorCode::kParseError, source + ": expected an Anti-UAV label object with a \"gt_rect\" array");
  const auto& rects = doc["gt_rect"];
  const nlohmann::json* exist = nullptr;
  if (doc.contains("exist")) {
    exist = &doc["exist"];
    if (!exist->is_array()) return make_error(ErrorCode::kParseError, source + ": \"exist\" must be an array");
    if (exist->size() != rects.size())
      return make_error(ErrorCode::kParseError, source + ": \"exist\" has " + std::to_string(exist->size()) +
                                                    " entries but \"gt_rect\" has " + std::to_string(rects.size()));
  }
  if (rects.empty()) return make_error(ErrorCode::kParseError, source + ": \"gt_rect\" is empty");
  GroundTruth gt;
  gt.file = source;
  gt.format = exist ? "Anti-UAV JSON (exist + gt_rect)" : "Anti-UAV JSON (gt_rect only)";
  int exist_but_empty = 0, rect_but_absent = 0, degenerate = 0;
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const auto& r = rects[i];
    const std::string where = source + " frame " + std::to_string(i) + " (0-based)";
    bool present = true;
    if (exist) {
      const auto& e = (*exist)[i];
      if (e.is_boolean()) present = e.get<bool>();
      else if (e.is_number() && (e.get<double>() == 0.0 || e.get<double>() == 1.0)) present = e.get<double>() == 1.0;
      else return make_error(ErrorCode::kParseError, where + ": \"exist\" must be 0 or 1, got " + e.dump());
    }
    if (!r.is_array() || (r.size() != 0 && r.size() != 4))
      return make_error(ErrorCode::kParseError, where + ": gt_rect must be [] or [x,y,w,h], got " + r.dump());
    double v[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < r.size(); ++k) {
      if (!r[k].is_number()) return make_error(ErrorCode::kParseError, where + ": gt_rect value " + r[k].dump() + " is not a number");
      v[k] = r[k].get<double>();
      if (!std::isfinite(v[k])) return make_error(ErrorCode::kParseError, where + ": gt_rect value is not finite");
    }
    if (r.empty()) {
      if (present) ++exist_but_empty;
      gt.boxes.emplace_back(std::nullopt);
    } else if (!present) {
      if (v[2] > 0 && v[3] > 0) ++rect_but_absent;
      gt.boxes.emplace_back(std::nullopt);
    } else if (v[2] <= 0 || v[3] <= 0) {
      ++degenerate;
      gt.boxes.emplace_back(std::nullopt);
    } else {
      gt.boxes.emplace_back(cv::Rect2d(v[0], v[1], v[2], v[3]));
    }
  }
  if (exist_but_empty) gt.notes.push_back(std::to_string(exist_but_empty) + " frames with exist=1 but an empty gt_rect read as absent");
  if (rect_but_absent) gt.notes.push_back(std::to_string(rect_but_absent) + " frames with exist=0 and a box: exist wins (absent)");
  if (degenerate) gt.notes.push_back(std::to_string(degenerate) + " boxes with width or height <= 0 read as target absent");
  return gt;
}

Result<std::vector<bool>> parse_flags(std::string_view text, const std::string& source) {
  std::vector<bool> flags;
  const auto lines = split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    bool c = false, t = false, s = false, empty = false;
    const auto tokens = split_tokens(lines[i], c, t, s, empty);
    if (empty) return make_error(ErrorCode::kParseError, line_ref(source, i + 1) + " has an empty flag");
    for (const auto token : tokens) {
      const auto v = parse_number(token);
      if (!v || (*v != 0.0 && *v != 1.0))
        return make_error(ErrorCode::kParseError, line_ref(source, i + 1) + ": flag '" + std::string(token) + "' is not 0 or 1");
      flags.push_back(*v == 1.0);
    }
  }
  if (flags.empty()) return make_error(ErrorCode::kParseError, source + ": no flags (the file is empty)");
  return flags;
}

Status apply_absence_flags(GroundTruth& gt, const std::vector<bool>& flags, const std::string& source) {
  if (flags.size() != gt.boxes.size())
    return make_error(ErrorCode::kParseError, source + " has " + std::to_string(flags.size()) + " flags but " + gt.file +
                                                  " has " + std::to_string(gt.boxes.size()) + " boxes");
  int newly_absent = 0;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    if (flags[i] && gt.boxes[i].has_value()) {
      gt.boxes[i].reset();
      ++newly_absent;
    }
  }
  gt.notes.push_back(source + ": " + std::to_string(std::count(flags.begin(), flags.end(), true)) + " frames flagged absent (" +
                     std::to_string(newly_absent) + " of them had a box)");
  return {};
}

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::kNotFound, path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::kIoError, path + ": read error");
  return ss.str();
}

Result<GroundTruth> load_box_text_file(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_box_text(*text, path);
}

Result<GroundTruth> load_antiuav_json_file(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_antiuav_json(*text, path);
}

Result<std::vector<bool>> load_flags_file(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_flags(*text, path);
}

}  // namespace skytrack::eval

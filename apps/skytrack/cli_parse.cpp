// Small parsers of command-line values shared by the commands.
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "commands.hpp"

namespace skytrack::app {

// "x,y,w,h" with finite numbers and a positive size.
std::optional<cv::Rect2d> parse_roi(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto first = part.find_first_not_of(" \t");
    const auto last = part.find_last_not_of(" \t");
    if (first == std::string::npos) return std::nullopt;
    part = part.substr(first, last - first + 1);
    char* end = nullptr;
    const double d = std::strtod(part.c_str(), &end);
    if (end == part.c_str() || *end != '\0' || !std::isfinite(d)) return std::nullopt;
    v.push_back(d);
  }
  if (v.size() != 4 || text.back() == ',' || v[2] <= 0 || v[3] <= 0) return std::nullopt;
  return cv::Rect2d(v[0], v[1], v[2], v[3]);
}

}  // namespace skytrack::app

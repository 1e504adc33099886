// libFuzzer target: every ground-truth format of the benchmark on any text: box lists (comma, tab,
// space; NaN rows), Anti-UAV JSON, absence flags, and flags applied to boxes. The first byte picks the
// format. Invariants: no crash or sanitizer finding; a parse that succeeds gives finite boxes with
// non-negative sizes or absent frames.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "skytrack/eval/ground_truth.hpp"

using namespace skytrack::eval;

namespace {
void check(const GroundTruth& gt) {
  for (const auto& b : gt.boxes) {
    if (!b) continue;
    if (!std::isfinite(b->x) || !std::isfinite(b->y) || !std::isfinite(b->width) || !std::isfinite(b->height)) std::abort();
    if (b->width < 0 || b->height < 0) std::abort();
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 3) {
    case 0: {
      auto gt = parse_box_text(text, "fuzz");
      if (gt.ok()) check(*gt);
      break;
    }
    case 1: {
      auto gt = parse_antiuav_json(text, "fuzz");
      if (gt.ok()) check(*gt);
      break;
    }
    default: {
      const auto half = text.size() / 2;
      auto gt = parse_box_text(text.substr(0, half), "fuzz");
      auto flags = parse_flags(text.substr(half), "fuzz");
      if (gt.ok() && flags.ok()) {
        (void)apply_absence_flags(*gt, *flags, "fuzz");
        check(*gt);
      }
      break;
    }
  }
  return 0;
}

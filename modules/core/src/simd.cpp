#include "skytrack/core/simd.hpp"

#include <atomic>
#include <string>

#include "skytrack/core/check.hpp"

namespace skytrack::simd {

namespace {

constexpr int kUnset = -1;
std::atomic<int> g_active{kUnset};

}  // namespace

std::string_view to_string(Isa isa) {
  switch (isa) {
    case Isa::kPortable: return "portable";
    case Isa::kSse2: return "sse2";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "unknown";
}

bool compiled([[maybe_unused]] Isa isa) {
#if defined(SKYTRACK_SIMD_X86)
  return true;  // every level
#else
  return isa == Isa::kPortable;
#endif
}

bool host_supports([[maybe_unused]] Isa isa) {
#if defined(__x86_64__) && defined(__GNUC__)
  switch (isa) {
    case Isa::kPortable: return true;
    case Isa::kSse2: return true;  // part of x86-64
#if defined(__clang__)
    // clang 14 knows no level names here: the features that make up x86-64-v3 and -v4's vector part.
    case Isa::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
    case Isa::kAvx2: return __builtin_cpu_supports("x86-64-v3");
    case Isa::kAvx512: return __builtin_cpu_supports("x86-64-v4");
#endif
  }
  return false;
#else
  return isa == Isa::kPortable;
#endif
}

std::vector<Isa> available_isas() {
  std::vector<Isa> out;
  for (const Isa isa : kAllIsas)
    if (compiled(isa) && host_supports(isa)) out.push_back(isa);
  return out;
}

Isa best_available() { return available_isas().back(); }

Isa active() {
  int a = g_active.load(std::memory_order_relaxed);
  if (a == kUnset) {
    a = static_cast<int>(best_available());
    g_active.store(a, std::memory_order_relaxed);
  }
  return static_cast<Isa>(a);
}

void set_active(Isa isa) {
  SKYTRACK_CHECK(compiled(isa) && host_supports(isa),
                 "simd::set_active: " + std::string(to_string(isa)) + " is not available in this build on this CPU");
  g_active.store(static_cast<int>(isa), std::memory_order_relaxed);
}

ScopedIsaOverride::ScopedIsaOverride(Isa isa) : previous_(active()) { set_active(isa); }
ScopedIsaOverride::~ScopedIsaOverride() { set_active(previous_); }

}  // namespace skytrack::simd

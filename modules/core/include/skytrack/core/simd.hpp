#pragma once
// Which instruction set the hand-vectorised and multiversioned loops run with (fHOG, the scale filter's
// DFT, image noise, motion blur, the ground raster).
//
// Every such loop has a portable version (plain C++, vectorised by the compiler for whatever target it
// builds for) and, on x86-64 with GCC, versions compiled for the levels below. Each loop calls the best
// version at or below simd::active(): one process-wide choice, the best level this build has and the CPU
// runs unless a test (ScopedIsaOverride) or a caller (set_active) picks a lower one. So every version can
// be run and compared with the portable one on any host that supports it (tests do, for every level).
//
// SKYTRACK_PORTABLE (CMake option): only the portable versions are compiled (no intrinsics, no target
// attributes); active() is then always kPortable.

#include <string_view>
#include <vector>

#if !defined(SKYTRACK_PORTABLE) && defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
// The x86-64 versions (intrinsics, target attributes) are compiled.
#define SKYTRACK_SIMD_X86 1
#endif

namespace skytrack::simd {

// Ordered: each level runs on every CPU that runs a higher one.
enum class Isa : int {
  kPortable = 0,  // plain C++ for the compiler's target (on x86-64 that is SSE2, on aarch64 NEON)
  kSse2 = 1,      // x86-64 baseline, with the hand-written SSE2 code
  kAvx2 = 2,      // x86-64-v3: AVX2, FMA, BMI1/2
  kAvx512 = 3,    // x86-64-v4: AVX-512 F, BW, CD, DQ, VL
};

inline constexpr Isa kAllIsas[] = {Isa::kPortable, Isa::kSse2, Isa::kAvx2, Isa::kAvx512};

std::string_view to_string(Isa isa);
// This build has versions for the level (only kPortable with SKYTRACK_PORTABLE or off x86-64/GCC).
bool compiled(Isa isa);
// The CPU runs code of the level (kPortable: always).
bool host_supports(Isa isa);
// compiled() and host_supports(): the levels set_active() accepts, lowest first.
std::vector<Isa> available_isas();
Isa best_available();

// The level the loops run with now (best_available() until set_active()).
Isa active();
// Picks the level for the whole process; SKYTRACK_CHECK fails for a level not available. Not for use
// while other threads run vector loops (they may see either level for a call in flight).
void set_active(Isa isa);

// Sets the active level for its lifetime, then restores the previous one (tests).
class ScopedIsaOverride {
 public:
  explicit ScopedIsaOverride(Isa isa);
  ~ScopedIsaOverride();
  ScopedIsaOverride(const ScopedIsaOverride&) = delete;
  ScopedIsaOverride& operator=(const ScopedIsaOverride&) = delete;

 private:
  Isa previous_;
};

}  // namespace skytrack::simd

#pragma once
// Function multiversioning for the hot loops: GCC compiles a function marked with one of these once per
// instruction set and picks the version at load time (other compilers and CPUs: one plain version).
//
// SKYTRACK_CLONES_X86_64_LEVELS: the x86-64-v4 (AVX-512), v3 (AVX2, FMA) and baseline versions.
//   Functions of another target are not inlined into an arch= clone, and v3/v4 allow FMA contraction:
//   compile the file with -ffp-contract=off where the versions must give the same bits.
// SKYTRACK_CLONES_AVX2: AVX2 and baseline versions of the same arch, so that `always_inline` helpers
//   (of the default target) can inline into the AVX2 one; no FMA, so no contraction to guard against.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define SKYTRACK_CLONES_X86_64_LEVELS __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define SKYTRACK_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#endif
#endif
#ifndef SKYTRACK_CLONES_X86_64_LEVELS
#define SKYTRACK_CLONES_X86_64_LEVELS
#endif
#ifndef SKYTRACK_CLONES_AVX2
#define SKYTRACK_CLONES_AVX2
#endif

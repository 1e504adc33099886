#pragma once
// Seeded, deterministic random numbers. Every random number in the project comes from a generator
// made here from a scenario seed and a purpose name ("world", "noise", "faults", ...), so changing
// how one purpose draws numbers does not change the others. Never rand() or std::random_device.

#include <cstdint>
#include <random>
#include <string_view>

namespace skytrack {

// 64-bit FNV-1a of a purpose name, mixed with the seed through SplitMix64.
uint64_t derive_seed(uint64_t seed, std::string_view purpose);

class Rng {
 public:
  Rng(uint64_t seed, std::string_view purpose) : engine_(derive_seed(seed, purpose)) {}

  double uniform(double lo = 0.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal(double mean = 0.0, double stddev = 1.0) { return std::normal_distribution<double>(mean, stddev)(engine_); }
  int uniform_int(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  bool bernoulli(double p) { return std::bernoulli_distribution(p)(engine_); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace skytrack

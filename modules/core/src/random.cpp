#include "skytrack/core/random.hpp"

namespace skytrack {

uint64_t derive_seed(uint64_t seed, std::string_view purpose) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a offset basis
  for (const char c : purpose) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;  // FNV prime
  }
  uint64_t z = seed ^ h;  // SplitMix64 finaliser
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace skytrack

#pragma once
// Little-endian field access for the generated pack/unpack (MAVLink is little-endian on the wire).
// memcpy keeps unaligned access defined; on a big-endian host the bytes are reversed.

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <span>

namespace skytrack::mavlink::wire {

template <class T>
inline void put(uint8_t* p, const T& v) {
  std::memcpy(p, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) std::reverse(p, p + sizeof(T));
}

template <class T, std::size_t N>
inline void put(uint8_t* p, const std::array<T, N>& v) {
  for (std::size_t i = 0; i < N; ++i) put(p + i * sizeof(T), v[i]);
}

template <class T>
inline void get(const uint8_t* p, T& v) {
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    uint8_t b[sizeof(T)];
    std::reverse_copy(p, p + sizeof(T), b);
    std::memcpy(&v, b, sizeof(T));
  } else {
    std::memcpy(&v, p, sizeof(T));
  }
}

template <class T, std::size_t N>
inline void get(const uint8_t* p, std::array<T, N>& v) {
  for (std::size_t i = 0; i < N; ++i) get(p + i * sizeof(T), v[i]);
}

// The payload into full, zero-filled past the payload's end (and cut at full's end).
template <std::size_t N>
inline void copy_prefix(std::span<const uint8_t> payload, std::array<uint8_t, N>& full) {
  const std::size_t n = std::min(payload.size(), N);
  if (n > 0) std::memcpy(full.data(), payload.data(), n);
}

}  // namespace skytrack::mavlink::wire

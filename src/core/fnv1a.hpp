// FNV-1a, 64 bits (Fowler, Noll and Vo): the one hash of the project, for the state hash, the
// scene hash and the checkpoint checksum. Not cryptographic: it tells states and files apart and
// detects damage, which is all those uses need. Chain calls by passing the previous value.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace crumble {

inline constexpr std::uint64_t kFnv1aOffset = 1469598103934665603ull;

inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnv1aOffset) {
  const unsigned char* c = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < n; ++k) {
    h ^= c[k];
    h *= 1099511628211ull;  // the 64-bit FNV prime
  }
  return h;
}

inline std::uint64_t fnv1a(std::string_view text, std::uint64_t h = kFnv1aOffset) {
  return fnv1a(text.data(), text.size(), h);
}

}  // namespace crumble

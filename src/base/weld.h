// base/weld.h: the weld rule, when two vertices are one position: their three
// coordinates are bit-identical floats, with -0 and +0 counted equal (no
// tolerance: a tolerance would join vertices the file keeps apart). One rule
// for the STL reader (STL has no connectivity: it welds while reading), the
// ray tracer (faces touching a ray's position may not occlude it, rays.h) and
// `litbake info` (duplicate positions, info.h).
#pragma once

#include <compare>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace litbake::detail {

// A position as the weld rule compares it: the coordinates' bit patterns.
struct PositionKey {
  std::uint32_t x, y, z;
  auto operator<=>(const PositionKey&) const = default;
};

// The key of the position p[0..2].
inline PositionKey position_key(const float* p) {
  std::uint32_t bits[3];
  for (int k = 0; k < 3; ++k) {
    const float v = p[k] == 0.0f ? 0.0f : p[k];  // -0 and +0 are one position
    std::memcpy(&bits[k], &v, 4);
  }
  return {bits[0], bits[1], bits[2]};
}

struct PositionKeyHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) + k.y * 0xBF58476D1CE4E5B9ull;
    h ^= (h >> 31) + k.z * 0x94D049BB133111EBull;
    return std::size_t(h ^ (h >> 32));
  }
};

// Per vertex of `positions` (3 floats each, `count` vertices): the smallest
// index of a vertex at the same position. The ids do not depend on where the
// mesh lies, only on its vertex order.
// Exported by a shared litbake for litbake_extras (docs/library.md).
[[gnu::visibility("default")]] std::vector<std::uint32_t> weld_to_first(const float* positions, std::size_t count);

}  // namespace litbake::detail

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

// Positions that lie in a file's records: `per_record` positions (3 floats
// each, `item_stride` bytes apart) at the start of each record, records
// `record_stride` bytes apart from `first` on (a binary STL's facets: 50-byte
// records of 3 positions 12 bytes apart, after the facet normal). Position i
// is item i % per_record of record i / per_record. The floats are in the
// host's byte order; they need not be aligned.
struct RecordPositions {
  const unsigned char* first = nullptr;
  std::size_t record_stride = 12, per_record = 1, item_stride = 12;
};

// The most positions weld_in_order takes (it marks vertex ids with the top bit of 32).
inline constexpr std::size_t kWeldInOrderMax = std::size_t(1) << 31;

// Welds `count` positions (`in`, count < kWeldInOrderMax, a multiple of
// in.per_record) by the weld rule into vertices numbered in the order of
// their first position: index[i] is position i's vertex, and `vertices`
// gets each vertex's position as its first position holds it (3 floats per
// vertex; -0 and +0 kept as the file has them). In parallel: the positions
// split into a range per thread, each range welded by its own hash table,
// then the later ranges' first positions looked up in the earlier ranges'
// tables, then the vertices numbered in blocks. Returns count, or, where a
// coordinate is NaN or infinite, the first position that has one (then
// `index` and `vertices` hold nothing to use).
std::size_t weld_in_order(const RecordPositions& in, std::size_t count, std::uint32_t* index,
                          std::vector<float>& vertices);

// Per vertex of `positions` (3 floats each, `count` vertices): the smallest
// index of a vertex at the same position. The ids do not depend on where the
// mesh lies, only on its vertex order.
// Exported by a shared litbake for litbake_extras (docs/library.md).
[[gnu::visibility("default")]] std::vector<std::uint32_t> weld_to_first(const float* positions, std::size_t count);

}  // namespace litbake::detail

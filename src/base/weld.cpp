// base/weld.cpp: welding a vertex array by the weld rule (weld.h).
#include "base/weld.h"

#include <algorithm>
#include <utility>

namespace litbake::detail {

std::vector<std::uint32_t> weld_to_first(const float* positions, std::size_t count) {
  // Sorted by (key, index), each run of equal keys is one position and its
  // first entry holds the smallest index.
  std::vector<std::pair<PositionKey, std::uint32_t>> sorted(count);
  for (std::size_t v = 0; v < count; ++v) sorted[v] = {position_key(positions + 3 * v), std::uint32_t(v)};
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint32_t> first(count);
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (i == 0 || sorted[i].first != sorted[i - 1].first) id = sorted[i].second;
    first[sorted[i].second] = id;
  }
  return first;
}

}  // namespace litbake::detail

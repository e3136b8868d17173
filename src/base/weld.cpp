// base/weld.cpp: welding a vertex array by the weld rule (weld.h).
#include "base/weld.h"

#include "base/memory.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <utility>

namespace litbake::detail {
namespace {

// ---- weld_in_order ----------------------------------------------------------

constexpr std::uint32_t kMark = 0x80000000u;  // an index that is a vertex id, not a position

// PositionKeyHash, its bits mixed further (MurmurHash3's fmix64 finalizer):
// the table takes its low bits.
std::uint64_t mixed_hash(const PositionKey& k) {
  std::uint64_t h = PositionKeyHash()(k);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  return h ^ (h >> 33);
}

// Position key -> the first position at it: open addressing with linear
// probing, kept at most half full, in huge pages (memory.h: a table of
// several MB is read at random).
class FirstTable {
 public:
  explicit FirstTable(std::size_t expected) { reset(std::bit_ceil(std::max<std::size_t>(64, 2 * expected))); }

  void prefetch(std::uint64_t h) const { __builtin_prefetch(&slots_[h & mask_]); }

  // The first position at `k` (hash `h`): `i` where k is new, then added.
  std::uint32_t find_or_add(const PositionKey& k, std::uint64_t h, std::uint32_t i) {
    for (std::size_t s = h & mask_;; s = (s + 1) & mask_) {
      Slot& e = slots_[s];
      if (e.first_plus_1 == 0) {
        e = {k.x, k.y, k.z, i + 1};
        if (++size_ * 2 > slots_.size()) grow();
        return i;
      }
      if (e.x == k.x && e.y == k.y && e.z == k.z) return e.first_plus_1 - 1;
    }
  }

  // The first position at `k`, or kMark where the table has none.
  std::uint32_t find(const PositionKey& k, std::uint64_t h) const {
    for (std::size_t s = h & mask_;; s = (s + 1) & mask_) {
      const Slot& e = slots_[s];
      if (e.first_plus_1 == 0) return kMark;
      if (e.x == k.x && e.y == k.y && e.z == k.z) return e.first_plus_1 - 1;
    }
  }

  std::size_t slots() const { return slots_.size(); }
  // Slot s's key and first position; false where it is free.
  bool entry(std::size_t s, PositionKey& k, std::uint32_t& first) const {
    const Slot& e = slots_[s];
    k = {e.x, e.y, e.z};
    first = e.first_plus_1 - 1;
    return e.first_plus_1 != 0;
  }

 private:
  struct Slot {
    std::uint32_t x = 0, y = 0, z = 0, first_plus_1 = 0;  // 0: free
  };

  void reset(std::size_t n) {
    slots_ = {};
    reserve_huge(slots_, n);
    slots_.resize(n);
    mask_ = n - 1;
    size_ = 0;
  }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    const std::size_t size = size_;
    reset(2 * old.size());
    for (const Slot& e : old) {
      if (e.first_plus_1 == 0) continue;
      std::size_t s = mixed_hash({e.x, e.y, e.z}) & mask_;
      while (slots_[s].first_plus_1 != 0) s = (s + 1) & mask_;
      slots_[s] = e;
    }
    size_ = size;
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0, size_ = 0;
};

// Position i's floats, copied out (the records need not be aligned).
void load_position(const RecordPositions& in, std::size_t record, std::size_t item, float (&p)[3]) {
  std::memcpy(p, in.first + record * in.record_stride + item * in.item_stride, sizeof p);
}

// The positions a range has met last, by hash (direct-mapped, 2^16 of
// them, 1 MiB, mostly in a core's caches): each key's first position, or
// an earlier position at the key whose table lookup is still to be made. A
// mesh's faces around a vertex mostly lie close together in the file, so
// many of a vertex's positions after its first are found here, without a
// cache miss in the table.
class RecentFirsts {
 public:
  RecentFirsts() : slots_(kSize) {}
  // The first position at `k`, or kMark where it is not held.
  std::uint32_t find(const PositionKey& k, std::uint64_t h) const {
    const Slot& s = slots_[h >> (64 - kBits)];
    return s.first_plus_1 != 0 && s.x == k.x && s.y == k.y && s.z == k.z ? s.first_plus_1 - 1 : kMark;
  }
  void keep(const PositionKey& k, std::uint64_t h, std::uint32_t first) {
    slots_[h >> (64 - kBits)] = {k.x, k.y, k.z, first + 1};
  }

 private:
  static constexpr int kBits = 16;
  static constexpr std::size_t kSize = std::size_t(1) << kBits;
  struct Slot {
    std::uint32_t x = 0, y = 0, z = 0, first_plus_1 = 0;  // 0: free
  };
  std::vector<Slot> slots_;
};

// Positions [b, e) (whole records) welded within the range: first[i] = i
// for the range's first position at a key, else an earlier position of the
// range at the key (its first, or one whose first[] leads there), from
// `recent` or else `table`, whose lookups start kAhead positions before
// they are made (a prefetch each, so that the table's cache misses
// overlap); in order, so the table's first position at a key is its first
// in the range. Returns the first position with a non-finite coordinate,
// or e.
std::size_t weld_range(const RecordPositions& in, std::size_t b, std::size_t e, std::uint32_t* first,
                       FirstTable& table) {
  constexpr std::size_t kAhead = 8;
  struct Pending {
    PositionKey k;
    std::uint64_t h;
    std::uint32_t i;
  } ring[kAhead];
  std::size_t pending = 0;  // lookups started; ring[j % kAhead] is the j-th
  RecentFirsts recent;
  const auto finish = [&](const Pending& q) {
    first[q.i] = table.find_or_add(q.k, q.h, q.i);
    recent.keep(q.k, q.h, first[q.i]);
  };
  std::size_t i = b;
  for (std::size_t r = b / in.per_record; i < e; ++r)
    for (std::size_t item = 0; item < in.per_record; ++item, ++i) {
      float p[3];
      load_position(in, r, item, p);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return i;
      const PositionKey k = position_key(p);
      const std::uint64_t h = mixed_hash(k);
      if (const std::uint32_t f = recent.find(k, h); f != kMark) {
        first[i] = f;
        continue;
      }
      recent.keep(k, h, std::uint32_t(i));  // until its lookup is made: a later position links to this one
      table.prefetch(h);
      Pending& slot = ring[pending % kAhead];
      if (pending >= kAhead) finish(slot);
      slot = {k, h, std::uint32_t(i)};
      ++pending;
    }
  for (std::size_t j = pending > kAhead ? pending - kAhead : 0; j < pending; ++j) finish(ring[j % kAhead]);
  return e;
}

// The first positions of range t > 0 whose key an earlier range holds
// point to the earliest one there (first[r] = that range's first).
void link_to_earlier(const std::vector<FirstTable>& tables, std::size_t t, std::uint32_t* first) {
  const FirstTable& own = tables[t];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, own.slots(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t s = b.begin(); s < b.end(); ++s) {
      PositionKey k;
      std::uint32_t r;
      if (!own.entry(s, k, r)) continue;
      const std::uint64_t h = mixed_hash(k);
      for (std::size_t u = 0; u < t; ++u)
        if (const std::uint32_t g = tables[u].find(k, h); g != kMark) {
          first[r] = g;
          break;
        }
    }
  });
}

// With index[i] = i for the first position at a key, else an earlier
// position at the key (whose index[] leads to the first): the vertices
// numbered in order of their first position, in blocks (each block's count
// first), their positions into `vertices`, and index[i] = position i's
// vertex.
void number_vertices(const RecordPositions& in, std::size_t count, std::uint32_t* index, std::vector<float>& vertices) {
  constexpr std::size_t kBlock = std::size_t(1) << 16;  // a multiple of per_record: whole records per block
  const std::size_t block = kBlock - kBlock % in.per_record, blocks = (count + block - 1) / block;
  std::vector<std::size_t> base(blocks + 1, 0);
  tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t k) {
    const std::size_t e = std::min(count, (k + 1) * block);
    for (std::size_t i = k * block; i < e; ++i) base[k + 1] += index[i] == i;
  });
  for (std::size_t k = 0; k < blocks; ++k) base[k + 1] += base[k];
  vertices = {};
  reserve_huge(vertices, 3 * base[blocks]);
  vertices.resize(3 * base[blocks]);
  tbb::parallel_for(std::size_t(0), blocks, [&](std::size_t k) {
    std::size_t id = base[k];
    const std::size_t e = std::min(count, (k + 1) * block);
    for (std::size_t i = k * block; i < e; ++i) {
      if (index[i] != i) continue;
      float p[3];
      load_position(in, i / in.per_record, i % in.per_record, p);
      std::memcpy(&vertices[3 * id], p, sizeof p);
      index[i] = std::uint32_t(id++) | kMark;
    }
  });
  // Every position follows its links (to earlier positions of its range,
  // its range's first, then the earliest range's) to a marked vertex id.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kBlock), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t i = b.begin(); i < b.end(); ++i) {
      std::uint32_t v = index[i];
      while (!(v & kMark)) v = std::atomic_ref<std::uint32_t>(index[v]).load(std::memory_order_relaxed);
      std::atomic_ref<std::uint32_t>(index[i]).store(v, std::memory_order_relaxed);
    }
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kBlock), [&](const tbb::blocked_range<std::size_t>& b) {
    for (std::size_t i = b.begin(); i < b.end(); ++i) index[i] &= ~kMark;
  });
}

}  // namespace

std::size_t weld_in_order(const RecordPositions& in, std::size_t count, std::uint32_t* index,
                          std::vector<float>& vertices) {
  const std::size_t records = count / in.per_record;
  // A range per thread, of whole records, at least 2^16 positions each, at most 8 ranges (each later
  // range's firsts are looked up in every earlier range's table).
  const std::size_t threads = std::size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  const std::size_t ranges = std::clamp<std::size_t>(std::min<std::size_t>(threads, 8), 1,
                                                     std::max<std::size_t>(1, count >> 16));
  std::vector<std::size_t> bounds(ranges + 1);
  for (std::size_t t = 0; t <= ranges; ++t) bounds[t] = records * t / ranges * in.per_record;
  std::vector<FirstTable> tables;
  tables.reserve(ranges);
  for (std::size_t t = 0; t < ranges; ++t) tables.emplace_back(0);
  std::vector<std::size_t> bad(ranges);
  tbb::parallel_for(std::size_t(0), ranges, [&](std::size_t t) {
    tables[t] = FirstTable((bounds[t + 1] - bounds[t]) / 4);
    bad[t] = weld_range(in, bounds[t], bounds[t + 1], index, tables[t]);
  });
  for (std::size_t t = 0; t < ranges; ++t)
    if (bad[t] < bounds[t + 1]) return bad[t];
  for (std::size_t t = 1; t < ranges; ++t) link_to_earlier(tables, t, index);
  tables = {};
  number_vertices(in, count, index, vertices);
  return count;
}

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

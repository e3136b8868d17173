// base/parallel.h: what the parallel loops share: the limit of a call's
// threads (BakeOptions::threads), and for the readers (src/io) the first
// failing record of records checked by several threads at once, so that a
// message names the record a reading in file order would. Internal.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace litbake::detail {

// A TBB limit of `threads` on the whole process while the returned object
// lives; none for 0 (all cores).
inline std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
}

// The least of `value` and `x`, kept in `value` by every thread.
template <class T>
void keep_least(std::atomic<T>& value, T x) {
  T seen = value.load();
  while (x < seen && !value.compare_exchange_weak(seen, x)) {
  }
}

// Runs slice(b, e) on slices [b, e) of [0, n) in parallel, `grain` records
// or more each; slice returns the first record in [b, e) that fails, or e.
// Returns the first failing record of all, or n. A slice that starts past a
// failure already found is not run.
template <class Slice>
std::size_t first_failing(std::size_t n, std::size_t grain, const Slice& slice) {
  std::atomic<std::size_t> least{n};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& r) {
    if (r.begin() >= least.load(std::memory_order_relaxed)) return;
    if (const std::size_t bad = slice(r.begin(), r.end()); bad < r.end()) keep_least(least, bad);
  });
  return least.load();
}

}  // namespace litbake::detail

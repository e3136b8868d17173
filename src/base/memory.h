// base/memory.h: how much memory this process may use, for estimates made
// before allocating (the bake's, bake/engine.cpp), and large arrays backed
// by huge pages before they are written (the readers' and the bake's).
// Internal.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

namespace litbake::detail {

// The least of: the machine's physical memory, the address space left under
// RLIMIT_AS (its soft limit less what the process has mapped), RLIMIT_DATA,
// and the cgroup's memory.max (cgroup v2). Bytes; UINT64_MAX where none is
// known.
std::uint64_t memory_available();

// "3.6 GB", "115 GB", "512 MB": bytes for a message, in TB, GB or MB, with
// one decimal below 10 GB or 10 TB, whole units from 10 up (no exponent).
std::string memory_text(double bytes);

// A transparent huge page (x86-64's PMD size), and the least room
// reserve_huge and reserve_huge_estimate treat.
inline constexpr std::size_t kHugePage = std::size_t(2) << 20;
inline constexpr std::size_t kHugeRoomFrom = std::size_t(256) << 10;

// Asks the kernel to back the 2 MiB pages of [p, p + bytes) with
// transparent huge pages (madvise MADV_HUGEPAGE, Linux's
// Documentation/admin-guide/mm/transhuge.rst), a hint that does nothing
// where the kernel has them off. The range is taken out to the 2 MiB
// boundary below p where that boundary lies in p's own 4 KiB page (an
// allocation's header before its values), and likewise to the boundary
// above p + bytes, so that an allocation whose mapping starts and ends on
// 2 MiB boundaries (huge_capacity) is huge pages from end to end; else the
// whole 2 MiB pages inside the range. Each first touch of a 4 KiB page of
// fresh memory is a page fault; on the virtual machines litbake is measured
// on, writing 48 MB of fresh memory takes about 0.11 s that way and
// 0.003 s in huge pages (docs/speed.md, "Loading").
// Exported from a shared litbake for the Python module (python/).
[[gnu::visibility("default")]] void advise_huge_pages(void* p, std::size_t bytes);

// Backs the pages of [p, p + bytes) with memory now, as if each were
// written, instead of at each one's first touch: the whole 4 KiB pages
// inside it (madvise MADV_POPULATE_WRITE, Linux 5.14), in huge pages where
// advised (advise_huge_pages); where the 2 MiB page holding p starts in p's
// own 4 KiB page, which the allocator may have written already (its
// header), so that the kernel would go on in 4 KiB pages there, that 2 MiB
// page is made a huge page first (MADV_COLLAPSE, Linux 6.1). The contents
// are unchanged. False where the kernel could not populate (it does not
// know the advice, or is out of memory: then the pages are backed at their
// first touch, as without it).
[[gnu::visibility("default")]] bool prefault(void* p, std::size_t bytes);

// The capacity for n values of T that reserve_huge asks for: n rounded up
// so that the allocation, with up to 64 bytes of malloc's own before it,
// fills a whole number of 2 MiB pages, where that adds at most a quarter
// (from 2 MiB); else n. glibc maps such a chunk by itself (mmap), and Linux
// (6.7 on) places an anonymous mapping whose length is a multiple of 2 MiB
// on a 2 MiB boundary; other lengths start anywhere, which leaves up to
// 2 MiB at each end in 4 KiB pages.
template <class T>
std::size_t huge_capacity(std::size_t n) {
  constexpr std::size_t kHeader = 64;
  if (n > (std::numeric_limits<std::size_t>::max() - 2 * kHugePage) / sizeof(T)) return n;  // reserve refuses it
  const std::size_t bytes = n * sizeof(T);
  if (bytes < kHugePage) return n;
  const std::size_t whole = (bytes + kHeader + kHugePage - 1) / kHugePage * kHugePage - kHeader;
  return whole - bytes > bytes / 4 ? n : whole / sizeof(T);
}

// reserve_huge for an estimate that may be far above what is written (the
// OBJ parser's room for the rest of a chunk): the capacity huge_capacity
// gives, its room advised as huge pages where that is kHugeRoomFrom or more,
// but not prefaulted, so that pages never written are never backed.
template <class T>
void reserve_huge_estimate(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(huge_capacity<T>(n));
  const std::size_t room = (v.capacity() - v.size()) * sizeof(T);
  if (room >= kHugeRoomFrom) advise_huge_pages(v.data() + v.size(), room);
}

// reserve_huge_estimate for the n values a reader or the bake writes next,
// and the room up to n prefaulted (prefault) before anything writes to it,
// where that is kHugeRoomFrom or more (smaller ones are left as they are).
// On the virtual machines litbake is measured on, this takes about a
// quarter off a GLB or PLY load in a fresh process with glibc's malloc, and
// more off the bake's normals and shade stages (docs/speed.md, "Loading").
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge_estimate(v, n);
  const std::size_t fill = std::min(n, v.capacity());
  if (fill > v.size() && (fill - v.size()) * sizeof(T) >= kHugeRoomFrom)
    prefault(v.data() + v.size(), (fill - v.size()) * sizeof(T));
}

// reserve_huge(v, n), then v.resize(n).
template <class T>
void resize_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

// reserve_huge(v, n), then v.assign(n, value).
template <class T>
void assign_huge(std::vector<T>& v, std::size_t n, const T& value) {
  reserve_huge(v, n);
  v.assign(n, value);
}

// reserve_huge for [first, last), then v.assign(first, last).
template <class T, class It>
void assign_huge(std::vector<T>& v, It first, It last) {
  reserve_huge(v, std::size_t(std::distance(first, last)));
  v.assign(first, last);
}

}  // namespace litbake::detail

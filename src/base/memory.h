// base/memory.h: how much memory this process may use, for estimates made
// before allocating (the bake's, bake/engine.cpp), and large arrays backed
// by huge pages (the readers', src/io). Internal.
#pragma once

#include <cstddef>
#include <cstdint>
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

// Asks the kernel to back the whole 2 MiB pages inside [p, p + bytes) with
// transparent huge pages (madvise MADV_HUGEPAGE, Linux's
// Documentation/admin-guide/mm/transhuge.rst), a hint that does nothing
// where the kernel has them off or the range holds no whole huge page. Each
// first touch of a 4 KiB page of fresh memory is a page fault; on the
// virtual machines litbake is measured on, writing 48 MB of fresh memory
// takes about 0.11 s that way and 0.003 s in huge pages (docs/speed.md,
// "Loading").
void advise_huge_pages(void* p, std::size_t bytes);

// v.reserve(n), the reserved room advised as huge pages before anything
// writes to it (advise_huge_pages); for arrays a reader fills at once, of
// 4 MiB or more (smaller ones are left as they are).
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  const std::size_t bytes = (v.capacity() - v.size()) * sizeof(T);
  if (bytes >= (std::size_t(4) << 20)) advise_huge_pages(v.data() + v.size(), bytes);
}

// reserve_huge(v, n), then v.resize(n).
template <class T>
void resize_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

}  // namespace litbake::detail

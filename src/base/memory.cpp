// base/memory.cpp: memory_available, memory_text, advise_huge_pages and
// prefault (memory.h).
#include "base/memory.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

namespace litbake::detail {
namespace {

std::uint64_t limit_of(int resource) {
  rlimit r{};
  if (::getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return std::numeric_limits<std::uint64_t>::max();
  return std::uint64_t(r.rlim_cur);
}

// The process's mapped bytes (/proc/self/statm's first field, in pages).
std::uint64_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages = 0;
  statm >> pages;
  return pages * std::uint64_t(::sysconf(_SC_PAGESIZE));
}

// cgroup v2's memory.max for this process's group, where it is a number.
std::uint64_t cgroup_limit() {
  std::ifstream self("/proc/self/cgroup");
  std::string line, group;
  while (std::getline(self, line))
    if (line.rfind("0::", 0) == 0) group = line.substr(3);
  std::ifstream max("/sys/fs/cgroup" + group + "/memory.max");
  std::uint64_t bytes = 0;
  if (group.empty() || !(max >> bytes)) return std::numeric_limits<std::uint64_t>::max();
  return bytes;
}

}  // namespace

std::uint64_t memory_available() {
  std::uint64_t least = std::numeric_limits<std::uint64_t>::max();
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) least = std::uint64_t(pages) * std::uint64_t(page);
  if (const std::uint64_t as = limit_of(RLIMIT_AS); as != std::numeric_limits<std::uint64_t>::max()) {
    const std::uint64_t used = mapped_bytes();
    least = std::min(least, as > used ? as - used : 0);
  }
  return std::min({least, limit_of(RLIMIT_DATA), cgroup_limit()});
}

namespace {

// MADV_COLLAPSE (Linux 6.1, include/uapi/asm-generic/mman-common.h), which
// glibc 2.36's <sys/mman.h> does not name yet.
#ifdef MADV_COLLAPSE
constexpr int kCollapse = MADV_COLLAPSE;
#else
constexpr int kCollapse = 25;
#endif

std::uintptr_t page_bytes() {
  static const std::uintptr_t page = std::uintptr_t(::sysconf(_SC_PAGESIZE));
  return page;
}

// The 2 MiB boundary at or below p where it lies in p's own page, else the
// first boundary above p.
std::uintptr_t huge_begin(std::uintptr_t p) {
  const std::uintptr_t below = p & ~(kHugePage - 1);
  return p - below < page_bytes() ? below : below + kHugePage;
}

// The 2 MiB boundary at or above e (an end) where it lies in the page of
// e's last byte, else the last boundary below e.
std::uintptr_t huge_end(std::uintptr_t e) {
  const std::uintptr_t below = e & ~(kHugePage - 1);
  if (below == e || (e & (page_bytes() - 1)) == 0) return below;
  return below + kHugePage - e < page_bytes() ? below + kHugePage : below;
}

}  // namespace

void advise_huge_pages(void* p, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t begin = huge_begin(a), end = huge_end(a + bytes);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint: failure is harmless
#else
  (void)p;
  (void)bytes;
#endif
}

bool prefault(void* p, std::size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  const std::uintptr_t page = page_bytes();
  const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t begin = (a + page - 1) & ~(page - 1), end = (a + bytes) & ~(page - 1);
  // The 2 MiB page advise_huge_pages takes in below p (huge_begin), whose
  // first 4 KiB the allocator may have written. A hint like the others:
  // where it fails (before Linux 6.1, or with huge pages off), that 2 MiB
  // stays in 4 KiB pages.
  if (const std::uintptr_t head = huge_begin(a); head <= a && head + kHugePage <= a + bytes)
    ::madvise(reinterpret_cast<void*>(head), kHugePage, kCollapse);
  return end <= begin || ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE) == 0;
#else
  (void)p;
  (void)bytes;
  return false;
#endif
}

std::string memory_text(double bytes) {
  const double tb = 1e12, gb = 1e9, mb = 1e6;
  const char* unit = bytes >= tb ? "TB" : bytes >= gb ? "GB" : "MB";
  const double v = bytes / (bytes >= tb ? tb : bytes >= gb ? gb : mb);
  char buf[48];
  std::snprintf(buf, sizeof buf, v < 10.0 && bytes >= gb ? "%.1f %s" : "%.0f %s", v, unit);
  return buf;
}

}  // namespace litbake::detail

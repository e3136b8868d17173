// The readers' arrays in memory (base/memory.h): reserve_huge backs the
// room a reader fills at once before it writes (prefault), in huge pages
// from end to end where the mapping allows it, and reserve_huge_estimate,
// the OBJ parser's room for an estimate, backs nothing until it is written.
// What is backed is read from the kernel (mincore: which pages of a range
// are resident; /proc/self/smaps: how much of a mapping is huge pages), not
// from the code.
#include "base/memory.h"

#include <gtest/gtest.h>

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::uintptr_t page_size() { return std::uintptr_t(::sysconf(_SC_PAGESIZE)); }

// The whole pages inside [p, p + bytes): first page address and count.
struct Pages {
  std::uintptr_t first;
  std::size_t count;
};
Pages whole_pages(const void* p, std::size_t bytes) {
  const std::uintptr_t page = page_size();
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + page - 1) & ~(page - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(page - 1);
  return {begin, end > begin ? std::size_t((end - begin) / page) : 0};
}

// How many of `count` pages from `first` are resident.
std::size_t resident(std::uintptr_t first, std::size_t count) {
  std::vector<unsigned char> in(count);
  if (count == 0) return 0;
  EXPECT_EQ(::mincore(reinterpret_cast<void*>(first), count * page_size(), in.data()), 0);
  std::size_t n = 0;
  for (unsigned char c : in) n += c & 1;
  return n;
}

// A fresh anonymous mapping of `pages` pages, none of them touched.
struct Mapping {
  explicit Mapping(std::size_t pages) : bytes(pages * page_size()) {
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    base = p == MAP_FAILED ? nullptr : static_cast<unsigned char*>(p);
  }
  ~Mapping() {
    if (base) ::munmap(base, bytes);
  }
  std::size_t bytes;
  unsigned char* base;
};

// Whether this kernel prefaults (MADV_POPULATE_WRITE, Linux 5.14).
bool kernel_prefaults() {
  Mapping m(1);
  return m.base && litbake::detail::prefault(m.base, page_size());
}

TEST(ReaderMemory, PrefaultBacksTheWholePagesOfItsRangeAndKeepsTheirContents) {
  if (!kernel_prefaults()) GTEST_SKIP() << "the kernel does not prefault (MADV_POPULATE_WRITE)";
  const std::size_t page = page_size();
  Mapping m(64);
  ASSERT_NE(m.base, nullptr);
  m.base[5 * page + 7] = 0xA5;  // page 5 is written before
  ASSERT_EQ(resident(std::uintptr_t(m.base), 64), 1u);
  // From byte 100 of page 0 to byte 100 of page 40: pages 1 to 39 are whole.
  EXPECT_TRUE(litbake::detail::prefault(m.base + 100, 40 * page));
  std::vector<unsigned char> in(64);
  ASSERT_EQ(::mincore(m.base, m.bytes, in.data()), 0);
  EXPECT_EQ(in[0] & 1, 0) << "page 0 is only partly in the range";
  for (std::size_t i = 1; i < 40; ++i) EXPECT_EQ(in[i] & 1, 1) << "page " << i;
  for (std::size_t i = 40; i < 64; ++i) EXPECT_EQ(in[i] & 1, 0) << "page " << i;
  EXPECT_EQ(m.base[5 * page + 7], 0xA5);
  EXPECT_EQ(m.base[20 * page], 0);
}

TEST(ReaderMemory, AnEstimateIsBackedOnlyWhereWrittenAndAnExactRoomBeforeItIsWritten) {
  // 64 MiB of room (16 Mi floats), reserved plainly first: whatever the
  // allocator gave, the two calls below reserve nothing more, so any page
  // they back is their doing.
  constexpr std::size_t n = std::size_t(16) << 20;
  std::vector<float> v = {1.0f, 2.0f, 3.0f};
  v.reserve(n);
  const Pages room = whole_pages(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(float));
  ASSERT_GT(room.count, 16000u);
  // The room's 2 MiB pages in which some 4 KiB page is resident before the
  // call (the allocator's header or the three values): the kernel may make
  // any of those a huge page of its own accord once it is advised
  // (khugepaged collapses a 2 MiB page holding as few as one resident page,
  // Documentation/admin-guide/mm/transhuge.rst, max_ptes_none), so only the
  // others are read.
  const std::uintptr_t page = page_size();
  const std::uintptr_t first_block = room.first & ~std::uintptr_t(litbake::detail::kHugePage - 1);
  const std::uintptr_t end = room.first + room.count * page;
  std::vector<Pages> untouched;
  for (std::uintptr_t b = first_block; b < end; b += litbake::detail::kHugePage) {
    const std::uintptr_t lo = std::max(b, room.first);
    const std::uintptr_t hi = std::min(b + litbake::detail::kHugePage, end);
    const Pages block{lo, std::size_t((hi - lo) / page)};
    if (resident(block.first, block.count) == 0) untouched.push_back(block);
  }
  ASSERT_GE(untouched.size(), 30u) << "64 MiB of room is 32 pages of 2 MiB, at most two of them touched";
  litbake::detail::reserve_huge_estimate(v, n);
  for (const Pages& block : untouched)
    EXPECT_EQ(resident(block.first, block.count), 0u)
        << "an estimate backs nothing before it is written (the 2 MiB page at " << block.first << ")";
  litbake::detail::reserve_huge(v, n);
  if (!kernel_prefaults()) GTEST_SKIP() << "the kernel does not prefault (MADV_POPULATE_WRITE)";
  EXPECT_EQ(resident(room.first, room.count), room.count) << "the room a reader fills is backed before it writes";
  EXPECT_EQ(v, (std::vector<float>{1.0f, 2.0f, 3.0f}));
}

TEST(ReaderMemory, HugeCapacityFillsWholeHugePagesWithTheAllocatorsHeader) {
  using litbake::detail::huge_capacity;
  EXPECT_EQ(huge_capacity<float>(1000), 1000u);  // below 2 MiB: as asked
  // 3,500,000 bytes: 2 pages of 2 MiB less the 64 bytes, (4,194,304 - 64) / 4,
  // 694,240 bytes more (at most a quarter).
  EXPECT_EQ(huge_capacity<float>(875000), 1048560u);
  // Already 2 pages less 64 bytes: unchanged; one value more: 3 pages would
  // add 2 MiB to 4 MiB, more than a quarter, so as asked.
  EXPECT_EQ(huge_capacity<float>(1048560), 1048560u);
  EXPECT_EQ(huge_capacity<float>(1048561), 1048561u);
  // 10 MiB: 6 pages less 64 bytes, (12,582,912 - 64) / 4.
  EXPECT_EQ(huge_capacity<float>(2621440), 3145712u);
  // 12-byte records: whole records below the boundary, (6,291,456 - 64) / 12
  // for 6,000,000 bytes; 4,800,000 bytes would take 1,491,392 more: as asked.
  struct P {
    float x, y, z;
  };
  EXPECT_EQ(huge_capacity<P>(500000), 524282u);
  EXPECT_EQ(huge_capacity<P>(400000), 400000u);
  // A count whose bytes would overflow is asked for as it is: reserve then
  // refuses it as std::vector::reserve does, and nothing is prefaulted.
  const std::size_t huge = std::numeric_limits<std::size_t>::max() / 2;
  EXPECT_EQ(huge_capacity<float>(huge), huge);
  std::vector<float> v;
  EXPECT_THROW(litbake::detail::reserve_huge(v, huge), std::length_error);
  EXPECT_EQ(v.capacity(), 0u);
}

// The mapping [begin, end) holding address p, from /proc/self/maps, and its
// AnonHugePages in bytes from /proc/self/smaps; false where not found.
bool mapping_of(const void* p, std::uintptr_t& begin, std::uintptr_t& end, std::size_t& huge) {
  std::ifstream smaps("/proc/self/smaps");
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  bool in = false;
  for (std::string line; std::getline(smaps, line);) {
    std::uintptr_t b = 0, e = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> b >> dash >> e && dash == '-') {
      in = b <= at && at < e;
      if (in) begin = b, end = e;
    } else if (in && line.rfind("AnonHugePages:", 0) == 0) {
      std::istringstream kb(line.substr(14));
      std::size_t k = 0;
      kb >> k;
      huge = k * 1024;
      return true;
    }
  }
  return false;
}

TEST(ReaderMemory, AReservedArrayIsHugePagesFromEndToEndWhereItsMappingAllowsIt) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(thp, modes);
  if (modes.empty() || modes.find("[never]") != std::string::npos) GTEST_SKIP() << "transparent huge pages are off";
  if (!kernel_prefaults()) GTEST_SKIP() << "the kernel does not prefault (MADV_POPULATE_WRITE)";
#ifdef __GLIBC__
  // glibc serves a chunk below its mmap threshold from its heap, and frees of
  // mapped chunks raise that threshold (up to 32 MiB): fixed at 1 MiB, the
  // array below is a mapping of its own whatever ran in this process before.
  ::mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  std::vector<float> v;
  litbake::detail::resize_huge(v, std::size_t(5) << 20);  // 20 MiB written: 11 huge pages with the header
  std::uintptr_t begin = 0, end = 0;
  std::size_t huge = 0;
  ASSERT_TRUE(mapping_of(v.data(), begin, end, huge));
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  if (begin % kHuge != 0 || (end - begin) % kHuge != 0 || end - begin > (std::uintptr_t(32) << 20))
    GTEST_SKIP() << "the allocator or the kernel did not give the array a mapping of its own on 2 MiB boundaries";
  // Without the range taken out to the mapping's ends, 4 MiB less; without
  // the first 2 MiB page collapsed (the allocator wrote its header there),
  // 2 MiB less.
  EXPECT_EQ(huge, end - begin) << "mapping of " << (end - begin) << " bytes";
}

}  // namespace

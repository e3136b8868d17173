// bench/bench_floor.h: the floors the benchmarks measure litbake against,
// shared by bench_load (a load against reading the file) and bench_bake (a
// bake against reading its input and writing its output): what moving the
// bytes alone costs.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bench {

inline volatile std::uint64_t g_sink = 0;

// Maps the file and reads every byte of it (one thread: a sum of 8-byte
// words). False where it cannot be opened or mapped.
inline bool read_mapped(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  struct stat st {};
  ::fstat(fd, &st);
  const std::size_t n = std::size_t(st.st_size);
  void* p = ::mmap(nullptr, n, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) return false;
  const auto* b = static_cast<const unsigned char*>(p);
  std::uint64_t sum = 0;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, b + i, 8);
    sum += w;
  }
  for (; i < n; ++i) sum += b[i];
  g_sink = g_sink + sum;
  ::munmap(p, n);
  return true;
}

// One atomic write of `bytes` bytes into `dir`, as src/base/atomic_file.cpp
// writes an output: a new file, written (to the page cache), fsync'd, renamed
// into place; the seconds of the write and of the fsync. The file is removed.
struct WriteSeconds {
  double write = 0.0, fsync = 0.0;
};
inline WriteSeconds write_atomically(const std::string& dir, const std::vector<char>& data) {
  using Clock = std::chrono::steady_clock;
  const std::string tmp = dir + "/floor-write.tmp", final_path = dir + "/floor-write.bin";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const auto t0 = Clock::now();
  if (::write(fd, data.data(), data.size()) != ssize_t(data.size())) std::fprintf(stderr, "bench: write failed\n");
  const auto t1 = Clock::now();
  ::fsync(fd);
  const auto t2 = Clock::now();
  ::close(fd);
  std::filesystem::rename(tmp, final_path);
  std::filesystem::remove(final_path);
  return {std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count()};
}

}  // namespace bench

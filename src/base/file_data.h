// base/file_data.h: the rule that only regular files are read, a whole input
// file in memory, and the text rules the readers share (white space, numbers,
// text quoted in messages). Internal.
#pragma once

#include <litbake/status.h>

#include <cerrno>
#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#ifdef __linux__
#include <sys/vfs.h>
#endif
#include <unistd.h>

namespace litbake::detail {

// ---- Only regular files are read --------------------------------------
// Every input (mesh, scene) is a regular file: a FIFO or a pipe blocks or
// can be read only once (format sniffing would eat its first bytes), a
// device such as /dev/zero never ends, and a directory has no bytes. The
// check follows symbolic links (a link to a regular file is read). Paths are
// checked with stat() for a clear early message (check_regular_file) and the
// file is opened with O_NONBLOCK and checked again with fstat() on the open
// descriptor (open_regular_file), so a file swapped in between is caught too;
// at most st_size bytes are then read.

// Why a file whose stat is `st` is not a regular file ("is a directory"),
// or "" for a regular file. `fs_type` is statfs's f_type (0 if unknown):
// an anonymous pipe (bash's <(...), a shell's `|` seen as /dev/stdin) lives on
// Linux's pipefs, a named FIFO on a real file system. `target` names what a
// device path resolves to ("/dev/zero"), or is empty.
inline std::string not_regular_reason(const struct stat& st, long fs_type, const std::string& target) {
  constexpr long kPipefsMagic = 0x50495045;  // linux/magic.h PIPEFS_MAGIC
  const std::string named = target.empty() ? std::string() : " (" + target + ")";
  if (S_ISREG(st.st_mode)) return {};
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (S_ISFIFO(st.st_mode)) {
    if (fs_type == kPipefsMagic) return "is a pipe, not a regular file (save it to a file first)";
    return "is a FIFO (named pipe), not a regular file (save its data to a file first)";
  }
  if (S_ISCHR(st.st_mode)) return "is a character device" + named + ", not a regular file";
  if (S_ISBLK(st.st_mode)) return "is a block device" + named + ", not a regular file";
  if (S_ISSOCK(st.st_mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

namespace regular_file_detail {

inline long fs_type_of(const std::string& path, int fd) {
#ifdef __linux__
  struct statfs sf {};
  if ((fd >= 0 ? ::fstatfs(fd, &sf) : ::statfs(path.c_str(), &sf)) == 0) return long(sf.f_type);
#else
  (void)path;
  (void)fd;
#endif
  return 0;
}

// The device a path resolves to, for the message, when the path is not
// already that name (a link "mesh.stl" -> /dev/zero says "(/dev/zero)").
inline std::string device_target(const std::string& path, const struct stat& st) {
  if (!S_ISCHR(st.st_mode) && !S_ISBLK(st.st_mode)) return {};
  char* real = ::realpath(path.c_str(), nullptr);
  if (!real) return {};
  std::string r(real);
  std::free(real);
  return r == path ? std::string() : r;
}

inline Status stat_error(const std::string& path, int err) {
  if (err == ENOENT) {
    struct stat lst {};
    if (::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode))
      return Status::error("no such file (a symbolic link to a missing file)");
    return Status::error("no such file");
  }
  if (err == ENOTDIR) return Status::error("no such file (a part of the path is not a directory)");
  return Status::error(std::string("cannot open file: ") + std::strerror(err));
}

}  // namespace regular_file_detail

// stat(path), following links: success for a regular file, else "no such
// file", "is a directory", "is a pipe, not a regular file (...)", ...
// `size` (if given) receives st_size.
inline Status check_regular_file(const std::string& path, std::size_t* size = nullptr) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return regular_file_detail::stat_error(path, errno);
  if (!S_ISREG(st.st_mode))
    return Status::error(not_regular_reason(st, S_ISFIFO(st.st_mode) ? regular_file_detail::fs_type_of(path, -1) : 0,
                                            regular_file_detail::device_target(path, st)));
  if (size) *size = std::size_t(st.st_size);
  return Status::success();
}

// True if `path` (links followed) is a regular file.
inline bool is_regular_file(const std::string& path) { return check_regular_file(path).ok; }

// Opens `path` for reading, race-free: stat first (a device is never
// opened), then open with O_NONBLOCK (opening a FIFO does not wait for a
// writer) and O_NOCTTY, then fstat on the descriptor. On success `fd` is open
// (the caller closes it) and `size` is st_size; on failure no descriptor is
// left open.
inline Status open_regular_file(const std::string& path, int& fd, std::size_t& size) {
  fd = -1;
  if (Status s = check_regular_file(path); !s) return s;
  const int f = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (f < 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) return regular_file_detail::stat_error(path, err);
    return Status::error(std::string("cannot open file: ") + std::strerror(err));
  }
  struct stat st {};
  if (::fstat(f, &st) != 0) {
    const int err = errno;
    ::close(f);
    return Status::error(std::string("cannot read file: ") + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    const long type = S_ISFIFO(st.st_mode) ? regular_file_detail::fs_type_of(path, f) : 0;
    ::close(f);
    return Status::error(not_regular_reason(st, type, regular_file_detail::device_target(path, st)));
  }
  fd = f;
  size = std::size_t(st.st_size);
  return Status::success();
}
// ---- end: only regular files are read ----------------------------------

// The file's bytes: mapped (MAP_POPULATE faults all pages in at once instead
// of one fault per page while parsing), or read into memory where mapping
// fails. Only regular files are read (open_regular_file, above).
class FileData {
 public:
  FileData() = default;
  FileData(const FileData&) = delete;
  FileData& operator=(const FileData&) = delete;
  ~FileData() {
    if (map_) ::munmap(map_, size_);
  }

  // Maps the first `size` bytes (size > 0) of the regular file open as
  // `fd`, which stays open (the caller closes it): false where mapping
  // fails (then nothing is held).
  inline bool map(int fd, std::size_t size) {
    if (map_ || size == 0) return false;
    int flags = MAP_PRIVATE;
#ifdef MAP_POPULATE
    flags |= MAP_POPULATE;
#endif
    void* m = ::mmap(nullptr, size, PROT_READ, flags, fd, 0);
    if (m == MAP_FAILED) return false;
    map_ = m;
    size_ = size;
    return true;
  }

  // Opens `path` with open_regular_file (regular files only, checked on the
  // open descriptor) and takes its st_size bytes: mapped, or read where
  // mapping fails. Bytes the file gains after the fstat are not read.
  inline Status open(const std::string& path) {
    int fd = -1;
    std::size_t size = 0;
    if (Status s = open_regular_file(path, fd, size); !s) return s;
    if (map(fd, size)) {
      ::close(fd);
      return Status::success();
    }
    buf_.resize(size);
    std::size_t got = 0;
    while (got < size) {
      const ssize_t n = ::read(fd, buf_.data() + got, size - got);
      if (n == 0) break;  // the file shrank since the fstat
      if (n < 0) {
        if (errno == EINTR) continue;
        const int err = errno;
        ::close(fd);
        buf_.clear();
        return Status::error(std::string("cannot read file: ") + std::strerror(err));
      }
      got += std::size_t(n);
    }
    buf_.resize(got);
    ::close(fd);
    return Status::success();
  }

  std::string_view view() const {
    return map_ ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(buf_);
  }

 private:
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string buf_;
};

// White space between tokens: the C locale's isspace (space, \t, \n, \v, \f,
// \r), fixed whatever locale the program runs in. Readers that split lines
// first never see the '\n'.
inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
}

// The whole token as a number of type T (std::from_chars), a leading '+'
// accepted (from_chars rejects it).
template <class T>
bool parse_number(std::string_view token, T& value) {
  const char* b = token.data();
  const char* e = token.data() + token.size();
  if (b < e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, value);
  return ec == std::errc() && p == e;
}

// File text as it may appear in a message: control and non-ASCII bytes as
// '?' (a binary file read as text must not put raw bytes into a message).
inline std::string printable(std::string_view s) {
  std::string r(s);
  for (char& c : r)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return r;
}

// For messages: printable(s), cut to at most `max_chars` characters (a
// longer text keeps max_chars - 3 and ends in "...").
inline std::string shorten(std::string_view s, std::size_t max_chars = 40) {
  if (s.size() <= max_chars) return printable(s);
  return printable(s.substr(0, max_chars - 3)) + "...";
}

// ---- Bytes that text formats do not hold -------------------------------
// A C0 control other than white space, or DEL: NUL padding or binary data
// where text belongs (binary STL data has them: 0.0f is four NUL bytes).
// Bytes from 0x80 on are text (UTF-8, Latin-1).
inline bool is_binary_byte(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (u < 0x20 && !is_space(c)) || u == 0x7f;
}

// The data starts with a UTF-16 byte order mark (FF FE or FE FF): text the
// ASCII readers cannot read byte by byte.
inline bool has_utf16_bom(std::string_view d) {
  return d.substr(0, 2) == "\xFF\xFE" || d.substr(0, 2) == "\xFE\xFF";
}
// ---- end: bytes that text formats do not hold --------------------------

}  // namespace litbake::detail

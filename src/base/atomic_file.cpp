// base/atomic_file.cpp: detail::write_atomically (atomic_file.h), the one way
// litbake writes its output files.
#include "base/atomic_file.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <atomic>
#include <csignal>

#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

namespace litbake::detail {
namespace {

// Temporaries of writes in progress, so that a signal that ends the process
// (remove_temporaries_on_signals) can delete them. Fixed storage: the handler
// may only read it and call unlink(2), which is async-signal-safe; a write
// whose name does not fit, or that finds every slot taken, is not tracked.
struct TemporarySlot {
  enum State : int { kFree, kClaimed, kArmed };  // the handler reads `path` only when armed
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
TemporarySlot g_temporaries[64];

// Claims a slot holding `name` (the mkstemp template: mkstemp fills in the
// slot's own copy, so the name is known from the moment the file exists).
TemporarySlot* track(const std::string& name) {
  if (name.size() >= PATH_MAX) return nullptr;
  for (TemporarySlot& slot : g_temporaries) {
    int expected = TemporarySlot::kFree;
    if (!slot.state.compare_exchange_strong(expected, TemporarySlot::kClaimed, std::memory_order_acquire)) continue;
    std::memcpy(slot.path, name.c_str(), name.size() + 1);
    slot.state.store(TemporarySlot::kArmed, std::memory_order_release);
    return &slot;
  }
  return nullptr;
}

void untrack(TemporarySlot* slot) {
  if (slot) slot->state.store(TemporarySlot::kFree, std::memory_order_release);
}

extern "C" void remove_temporaries_and_reraise(int sig) {
  for (TemporarySlot& slot : g_temporaries)
    if (slot.state.load(std::memory_order_acquire) == TemporarySlot::kArmed) ::unlink(slot.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void* track_temporary(const std::string& path) { return track(path); }
void untrack_temporary(void* handle) { untrack(static_cast<TemporarySlot*>(handle)); }

void remove_temporaries_on_signals() {
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGXFSZ}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;  // ignored or handled: keep
    struct sigaction sa {};
    sa.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
}

namespace {

// Devices and pipes cannot be renamed onto: they are written directly.
Status write_directly(const std::string& path, const std::function<bool(std::FILE*)>& body) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Status::error(std::string("cannot open for writing: ") + std::strerror(errno));
  const bool ok = body(f) && std::fflush(f) == 0 && !std::ferror(f);
  const int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed) return Status::error(std::string("write failed: ") + std::strerror(err ? err : EIO));
  return Status::success();
}

// The temporary's name beside the target: ".NAME.litbake-XXXXXX", with NAME
// cut to its first bytes where the whole would exceed the file system's limit
// on one name (pathconf _PC_NAME_MAX), so that every name the file system
// takes can be written. mkstemp's six random characters keep it unique.
std::string temporary_name(const std::filesystem::path& dir, const std::string& name) {
  constexpr std::string_view kSuffix = ".litbake-XXXXXX";
  std::size_t keep = name.size();
  if (const long max = ::pathconf(dir.c_str(), _PC_NAME_MAX); max > 0)
    keep = std::min(keep, std::size_t(std::max<long>(max - 1 - long(kSuffix.size()), 1)));
  // Appended piecewise: `"." + std::string` trips GCC 12's bogus -Wrestrict.
  std::string temp_name = ".";
  temp_name.append(name, 0, keep);
  temp_name += kSuffix;
  return temp_name;
}

// The temporary beside the target (temporary_name), tracked for the signal
// handlers while it exists (its name lives in the slot, or in `own` when no
// slot is free).
class Temporary {
 public:
  explicit Temporary(const std::filesystem::path& target) {
    dir_ = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    const std::string temp_name = temporary_name(dir_, target.filename().string());
    const std::string tmpl = (dir_ / temp_name).string();
    slot_ = track(tmpl);
    if (slot_) {
      name_ = slot_->path;
    } else {
      own_.reset(new char[tmpl.size() + 1]);
      std::memcpy(own_.get(), tmpl.c_str(), tmpl.size() + 1);
      name_ = own_.get();
    }
  }
  ~Temporary() { untrack(slot_); }
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;

  // Creates the file (with the permissions a new file usually gets: mkstemp
  // makes 0600 files) and opens it with a large buffer.
  Status open(std::FILE*& f) {
    const int fd = ::mkstemp(name_);
    if (fd < 0)
      return Status::error(std::string("cannot create a file in ") + dir_.string() + ": " + std::strerror(errno));
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
    f = ::fdopen(fd, "wb");
    if (!f) {
      const int err = errno;
      ::close(fd);
      ::unlink(name_);
      return Status::error(std::string("cannot write: ") + std::strerror(err));
    }
    static thread_local std::unique_ptr<char[]> buffer(new char[1 << 20]);
    std::setvbuf(f, buffer.get(), _IOFBF, 1 << 20);
    return Status::success();
  }

  // Writes `body`, then makes sure every byte reached the disk (fflush,
  // fsync, fclose) and renames the file onto `path`; removes it on failure,
  // and where body throws (std::bad_alloc, say) before the exception goes on.
  Status finish(std::FILE* f, const std::function<bool(std::FILE*)>& body, const std::string& path) {
    errno = 0;
    bool ok = false;
    try {
      ok = body(f);
    } catch (...) {
      std::fclose(f);
      ::unlink(name_);
      throw;
    }
    ok = ok && std::fflush(f) == 0 && !std::ferror(f);
    ok = ok && ::fsync(::fileno(f)) == 0;
    int err = errno;
    if (std::fclose(f) != 0) {
      if (ok) err = errno;
      ok = false;
    }
    if (!ok) {
      ::unlink(name_);
      return Status::error(std::string("write failed: ") + std::strerror(err ? err : EIO));
    }
    if (::rename(name_, path.c_str()) != 0) {
      err = errno;
      ::unlink(name_);
      return Status::error(std::string("cannot rename the finished file into place: ") + std::strerror(err));
    }
    return Status::success();
  }

 private:
  std::filesystem::path dir_;
  TemporarySlot* slot_ = nullptr;
  std::unique_ptr<char[]> own_;
  char* name_ = nullptr;
};

}  // namespace

Status write_atomically(const std::string& path, const std::function<bool(std::FILE*)>& body) {
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) return Status::error("is a directory");
  if (exists && !S_ISREG(st.st_mode)) return write_directly(path, body);
  Temporary temporary{std::filesystem::path(path)};
  std::FILE* f = nullptr;
  if (Status s = temporary.open(f); !s) return s;
  return temporary.finish(f, body, path);
}

}  // namespace litbake::detail

// base/file_identity.h: the one rule of "the same file", by which no output
// replaces a file the run reads and no two outputs share a file
// (docs/robustness.md): bake_file (src/bake/bake.cpp) and the CLI's check
// before any work (src/cli/outputs.cpp) both compare with it. Internal,
// header-only (the CLI uses it too).
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include <sys/stat.h>

namespace litbake::detail {

// What a path names: the file's device and inode where it exists (stat
// follows symbolic links, so a link to a file, or a hard link, is that
// file), else its absolute path with every existing part resolved (for an
// output that does not exist yet).
struct FileIdentity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string resolved;
  bool is_directory = false;
};

inline FileIdentity file_identity(const std::string& path) {
  FileIdentity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.is_directory = S_ISDIR(st.st_mode);
  }
  std::error_code ec;
  const std::filesystem::path resolved = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  id.resolved = ec ? path : resolved.lexically_normal().string();
  return id;
}

// Two existing paths are the same file when device and inode agree; a path
// that does not exist is the same as another with the same resolved path.
inline bool same_file(const FileIdentity& a, const FileIdentity& b) {
  if (a.exists && b.exists) return a.dev == b.dev && a.ino == b.ino;
  return a.resolved == b.resolved;
}

inline bool same_file(const std::string& a, const std::string& b) { return same_file(file_identity(a), file_identity(b)); }

}  // namespace litbake::detail

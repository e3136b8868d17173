// cli/outputs.cpp: check_outputs and OutputRestorePoint (outputs.h).
#include "outputs.h"

#include <cerrno>
#include <filesystem>
#include <optional>

#include <sys/stat.h>
#include <unistd.h>

namespace litbake::cli {
namespace {

namespace fs = std::filesystem;

// What a path names: the file's device and inode where it exists (following
// symlinks), else its absolute path with every existing part resolved.
struct Identity {
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string resolved;
  bool is_directory = false;
};

Identity identify(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.is_directory = S_ISDIR(st.st_mode);
  }
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(fs::absolute(path, ec), ec);
  id.resolved = ec ? path : resolved.lexically_normal().string();
  return id;
}

bool same_file(const Identity& a, const Identity& b) {
  if (a.exists && b.exists) return a.dev == b.dev && a.ino == b.ino;
  return a.resolved == b.resolved;
}

std::optional<long> name_max(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (n <= 0) return std::nullopt;
  return n;
}

}  // namespace

OutputProblem check_outputs(const std::vector<std::string>& inputs, const std::vector<NamedPath>& outputs,
                            bool force) {
  std::vector<Identity> in;
  in.reserve(inputs.size());
  for (const std::string& p : inputs) in.push_back(identify(p));
  std::vector<Identity> out;
  for (const NamedPath& o : outputs) {
    const Identity id = identify(o.path);
    if (id.is_directory) return {o.path, o.option + ": is a directory, not a file"};
    std::error_code ec;
    const fs::path parent = fs::path(o.path).parent_path();
    if (!o.folder_made_by_command && !parent.empty() && !fs::is_directory(parent, ec))
      return {o.path, o.option + ": cannot create a file in " + parent.string() +
                          (fs::exists(parent, ec) ? ": not a directory" : ": no such directory")};
    const std::string name = fs::path(o.path).filename().string();
    if (const std::optional<long> max = name_max(o.path); max && name.size() > std::size_t(*max))
      return {o.path, o.option + ": file name too long (" + std::to_string(name.size()) + " bytes; at most " +
                          std::to_string(*max) + ")"};
    for (std::size_t i = 0; i < in.size(); ++i)
      if (!force && same_file(id, in[i]))
        return {o.path, o.option + ": refusing to overwrite the input file " + inputs[i] + " (use --force)"};
    for (std::size_t j = 0; j < out.size(); ++j)
      if (same_file(id, out[j]))
        return {o.path, o.option + ": the same file as " + outputs[j].option + " " + outputs[j].path +
                            " (two outputs cannot share a file)"};
    out.push_back(id);
  }
  return {};
}

OutputRestorePoint::OutputRestorePoint(const std::string& path) : path_(path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;  // new output: removing it restores the state
  existed_ = true;
  if (!S_ISREG(st.st_mode)) return;             // a device, a pipe or a link: written in place, nothing to keep
  for (int attempt = 0; attempt < 100 && backup_.empty(); ++attempt) {
    const std::string candidate = sibling(".litbake-old-" + std::to_string(::getpid()) + "-" + std::to_string(attempt));
    if (::link(path.c_str(), candidate.c_str()) == 0) backup_ = candidate;
    else if (errno != EEXIST) break;
  }
  if (!backup_.empty()) guard_ = std::make_unique<RemoveOnSignal>(backup_);
}

OutputRestorePoint::~OutputRestorePoint() {
  if (!backup_.empty()) ::unlink(backup_.c_str());
}

void OutputRestorePoint::restore() {
  if (!existed_) ::unlink(path_.c_str());
  else if (!backup_.empty() && ::rename(backup_.c_str(), path_.c_str()) == 0) backup_.clear();
}

std::string OutputRestorePoint::sibling(const std::string& suffix) const {
  const std::size_t slash = path_.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  return dir + "." + name + suffix;
}

}  // namespace litbake::cli

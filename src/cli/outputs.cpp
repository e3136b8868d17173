// cli/outputs.cpp: check_outputs and OutputRestorePoint (outputs.h).
#include "outputs.h"

#include "base/file_identity.h"

#include <litbake/generate.h>

#include <cerrno>
#include <filesystem>
#include <optional>

#include <sys/stat.h>
#include <unistd.h>

namespace litbake::cli {
namespace {

namespace fs = std::filesystem;
using detail::FileIdentity;
using detail::file_identity;
using detail::same_file;

std::optional<long> name_max(const std::string& path) {
  fs::path dir = fs::path(path).parent_path();
  if (dir.empty()) dir = ".";
  const long n = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  if (n <= 0) return std::nullopt;
  return n;
}

// Why `o` cannot be written before any work: a directory, a folder that is
// missing or no folder, a name too long; "" when it can.
std::string unwritable(const NamedPath& o, const FileIdentity& id) {
  if (id.is_directory) return o.option + ": is a directory, not a file";
  std::error_code ec;
  const fs::path parent = fs::path(o.path).parent_path();
  if (!o.folder_made_by_command && !parent.empty() && !fs::is_directory(parent, ec))
    return o.option + ": cannot create a file in " + parent.string() +
           (fs::exists(parent, ec) ? ": not a directory" : ": no such directory");
  const std::string name = fs::path(o.path).filename().string();
  if (const std::optional<long> max = name_max(o.path); max && name.size() > std::size_t(*max))
    return o.option + ": file name too long (" + std::to_string(name.size()) + " bytes; at most " +
           std::to_string(*max) + ")";
  return "";
}

}  // namespace

std::vector<ReadPath> files_run_reads(const std::vector<std::string>& meshes, const std::vector<std::string>& others,
                                      const LoadLimits& limits) {
  std::vector<ReadPath> read;
  for (const std::string& m : meshes) {
    if (is_generated_spec(m)) continue;
    const std::vector<std::string> files = files_read(m, limits);
    read.push_back({m, ""});
    for (std::size_t i = 1; i < files.size(); ++i) read.push_back({files[i], m});
  }
  for (const std::string& o : others) read.push_back({o, ""});
  return read;
}

void add_mesh_output(std::vector<NamedPath>& outputs, const std::string& path, const std::string& option,
                     bool folder_made_by_command) {
  for (const std::string& f : written_files(path)) outputs.push_back({f, option, folder_made_by_command});
}

OutputProblem check_outputs(const std::vector<ReadPath>& inputs, const std::vector<NamedPath>& outputs, bool force) {
  std::vector<FileIdentity> in;
  in.reserve(inputs.size());
  for (const ReadPath& p : inputs) in.push_back(file_identity(p.path));
  std::vector<FileIdentity> out;
  for (const NamedPath& o : outputs) {
    const FileIdentity id = file_identity(o.path);
    if (std::string why = unwritable(o, id); !why.empty()) return {o.path, why};
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (force || !same_file(id, in[i])) continue;
      const ReadPath& r = inputs[i];
      return {o.path, o.option + ": refusing to overwrite " +
                          (r.read_by.empty() ? "the input file " + r.path : "a file that the input " + r.read_by + " reads") +
                          " (use --force)"};
    }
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

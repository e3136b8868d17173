// cli/outputs.h: the one rule every file the program writes follows.
//
// Before any work starts, a command lists the files it reads (the meshes,
// every side file their loads read: files_read in mesh.h; the scene) and the
// files it will write (each mesh output with the files its writer writes
// beside it: written_files in export.h; --stats; pictures; a report's
// files); check_outputs refuses the run when
//   - an output is one of the files read (the same file by the rule of
//     base/file_identity.h: device and inode, so a symlink or a hard link to
//     an input counts), unless `force` (`--force`) allows overwriting it, or
//   - two outputs are the same file (never allowed: one would replace the
//     other), or
//   - an output path is a directory or its name is longer than the file
//     system allows (the atomic writer's temporary fits any name that fits).
// Paths that do not exist yet are compared by their resolved absolute path.
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>

#include <memory>
#include <string>
#include <vector>

namespace litbake::cli {

struct OutputProblem {
  std::string path;    // the output the problem is about ("" when none)
  std::string reason;  // one line
  explicit operator bool() const { return !reason.empty(); }
};

struct NamedPath {
  std::string path;
  std::string option;  // how the user gave it, for messages: "-o", "--stats"
  bool folder_made_by_command = false;  // its folder is created by the command (a compare report)
};

// A file the run reads: given on the command line (`read_by` empty), or a
// side file that the load of the input `read_by` reads.
struct ReadPath {
  std::string path;
  std::string read_by;
};

// Every file the run reads: each mesh input with the side files its load
// reads (gen: inputs read none), then `others` (a --scene).
std::vector<ReadPath> files_run_reads(const std::vector<std::string>& meshes, const std::vector<std::string>& others,
                                      const LoadLimits& limits);

// `path`, written as option `option`, with the files its format's writer
// writes beside it (written_files), appended to `outputs`.
void add_mesh_output(std::vector<NamedPath>& outputs, const std::string& path, const std::string& option,
                     bool folder_made_by_command = false);

OutputProblem check_outputs(const std::vector<ReadPath>& inputs, const std::vector<NamedPath>& outputs, bool force);

// What a failed run leaves: nothing it changed (docs/robustness.md). The
// mesh is written first (atomically, by bake_file), then --stats; if the
// stats cannot be written, the mesh output is put back as it was: removed if
// it is new, or its old content restored from a hard link made before the
// bake (`.NAME.litbake-old-XXXXXX` beside it, deleted when the run ends and
// by the signal handlers while it exists).
class OutputRestorePoint {
 public:
  explicit OutputRestorePoint(const std::string& path);
  ~OutputRestorePoint();
  OutputRestorePoint(const OutputRestorePoint&) = delete;
  OutputRestorePoint& operator=(const OutputRestorePoint&) = delete;

  // Puts the output back as it was before the run.
  void restore();

 private:
  std::string sibling(const std::string& suffix) const;
  std::string path_, backup_;
  bool existed_ = false;
  std::unique_ptr<RemoveOnSignal> guard_;
};

}  // namespace litbake::cli

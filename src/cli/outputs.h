// cli/outputs.h: the one rule every file the program writes follows.
//
// Before any work starts, a command lists the files it reads and the files it
// will write; check_outputs refuses the run when
//   - an output is one of the inputs (the same file, found by device and
//     inode, so a symlink or a hard link to an input counts), unless `force`
//     (`--force`) allows overwriting the input, or
//   - two outputs are the same file (never allowed: one would replace the
//     other), or
//   - an output path is a directory or its name is longer than the file
//     system allows (the atomic writer's temporary fits any name that fits).
// Paths that do not exist yet are compared by their resolved absolute path.
#pragma once

#include <litbake/export.h>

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

OutputProblem check_outputs(const std::vector<std::string>& inputs, const std::vector<NamedPath>& outputs,
                            bool force);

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

// base/path_ext.h: a path's extension in lower case, the one rule by which
// every reader, writer and the CLI pick a format from a name ("M.PLY" is
// PLY). Internal.
#pragma once

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>

namespace litbake::detail {

// ".ply" for "dir/M.PLY"; "" without an extension.
inline std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace litbake::detail

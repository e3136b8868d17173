// base/side_file.cpp: the side-file rule (side_file.h).
#include "base/side_file.h"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

namespace litbake::detail {
namespace {

constexpr const char* kNotRelative =
    "is not a relative path (litbake reads side files only by relative paths, from the mesh file's folder)";
constexpr const char* kOutside =
    "is outside the mesh file's folder (litbake reads side files from that folder and below; "
    "--read-outside-folder allows relative paths outside it)";
constexpr const char* kLinkOutside =
    "leads outside the mesh file's folder through a symbolic link (litbake reads side files from that folder "
    "and below; --read-outside-folder allows it)";

// realpath(3) as a string; "" where it fails (a missing file, say).
std::string real_path(const std::string& path) {
  const std::unique_ptr<char, decltype(&std::free)> r(::realpath(path.c_str(), nullptr), &std::free);
  return r ? std::string(r.get()) : std::string();
}

// True if `name`, a relative path, climbs out of its folder as written:
// its lexically normal form starts with "..".
bool climbs_out(std::string_view name) {
  const std::filesystem::path normal = std::filesystem::path(std::string(name)).lexically_normal();
  return !normal.empty() && *normal.begin() == "..";
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 3986 2.1 percent-decoding: "" and `out` set, or why not.
std::string percent_decode(std::string_view uri, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      out += uri[i];
      continue;
    }
    const int hi = i + 2 < uri.size() ? hex_value(uri[i + 1]) : -1, lo = i + 2 < uri.size() ? hex_value(uri[i + 2]) : -1;
    if (hi < 0 || lo < 0) return "malformed percent-encoding";
    const char c = char(hi * 16 + lo);
    if (c == '/') return "has a '/' percent-encoded as %2F, which no file name holds";
    out += c;
    i += 2;
  }
  return "";
}

}  // namespace

bool has_uri_scheme(std::string_view uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (char c : uri) {
    if (c == ':') return true;
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.') return false;
  }
  return false;
}

std::string side_file_path(const std::string& mesh_path, std::string_view name, bool outside, std::string& file) {
  file.clear();
  if (name.empty()) return "is empty";
  if (name.find('\0') != std::string_view::npos) return "names a file with a NUL byte";
  if (name.front() == '/') return kNotRelative;
  const std::string dir = std::filesystem::path(mesh_path).parent_path().string();
  const std::string joined = dir.empty() ? std::string(name) : dir + "/" + std::string(name);
  if (outside) {
    file = joined;
    return "";
  }
  if (climbs_out(name)) return kOutside;
  // Every link followed: the file must still be in the folder (or be the
  // folder itself, which the reader then refuses as a directory). A file
  // that does not resolve (missing) is left to the reader's open to name.
  const std::string real = real_path(joined);
  if (real.empty()) {
    file = joined;
    return "";
  }
  const std::string real_dir = real_path(dir.empty() ? "." : dir);
  const std::string prefix = real_dir == "/" ? real_dir : real_dir + "/";
  if (real_dir.empty() || (real != real_dir && real.compare(0, prefix.size(), prefix) != 0)) return kLinkOutside;
  file = real;
  return "";
}

std::string side_file_uri(const std::string& mesh_path, std::string_view uri, bool outside, std::string& file) {
  file.clear();
  if (uri.empty()) return "is empty";
  if (has_uri_scheme(uri)) return kNotRelative;
  std::string name;
  if (std::string why = percent_decode(uri, name); !why.empty()) return why;
  return side_file_path(mesh_path, name, outside, file);
}

}  // namespace litbake::detail

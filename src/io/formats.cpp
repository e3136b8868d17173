// io/load_mesh.cpp: load_mesh (the format from the extension or the content,
// then the format's reader) and validate_mesh, the check every reader ends
// with.
#include <litbake/mesh.h>

#include "base/path_ext.h"
#include "base/file_data.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <new>
#include <string>
#include <string_view>

#include <unistd.h>

namespace litbake {

MeshFormat format_from_path(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".stl") return MeshFormat::stl;
  if (ext == ".gltf") return MeshFormat::gltf;
  if (ext == ".glb") return MeshFormat::glb;
  return MeshFormat::unknown;
}

namespace {

// Content sniffing for files with an unknown extension: the first bytes of
// the open file, after a UTF-8 byte order mark. pread on a regular file
// (pipes are refused before), so the reader still gets every byte. "solid"
// is matched as the STL reader reads it: in any case, after blanks.
MeshFormat sniff(int fd) {
  char buf[64] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
  std::string_view head(buf, n > 0 ? std::size_t(n) : 0);
  if (head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);
  if (head.substr(0, 3) == "ply") return MeshFormat::ply;
  const std::size_t word = head.find_first_not_of(" \t\r\n");
  if (word != std::string_view::npos && head.size() - word >= 5) {
    std::string w(head.substr(word, 5));
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (w == "solid") return MeshFormat::stl;
  }
  if (head.substr(0, 8).find("OFF") != std::string_view::npos) return MeshFormat::off;
  return MeshFormat::unknown;
}

}  // namespace

Status load_mesh(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = Mesh{};
  // Only regular files (file_data.h): a directory, FIFO, pipe or device is
  // refused here with its reason, before any byte is read; the reader opens
  // the file again and checks once more on its descriptor.
  int fd = -1;
  std::size_t size = 0;
  if (Status s = detail::open_regular_file(path, fd, size); !s) return s;
  MeshFormat f = format_from_path(path);
  if (f == MeshFormat::unknown && size > 0) f = sniff(fd);
  ::close(fd);
  if (size == 0) return Status::error("empty file");
  Status s;
  try {
    switch (f) {
      case MeshFormat::obj: s = load_obj(path, out, warnings, limits); break;
      case MeshFormat::ply: s = load_ply(path, out, warnings, limits); break;
      case MeshFormat::off: s = load_off(path, out, warnings, limits); break;
      case MeshFormat::stl: s = load_stl(path, out, warnings, limits); break;
      case MeshFormat::gltf:
      case MeshFormat::glb: s = load_gltf(path, out, warnings, limits); break;
      case MeshFormat::unknown:
        return Status::error("unknown mesh format (expected .obj, .ply, .off, .stl, .gltf or .glb)");
    }
  } catch (const std::bad_alloc&) {
    s = Status::error("out of memory while loading");
  } catch (const std::exception& e) {
    s = Status::error(std::string("cannot load: ") + e.what());
  }
  if (!s) {
    out = Mesh{};
    return s;
  }
  if (out.triangle_count() == 0) {
    out = Mesh{};
    return Status::error("no faces to bake (the file has no polygons)");
  }
  return Status::success();
}

Status validate_mesh(const Mesh& m) {
  if (m.positions.size() % 3 != 0) return Status::error("internal: positions not a multiple of 3");
  const std::size_t nv = m.vertex_count();
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    if (!std::isfinite(m.positions[i]))
      return Status::error("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    if (m.triangles[i] >= nv)
      return Status::error("face " + std::to_string(i / 3) + " uses vertex index " + std::to_string(m.triangles[i]) +
                           ", but there are " + std::to_string(nv) + " vertices");
  if (!m.colors.empty() && m.colors.size() != 4 * nv) return Status::error("internal: colour count mismatch");
  if (!m.corner_normals.empty()) {
    if (m.corner_normals.size() != m.triangles.size()) return Status::error("internal: corner normal count mismatch");
    for (std::uint32_t n : m.corner_normals)
      if (n != kNoNormal && std::size_t(n) * 3 >= m.normals.size()) return Status::error("normal index out of range");
  } else if (!m.normals.empty() && m.normals.size() != 3 * nv) {
    return Status::error("internal: normal count mismatch");
  }
  if (!m.triangle_material.empty() && m.triangle_material.size() != m.triangle_count())
    return Status::error("internal: material count mismatch");
  return Status::success();
}

}  // namespace litbake

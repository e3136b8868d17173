// io/formats.cpp: the format table (litbake/formats.h) with each format's
// reader and writer, and what goes through it: load_mesh (the format from
// the extension, else from the content), write_mesh, and validate_mesh, the
// check every reader ends with.
//
// Adding a format: its reader (io/<name>_read.cpp) and writer
// (io/<name>_write.cpp), declared below, and its row in kRows; a reader that
// opens side files (base/side_file.h) lists them for files_read, a writer
// that writes files beside its output lists them for written_files. Nothing
// else names formats: io/CMakeLists.txt builds every io/*.cpp, and the
// messages, the CLI's help and the idle-option warnings come from the table.
#include <litbake/formats.h>

#include <litbake/export.h>
#include <litbake/gltf.h>
#include <litbake/mesh.h>

#include "base/file_data.h"
#include "base/path_ext.h"
#include "io/assets.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <memory>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include <unistd.h>

namespace litbake {
namespace detail {

// The readers and writers without a public declaration of their own.
Status load_om(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits);  // om_read.cpp
Status write_om(const std::string& path, const BakedMesh& mesh, const WriteOptions& options);     // om_write.cpp
// The side files a load of `path` would read, found by the side-file rule
// without reading them or the mesh's data (obj_read.cpp, gltf_read.cpp).
Status obj_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files);
Status gltf_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files);
// The files a writer writes beside its output for `mesh` (null: none known
// by the name alone): an OBJ's material library (obj_write.cpp), a .gltf's
// image copies (gltf_asset_write.cpp).
void written_library(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files);
void copied_images(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files);
// The writers' texture rules (TextureRule): obj_write.cpp, gltf_write.cpp.
std::string obj_texture_rule(const BakedMesh& mesh, std::size_t material);
std::string gltf_texture_rule(const BakedMesh& mesh, std::size_t material);
// The readers' assets after a refinement (RefinedAsset, refined_asset):
// obj_write.cpp, ply_write.cpp, gltf_asset_write.cpp.
std::shared_ptr<const SourceAsset> refined_obj_asset(const SourceAsset& asset, const Refinement& refinement);
std::shared_ptr<const SourceAsset> refined_gltf_asset(const SourceAsset& asset, const Refinement& refinement);
// The readers' assets' parts (AssetParts, asset_parts): obj_write.cpp, gltf_asset_write.cpp.
std::vector<PartStart> obj_parts(const BakedMesh& mesh);
std::vector<PartStart> gltf_parts(const BakedMesh& mesh);
std::shared_ptr<const SourceAsset> refined_ply_asset(const SourceAsset& asset, const Refinement& refinement);

}  // namespace detail

namespace {

using Reader = Status (*)(const std::string&, Mesh&, Warnings&, const LoadLimits&);
using Writer = Status (*)(const std::string&, const BakedMesh&, const WriteOptions&);
// The side files a reader opens for a mesh file (files_read).
using SideReads = Status (*)(const std::string&, const LoadLimits&, std::vector<std::string>&);
// The files a writer writes beside its output (written_files); the mesh is
// null where only the output's name is known.
using SideWrites = void (*)(const std::string&, const BakedMesh*, std::vector<std::string>&);
// Why the writer does not write a material's diffuse texture with
// TextureMode::keep, as words after "<format> output " ("keeps PNG and JPEG
// images only"); "" where it writes it (texture_not_written).
using TextureRule = std::string (*)(const BakedMesh&, std::size_t);
// The asset the reader made, for a refinement of its mesh (refined_asset, io/assets.h).
using RefinedAsset = std::shared_ptr<const SourceAsset> (*)(const SourceAsset&, const detail::Refinement&);
// The parts of a baked mesh with the reader's asset (asset_parts, io/assets.h).
using AssetParts = std::vector<detail::PartStart> (*)(const BakedMesh&);

Status write_gltf_text(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  return write_gltf(path, mesh, options, false);
}
Status write_glb(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  return write_gltf(path, mesh, options, true);
}

bool starts_with_ply(std::string_view head) { return head.substr(0, 3) == "ply"; }

// "solid" as the STL reader reads it: in any case, after blanks.
bool starts_with_solid(std::string_view head) {
  const std::size_t word = head.find_first_not_of(" \t\r\n");
  if (word == std::string_view::npos || head.size() - word < 5) return false;
  std::string w(head.substr(word, 5));
  std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return w == "solid";
}

bool has_off_keyword(std::string_view head) { return head.substr(0, 8).find("OFF") != std::string_view::npos; }

// glTF 2.0 spec, "Binary glTF Layout": the magic 0x46546C67, "glTF".
bool starts_with_gltf_magic(std::string_view head) { return head.substr(0, 4) == "glTF"; }

// OpenMesh's .om header: "OM", then the mesh kind (OMFormat.hh, Header).
bool starts_with_om(std::string_view head) {
  return head.size() >= 3 && head.substr(0, 2) == "OM" && (head[2] == 'T' || head[2] == 'Q' || head[2] == 'P');
}

constexpr std::string_view kObj[] = {".obj"}, kPly[] = {".ply"}, kOff[] = {".off"}, kStl[] = {".stl"},
                           kGltf[] = {".gltf"}, kGlb[] = {".glb"}, kOm[] = {".om"};

// A row of the table: what formats.h shows, and the functions behind it.
struct Row {
  std::string_view id;
  std::string_view name;
  std::span<const std::string_view> extensions;
  bool (*matches_content)(std::string_view);
  std::string_view content_rule;
  FormatCarries carries;  // colors, alpha, float_colors, ao, normals, texcoords, hierarchy, materials
  Reader read;
  Writer write;
  SideReads side_reads = nullptr;    // null: the reader opens the mesh file alone
  SideWrites side_writes = nullptr;  // null: the writer writes its output alone
  TextureRule texture_rule = nullptr;  // null: the writer writes no texture
  RefinedAsset refined_asset = nullptr;  // null: the reader's asset cannot follow a refinement
  AssetParts parts = nullptr;            // null: the reader's asset names no parts
};

const Row kRows[] = {
    {"obj", "OBJ", kObj, nullptr, "", {true, false, false, false, true, true, false, true}, load_obj,
     write_obj, detail::obj_side_files, detail::written_library, detail::obj_texture_rule, detail::refined_obj_asset,
     detail::obj_parts},
    {"ply", "PLY", kPly, starts_with_ply, "starts with \"ply\"",
     {true, true, true, true, true, true, false, false}, load_ply, write_ply, nullptr, nullptr, nullptr,
     detail::refined_ply_asset},
    {"off", "OFF", kOff, has_off_keyword, "\"OFF\" among the first 8 bytes",
     {true, true, true, false, true, false, false, false}, load_off, nullptr},
    {"stl", "STL", kStl, starts_with_solid, "the first word is \"solid\", in any case",
     {false, false, false, false, false, false, false, false}, load_stl, nullptr},
    {"gltf", "glTF", kGltf, nullptr, "", {true, true, true, true, true, true, true, true}, load_gltf,
     write_gltf_text, detail::gltf_side_files, detail::copied_images, detail::gltf_texture_rule,
     detail::refined_gltf_asset, detail::gltf_parts},
    {"glb", "GLB", kGlb, starts_with_gltf_magic, "starts with \"glTF\"",
     {true, true, true, true, true, true, true, true}, load_gltf, write_glb, detail::gltf_side_files, nullptr,
     detail::gltf_texture_rule, detail::refined_gltf_asset, detail::gltf_parts},
    {"om", ".om", kOm, starts_with_om, "starts with \"OM\" and T, Q or P",
     {true, false, false, false, true, false, false, false}, detail::load_om, detail::write_om},
};

const std::array<FormatInfo, std::size(kRows)>& infos() {
  static const std::array<FormatInfo, std::size(kRows)> table = [] {
    std::array<FormatInfo, std::size(kRows)> t{};
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Row& r = kRows[i];
      t[i] = FormatInfo{r.id, r.name, r.extensions, r.read != nullptr, r.write != nullptr, r.matches_content,
                        r.content_rule, r.carries};
    }
    return t;
  }();
  return table;
}

const Row* row_of(const FormatInfo& info) { return &kRows[&info - infos().data()]; }

// The first 64 bytes of the open regular file, after a UTF-8 byte order
// mark: pread, so the reader still gets every byte.
const FormatInfo* sniff(int fd) {
  char buf[64] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf, 0);
  std::string_view head(buf, n > 0 ? std::size_t(n) : 0);
  if (head.substr(0, 3) == "\xEF\xBB\xBF") head.remove_prefix(3);
  return format_for_content(head);
}

// The reader's load, with load_mesh's contract: `out` empty on failure,
// exceptions as messages, no mesh without faces.
Status run_reader(Reader read, const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  Status s;
  try {
    s = read(path, out, warnings, limits);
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

// Opens `path` (regular files only, refused here with the reason before any
// byte is read; the reader opens it again and checks once more), and picks
// the format: `format`, else the extension's, else the content's.
Status pick_format(const std::string& path, std::string_view format, const Row*& row) {
  int fd = -1;
  std::size_t size = 0;
  if (Status s = detail::open_regular_file(path, fd, size); !s) return s;
  const FormatInfo* info = !format.empty() ? format_named(format) : format_for_path(path);
  if (!info && size > 0) info = sniff(fd);
  ::close(fd);
  if (size == 0) return Status::error("empty file");
  row = info ? row_of(*info) : nullptr;
  if (!row || !row->read) return Status::error(unknown_format_message(FormatUse::read));
  return Status::success();
}

std::string join(const std::vector<std::string_view>& words, std::string_view last) {
  std::string s;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i + 1 == words.size() && i > 0) {
      s += ' ';
      s += last;
      s += ' ';
    } else if (i > 0) {
      s += ", ";
    }
    s += words[i];
  }
  return s;
}

}  // namespace

std::span<const FormatInfo> mesh_formats() { return infos(); }

const FormatInfo* format_named(std::string_view id) {
  for (const FormatInfo& f : infos())
    if (f.id == id) return &f;
  return nullptr;
}

const FormatInfo* format_for_path(const std::string& path) {
  const std::string ext = detail::lower_extension(path);
  for (const FormatInfo& f : infos())
    if (std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end()) return &f;
  return nullptr;
}

const FormatInfo* format_for_content(std::string_view head) {
  for (const FormatInfo& f : infos())
    if (f.matches_content && f.matches_content(head)) return &f;
  return nullptr;
}

std::string format_list(const std::function<bool(const FormatInfo&)>& keep, FormatWord word, std::string_view last) {
  std::vector<std::string_view> words;
  for (const FormatInfo& f : infos()) {
    if (!keep(f)) continue;
    if (word == FormatWord::name) words.push_back(f.name);
    else words.insert(words.end(), f.extensions.begin(), f.extensions.end());
  }
  return join(words, last);
}

std::string format_extensions(FormatUse use) {
  return format_list([use](const FormatInfo& f) { return use == FormatUse::read ? f.read : f.write; },
                     FormatWord::extension);
}

std::string unknown_format_message(FormatUse use) {
  return std::string(use == FormatUse::read ? "unknown mesh format" : "unknown output format") + " (expected " +
         format_extensions(use) + ")";
}

Status load_mesh(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return load_mesh_as(path, "", out, warnings, limits);
}

Status load_mesh_as(const std::string& path, std::string_view format, Mesh& out, Warnings& warnings,
                    const LoadLimits& limits) {
  out = Mesh{};
  const Row* row = nullptr;
  if (Status s = pick_format(path, format, row); !s) return s;
  return run_reader(row->read, path, out, warnings, limits);
}

std::vector<std::string> files_read(const std::string& path, const LoadLimits& limits) {
  std::vector<std::string> files = {path};
  const Row* row = nullptr;
  if (!pick_format(path, "", row)) return files;
  // A file the reader will refuse lists itself alone: its load says why.
  std::vector<std::string> side;
  if (row->side_reads && row->side_reads(path, limits, side)) files.insert(files.end(), side.begin(), side.end());
  return files;
}

std::vector<std::string> written_files(const std::string& path, const BakedMesh* mesh) {
  std::vector<std::string> files = {path};
  const FormatInfo* f = format_for_path(path);
  const Row* row = f ? row_of(*f) : nullptr;
  if (row && row->side_writes) row->side_writes(path, mesh, files);
  return files;
}

std::string texture_not_written(const std::string& path, const BakedMesh& mesh, std::size_t material,
                                const WriteOptions& options) {
  if (options.texture == TextureMode::ignore) return "--texture ignore";
  if (options.texture == TextureMode::bake) return "--texture bake multiplies it into the vertex colours";
  const FormatInfo* f = format_for_path(path);
  const Row* row = f ? row_of(*f) : nullptr;
  const std::string name(f ? f->name : "this");
  if (!row || !row->texture_rule) return name + " output has none";
  const std::string why = row->texture_rule(mesh, material);
  return why.empty() ? why : name + " output " + why;
}

namespace detail {

std::shared_ptr<const SourceAsset> refined_asset(const SourceAsset& asset, const Refinement& refinement) {
  const FormatInfo* f = format_named(asset.format);
  const Row* row = f ? row_of(*f) : nullptr;
  return row && row->refined_asset ? row->refined_asset(asset, refinement) : nullptr;
}

std::vector<PartStart> asset_parts(const BakedMesh& mesh) {
  const FormatInfo* f = mesh.asset ? format_named(mesh.asset->format) : nullptr;
  const Row* row = f ? row_of(*f) : nullptr;
  return row && row->parts ? row->parts(mesh) : std::vector<PartStart>{};
}

}  // namespace detail

Status write_mesh(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  const FormatInfo* f = format_for_path(path);
  const Row* row = f ? row_of(*f) : nullptr;
  if (!row || !row->write) return Status::error(unknown_format_message(FormatUse::write));
  return row->write(path, mesh, options);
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

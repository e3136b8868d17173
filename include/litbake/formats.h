// litbake/formats.h: the mesh formats litbake reads and writes, one table.
//
// A row per format says its name, its file extensions, whether litbake reads
// and writes it, how load_mesh recognizes it by content (for a file whose
// extension names no format), and what a file of it carries. Everything that
// picks a format or lists formats goes through this table: load_mesh and
// write_mesh (mesh.h, export.h), the "unknown ... format (expected ...)"
// messages, the CLI's help, and the options that a format cannot hold
// (idle_options, options.h). docs/pipeline.md ("Formats") shows the table.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// What a file of the format holds, as litbake uses it: for a format litbake
// writes, what its writer writes (and its reader reads back); for a format it
// only reads, what its reader reads.
struct FormatCarries {
  bool colors = false;        // per-vertex colours
  bool alpha = false;         // an alpha channel with the colours
  bool float_colors = false;  // colours beyond 8 bits (BakeOptions::write.colors = float32)
  bool ao = false;            // the AO factor as a vertex attribute (BakeOptions::write_ao)
  bool normals = false;       // vertex normals (WriteOptions::normals)
  bool texcoords = false;     // texture coordinates kept from input to output
  bool hierarchy = false;     // a node hierarchy kept from input to output
  bool materials = false;     // materials written with the mesh (the OBJ and glTF readers read materials for the bake)
};

struct FormatInfo {
  std::string_view id;                        // the format's short name: "obj", "ply", ..., "om" (format_named)
  std::string_view name;                      // the word messages use: "PLY", "glTF", ".om" (OpenMesh's)
  std::span<const std::string_view> extensions;  // lower case, with the dot: ".ply"
  bool read = false;                          // load_mesh reads it
  bool write = false;                         // write_mesh writes it
  // True if a file starting with these bytes (at most the first 64, after a
  // UTF-8 byte order mark) is of this format; null where the format is not
  // recognized by content. load_mesh asks the rows in order.
  bool (*matches_content)(std::string_view head) = nullptr;
  std::string_view content_rule;              // the rule in words ("starts with \"ply\""), empty if none
  FormatCarries carries;
};

// Every row, in table order: obj, ply, off, stl, gltf, glb, om.
std::span<const FormatInfo> mesh_formats();

// The row whose id is `id` ("ply"); null if none is.
const FormatInfo* format_named(std::string_view id);

// The row whose extensions hold the path's extension, compared in lower
// case ("M.PLY" is PLY); null if none does.
const FormatInfo* format_for_path(const std::string& path);

// The row whose matches_content accepts `head` (the first bytes of a file,
// a UTF-8 byte order mark already removed); null if none does.
const FormatInfo* format_for_content(std::string_view head);

// The formats litbake reads or writes.
enum class FormatUse { read, write };

// Words for a set of rows, in table order: their extensions (".obj, .ply or
// .om") or their names ("PLY, glTF and GLB"), the last two joined by `last`.
enum class FormatWord { extension, name };
std::string format_list(const std::function<bool(const FormatInfo&)>& keep, FormatWord word,
                        std::string_view last = "or");

// The extensions of every format litbake reads (writes):
// ".obj, .ply, .off, .stl, .gltf, .glb or .om".
std::string format_extensions(FormatUse use);

// "unknown mesh format (expected .obj, ...)" for reading,
// "unknown output format (expected .obj, ...)" for writing.
std::string unknown_format_message(FormatUse use);

#pragma GCC visibility pop
}  // namespace litbake

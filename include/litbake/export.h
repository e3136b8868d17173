// litbake/export.h: writing baked meshes.
//
// Colours written to PLY and OBJ are the values OpenGL would put on screen
// (display values, no colour-space conversion). 8-bit colours are
// round(255 * clamp(c, 0, 1)) (quantize_unorm8 in lighting.h). glTF requires
// linear COLOR_0, so write_gltf converts the display values with the sRGB
// EOTF first (gltf.h).
//
// Every file is written to a temporary file in the target's directory and
// renamed into place only when it is complete, so a failure (full disk,
// read-only directory, I/O error) leaves neither a partial file nor a
// temporary behind. Targets that are not regular files (e.g. /dev/null,
// /dev/full) are written directly, and their write errors still reported.
#pragma once

#include <litbake/formats.h>
#include <litbake/mesh.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// The output of a bake: vertices with their lit colour, triangles over them.
struct BakedMesh {
  std::vector<float> positions;        // 3 per vertex
  std::vector<float> normals;          // empty, or 3 per vertex
  std::vector<float> colors;           // 4 per vertex (RGBA)
  std::vector<std::uint32_t> triangles;  // 3 per triangle
  std::vector<float> ao;               // empty, or 1 per vertex (ambient occlusion: PLY `float ao`, glTF `_AO`)
  // Every face comes twice, front and back with opposite winding (two-sided
  // lighting without a viewer): the glTF material is then single-sided, so a
  // viewer culling back faces shows the copy that faces it.
  bool faces_per_side = false;
  // Two-sided lighting: empty, or 1 per vertex, 1 where the vertex shows the
  // back (lit with the back material; its normal, as written, is negated).
  std::vector<std::uint8_t> back;
  // Output vertex i is mesh vertex source[i] (empty: vertex i itself), and
  // output triangle t is the mesh's triangle t (with faces_per_side, t and
  // t + n/2 are triangle t's front and back): how a writer finds what the
  // input's asset keeps for a vertex or a face.
  std::vector<std::uint32_t> source;
  std::vector<float> texcoords;  // empty, or 2 per vertex (Mesh::texcoords, per output vertex)
  // The input's materials (the writers of formats that carry materials write
  // them back) and what its file held beyond the arrays (Mesh::asset).
  std::vector<NamedMaterial> materials;
  std::vector<std::int32_t> triangle_material;  // empty, or per triangle: index into materials, -1 = none
  std::shared_ptr<const SourceAsset> asset;

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return triangles.size() / 3; }
};

enum class ColorType { uchar, float32 };

// What a bake does with a material's diffuse (glTF: base colour) texture
// (docs/textures.md). `keep`: the output keeps it and the lit colour, so a
// viewer multiplies the two as OpenGL's GL_MODULATE does (glTF: the material
// keeps its baseColorTexture); `ignore`: neither used nor kept; `bake`: the
// texel at each vertex is multiplied into its colour (sample_textures,
// texture.h) and the output keeps no texture.
enum class TextureMode { keep, ignore, bake };

struct WriteOptions {
  bool ascii = false;                  // PLY: ascii instead of binary_little_endian
  ColorType colors = ColorType::uchar; // PLY: `uchar red green blue alpha` or `float`; glTF: COLOR_0 type
  bool normals = false;                // write normals (PLY nx ny nz, OBJ vn)
  TextureMode texture = TextureMode::keep;  // the diffuse texture (BakeOptions::write.texture)
};

Status write_ply(const std::string& path, const BakedMesh& mesh, const WriteOptions& options);
// OBJ with the `v x y z r g b` vertex-colour extension (MeshLab, Blender,
// CloudCompare read it); OpenMesh 9's OBJ writer cannot write vertex colours.
// OBJ colours carry no alpha and are written as floats with 6 decimals
// (exact for every 8-bit value after re-quantization). The AO array is not
// written either: OBJ has no place for it.
Status write_obj(const std::string& path, const BakedMesh& mesh, const WriteOptions& options);
// glTF 2.0 (tinygltf; src/io/gltf_write.cpp): .glb binary, or .gltf with the
// buffer embedded as a data URI. COLOR_0 is linear (see gltf.h): normalized
// unsigned bytes (ColorType::uchar) or floats; the material is
// KHR_materials_unlit with a white base colour. A mesh with an AO array gets
// the application-specific attribute `_AO` (glTF 2.0 section 3.7.2.1: names
// of such attributes start with an underscore), a FLOAT SCALAR accessor with
// min and max. `binary` picks .glb.
Status write_gltf(const std::string& path, const BakedMesh& mesh, const WriteOptions& options, bool binary);
// Writes any format litbake writes (formats.h), chosen by the extension
// (format_for_path, formats.h); "unknown output format (expected ...)" for
// another. OpenMesh's .om is written by litbake's own writer: the bytes
// OpenMesh 9's writer writes for the same triangles (positions, 8-bit RGB
// vertex colours, with options.normals the vertex normals, and OpenMesh's
// half-edge topology); a triangle OpenMesh's half-edge structure cannot take
// as it is gets copies of its vertices, so every triangle is written. .om
// keeps neither alpha nor float colours: ColorType::float32 is refused.
Status write_mesh(const std::string& path, const BakedMesh& mesh, const WriteOptions& options);

// Every file write_mesh(path, mesh, ...) writes: `path`, then the files its
// format's writer writes beside it (formats.h's rows list them: an MTL
// library beside an OBJ, a glTF file's images); with `mesh` null, those the
// name alone decides, for a check before any work. No output may replace a
// file the run reads (bake_file, the CLI; docs/robustness.md).
std::vector<std::string> written_files(const std::string& path, const BakedMesh* mesh = nullptr);

// Why write_mesh(path, mesh, options) does not write material `material`'s
// diffuse texture (NamedMaterial::diffuse_texture) for a viewer to multiply
// as OpenGL's GL_MODULATE does; "" where it writes it. Only with
// TextureMode::keep (the mode's words otherwise): the OBJ writer for a mesh
// its OBJ asset describes (its material library, rewritten); the glTF
// writers for a mesh its glTF asset describes, and otherwise for a PNG or
// JPEG image over the mesh's texture coordinates (a transform as
// KHR_texture_transform); no other writer ("<format> output has none").
// For the bake's warning of textures neither kept nor baked.
std::string texture_not_written(const std::string& path, const BakedMesh& mesh, std::size_t material,
                                const WriteOptions& options);

// Writes `text` to `path` the same atomic way (a report, --stats JSON).
Status write_text_file(const std::string& path, const std::string& text);

// For programs: on SIGTERM, SIGINT, SIGHUP or SIGXFSZ (those left at their
// default action) the temporaries of writes in progress are deleted before
// the process ends with that signal, so a killed run leaves no partial file.
// Installs process-wide signal handlers: a library user calls it only if it
// wants that.
void remove_partial_outputs_on_signals();

// A file of the program's own that those handlers also delete while this
// guard lives (a backup kept during a run, say). At most 64 files are tracked
// at once, with writes in progress; beyond that a file is not tracked.
class RemoveOnSignal {
 public:
  explicit RemoveOnSignal(const std::string& path);
  ~RemoveOnSignal();
  RemoveOnSignal(const RemoveOnSignal&) = delete;
  RemoveOnSignal& operator=(const RemoveOnSignal&) = delete;

 private:
  void* slot_ = nullptr;
};

#pragma GCC visibility pop
}  // namespace litbake

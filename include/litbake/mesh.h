// litbake/mesh.h: the triangle mesh litbake bakes, and its loaders.
//
// A Mesh is a triangle soup over shared vertices: contiguous arrays, one per
// attribute, indexed by 32-bit vertex indices. It keeps every face of the input
// file: polygons are triangulated (a k-gon always gives k-2 triangles, see
// src/io/triangulate.h), faces with repeated or coincident vertices are kept as
// degenerate triangles and counted, and non-manifold configurations are kept
// as they are (no half-edge structure is built, so nothing has to be re-added
// or dropped).
//
// Units and spaces: positions and normals are in the file's own space and units.
// Colours are RGBA in [0, 1] as stored in the file (uchar c -> c / 255).
#pragma once

#include <litbake/formats.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// Counts gathered while loading; all are exact counts of the file's records.
struct LoadCounts {
  std::size_t file_vertices = 0;     // vertex records in the file (STL: 3 per facet, before welding)
  std::size_t file_faces = 0;        // face records (polygons; PLY strips count their triangles)
  std::size_t polygons_triangulated = 0;  // faces with more than 3 vertices
  std::size_t repeated_index_faces = 0;   // faces that use one vertex index twice or more
  std::size_t skipped_elements = 0;  // points and lines (faces with < 3 vertices): no area, not baked
  std::size_t invalid_normals = 0;   // file normals that are NaN/Inf or zero-length
};

// Where a material came from: an MTL `newmtl` mapped to OpenGL terms
// (Ka -> ambient, Kd -> diffuse, Ks -> specular, Ke -> emission,
//  Ns -> shininess clamped to [0, 128], d -> alpha of every term). A colour
// term of one value is grey (r = g = b, the MTL rule); values that are not
// finite floats fail the load (docs/robustness.md).
// How a texture is repeated beyond [0, 1] (glTF's sampler wrapS / wrapT,
// OpenGL's GL_TEXTURE_WRAP_S / T).
enum class TextureWrap { repeat, clamp_to_edge, mirrored_repeat };

// A texture that a material's diffuse (glTF: base) colour is multiplied by,
// as OpenGL's GL_MODULATE multiplies the lit colour by the texel: where its
// image is and how it is sampled. Readers fill it; the bake keeps it, samples
// it (--texture bake) or drops it as asked.
struct MaterialTexture {
  std::string image;  // the image file, resolved against the mesh's folder; empty when `embedded` holds it
  std::shared_ptr<const std::vector<std::uint8_t>> embedded;  // the encoded image (PNG, JPEG) inside the mesh file
  std::string mime;   // "image/png", "image/jpeg"; "" where the file does not say
  TextureWrap wrap_s = TextureWrap::repeat, wrap_t = TextureWrap::repeat;
  bool nearest = false;  // magnification NEAREST instead of LINEAR (bilinear)
  int texcoord = 0;      // the texture coordinate set it reads (glTF texCoord)
  // KHR_texture_transform: uv' = translation(offset) * rotation(rotation) *
  // scale(scale) * uv, rotation in radians.
  glm::vec2 offset{0.0f, 0.0f}, scale{1.0f, 1.0f};
  float rotation = 0.0f;
};

struct NamedMaterial {
  std::string name;
  Material material;
  std::optional<MaterialTexture> diffuse_texture;  // MTL map_Kd, glTF baseColorTexture
};

// What a file holds beyond the arrays a bake reads (an OBJ's groups and
// materials, a PLY's other properties and comments, a glTF's whole asset:
// scenes, nodes, materials, textures, animations, skins), kept by the
// format's reader for its writer, which writes it back around the baked
// colours: a bake adds light and takes nothing away. Each format derives its
// own (src/io); `format` is the reader's row (FormatInfo::id). A writer of
// another format ignores it, and says what it could not keep.
struct SourceAsset {
  explicit SourceAsset(std::string format_id) : format(std::move(format_id)) {}
  virtual ~SourceAsset() = default;
  // What a file of the format `format_id` (FormatInfo::id) cannot keep of
  // this asset, in words for one warning ("the node hierarchy (3 nodes),
  // texture coordinates"); "" where it keeps it all.
  virtual std::string lost_in(std::string_view /*format_id*/) const { return {}; }
  std::string format;
  // The counts of the Mesh the reader made with it: the asset describes
  // that mesh only, and a bake of a mesh with other counts (edited since
  // the load) is written as a mesh of its own, with a warning.
  std::size_t vertex_count = 0, triangle_count = 0;
};

inline constexpr std::uint32_t kNoNormal = 0xffffffffu;

struct Mesh {
  std::vector<float> positions;      // 3 * vertex_count()
  // Normals from the file: empty, or 3 per normal record. `corner_normals`
  // gives each triangle corner's record (3 per triangle, kNoNormal where the
  // file gave none). Formats with per-vertex normals (PLY, OFF) may leave
  // corner_normals empty: then normal record i belongs to vertex i.
  std::vector<float> normals;
  std::vector<std::uint32_t> corner_normals;
  std::vector<float> colors;         // empty, or 4 * vertex_count(): RGBA from the file
  std::vector<std::uint32_t> triangles;  // 3 * triangle_count(), counter-clockwise = front
  std::vector<std::uint32_t> triangle_source;  // triangle -> index of the input face it came from
  std::vector<std::int32_t> triangle_material; // empty, or per triangle: index into materials, -1 = none
  std::vector<NamedMaterial> materials;
  // Texture coordinates (u, v; v = 0 at the image's bottom row, OpenGL's
  // convention): empty, or 2 per record; `corner_texcoords` gives each
  // triangle corner's record (3 per triangle, kNoNormal where the file gave
  // none); empty corner_texcoords: record i belongs to vertex i.
  std::vector<float> texcoords;
  std::vector<std::uint32_t> corner_texcoords;
  // Every file the load read, the mesh file first, then its side files (MTL
  // libraries, glTF buffers, images), as the paths it opened: no output of
  // the run may replace one of them (docs/robustness.md).
  std::vector<std::string> read_files;
  // What the file holds beyond these arrays, for its format's writer (null: nothing kept).
  std::shared_ptr<const SourceAsset> asset;
  LoadCounts counts;

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return triangles.size() / 3; }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }
};

// What a load may read. Limits that protect against hostile headers: a file
// may not claim more elements than its size can hold, and never more than
// these. And where its side files may be (an OBJ's MTL libraries, a glTF
// file's buffers and images; docs/robustness.md, "Side files"): by default
// only in the mesh file's folder and below, so that a service baking an
// uploaded file reads nothing outside the upload; read_outside_folder
// allows relative paths ("../textures/a.png") and symbolic links that lead
// outside it, never absolute paths or URL schemes.
struct LoadLimits {
  std::size_t max_vertices = std::size_t(1) << 31;
  std::size_t max_faces = std::size_t(1) << 31;
  bool read_outside_folder = false;
};

// Loads any format litbake reads (formats.h), chosen by the extension, else
// by the content (FormatInfo::matches_content). On failure `out` is left empty and the status message says why, e.g.
// "truncated binary PLY: 120 of 5000 vertices read",
// "face 17 uses vertex index 912, but the file has 800 vertices" or, for the
// line-based text formats (OBJ, MTL, ascii PLY), with the line:
// "line 12: vertex index 4294967299 is beyond 32 bits".
// Non-fatal problems (missing MTL, ignored lines, points) go to `warnings`.
Status load_mesh(const std::string& path, Mesh& out, Warnings& warnings,
                 const LoadLimits& limits = {});
// load_mesh with the format given: the file is read as the format whose id
// is `format` ("ply", "om": FormatInfo::id in formats.h) whatever its name;
// "" is load_mesh. OpenMesh's .om is read by litbake's own reader
// (docs/robustness.md, ".om"): positions, polygons (triangulated), vertex
// normals and 8-bit RGB vertex colours, the whole structure checked before
// any count is trusted.
Status load_mesh_as(const std::string& path, std::string_view format, Mesh& out, Warnings& warnings,
                    const LoadLimits& limits = {});

// Every file load_mesh(path, ..., limits) reads: `path`, then the side files
// its format's reader opens (an OBJ's MTL libraries, a glTF file's buffers
// and images), found by the side-file rule (LoadLimits::read_outside_folder)
// without reading them or the mesh's data. What a program checks its
// outputs against before any work (docs/robustness.md, "No output replaces
// an input"); after a load, Mesh::read_files holds the files it did read. A
// file litbake cannot read lists itself alone (its load then says why).
std::vector<std::string> files_read(const std::string& path, const LoadLimits& limits = {});

// Format-specific loaders behind load_mesh; same contract.
Status load_obj(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits = {});
Status load_ply(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits = {});
Status load_off(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits = {});
Status load_stl(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits = {});
// glTF 2.0, .gltf or .glb (told apart by content); what it reads: gltf.h.
Status load_gltf(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits = {});

// Checks a loaded mesh: indices in range, coordinates finite. Loaders call it.
Status validate_mesh(const Mesh& mesh);

// An 8-bit colour channel as the readers of 8-bit colours (PLY, .om) and the
// OpenMesh adapter read it: c / 255, computed in double.
inline float unorm8_to_float(unsigned char c) { return float(double(c) * (1.0 / 255.0)); }

#pragma GCC visibility pop
}  // namespace litbake

// io/gltf_asset.h: what the glTF reader (io/gltf_read.cpp) keeps of a glTF
// file for the glTF writer (io/gltf_asset_write.cpp), so that a bake writes
// the whole asset back with the baked colours added: the document as it was
// parsed, every buffer's bytes, every image's bytes, and where each lit
// primitive's vertices and triangles lie in the Mesh the bake lit. Internal.
//
// How the Mesh is laid out (the reader's stage 9): for each placement of a
// mesh by a node of the lit scene, in placement order, and each triangle
// primitive of that mesh, in order, its vertices (POSITION's elements, in
// order; primitives of one mesh sharing POSITION, NORMAL and COLOR_0 share
// them) and then its triangles, each triangle a Mesh triangle. Triangles of
// a placement whose node transform mirrors (det < 0) have their second and
// third corners swapped, so that the Mesh's triangles are counter-clockwise
// in world space; in the file they are counter-clockwise in the node's space
// and the viewer swaps (glTF 2.0 spec, "Transformations": a negative
// determinant reverses the winding).
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>
#include <litbake/status.h>

#include <nlohmann/json.hpp>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace litbake::detail {

// A triangle primitive of a placed mesh, in the Mesh.
struct GltfLitPrimitive {
  std::size_t primitive = 0;       // its index in the mesh's primitives
  std::uint32_t first_vertex = 0;  // the Mesh vertex of its POSITION element 0
  std::uint32_t vertices = 0;      // POSITION's count
  std::size_t first_triangle = 0;  // its first Mesh triangle
  std::size_t triangles = 0;
};

// A mesh placed by a node of the lit scene (a mesh placed by several nodes
// has one placement per node).
struct GltfPlacement {
  std::size_t node = 0, mesh = 0;
  bool mirror = false;       // the node's world transform has det < 0
  glm::dmat3 linear{1.0};    // the world transform's linear part (the bind pose's identity for a skinned mesh)
  std::vector<GltfLitPrimitive> primitives;  // its triangle primitives (points and lines are not lit)
};

// An image of the file: its bytes (read from the file it names, decoded from
// its data URI or sliced from its buffer view), and the file it came from.
struct GltfImage {
  std::shared_ptr<const std::vector<std::uint8_t>> bytes;  // null: not read (the reason is in the warnings)
  std::string file;  // the image file, for an image named by a relative URI; "" otherwise
  std::string mime;  // the image's mimeType, else from its bytes (PNG, JPEG), else ""
};

struct GltfAsset final : SourceAsset {
  GltfAsset() : SourceAsset("gltf") {}
  nlohmann::json document;                         // the glTF JSON as the file holds it
  std::vector<std::vector<unsigned char>> buffers; // each buffer's bytes (byteLength of them)
  std::vector<GltfImage> images;                   // per images[i]
  std::vector<GltfPlacement> placements;           // in the order their vertices lie in the Mesh
  std::vector<std::string> read_files;             // as Mesh::read_files: no output may replace one
  // The buffer views of KHR_draco_mesh_compression bitstreams the reader
  // decoded: `document` names them no more, and the writer leaves them out
  // where nothing else names them.
  std::vector<std::size_t> decoded_views;
  // After a refinement (refined_gltf_asset): the vertex count of the mesh
  // the reader made, and per vertex the refinement added the ends of the
  // edge it splits (Refinement::midpoint_ends: mesh vertex input_vertices + i
  // is the midpoint of ends 2i and 2i + 1); empty for the reader's own asset.
  // Placements' triangle ranges are the refined mesh's.
  std::uint32_t input_vertices = 0;
  std::vector<std::uint32_t> midpoint_ends;
  // The reader's vertex that mesh vertex v descends from (v itself, or its
  // edge's first end, recursively), whose primitive holds it; a vertex past
  // the midpoints gives itself.
  std::uint32_t root_vertex(std::uint32_t v) const {
    while (v >= input_vertices && std::size_t(v - input_vertices) < midpoint_ends.size() / 2)
      v = midpoint_ends[2 * std::size_t(v - input_vertices)];
    return v;
  }
  // What an output of another format does not keep (SourceAsset::lost_in;
  // io/gltf_features.cpp): "" for glTF and GLB.
  std::string lost_in(std::string_view format_id) const override;
};

// The file's materials in OpenGL terms (io/gltf_materials.cpp), from the
// checked document and its images.
std::vector<NamedMaterial> gltf_materials(const nlohmann::json& root, const std::vector<GltfImage>& images);

// One warning naming what the file holds that changes what a viewer shows
// and that the bake does not apply (io/gltf_features.cpp; docs/pipeline.md,
// "glTF features"); nothing where there is none.
void warn_unapplied(const nlohmann::json& root, const std::vector<GltfPlacement>& placements, Warnings& warnings);

// The mesh's asset where it is a GltfAsset that describes the mesh: a bake
// of the mesh the reader made (bakes_mesh_of, io/write_shared.h), each
// corner of a lit primitive's triangles one of that primitive's vertices;
// else null (write_gltf writes the mesh as a mesh of its own).
const GltfAsset* fits_gltf_asset(const BakedMesh& mesh);

// The copy of an image file `image_file` the writer writes beside the .gltf
// `output`: "<output stem>_<file name>" in the output's folder.
std::string image_copy_path(const std::string& output, const std::string& image_file);

// The image copies a .gltf output of `mesh` writes beside it (the format
// table's side writes, written_files): none without a mesh whose asset fits.
void copied_images(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files);

// Writes the asset back with the bake's colours (io/gltf_asset_write.cpp):
// write_gltf's path for a BakedMesh whose asset fits (fits_gltf_asset).
Status write_gltf_asset(const std::string& path, const BakedMesh& mesh, const GltfAsset& asset,
                        const WriteOptions& options, bool binary);

}  // namespace litbake::detail

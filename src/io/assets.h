// io/assets.h: what a reader's asset (SourceAsset) does beyond its own
// format's writer: follow a refinement of the mesh it was read with
// (surface/refine.h). Internal.
#pragma once

#include <litbake/mesh.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace litbake::detail {

// A refinement of the mesh an asset was read with (surface/refine.h):
// refined triangle t is a piece of input triangle input_triangle[t], the
// pieces in the order of their triangles (input_triangle never decreases),
// with the input's materials; the vertices are the input's, then the
// midpoints, vertex n + i (n the input's count) of midpoint_ends[2i] and
// midpoint_ends[2i + 1]; the corners carry the normals the bake lit and the
// texture coordinates interpolated (Mesh::corner_normals, corner_texcoords).
struct Refinement {
  const Mesh& mesh;
  const std::vector<std::uint32_t>& input_triangle;
  const std::vector<std::uint32_t>& midpoint_ends;
};

// The asset of a refinement, for its format's writer (an OBJ's, a PLY's, a
// glTF's). Null where the format's asset cannot follow one (its reader's
// row has no rule, or the rule refuses this asset: a skinned glTF); the
// output is then a mesh of its own.
std::shared_ptr<const SourceAsset> refined_asset(const SourceAsset& asset, const Refinement& refinement);

}  // namespace litbake::detail

// io/assets.h: what a reader's asset (SourceAsset) does beyond its own
// format's writer: follow a refinement of the mesh it was read with
// (surface/refine.h). Internal.
#pragma once

#include <litbake/mesh.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace litbake::detail {

// The asset of `refined`, a refinement of the mesh `asset` was read with:
// refined triangle t is a piece of input triangle input_triangle[t], the
// pieces in the order of their triangles (input_triangle never decreases),
// with the input's materials, and the refined mesh's corners carry the
// normals the bake lit and the texture coordinates interpolated
// (Mesh::corner_normals, Mesh::corner_texcoords). Null where the format's
// asset cannot follow one (its reader's row has no rule: a PLY's other
// vertex properties and a glTF's primitives are the input vertices'); the
// output is then a mesh of its own.
std::shared_ptr<const SourceAsset> refined_asset(const SourceAsset& asset, const Mesh& refined,
                                                 const std::vector<std::uint32_t>& input_triangle);

}  // namespace litbake::detail

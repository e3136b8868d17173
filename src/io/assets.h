// io/assets.h: what a reader's asset (SourceAsset) does beyond its own
// format's writer: follow a refinement of the mesh it was read with
// (surface/refine.h), and name its parts for another format's writer.
// Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace litbake::detail {

// A refinement of the mesh an asset was read with (surface/refine.h):
// refined triangle t is a piece of input triangle input_triangle[t], the
// pieces in the order of their triangles (input_triangle never decreases),
// with the input's materials; the vertices are the input's, then the
// midpoints, vertex n + i (n the input's count) of midpoint_ends[2i] and
// midpoint_ends[2i + 1]; the corners carry the normals the bake lit and the
// texture coordinates interpolated (Mesh::corner_normals, corner_texcoords).
// The value at an edge's midpoint of anything linear along it, from its
// ends' values: their mean in double, rounded to float (equal ends give the
// end). The refinement's positions, colours and texture coordinates, and a
// PLY's float properties, all take it.
inline float midpoint_value(float a, float b) { return float(0.5 * (double(a) + double(b))); }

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

// Where each named part of a baked mesh begins, for a writer of another
// format than its asset's (a glTF output's nodes, an OBJ output's `o`
// lines): the first front output triangle of each run of triangles of one
// part and the part's name, in triangle order; a run goes on to the next
// start (a name may come back). An OBJ's objects (its `o` names), else its
// groups (its `g` names, "default" for a `g` without one); a glTF's placed
// nodes (their names, else "node N"). With faces_per_side the starts are
// the front triangles' (a back copy is in its front's part). Empty where
// the mesh has no asset that describes it (or its reader's row no rule).
struct PartStart {
  std::size_t triangle = 0;
  std::string name;
};
std::vector<PartStart> asset_parts(const BakedMesh& mesh);

}  // namespace litbake::detail

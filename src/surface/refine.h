// surface/refine.h: adaptive refinement of a mesh where its bake is too far
// from per-pixel lighting (BakeOptions::max_error): the passes that split
// triangles, and the driver that bakes, measures and splits until the error
// bound or the vertex budget is reached (the refine stage, on the bake
// engine's passes: src/bake/engine.h).
//
// A pass marks, for every triangle whose error is over the limit, its
// longest edge, and closes the marking: every triangle with a marked edge
// gets its longest edge marked too, so every triangle has 0, 1, 2 or 3
// marked edges, its longest among them. A marked edge gets one new vertex at
// its midpoint, shared by every face that uses the edge; a triangle is
// bisected from the midpoint of its longest edge to the opposite corner, and
// each half again from the midpoint of its other marked edge (Rivara's
// longest-edge bisection; M.-C. Rivara, "Mesh refinement processes based on
// the generalized bisection of simplices", SIAM J. Numer. Anal. 21, 1984).
// So the mesh stays conforming: an edge is split in every face that shares
// it, and the halves of an edge are shared by the same faces as the edge.
//
// New vertices lie on the triangles they split (positions and colours are
// the means of the edge's ends); corner normals are the renormalized mean of
// the edge's corner normals in that face, or the corner normal itself where
// both are equal (flat faces keep their face normal bit for bit). Texture
// coordinates, per vertex or per corner, are the means of the edge's ends in
// that face: they are linear over each triangle, so the texture lies on the
// pieces as it lay on the whole (a corner without any gives none).
#pragma once

#include <litbake/bake.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake {

// The mesh being refined: the input's vertices and faces, with per-corner
// normals (Mesh::normals and Mesh::corner_normals, one record per distinct
// (vertex, normal) pair), the input's texture coordinates in the form it
// gave them, per triangle the input triangle it tiles, and per new vertex
// the edge it splits.
struct RefineState {
  Mesh mesh;
  std::vector<std::uint32_t> input_triangle;
  // 2 per vertex the passes added, in order: vertex n + i (n the input's
  // vertex count) is the midpoint of vertices midpoint_ends[2i] <
  // midpoint_ends[2i + 1], each an input vertex or an earlier midpoint.
  std::vector<std::uint32_t> midpoint_ends;
};

// The state before any split: `mesh` with `corner_normals` (3 floats per
// triangle corner, the normals the bake lights the corners with).
RefineState start_refinement(const Mesh& mesh, const std::vector<float>& corner_normals);

struct RefinePass {
  std::size_t over = 0;        // triangles whose error was over the limit
  std::size_t split = 0;       // of those, the ones split (all but those the budget left out)
  std::size_t vertices_added = 0;
  bool budget_hit = false;     // some triangle over the limit was left out for the vertex budget
};

// One pass: splits the triangles whose `triangle_error` exceeds `max_error`,
// largest error first (ties: lower triangle index first), as long as the
// mesh keeps at most `max_vertices` vertices.
RefinePass refine_pass(RefineState& state, const std::vector<float>& triangle_error, double max_error,
                       std::size_t max_vertices);

// The refinement driver (docs/surface-error.md, "Adaptive refinement"): bakes
// `mesh` (one pass of the engine, detail::bake_pass, with `lighting`, the
// bake's prepared lighting), measures each triangle's error, splits the
// triangles over options.max_error, and again, until none is over or the
// vertex budget is spent; `out` is the last pass's bake with
// BakeResult::input_triangle and BakeReport::refine. The refined mesh carries
// the normals of the input's layout per corner (as file normals), so new
// vertices get interpolated normals and flat faces keep their face normal.
// Every pass's stages report their progress with BakeProgress::pass = 1,
// 2, ...; after each pass's measurement Stage::refine reports the triangles
// within max_error of the pass's triangles. Warnings already in `out` stay
// first.
Status refine_and_bake(const Mesh& mesh, const PreparedLighting& lighting, const BakeOptions& options,
                       BakeResult& out);

}  // namespace litbake

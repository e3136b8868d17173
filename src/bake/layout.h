// bake/layout.h: the engine's normals stage (bake/engine.h): the output
// vertices, each a (source vertex, normal, material, texture coordinate)
// combination that one or more triangle corners use, their normals, and with two-sided lighting
// the side each shows. Internal.
#pragma once

#include <litbake/bake.h>
#include <litbake/normals.h>
#include <litbake/scene.h>

#include "bake/engine.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake::detail {

struct Layout {
  // Identity layout: output vertex i is input vertex i and the triangles are
  // the input's (`source`, `material` and `triangles` stay empty). With
  // `input_normals` as well, the normals are the input's, untouched
  // (`normals` stays empty too).
  bool identity = false;
  bool input_normals = false;
  bool file_normals_used = false;       // the file's normals, where usable
  std::size_t vertex_count = 0;         // output vertices
  std::vector<std::uint32_t> source;    // output vertex -> input vertex
  std::vector<float> normals;           // 3 per output vertex
  std::vector<std::int32_t> material;   // per output vertex (-1: scene material)
  // Per output vertex, its texture coordinate record (Mesh::corner_texcoords;
  // kNoNormal: none) where the input has texture coordinates per corner;
  // empty otherwise.
  std::vector<std::uint32_t> texcoord;
  std::vector<std::uint32_t> triangles; // 3 per triangle, into output vertices
  // Two-sided lighting (the sides): 1 where the output vertex shows the back
  // (its normal in `normals` already negated), 0 for the front; empty: every
  // vertex is shaded with ShadeOptions::side as the kernel chooses it.
  std::vector<std::uint8_t> back;
  bool faces_per_side = false;          // every face written twice, once per side
};

// True if the bake uses the input's own (MTL) materials.
bool uses_file_materials(const BakeInput& in, const BakeOptions& options);

// The normals of the output vertices, 3 per vertex.
const float* output_normals(const Layout& layout, const BakeInput& in);

// The output triangles, 3 per triangle.
const std::vector<std::uint32_t>& output_triangles(const Layout& layout, const BakeInput& in);

// True if the input's texture coordinates are per corner
// (BakeInput::corner_texcoords, one record per triangle corner).
bool corner_texcoords(const BakeInput& in);

// The layout for `options`' shading, and the normals it uses: flat (one
// vertex per face corner, the face's normal), identity (shared vertices:
// one material, per-vertex normals and texture coordinates) or split (a
// vertex splits where its corners disagree on normal, material or texture
// coordinate record).
Layout choose_layout(const BakeInput& in, const BakeOptions& options, NormalStats& stats, Warnings& warnings);

// The side each output vertex shows with two-sided lighting (nothing
// without it; EngineOptions::side_copies says whether vertices and faces
// are copied for the other side). OpenGL 2.1 section 2.14.1 lights a
// back-facing polygon with the back material and the negated normal.
void choose_sides(const BakeInput& in, const Scene& scene, bool side_copies, Layout& layout, Warnings& warnings);

}  // namespace litbake::detail

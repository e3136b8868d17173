// shade/shade_groups.h: lighting vertices that do not all show one material:
// each vertex with its own material (one of a mesh's, or the scene's) and,
// where two-sided lighting has chosen the side per vertex, its side. Each
// (material, side) group is gathered into contiguous arrays and lit by one
// shade_vertices call (lighting.h). The bake's shade stage lights its output
// vertices with it (src/bake/engine.cpp), the surface error its samples
// (src/surface/surface_error.cpp). Internal.
#pragma once

#include <litbake/lighting.h>
#include <litbake/rays.h>
#include <litbake/scene.h>

#include <cstdint>
#include <span>
#include <vector>

namespace litbake::detail {

// Which material and which side each vertex shows.
struct VertexMaterials {
  // `material[i]`: vertex i's index into `materials`, or -1 for the scene's
  // own (Scene::material in front, Scene::back() behind). Null: the scene's
  // for every vertex. A material of `materials` lights both sides.
  std::span<const Material> materials;
  const std::int32_t* material = nullptr;
  // Two-sided lighting with the sides chosen per vertex (the bake's sides
  // stage): 1 where vertex i shows the back, its normal negated already. Such
  // a vertex is lit as a front side with the back material, which is what
  // OpenGL does for a back-facing polygon (OpenGL 2.1 section 2.14.1); every
  // vertex is then lit with Side::front. Null: ShadeOptions::side decides.
  const std::uint8_t* back = nullptr;
};

// Lights in.count vertices of lighting.scene, vertex i with the material and
// side `m` gives it, and writes its RGBA to rgba[4 i .. 4 i + 3]. Without
// per-vertex materials or sides it is one shade_vertices call over `in`.
void shade_by_material(const PreparedLighting& lighting, const VertexArrays& in, const VertexMaterials& m,
                       const ShadeOptions& options, float* rgba);

// The noise bound's weights (NoiseWeights, rays.h) for in.count vertices
// lit as shade_by_material lights them: how far a unit of each vertex's AO
// factor (with `ao`), and of its visibility of each light that draws
// adaptive shadow rays (with rays.shadows: a light that casts shadows with
// shadow_samples_for above 1), moves its colour, in the largest of R, G and B. The colour is
// linear in each (unclamped), so each weight is the difference of two
// shades by the kernel itself: every factor 1 against the one factor 0. With
// AoMode::full the AO factor scales the lights' terms too, which the shade
// with every light visible counts at their most; a light's weight is taken
// with AO 1, its most. `in`'s visibility and AO arrays are not read. Empty
// where there is nothing to weigh (rays.noise 0, or neither AO nor such a
// light); `light` holds in.count * lighting.lights.size() floats, 1 (the
// visibility's own bound) for the other lights.
struct NoiseWeightArrays {
  std::vector<float> ao, light;
  NoiseWeights view() const { return {ao.empty() ? nullptr : ao.data(), light.empty() ? nullptr : light.data()}; }
};
NoiseWeightArrays noise_weights(const PreparedLighting& lighting, const VertexArrays& in, const VertexMaterials& m,
                                const ShadeOptions& options, const RayOptions& rays);

}  // namespace litbake::detail

// bake/bounces.h: the engine's bounce stage (engine.h; docs/lighting-model.md,
// "Bounces"): the light leaving each output vertex and its diffuse
// reflectance, lit by the kernel itself from two derived scenes, then the
// bounce iterations of rays/bounce.h over the rays stage's gather hits, added
// to the shaded colours. Internal.
#pragma once

#include <litbake/lighting.h>
#include <litbake/rays.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include "rays/bounce.h"
#include "shade/shade_groups.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace litbake::detail {

// What the bounce stage reads of a pass: the shade stage's arrays (with the
// rays' light visibility), materials and sides, and the output triangles.
struct BounceInput {
  const Scene* scene = nullptr;                  // the bake's lit scene (environment, materials, lights)
  VertexArrays vertices;                         // as shaded (ambient_occlusion is not read)
  VertexMaterials by;                            // each vertex's material and side
  ShadeOptions shade;                            // the colour pass's variant and side
  const std::vector<std::uint32_t>* triangles = nullptr;  // output triangles
  std::size_t geometry_triangles = 0;            // the traced geometry's (the input's) triangles
  bool faces_per_side = false;                   // output triangle t + n is triangle t's back
  const std::vector<std::uint8_t>* back = nullptr;  // per output vertex, 1: shows the back (or empty)
  const GatherHits* hits = nullptr;
  int bounces = 0;
};

// The diffuse reflectance rho of each vertex of `vertices` (3 per vertex, in
// [0, 1]): the kernel's d_cm for its material, side and colour material.
Status diffuse_reflectance(const Scene& scene, VertexArrays vertices, const VertexMaterials& by,
                           const ShadeOptions& shade, std::vector<double>& rho);

// What the bounce iteration (rays/bounce.h) starts from, per vertex of
// in.vertices: L_0 (the light leaving it before any bounce: emission and the
// lights' diffuse terms with their shadows), its emission alone and rho, 3
// each, lit by the kernel, and the vertices each side of each geometry
// triangle sends from. bounce_emitters finds the sides and the emission
// (what the gather rays' emitter samples need, before any ray);
// bounce_start the rest, after the shadows (and the sides and emission too
// where bounce_emitters has not run).
struct BounceStart {
  std::vector<double> direct, emission, albedo;
  BounceSides sides;
  bool emits = false;  // some vertex emits light
  bool lit = false;    // bounce_start has run
};
Status bounce_emitters(const BounceInput& in, BounceStart& out);
Status bounce_start(const BounceInput& in, BounceStart& out);

// The emission `emission` (3 per vertex of `sides`) for the gather rays
// (compute_visibility), or null where nothing emits (`emits` false).
std::optional<GatherEmission> gather_emission(const BounceSides& sides, const std::vector<double>& emission, bool emits);

// Adds `light` (3 per vertex) to the RGB of `count` RGBA colours, each sum
// held in float range.
void add_finite_rgb(const std::vector<double>& light, std::size_t count, float* rgba);

// Adds rho * G_N (rays/bounce.h, from `start`, bounce_start of `in`) to the
// RGB of each output vertex's unclamped colour in `rgba`, then clamps the
// whole colour to [0, 1] with `clamp`; every value finite.
void add_bounce_light(const BounceInput& in, const BounceStart& start, bool clamp, std::vector<float>& rgba);

}  // namespace litbake::detail

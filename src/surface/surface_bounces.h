// surface/surface_bounces.h: the bounce light in the per-pixel truth
// (surface_error.h; docs/lighting-model.md, "Bounces"). The truth at a point
// between the vertices is its per-pixel direct light plus its own final
// gather: rho at the point times the cosine-weighted mean, over gather rays
// from the point, of L_{N-1} at the hits, where L_{N-1} is the light leaving
// the surface after N - 1 bounces as the bake defines it, solved on the baked
// surface's own vertices. At a vertex this is the bake's own rho * G_N.
// Internal.
#pragma once

#include <litbake/lighting.h>
#include <litbake/rays.h>
#include <litbake/status.h>
#include <litbake/surface_error.h>

#include "rays/bounce.h"
#include "shade/shade_groups.h"

#include <cstdint>
#include <vector>

namespace litbake::detail {

// L_{N-1} on the surface's vertices and the sides their light leaves from.
struct SurfaceBounces {
  BounceSides sides;
  std::vector<double> leaving;   // 3 per surface vertex
  std::vector<double> emission;  // 3 per surface vertex: the part of `leaving` it emits
  bool emits = false;            // some vertex emits light
};

// Traces the gather rays of the surface's vertices (and their shadow rays
// for L_0) and iterates N - 1 bounces (options.rays.bounces = N >= 1).
Status prepare_surface_bounces(const BakedSurface& surface, const PreparedLighting& lighting,
                               const SurfaceErrorOptions& options, SurfaceBounces& out);

// The diffuse reflectance rho of the samples of one block (3 per sample),
// as the bake's shade stage finds it for its vertices: `points` their
// positions, normals and colours, `by` their materials and sides.
Status sample_reflectance(const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                          const VertexArrays& points, const VertexMaterials& by, std::vector<double>& rho);

// Adaptive gathering's estimate for the samples' gather rays (RayOptions::
// noise): a ray of sample s brings back rho[s] times L_{N-1} at its hit, the
// very value its final gather averages. `bounces` and `rho` must outlive the
// estimate's use.
GatherEstimate sample_gather_estimate(const PreparedLighting& lighting, const SurfaceBounces& bounces,
                                      const std::vector<double>& rho);

// Adds rho * G_N at each of the `count` samples, G_N gathered over their
// rays `hits`, to the RGB of `rgba` (4 per sample, as the kernel returns it
// unclamped); every value stays finite.
void add_sample_bounces(const PreparedLighting& lighting, const SurfaceBounces& bounces, const GatherHits& hits,
                        const std::vector<double>& rho, std::size_t count, float* rgba);

}  // namespace litbake::detail

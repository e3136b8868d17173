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
  std::vector<double> leaving;  // 3 per surface vertex
};

// Traces the gather rays of the surface's vertices (and their shadow rays
// for L_0) and iterates N - 1 bounces (options.rays.bounces = N >= 1).
Status prepare_surface_bounces(const BakedSurface& surface, const PreparedLighting& lighting,
                               const SurfaceErrorOptions& options, SurfaceBounces& out);

// The samples of one block as the truth lights them.
struct BounceSamples {
  VertexArrays points;     // positions, normals, colours of the samples (visibility not read)
  VertexMaterials by;      // each sample's material and side
  const GatherHits* hits;  // the samples' gather rays
};

// Adaptive gathering's estimate for the samples' gather rays (RayOptions::
// noise): a ray of sample s brings back rho at s times L_{N-1} at its hit,
// the very value its final gather averages. `rho` gets the samples' rho when
// compute_visibility calls prepare; `bounces`, `samples` and `rho` must
// outlive the estimate's use.
GatherEstimate sample_gather_estimate(const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                                      const SurfaceBounces& bounces, const BounceSamples& samples,
                                      std::vector<double>& rho);

// Adds rho * G_N at each sample to the RGB of `rgba` (4 per sample, as the
// kernel returns it unclamped); every value stays finite.
Status add_sample_bounces(const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                          const SurfaceBounces& bounces, const BounceSamples& samples, float* rgba);

}  // namespace litbake::detail

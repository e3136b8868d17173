// surface/surface_truth.h: the samples of a baked surface and the per-pixel
// truth at them (surface_error.h describes both), and the comparison of the
// bake with that truth. The error measurement (measure_surface_error, and the
// bake's error stage) and the least-squares fit (the bake's fit stage,
// surface/least_squares.h) share them: a bake lights its samples once, with
// its own prepared lighting, for both. Internal.
#pragma once

#include <litbake/lighting.h>
#include <litbake/surface_error.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace litbake {

// A subdivision of each triangle into k^2 sub-triangles, 3 samples each.
struct SurfaceSamples {
  std::vector<std::uint32_t> triangle;  // per sample: its triangle
  std::vector<float> bary;              // 2 per sample: (b1, b2); b0 = 1 - b1 - b2
  std::vector<double> weight;           // per sample: the area it stands for
  std::vector<std::uint32_t> k;         // per triangle: its grid's k (>= 1)
  double unit = 0.0;                    // the area the density counted per (SurfaceErrorOptions::unit_area)
};

// The stratified sample points of the triangles (positions 3 per vertex),
// with SurfaceErrorOptions' density and unit area (0: the triangles' mean).
SurfaceSamples surface_samples(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                               double density, double unit_area = 0.0);

// How many samples surface_samples gives (3 per sub-triangle), without
// making them: what the bake's memory estimate counts (bake/engine.cpp).
std::uint64_t surface_sample_count(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count,
                                   double density, double unit_area = 0.0);

// The triangles' mean area: the unit surface_samples counts the density in
// by default (the same sum, so a unit taken from it gives the same grids).
double mean_triangle_area(const float* positions, const std::uint32_t* triangles, std::size_t triangle_count);

// The samples the truth lights per block (its memory: each block's gather
// rays are held at once), and the most gather rays such a block can hold
// (twice the rays with adaptive gathering, while they are laid out): what
// the bake's memory estimate counts.
std::size_t truth_block_samples(const RayOptions& rays);
double truth_block_gather_rays(const RayOptions& rays);

// How many samples are lit so far, a growing count; called from worker
// threads, never two calls at once.
using SamplesLit = std::function<void(std::uint64_t done)>;

// The truth as displayed, R, G, B per sample, lit with `lighting` (its scene,
// PreparedLighting::scene, gives the materials and the light model): clamped
// to [0, 1] unless options.shade.clamp is off (HDR), then as the kernel
// returns it. The samples are lit in blocks of bounded memory; `lit` (if
// set) hears of their progress, through the rays of each block.
Status surface_truth(const BakedSurface& surface, const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                     const SurfaceSamples& samples, std::vector<float>& truth, const SamplesLit& lit = {});

// The surface's baked colours against `truth` at the samples. With
// `triangle_rms`: per triangle, the RMS error over its samples
// (area-weighted, R, G and B), in steps. out.seconds is the caller's.
void measure_against(const BakedSurface& surface, const SurfaceErrorOptions& options, const SurfaceSamples& samples,
                     const float* truth, SurfaceError& out, std::vector<float>* triangle_rms = nullptr);

// The triangles rays are traced against, and the one of them triangle t is
// (itself, or the front copy of a back copy: BakedSurface::faces_per_side).
inline std::size_t front_count(const BakedSurface& surf) {
  return surf.faces_per_side ? surf.triangle_count / 2 : surf.triangle_count;
}
inline std::uint32_t front_copy(const BakedSurface& surf, std::uint32_t t) {
  const std::size_t half = front_count(surf);
  return t < half ? t : std::uint32_t(t - half);
}

// What the display shows for colour value c: clamped to [0, 1] and, if
// `quantized`, rounded to 8 bits as the writers do (quantize_unorm8).
float displayed(float c, bool quantized);

}  // namespace litbake

// litbake/surface_error.h: how far a bake is from per-pixel lighting.
//
// A vertex bake shows the lighting at the vertices, interpolated linearly
// across each triangle; per-pixel lighting evaluates the lighting equation at
// every point. The difference between the two over the surface is the error
// of the bake (the quantity Kavan, Bargteil and Sloan minimize in "Least
// Squares Vertex Baking", EGSR 2011).
//
// The truth at a point inside triangle t (barycentrics b0, b1, b2):
//   * position: b0 p0 + b1 p1 + b2 p2;
//   * normal: b0 n0 + b1 n1 + b2 n2 from the triangle's output normals,
//     renormalized (for flat shading all three are the face normal);
//   * colour-material input: the corner colours interpolated the same way;
//   * material: the triangle's;
//   * visibility (shadows, AO): traced from the point itself with the bake's
//     RayOptions (compute_visibility with the points as receivers, rays.h);
// lit by the same kernel (shade_vertices, lighting.h) and clamped to [0, 1]
// as the display shows it. The bake at that point: the linear interpolation
// of the triangle's baked vertex colours, clamped to [0, 1] and, for 8-bit
// output, quantized as the writer does (quantize_unorm8).
//
// Samples: triangle t is cut into k_t^2 congruent sub-triangles by the
// barycentric grid of step 1/k_t, and each sub-triangle gets the three points
// of the symmetric degree-2 rule, at barycentrics (2/3, 1/6, 1/6) of it and
// their permutations, each weighted with a third of its area,
// area(t) / (3 k_t^2) (Strang and Fix 1973): exact for quadratics, so the
// products of two linear fields (the mass matrix of the least-squares fit)
// integrate exactly. k_t = max(1, ceil(sqrt(density * area(t) / unit))),
// with unit the mean triangle area unless the options give one, so
// `density` is about the number of sub-triangles an average triangle gets
// (3 samples each). A refined bake measures every pass in the unit of its
// input (the input's mean triangle area): a triangle a pass leaves whole
// keeps its grid, and splitting does not make the samples denser. The
// points depend only on the mesh, the density and the unit, never on the
// thread count.
//
// Figures, per channel (R, G, B) in 8-bit steps (error x 255): the RMS over
// the surface (area-weighted over samples and the three channels); the 99th
// percentile (area-weighted) and the maximum of the largest channel error of
// each sample.
//
// bake_mesh measures its output so with BakeOptions::measure_error, and with
// ColorFit::least_squares fits the vertex colours to the same truth at the
// same samples (Kavan, Bargteil and Sloan, section 3; the solve is
// src/surface/least_squares.h, the method docs/surface-error.md). Both light
// the samples once, with the bake's prepared lighting. measure_surface_error
// is that measurement on any baked surface.
#pragma once

#include <litbake/lighting.h>
#include <litbake/rays.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// A baked surface and what shaded it: the output arrays of a bake, plus the
// inputs the truth needs per output vertex and per triangle.
struct BakedSurface {
  const float* positions = nullptr;        // 3 per vertex
  const float* normals = nullptr;          // 3 per vertex: the normals the vertices were lit with
  const float* baked = nullptr;            // 4 per vertex: the baked RGBA
  const float* input_colors = nullptr;     // 4 per vertex: colour-material input, or null
  std::size_t vertex_count = 0;
  const std::uint32_t* triangles = nullptr;  // 3 per triangle
  std::size_t triangle_count = 0;
  // Per triangle: an index into `materials`, or -1 for the scene's material;
  // null: the scene's material everywhere.
  const std::int32_t* triangle_material = nullptr;
  const Material* materials = nullptr;
  std::size_t material_count = 0;
  // Two-sided lighting as bake's sides stage decided it: per vertex, 1 where
  // it shows the back (lit with the back material; its normal is negated
  // already). A triangle shows the side of its vertices. Null: each point
  // shows the side ShadeOptions::side gives.
  const std::uint8_t* back = nullptr;
  // Triangles [n/2, n) are the back copies of [0, n/2) (BakedMesh::
  // faces_per_side): they take their front copy's material, and rays are
  // traced against the front copies only.
  bool faces_per_side = false;
};

struct SurfaceErrorOptions {
  double density = 4.0;      // about the sub-triangles of an average triangle (> 0); see above
  double unit_area = 0.0;    // the area `density` counts per; 0: the surface's mean triangle area
  bool quantized = true;     // the baked colours are shown as 8-bit values
  ShadeOptions shade;        // the bake's kernel options (clamp, variant)
  RayOptions rays;           // the bake's rays (shadows, AO); progress is not called
};

struct SurfaceError {
  double rms = 0.0, p99 = 0.0, max = 0.0;  // 8-bit steps
  std::size_t samples = 0;
  double area = 0.0;       // the sampled area (the sum of the weights)
  double seconds = 0.0;    // wall time of the measurement
};

// Measures `surface` against per-pixel lighting of `scene`.
[[nodiscard]] Status measure_surface_error(const BakedSurface& surface, const Scene& scene,
                                           const SurfaceErrorOptions& options, SurfaceError& out);

#pragma GCC visibility pop
}  // namespace litbake

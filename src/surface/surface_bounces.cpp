// surface/surface_bounces.cpp: the bounce light of the per-pixel truth
// (surface/surface_bounces.h).
#include "surface/surface_bounces.h"

#include "bake/bounces.h"

#include <algorithm>
#include <cfloat>
#include <numeric>

namespace litbake::detail {
namespace {

std::size_t front_triangles(const BakedSurface& surf) {
  return surf.faces_per_side ? surf.triangle_count / 2 : surf.triangle_count;
}

// Each vertex's material: its triangles' (the bake gives a vertex the
// material of every triangle it belongs to).
std::vector<std::int32_t> vertex_materials(const BakedSurface& surf) {
  std::vector<std::int32_t> m(surf.vertex_count, -1);
  if (!surf.triangle_material) return m;
  const std::size_t front = front_triangles(surf);
  for (std::size_t t = 0; t < surf.triangle_count; ++t) {
    const std::int32_t mt = surf.triangle_material[t < front ? t : t - front];
    for (int k = 0; k < 3; ++k) m[surf.triangles[3 * t + k]] = mt;
  }
  return m;
}

}  // namespace

Status prepare_surface_bounces(const BakedSurface& surf, const PreparedLighting& lighting,
                               const SurfaceErrorOptions& options, SurfaceBounces& out) {
  // The vertices as receivers of their own geometry, with the rays the bake
  // traced for them: shadows (for L_0) and the gather rays; no AO (it never
  // enters L_0).
  const RayGeometry geometry{surf.positions, surf.vertex_count, surf.triangles, front_triangles(surf)};
  std::vector<std::uint32_t> source(surf.vertex_count);
  std::iota(source.begin(), source.end(), 0u);
  RayReceivers receivers;
  receivers.source = source.data();
  receivers.normals = surf.normals;
  receivers.count = surf.vertex_count;
  RayOptions rays = options.rays;
  rays.ao_samples = 0;
  rays.progress = nullptr;
  std::vector<float> visibility, ao;
  GatherHits hits;
  if (Status s = compute_visibility(geometry, receivers, lighting, rays, visibility, ao, nullptr, &hits); !s) return s;

  const std::vector<std::int32_t> material = vertex_materials(surf);
  VertexMaterials by;
  by.materials = std::span<const Material>(surf.materials, surf.triangle_material ? surf.material_count : 0);
  by.material = surf.triangle_material ? material.data() : nullptr;
  by.back = surf.back;
  const std::vector<std::uint32_t> triangles(surf.triangles, surf.triangles + 3 * surf.triangle_count);
  const std::vector<std::uint8_t> back = surf.back ? std::vector<std::uint8_t>(surf.back, surf.back + surf.vertex_count)
                                                   : std::vector<std::uint8_t>{};
  const VertexArrays vertices{surf.positions, surf.normals, surf.input_colors, surf.vertex_count,
                              visibility.empty() ? nullptr : visibility.data(), nullptr};
  // L_{N-1} is the light of N - 1 bounces: with N = 1, L_0 itself.
  BounceInput in{lighting.scene, vertices, by, options.shade, &triangles, front_triangles(surf), surf.faces_per_side,
                 &back, &hits, rays.bounces};
  out.sides = bounce_sides(in);
  std::vector<double> unused;
  return vertex_bounce_light(in, unused, &out.leaving);
}

Status add_sample_bounces(const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                          const SurfaceBounces& bounces, const BounceSamples& samples, float* rgba) {
  std::vector<double> rho, gathered;
  if (Status s = diffuse_reflectance(*lighting.scene, samples.points, samples.by, options.shade, rho); !s) return s;
  gather_light(*samples.hits, bounces.sides, bounces.leaving, lighting.scene->environment, gathered);
  for (std::size_t i = 0; i < samples.points.count; ++i)
    for (int c = 0; c < 3; ++c)
      rgba[4 * i + c] = float(std::clamp(double(rgba[4 * i + c]) + rho[3 * i + c] * gathered[3 * i + c],
                                         -double(FLT_MAX), double(FLT_MAX)));
  return Status::success();
}

}  // namespace litbake::detail

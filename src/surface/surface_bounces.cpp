// surface/surface_bounces.cpp: the bounce light of the per-pixel truth
// (surface/surface_bounces.h).
#include "surface/surface_bounces.h"

#include "bake/bounces.h"
#include "surface/surface_truth.h"

#include <numeric>

namespace litbake::detail {
namespace {

// Each vertex's material: its triangles' (the bake gives a vertex the
// material of every triangle it belongs to).
std::vector<std::int32_t> vertex_materials(const BakedSurface& surf) {
  std::vector<std::int32_t> m(surf.vertex_count, -1);
  if (!surf.triangle_material) return m;
  for (std::size_t t = 0; t < surf.triangle_count; ++t) {
    const std::int32_t mt = surf.triangle_material[front_copy(surf, std::uint32_t(t))];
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
  const RayGeometry geometry{surf.positions, surf.vertex_count, surf.triangles, front_count(surf)};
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

  const std::vector<std::int32_t> material = vertex_materials(surf);
  VertexMaterials by;
  by.materials = std::span<const Material>(surf.materials, surf.triangle_material ? surf.material_count : 0);
  by.material = surf.triangle_material ? material.data() : nullptr;
  by.back = surf.back;
  const std::vector<std::uint32_t> triangles(surf.triangles, surf.triangles + 3 * surf.triangle_count);
  const std::vector<std::uint8_t> back = surf.back ? std::vector<std::uint8_t>(surf.back, surf.back + surf.vertex_count)
                                                   : std::vector<std::uint8_t>{};
  VertexArrays vertices{surf.positions, surf.normals, surf.input_colors, surf.vertex_count, nullptr, nullptr};
  BounceInput in{lighting.scene, vertices, by, options.shade, &triangles, front_count(surf), surf.faces_per_side,
                 &back, &hits, rays.bounces};
  // The emission first (the gather rays sample the emitters), then the rays,
  // then L_0 with their shadows.
  BounceStart start;
  if (Status s = bounce_emitters(in, start); !s) return s;
  const std::optional<GatherEmission> emission = gather_emission(start.sides, start.emission, start.emits);
  if (Status s = compute_visibility(geometry, receivers, lighting, rays, visibility, ao, nullptr, &hits, nullptr,
                                    emission ? &*emission : nullptr);
      !s)
    return s;
  in.vertices.light_visibility = visibility.empty() ? nullptr : visibility.data();
  if (Status s = bounce_start(in, start); !s) return s;
  // L_{N-1} = L_0 + rho G_{N-1}, the light of N - 1 bounces (L_0 itself for N = 1).
  out.sides = std::move(start.sides);
  out.leaving = std::move(start.direct);
  out.emission = std::move(start.emission);
  out.emits = start.emits;
  if (rays.bounces > 1) {
    const std::vector<double> bounced = bounce_light(hits, out.sides, out.leaving, start.albedo, out.emission,
                                                     lighting.scene->environment, rays.bounces - 1);
    for (std::size_t i = 0; i < out.leaving.size(); ++i) out.leaving[i] += bounced[i];
  }
  return Status::success();
}

Status sample_reflectance(const PreparedLighting& lighting, const SurfaceErrorOptions& options,
                          const VertexArrays& points, const VertexMaterials& by, std::vector<double>& rho) {
  return diffuse_reflectance(*lighting.scene, points, by, options.shade, rho);
}

GatherEstimate sample_gather_estimate(const PreparedLighting& lighting, const SurfaceBounces& bounces,
                                      const std::vector<double>& rho) {
  GatherEstimate e;
  e.value = [&lighting, &bounces, &rho](std::uint32_t s, std::uint32_t triangle, float u, float v,
                                        const double* emitted, float rgb[3]) {
    gather_ray_value(bounces.sides, bounces.leaving, bounces.emission, glm::dvec3(lighting.scene->environment), rho, s,
                     triangle, u, v, emitted, rgb);
  };
  return e;
}

void add_sample_bounces(const PreparedLighting& lighting, const SurfaceBounces& bounces, const GatherHits& hits,
                        const std::vector<double>& rho, std::size_t count, float* rgba) {
  std::vector<double> gathered;
  gather_light(hits, bounces.sides, bounces.leaving, bounces.emission, lighting.scene->environment, gathered);
  for (std::size_t i = 0; i < gathered.size(); ++i) gathered[i] *= rho[i];  // rho G_N, as bounce_light's
  add_finite_rgb(gathered, count, rgba);
}

}  // namespace litbake::detail

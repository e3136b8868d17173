// shade/shade_groups.cpp: vertices lit in (material, side) groups
// (shade_groups.h).
#include "shade/shade_groups.h"

#include "base/memory.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace litbake::detail {
namespace {

// The two materials one group is lit with.
struct ShadeGroup {
  const Material* front = nullptr;
  const Material* back = nullptr;
};

// Group 2 (m + 1) + side for material index m (-1: the scene's) and side (1:
// back). With the sides decided per vertex, a group is lit as a front side
// with the material it shows, the scene's back material for side 1;
// otherwise the kernel picks the side and group 2 (m + 1) + 1 stays empty.
std::uint32_t group_of(std::int32_t material, std::uint8_t side) {
  return std::uint32_t(2 * std::size_t(material + 1) + side);
}

std::vector<ShadeGroup> material_side_groups(const Scene& scene, std::span<const Material> materials,
                                             bool sides_decided) {
  std::vector<ShadeGroup> groups(2 * (materials.size() + 1));
  for (std::size_t m = 0; m <= materials.size(); ++m) {
    const Material& front = m == 0 ? scene.material : materials[m - 1];
    const Material& back = m == 0 ? scene.back() : materials[m - 1];
    groups[2 * m] = sides_decided ? ShadeGroup{&front, &front} : ShadeGroup{&front, &back};
    groups[2 * m + 1] = {&back, &back};
  }
  return groups;
}

// The arrays of the vertices `ids` of `all`, gathered contiguously.
struct GatheredGroup {
  std::vector<float> positions, normals, colors, visibility, ao;

  VertexArrays gather(const VertexArrays& all, const std::vector<std::uint32_t>& ids, std::size_t lights) {
    const std::size_t n = ids.size();
    resize_huge(positions, 3 * n);
    resize_huge(normals, 3 * n);
    if (all.colors) resize_huge(colors, 4 * n);
    if (all.light_visibility) resize_huge(visibility, lights * n);
    if (all.ambient_occlusion) resize_huge(ao, n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = ids[j];
      std::copy_n(&all.positions[3 * i], 3, &positions[3 * j]);
      std::copy_n(&all.normals[3 * i], 3, &normals[3 * j]);
      if (all.colors) std::copy_n(&all.colors[4 * i], 4, &colors[4 * j]);
      if (all.light_visibility) std::copy_n(&all.light_visibility[lights * i], lights, &visibility[lights * j]);
      if (all.ambient_occlusion) ao[j] = all.ambient_occlusion[i];
    }
    return VertexArrays{positions.data(),
                        normals.data(),
                        all.colors ? colors.data() : nullptr,
                        n,
                        all.light_visibility ? visibility.data() : nullptr,
                        all.ambient_occlusion ? ao.data() : nullptr};
  }
};

}  // namespace

void shade_by_material(const PreparedLighting& lighting, const VertexArrays& all, const VertexMaterials& m,
                       const ShadeOptions& options, float* rgba) {
  const Scene& scene = *lighting.scene;
  if (!m.material && !m.back) {
    shade_vertices(lighting, scene.material, scene.back(), all, options, rgba);
    return;
  }
  const std::span<const Material> materials = m.material ? m.materials : std::span<const Material>();
  const std::vector<ShadeGroup> groups = material_side_groups(scene, materials, m.back != nullptr);
  ShadeOptions so = options;
  if (m.back) so.side = Side::front;
  const auto group = [&](std::size_t i) { return group_of(m.material ? m.material[i] : -1, m.back ? m.back[i] : 0); };
  std::vector<std::size_t> count(groups.size(), 0);
  for (std::size_t i = 0; i < all.count; ++i) ++count[group(i)];
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (count[g] == all.count) {  // one group holds every vertex: lit in place
      shade_vertices(lighting, *groups[g].front, *groups[g].back, all, so, rgba);
      return;
    }
  std::vector<std::vector<std::uint32_t>> members(groups.size());
  for (std::size_t g = 0; g < groups.size(); ++g) reserve_huge(members[g], count[g]);
  for (std::size_t i = 0; i < all.count; ++i) members[group(i)].push_back(std::uint32_t(i));
  GatheredGroup gathered;
  std::vector<float> out;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<std::uint32_t>& ids = members[g];
    if (ids.empty()) continue;
    resize_huge(out, 4 * ids.size());
    shade_vertices(lighting, *groups[g].front, *groups[g].back, gathered.gather(all, ids, lighting.lights.size()), so,
                   out.data());
    for (std::size_t j = 0; j < ids.size(); ++j) std::copy_n(&out[4 * j], 4, &rgba[4 * std::size_t(ids[j])]);
  }
}

NoiseWeightArrays noise_weights(const PreparedLighting& lighting, const VertexArrays& in, const VertexMaterials& m,
                                const ShadeOptions& options, const RayOptions& rays) {
  NoiseWeightArrays w;
  const std::vector<Light>& lights = lighting.scene->lights;
  const std::size_t nl = lighting.lights.size();
  std::vector<std::size_t> soft;  // the lights that draw adaptive shadow rays
  if (rays.shadows)
    for (std::size_t l = 0; l < nl && l < lights.size(); ++l)
      if (lights[l].cast_shadows && shadow_samples_for(lights[l], rays) > 1) soft.push_back(l);
  const bool ao = rays.ao_samples > 0;
  if (rays.noise <= 0.0 || (!ao && soft.empty())) return w;
  const std::size_t n = in.count;
  ShadeOptions unclamped = options;
  unclamped.clamp = false;
  std::vector<float> visible(n * nl, 1.0f), occlusion(n, 1.0f), all(4 * n), one_less(4 * n);
  VertexArrays v = in;
  v.light_visibility = nl ? visible.data() : nullptr;
  v.ambient_occlusion = occlusion.data();
  shade_by_material(lighting, v, m, unclamped, all.data());
  const auto change = [&](std::vector<float>& out, std::size_t stride, std::size_t at) {
    shade_by_material(lighting, v, m, unclamped, one_less.data());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        // Two colours at the ends of float's range differ by more than it
        // holds (inf, or NaN): the largest weight, which samples to the cap.
        constexpr float kLargest = std::numeric_limits<float>::max();
        float d = 0.0f;
        for (std::size_t ch = 0; ch < 3; ++ch) {
          const float c = std::abs(all[4 * i + ch] - one_less[4 * i + ch]);
          d = c <= kLargest ? std::max(d, c) : kLargest;
          if (d == kLargest) break;
        }
        out[i * stride + at] = d;
      }
    });
  };
  if (ao) {
    w.ao.resize(n);
    std::fill(occlusion.begin(), occlusion.end(), 0.0f);
    change(w.ao, 1, 0);
    std::fill(occlusion.begin(), occlusion.end(), 1.0f);
  }
  if (!soft.empty()) w.light.assign(n * nl, 1.0f);
  for (const std::size_t l : soft) {
    for (std::size_t i = 0; i < n; ++i) visible[i * nl + l] = 0.0f;
    change(w.light, nl, l);
    for (std::size_t i = 0; i < n; ++i) visible[i * nl + l] = 1.0f;
  }
  return w;
}

}  // namespace litbake::detail

// shade/shade_groups.h: vertices lit in groups, each group with its own
// materials (a mesh's file materials, the side two-sided lighting decided),
// so that one shade_vertices call lights each group over contiguous arrays.
// Used by bake's shade stage (bake/bake.cpp), bake_polygons
// (openmesh/bake_polygons.cpp) and the surface error's samples
// (surface/surface_error.cpp). Internal, and inline: litbake_openmesh uses it
// against a shared litbake, which exports only the public API.
#pragma once

#include <litbake/lighting.h>
#include <litbake/scene.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake::detail {

struct ShadeGroup {
  const Material* front = nullptr;
  const Material* back = nullptr;
};

struct ShadeGroups {
  std::vector<ShadeGroup> groups;
  // Two-sided lighting's sides chosen per vertex (the back's normal negated
  // already): every group is lit as a front side (Side::front).
  bool sides_decided = false;
};

// The (material, side) groups of a mesh with `count` materials of its own,
// `material_at(k)` giving material k: group material_side_group(m, side) for
// material index m (-1: the scene's) and side (1: back). With
// `sides_decided` (two-sided lighting's sides chosen per vertex, the back's
// normal negated already) each group is lit as a front side with the
// material it shows, the back with the back material (OpenGL 2.1 section
// 2.14.1); otherwise the kernel picks the side and group 2 m + 1 stays empty.
// A file material lights both sides.
inline std::uint32_t material_side_group(std::int32_t material, std::uint8_t side) {
  return std::uint32_t(2 * std::size_t(material + 1) + side);
}
template <class MaterialAt>
ShadeGroups material_side_groups(const Scene& scene, std::size_t count, MaterialAt material_at, bool sides_decided) {
  ShadeGroups out{std::vector<ShadeGroup>(2 * (count + 1)), sides_decided};
  for (std::size_t m = 0; m <= count; ++m) {
    const Material& front = m == 0 ? scene.material : material_at(m - 1);
    const Material& back = m == 0 ? scene.back() : material_at(m - 1);
    out.groups[2 * m] = sides_decided ? ShadeGroup{&front, &front} : ShadeGroup{&front, &back};
    out.groups[2 * m + 1] = {&back, &back};
  }
  return out;
}

// Lights vertex i of `all` with the materials of group `group_of[i]` (an
// index into `groups`) and writes its RGBA to rgba[4 i .. 4 i + 3]. Each
// group's positions, normals, colours, light visibility and AO are gathered
// into contiguous arrays, lit by one shade_vertices call and scattered back;
// a group holding every vertex is lit in place.
inline void shade_grouped(const PreparedLighting& lighting, const VertexArrays& all,
                          const std::vector<std::uint32_t>& group_of, const ShadeGroups& table,
                          const ShadeOptions& options, float* rgba) {
  const std::vector<ShadeGroup>& groups = table.groups;
  ShadeOptions so = options;
  if (table.sides_decided) so.side = Side::front;
  const std::size_t nl = lighting.lights.size();
  std::vector<std::vector<std::uint32_t>> members(groups.size());
  for (std::size_t i = 0; i < all.count; ++i) members[group_of[i]].push_back(std::uint32_t(i));
  std::vector<float> positions, normals, colors, visibility, ao, out;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::vector<std::uint32_t>& ids = members[g];
    if (ids.empty()) continue;
    if (ids.size() == all.count) {
      shade_vertices(lighting, *groups[g].front, *groups[g].back, all, so, rgba);
      continue;
    }
    const std::size_t n = ids.size();
    positions.resize(3 * n);
    normals.resize(3 * n);
    out.resize(4 * n);
    if (all.colors) colors.resize(4 * n);
    if (all.light_visibility) visibility.resize(nl * n);
    if (all.ambient_occlusion) ao.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = ids[j];
      std::copy_n(&all.positions[3 * i], 3, &positions[3 * j]);
      std::copy_n(&all.normals[3 * i], 3, &normals[3 * j]);
      if (all.colors) std::copy_n(&all.colors[4 * i], 4, &colors[4 * j]);
      if (all.light_visibility) std::copy_n(&all.light_visibility[nl * i], nl, &visibility[nl * j]);
      if (all.ambient_occlusion) ao[j] = all.ambient_occlusion[i];
    }
    const VertexArrays group{positions.data(),
                             normals.data(),
                             all.colors ? colors.data() : nullptr,
                             n,
                             all.light_visibility ? visibility.data() : nullptr,
                             all.ambient_occlusion ? ao.data() : nullptr};
    shade_vertices(lighting, *groups[g].front, *groups[g].back, group, so, out.data());
    for (std::size_t j = 0; j < n; ++j) std::copy_n(&out[4 * j], 4, &rgba[4 * std::size_t(ids[j])]);
  }
}

}  // namespace litbake::detail

// extras/info.cpp: the mesh statistics `litbake info` prints (info.h).
#include <litbake/info.h>
#include <litbake/normals.h>

#include "base/weld.h"

#include <algorithm>
#include <array>
#include <vector>

namespace litbake {

MeshInfo analyze_mesh(const Mesh& m) {
  MeshInfo info;
  info.vertices = m.vertex_count();
  info.triangles = m.triangle_count();
  info.file_faces = m.counts.file_faces;
  info.repeated_index_faces = m.counts.repeated_index_faces;
  info.polygons_triangulated = m.counts.polygons_triangulated;
  info.skipped_elements = m.counts.skipped_elements;
  if (info.vertices > 0) {
    info.bounds_min = info.bounds_max = glm::vec3(m.positions[0], m.positions[1], m.positions[2]);
    for (std::size_t v = 0; v < info.vertices; ++v) {
      const glm::vec3 p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
      info.bounds_min = glm::min(info.bounds_min, p);
      info.bounds_max = glm::max(info.bounds_max, p);
    }
  }
  std::vector<char> used(info.vertices, 0);
  for (std::uint32_t i : m.triangles) used[i] = 1;
  info.unused_vertices = std::size_t(std::count(used.begin(), used.end(), 0));

  // Edges: key (min, max) -> number of triangles using it. Sorting a flat
  // array of keys is faster and leaner than a hash map for big meshes.
  info.degenerate_faces = count_degenerate_triangles(m.positions, m.triangles);
  std::vector<std::uint64_t> edges;
  edges.reserve(m.triangles.size());
  std::vector<std::array<std::uint32_t, 3>> faces;
  faces.reserve(info.triangles);
  for (std::size_t t = 0; t < info.triangles; ++t) {
    const std::uint32_t* f = &m.triangles[3 * t];
    for (int c = 0; c < 3; ++c) {
      std::uint32_t a = f[c], b = f[(c + 1) % 3];
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      edges.push_back((std::uint64_t(a) << 32) | b);
    }
    std::array<std::uint32_t, 3> k{f[0], f[1], f[2]};
    std::sort(k.begin(), k.end());
    faces.push_back(k);
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) ++info.boundary_edges;
    else if (j - i > 2) ++info.nonmanifold_edges;
    i = j;
  }
  std::sort(faces.begin(), faces.end());
  for (std::size_t i = 1; i < faces.size(); ++i)
    if (faces[i] == faces[i - 1]) ++info.duplicate_faces;

  const std::vector<std::uint32_t> first = detail::weld_to_first(m.positions.data(), info.vertices);
  for (std::size_t v = 0; v < info.vertices; ++v)
    if (first[v] != v) ++info.duplicate_positions;
  return info;
}

}  // namespace litbake

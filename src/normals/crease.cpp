// normals/crease.cpp: crease-angle normals (normals.h), vertices split along sharp edges only.
//
// Corners of the same vertex are joined (union-find) across every smooth
// edge: an edge shared by exactly two non-degenerate, consistently oriented
// faces whose normals are at most `crease` apart. Each resulting fan gets the
// weighted sum of its faces' normals with the same weights and the same
// normalization as compute_vertex_normals (uniform; area; angle, Thurmer &
// Wuthrich 1998; Max 1999), so a mesh without sharp edges gets exactly the
// smooth normals.
#include <litbake/normals.h>

#include "base/memory.h"
#include "normals/normals_internal.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <numbers>
#include <numeric>

namespace litbake {
namespace {

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root is the lowest corner: deterministic
}

struct HalfEdge {
  std::uint64_t key;     // the undirected edge: (lower vertex << 32) | higher vertex
  std::uint32_t tri, k;  // edge from corner k to corner k+1 of tri
};

// The half-edges of every triangle (none for an edge whose two ends are one
// vertex), sorted by undirected edge, then triangle, then corner.
std::vector<HalfEdge> sorted_half_edges(const std::vector<std::uint32_t>& tris) {
  const std::size_t nt = tris.size() / 3;
  std::vector<HalfEdge> he;
  he.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (std::uint32_t k = 0; k < 3; ++k) {
      const std::uint32_t a = tris[3 * t + k], b = tris[3 * t + (k + 1) % 3];
      if (a == b) continue;
      he.push_back({(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b), std::uint32_t(t), k});
    }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : (x.tri != y.tri ? x.tri < y.tri : x.k < y.k);
  });
  return he;
}

// Union-find parents over the 3 per triangle corners: the corners at each
// end of a smooth edge joined (see the top of this file; `crease` in radians).
std::vector<std::uint32_t> join_across_smooth_edges(const std::vector<std::uint32_t>& tris,
                                                    const std::vector<HalfEdge>& he, const FaceWeights& fw,
                                                    double crease) {
  const std::vector<glm::dvec3>& face = fw.face;
  const std::vector<unsigned char>& degenerate = fw.degenerate;
  std::vector<std::uint32_t> parent(3 * (tris.size() / 3));
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::size_t i = 0; i < he.size();) {
    std::size_t j = i + 1;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    if (j - i == 2) {
      const HalfEdge& e1 = he[i];
      const HalfEdge& e2 = he[i + 1];
      const std::uint32_t t1 = e1.tri, t2 = e2.tri;
      const std::uint32_t a1 = tris[3 * t1 + e1.k], a2 = tris[3 * t2 + e2.k];
      // Consistent orientation: the two faces run along the edge in opposite directions.
      if (t1 != t2 && !degenerate[t1] && !degenerate[t2] && a1 != a2 &&
          corner_angle(face[t1], face[t2]) <= crease) {
        // a1 is corner e1.k of t1 and corner e2.k + 1 of t2; the edge's other
        // end is corner e1.k + 1 of t1 and corner e2.k of t2.
        unite(parent, 3 * t1 + e1.k, 3 * t2 + (e2.k + 1) % 3);
        unite(parent, 3 * t1 + (e1.k + 1) % 3, 3 * t2 + e2.k);
      }
    }
    i = j;
  }
  return parent;
}

// Sums each fan (corners with one union-find root) in corner order and
// numbers the fans in order of first corner. A fan whose sum has no direction
// (degenerate faces only) takes its vertex's `smooth` normal.
CornerNormals sum_fans(const std::vector<std::uint32_t>& tris, std::vector<std::uint32_t>& parent,
                       const FaceWeights& fw, const std::vector<float>& smooth) {
  const std::size_t corners = 3 * (tris.size() / 3);
  CornerNormals out;
  detail::resize_huge(out.corner, corners);
  std::vector<std::uint32_t> id;
  detail::assign_huge(id, corners, 0xffffffffu);
  std::vector<glm::dvec3> acc;
  std::vector<std::uint32_t> vertex_of;
  for (std::uint32_t c = 0; c < corners; ++c) {
    const std::uint32_t r = find(parent, c);
    if (id[r] == 0xffffffffu) {
      id[r] = std::uint32_t(acc.size());
      acc.emplace_back(0.0);
      vertex_of.push_back(tris[c]);
    }
    out.corner[c] = id[r];
    acc[id[r]] += fw.weight[c] * fw.face[c / 3];
  }
  detail::resize_huge(out.normals, 3 * acc.size());
  for (std::size_t g = 0; g < acc.size(); ++g) {
    const glm::dvec3 n = unit_or_zero(rescaled(acc[g]));
    if (n != glm::dvec3(0.0)) {
      out.normals[3 * g] = float(n.x);
      out.normals[3 * g + 1] = float(n.y);
      out.normals[3 * g + 2] = float(n.z);
    } else {
      std::copy_n(&smooth[3 * std::size_t(vertex_of[g])], 3, &out.normals[3 * g]);
    }
  }
  return out;
}

}  // namespace

CornerNormals compute_crease_normals(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris,
                                     NormalWeighting w, double crease_degrees, NormalStats& stats) {
  return detail::compute_crease_normals(positions.data(), positions.size() / 3, tris, w, crease_degrees, stats);
}

CornerNormals detail::compute_crease_normals(const float* positions, std::size_t vertex_count,
                                             const std::vector<std::uint32_t>& tris, NormalWeighting w,
                                             double crease_degrees, NormalStats& stats) {
  // One per-triangle pass, shared with the smooth normals: they are the
  // fallback for fans of degenerate faces only (and give the degenerate /
  // fallback / unused counts).
  const FaceWeights fw = compute_face_weights(positions, tris, w);
  const std::vector<float> smooth = vertex_normals_from_weights(vertex_count, tris, fw, stats);
  const double crease = std::clamp(crease_degrees, 0.0, 180.0) * std::numbers::pi / 180.0;
  std::vector<std::uint32_t> parent = join_across_smooth_edges(tris, sorted_half_edges(tris), fw, crease);
  return sum_fans(tris, parent, fw, smooth);
}

}  // namespace litbake

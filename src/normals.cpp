// Face and vertex normals (see normals.h for the weightings and their sources).
//
// Written on index arrays rather than with OpenMesh's update_normals(): that
// needs a half-edge mesh, which cannot hold the non-manifold and repeated-index
// faces litbake keeps, and OpenMesh offers neither the angle (Thurmer &
// Wuthrich 1998) nor the Max (1999) weighting.
//
// Cross products are taken in double: in float, a triangle of size 1e-3 at
// 1e6 from the origin loses most of its edge bits, and tiny triangles
// (1e-30) underflow when squared.
#include <litbake/normals.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>

namespace litbake {
namespace {

glm::dvec3 pos(const float* p, std::uint32_t i) { return glm::dvec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }

// Interior angle between two edge vectors, robust near 0 and pi
// (atan2 of |cross| and dot rather than acos of the normalized dot).
double angle_between(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

glm::dvec3 unit_or_zero(const glm::dvec3& v) {
  const double l = glm::length(v);
  return l > 0.0 && std::isfinite(l) ? v / l : glm::dvec3(0.0);
}

// Scales a vector into a range where its length can be computed (for 1e-30 or
// 1e30 sized triangles the cross product under- or overflows even in double).
glm::dvec3 rescaled(const glm::dvec3& v) {
  const double m = std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  return m > 0.0 && std::isfinite(m) ? v / m : v;
}

}  // namespace

bool degenerate_triangle(const float* p, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  const glm::dvec3 A = pos(p, a), B = pos(p, b), C = pos(p, c);
  const glm::dvec3 e1 = rescaled(B - A), e2 = rescaled(C - A);
  const glm::dvec3 n = glm::cross(e1, e2);
  const double l = glm::length(n);
  return !(l > 0.0) || !std::isfinite(l);
}

std::vector<float> compute_face_normals(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris,
                                        NormalStats& stats) {
  const std::size_t nt = tris.size() / 3;
  std::vector<float> out(3 * nt);
  const float* p = positions.data();
  for (std::size_t t = 0; t < nt; ++t) {
    const glm::dvec3 A = pos(p, tris[3 * t]), B = pos(p, tris[3 * t + 1]), C = pos(p, tris[3 * t + 2]);
    glm::dvec3 n = unit_or_zero(glm::cross(rescaled(B - A), rescaled(C - A)));
    if (n == glm::dvec3(0.0)) {
      ++stats.degenerate_faces;
      n = glm::dvec3(0, 0, 1);
    }
    out[3 * t] = float(n.x);
    out[3 * t + 1] = float(n.y);
    out[3 * t + 2] = float(n.z);
  }
  return out;
}

std::vector<float> compute_vertex_normals(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris,
                                          NormalWeighting w, NormalStats& stats) {
  const std::size_t nv = positions.size() / 3, nt = tris.size() / 3;
  std::vector<glm::dvec3> acc(nv, glm::dvec3(0.0));
  std::vector<char> used(nv, 0);
  const float* p = positions.data();
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t idx[3] = {tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]};
    const glm::dvec3 P[3] = {pos(p, idx[0]), pos(p, idx[1]), pos(p, idx[2])};
    for (std::uint32_t i : idx) used[i] = 1;
    // Edges scaled by one common factor so that the weights keep their ratios.
    const double scale = std::max({glm::length(P[1] - P[0]), glm::length(P[2] - P[0]), glm::length(P[2] - P[1])});
    if (!(scale > 0.0) || !std::isfinite(scale)) {
      ++stats.degenerate_faces;
      continue;
    }
    const glm::dvec3 cr = glm::cross((P[1] - P[0]) / scale, (P[2] - P[0]) / scale);
    const double area2 = glm::length(cr);
    if (!(area2 > 0.0) || !std::isfinite(area2)) {
      ++stats.degenerate_faces;
      continue;  // zero-area faces contribute nothing
    }
    const glm::dvec3 fn = cr / area2;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 e1 = (P[(k + 1) % 3] - P[k]) / scale;
      const glm::dvec3 e2 = (P[(k + 2) % 3] - P[k]) / scale;
      switch (w) {
        case NormalWeighting::uniform: acc[idx[k]] += fn; break;
        // Area weights are relative within the mesh: the 1/scale^2 of each face
        // is undone so that big and small faces keep their true ratio.
        case NormalWeighting::area: acc[idx[k]] += cr * (scale * scale); break;
        case NormalWeighting::angle: acc[idx[k]] += fn * angle_between(e1, e2); break;
        case NormalWeighting::max: {
          const double l1 = glm::dot(e1, e1), l2 = glm::dot(e2, e2);
          if (l1 > 0.0 && l2 > 0.0) acc[idx[k]] += glm::cross(e1, e2) / (l1 * l2) / (scale * scale);
          break;
        }
      }
    }
  }
  std::vector<float> out(3 * nv);
  for (std::size_t v = 0; v < nv; ++v) {
    glm::dvec3 n = unit_or_zero(rescaled(acc[v]));
    if (n == glm::dvec3(0.0)) {
      if (used[v]) ++stats.fallback_vertices;
      else ++stats.unused_vertices;
      n = glm::dvec3(0, 0, 1);
    }
    out[3 * v] = float(n.x);
    out[3 * v + 1] = float(n.y);
    out[3 * v + 2] = float(n.z);
  }
  return out;
}

}  // namespace litbake

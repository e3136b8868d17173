// normals/normals.cpp: face and vertex normals (normals.h has the weightings and their sources).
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

#include "base/memory.h"
#include "normals/normals_internal.h"

#include <glm/glm.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <functional>

namespace litbake {
namespace {

glm::dvec3 pos(const float* p, std::uint32_t i) { return glm::dvec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }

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
  return detail::compute_face_normals(positions.data(), tris, stats);
}

std::vector<float> detail::compute_face_normals(const float* p, const std::vector<std::uint32_t>& tris,
                                                NormalStats& stats) {
  const std::size_t nt = tris.size() / 3;
  std::vector<float> out;
  detail::resize_huge(out, 3 * nt);
  // Each face on its own: the same result for any split into blocks.
  stats.degenerate_faces += tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nt, 4096), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t degenerate) {
        for (std::size_t t = r.begin(); t != r.end(); ++t) {
          const glm::dvec3 A = pos(p, tris[3 * t]), B = pos(p, tris[3 * t + 1]), C = pos(p, tris[3 * t + 2]);
          glm::dvec3 n = unit_or_zero(glm::cross(rescaled(B - A), rescaled(C - A)));
          if (n == glm::dvec3(0.0)) {
            ++degenerate;
            n = glm::dvec3(0, 0, 1);
          }
          out[3 * t] = float(n.x);
          out[3 * t + 1] = float(n.y);
          out[3 * t + 2] = float(n.z);
        }
        return degenerate;
      },
      std::plus<>());
  return out;
}

std::size_t count_degenerate_triangles(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris) {
  return detail::count_degenerate_triangles(positions.data(), tris);
}

std::size_t detail::count_degenerate_triangles(const float* p, const std::vector<std::uint32_t>& tris) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, tris.size() / 3, 8192), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t n) {
        for (std::size_t t = r.begin(); t != r.end(); ++t)
          n += degenerate_triangle(p, tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]) ? 1 : 0;
        return n;
      },
      std::plus<>());
}

FaceWeights compute_face_weights(const float* p, const std::vector<std::uint32_t>& tris, NormalWeighting w) {
  const std::size_t nt = tris.size() / 3;
  // Per triangle: its unit normal and one weight per corner. In double, the
  // cross product of float coordinates neither overflows (|e| <= 6.8e38, so
  // |e|^4 <= 2e155) nor underflows (|e| >= 1.4e-45 gives 4e-180), so no
  // rescaling is needed. The corner's angle uses |e1 x e2| = 2 * area, the
  // same at every corner.
  FaceWeights fw;
  detail::resize_huge(fw.face, nt);
  detail::resize_huge(fw.weight, 3 * nt);
  detail::assign_huge(fw.degenerate, nt, static_cast<unsigned char>(0));
  std::vector<glm::dvec3>& face = fw.face;
  std::vector<double>& weight = fw.weight;
  std::vector<unsigned char>& degenerate = fw.degenerate;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      const glm::dvec3 P[3] = {pos(p, tris[3 * t]), pos(p, tris[3 * t + 1]), pos(p, tris[3 * t + 2])};
      const glm::dvec3 cr = glm::cross(P[1] - P[0], P[2] - P[0]);
      const double area2 = glm::length(cr);
      if (!(area2 > 0.0) || !std::isfinite(area2)) {
        degenerate[t] = 1;  // zero-area faces contribute nothing
        face[t] = glm::dvec3(0.0);
        weight[3 * t] = weight[3 * t + 1] = weight[3 * t + 2] = 0.0;
        continue;
      }
      face[t] = cr / area2;
      for (int k = 0; k < 3; ++k) {
        const glm::dvec3 e1 = P[(k + 1) % 3] - P[k], e2 = P[(k + 2) % 3] - P[k];
        double wk = 1.0;
        switch (w) {
          case NormalWeighting::uniform: wk = 1.0; break;
          case NormalWeighting::area: wk = area2; break;
          case NormalWeighting::angle: wk = corner_angle(e1, e2, area2); break;
          // Max: (e1 x e2) / (|e1|^2 |e2|^2) = n * 2A / (|e1|^2 |e2|^2).
          case NormalWeighting::max: wk = area2 / (glm::dot(e1, e1) * glm::dot(e2, e2)); break;
        }
        weight[3 * t + k] = std::isfinite(wk) ? wk : 0.0;
      }
    }
  });
  return fw;
}

std::vector<float> compute_vertex_normals(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris,
                                          NormalWeighting w, NormalStats& stats) {
  return detail::compute_vertex_normals(positions.data(), positions.size() / 3, tris, w, stats);
}

std::vector<float> detail::compute_vertex_normals(const float* positions, std::size_t vertex_count,
                                                  const std::vector<std::uint32_t>& tris, NormalWeighting w,
                                                  NormalStats& stats) {
  return vertex_normals_from_weights(vertex_count, tris, compute_face_weights(positions, tris, w), stats);
}

std::vector<float> vertex_normals_from_weights(std::size_t nv, const std::vector<std::uint32_t>& tris,
                                               const FaceWeights& fw, NormalStats& stats) {
  // Pass 1 (compute_face_weights) is parallel over triangles; this pass adds
  // the corners up per vertex in triangle order, so the sums (and the
  // output) are the same for any thread count.
  const std::size_t nt = tris.size() / 3;
  const std::vector<glm::dvec3>& face = fw.face;
  const std::vector<double>& weight = fw.weight;
  const std::vector<unsigned char>& degenerate = fw.degenerate;
  std::vector<glm::dvec3> acc;
  detail::assign_huge(acc, nv, glm::dvec3(0.0));
  std::vector<char> used;
  detail::assign_huge(used, nv, char(0));
  for (std::size_t t = 0; t < nt; ++t) {
    stats.degenerate_faces += degenerate[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = tris[3 * t + k];
      used[v] = 1;
      acc[v] += weight[3 * t + k] * face[t];
    }
  }
  std::vector<float> out;
  detail::resize_huge(out, 3 * nv);
  std::size_t fallback = 0, unused = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    glm::dvec3 n = unit_or_zero(rescaled(acc[v]));
    if (n == glm::dvec3(0.0)) {
      if (used[v]) ++fallback;
      else ++unused;
      n = glm::dvec3(0, 0, 1);
    }
    out[3 * v] = float(n.x);
    out[3 * v + 1] = float(n.y);
    out[3 * v + 2] = float(n.z);
  }
  stats.fallback_vertices += fallback;
  stats.unused_vertices += unused;
  return out;
}

}  // namespace litbake

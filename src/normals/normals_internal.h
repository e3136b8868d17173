// normals/normals_internal.h: what vertex and crease normals share: the
// per-triangle pass, the normalization of summed normals, and the angle
// between two vectors (every part that weights by angle uses it).
#pragma once

#include <litbake/normals.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake {

// The interior angle between edges e1 and e2 of a corner (or between any two
// vectors, such as two face normals), in radians: atan2(|e1 x e2|, e1 . e2),
// accurate near 0 and pi (acos of the normalized dot product is not) and
// needing no unit vectors. `cross_length` is |e1 x e2| where the caller has
// it already.
inline double corner_angle(const glm::dvec3& e1, const glm::dvec3& e2, double cross_length) {
  return std::atan2(cross_length, glm::dot(e1, e2));
}
inline double corner_angle(const glm::dvec3& e1, const glm::dvec3& e2) {
  return corner_angle(e1, e2, glm::length(glm::cross(e1, e2)));
}

// Scales a vector into a range where its length can be computed (for 1e-30 or
// 1e30 sized triangles the cross product under- or overflows even in double).
inline glm::dvec3 rescaled(const glm::dvec3& v) {
  const double m = std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  return m > 0.0 && std::isfinite(m) ? v / m : v;
}

// v / |v|, or (0, 0, 0) where the length is zero or not finite.
inline glm::dvec3 unit_or_zero(const glm::dvec3& v) {
  const double l = glm::length(v);
  return l > 0.0 && std::isfinite(l) ? v / l : glm::dvec3(0.0);
}

// Per triangle: the unit face normal ((0,0,0) if degenerate) and one weight
// per corner for the chosen weighting (0 on degenerate faces).
struct FaceWeights {
  std::vector<glm::dvec3> face;          // 1 per triangle
  std::vector<double> weight;            // 3 per triangle
  std::vector<unsigned char> degenerate; // 1 per triangle
};

// `positions`: 3 floats per vertex, every vertex `tris` uses.
FaceWeights compute_face_weights(const float* positions, const std::vector<std::uint32_t>& tris, NormalWeighting w);

// Sums the weighted face normals per vertex; counts degenerate faces and
// fallback / unused vertices into `stats`.
std::vector<float> vertex_normals_from_weights(std::size_t vertex_count, const std::vector<std::uint32_t>& tris,
                                               const FaceWeights& fw, NormalStats& stats);

namespace detail {

// compute_face_normals, compute_vertex_normals and count_degenerate_triangles
// (normals.h) on borrowed positions, 3 floats per vertex for `vertex_count`
// vertices: the public functions are these on their vector's data. Exported
// by a shared litbake for litbake_openmesh, which lights an OpenMesh mesh's
// own points (docs/library.md).
[[gnu::visibility("default")]] std::vector<float> compute_face_normals(const float* positions,
                                                                      const std::vector<std::uint32_t>& tris,
                                                                      NormalStats& stats);
[[gnu::visibility("default")]] std::vector<float> compute_vertex_normals(const float* positions,
                                                                        std::size_t vertex_count,
                                                                        const std::vector<std::uint32_t>& tris,
                                                                        NormalWeighting w, NormalStats& stats);
[[gnu::visibility("default")]] std::size_t count_degenerate_triangles(const float* positions,
                                                                     const std::vector<std::uint32_t>& tris);
// compute_crease_normals (normals.h) on borrowed positions likewise, for the
// bake, which lights borrowed arrays (src/bake/engine.h).
CornerNormals compute_crease_normals(const float* positions, std::size_t vertex_count,
                                     const std::vector<std::uint32_t>& tris, NormalWeighting w, double crease_degrees,
                                     NormalStats& stats);

}  // namespace detail
}  // namespace litbake

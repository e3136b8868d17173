// rays/bounce.h: diffuse inter-reflection from traced gather rays
// (docs/lighting-model.md, "Bounces"). compute_visibility (rays.h) traces
// each receiver's gather rays once; the bounces are then Jacobi iterations
// of vertex radiosity over those hits, each a pass over contiguous arrays:
//
//   G_k(r) = (1 / M) * sum over r's M rays of what ray j sees: the light
//            leaving the hit side, interpolated over the hit triangle from
//            its corners' L_{k-1} with the hit's barycentric weights; the
//            environment where the ray hits nothing; black on a side no
//            output vertex lights;
//   L_k(v) = L_0(v) + rho(v) * G_k(v),  L_0 = emission + direct diffuse;
//
// (with the emitting triangles sampled directly, G_k's emitted part is
// estimated once by the rays stage, GatherHits::emitted, and the rays see
// L_{k-1} less its emission),
// and the bake adds rho * G_N to each vertex's colour. Internal.
#pragma once

#include <litbake/rays.h>

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake::detail {

// The vertices whose light leaves each side of each geometry triangle:
// front[3 t + k] and back[3 t + k] are the output vertices at corner k of
// triangle t as seen from its front and its back, or kNoSide where no output
// vertex lights that side (nothing leaves it).
struct BounceSides {
  static constexpr std::uint32_t kNoSide = GatherEmission::kNoSide;
  std::vector<std::uint32_t> front, back;
};

// Adds to `sum` what one gather ray sees: the light leaving the side of
// `triangle` (GatherHits' entry, with its back flag) that it hit,
// interpolated at barycentrics (u, v) from its corners' `leaving` (3 per
// vertex), less their `emitted` where that is given (the emitters sampled
// directly, GatherHits::emitted); the environment where it hit nothing
// (GatherHits::miss); nothing (black) on a side no vertex lights.
inline void add_hit_light(const BounceSides& sides, const std::vector<double>& leaving, const glm::dvec3& environment,
                          std::uint32_t triangle, double u, double v, glm::dvec3& sum,
                          const std::vector<double>* emitted = nullptr) {
  if (triangle == GatherHits::miss) {
    sum += environment;
    return;
  }
  const std::size_t t = triangle & ~GatherHits::back;
  const std::uint32_t* corner = ((triangle & GatherHits::back) ? sides.back.data() : sides.front.data()) + 3 * t;
  if (corner[0] == BounceSides::kNoSide) return;
  const double w[3] = {1.0 - u - v, u, v};
  for (int k = 0; k < 3; ++k) {
    const double* l = &leaving[3 * std::size_t(corner[k])];
    sum += w[k] * glm::dvec3(l[0], l[1], l[2]);
    if (emitted) {
      const double* e = &(*emitted)[3 * std::size_t(corner[k])];
      sum -= w[k] * glm::dvec3(e[0], e[1], e[2]);
    }
  }
}

// What one gather ray of `receiver` brings back for adaptive gathering
// (GatherEstimate::value): its reflectance `rho` (3 per receiver) times the
// light leaving its hit (add_hit_light), and where the emitters are sampled
// (`emitted`, the ray's share of the emitted light) that share plus the
// light leaving the hit less the vertices' `emission`. The bake's estimate
// and the error tools' truth both take it.
inline void gather_ray_value(const BounceSides& sides, const std::vector<double>& leaving,
                             const std::vector<double>& emission, const glm::dvec3& environment,
                             const std::vector<double>& rho, std::uint32_t receiver, std::uint32_t triangle, float u,
                             float v, const double* emitted, float rgb[3]) {
  glm::dvec3 light = emitted ? glm::dvec3(emitted[0], emitted[1], emitted[2]) : glm::dvec3(0.0);
  add_hit_light(sides, leaving, environment, triangle, u, v, light, emitted ? &emission : nullptr);
  for (int k = 0; k < 3; ++k) rgb[k] = float(rho[3 * std::size_t(receiver) + k] * light[k]);
}

// G for every receiver (3 each, RGB) from the light leaving the vertices
// (`leaving`, 3 per vertex of `sides`). Where the emitters were sampled
// directly (hits.emitted not empty), G is the receiver's emitted light
// (GatherHits::emitted) plus the mean of what its rays see less the
// vertices' `emission` (3 per vertex), so that no emitted light is counted
// twice. Parallel over receivers.
void gather_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& leaving,
                  const std::vector<double>& emission, const glm::vec3& environment, std::vector<double>& gathered);

// The bounce light of `bounces` bounces, rho * G_N per receiver (3 per
// receiver), where the receivers are the vertices of `sides` themselves:
// `direct` is L_0 (3 per vertex), `albedo` rho (3 per vertex, in [0, 1]),
// `emission` the part of L_0 they emit (3 per vertex, gather_light).
std::vector<double> bounce_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& direct,
                                 const std::vector<double>& albedo, const std::vector<double>& emission,
                                 const glm::vec3& environment, int bounces);

}  // namespace litbake::detail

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
// and the bake adds rho * G_N to each vertex's colour. Internal.
#pragma once

#include <litbake/rays.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace litbake::detail {

// The vertices whose light leaves each side of each geometry triangle:
// front[3 t + k] and back[3 t + k] are the output vertices at corner k of
// triangle t as seen from its front and its back, or kNoSide where no output
// vertex lights that side (nothing leaves it).
struct BounceSides {
  static constexpr std::uint32_t kNoSide = 0xffffffffu;
  std::vector<std::uint32_t> front, back;
};

// G for every receiver (3 floats each, RGB) from the light leaving the
// vertices (`leaving`, 3 per vertex of `sides`). Parallel over receivers.
void gather_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& leaving,
                  const glm::vec3& environment, std::vector<double>& gathered);

// The bounce light of `bounces` bounces, rho * G_N per receiver (3 per
// receiver), where the receivers are the vertices of `sides` themselves:
// `direct` is L_0 (3 per vertex), `albedo` rho (3 per vertex, in [0, 1]).
std::vector<double> bounce_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& direct,
                                 const std::vector<double>& albedo, const glm::vec3& environment, int bounces);

}  // namespace litbake::detail

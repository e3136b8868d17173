// rays/bounce.cpp: the bounce iterations of rays/bounce.h.
#include "rays/bounce.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cassert>

namespace litbake::detail {

void gather_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& leaving,
                  const std::vector<double>& emission, const glm::vec3& environment, std::vector<double>& gathered) {
  const std::size_t receivers = hits.receivers();
  gathered.assign(3 * receivers, 0.0);
  if (!receivers) return;
  const glm::dvec3 env(environment);
  const bool sampled = !hits.emitted.empty();
  assert(!sampled || (hits.emitted.size() == 3 * receivers && emission.size() == leaving.size()));
  const std::vector<double>* less = sampled ? &emission : nullptr;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, receivers, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      glm::dvec3 sum(0.0);
      const std::uint64_t e0 = hits.begin(i), e1 = hits.end(i);
      for (std::uint64_t e = e0; e < e1; ++e)
        add_hit_light(sides, leaving, env, hits.triangle[e], hits.uv[2 * e], hits.uv[2 * e + 1], sum, less);
      if (e1 > e0) sum /= double(e1 - e0);
      if (sampled) sum += glm::dvec3(hits.emitted[3 * i], hits.emitted[3 * i + 1], hits.emitted[3 * i + 2]);
      gathered[3 * i] = sum.x;
      gathered[3 * i + 1] = sum.y;
      gathered[3 * i + 2] = sum.z;
    }
  });
}

std::vector<double> bounce_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& direct,
                                 const std::vector<double>& albedo, const std::vector<double>& emission,
                                 const glm::vec3& environment, int bounces) {
  assert(direct.size() == albedo.size());
  std::vector<double> leaving = direct, gathered;
  for (int k = 1; k <= bounces; ++k) {
    if (k > 1) {
      // L_{k-1} = L_0 + rho * G_{k-1}.
      tbb::parallel_for(std::size_t(0), leaving.size(), std::size_t(4096), [&](std::size_t b) {
        const std::size_t end = std::min(leaving.size(), b + 4096);
        for (std::size_t i = b; i < end; ++i) leaving[i] = direct[i] + albedo[i] * gathered[i];
      });
    }
    gather_light(hits, sides, leaving, emission, environment, gathered);
  }
  for (std::size_t i = 0; i < gathered.size(); ++i) gathered[i] *= albedo[i];
  return gathered;
}

}  // namespace litbake::detail

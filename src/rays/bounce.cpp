// rays/bounce.cpp: the bounce iterations of rays/bounce.h.
#include "rays/bounce.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cassert>

namespace litbake::detail {

void gather_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& leaving,
                  const glm::vec3& environment, std::vector<double>& gathered) {
  const std::size_t per = std::size_t(hits.samples);
  const std::size_t receivers = per ? hits.triangle.size() / per : 0;
  gathered.assign(3 * receivers, 0.0);
  if (!per) return;
  const glm::dvec3 env(environment);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, receivers, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      glm::dvec3 sum(0.0);
      for (std::size_t e = i * per; e < (i + 1) * per; ++e) {
        const std::uint32_t hit = hits.triangle[e];
        if (hit == GatherHits::miss) {
          sum += env;
          continue;
        }
        const std::size_t t = hit & ~GatherHits::back;
        const std::uint32_t* corner = ((hit & GatherHits::back) ? sides.back.data() : sides.front.data()) + 3 * t;
        if (corner[0] == BounceSides::kNoSide) continue;
        const double u = hits.uv[2 * e], v = hits.uv[2 * e + 1], w[3] = {1.0 - u - v, u, v};
        for (int k = 0; k < 3; ++k) {
          const double* l = &leaving[3 * std::size_t(corner[k])];
          sum += w[k] * glm::dvec3(l[0], l[1], l[2]);
        }
      }
      sum /= double(per);
      gathered[3 * i] = sum.x;
      gathered[3 * i + 1] = sum.y;
      gathered[3 * i + 2] = sum.z;
    }
  });
}

std::vector<double> bounce_light(const GatherHits& hits, const BounceSides& sides, const std::vector<double>& direct,
                                 const std::vector<double>& albedo, const glm::vec3& environment, int bounces) {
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
    gather_light(hits, sides, leaving, environment, gathered);
  }
  for (std::size_t i = 0; i < gathered.size(); ++i) gathered[i] *= albedo[i];
  return gathered;
}

}  // namespace litbake::detail

// base/unit_vector.h: a unit vector that float alone cannot always form.
// Internal.
#pragma once

#include <glm/glm.hpp>

#include <cfloat>

namespace litbake::detail {

// glm::normalize(v), but formed in double where v's squared length leaves
// float's normal range: a vector as long as 1e20 (the square overflows to
// infinity, and glm::normalize gives 0 or NaN) or as short as 1e-20 (it
// underflows to a subnormal or 0). The zero vector gives NaN, as
// glm::normalize does.
inline glm::vec3 unit_vector(const glm::vec3& v) {
  const float l2 = glm::dot(v, v);
  if (l2 >= FLT_MIN && l2 <= FLT_MAX) return glm::normalize(v);
  return glm::vec3(glm::normalize(glm::dvec3(v)));
}

}  // namespace litbake::detail

// Deterministic random lighting state for the kernel tests (fixed seeds).
#pragma once

#include <litbake/scene.h>

#include <glm/glm.hpp>

#include <random>

namespace litbake::test {

struct Rng {
  std::mt19937 g;
  explicit Rng(unsigned seed) : g(seed) {}
  float u(float a, float b) { return std::uniform_real_distribution<float>(a, b)(g); }
  int i(int a, int b) { return std::uniform_int_distribution<int>(a, b)(g); }
  bool coin(double p = 0.5) { return std::bernoulli_distribution(p)(g); }
  glm::vec4 color(float lo = -0.2f, float hi = 1.3f) { return {u(lo, hi), u(lo, hi), u(lo, hi), u(0, 1)}; }
  glm::vec3 dir() {
    glm::vec3 v;
    do v = {u(-1, 1), u(-1, 1), u(-1, 1)};
    while (glm::length(v) < 0.1f || glm::length(v) > 1.0f);
    return glm::normalize(v);
  }
};

inline Material random_material(Rng& r) {
  Material m;
  m.emission = r.coin(0.3) ? r.color(-0.2f, 0.5f) : glm::vec4(0, 0, 0, 1);
  m.ambient = r.color();
  m.diffuse = r.color();
  m.specular = r.coin(0.8) ? r.color() : glm::vec4(0, 0, 0, 1);
  const int k = r.i(0, 4);
  m.shininess = k == 0 ? 0.0f : k == 1 ? 128.0f : k == 2 ? r.u(0.0f, 1.0f) : r.u(0, 128);
  return m;
}

}  // namespace litbake::test

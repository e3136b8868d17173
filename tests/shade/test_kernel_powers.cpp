// The spot factor (max(0, d . s))^e and the specular (n . h)^s of every
// exponent OpenGL allows, [0, 128]: each integer (the kernels' square and
// multiply: in float up to 32, in double above for the exact variant,
// src/shade/lighting_simd.cpp PowInt / PowIntWide) and fractional ones
// (exp / log), against the double reference, for the exact, double and scalar
// variants on every SIMD target this CPU supports. Bounds are those of
// test_kernel_vs_reference.cpp (exact, scalar: 3e-5; double: 2e-7), on a
// scene where the power is most of the colour: one positional spotlight
// with attenuation and a local viewer, white specular, no ambient.
#include <litbake/lighting.h>
#include <litbake/scene.h>

#include "reference/reference_lighting.h"
#include "shade/simd_targets.h"
#include "support/test_random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace litbake;

namespace {

Scene power_scene(float exponent) {
  Scene s;
  s.light_model.local_viewer = true;
  s.light_model.ambient = {0, 0, 0, 1};
  Light l;
  l.position = {0.3f, 2.5f, 0.4f, 1.0f};
  l.spot_direction = {-0.1f, -1.0f, -0.15f};
  l.spot_cutoff = 70.0f;
  l.spot_exponent = exponent;
  l.linear_attenuation = 0.05f;
  l.ambient = {0, 0, 0, 1};
  l.diffuse = {0.3f, 0.2f, 0.1f, 1};
  l.specular = {1, 1, 1, 1};
  s.lights = {l};
  s.material.ambient = {0, 0, 0, 1};
  s.material.diffuse = {0.5f, 0.5f, 0.5f, 1};
  s.material.specular = {1, 1, 1, 1};
  s.material.shininess = exponent;
  return s;
}

// Vertices below the light, normals spread around the direction to it, so
// that n . h covers (0, 1] with many near 1 (where x^128 is not negligible).
struct Vertices {
  std::vector<float> P, N;
  std::size_t n = 0;
};

Vertices power_vertices(std::size_t n, unsigned seed) {
  test::Rng r(seed);
  Vertices v;
  v.n = n;
  v.P.resize(3 * n);
  v.N.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 p(r.u(-1, 1), r.u(-0.5f, 0.5f), r.u(-1, 1));
    const glm::vec3 to_light = glm::normalize(glm::vec3(0.3f, 2.5f, 0.4f) - p);
    const glm::vec3 to_eye = glm::normalize(-p);
    const glm::vec3 h = glm::normalize(to_light + to_eye);
    const glm::vec3 nn = glm::normalize(h + r.dir() * r.u(0.0f, 0.6f));
    for (int c = 0; c < 3; ++c) {
      v.P[3 * i + c] = p[c];
      v.N[3 * i + c] = nn[c];
    }
  }
  return v;
}

double bound(KernelVariant v) { return v == KernelVariant::double_precision ? 2e-7 : 3e-5; }

// The largest difference from the reference over the vertices away from a
// discontinuity; `compared` counts them.
double max_error(const Scene& s, const Vertices& v, KernelVariant variant, std::size_t& compared) {
  PreparedLighting L;
  EXPECT_TRUE(prepare_lighting(s, L).ok);
  std::vector<float> out(4 * v.n);
  ShadeOptions o;
  o.variant = variant;
  shade_vertices(L, s.material, s.back(), VertexArrays{v.P.data(), v.N.data(), nullptr, v.n}, o, out.data());
  double worst = 0.0;
  compared = 0;
  for (std::size_t i = 0; i < v.n; ++i) {
    const glm::dvec3 p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]), nn(v.N[3 * i], v.N[3 * i + 1], v.N[3 * i + 2]);
    if (ref::near_discontinuity(s, p, nn, false)) continue;
    const glm::dvec4 ref = ref::final_color(s, ref::light_vertex(s, p, nn, nullptr, false));
    for (int c = 0; c < 4; ++c) worst = std::max(worst, std::fabs(double(out[4 * i + c]) - ref[c]));
    ++compared;
  }
  return worst;
}

void check_exponents(const std::vector<float>& exponents) {
  const Vertices v = power_vertices(1000, 2026);
  for (const std::string& target : lighting_simd_targets()) {
    ASSERT_TRUE(set_lighting_simd_target(target));
    for (KernelVariant variant :
         {KernelVariant::exact_float, KernelVariant::double_precision, KernelVariant::scalar_float}) {
      double worst = 0.0;
      for (float e : exponents) {
        std::size_t compared = 0;
        const double err = max_error(power_scene(e), v, variant, compared);
        EXPECT_GT(compared, v.n / 2) << "exponent " << e;
        EXPECT_LE(err, bound(variant)) << kernel_variant_name(variant) << " on " << target << ", exponent " << e;
        worst = std::max(worst, err);
      }
      std::printf("powers: %-6s on %-6s max %.3g over %zu exponents\n", kernel_variant_name(variant), target.c_str(),
                  worst, exponents.size());
    }
  }
  ASSERT_TRUE(set_lighting_simd_target(""));
}

}  // namespace

TEST(KernelPowers, EveryIntegerExponentMatchesReference) {
  std::vector<float> exponents;
  for (int k = 0; k <= 128; ++k) exponents.push_back(float(k));
  check_exponents(exponents);
}

TEST(KernelPowers, FractionalExponentsMatchReference) {
  check_exponents({0.25f, 0.5f, 1.5f, 7.3f, 31.9f, 32.5f, 64.75f, 100.1f, 127.5f, 127.99f});
}

// The powers are large where n . h and the spot's d . s are near 1: the
// vertices above keep a tenth of the spot and specular product (the scene's
// colour without its diffuse term) above 1e-3 even at exponent 128, so the
// comparisons measure the powers, not zeros.
TEST(KernelPowers, HighExponentHighlightIsVisible) {
  const Vertices v = power_vertices(1000, 2026);
  Scene s = power_scene(128.0f);
  s.lights[0].diffuse = {0, 0, 0, 1};
  std::size_t lit = 0;
  for (std::size_t i = 0; i < v.n; ++i) {
    const glm::dvec3 p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]), nn(v.N[3 * i], v.N[3 * i + 1], v.N[3 * i + 2]);
    const ref::Color c = ref::light_vertex(s, p, nn, nullptr, false);
    if (ref::final_color(s, c).g > 1e-3) ++lit;
  }
  EXPECT_GT(lit, v.n / 10);
}

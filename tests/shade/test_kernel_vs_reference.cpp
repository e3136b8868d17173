// The production kernel against the double-precision reference on random
// vertices and random scenes (fixed seeds). The tolerance, 3e-5 per channel,
// is twice the ~1.5e-5 that float32 evaluation of the equation differs from
// double; vertices within 1e-4 of a discontinuity (n.VP = 0, the cone edge,
// n.h = 0 with shininess < 1) can land on either side in float and are
// counted apart, not compared.
#include <litbake/lighting.h>
#include <litbake/scene.h>

#include "reference/reference_lighting.h"
#include "shade/simd_targets.h"
#include "support/test_random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <cstring>
#include <string>
#include <tbb/global_control.h>

using namespace litbake;

namespace {

using test::Rng;
using test::random_material;

// Scenes here have at least one light: test::random_scene(r, 1).
using ref::near_discontinuity;

}  // namespace

TEST(KernelVsReference, RandomScenesAndVertices) {
  Rng r(20261215);
  double max_diff = 0.0, sum_diff = 0.0;
  std::size_t compared = 0, skipped = 0, ill_conditioned = 0;
  double max_rel = 0.0;
  for (int scene_i = 0; scene_i < 300; ++scene_i) {
    const Scene s = test::random_scene(r, 1);
    PreparedLighting L;
    ASSERT_TRUE(prepare_lighting(s, L).ok);
    const std::size_t n = 1000;
    std::vector<float> P(3 * n), N(3 * n), C(4 * n), out(4 * n), out_b(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 p(r.u(-2, 2), r.u(-2, 2), r.u(-2, 2));
      const glm::vec3 nn = r.dir() * (s.normalize ? r.u(0.5f, 2.0f) : 1.0f);
      for (int c = 0; c < 3; ++c) { P[3 * i + c] = p[c]; N[3 * i + c] = nn[c]; }
      const glm::vec4 col = r.color(0, 1);
      for (int c = 0; c < 4; ++c) C[4 * i + c] = col[c];
    }
    VertexArrays va{P.data(), N.data(), C.data(), n};
    for (int side = 0; side < 2; ++side) {
      ShadeOptions o;
      o.side = side == 0 ? Side::front : Side::back;
      shade_vertices(L, s.material, s.back(), va, o, out.data());
      for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 p(P[3 * i], P[3 * i + 1], P[3 * i + 2]), nn(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
        if (near_discontinuity(s, p, nn, side == 1)) { ++skipped; continue; }
        const glm::dvec4 col(C[4 * i], C[4 * i + 1], C[4 * i + 2], C[4 * i + 3]);
        const ref::Color rc = ref::light_vertex(s, p, nn, &col, side == 1);
        const glm::dvec4 ref = ref::final_color(s, rc);
        for (int c = 0; c < 4; ++c) {
          const double d = std::fabs(double(out[4 * i + c]) - ref[c]);
          // 3e-5 absolute while the terms are of moderate size (sum of their
          // absolute values <= 8). Beyond that (non-unit normals raised to a
          // high shininess, colours far above one, cancelling against
          // negative colours) float's rounding grows with the terms, as any
          // float evaluation's does: the bound is then 1e-5 times that sum.
          // Such channels are counted and reported.
          const double scale = std::max(1.0, rc.magnitude[c]);
          if (rc.magnitude[c] > 8.0) ++ill_conditioned;
          else { max_diff = std::max(max_diff, d); sum_diff += d; }
          max_rel = std::max(max_rel, d / scale);
          ASSERT_LE(d, (rc.magnitude[c] > 8.0 ? 1e-5 * scale : 3e-5)) << "scene " << scene_i << " vertex " << i << " side " << side << " channel " << c
                             << ": kernel " << out[4 * i + c] << " reference " << ref[c] << "\n"
                             << scene_to_json(s);
        }
        ++compared;
      }
    }
  }
  std::printf("kernel vs double reference: %zu vertices, max %.3g, mean %.3g per channel (well-conditioned); "
              "%zu near discontinuities; %zu channels with term magnitude > 8; max diff / max(1, magnitude) %.3g\n",
              compared, max_diff, sum_diff / (4.0 * compared), skipped, ill_conditioned, max_rel);
  EXPECT_LT(double(skipped) / double(compared + skipped), 0.05);
}

TEST(KernelVsReference, FacingSideMatchesReference) {
  Rng r(7);
  for (int k = 0; k < 50; ++k) {
    Scene s = test::random_scene(r, 1);
    s.light_model.two_side = true;
    PreparedLighting L;
    ASSERT_TRUE(prepare_lighting(s, L).ok);
    const std::size_t n = 500;
    std::vector<float> P(3 * n), N(3 * n), out(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 p(r.u(-2, 2), r.u(-2, 2), r.u(-2, 2)), nn = r.dir();
      for (int c = 0; c < 3; ++c) { P[3 * i + c] = p[c]; N[3 * i + c] = nn[c]; }
    }
    shade_vertices(L, s.material, s.back(), VertexArrays{P.data(), N.data(), nullptr, n}, ShadeOptions{}, out.data());
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3 p(P[3 * i], P[3 * i + 1], P[3 * i + 2]), nn(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
      const bool back = ref::shows_back(s, p, nn);
      if (near_discontinuity(s, p, nn, back) || near_discontinuity(s, p, nn, !back)) continue;
      const glm::dvec4 ref = ref::final_color(s, ref::light_vertex(s, p, nn, nullptr, back));
      for (int c = 0; c < 4; ++c) ASSERT_NEAR(out[4 * i + c], ref[c], 3e-5) << "scene " << k << " vertex " << i;
    }
  }
}

TEST(KernelVsReference, BitIdenticalForAnyThreadCount) {
  Rng r(99);
  const Scene s = test::random_scene(r, 1);
  PreparedLighting L;
  ASSERT_TRUE(prepare_lighting(s, L).ok);
  const std::size_t n = 200000;
  std::vector<float> P(3 * n), N(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 p(r.u(-2, 2), r.u(-2, 2), r.u(-2, 2)), nn = r.dir();
    for (int c = 0; c < 3; ++c) { P[3 * i + c] = p[c]; N[3 * i + c] = nn[c]; }
  }
  std::vector<std::vector<float>> outs;
  for (int threads : {1, 2, 7}) {
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<float> out(4 * n);
    shade_vertices(L, s.material, s.back(), VertexArrays{P.data(), N.data(), nullptr, n}, ShadeOptions{}, out.data());
    outs.push_back(std::move(out));
  }
  EXPECT_EQ(0, std::memcmp(outs[0].data(), outs[1].data(), outs[0].size() * 4));
  EXPECT_EQ(0, std::memcmp(outs[0].data(), outs[2].data(), outs[0].size() * 4));
}

// The half vector's square and the light's distance leave float's range: a
// positional light 1e19 away (squared distance 1e38, in range) behind the
// eye, where delta + |delta| to_eye, twice delta, has the squared length 4e38
// (past float's 3.4e38), and normals 1e20 long without GL_NORMALIZE, where
// (n . h')^2 overflows. The SIMD kernel hands such lanes to the scalar one;
// every colour is finite and the reference's within 3e-5 (after the clamp)
// wherever the double reference is finite.
// The lane along the axis (vertex (-1, 0, 0), normal +x) sees n . h = 1: its
// specular term is exactly the light's 1 x the material's 0.5. On every SIMD
// target the CPU has.
TEST(KernelVsReference, HalfVectorsOutOfFloatsRangeMatchTheReference) {
  Rng r(5);
  for (const std::string& target : lighting_simd_targets()) {
    ASSERT_TRUE(set_lighting_simd_target(target));
    for (const bool long_normals : {false, true}) {
      for (const float distance : {1e19f, 1e18f, 3.0f}) {
        Scene s;
        s.light_model.ambient = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
        s.light_model.local_viewer = true;
        s.material = Material{glm::vec4(0.0f), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f),
                              glm::vec4(0.0f, 0.0f, 0.0f, 1.0f), 16.0f};
        Light l;
        l.position = glm::vec4(distance, 0.0f, 0.0f, 1.0f);
        l.specular = glm::vec4(1.0f);
        s.lights = {l};
        s.normalize = false;
        PreparedLighting L;
        ASSERT_TRUE(prepare_lighting(s, L).ok);
        const std::size_t n = 64;
        const float scale = long_normals ? 1e20f : 1.0f;
        std::vector<float> P(3 * n), N(3 * n), out(4 * n);
        for (std::size_t i = 0; i < n; ++i) {
          glm::vec3 p(r.u(-2, 2), r.u(-2, 2), r.u(-2, 2)), nn = r.dir();
          if (i % 16 == 5) p = glm::vec3(-1.0f, 0.0f, 0.0f), nn = glm::vec3(1.0f, 0.0f, 0.0f);
          for (int c = 0; c < 3; ++c) { P[3 * i + c] = p[c]; N[3 * i + c] = scale * nn[c]; }
        }
        shade_vertices(L, s.material, s.back(), VertexArrays{P.data(), N.data(), nullptr, n}, ShadeOptions{},
                       out.data());
        for (std::size_t i = 0; i < n; ++i) {
          const glm::dvec3 p(P[3 * i], P[3 * i + 1], P[3 * i + 2]), nn(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
          for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(out[4 * i + c]));
          if (i % 16 == 5 && !long_normals) {
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(out[4 * i + c], 0.5f, 3e-6) << target << " distance " << distance;
          }
          if (near_discontinuity(s, p, nn, false)) continue;
          const glm::dvec4 ref = ref::final_color(s, ref::light_vertex(s, p, nn, nullptr, false));
          for (int c = 0; c < 4; ++c) {
            if (!std::isfinite(ref[c])) continue;  // (1e20)^16 overflows double too, and infinity times 0 is NaN there
            ASSERT_NEAR(out[4 * i + c], ref[c], 3e-5) << target << " distance " << distance << " long normals "
                                                       << long_normals << " vertex " << i << " channel " << c;
          }
        }
      }
    }
  }
  set_lighting_simd_target("");
}

// Numerical stress suite: odd geometry, extreme scales, degenerate
// lights and views. Every case states the behaviour it must have in the
// comment above it: always finite output (colours in [0, 1] when clamped),
// the value OpenGL's equation gives where it is defined (the double reference
// in tests/reference, or a value derived by hand), and litbake's documented
// choice where OpenGL leaves the result undefined (docs/robustness.md).
//
// Every kernel case runs with every ShadeOptions::variant and with 1 and 2
// threads (kRuns); the bake cases run bake_mesh with 1 and 2 threads and then
// push the baked vertices through every variant.
//
// Default scene used by the hand values: global ambient 0.2, material ambient
// 0.2 and diffuse 0.8, so a vertex lit head-on by light 0 (directional +z,
// white) is 0.2 * 0.2 + 0.8 = 0.84, and an unlit one is 0.04.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/lighting.h>

#include "shade/simd_targets.h"
#include <litbake/normals.h>
#include <litbake/scene.h>

#include "reference/reference_lighting.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace litbake;

namespace {

struct KRun {
  KernelVariant variant;
  int threads;
  std::string target;  // SIMD target ("": the default, the best one)
};

// Every variant with 1 and 2 threads on the default SIMD target, and with one
// thread on each other target this CPU has (a target's approximate
// instructions differ: Highway's scalar 1/0 is 0, x86's is inf).
std::vector<KRun> all_runs() {
  std::vector<KRun> r;
  const std::vector<std::string> targets = lighting_simd_targets();
  for (KernelVariant v : {KernelVariant::exact_float, KernelVariant::double_precision, KernelVariant::fast_float,
                          KernelVariant::scalar_float}) {
    for (int t : {1, 2}) r.push_back({v, t, ""});
    if (v == KernelVariant::scalar_float) continue;  // no SIMD
    for (std::size_t k = 1; k < targets.size(); ++k) r.push_back({v, 1, targets[k]});
  }
  return r;
}
const std::vector<KRun> kRuns = all_runs();

std::string run_name(const KRun& r) {
  return std::string(kernel_variant_name(r.variant)) + "/" + std::to_string(r.threads) + "t" +
         (r.target.empty() ? "" : "/" + r.target);
}

// Absolute tolerance per variant for well-conditioned values (the bounds of
// test_kernel_variants.cpp); beyond a term magnitude of 1 it is relative.
double tol(KernelVariant v) {
  switch (v) {
    case KernelVariant::double_precision: return 1e-6;
    case KernelVariant::fast_float: return 1e-2;
    default: return 5e-5;
  }
}

struct Verts {
  std::vector<float> P, N, C;  // C empty = no colour array
  std::size_t size() const { return P.size() / 3; }
  void add(glm::vec3 p, glm::vec3 n) {
    P.insert(P.end(), {p.x, p.y, p.z});
    N.insert(N.end(), {n.x, n.y, n.z});
  }
};

// Shades with one run and checks the promise every output keeps: finite,
// and in [0, 1] when clamped.
std::vector<float> shade(const Scene& s, const Verts& v, const KRun& r, bool clamp = true, Side side = Side::facing) {
  PreparedLighting L;
  const Status st = prepare_lighting(s, L);
  EXPECT_TRUE(st.ok) << st.message;
  std::vector<float> out(4 * v.size(), -7.0f);
  tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(r.threads));
  VertexArrays va{v.P.data(), v.N.data(), v.C.empty() ? nullptr : v.C.data(), v.size()};
  ShadeOptions o;
  o.clamp = clamp;
  o.side = side;
  o.variant = r.variant;
  EXPECT_TRUE(set_lighting_simd_target(r.target)) << r.target;
  shade_vertices(L, s.material, s.back(), va, o, out.data());
  set_lighting_simd_target("");
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(std::isfinite(out[i])) << run_name(r) << " vertex " << i / 4 << " channel " << i % 4 << " = " << out[i];
    if (clamp) {
      EXPECT_TRUE(out[i] >= 0.0f && out[i] <= 1.0f) << run_name(r) << " value " << out[i];
    }
  }
  return out;
}

// The double reference's colour for vertex i.
glm::dvec4 reference(const Scene& s, const Verts& v, std::size_t i, bool clamp, double* magnitude = nullptr) {
  const glm::dvec3 p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]), n(v.N[3 * i], v.N[3 * i + 1], v.N[3 * i + 2]);
  glm::dvec4 col(1.0);
  if (!v.C.empty()) col = glm::dvec4(v.C[4 * i], v.C[4 * i + 1], v.C[4 * i + 2], v.C[4 * i + 3]);
  const bool back = ref::shows_back(s, p, n);
  const ref::Color c = ref::light_vertex(s, p, n, v.C.empty() ? nullptr : &col, back);
  if (magnitude) *magnitude = std::max({c.magnitude.x, c.magnitude.y, c.magnitude.z, c.magnitude.w});
  return ref::final_color(s, c, clamp);
}

// Every run against the reference (every vertex, every channel).
void expect_reference(const Scene& s, const Verts& v, const std::string& what, bool clamp = true,
                      double extra_tol = 0.0) {
  for (const KRun& r : kRuns) {
    const std::vector<float> out = shade(s, v, r, clamp);
    for (std::size_t i = 0; i < v.size(); ++i) {
      double mag = 0.0;
      const glm::dvec4 want = reference(s, v, i, clamp, &mag);
      const double bound = tol(r.variant) * std::max(1.0, clamp ? 1.0 : mag) + extra_tol;
      for (int c = 0; c < 4; ++c) {
        ASSERT_TRUE(std::isfinite(want[c])) << what << ": the reference is not finite here; use a hand value";
        ASSERT_NEAR(out[4 * i + c], want[c], bound)
            << what << " " << run_name(r) << " vertex " << i << " channel " << c;
      }
    }
  }
}

// Every run against one hand-derived RGBA per vertex.
void expect_values(const Scene& s, const Verts& v, const std::vector<glm::vec4>& want, const std::string& what,
                   bool clamp = true) {
  ASSERT_EQ(want.size(), v.size());
  for (const KRun& r : kRuns) {
    const std::vector<float> out = shade(s, v, r, clamp);
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 4; ++c)
        // Hand values take unit vectors as exact; float inputs are within 1e-7 of them.
        EXPECT_NEAR(out[4 * i + c], want[i][c], std::max(tol(r.variant), 2e-5) * std::max(1.0f, std::fabs(want[i][c])))
            << what << " " << run_name(r) << " vertex " << i << " channel " << c;
  }
}

Light positional(glm::vec3 p) {
  Light l = Light::light0();
  l.position = glm::vec4(p, 1.0f);
  return l;
}

Scene one_light(const Light& l) {
  Scene s;
  s.lights = {l};
  return s;
}

glm::mat4 translate(glm::vec3 t) {
  glm::mat4 m(1.0f);
  m[3] = glm::vec4(t, 1.0f);
  return m;
}

// --- bake-level helpers ------------------------------------------------------

Mesh soup(const std::vector<glm::vec3>& pos, const std::vector<std::uint32_t>& tris) {
  Mesh m;
  for (const glm::vec3& p : pos) m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
  m.triangles = tris;
  for (std::size_t t = 0; t < tris.size() / 3; ++t) m.triangle_source.push_back(std::uint32_t(t));
  m.counts.file_vertices = pos.size();
  m.counts.file_faces = tris.size() / 3;
  return m;
}

// bake_mesh with 1 and 2 threads (identical results), every face kept, every
// number finite; then the baked vertices through every variant.
BakeResult bake(const Mesh& m, const Scene& s, Shading sh = Shading::smooth, NormalSource ns = NormalSource::automatic) {
  BakeResult first;
  for (int threads : {1, 2}) {
    BakeOptions o;
    o.threads = threads;
    o.shading = sh;
    o.normals = ns;
    BakeResult r;
    const Status st = bake_mesh(m, s, o, r);
    EXPECT_TRUE(st.ok) << st.message;
    EXPECT_EQ(r.mesh.triangle_count(), m.triangle_count()) << "a face was lost";
    for (float x : r.mesh.colors) EXPECT_TRUE(std::isfinite(x) && x >= 0.0f && x <= 1.0f) << x;
    for (float x : r.mesh.normals) EXPECT_TRUE(std::isfinite(x)) << x;
    for (float x : r.mesh.positions) EXPECT_TRUE(std::isfinite(x)) << x;
    if (threads == 1) first = r;
    else EXPECT_EQ(r.mesh.colors, first.mesh.colors) << "1 and 2 threads differ";
  }
  Verts v;
  v.P = first.mesh.positions;
  v.N = first.mesh.normals;
  for (const KRun& r : kRuns) shade(s, v, r);  // finite for every variant
  return first;
}

glm::vec3 normal_of(const BakeResult& r, std::size_t i) {
  return {r.mesh.normals[3 * i], r.mesh.normals[3 * i + 1], r.mesh.normals[3 * i + 2]};
}

}  // namespace

// ============================ geometry =======================================

// A good triangle, a zero-area one (collinear corners) and a needle (aspect
// 1e-7). All three faces reach the output; the needle's normal is its true
// normal (cross products in double), the zero-area face contributes nothing
// to its corners' normals and is counted as degenerate.
TEST(StressGeometry, ZeroAreaAndNeedleTriangles) {
  const Mesh m = soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0},          // good, +z
                       {5, 0, 0}, {6, 0, 0}, {7, 0, 0},          // collinear
                       {10, 0, 0}, {11, 0, 0}, {10.5f, 1e-7f, 0}},  // needle, +z
                      {0, 1, 2, 3, 4, 5, 6, 7, 8});
  const BakeResult r = bake(m, default_scene());
  EXPECT_EQ(r.report.counts.degenerate_faces, 1u);
  for (std::size_t v : {0u, 1u, 2u, 6u, 7u, 8u}) {
    EXPECT_NEAR(normal_of(r, v).z, 1.0f, 1e-6f) << v;
    EXPECT_NEAR(r.mesh.colors[4 * v], 0.84f, 1e-5f) << v;
  }
}

// Coincident vertices (distinct indices, same position): the face is zero-
// area, kept, and its corners get the fallback normal (0, 0, 1).
TEST(StressGeometry, CoincidentVertices) {
  const Mesh m = soup({{1, 2, 3}, {1, 2, 3}, {1, 2, 3}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2, 3, 4, 5});
  const BakeResult r = bake(m, default_scene());
  EXPECT_EQ(r.report.counts.degenerate_faces, 1u);
  EXPECT_EQ(r.report.counts.fallback_normals, 3u);
  for (std::size_t v = 0; v < 3; ++v) {
    EXPECT_EQ(normal_of(r, v), glm::vec3(0, 0, 1));
    EXPECT_NEAR(r.mesh.colors[4 * v], 0.84f, 1e-5f);
  }
}

// A vertex no face uses stays in the output (vertex i is still vertex i)
// with the fallback normal (0, 0, 1), counted as unused; a vertex whose only
// faces are degenerate gets the same fallback, counted as a fallback normal.
TEST(StressGeometry, UnusedVertexAndVertexWithOnlyDegenerateFaces) {
  // Vertex 3 is unused; 4 and 5 are only in (0, 4, 5), collinear with the
  // origin, and (4, 5, 5), which repeats an index.
  const Mesh m = soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {9, 9, 9}, {3, 3, 3}, {4, 4, 4}}, {0, 1, 2, 0, 4, 5, 4, 5, 5});
  const BakeResult r = bake(m, default_scene());
  ASSERT_EQ(r.mesh.vertex_count(), 6u);
  EXPECT_EQ(r.report.counts.unused_vertices, 1u);
  EXPECT_EQ(r.report.counts.degenerate_faces, 2u);
  EXPECT_EQ(r.report.counts.fallback_normals, 2u);  // 4 and 5 (vertex 0 has face 0)
  for (std::size_t v : {3u, 4u, 5u}) {
    EXPECT_EQ(normal_of(r, v), glm::vec3(0, 0, 1)) << v;
    EXPECT_NEAR(r.mesh.colors[4 * v], 0.84f, 1e-5f) << v;
  }
}

// File normals: a non-unit one is used as given (OpenGL does not normalize
// without GL_NORMALIZE: (0, 0, 3) gives 0.04 + 3 * 0.8, clamped to 1); with
// GL_NORMALIZE it is unit (0.84). Zero-length, NaN and infinite file normals
// cannot be lit (OpenGL leaves NaN undefined): litbake uses the computed
// (angle-weighted) normal of that vertex instead and counts it.
TEST(StressGeometry, ZeroLengthNonUnitAndNaNFileNormals) {
  Mesh m = soup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {2, 1, 0}}, {0, 1, 2, 3, 4, 5});
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  m.normals = {0, 0, 3, 0, 0, 0.5f, 0, 0, 0, nan, 0, 1, inf, 0, 0, 0, 0, -1};
  m.counts.invalid_normals = 3;
  Scene s = default_scene();
  BakeResult r = bake(m, s);
  EXPECT_NEAR(r.mesh.colors[0], 1.0f, 1e-6f);           // (0,0,3): clamp(0.04 + 2.4)
  EXPECT_NEAR(r.mesh.colors[4], 0.04f + 0.4f, 1e-5f);   // (0,0,0.5)
  for (std::size_t v : {2u, 3u, 4u}) {                  // zero, NaN, Inf: computed normal (0,0,1)
    EXPECT_EQ(normal_of(r, v), glm::vec3(0, 0, 1)) << v;
    EXPECT_NEAR(r.mesh.colors[4 * v], 0.84f, 1e-5f) << v;
  }
  EXPECT_NEAR(r.mesh.colors[4 * 5], 0.04f, 1e-5f);      // (0,0,-1): faces away from the light
  s.normalize = true;
  r = bake(m, s);
  EXPECT_NEAR(r.mesh.colors[0], 0.84f, 1e-5f);
  EXPECT_NEAR(r.mesh.colors[4], 0.84f, 1e-5f);
  // The same through OBJ-style corner normals.
  Mesh c = m;
  c.corner_normals = {0, 1, 2, 3, 4, 5};
  r = bake(c, default_scene());
  for (std::size_t t = 0; t < r.mesh.triangles.size(); ++t) {
    const std::uint32_t v = r.mesh.triangles[t];
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(r.mesh.normals[3 * v + k]));
  }
}

// The kernel itself given a NaN normal or NaN position (what a caller of
// shade_vertices may pass): finite output, documented as 0 for the
// non-finite terms (lighting.h: "NaN becomes 0").
TEST(StressGeometry, KernelWithNaNInputsIsFinite) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Verts v;
  v.add({0, 0, 0}, {nan, 0, 1});
  v.add({nan, 0, 0}, {0, 0, 1});
  v.add({0, 0, 0}, {std::numeric_limits<float>::infinity(), 0, 0});
  Scene s = default_scene();
  s.lights.push_back(positional({1, 1, 1}));
  for (const KRun& r : kRuns) shade(s, v, r);
  s.normalize = true;
  s.light_model.local_viewer = true;
  s.light_model.two_side = true;
  for (const KRun& r : kRuns) shade(s, v, r);
}

// Mixed winding (cgal/blobby-shuffled.off, made here: an icosphere with every
// other face flipped): every face kept, every output finite, and with
// two-sided lighting every vertex is lit from the side facing the viewer.
TEST(StressGeometry, MixedWinding) {
  Mesh m = make_icosphere(2);
  m.normals.clear();
  for (std::size_t t = 0; t < m.triangle_count(); t += 2) std::swap(m.triangles[3 * t + 1], m.triangles[3 * t + 2]);
  m.triangle_source.resize(m.triangle_count());
  for (std::size_t t = 0; t < m.triangle_count(); ++t) m.triangle_source[t] = std::uint32_t(t);
  m.counts.file_faces = m.triangle_count();
  Scene s = default_scene();
  bake(m, s);
  bake(m, s, Shading::flat);
  s.light_model.two_side = true;
  s.viewer = true;  // the eye at (0, 0, 5): each face's side follows its winding on screen
  s.modelview = look_at(glm::vec3(0, 0, 5), glm::vec3(0), glm::vec3(0, 1, 0));
  const BakeResult r = bake(m, s, Shading::flat);
  // Flat + two-sided: a face wound away from the viewer (its flat normal
  // then points away from it too) shows its back with the negated normal, so the faces of the
  // sphere's near half (z > 0.3) are lit like outward faces: > 0.04 + 0.8 * 0.3.
  for (std::size_t t = 0; t < r.mesh.triangle_count(); ++t) {
    const std::uint32_t v = r.mesh.triangles[3 * t];
    if (r.mesh.positions[3 * v + 2] > 0.5f) {
      EXPECT_GT(r.mesh.colors[4 * v], 0.04f + 0.8f * 0.3f) << t;
    }
  }
}

// ============================== scale ========================================

// Coordinates from 1e-30 to 1e30: a triangle at each scale gets the exact
// normal (0, 0, 1) and the head-on colour 0.84 (directional light); a
// positional light at 2 * scale on the axis gives the reference's value
// (VP = +z, d = 2 * scale, attenuation 1).
TEST(StressScale, CoordinatesFrom1eMinus30To1e30) {
  for (double e = -30; e <= 30; e += 5) {
    const float k = float(std::pow(10.0, e));
    const Mesh m = soup({{0, 0, 0}, {k, 0, 0}, {0, k, 0}}, {0, 1, 2});
    const BakeResult r = bake(m, default_scene());
    for (std::size_t v = 0; v < 3; ++v) {
      EXPECT_EQ(normal_of(r, v), glm::vec3(0, 0, 1)) << "scale " << k;
      EXPECT_NEAR(r.mesh.colors[4 * v], 0.84f, 1e-5f) << "scale " << k;
    }
    Verts vs;
    for (int i = 0; i < 3; ++i) vs.add({m.positions[3 * i], m.positions[3 * i + 1], 0}, {0, 0, 1});
    Scene s = one_light(positional({0.25f * k, 0.25f * k, 2 * k}));
    expect_reference(s, vs, "scale 1e" + std::to_string(int(e)));
    s.lights[0].quadratic_attenuation = 1.0f;  // 1 / (1 + d^2): d^2 overflows float at 1e20+
    expect_reference(s, vs, "attenuated, scale 1e" + std::to_string(int(e)));
  }
}

// A unit mesh 1e6 from the origin: its corners are on float's 1/16 grid
// there, but edge vectors (differences of nearby floats) are exact and cross
// products are taken in double, so its normals and colours are exactly those
// of the same mesh moved back to the origin (an exact float subtraction).
TEST(StressScale, UnitMeshFarFromTheOrigin) {
  Mesh far = make_icosphere(3);
  far.normals.clear();
  for (float& x : far.positions) x += 1e6f;
  far.triangle_source.assign(far.triangle_count(), 0);
  far.counts.file_faces = far.triangle_count();
  Mesh near = far;
  for (float& x : near.positions) x -= 1e6f;  // exact (Sterbenz)
  const BakeResult a = bake(near, default_scene()), b = bake(far, default_scene());
  ASSERT_EQ(a.mesh.normals.size(), b.mesh.normals.size());
  double worst_n = 0, worst_c = 0;
  for (std::size_t i = 0; i < a.mesh.normals.size(); ++i)
    worst_n = std::max(worst_n, double(std::fabs(a.mesh.normals[i] - b.mesh.normals[i])));
  for (std::size_t i = 0; i < a.mesh.colors.size(); ++i)
    worst_c = std::max(worst_c, double(std::fabs(a.mesh.colors[i] - b.mesh.colors[i])));
  EXPECT_LT(worst_n, 1e-6);
  EXPECT_LT(worst_c, 1e-6);
  // The degenerate faces the 1/16 grid makes are kept and counted, not dropped.
  EXPECT_EQ(b.mesh.triangle_count(), far.triangle_count());
}

// Single-precision cancellation in P - L: a vertex and a positional light
// 1 unit apart, both about 1e6 from the origin, seen through a rotating
// modelview. The float kernels form the eye-space P and L in float, where
// each coordinate carries an error of about ulp(1e6) = 0.0625, so VP (a unit
// vector from a difference of length 1) is off by up to ~0.1 rad. The double
// variant is accurate. The printed errors are the figures docs/robustness.md
// quotes; the bounds hold them.
TEST(StressScale, CancellationInPMinusLFarFromTheOrigin) {
  Scene s = one_light(positional({1e6f + 0.6f, 1e6f + 0.8f, 1e6f}));
  s.lights[0].linear_attenuation = 0.5f;
  s.material.specular = glm::vec4(1);
  s.material.shininess = 20;
  const float c = std::cos(0.3f), sn = std::sin(0.3f);
  glm::mat4 rot(1.0f);
  rot[0] = glm::vec4(c, sn, 0, 0);
  rot[1] = glm::vec4(-sn, c, 0, 0);
  s.modelview = translate({-1e6f, 0, -2e6f}) * rot;
  Verts v;
  std::mt19937 g(7);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 256; ++i) {
    const glm::vec3 n = glm::normalize(glm::vec3(u(g), u(g), 1.5f));
    v.add(glm::vec3(1e6f) + 0.3f * glm::vec3(u(g), u(g), u(g)), n);
  }
  for (const KRun& r : kRuns) {
    if (r.threads != 1) continue;
    const std::vector<float> out = shade(s, v, r);
    double worst = 0.0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const glm::dvec4 want = reference(s, v, i, true);
      for (int ch = 0; ch < 3; ++ch) worst = std::max(worst, std::fabs(out[4 * i + ch] - want[ch]));
    }
    std::printf("[ stress ] P - L cancellation at 1e6, variant %-6s: max error %.3g vs the double reference\n",
                kernel_variant_name(r.variant), worst);
    if (r.variant == KernelVariant::double_precision) EXPECT_LT(worst, 1e-5);
    else EXPECT_LT(worst, 0.5);  // stated, not a defect of OpenGL's float pipeline; see docs/robustness.md
  }
  // Without the modelview (identity), P - L of two floats is exact (Sterbenz):
  // every variant matches the reference.
  s.modelview = glm::mat4(1.0f);
  expect_reference(s, v, "P - L at 1e6, identity modelview", true, 2e-4);
}

// ============================== lights =======================================

// A positional light exactly at a vertex (d = 0): VP is undefined (0 / 0).
// litbake's choice: VP = 0, so n . VP = 0 and there is no diffuse or
// specular term; the light's ambient term stays, times the attenuation at
// d = 0, 1 / k0. Hand value: 0.04 + 0.2 * 0.5 / k0.
TEST(StressLights, PositionalLightAtAVertex) {
  Verts v;
  v.add({1, 2, 3}, {0, 0, 1});
  v.add({1, 2, 2}, {0, 0, 1});  // 1 below the light: head-on, d = 1
  Scene s = one_light(positional({1, 2, 3}));
  s.lights[0].ambient = glm::vec4(0.5f, 0.5f, 0.5f, 1);
  s.material.specular = glm::vec4(1);
  s.material.shininess = 10;
  expect_values(s, v, {{0.14f, 0.14f, 0.14f, 1}, {1, 1, 1, 1}}, "light at vertex");
  s.lights[0].constant_attenuation = 2.0f;
  expect_values(s, v, {{0.09f, 0.09f, 0.09f, 1}, {0.04f + 0.5f * 0.1f + 0.5f * 0.8f + 0.5f, 0.99f, 0.99f, 1}},
                "light at vertex, k0 = 2");
  // k0 = 0, k1 = 1: the attenuation at d = 0 is 1/0. litbake takes the
  // largest finite attenuation, so any non-zero ambient term saturates (1)
  // and a zero one stays 0 (0 * FLT_MAX, never 0 * Inf = NaN).
  s.lights[0].constant_attenuation = 0.0f;
  s.lights[0].linear_attenuation = 1.0f;
  s.lights[0].ambient = glm::vec4(0.5f, 0.0f, 0.5f, 1);
  std::vector<glm::vec4> want = {{1, 0.04f, 1, 1}, {1, 1, 1, 1}};
  expect_values(s, v, want, "light at vertex, k0 = 0");
}

// Attenuation sums that underflow or overflow. k0 = k1 = 0 and k2 = 1e-45
// (the smallest float): 1 / (k2 d^2) at d = 1 is 7e44, beyond float's range;
// OpenGL's value is that huge number: every channel with a non-zero term
// saturates to 1, and a channel whose terms are all 0 keeps the rest of the
// equation (here the global ambient 0.04), never NaN or 0 from 0 * Inf.
// k0 = k1 = 0, k2 = 1 at d = 1e-25 (d^2 underflows float): attenuation 1e50,
// the same. k2 = 3e38 at d = 1e10 (the sum overflows): attenuation ~0, so
// only the global ambient 0.04 remains.
// Found by this suite: the float kernels (exact, fast, scalar) computed the
// attenuation as +Inf here and multiplied it by the light's zero green and
// blue terms (Inf * 0 = NaN, sanitized to 0), so green and blue came out 0
// instead of 0.04; fixed in commit 3238d19 (attenuation saturates at FLT_MAX).
TEST(StressLights, AttenuationUnderflowAndOverflow) {
  Verts v;
  v.add({0, 0, 0}, {0, 0, 1});
  Light l = positional({0, 0, 1});
  l.diffuse = glm::vec4(1, 0, 0, 1);  // red only: green and blue have no light term
  l.specular = glm::vec4(0);
  l.constant_attenuation = 0;
  l.linear_attenuation = 0;
  l.quadratic_attenuation = 1e-45f;
  ASSERT_GT(l.quadratic_attenuation, 0.0f);
  Scene s = one_light(l);
  expect_values(s, v, {{1, 0.04f, 0.04f, 1}}, "k2 = 1e-45 at d = 1");
  s.lights[0].quadratic_attenuation = 1.0f;
  s.lights[0].position = glm::vec4(0, 0, 1e-25f, 1);
  expect_values(s, v, {{1, 0.04f, 0.04f, 1}}, "k2 = 1 at d = 1e-25");
  s.lights[0].quadratic_attenuation = 3e38f;
  s.lights[0].position = glm::vec4(0, 0, 1e10f, 1);
  expect_values(s, v, {{0.04f, 0.04f, 0.04f, 1}}, "k2 = 3e38 at d = 1e10");
  s.lights[0].linear_attenuation = 3e38f;
  expect_values(s, v, {{0.04f, 0.04f, 0.04f, 1}}, "k1 = k2 = 3e38 at d = 1e10");
}

// A spot direction of zero length: unit(0) is undefined. litbake's choice:
// the spot direction is 0, so s = 0 < cos(cutoff) for every cutoff below
// 180 (cos 90 deg is 6e-17 in double): the light contributes nothing at all,
// not even its ambient (the spot factor multiplies it). Hand value: 0.04.
TEST(StressLights, ZeroLengthSpotDirection) {
  Verts v;
  v.add({0, 0, 0}, {0, 0, 1});
  v.add({0.5f, 0, 0}, {0, 0, 1});
  for (float cutoff : {0.0f, 45.0f, 90.0f}) {
    Light l = positional({0, 0, 1});
    l.spot_direction = glm::vec3(0);
    l.spot_cutoff = cutoff;
    l.ambient = glm::vec4(0.5f);
    Scene s = one_light(l);
    expect_values(s, v, {{0.04f, 0.04f, 0.04f, 1}, {0.04f, 0.04f, 0.04f, 1}}, "zero spot direction");
    s.lights[0].position.w = 0.0f;  // directional spotlight
    expect_values(s, v, {{0.04f, 0.04f, 0.04f, 1}, {0.04f, 0.04f, 0.04f, 1}}, "zero spot direction, directional");
  }
}

// Cutoff 0: only points exactly on the axis are in the cone (s = 1 >= cos 0);
// cutoff 90: the half space in front of the light; cutoff 180: no spot.
// Spot exponents 0 and 128. All against the reference, plus hand values on
// the axis (spot factor 1: 0.84 head-on).
TEST(StressLights, SpotCutoffsAndExponents) {
  Verts v;
  v.add({0, 0, 0}, {0, 0, 1});                           // on the axis
  for (int i = 1; i <= 8; ++i) v.add({0.15f * float(i), 0, 0}, {0, 0, 1});  // off axis, up to 50 deg
  v.add({0, 0, 2}, {0, 0, 1});                           // behind the light
  for (float cutoff : {0.0f, 10.0f, 45.0f, 89.0f, 90.0f, 180.0f}) {
    for (float exponent : {0.0f, 1.0f, 128.0f}) {
      Light l = positional({0, 0, 1});
      l.spot_cutoff = cutoff;
      l.spot_exponent = exponent;
      l.ambient = glm::vec4(0.25f);
      Scene s = one_light(l);
      s.material.specular = glm::vec4(0.5f);
      s.material.shininess = 7;
      const std::string what = "cutoff " + std::to_string(cutoff) + " exponent " + std::to_string(exponent);
      expect_reference(s, v, what);
      // On the axis, spot factor 1: 0.04 + 0.2 * 0.25 + 0.8 + 0.5 * 1 -> 1.
      for (const KRun& r : kRuns) EXPECT_NEAR(shade(s, v, r)[0], 1.0f, 1e-6f) << what;
    }
  }
}

// Shininess 0: (n . h)^0 = 1, also where n . h = 0 (0^0 = 1,
// lighting-model.md), so the specular term is s_cm * s_cli wherever
// n . VP > 0. Shininess 128 against the reference.
TEST(StressLights, ShininessZeroAndMax) {
  Verts v;
  const glm::vec3 n = glm::normalize(glm::vec3(1, 0, -1));  // n . VP > 0 and n . h = 0 for VP = +x
  v.add({0, 0, 0}, n);
  v.add({0, 0, 0}, glm::normalize(glm::vec3(1, 0, 1)));
  Light l = Light::light0();
  l.position = glm::vec4(1, 0, 0, 0);
  l.diffuse = glm::vec4(0);
  Scene s = one_light(l);
  s.material.specular = glm::vec4(0.5f, 0.25f, 1.0f, 1);
  s.material.shininess = 0;
  // vertex 0: 0.04 + 1 * specular (n . h = 0, 0^0 = 1)
  expect_values(s, v, {{0.54f, 0.29f, 1.0f, 1}, {0.54f, 0.29f, 1.0f, 1}}, "shininess 0");
  s.material.shininess = 128;
  expect_reference(s, v, "shininess 128");
  expect_values(s, v, {{0.04f, 0.04f, 0.04f, 1}, {0.54f, 0.29f, 1.0f, 1}}, "shininess 128");
}

// A directional light (w = 0) with zero xyz: its direction unit(0) is
// undefined. litbake's choice: VP = 0, so only the light's ambient term
// remains (no diffuse, no specular). Hand value: 0.04 + 0.2 * 0.5.
TEST(StressLights, DirectionalLightWithZeroDirection) {
  Verts v;
  v.add({0, 0, 0}, {0, 0, 1});
  v.add({1, 1, 1}, {1, 0, 0});
  Light l = Light::light0();
  l.position = glm::vec4(0, 0, 0, 0);
  l.ambient = glm::vec4(0.5f);
  Scene s = one_light(l);
  s.material.specular = glm::vec4(1);
  s.material.shininess = 0;
  expect_values(s, v, {{0.14f, 0.14f, 0.14f, 1}, {0.14f, 0.14f, 0.14f, 1}}, "directional, zero xyz");
  s.light_model.local_viewer = true;
  expect_values(s, v, {{0.14f, 0.14f, 0.14f, 1}, {0.14f, 0.14f, 0.14f, 1}}, "directional, zero xyz, local viewer");
}

// Colours above 1 and negative (OpenGL allows both for materials and
// lights): the reference's value, clamped and unclamped (HDR).
TEST(StressLights, ColoursAboveOneAndNegative) {
  Verts v;
  std::mt19937 g(3);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int i = 0; i < 64; ++i) v.add({u(g), u(g), u(g)}, glm::normalize(glm::vec3(u(g), u(g), u(g))));
  Light l = positional({0.5f, 2, 3});
  l.diffuse = glm::vec4(2.5f, -1.0f, 0.5f, 1);
  l.ambient = glm::vec4(-0.5f, 3.0f, 0.2f, 1);
  l.specular = glm::vec4(4, -2, 1, 1);
  Scene s = one_light(l);
  s.lights.push_back(Light::light0());
  s.material.diffuse = glm::vec4(1.5f, 2.0f, -0.5f, 0.7f);
  s.material.ambient = glm::vec4(-1, 0.5f, 2, 1);
  s.material.specular = glm::vec4(1.2f, 0.3f, -0.4f, 1);
  s.material.emission = glm::vec4(-0.2f, 0.1f, 1.5f, 1);
  s.material.shininess = 5;
  s.light_model.ambient = glm::vec4(-0.3f, 2, 0.1f, 1);
  expect_reference(s, v, "colours outside [0, 1]");
  expect_reference(s, v, "colours outside [0, 1], HDR", false);
  s.light_model.color_control = ColorControl::separate_specular_color;
  expect_reference(s, v, "colours outside [0, 1], separate specular");
}

// Hundreds of lights (OpenGL has 8; litbake has no limit): 300 random
// positional, directional and spot lights against the reference, unclamped
// too (large sums carry float's relative error).
TEST(StressLights, HundredsOfLights) {
  std::mt19937 g(11);
  std::uniform_real_distribution<float> u(-1, 1);
  Scene s;
  for (int i = 0; i < 300; ++i) {
    Light l;
    l.position = glm::vec4(3 * u(g), 3 * u(g), 3 * u(g), i % 3 == 0 ? 0.0f : 1.0f);
    l.diffuse = glm::vec4(0.01f * (1 + u(g)), 0.01f, 0.01f, 1);
    l.specular = glm::vec4(0.005f);
    l.ambient = glm::vec4(0.001f);
    if (i % 4 == 1) {
      l.spot_cutoff = 30 + 20 * (1 + u(g));
      l.spot_direction = glm::vec3(u(g), u(g), u(g));
      l.spot_exponent = 4;
    }
    if (i % 5 == 2) l.linear_attenuation = 0.3f;
    s.lights.push_back(l);
  }
  s.material.specular = glm::vec4(1);
  s.material.shininess = 16;
  Verts v;
  for (int i = 0; i < 200; ++i) v.add({u(g), u(g), u(g)}, glm::normalize(glm::vec3(u(g), u(g), u(g))));
  expect_reference(s, v, "300 lights");
  expect_reference(s, v, "300 lights, HDR", false);
}

// =============================== view ========================================

// A camera whose eye is at a vertex, with a local viewer: the eye vector
// unit(-V) is undefined (V = 0). litbake's choice: VP_e = 0, so
// h = unit(VP): the specular term is (n . VP)^s. Two-sided lighting shows
// the front there (n . (-V) = 0 is not < 0). Hand value for n = VP = +z:
// 0.04 + 0.8 + 1 * 1^s -> 1; for n at 60 deg from VP: 0.04 + 0.8 * 0.5 +
// 0.5^4 * 0.5.
TEST(StressView, EyeAtAVertexWithLocalViewer) {
  Scene s = default_scene();
  s.modelview = translate({-1, -2, -3});  // the eye (eye-space origin) at mesh point (1, 2, 3)
  s.lights[0].position = glm::vec4(0, 0, 1, 0);
  s.lights[0].specular = glm::vec4(0.5f);
  s.light_model.local_viewer = true;
  s.light_model.two_side = true;
  s.material.specular = glm::vec4(1);
  s.material.shininess = 4;
  Verts v;
  v.add({1, 2, 3}, {0, 0, 1});
  v.add({1, 2, 3}, {std::sin(1.0471976f), 0, 0.5f});
  const float spec60 = 0.0625f * 0.5f;
  expect_values(s, v, {{1, 1, 1, 1}, {0.44f + spec60, 0.44f + spec60, 0.44f + spec60, 1}}, "eye at vertex");
}

// A singular modelview (a zero scale, or all zeros): normals cannot be
// transformed; prepare_lighting and bake_mesh fail with a message saying so
// (the CLI test in test_robust_cli.cpp checks the command line's line).
TEST(StressView, SingularModelviewIsAClearError) {
  for (const glm::mat4& mv : {glm::mat4(0.0f), glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 0, 0),
                                                         glm::vec4(0, 0, 1, 0), glm::vec4(0, 0, 0, 1))}) {
    Scene s = default_scene();
    s.modelview = mv;
    PreparedLighting L;
    const Status st = prepare_lighting(s, L);
    ASSERT_FALSE(st.ok);
    EXPECT_NE(st.message.find("singular"), std::string::npos) << st.message;
    BakeResult r;
    const Status b = bake_mesh(make_icosphere(0), s, BakeOptions{}, r);
    EXPECT_FALSE(b.ok);
    EXPECT_NE(b.message.find("modelview"), std::string::npos) << b.message;
  }
}

// A mirroring modelview (negative determinant, here x -> -x): the normal
// matrix (inverse transpose) mirrors the normals with the positions, so an
// outward normal stays outward. A sphere lit by a light along eye-space +x
// is bright where its eye-space x is positive, i.e. on its mesh-space -x
// side: vertices near (-1, 0, 0) get about 0.84 and those with x > 0.6 get 0.04, smooth and flat,
// and every vertex matches the reference.
TEST(StressView, MirroringModelviewKeepsNormalsOutward) {
  Mesh m = make_icosphere(2);
  m.normals.clear();
  m.triangle_source.assign(m.triangle_count(), 0);
  m.counts.file_faces = m.triangle_count();
  Scene s = default_scene();
  s.modelview = glm::mat4(1.0f);
  s.modelview[0][0] = -1.0f;
  s.lights[0].position = glm::vec4(1, 0, 0, 0);
  s.lights[0].modelview = glm::mat4(1.0f);  // the light is given in eye space
  ASSERT_LT(glm::determinant(s.modelview), 0.0f);
  for (Shading sh : {Shading::smooth, Shading::flat}) {
    const BakeResult r = bake(m, s, sh);
    double bright = 0, dark = 0;
    for (std::size_t i = 0; i < r.mesh.vertex_count(); ++i) {
      const float x = r.mesh.positions[3 * i];
      if (x < -0.9f) bright = std::max(bright, double(r.mesh.colors[4 * i]));
      if (x > 0.6f) dark = std::max(dark, double(r.mesh.colors[4 * i]));
    }
    EXPECT_GT(bright, 0.04 + 0.8 * 0.85) << (sh == Shading::flat ? "flat" : "smooth");
    EXPECT_NEAR(dark, 0.04, 1e-5) << (sh == Shading::flat ? "flat" : "smooth");
    Verts v;
    v.P = r.mesh.positions;
    v.N = r.mesh.normals;
    expect_reference(s, v, "mirroring modelview");
  }
}

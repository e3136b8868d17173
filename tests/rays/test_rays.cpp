// Ray-traced visibility (rays.h): analytic cases with their expected values
// derived here, robustness of the ray origins (terminator, far from the
// origin, tiny meshes), determinism, the bake and CLI wiring, and the scene's
// "area" key.
#include "support/test_support.h"

#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/rays.h>

#include "rays/ray_generation.h"
#include <litbake/scene.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <tuple>
#include <sys/wait.h>
#include <unistd.h>

using namespace litbake;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kInf = std::numeric_limits<float>::infinity();

void translate(Mesh& m, const glm::vec3& t, float scale = 1.0f) {
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = m.positions[i] * scale + t[int(i % 3)];
}

// Appends b to a (positions, per-vertex normals, triangles).
void append(Mesh& a, const Mesh& b) {
  const auto base = std::uint32_t(a.vertex_count());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  for (std::uint32_t i : b.triangles) a.triangles.push_back(base + i);
}

void add_quad(Mesh& m, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3, glm::vec3 n) {
  const auto base = std::uint32_t(m.vertex_count());
  for (const glm::vec3& p : {p0, p1, p2, p3}) {
    m.positions.insert(m.positions.end(), {p.x, p.y, p.z});
    m.normals.insert(m.normals.end(), {n.x, n.y, n.z});
  }
  for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.triangles.push_back(base + i);
}

glm::vec3 pos(const Mesh& m, std::size_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}
glm::vec3 nrm(const std::vector<float>& n, std::size_t v) { return {n[3 * v], n[3 * v + 1], n[3 * v + 2]}; }

struct Traced {
  std::vector<float> vis, ao;
  RayStats stats;
};

// Traces every vertex of `m` (normals: the mesh's per-vertex ones, or
// angle-weighted) into `t`, or `receivers` only.
Status trace_into(const Mesh& m, const Scene& scene, const RayOptions& opt, Traced& t,
                  std::vector<std::uint32_t> receivers = {}, const NoiseWeights* weights = nullptr) {
  std::vector<float> normals = m.normals;
  if (normals.size() != m.positions.size()) {
    NormalStats ns;
    normals = compute_vertex_normals(m.positions, m.triangles, NormalWeighting::angle, ns);
  }
  if (receivers.empty())
    for (std::size_t v = 0; v < m.vertex_count(); ++v) receivers.push_back(std::uint32_t(v));
  std::vector<float> rn;
  for (std::uint32_t v : receivers) rn.insert(rn.end(), &normals[3 * v], &normals[3 * v] + 3);
  PreparedLighting lighting;
  EXPECT_TRUE(prepare_lighting(scene, lighting).ok);
  const RayGeometry geo{m.positions.data(), m.vertex_count(), m.triangles.data(), m.triangle_count()};
  const RayReceivers rec{receivers.data(), rn.data(), receivers.size()};
  return compute_visibility(geo, rec, lighting, opt, t.vis, t.ao, &t.stats, nullptr, nullptr, nullptr, weights);
}

// trace_into, which must succeed.
Traced trace(const Mesh& m, const Scene& scene, const RayOptions& opt, std::vector<std::uint32_t> receivers = {},
             const NoiseWeights* weights = nullptr) {
  Traced t;
  const Status s = trace_into(m, scene, opt, t, std::move(receivers), weights);
  EXPECT_TRUE(s.ok) << s.message;
  return t;
}

Scene one_light(const glm::vec4& position) {
  Scene s;
  Light l = Light::light0();
  l.position = position;
  s.lights.push_back(l);
  return s;
}

RayOptions shadows_only(int samples = 16) {
  RayOptions o;
  o.shadows = true;
  o.shadow_samples = samples;
  return o;
}

std::uint32_t vertex_at(const Mesh& m, const glm::vec3& p) {
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    if (glm::length(pos(m, v) - p) < 1e-6f) return std::uint32_t(v);
  ADD_FAILURE() << "no vertex at the expected position";
  return 0;
}

}  // namespace

// ---------------------------------------------------------------------------
// Hard shadows: a sphere over a plane under a directional light. A plane point
// q is in the shadow iff the line {q + t L} passes within r of the centre c:
// dist(c, line) = |(c - q) x L| for unit L. The tessellated sphere lies
// between radii r cos(e) and r (e: half the largest edge angle, under 2
// degrees for icosphere level 4), so the band |dist - r| < 0.03 r is left out.
TEST(Rays, SphereOverPlaneShadowIsItsProjection) {
  const float r = 1.0f;
  const glm::vec3 c(0.3f, -0.2f, 2.0f);
  for (const glm::vec3 dir : {glm::vec3(0, 0, 1), glm::vec3(0.6f, 0.3f, 1.0f)}) {
    Mesh m = make_plane(120, 10.0f);
    const std::size_t plane_vertices = m.vertex_count();
    Mesh s = make_icosphere(4, r);
    translate(s, c);
    append(m, s);
    const Traced t = trace(m, one_light(glm::vec4(dir, 0.0f)), shadows_only());
    ASSERT_EQ(t.vis.size(), m.vertex_count());
    EXPECT_TRUE(t.stats.bvh_built);
    const glm::vec3 L = glm::normalize(dir);
    int inside = 0, outside = 0;
    for (std::size_t v = 0; v < plane_vertices; ++v) {
      const float d = glm::length(glm::cross(c - pos(m, v), L));
      if (d < 0.97f * r) {
        EXPECT_EQ(t.vis[v], 0.0f) << "plane vertex " << v << " at distance " << d << " should be shadowed";
        ++inside;
      } else if (d > 1.03f * r) {
        EXPECT_EQ(t.vis[v], 1.0f) << "plane vertex " << v << " at distance " << d << " should be lit";
        ++outside;
      }
    }
    EXPECT_GT(inside, 300);
    EXPECT_GT(outside, 10000);
    // The sphere's lit half is not shadowed by itself.
    for (std::size_t v = plane_vertices; v < m.vertex_count(); ++v)
      if (glm::dot(nrm(m.normals, v), L) > 0.0f) {
        EXPECT_EQ(t.vis[v], 1.0f) << "sphere vertex " << v;
      }
  }
}

// A positional light stops at the light: geometry beyond it does not shadow.
TEST(Rays, PositionalLightRayStopsAtTheLight) {
  Mesh m = make_plane(4, 2.0f);
  add_quad(m, {-5, -5, 3}, {5, -5, 3}, {5, 5, 3}, {-5, 5, 3}, {0, 0, -1});  // a ceiling above the light
  const Traced below = trace(m, one_light({0, 0, 2, 1}), shadows_only());
  for (std::size_t v = 0; v < 25; ++v) EXPECT_EQ(below.vis[v], 1.0f);
  const Traced above = trace(m, one_light({0, 0, 4, 1}), shadows_only());
  for (std::size_t v = 0; v < 25; ++v) EXPECT_EQ(above.vis[v], 0.0f);
}

// The terminator: on a coarse smooth sphere every vertex that faces the light
// (n . L > 0, so the kernel lights it) must see it. The polyhedron is convex
// and inscribed, so the plane through a vertex normal to the analytic normal
// supports it: a ray with n . L > 0 leaves it for good.
TEST(Rays, CoarseSphereNoTerminatorArtefacts) {
  for (const float scale : {1.0f, 1e-4f, 1e4f}) {
    for (const bool flat : {false, true}) {
      Mesh m = make_uv_sphere(8, 16, scale);
      std::vector<float> n = m.normals;
      std::vector<std::uint32_t> rec;
      if (flat) {  // face corners with the face normal, as the flat bake traces them
        NormalStats ns;
        const std::vector<float> fn = compute_face_normals(m.positions, m.triangles, ns);
        n.clear();
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
          for (int k = 0; k < 3; ++k) {
            rec.push_back(m.triangles[3 * t + k]);
            n.insert(n.end(), &fn[3 * t], &fn[3 * t] + 3);
          }
      }
      for (int i = 0; i < 64; ++i) {  // directions on a Fibonacci sphere, and point lights there
        const double z = 1.0 - (i + 0.5) / 32.0, rr = std::sqrt(1.0 - z * z), phi = i * 2.39996322972865332;
        const glm::vec3 d(float(rr * std::cos(phi)), float(rr * std::sin(phi)), float(z));
        for (const glm::vec4 lp : {glm::vec4(d, 0.0f), glm::vec4(d * (3.0f * scale), 1.0f)}) {
          std::vector<float> rn;
          std::vector<std::uint32_t> r2 = rec;
          if (!flat)
            for (std::size_t v = 0; v < m.vertex_count(); ++v) r2.push_back(std::uint32_t(v));
          for (std::size_t k = 0; k < r2.size(); ++k) rn.insert(rn.end(), &n[3 * (flat ? k : r2[k])], &n[3 * (flat ? k : r2[k])] + 3);
          const Scene scene = one_light(lp);
          PreparedLighting lighting;
          ASSERT_TRUE(prepare_lighting(scene, lighting).ok);
          const RayGeometry geo{m.positions.data(), m.vertex_count(), m.triangles.data(), m.triangle_count()};
          const RayReceivers rcv{r2.data(), rn.data(), r2.size()};
          std::vector<float> vis, ao;
          ASSERT_TRUE(compute_visibility(geo, rcv, lighting, shadows_only(), vis, ao).ok);
          for (std::size_t k = 0; k < r2.size(); ++k) {
            const glm::vec3 p = pos(m, r2[k]);
            const glm::vec3 L = lp.w == 0.0f ? glm::vec3(lp) : glm::vec3(lp) - p;
            if (glm::dot(nrm(rn, k), L) <= 0.0f) continue;
            ASSERT_EQ(vis[k], 1.0f) << "scale " << scale << (flat ? " flat" : " smooth") << ", light " << i
                                      << (lp.w == 0.0f ? " directional" : " point") << ": receiver " << k
                                      << " with n.L = " << glm::dot(glm::normalize(nrm(rn, k)), glm::normalize(L));
          }
        }
      }
    }
  }
}

// And through the whole bake: with shadows on, a lone convex sphere bakes
// exactly as without (every lit vertex sees the light).
TEST(Rays, CoarseSphereBakesAsWithoutShadows) {
  const Mesh m = make_uv_sphere(8, 16);
  Scene s = one_light({0.3f, 0.9f, 0.4f, 0.0f});
  s.lights[0].ambient = glm::vec4(0.1f, 0.1f, 0.1f, 1);
  BakeOptions o;
  BakeResult plain, shadowed;
  ASSERT_TRUE(bake_mesh(m, s, o, plain).ok);
  o.rays.shadows = true;
  ASSERT_TRUE(bake_mesh(m, s, o, shadowed).ok);
  EXPECT_EQ(plain.mesh.colors, shadowed.mesh.colors);
  EXPECT_GT(shadowed.report.counts.shadow_rays.value(), 0u);
  EXPECT_TRUE(shadowed.report.stages.rays.has_value());
}

// A shadowed light keeps its ambient term: colour = emission + global ambient
// * material ambient + light ambient * material ambient (OpenGL 2.1 eq. 2.5
// with the diffuse and specular terms scaled by visibility 0).
TEST(Rays, ShadowedLightKeepsItsAmbient) {
  Mesh m = make_plane(10, 4.0f);
  add_quad(m, {-5, -5, 1}, {5, -5, 1}, {5, 5, 1}, {-5, 5, 1}, {0, 0, -1});  // blocks everything
  Scene s = one_light({0, 0, 1, 0});
  s.lights[0].ambient = glm::vec4(0.5f, 0.25f, 0.0f, 1.0f);
  BakeOptions o;
  o.rays.shadows = true;
  o.write.colors = ColorType::float32;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(m, s, o, r).ok);
  // Default material ambient 0.2, global ambient 0.2.
  const float expect[3] = {0.2f * 0.2f + 0.5f * 0.2f, 0.2f * 0.2f + 0.25f * 0.2f, 0.2f * 0.2f};
  for (std::size_t v = 0; v < 121; ++v)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.mesh.colors[4 * v + c], expect[c], 1e-6f) << "vertex " << v;
  // cast_shadows false: the light is not traced and lights the plane fully.
  s.lights[0].cast_shadows = false;
  ASSERT_TRUE(bake_mesh(m, s, o, r).ok);
  EXPECT_NEAR(r.mesh.colors[0], 0.04f + 0.1f + 0.8f, 1e-6f);
  EXPECT_EQ(r.report.counts.shadow_rays.value(), 0u);
}

// ---------------------------------------------------------------------------
// Ambient occlusion.

// Inside a closed box every ray hits a wall: AO 0 (unbounded distance). On an
// open plane no ray hits anything: AO 1.
TEST(Rays, AmbientOcclusionClosedBoxAndOpenPlane) {
  RayOptions o;
  o.ao_samples = 64;
  o.ao_distance = kInf;
  Mesh box;
  const float b = 1.0f;
  add_quad(box, {-b, -b, -b}, {-b, b, -b}, {b, b, -b}, {b, -b, -b}, {0, 0, -1});
  add_quad(box, {-b, -b, b}, {b, -b, b}, {b, b, b}, {-b, b, b}, {0, 0, 1});
  add_quad(box, {-b, -b, -b}, {b, -b, -b}, {b, -b, b}, {-b, -b, b}, {0, -1, 0});
  add_quad(box, {-b, b, -b}, {-b, b, b}, {b, b, b}, {b, b, -b}, {0, 1, 0});
  add_quad(box, {-b, -b, -b}, {-b, -b, b}, {-b, b, b}, {-b, b, -b}, {-1, 0, 0});
  add_quad(box, {b, -b, -b}, {b, b, -b}, {b, b, b}, {b, -b, b}, {1, 0, 0});
  const std::size_t box_vertices = box.vertex_count();
  Mesh inner = make_plane(4, 0.5f);
  translate(inner, {0.1f, 0.2f, -0.3f});
  append(box, inner);
  std::vector<std::uint32_t> rec;
  for (std::size_t v = box_vertices; v < box.vertex_count(); ++v) rec.push_back(std::uint32_t(v));
  const Traced closed = trace(box, Scene{}, o, rec);
  ASSERT_EQ(closed.ao.size(), rec.size());
  for (float a : closed.ao) EXPECT_EQ(a, 0.0f);
  EXPECT_EQ(closed.vis.size(), 0u);

  const Traced open = trace(make_plane(16, 3.0f), Scene{}, o);
  for (float a : open.ao) EXPECT_EQ(a, 1.0f);
  // The bounded distance: the box's walls are 0.7 .. 1.3 away from the inner plane.
  o.ao_distance = 0.1f;
  for (float a : trace(box, Scene{}, o, rec).ao) EXPECT_EQ(a, 1.0f);
}

// The bottom of a hemispherical bowl (radius R, centre at the origin, open at
// z = 0) sees the sky through the rim: from (0, 0, -R) the rim point
// (R, 0, 0) is at atan(R / R) = 45 degrees from the normal +z, so the open
// directions form a cone of half-angle a = 45 degrees. The cosine-weighted
// fraction of a cone, (1/pi) int_0^a int_0^2pi cos(t) sin(t) dphi dt, is
// sin^2(a) = 0.5. The 128-gon rim is inscribed in the circle, so the opening
// is smaller by at most 1 - cos(pi / 128) (relative), far below the tolerance.
TEST(Rays, BowlBottomAmbientOcclusionIsSinSquared45) {
  Mesh bowl;
  const int rings = 48, segs = 128;
  const float R = 1.0f;
  bowl.positions.insert(bowl.positions.end(), {0.0f, 0.0f, -R});
  bowl.normals.insert(bowl.normals.end(), {0.0f, 0.0f, 1.0f});
  for (int i = 1; i <= rings; ++i) {
    const double t = (kPi / 2) * i / rings;  // angle from the bottom
    for (int j = 0; j < segs; ++j) {
      const double phi = 2 * kPi * j / segs;
      const glm::dvec3 p(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), -std::cos(t));
      bowl.positions.insert(bowl.positions.end(), {float(R * p.x), float(R * p.y), float(R * p.z)});
      bowl.normals.insert(bowl.normals.end(), {float(-p.x), float(-p.y), float(-p.z)});
    }
  }
  auto id = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segs + (j % segs)); };
  for (int j = 0; j < segs; ++j) bowl.triangles.insert(bowl.triangles.end(), {0u, id(1, j + 1), id(1, j)});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segs; ++j)
      bowl.triangles.insert(bowl.triangles.end(),
                            {id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i + 1, j)});
  RayOptions o;
  o.ao_samples = 4096;
  o.ao_distance = kInf;
  const Traced t = trace(bowl, Scene{}, o, {0u});
  EXPECT_NEAR(t.ao[0], 0.5f, 0.01f);
  EXPECT_EQ(t.stats.ao_rays, 4096u);
}

// ---------------------------------------------------------------------------
// Soft shadows. The receiver is the vertex at the origin (normal +z); an
// opaque half-plane {z = h, x < x0} lies between it and the light.

namespace {

// A receiving plane at z = 0 and the half-plane occluder.
Mesh soft_setup(float h, float x0) {
  Mesh m = make_plane(2, 1.0f);
  add_quad(m, {-20, -20, h}, {x0, -20, h}, {x0, 20, h}, {-20, 20, h}, {0, 0, -1});
  return m;
}

float soft_visibility(const Mesh& m, const Light& l, int samples) {
  Scene s;
  s.lights.push_back(l);
  return trace(m, s, shadows_only(samples), {vertex_at(m, {0, 0, 0})}).vis[0];
}

}  // namespace

// Sphere light (centre (0, 0, H), radius R): sampled uniformly over the cone
// of half-angle a = asin(R / H) it subtends. A direction (theta, phi) meets
// z = h at x = h tan(theta) cos(phi), so it passes iff cos(phi) >= k / tan(theta)
// with k = x0 / h: a fraction acos(clamp(k / tan(theta), -1, 1)) / pi of the
// azimuths. Over the cone (density sin(theta)):
//   V = int_0^a sin(t) acos(clamp(k / tan t)) / pi dt / (1 - cos a),
// integrated here with Simpson's rule.
TEST(Rays, SoftShadowSphereLightBehindHalfPlane) {
  const float H = 4.0f, R = 1.0f, h = 1.0f, x0 = 0.1f;
  const double a = std::asin(double(R) / H), k = double(x0) / h;
  const int steps = 20000;
  double integral = 0.0;
  for (int i = 0; i <= steps; ++i) {
    const double t = a * i / steps;
    const double f = t == 0.0 ? 0.0 : std::sin(t) * std::acos(std::clamp(k / std::tan(t), -1.0, 1.0)) / kPi;
    integral += f * (i == 0 || i == steps ? 1 : (i % 2 ? 4 : 2));
  }
  const double expected = integral * (a / steps) / 3.0 / (1.0 - std::cos(a));
  ASSERT_GT(expected, 0.2);
  ASSERT_LT(expected, 0.45);

  const Mesh m = soft_setup(h, x0);
  Light l = Light::light0();
  l.position = glm::vec4(0, 0, H, 1);
  l.area.shape = LightShape::sphere;
  l.area.radius = R;
  double err_small = 0.0, err_large = 0.0;
  for (int n : {1, 4, 16, 64, 256, 1024, 4096}) {
    const double err = std::fabs(soft_visibility(m, l, n) - expected);
    if (n >= 256) {
      EXPECT_LT(err, 0.02) << n << " samples";
    }
    if (n == 4096) {
      EXPECT_LT(err, 0.004);
      err_large = err;
    }
    if (n == 4) err_small = err;
  }
  EXPECT_LE(err_large, std::max(err_small, 0.004));
  // A point light there is fully blocked (the centre is behind the half-plane... x0 > 0).
  l.area.shape = LightShape::point;
  EXPECT_EQ(soft_visibility(m, l, 64), 0.0f);
}

// Rectangle and disk lights facing down at z = 4, half-plane at z = 2: a ray
// to the light point (x, y, 4) crosses z = 2 at x / 2, so it is blocked iff
// x < 2 x0. Uniform by area: a 1 x 1 rectangle centred on the axis has
// V = 0.5 - 2 x0; a disk of radius r has the circular segment beyond d = 2 x0,
// V = (r^2 acos(d / r) - d sqrt(r^2 - d^2)) / (pi r^2).
TEST(Rays, SoftShadowRectangleAndDiskLights) {
  const float x0 = 0.1f, d = 2 * x0, r = 0.5f;
  const Mesh m = soft_setup(2.0f, x0);
  Light l = Light::light0();
  l.position = glm::vec4(0, 0, 4, 1);
  l.area.shape = LightShape::rectangle;
  l.area.u = {1, 0, 0};
  l.area.v = {0, 1, 0};
  EXPECT_NEAR(soft_visibility(m, l, 4096), 0.5 - d, 0.003);
  l.area.shape = LightShape::disk;
  l.area.radius = r;
  l.area.normal = {0, 0, -1};
  const double disk = (r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d)) / (kPi * r * r);
  EXPECT_NEAR(soft_visibility(m, l, 4096), disk, 0.003);
}

// Adaptive soft shadows (RayOptions::noise): each light with a size draws
// its shadow_samples rays at a time until the standard error of its
// visibility is at most the bound (the AO's rule: the binomial
// 255 sqrt(p (1 - p) / n) with p = (k + 1/2) / (n + 1) where the rays agree
// or are fewer than 64, the paired-strata estimate where they disagree at a
// multiple of 64 rays).

// A 1 x 1 rectangle light (light 0's colours) centred at (0, 0, 4).
static Scene rectangle_light_above() {
  Scene s;
  s.lights.push_back(test::unit_rectangle_light({0, 0, 4}));
  return s;
}

// Every ray of a plane under a rectangle light reaches it (k = n). By hand:
// n = 176 gives 255 sqrt(p (1 - p) / 176) = 1.020 steps, n = 192 gives
// 0.936, so with batches of 16 and a bound of 1 each vertex stops at 192. A
// point light's one ray is exact: one ray each, no standard error.
TEST(AdaptiveShadows, AFullyLitReceiverStopsWhereTheBinomialBoundFalls) {
  const Mesh m = make_plane(2, 1.0f);
  Scene s = rectangle_light_above();
  RayOptions o = shadows_only(16);
  o.noise = 1.0;
  const Traced t = trace(m, s, o);
  EXPECT_EQ(t.stats.shadow_rays, 192 * m.vertex_count());
  for (float v : t.vis) EXPECT_EQ(v, 1.0f);
  ASSERT_TRUE(t.stats.shadow_noise.has_value());
  EXPECT_NEAR(t.stats.shadow_noise->max, 0.9355, 1e-3);
  s.lights[0].area.shape = LightShape::point;
  const Traced point = trace(m, s, o);
  EXPECT_EQ(point.stats.shadow_rays, m.vertex_count());
  EXPECT_FALSE(point.stats.shadow_noise.has_value());
}

// With NoiseWeights the bound is on the colour: the visibility's standard
// error times the receiver's weight. By hand, all n rays open, weight 0.5:
// 127.5 sqrt(p (1 - p) / n) is 1.117 steps at n = 80 and 0.932 at n = 96, so
// every vertex stops at 96 rays for a bound of 1; weight 0 stops after the
// first round of 16 with no error; weight 2 (a light brighter than the
// range) needs 510 sqrt(p (1 - p) / n) <= 1: 1.022 at n = 352, 0.978 at 368.
// The weights are per receiver and light: two lights weighed 0.5 and 0 take
// 96 and 16 rays. A negative or NaN weight is an error.
TEST(AdaptiveShadows, NoiseWeightsBoundTheColour) {
  const Mesh m = make_plane(2, 1.0f);
  Scene s = rectangle_light_above();
  RayOptions o = shadows_only(16);
  o.noise = 1.0;
  o.max_samples = 4096;
  const std::size_t n = m.vertex_count();
  for (const auto& [w, rays, reached] : {std::tuple{0.5f, 96u, 0.9319}, {0.0f, 16u, 0.0}, {2.0f, 368u, 0.9780}}) {
    const std::vector<float> light(n, w);
    const NoiseWeights weights{nullptr, light.data()};
    const Traced t = trace(m, s, o, {}, &weights);
    EXPECT_EQ(t.stats.shadow_rays, rays * n) << "weight " << w;
    ASSERT_TRUE(t.stats.shadow_noise.has_value());
    EXPECT_NEAR(t.stats.shadow_noise->max, reached, 1e-3) << "weight " << w;
    for (float v : t.vis) EXPECT_EQ(v, 1.0f);
  }
  s.lights.push_back(s.lights[0]);
  std::vector<float> two(2 * n);
  for (std::size_t v = 0; v < n; ++v) two[2 * v] = 0.5f;
  NoiseWeights weights{nullptr, two.data()};
  EXPECT_EQ(trace(m, s, o, {}, &weights).stats.shadow_rays, (96u + 16u) * n);
  two[3] = -1.0f;
  Traced bad;
  EXPECT_EQ(trace_into(m, s, o, bad, {}, &weights).message, "rays: a noise weight is negative or not finite");
  two[3] = std::nanf("");
  EXPECT_FALSE(trace_into(m, s, o, bad, {}, &weights).ok);
}

// The half-plane of SoftShadowRectangleAndDiskLights: the receiver at the
// origin sees V = 0.5 - 2 x0 = 0.3 of the 1 x 1 rectangle light. Over 64
// seeds the adaptive estimates' RMS error is within the bound and each is
// within 5 bounds; the standard error each reached is at most the bound.
// Its rays disagree, so it stops on the paired-strata estimate of their
// outcomes: for E = 4 the binomial bound would need
// 255^2 * 0.3 * 0.7 / E^2 = 853 rays. The occluder's edge is a line
// u = const on the light, which crosses one column of the 2^a x 2^b boxes
// of n = 2^m rays (a + b = m - 1): its 2^b pairs disagree about half the
// time, the rest agree, so the estimate is about 255 sqrt(2^(b - 1)) / n
// steps: 6.4 to 8 at 64 rays, 4.0 at 128, 2.8 to 3.4 at 256; at 192 rays,
// blocks [0, 128) and [128, 192) weighed (2/3)^2 and (1/3)^2, about
// sqrt(4/9 * 4.0^2 + 1/9 * (6.4 to 8)^2) = 3.4 to 3.8, near the bound:
// it stops at 192 or 256 rays.
TEST(AdaptiveShadows, TheErrorStaysWithinTheBound) {
  const Mesh m = soft_setup(2.0f, 0.1f);
  Scene s = rectangle_light_above();
  for (double bound : {1.0, 4.0}) {
    double sum = 0.0, worst = 0.0;
    for (std::uint32_t seed = 0; seed < 64; ++seed) {
      RayOptions o = shadows_only(16);
      o.noise = bound;
      o.max_samples = 1 << 16;
      o.seed = seed;
      const Traced t = trace(m, s, o, {vertex_at(m, {0, 0, 0})});
      if (bound == 4.0)
        EXPECT_TRUE(t.stats.shadow_rays == 192 || t.stats.shadow_rays == 256) << seed << ": " << t.stats.shadow_rays;
      const double e = 255.0 * (double(t.vis[0]) - 0.3);
      sum += e * e;
      worst = std::max(worst, std::fabs(e));
      ASSERT_TRUE(t.stats.shadow_noise.has_value());
      EXPECT_LE(t.stats.shadow_noise->max, bound);
    }
    EXPECT_LE(std::sqrt(sum / 64.0), bound) << "bound " << bound;
    EXPECT_LE(worst, 5.0 * bound) << "bound " << bound;
  }
}

// A directional light with an angular radius: the half-plane's edge right
// above the receiver (x0 = 0) splits the cone of directions in half.
TEST(Rays, SoftShadowDirectionalAngle) {
  const Mesh m = soft_setup(1.0f, 0.0f);
  Light l = Light::light0();
  l.position = glm::vec4(0, 0, 1, 0);
  l.area.shape = LightShape::disk;
  l.area.angle = 5.0f;
  EXPECT_NEAR(soft_visibility(m, l, 4096), 0.5, 0.003);
}

// ---------------------------------------------------------------------------
// Robustness of the ray origins: far from the origin and tiny meshes.

namespace {

// Shadows (a directional and a point light) and AO of every vertex.
Traced robust_trace(const Mesh& m, glm::vec3 centre, float size) {
  Scene s;
  Light a = Light::light0();
  a.position = glm::vec4(0.4f, 0.7f, 0.6f, 0.0f);
  Light b = Light::light0();
  b.position = glm::vec4(centre + glm::vec3(-0.8f, 0.5f, 0.9f) * (2.0f * size), 1.0f);
  s.lights = {a, b};
  RayOptions o = shadows_only();
  o.ao_samples = 16;
  o.ao_distance = 0.25f * size;
  return trace(m, s, o);
}

float diag(const Mesh& m, glm::vec3& centre) {
  glm::vec3 lo(kInf), hi(-kInf);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    lo = glm::min(lo, pos(m, v));
    hi = glm::max(hi, pos(m, v));
  }
  centre = 0.5f * (lo + hi);
  return glm::length(hi - lo);
}

// Fraction of values that differ by more than 1e-6, and the mean difference.
void compare(const std::vector<float>& a, const std::vector<float>& b, double& frac, double& mean) {
  EXPECT_EQ(a.size(), b.size());
  std::size_t diff = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
    diff += std::fabs(a[i] - b[i]) > 1e-6f;
    sum += std::fabs(a[i] - b[i]);
  }
  frac = a.empty() ? 0.0 : double(diff) / double(a.size());
  mean = a.empty() ? 0.0 : sum / double(a.size());
}

}  // namespace

// The dragon lies at z ~ -1000, where floats are 2^-14 apart: its shadows and
// AO must match those of the same dragon moved to the origin (where they are
// ~1000 times finer), apart from rays that graze an edge. A fixed or
// too-small offset shadows many lit vertices there.
TEST(Rays, FarFromOriginMatchesRecentred) {
  LITBAKE_REQUIRE_SHARED(path, "cgal/ChineseDragon-10kv.off");
  Mesh far;
  Warnings w;
  ASSERT_TRUE(load_mesh(path, far, w).ok);
  glm::vec3 c;
  const float size = diag(far, c);
  ASSERT_LT(c.z, -900.0f);
  Mesh near = far;
  translate(near, -c);
  far.normals.clear();
  near.normals.clear();
  const Traced tf = robust_trace(far, c, size), tn = robust_trace(near, glm::vec3(0.0f), size);
  double frac, mean;
  compare(tf.vis, tn.vis, frac, mean);
  EXPECT_LT(frac, 0.01) << "shadow visibility differs for " << frac * 100 << "% of the vertex-lights";
  compare(tf.ao, tn.ao, frac, mean);
  EXPECT_LT(mean, 0.01) << "AO differs by " << mean << " on average";
  // Not everything is trivially lit: the dragon shadows itself.
  std::size_t shadowed = 0;
  for (float v : tn.vis) shadowed += v == 0.0f;
  EXPECT_GT(shadowed, tn.vis.size() / 20);
}

// The bullet is 2 cm long in metres: scaled by 1024 (exactly, in floats) every
// origin offset scales with it, so the results are the same up to rounding.
TEST(Rays, TinyMeshMatchesScaledCopy) {
  LITBAKE_REQUIRE_SHARED(path, "openfoam/bullet.stl");
  Mesh tiny;
  Warnings w;
  ASSERT_TRUE(load_mesh(path, tiny, w).ok);
  glm::vec3 c;
  const float size = diag(tiny, c);
  ASSERT_LT(size, 0.1f);
  Mesh big = tiny;
  for (float& x : big.positions) x *= 1024.0f;
  tiny.normals.clear();
  big.normals.clear();
  const Traced tt = robust_trace(tiny, c, size), tb = robust_trace(big, c * 1024.0f, size * 1024.0f);
  double frac, mean;
  compare(tt.vis, tb.vis, frac, mean);
  EXPECT_LT(frac, 0.002);
  compare(tt.ao, tb.ao, frac, mean);
  EXPECT_LT(mean, 0.002);
  // The bullet's body below z = 11 mm is a convex cylinder: there, every vertex
  // facing the directional light (n.L > 0.2) sees it. (Above, a groove at
  // z = 14 mm, radius 4.5 against 5 mm, really shadows part of the nose.)
  std::size_t facing = 0, lit = 0;
  NormalStats ns;
  const std::vector<float> n = compute_vertex_normals(tiny.positions, tiny.triangles, NormalWeighting::angle, ns);
  const glm::vec3 L = glm::normalize(glm::vec3(0.4f, 0.7f, 0.6f));
  for (std::size_t v = 0; v < tiny.vertex_count(); ++v)
    if (glm::dot(nrm(n, v), L) > 0.2f && pos(tiny, v).z < 0.011f) {
      ++facing;
      lit += tt.vis[2 * v] == 1.0f;
    }
  EXPECT_GT(facing, 300u);
  EXPECT_EQ(lit, facing);
}

// ---------------------------------------------------------------------------
// Determinism and laziness.

TEST(Rays, SameResultForAnyThreadCountOrderAndRun) {
  Mesh m = make_torus(48, 24);
  Mesh p = make_plane(40, 6.0f);
  translate(p, {0, 0, -0.5f});
  append(m, p);
  Scene s;
  Light a = Light::light0();
  a.position = glm::vec4(1, 2, 3, 1);
  a.area.shape = LightShape::sphere;
  a.area.radius = 0.5f;
  Light b = Light::light0();
  b.position = glm::vec4(-1, 0.5f, 1, 0);
  s.lights = {a, b};
  for (double noise : {0.0, 4.0}) {  // fixed counts, and adaptive sampling
    RayOptions o = shadows_only(8);
    o.ao_samples = 8;
    o.noise = noise;
    Traced ref;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      ref = trace(m, s, o);
    }
    for (int threads : {2, 3, 8}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, threads);
      const Traced t = trace(m, s, o);
      EXPECT_EQ(t.vis, ref.vis) << threads << " threads, noise " << noise;
      EXPECT_EQ(t.ao, ref.ao) << threads << " threads, noise " << noise;
      EXPECT_EQ(t.stats.shadow_rays, ref.stats.shadow_rays);
    }
    o.coherent_order = false;
    const Traced t = trace(m, s, o);
    EXPECT_EQ(t.vis, ref.vis);
    EXPECT_EQ(t.ao, ref.ao);
    o.seed = 7;  // another seed, another (valid) pattern
    const Traced other = trace(m, s, o);
    EXPECT_NE(other.ao, ref.ao);
    EXPECT_NE(other.vis, ref.vis);
  }
}

TEST(Rays, BvhBuiltOnlyWhenARayIsNeeded) {
  const Mesh m = make_plane(8, 2.0f);
  Scene s = one_light({0, 0, 1, 0});
  s.lights[0].cast_shadows = false;
  Traced t = trace(m, s, shadows_only());
  EXPECT_FALSE(t.stats.bvh_built);
  EXPECT_TRUE(t.vis.empty());
  s = one_light({0, 0, -1, 0});  // behind the plane: no vertex can be lit
  t = trace(m, s, shadows_only());
  EXPECT_FALSE(t.stats.bvh_built);
  ASSERT_EQ(t.vis.size(), m.vertex_count());
  for (float v : t.vis) EXPECT_EQ(v, 1.0f);
  RayOptions o;  // neither shadows nor AO
  t = trace(m, one_light({0, 0, 1, 0}), o);
  EXPECT_FALSE(t.stats.bvh_built);
  o.ao_samples = 4;
  t = trace(m, one_light({0, 0, 1, 0}), o);
  EXPECT_TRUE(t.stats.bvh_built);
  EXPECT_EQ(t.stats.ao_rays, 4 * m.vertex_count());
}

// generate_rays gives the rays compute_visibility traces: as many, and their
// origins are the vertices moved by less than the stated offset bound.
TEST(Rays, GeneratedRaysMatchTheTracedOnes) {
  Mesh m = make_icosphere(2);
  Mesh p = make_plane(10, 4.0f);
  translate(p, {0, 0, -1.5f});
  append(m, p);
  const Scene s = one_light({0.2f, 0.3f, 1, 0});
  RayOptions o = shadows_only();
  o.ao_samples = 4;
  const Traced t = trace(m, s, o);
  std::vector<std::uint32_t> rec;
  for (std::size_t v = 0; v < m.vertex_count(); ++v) rec.push_back(std::uint32_t(v));
  PreparedLighting lighting;
  ASSERT_TRUE(prepare_lighting(s, lighting).ok);
  const RayGeometry geo{m.positions.data(), m.vertex_count(), m.triangles.data(), m.triangle_count()};
  const RayReceivers rcv{rec.data(), m.normals.data(), rec.size()};
  std::vector<Ray> sr, ar;
  ASSERT_TRUE(generate_rays(geo, rcv, lighting, o, RayPass::shadows, sr).ok);
  ASSERT_TRUE(generate_rays(geo, rcv, lighting, o, RayPass::ao, ar).ok);
  EXPECT_EQ(sr.size(), t.stats.shadow_rays);
  EXPECT_EQ(ar.size(), t.stats.ao_rays);
  for (const Ray& r : ar) {
    EXPECT_NEAR(glm::length(glm::vec3(r.dir[0], r.dir[1], r.dir[2])), 1.0f, 1e-5f);
    EXPECT_NEAR(r.tfar, 0.1f * std::sqrt(4.0f * 4.0f * 2.0f + 2.5f * 2.5f), 1e-5f) << "auto AO distance: 10% of the diagonal";
  }
}

// ---------------------------------------------------------------------------
// The bake pipeline and the CLI.

TEST(Rays, BakeWithAoAndMaterialsGathersPerGroup) {
  // Two materials on a plane under a blocking quad: the AO and shadows must be
  // gathered with the vertices of each material group.
  Mesh m = make_plane(6, 2.0f);
  m.materials = {NamedMaterial{"a", Material{}}, NamedMaterial{"b", Material{}}};
  m.materials[1].material.ambient = glm::vec4(1, 1, 1, 1);
  m.triangle_material.assign(m.triangle_count(), 0);
  for (std::size_t t = 0; t < m.triangle_count() / 2; ++t) m.triangle_material[t] = 1;
  const std::size_t plane_tris = m.triangle_count();
  add_quad(m, {-3, -3, 0.5f}, {3, -3, 0.5f}, {3, 3, 0.5f}, {-3, 3, 0.5f}, {0, 0, -1});
  m.triangle_material.resize(m.triangle_count(), 0);
  m.triangle_source.resize(m.triangle_count());
  Scene s = one_light({0, 0, 1, 0});
  BakeOptions o;
  o.rays.shadows = true;
  o.rays.ao_samples = 16;
  o.rays.ao_distance = 0.25f;  // reaches the quad at 0.5 only for grazing rays
  o.write_ao = true;
  o.write.colors = ColorType::float32;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(m, s, o, r).ok);
  ASSERT_EQ(r.mesh.ao.size(), r.mesh.vertex_count());
  // Vertices of the plane: shadowed by the quad, so only ambient (0.2 * 0.2 = 0.04 or 0.2 * 1) * AO.
  for (std::size_t t = 0; t < plane_tris; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = r.mesh.triangles[3 * t + k];
      const float amb = m.triangle_material[t] == 1 ? 0.2f : 0.04f;
      EXPECT_GT(r.mesh.ao[v], 0.5f);
      EXPECT_LE(r.mesh.ao[v], 1.0f);
      EXPECT_NEAR(r.mesh.colors[4 * v], amb * r.mesh.ao[v], 1e-5f) << "vertex " << v;
    }
  EXPECT_GT(r.report.counts.ao_rays.value(), 0u);
}

namespace {

int run_cli(const std::string& args, std::string& out) {
  const std::string cmd = std::string(LITBAKE_CLI) + " " + args + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::size_t n;
  out.clear();
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(Rays, CliShadowsAndAo) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("litbake-rays-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string in = litbake::test::project_path("meshes/torus.ply");
  const std::string out = (dir / "t.ply").string();
  std::string text;
  ASSERT_EQ(run_cli("bake " + in + " -o " + out + " --shadows --ao 8 --ao-distance 0.5 --write-ao --ascii", text), 0) << text;
  EXPECT_NE(text.find("rays"), std::string::npos) << text;
  std::ifstream f(out);
  const std::string ply((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(ply.find("property float ao"), std::string::npos);
  EXPECT_EQ(run_cli("bake " + in + " -o " + out + " --ao 8 --ao-distance inf -q", text), 0) << text;
  EXPECT_TRUE(text.empty()) << text;
  EXPECT_NE(run_cli("bake " + in + " -o " + out + " --write-ao", text), 0);
  EXPECT_NE(text.find("--write-ao: needs --ao > 0"), std::string::npos) << text;
  EXPECT_NE(run_cli("bake " + in + " -o " + out + " --ao-distance -1 --ao 4", text), 0);
  EXPECT_NE(run_cli("bake " + in + " -o " + out + " --shadow-samples 0 --shadows", text), 0);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------
// The scene's "area" key.

TEST(Rays, SceneAreaParsesAndRoundTrips) {
  Scene s;
  ASSERT_TRUE(parse_scene(R"({"lights": [
      {"position": [0, 2, 0, 1], "area": {"shape": "sphere", "radius": 0.25}},
      {"position": [0, 2, 0, 1], "spot_direction": [0, -2, 0], "area": {"shape": "disk", "radius": 0.5}},
      {"position": [0, 2, 0, 1], "area": {"shape": "rectangle", "u": [0.5, 0, 0], "v": [0, 0, 0.25]}},
      {"position": [0, 0, 1, 0], "area": {"shape": "sphere", "angle": 0.27}}]})", s).ok);
  ASSERT_EQ(s.lights.size(), 4u);
  EXPECT_EQ(s.lights[0].area.shape, LightShape::sphere);
  EXPECT_EQ(s.lights[0].area.radius, 0.25f);
  EXPECT_EQ(s.lights[1].area.shape, LightShape::disk);
  EXPECT_EQ(s.lights[1].area.normal, glm::vec3(0, -1, 0));  // from spot_direction, normalised
  EXPECT_EQ(s.lights[2].area.v, glm::vec3(0, 0, 0.25f));
  EXPECT_EQ(s.lights[3].area.angle, 0.27f);
  EXPECT_EQ(Light{}.area.shape, LightShape::point);
  Scene back;
  ASSERT_TRUE(parse_scene(scene_to_json(s), back).ok) << scene_to_json(s);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.lights[i].area.shape, s.lights[i].area.shape);
    EXPECT_EQ(back.lights[i].area.radius, s.lights[i].area.radius);
    EXPECT_EQ(back.lights[i].area.angle, s.lights[i].area.angle);
    EXPECT_EQ(back.lights[i].area.u, s.lights[i].area.u);
  }
}

TEST(Rays, SceneAreaErrorsNameTheKeyPath) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"lights": [{"position": [0,1,0,1], "area": 3}]})", "lights[0].area: must be an object"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {}}]})", "lights[0].area.shape: missing"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "cube"}}]})", "lights[0].area.shape: must be \"sphere\""},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "sphere"}}]})", "lights[0].area.radius: missing"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "sphere", "radius": -1}}]})", "lights[0].area.radius: must be > 0, got -1"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "sphere", "radius": 1, "u": [1,0,0]}}]})", "lights[0].area.u: unknown key"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "disk", "radius": 1, "normal": [0,0,0]}}]})", "lights[0].area.normal: must not be zero"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "rectangle", "u": [1,0,0]}}]})", "lights[0].area.v: missing"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "rectangle", "u": [1,0,0], "v": [2,0,0]}}]})", "lights[0].area.v: must not be parallel to u"},
      {R"({"lights": [{"position": [0,1,0,1], "area": {"shape": "sphere", "angle": 1}}]})", "lights[0].area.angle: only directional lights"},
      {R"({"lights": [{}, {"position": [0,0,1,0], "area": {"shape": "sphere", "radius": 1}}]})", "lights[1].area.radius: a directional light's size is its angular radius"},
      {R"({"lights": [{"position": [0,0,1,0], "area": {"shape": "rectangle"}}]})", "lights[0].area.shape: a directional light's size is an angle"},
      {R"({"lights": [{"position": [0,0,1,0], "area": {"shape": "disk", "angle": 90}}]})", "lights[0].area.angle: must be in (0, 90), got 90"},
  };
  for (const auto& [json, msg] : cases) {
    Scene s;
    const Status st = parse_scene(json, s);
    EXPECT_FALSE(st.ok) << json;
    EXPECT_NE(st.message.find(msg), std::string::npos) << "got: " << st.message << "\nwant: " << msg;
  }
}

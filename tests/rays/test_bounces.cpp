// Bounces (RayOptions::bounces, docs/lighting-model.md "Bounces"): closed
// forms derived here. The furnace: inside a closed sphere of emission e and
// diffuse reflectance rho, with no lights and no ambient light, every
// gather ray sees the same light, so after N bounces every vertex is
// e (1 + rho + ... + rho^N). A plane under an open sky sees the environment
// with every ray. A point below an emitting square sees its emission times
// the square's view factor (Hottel's closed form for a differential area and
// a parallel rectangle). And the sides: a surface's unlit side sends nothing.
#include "support/test_support.h"
#include "support/surface_scenes.h"

#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/options.h>
#include <litbake/scene.h>
#include <litbake/surface_error.h>

#include "surface/surface_truth.h"

#include <cmath>
#include <numbers>

using namespace litbake;
using litbake::test::surface_of;

namespace {

// A scene with no light and no ambient light: only emission and bounces.
Scene dark_scene(const glm::vec3& emission, const glm::vec3& diffuse) {
  Scene s = default_scene();
  s.lights.clear();
  s.light_model.ambient = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  s.material.ambient = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  s.material.specular = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
  s.material.emission = glm::vec4(emission, 1.0f);
  s.material.diffuse = glm::vec4(diffuse, 1.0f);
  return s;
}

BakeOptions bounce_options(int bounces, int samples) {
  BakeOptions o;
  o.rays.bounces = bounces;
  o.rays.bounce_samples = samples;
  return o;
}

// Reverses every triangle's winding and negates the normals: the inside
// of a closed mesh becomes its front.
Mesh inside_out(Mesh m) {
  for (std::size_t t = 0; t < m.triangles.size(); t += 3) std::swap(m.triangles[t + 1], m.triangles[t + 2]);
  for (float& n : m.normals) n = -n;
  return m;
}

// Appends b to a, moved by `offset` (positions, normals, triangles).
void append(Mesh& a, const Mesh& b, const glm::vec3& offset) {
  const auto base = std::uint32_t(a.vertex_count());
  for (std::size_t i = 0; i < b.positions.size(); ++i) a.positions.push_back(b.positions[i] + offset[int(i % 3)]);
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  for (std::uint32_t i : b.triangles) a.triangles.push_back(base + i);
  a.counts.file_vertices = a.vertex_count();
  a.counts.file_faces = a.triangle_count();
}

// The output vertex at `p` whose normal is `n` (the side it shows).
std::size_t vertex_at(const BakedMesh& m, const glm::vec3& p, const glm::vec3& n) {
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 q(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    const glm::vec3 w(m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]);
    if (glm::length(q - p) < 1e-6f && glm::dot(glm::normalize(w), n) > 0.999f) return v;
  }
  ADD_FAILURE() << "no output vertex at the point with that normal";
  return 0;
}

double geometric_sum(double e, double rho, int n) {
  double sum = 0.0, term = e;
  for (int k = 0; k <= n; ++k, term *= rho) sum += term;
  return sum;
}

TEST(Bounces, FurnaceEveryVertexIsTheGeometricSum) {
  const Mesh sphere = inside_out(make_icosphere(3));
  const glm::vec3 e(0.1f, 0.2f, 0.05f), rho(0.5f, 0.25f, 0.9f);
  for (int n : {1, 2, 5}) {
    BakeResult r;
    ASSERT_TRUE(bake_mesh(sphere, dark_scene(e, rho), bounce_options(n, 16), r).ok);
    ASSERT_EQ(r.report.counts.bounce_rays, std::optional<std::uint64_t>(16 * sphere.vertex_count()));
    for (int c = 0; c < 3; ++c) {
      const double want = geometric_sum(e[c], rho[c], n);
      for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v)
        ASSERT_NEAR(r.mesh.colors[4 * v + c], want, 1e-3) << "bounces " << n << ", channel " << c << ", vertex " << v;
    }
  }
}

TEST(Bounces, FurnaceBeyondOneIsClampedOrKeptWithHdr) {
  const Mesh sphere = inside_out(make_icosphere(2));
  const double want = geometric_sum(0.2, 0.9, 20);  // 1.78
  BakeOptions o = bounce_options(20, 8);
  BakeResult clamped, hdr;
  ASSERT_TRUE(bake_mesh(sphere, dark_scene(glm::vec3(0.2f), glm::vec3(0.9f)), o, clamped).ok);
  o.clamp = false;
  o.write.colors = ColorType::float32;
  ASSERT_TRUE(bake_mesh(sphere, dark_scene(glm::vec3(0.2f), glm::vec3(0.9f)), o, hdr).ok);
  for (std::size_t v = 0; v < hdr.mesh.vertex_count(); ++v) {
    ASSERT_EQ(clamped.mesh.colors[4 * v], 1.0f);
    ASSERT_NEAR(hdr.mesh.colors[4 * v], want, 1e-3 * want);
  }
}

TEST(Bounces, UnderAnOpenSkyEveryRaySeesTheEnvironment) {
  const Mesh plane = make_plane(4);
  Scene s = dark_scene(glm::vec3(0.0f), glm::vec3(0.5f, 0.25f, 1.0f));
  for (int n : {1, 3}) {
    BakeResult black, sky;
    ASSERT_TRUE(bake_mesh(plane, s, bounce_options(n, 8), black).ok);
    s.environment = glm::vec3(0.3f, 0.6f, 0.9f);
    ASSERT_TRUE(bake_mesh(plane, s, bounce_options(n, 8), sky).ok);
    s.environment = glm::vec3(0.0f);
    for (std::size_t v = 0; v < sky.mesh.vertex_count(); ++v) {
      for (int c = 0; c < 3; ++c) EXPECT_EQ(black.mesh.colors[4 * v + c], 0.0f);
      EXPECT_NEAR(sky.mesh.colors[4 * v], 0.15f, 1e-6f);
      EXPECT_NEAR(sky.mesh.colors[4 * v + 1], 0.15f, 1e-6f);
      EXPECT_NEAR(sky.mesh.colors[4 * v + 2], 0.9f, 1e-6f);
    }
  }
}

// The view factor from a differential area to a parallel rectangle whose
// corner lies above it, sides a and b at height h (Hottel; Howell's catalogue
// of configuration factors, B-3).
double corner_view_factor(double a, double b, double h) {
  const double x = a / h, y = b / h;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2.0 * std::numbers::pi);
}

// Two squares one above the other, 1 apart: the lower one 2 x 2 facing up,
// the upper one `upper_size` wide showing `upper_normal` (+z: its back faces
// the lower one).
Mesh facing_squares(float upper_normal, float upper_size = 2.0f) {
  Mesh m = make_plane(8);
  Mesh upper = upper_normal < 0.0f ? inside_out(make_plane(8, upper_size)) : make_plane(8, upper_size);
  append(m, upper, glm::vec3(0.0f, 0.0f, 1.0f));
  return m;
}

TEST(Bounces, BelowAnEmittingSquareTheViewFactorClosedForm) {
  // Both squares emit e and reflect rho: after one bounce the lower centre
  // is e + rho * e * F, F = 4 corner factors of a 1 x 1 corner at height 1.
  const double e = 0.25, rho = 0.5, F = 4.0 * corner_view_factor(1.0, 1.0, 1.0);  // 0.5541
  BakeResult r;
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f), dark_scene(glm::vec3(float(e)), glm::vec3(float(rho))),
                        bounce_options(1, 4096), r)
                  .ok);
  const std::size_t centre = vertex_at(r.mesh, glm::vec3(0.0f), glm::vec3(0, 0, 1));
  const double measured = (r.mesh.colors[4 * centre] - e) / (rho * e);
  EXPECT_NEAR(measured, F, 5e-3) << "view factor";
}

TEST(Bounces, TwoSidedLightLeavesTheBackWithTheBackMaterial) {
  // The upper square faces away (+z); two-sided lighting without a viewer
  // writes both sides, and its back (the back material, emission e_b) is
  // what the lower square sees.
  const double e = 0.25, e_back = 0.4, rho = 0.5, F = 4.0 * corner_view_factor(1.0, 1.0, 1.0);
  Scene s = dark_scene(glm::vec3(float(e)), glm::vec3(float(rho)));
  s.light_model.two_side = true;
  Material back = s.material;
  back.emission = glm::vec4(glm::vec3(float(e_back)), 1.0f);
  s.back_material = back;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(facing_squares(+1.0f), s, bounce_options(1, 4096), r).ok);
  ASSERT_TRUE(r.mesh.faces_per_side);
  const std::size_t centre = vertex_at(r.mesh, glm::vec3(0.0f), glm::vec3(0, 0, 1));
  EXPECT_NEAR((r.mesh.colors[4 * centre] - e) / (rho * e_back), F, 5e-3);
}

TEST(Bounces, AOneSidedSurfaceSendsNothingFromItsBack) {
  // One-sided lighting lights the front only: the upper square's back,
  // which the lower square sees, sends no light, and the lower square keeps
  // its emission exactly. The upper one's front sees only the black sky.
  BakeResult r;
  ASSERT_TRUE(bake_mesh(facing_squares(+1.0f), dark_scene(glm::vec3(0.25f), glm::vec3(0.5f)), bounce_options(2, 64), r)
                  .ok);
  for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v) EXPECT_EQ(r.mesh.colors[4 * v], 0.25f) << v;
}

TEST(Bounces, LightLeavesWithItsDiffuseTermAndItsShadowsOnly) {
  // A light straight down onto the lower square, OpenGL's default light 0
  // with specular, and ambient light: the lower square sends rho * (n . L)
  // = rho up, never its ambient or specular terms, so the upper square (its
  // front down, unlit by the light) gains rho * rho * F. With shadows a
  // wider upper square hides the lower one from the light and gains nothing.
  const double rho = 0.8, F = 4.0 * corner_view_factor(1.0, 1.0, 1.0);
  Scene s = default_scene();  // light 0 at (0, 0, 1, 0), global ambient 0.2
  s.material.specular = glm::vec4(1.0f);
  s.material.shininess = 10.0f;
  const Mesh m = facing_squares(-1.0f);
  BakeResult plain, bounced, shadowed;
  ASSERT_TRUE(bake_mesh(m, s, BakeOptions{}, plain).ok);
  ASSERT_TRUE(bake_mesh(m, s, bounce_options(1, 4096), bounced).ok);
  BakeOptions o = bounce_options(1, 256);
  o.rays.shadows = true;
  BakeResult wide;
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f, 3.0f), s, BakeOptions{}, wide).ok);
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f, 3.0f), s, o, shadowed).ok);
  const std::size_t lower = vertex_at(plain.mesh, glm::vec3(0.0f), glm::vec3(0, 0, 1));
  const std::size_t upper = vertex_at(plain.mesh, glm::vec3(0, 0, 1), glm::vec3(0, 0, -1));
  ASSERT_GT(plain.mesh.colors[4 * lower], 0.9f);  // lit: ambient + diffuse + specular
  EXPECT_NEAR((bounced.mesh.colors[4 * upper] - plain.mesh.colors[4 * upper]) / (rho * rho), F, 5e-3);
  const std::size_t covered = vertex_at(wide.mesh, glm::vec3(0, 0, 1), glm::vec3(0, 0, -1));
  for (int c = 0; c < 4; ++c) EXPECT_EQ(shadowed.mesh.colors[4 * covered + c], wide.mesh.colors[4 * covered + c]);
}

// Bakes `o` with 1 and with 2 threads: the colours and the gather rays agree.
void expect_same_for_one_and_two_threads(const Mesh& m, const Scene& s, BakeOptions o) {
  o.threads = 1;
  BakeResult one, two;
  ASSERT_TRUE(bake_mesh(m, s, o, one).ok);
  o.threads = 2;
  ASSERT_TRUE(bake_mesh(m, s, o, two).ok);
  EXPECT_EQ(one.mesh.colors, two.mesh.colors);
  EXPECT_EQ(one.report.counts.bounce_rays, two.report.counts.bounce_rays);
}

TEST(Bounces, SameColoursForAnyThreadCount) {
  expect_same_for_one_and_two_threads(facing_squares(-1.0f), dark_scene(glm::vec3(0.25f), glm::vec3(0.5f)),
                                      bounce_options(3, 32));
}

TEST(Bounces, ZeroBouncesTracesNothingAndChangesNothing) {
  const Mesh m = facing_squares(-1.0f);
  Scene s = dark_scene(glm::vec3(0.25f), glm::vec3(0.5f));
  s.environment = glm::vec3(1.0f);
  BakeResult plain, zero;
  ASSERT_TRUE(bake_mesh(m, s, BakeOptions{}, plain).ok);
  BakeOptions o;
  o.rays.bounce_samples = 7;
  ASSERT_TRUE(bake_mesh(m, s, o, zero).ok);
  EXPECT_EQ(plain.mesh.colors, zero.mesh.colors);
  EXPECT_FALSE(zero.report.counts.bounce_rays.has_value());
}

TEST(Bounces, OptionRangesAndTheErrorToolsAreChecked) {
  BakeOptions o;
  o.rays.bounces = 101;
  EXPECT_EQ(validate(o).option, "bounces");
  o.rays.bounces = 2;
  o.rays.bounce_samples = 0;
  EXPECT_EQ(validate(o).option, "bounce-samples");
  o.rays.bounce_samples = 64;
  EXPECT_FALSE(validate(o));
  o.measure_error = true;  // the error tools gather too (BounceTruth below)
  o.fit = ColorFit::least_squares;
  o.max_error = 1.0;
  EXPECT_FALSE(validate(o));
  BakeOptions idle;
  EXPECT_EQ(idle_options(idle, {"bounce-samples"}, default_scene(), "").size(), 1u);
}

TEST(Bounces, TheSceneKeyEnvironment) {
  Scene s;
  ASSERT_TRUE(parse_scene(R"({"environment": [0.5, 0.25, 2]})", s).ok);
  EXPECT_EQ(s.environment, glm::vec3(0.5f, 0.25f, 2.0f));
  Scene back;
  ASSERT_TRUE(parse_scene(scene_to_json(s), back).ok);
  EXPECT_EQ(back.environment, s.environment);
  EXPECT_EQ(default_scene().environment, glm::vec3(0.0f));
  const Status bad = parse_scene(R"({"environment": [1, 2]})", s);
  ASSERT_FALSE(bad.ok);
  EXPECT_EQ(bad.message.rfind("environment:", 0), 0u) << bad.message;
}

// The per-pixel truth with bounces (surface/surface_bounces.h): each sample
// point between the vertices gathers L_{N-1} itself, so the closed forms
// above hold at every sample, not only at the vertices.

// The truth of `m` baked under `scene` with `o`'s rays, at its samples.
// `input_colors`: the colour material's colours per vertex of m, if any.
std::vector<float> truth_of(const BakedMesh& m, const Scene& scene, const BakeOptions& o, SurfaceSamples& samples,
                            const std::vector<float>* input_colors = nullptr) {
  PreparedLighting lighting;
  EXPECT_TRUE(prepare_lighting(scene, lighting).ok);
  SurfaceErrorOptions so;
  so.rays = o.rays;
  so.shade.clamp = o.clamp;
  BakedSurface s = surface_of(m);
  if (input_colors) s.input_colors = input_colors->data();
  samples = surface_samples(s.positions, s.triangles, s.triangle_count, 4.0);
  std::vector<float> truth;
  EXPECT_TRUE(surface_truth(s, lighting, so, samples, truth).ok);
  return truth;
}

// Sample i's point on m.
glm::dvec3 sample_point(const BakedMesh& m, const SurfaceSamples& samples, std::size_t i) {
  const std::uint32_t* tri = &m.triangles[3 * std::size_t(samples.triangle[i])];
  const float b1 = samples.bary[2 * i], b2 = samples.bary[2 * i + 1], b0 = 1.0f - b1 - b2;
  glm::dvec3 p(0.0);
  for (int k = 0; k < 3; ++k)
    p += double(k == 0 ? b0 : k == 1 ? b1 : b2) *
         glm::dvec3(m.positions[3 * tri[k]], m.positions[3 * tri[k] + 1], m.positions[3 * tri[k] + 2]);
  return p;
}

// Sample i of `samples` on the emitting squares' bake `m`: false on the
// upper square; on the lower one, `F` gets the view factor of the upper
// square from the sample's point (x, y): the four rectangles with a corner
// above it, F(1-x, 1-y) + F(1+x, 1-y) + F(1-x, 1+y) + F(1+x, 1+y).
bool lower_view_factor(const BakedMesh& m, const SurfaceSamples& samples, std::size_t i, double& F) {
  const glm::dvec3 p = sample_point(m, samples, i);
  if (p.z > 0.5) return false;
  F = corner_view_factor(1 - p.x, 1 - p.y, 1) + corner_view_factor(1 + p.x, 1 - p.y, 1) +
      corner_view_factor(1 - p.x, 1 + p.y, 1) + corner_view_factor(1 + p.x, 1 + p.y, 1);
  return true;
}

TEST(BounceTruth, FurnaceEverySampleIsTheGeometricSum) {
  const Mesh sphere = inside_out(make_icosphere(2));
  const glm::vec3 e(0.1f, 0.2f, 0.05f), rho(0.5f, 0.25f, 0.9f);
  for (int n : {1, 3}) {
    const BakeOptions o = bounce_options(n, 16);
    BakeResult r;
    ASSERT_TRUE(bake_mesh(sphere, dark_scene(e, rho), o, r).ok);
    SurfaceSamples samples;
    const std::vector<float> truth = truth_of(r.mesh, dark_scene(e, rho), o, samples);
    ASSERT_GT(samples.triangle.size(), 3 * r.mesh.triangle_count() - 1);
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < samples.triangle.size(); ++i)
        ASSERT_NEAR(truth[3 * i + c], geometric_sum(e[c], rho[c], n), 1e-3) << "bounces " << n << " sample " << i;
  }
}

TEST(BounceTruth, BelowAnEmittingSquareEachPointSeesItsOwnViewFactor) {
  // As BelowAnEmittingSquareTheViewFactorClosedForm, at every sample of the
  // lower square: a point (x, y) under the square [-1, 1]^2 at height 1
  // sees the four rectangles with a corner above it, so its truth is
  // e + rho e (F(1-x, 1-y) + F(1+x, 1-y) + F(1-x, 1+y) + F(1+x, 1+y)).
  const double e = 0.25, rho = 0.5;
  const Scene scene = dark_scene(glm::vec3(float(e)), glm::vec3(float(rho)));
  const BakeOptions o = bounce_options(1, 4096);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f), scene, o, r).ok);
  SurfaceSamples samples;
  const std::vector<float> truth = truth_of(r.mesh, scene, o, samples);
  double worst = 0.0, sum = 0.0;
  std::size_t lower = 0;
  for (std::size_t i = 0; i < samples.triangle.size(); ++i) {
    double F;
    if (!lower_view_factor(r.mesh, samples, i, F)) continue;  // the upper square
    ++lower;
    const double d = std::fabs((truth[3 * i] - e) / (rho * e) - F);
    worst = std::max(worst, d);
    sum += d;
  }
  ASSERT_GT(lower, 500u);
  EXPECT_LT(sum / double(lower), 5e-3);
  EXPECT_LT(worst, 2e-2);
}

// With a noise bound the truth's gather at each sample is adaptive too, on
// the value its final gather averages: in the furnace every sample still
// gets the geometric sum; below the emitting square each lower sample's
// truth against its own view factor has RMS within E steps and each within
// 5 E.
TEST(BounceTruth, WithANoiseBoundTheSamplesGatherAdaptively) {
  const glm::vec3 e(0.1f, 0.2f, 0.05f), rho(0.5f, 0.25f, 0.9f);
  BakeOptions o = bounce_options(2, 16);
  o.rays.noise = 0.5;
  const Mesh sphere = inside_out(make_icosphere(2));
  BakeResult r;
  ASSERT_TRUE(bake_mesh(sphere, dark_scene(e, rho), o, r).ok);
  SurfaceSamples samples;
  std::vector<float> truth = truth_of(r.mesh, dark_scene(e, rho), o, samples);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < samples.triangle.size(); ++i)
      ASSERT_NEAR(truth[3 * i + c], geometric_sum(e[c], rho[c], 2), 1e-3) << "sample " << i;

  const double ee = 0.25, rr = 0.5;
  const Scene scene = dark_scene(glm::vec3(float(ee)), glm::vec3(float(rr)));
  for (double bound : {1.0, 2.0}) {
    BakeOptions a = bounce_options(1, 16);
    a.rays.noise = bound;
    a.rays.max_samples = 1 << 16;
    ASSERT_TRUE(bake_mesh(facing_squares(-1.0f), scene, a, r).ok);
    truth = truth_of(r.mesh, scene, a, samples);
    double sum = 0.0, worst = 0.0;
    std::size_t lower = 0;
    for (std::size_t i = 0; i < samples.triangle.size(); ++i) {
      double F;
      if (!lower_view_factor(r.mesh, samples, i, F)) continue;  // the upper square
      ++lower;
      const double err = 255.0 * (double(truth[3 * i]) - (ee + rr * ee * F));
      sum += err * err;
      worst = std::max(worst, std::fabs(err));
    }
    ASSERT_GT(lower, 500u);
    EXPECT_LE(std::sqrt(sum / double(lower)), bound) << "bound " << bound;
    EXPECT_LE(worst, 5.0 * bound) << "bound " << bound;
  }
}

TEST(BounceTruth, TheErrorToolsMeasureTheBounceLight) {
  // The bake of the emitting squares against its own truth: the vertices
  // carry the same closed form as the samples, so the error left is the
  // interpolation of a smooth view factor (small), not the missing bounce
  // light (rho e F, about 0.07, 18 steps at the centre).
  const Scene scene = dark_scene(glm::vec3(0.25f), glm::vec3(0.5f));
  BakeOptions o = bounce_options(1, 1024);
  o.measure_error = true;
  o.write.colors = ColorType::float32;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f), scene, o, r).ok);
  ASSERT_TRUE(r.report.error.has_value());
  EXPECT_LT(r.report.error->rms, 1.0);
  EXPECT_LT(r.report.error->max, 3.0);
  BakeOptions plain = o;
  plain.rays.bounces = 0;
  BakeResult without;
  ASSERT_TRUE(bake_mesh(facing_squares(-1.0f), scene, plain, without).ok);
  EXPECT_NEAR(without.report.error->rms, 0.0, 1e-3);  // emission only: exact
}

}  // namespace

// Adaptive AO (RayOptions::noise): rays drawn ao_samples at a time until
// the standard error the AO factor puts in the colour is at most the bound:
// the factor's, times the colour per unit of it (NoiseWeights, from the
// bake's own shades). The factor's: where the rays all agree, or below 64
// rays, the binomial 255 sqrt(p (1 - p) / n) with p = (k + 1/2) / (n + 1);
// where they disagree at a multiple of 64 rays, the paired-strata estimate
// of their outcomes.
namespace {

// A scene whose colour is `a` times the AO factor in R, G and B: no lights,
// global ambient 1, material ambient a, nothing else.
Scene ambient_scene(float a) {
  Scene s = dark_scene(glm::vec3(0.0f), glm::vec3(0.0f));
  s.light_model.ambient = glm::vec4(1.0f);
  s.material.ambient = glm::vec4(a, a, a, 1.0f);
  return s;
}

// Under an open sky every ray is open (k = n). By hand, with the colour the
// AO factor itself (a = 1): n = 176 gives 255 sqrt(p (1 - p) / 176) = 1.020
// steps, n = 192 gives 0.936: with a bound of 1 step and batches of 16, every
// vertex stops at 192 rays. Where AO scales half the colour (a = 0.5) the
// colour's standard error is half the factor's: n = 80 gives 1.117 steps,
// n = 96 gives 0.932, so 96 rays; but where the factor is written too
// (write_ao) it is an output of its own, 192 again. Where AO scales nothing
// (a = 0), the first round: 16 rays.
TEST(AdaptiveAo, AnOpenPlaneStopsWhereTheBinomialBoundFallsBelowE) {
  const Mesh plane = make_plane(4);
  const std::size_t n = plane.vertex_count();
  BakeOptions o;
  o.rays.ao_samples = 16;
  o.rays.noise = 1.0;
  o.write_ao = true;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(plane, ambient_scene(1.0f), o, r).ok);
  EXPECT_EQ(r.report.counts.ao_rays, std::optional<std::uint64_t>(192 * n));
  for (float a : r.mesh.ao) EXPECT_EQ(a, 1.0f);
  ASSERT_TRUE(r.report.ao_noise.has_value());
  EXPECT_NEAR(r.report.ao_noise->max, 0.9355, 1e-3);
  ASSERT_TRUE(bake_mesh(plane, ambient_scene(0.5f), o, r).ok);
  EXPECT_EQ(r.report.counts.ao_rays, std::optional<std::uint64_t>(192 * n));
  o.write_ao = false;
  ASSERT_TRUE(bake_mesh(plane, ambient_scene(0.5f), o, r).ok);
  EXPECT_EQ(r.report.counts.ao_rays, std::optional<std::uint64_t>(96 * n));
  EXPECT_NEAR(r.report.ao_noise->max, 0.9319, 1e-3);
  ASSERT_TRUE(bake_mesh(plane, ambient_scene(0.0f), o, r).ok);
  EXPECT_EQ(r.report.counts.ao_rays, std::optional<std::uint64_t>(16 * n));
  EXPECT_EQ(r.report.ao_noise->max, 0.0f);
  o.rays.max_samples = 100;  // the cap stops it first: 96 + 4 rays
  ASSERT_TRUE(bake_mesh(plane, ambient_scene(1.0f), o, r).ok);
  EXPECT_EQ(r.report.counts.ao_rays, std::optional<std::uint64_t>(100 * n));
}

// A sphere of radius 0.8 just over a 4 x 4 plane.
Mesh sphere_over_plane() {
  Mesh m = make_plane(8, 4.0f);
  append(m, make_icosphere(1, 0.8f), glm::vec3(0.0f, 0.0f, 0.85f));
  return m;
}

// A sphere resting over a plane: the AO varies from open to half closed.
// The colours' RMS error against a 16384-ray reference is within the bound
// (the bound is a standard error, so the RMS over many vertices is at most
// it), and every vertex is within 5 bounds: where AO is the whole colour
// (a = 1) and where it is 0.3 of it, which takes fewer rays for the same
// bound.
TEST(AdaptiveAo, TheErrorStaysWithinTheBound) {
  const Mesh m = sphere_over_plane();
  BakeOptions fixed;
  fixed.rays.ao_samples = 16384;
  fixed.rays.ao_distance = 2.0;
  fixed.write_ao = true;
  BakeResult reference;
  ASSERT_TRUE(bake_mesh(m, ambient_scene(1.0f), fixed, reference).ok);
  for (double bound : {1.0, 3.0}) {
    std::uint64_t whole_rays = 0;
    for (float a : {1.0f, 0.3f}) {
      BakeOptions o = fixed;
      o.rays.ao_samples = 16;
      o.rays.noise = bound;
      o.rays.max_samples = 1 << 20;
      o.rays.seed = 5;
      o.write.colors = ColorType::float32;
      o.write_ao = false;  // the factor not an output of its own: the colour's bound alone
      BakeResult r;
      ASSERT_TRUE(bake_mesh(m, ambient_scene(a), o, r).ok);
      double sum = 0.0, worst = 0.0;
      const std::size_t count = r.mesh.vertex_count();
      ASSERT_EQ(count, reference.mesh.ao.size());
      for (std::size_t v = 0; v < count; ++v) {
        const double e = 255.0 * (double(r.mesh.colors[4 * v]) - double(a) * double(reference.mesh.ao[v]));
        sum += e * e;
        worst = std::max(worst, std::fabs(e));
      }
      EXPECT_LE(std::sqrt(sum / double(count)), bound) << "bound " << bound << ", a " << a;
      EXPECT_LE(worst, 5.0 * bound) << "bound " << bound << ", a " << a;
      EXPECT_LE(r.report.ao_noise->max, bound);
      EXPECT_LT(*r.report.counts.ao_rays, 16384u * count);
      if (a == 1.0f) whole_rays = *r.report.counts.ao_rays;
      else EXPECT_LT(2 * *r.report.counts.ao_rays, whole_rays) << "bound " << bound;
    }
  }
}

// Soft shadows bounded in the colour: the sphere over the plane under a
// 1 x 1 rectangle light 3 above, diffuse only, so a vertex's colour is
// d (n . l) times its visibility, and the weight its bound scales by is
// d (n . l). Against a 16384-ray reference the colours' RMS is within the
// bound and each within 5 bounds, for a bright light (d = 0.9) and a dim one
// (d = 0.3), which takes less than half the rays for the same bound.
TEST(AdaptiveShadows, TheBakeBoundsTheColoursError) {
  const Mesh m = sphere_over_plane();
  const auto scene = [](float d) {
    Scene s = dark_scene(glm::vec3(0.0f), glm::vec3(1.0f));
    Light l = test::unit_rectangle_light({0, 0, 3});
    l.diffuse = glm::vec4(d, d, d, 1);
    l.specular = glm::vec4(0, 0, 0, 1);
    s.lights.push_back(l);
    return s;
  };
  const float lights[] = {0.9f, 0.3f};
  BakeOptions fixed;
  fixed.rays.shadows = true;
  fixed.rays.shadow_samples = 16384;
  fixed.write.colors = ColorType::float32;
  BakeResult references[2];
  for (int k = 0; k < 2; ++k) ASSERT_TRUE(bake_mesh(m, scene(lights[k]), fixed, references[k]).ok);
  for (double bound : {1.0, 3.0}) {
    std::uint64_t bright_rays = 0;
    for (int k = 0; k < 2; ++k) {
      const float d = lights[k];
      const BakeResult& reference = references[k];
      BakeResult r;
      BakeOptions o = fixed;
      o.rays.shadow_samples = 16;
      o.rays.noise = bound;
      o.rays.max_samples = 1 << 16;
      o.rays.seed = 3;
      ASSERT_TRUE(bake_mesh(m, scene(d), o, r).ok);
      double sum = 0.0, worst = 0.0;
      for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v) {
        const double e = 255.0 * (double(r.mesh.colors[4 * v]) - double(reference.mesh.colors[4 * v]));
        sum += e * e;
        worst = std::max(worst, std::fabs(e));
      }
      EXPECT_LE(std::sqrt(sum / double(r.mesh.vertex_count())), bound) << "bound " << bound << ", d " << d;
      EXPECT_LE(worst, 5.0 * bound) << "bound " << bound << ", d " << d;
      ASSERT_TRUE(r.report.shadow_noise.has_value());
      EXPECT_LE(r.report.shadow_noise->max, bound);
      if (d == 0.9f) bright_rays = *r.report.counts.shadow_rays;
      else EXPECT_LT(2 * *r.report.counts.shadow_rays, bright_rays) << "bound " << bound;
    }
  }
}

// The error tools' per-pixel truth bounds its samples' AO in the colour as
// the bake bounds its vertices' (noise_weights): at each of the
// samples of the sphere over the plane, unclamped, where AO scales 3 times
// the factor (a weight above 1, which takes more rays than the factor
// alone), 0.3 of it, and all of it under a bound of 1/3 step, the truth's
// RMS against a 4096-ray truth is within the bound and every sample within
// 5 bounds. Samples on the plane far from the sphere see it low over the
// horizon, a region of the sample square that the net's pairs of boxes
// split only along their own edges: every pair agrees though the rays do
// not, and the paired estimate is 0. Stopped on that, such samples ended
// 16 bounds off; the binomial bound takes over there.
TEST(AdaptiveAo, TheTruthBoundsTheColoursError) {
  const Mesh m = sphere_over_plane();
  for (float a : {1.0f, 3.0f, 0.3f}) {
    BakeOptions fixed;
    fixed.rays.ao_samples = 4096;
    fixed.rays.ao_distance = 2.0;
    fixed.clamp = false;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(m, ambient_scene(a), fixed, r).ok);
    SurfaceSamples samples;
    const std::vector<float> reference = truth_of(r.mesh, ambient_scene(a), fixed, samples);
    BakeOptions o = fixed;
    o.rays.ao_samples = 16;
    o.rays.noise = a == 1.0f ? 1.0 / 3.0 : 1.0;
    o.rays.max_samples = 4096;  // where the paired estimate's outcomes end (past them the binomial bound alone)
    o.rays.seed = 7;
    const std::vector<float> truth = truth_of(r.mesh, ambient_scene(a), o, samples);
    ASSERT_EQ(truth.size(), reference.size());
    double sum = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < truth.size(); i += 3) {
      const double e = 255.0 * (double(truth[i]) - double(reference[i]));
      sum += e * e;
      worst = std::max(worst, std::fabs(e));
    }
    const double bound = o.rays.noise;
    EXPECT_LE(std::sqrt(sum / double(truth.size() / 3)), bound) << "a " << a;
    EXPECT_LE(worst, 5.0 * bound) << "a " << a;
  }
}

TEST(AdaptiveAo, SameForAnyThreadCountAndChecked) {
  const Mesh m = sphere_over_plane();
  BakeOptions o;
  o.rays.ao_samples = 8;
  o.rays.noise = 2.0;
  o.write_ao = true;
  o.threads = 1;
  BakeResult one, two;
  ASSERT_TRUE(bake_mesh(m, default_scene(), o, one).ok);
  o.threads = 2;
  ASSERT_TRUE(bake_mesh(m, default_scene(), o, two).ok);
  EXPECT_EQ(one.mesh.ao, two.mesh.ao);
  EXPECT_EQ(one.report.counts.ao_rays, two.report.counts.ao_rays);
  BakeOptions bad;
  bad.rays.noise = 1.0;
  EXPECT_EQ(validate(bad).option, "noise");  // neither AO, shadows nor bounces to bound
  bad.rays.shadows = true;
  EXPECT_FALSE(validate(bad));  // the soft shadows are bounded
  bad.rays.shadows = false;
  bad.rays.bounces = 1;
  EXPECT_FALSE(validate(bad));  // the bounce gathering is bounded
  bad.rays.bounces = 0;
  bad.rays.noise = -1.0;
  EXPECT_EQ(validate(bad).option, "noise");
  BakeOptions idle;
  EXPECT_EQ(idle_options(idle, {"max-samples"}, default_scene(), "").size(), 1u);
}

// Adaptive gathering (RayOptions::noise with bounces). In the furnace every
// gather ray brings back the same light, so the sample variance is 0 and
// each vertex stops after its first round: exactly bounce_samples rays each,
// and the geometric sum as with fixed counts.
TEST(AdaptiveGather, FurnaceStopsAfterTheFirstRoundAtTheGeometricSum) {
  const Mesh sphere = inside_out(make_icosphere(3));
  const glm::vec3 e(0.1f, 0.2f, 0.05f), rho(0.5f, 0.25f, 0.9f);
  for (int n : {1, 3}) {
    BakeOptions o = bounce_options(n, 16);
    o.rays.noise = 0.5;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(sphere, dark_scene(e, rho), o, r).ok);
    ASSERT_EQ(r.report.counts.bounce_rays, std::optional<std::uint64_t>(16 * sphere.vertex_count()));
    ASSERT_TRUE(r.report.gather_noise.has_value());
    EXPECT_LT(r.report.gather_noise->max, 1e-3);
    for (int c = 0; c < 3; ++c) {
      const double want = geometric_sum(e[c], rho[c], n);
      for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v)
        ASSERT_NEAR(r.mesh.colors[4 * v + c], want, 1e-3) << "bounces " << n << ", channel " << c << ", vertex " << v;
    }
  }
}

// Below an emitting square (the view factor closed form above): the lower
// square's vertices see the square over part of their hemisphere, so their
// gathered light varies between rays and they draw more than one round; the
// bounce light of every lower vertex against its own closed form (Hottel's
// four corner rectangles at its position) has an RMS within the bound and
// each within 5 bounds. The upper square's vertices see the black sky and
// the lower square's emission.
TEST(AdaptiveGather, BelowAnEmittingSquareTheErrorStaysWithinTheBound) {
  const double e = 0.25, rho = 0.5;
  const Mesh m = facing_squares(-1.0f);
  for (double bound : {1.0, 2.0}) {
    BakeOptions o = bounce_options(1, 16);
    o.rays.noise = bound;
    o.rays.max_samples = 1 << 16;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(m, dark_scene(glm::vec3(float(e)), glm::vec3(float(rho))), o, r).ok);
    double sum = 0.0, worst = 0.0;
    std::size_t lower = 0;
    for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v) {
      const glm::vec3 p(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
      if (p.z != 0.0f) continue;
      // Corner rectangles from (x, y) to the square's edges at +-1, height 1.
      const double x = p.x, y = p.y;
      const double F = corner_view_factor(1 - x, 1 - y, 1) + corner_view_factor(1 + x, 1 - y, 1) +
                       corner_view_factor(1 - x, 1 + y, 1) + corner_view_factor(1 + x, 1 + y, 1);
      const double err = 255.0 * (double(r.mesh.colors[4 * v]) - (e + rho * e * F));
      sum += err * err;
      worst = std::max(worst, std::fabs(err));
      ++lower;
    }
    ASSERT_EQ(lower, 81u);
    EXPECT_LE(std::sqrt(sum / double(lower)), bound) << "bound " << bound;
    EXPECT_LE(worst, 5.0 * bound) << "bound " << bound;
    ASSERT_TRUE(r.report.gather_noise.has_value());
    EXPECT_LE(r.report.gather_noise->max, bound);
    EXPECT_GT(*r.report.counts.bounce_rays, 16u * m.vertex_count());  // more than one round somewhere
    EXPECT_LT(*r.report.counts.bounce_rays, (1u << 16) * m.vertex_count());
  }
}

TEST(AdaptiveGather, SameForAnyThreadCountAndCappedByMaxSamples) {
  const Mesh m = facing_squares(-1.0f);
  const Scene s = dark_scene(glm::vec3(0.25f), glm::vec3(0.5f));
  BakeOptions o = bounce_options(2, 8);
  o.rays.noise = 0.25;
  expect_same_for_one_and_two_threads(m, s, o);
  // A bound no vertex below the square reaches: it stops at the cap, 8 + 4.
  o.rays.noise = 1e-3;
  o.rays.max_samples = 12;
  BakeResult capped;
  ASSERT_TRUE(bake_mesh(m, s, o, capped).ok);
  const std::uint64_t rays = *capped.report.counts.bounce_rays;
  EXPECT_LE(rays, 12u * m.vertex_count());
  EXPECT_GT(rays, 8u * m.vertex_count());
}

}  // namespace

// Emitting triangles sampled directly (GatherEmission: next event
// estimation with the balance heuristic), where the emitters cover at most a
// quarter of the area. The closed form is the view factor again, now of a
// rectangle that need not lie over the point: with C(a, b) the corner factor
// above, odd in a and in b, a rectangle [x0, x1] x [y0, y1] at height h seen
// from the origin has C(x1, y1) - C(x0, y1) - C(x1, y0) + C(x0, y0).
namespace {

double rectangle_view_factor(double x0, double x1, double y0, double y1, double h) {
  const auto C = [h](double a, double b) {
    if (a == 0.0 || b == 0.0) return 0.0;
    return std::copysign(1.0, a) * std::copysign(1.0, b) * corner_view_factor(std::fabs(a), std::fabs(b), h);
  };
  return C(x1, y1) - C(x0, y1) - C(x1, y0) + C(x0, y0);
}

// A lower square `lower` wide facing up and an upper one `upper` wide at
// `height` facing down, the upper one emitting `e` through the colour
// material (vertex colours: black below, e above), both reflecting rho.
struct EmitterScene {
  Mesh mesh;
  Scene scene;
  double e, rho, half, height;
};

EmitterScene small_emitter(float lower, float upper, float height, double e = 1.0, double rho = 0.5) {
  EmitterScene s;
  s.mesh = make_plane(8, lower);
  const std::size_t below = s.mesh.vertex_count();
  append(s.mesh, inside_out(make_plane(4, upper)), glm::vec3(0.0f, 0.0f, height));
  s.mesh.colors.assign(4 * s.mesh.vertex_count(), 1.0f);
  for (std::size_t v = 0; v < s.mesh.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) s.mesh.colors[4 * v + c] = v < below ? 0.0f : float(e);
  s.scene = dark_scene(glm::vec3(0.0f), glm::vec3(float(rho)));
  s.scene.color_material = ColorMaterial::emission;
  s.e = e;
  s.rho = rho;
  s.half = upper / 2.0;
  s.height = height;
  return s;
}

// The RMS and the largest error, in 8-bit steps, of the lower square's
// vertices against rho e F (their only light after one bounce).
void lower_errors(const EmitterScene& s, const BakedMesh& m, double& rms, double& worst, std::size_t& lower) {
  double sum = 0.0;
  rms = worst = 0.0;
  lower = 0;
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::vec3 p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    if (p.z != 0.0f) continue;
    const double F = rectangle_view_factor(-s.half - p.x, s.half - p.x, -s.half - p.y, s.half - p.y, s.height);
    const double err = 255.0 * (double(m.colors[4 * v]) - s.rho * s.e * F);
    sum += err * err;
    worst = std::max(worst, std::fabs(err));
    ++lower;
  }
  rms = lower ? std::sqrt(sum / double(lower)) : 0.0;
}

TEST(EmitterSamples, ASmallEmitterOverAPlaneGivesEachVertexItsViewFactor) {
  // A 0.5 x 0.5 emitter 1 above a 2 x 2 plane (5.9% of the area): F is
  // 0.073 at the centre, where 64 cosine-weighted rays alone would have a
  // standard error of 255 rho e sqrt(F (1 - F) / 64) = 4.1 steps; with the
  // emitter sampled every vertex is within a quarter of that.
  const EmitterScene s = small_emitter(2.0f, 0.5f, 1.0f);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(s.mesh, s.scene, bounce_options(1, 64), r).ok);
  double rms, worst;
  std::size_t lower;
  lower_errors(s, r.mesh, rms, worst, lower);
  ASSERT_EQ(lower, 81u);
  EXPECT_LT(rms, 0.25) << "worst " << worst;
  EXPECT_LT(worst, 1.0);
  // One emitter sample per two gather rays, each with a shadow ray where the
  // emitter is above the receiver's horizon (all of the lower square's
  // vertices, none of the upper's).
  const std::uint64_t gather = 64 * s.mesh.vertex_count();
  EXPECT_GT(*r.report.counts.bounce_rays, gather + 32 * 80);
  EXPECT_LE(*r.report.counts.bounce_rays, gather + 32 * 81);
  // The emitter's own vertices: e, the lower square sends nothing back yet.
  for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v) {
    if (r.mesh.positions[3 * v + 2] != 0.0f) {
      EXPECT_NEAR(r.mesh.colors[4 * v], s.e, 1e-6);
    }
  }

  // An emitter as large as the plane (half the area) is not sampled: the
  // gather rays alone, as noisy as the binomial says.
  const EmitterScene big = small_emitter(2.0f, 2.0f, 1.0f);
  BakeResult plain;
  ASSERT_TRUE(bake_mesh(big.mesh, big.scene, bounce_options(1, 64), plain).ok);
  EXPECT_EQ(*plain.report.counts.bounce_rays, 64 * big.mesh.vertex_count());
}

TEST(EmitterSamples, ALargeNearEmitterWeighsBothSamplings) {
  // A 2 x 2 emitter 0.25 above an 8 x 8 plane (5.9% of the area): below it
  // F is up to 0.80 and the gather rays find it often, so both samplings
  // carry weight; outside it F falls to 0.0005.
  const EmitterScene s = small_emitter(8.0f, 2.0f, 0.25f);
  for (int samples : {64, 256}) {
    BakeResult r;
    ASSERT_TRUE(bake_mesh(s.mesh, s.scene, bounce_options(1, samples), r).ok);
    double rms, worst;
    std::size_t lower;
    lower_errors(s, r.mesh, rms, worst, lower);
    ASSERT_EQ(lower, 81u);
    EXPECT_LT(rms, samples == 64 ? 1.0 : 0.5) << samples << " samples, worst " << worst;
    EXPECT_LT(worst, samples == 64 ? 3.0 : 1.5) << samples << " samples";
  }
}

TEST(EmitterSamples, AnOccluderBlocksBothSamplings) {
  // A black square 1.2 wide at height 0.5 between the plane's centre and a
  // 0.5 x 0.5 emitter at height 1: the centre sees neither the emitter nor
  // any light (the occluder reflects nothing that is lit at one bounce).
  EmitterScene s = small_emitter(2.0f, 0.5f, 1.0f);
  const std::size_t before = s.mesh.vertex_count();
  append(s.mesh, inside_out(make_plane(2, 1.2f)), glm::vec3(0.0f, 0.0f, 0.5f));
  s.mesh.colors.resize(4 * s.mesh.vertex_count(), 0.0f);
  for (std::size_t v = before; v < s.mesh.vertex_count(); ++v) s.mesh.colors[4 * v + 3] = 1.0f;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(s.mesh, s.scene, bounce_options(1, 64), r).ok);
  const std::size_t centre = vertex_at(r.mesh, glm::vec3(0.0f), glm::vec3(0, 0, 1));
  EXPECT_EQ(r.mesh.colors[4 * centre], 0.0f);
  // A corner of the plane sees the emitter past the occluder's edge.
  const std::size_t corner = vertex_at(r.mesh, glm::vec3(1.0f, 1.0f, 0.0f), glm::vec3(0, 0, 1));
  EXPECT_GT(r.mesh.colors[4 * corner], 0.0f);
}

TEST(EmitterSamples, TheTruthSamplesTheEmittersAtEveryPoint) {
  const EmitterScene s = small_emitter(2.0f, 0.5f, 1.0f);
  const BakeOptions o = bounce_options(1, 64);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(s.mesh, s.scene, o, r).ok);
  ASSERT_EQ(r.mesh.vertex_count(), s.mesh.vertex_count());  // the output vertices are the input's
  SurfaceSamples samples;
  const std::vector<float> truth = truth_of(r.mesh, s.scene, o, samples, &s.mesh.colors);
  double sum = 0.0, worst = 0.0;
  std::size_t lower = 0;
  for (std::size_t i = 0; i < samples.triangle.size(); ++i) {
    const glm::dvec3 p = sample_point(r.mesh, samples, i);
    if (p.z > 0.5) continue;
    ++lower;
    const double F = rectangle_view_factor(-s.half - p.x, s.half - p.x, -s.half - p.y, s.half - p.y, s.height);
    const double err = 255.0 * (double(truth[3 * i]) - s.rho * s.e * F);
    sum += err * err;
    worst = std::max(worst, std::fabs(err));
  }
  ASSERT_GT(lower, 500u);
  EXPECT_LT(std::sqrt(sum / double(lower)), 0.25) << "worst " << worst;
  EXPECT_LT(worst, 1.0);
}

TEST(EmitterSamples, WithANoiseBoundAndForAnyThreadCount) {
  const EmitterScene s = small_emitter(8.0f, 2.0f, 0.25f);
  BakeOptions o = bounce_options(1, 16);
  o.rays.noise = 1.0;
  o.rays.max_samples = 1 << 12;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(s.mesh, s.scene, o, r).ok);
  double rms, worst;
  std::size_t lower;
  lower_errors(s, r.mesh, rms, worst, lower);
  EXPECT_LE(rms, 1.0) << "worst " << worst;
  EXPECT_LE(worst, 5.0);
  expect_same_for_one_and_two_threads(s.mesh, s.scene, bounce_options(2, 16));
  expect_same_for_one_and_two_threads(s.mesh, s.scene, o);
}

// Adaptive gathering measures its noise on the combined estimate: below the
// small emitter, a lower vertex's gather rays alone would need n = 255^2
// (rho e)^2 F (1 - F) rays for a standard error of 1 step (the binomial
// variance of a ray seeing the emitter or not), 1,100 at the centre and
// 37,800 over the 81; with the emitter sampled the noise bound of 1 step
// holds (the error against the closed form and the reported standard
// errors) with under an eighth of that in all (4,192 rays, the emitter
// samples' and the upper square's included).
TEST(EmitterSamples, AdaptiveGatheringStopsOnTheCombinedEstimate) {
  const EmitterScene s = small_emitter(2.0f, 0.5f, 1.0f);
  BakeOptions o = bounce_options(1, 16);
  o.rays.noise = 1.0;
  o.rays.max_samples = 1 << 14;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(s.mesh, s.scene, o, r).ok);
  double rms, worst;
  std::size_t lower;
  lower_errors(s, r.mesh, rms, worst, lower);
  ASSERT_EQ(lower, 81u);
  EXPECT_LE(rms, 1.0) << "worst " << worst;
  EXPECT_LE(worst, 5.0);
  ASSERT_TRUE(r.report.gather_noise.has_value());
  EXPECT_LE(r.report.gather_noise->max, 1.0);
  double plain = 0.0;
  for (std::size_t v = 0; v < r.mesh.vertex_count(); ++v) {
    const glm::vec3 p(r.mesh.positions[3 * v], r.mesh.positions[3 * v + 1], r.mesh.positions[3 * v + 2]);
    if (p.z != 0.0f) continue;
    const double F = rectangle_view_factor(-s.half - p.x, s.half - p.x, -s.half - p.y, s.half - p.y, s.height);
    plain += 255.0 * 255.0 * s.rho * s.rho * s.e * s.e * F * (1.0 - F);
  }
  EXPECT_GT(plain, 37000.0);
  EXPECT_LT(double(*r.report.counts.bounce_rays), plain / 8.0) << "plain gathering needs about " << plain;
}

}  // namespace

// bake/test_truth_cache.cpp: the truth a refinement keeps from pass to pass
// (surface/truth_cache.h): what it keeps is bit for bit the truth lit again
// from scratch, it keeps exactly the triangles whose inputs did not change,
// and a refined bake's error report is a full measurement of its output.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>
#include <litbake/surface_error.h>

#include "surface/truth_cache.h"

#include "support/surface_scenes.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace {

using namespace litbake;
using litbake::test::highlight_scene;

// A torus under highlight_scene() with self-shadows and AO, as the error
// tools take it (its baked colours are not read by the truth), with its
// samples and the scene's lighting.
struct Torus {
  Mesh mesh = make_torus(12, 8);
  std::vector<float> baked;
  Scene scene = highlight_scene();
  PreparedLighting lighting;
  SurfaceErrorOptions opt;
  SurfaceSamples samples;
  Torus() {
    baked.assign(4 * mesh.vertex_count(), 0.5f);
    opt.rays.shadows = true;
    opt.rays.ao_samples = 8;
    EXPECT_TRUE(prepare_lighting(scene, lighting));
    resample();
  }
  BakedSurface surface() const {
    BakedSurface s;
    s.positions = mesh.positions.data();
    s.normals = mesh.normals.data();
    s.baked = baked.data();
    s.vertex_count = mesh.vertex_count();
    s.triangles = mesh.triangles.data();
    s.triangle_count = mesh.triangle_count();
    return s;
  }
  void resample() {
    samples = surface_samples(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), opt.density,
                               opt.unit_area);
  }
};

std::vector<float> truth_from_scratch(const BakedSurface& surf, const PreparedLighting& lighting,
                                      const SurfaceErrorOptions& opt, const SurfaceSamples& samples) {
  std::vector<float> truth;
  EXPECT_TRUE(surface_truth(surf, lighting, opt, samples, truth));
  return truth;
}

// The samples of the triangles that use vertex v.
std::uint64_t samples_using(const Mesh& mesh, const SurfaceSamples& samples, std::uint32_t v) {
  std::uint64_t n = 0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    if (std::count(&mesh.triangles[3 * t], &mesh.triangles[3 * t + 3], v)) n += 3 * std::uint64_t(samples.k[t]) * samples.k[t];
  return n;
}

// The mean area of `mesh`'s triangles, each half the length of its edges'
// cross product, in double.
double mean_area(const Mesh& mesh) {
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    double p[3][3];
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) p[c][i] = mesh.positions[3 * mesh.triangles[3 * t + c] + i];
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2], z = u[0] * v[1] - u[1] * v[0];
    total += 0.5 * std::sqrt(x * x + y * y + z * z);
  }
  return total / double(mesh.triangle_count());
}

// Measures `surface`, the output of the refined bake `r` of `input` under
// `scene` with `opt`, from scratch with the bake's rays and density, in the
// input's unit (its mean triangle area, which the report gives): the report's
// figures exactly.
void expect_report_is_full_measurement(const BakeResult& r, const Mesh& input, const BakedSurface& surface,
                                       const Scene& scene, const BakeOptions& opt) {
  EXPECT_NEAR(r.report.error_unit_area, mean_area(input), 1e-12 * mean_area(input));
  SurfaceErrorOptions measure;
  measure.rays = opt.rays;
  measure.density = opt.error_density;
  measure.unit_area = r.report.error_unit_area;
  SurfaceError full;
  ASSERT_TRUE(measure_surface_error(surface, scene, measure, full));
  EXPECT_EQ(full.samples, r.report.error->samples);
  EXPECT_EQ(full.rms, r.report.error->rms);
  EXPECT_EQ(full.p99, r.report.error->p99);
  EXPECT_EQ(full.max, r.report.error->max);
}

}  // namespace

// A first call lights everything; after one vertex's normal changes, the
// cache lights again exactly the samples of the triangles using it, and the
// whole truth equals the truth lit from scratch, bit for bit.
TEST(TruthCache, KeepsTheUnchangedTrianglesBitForBit) {
  Torus torus;
  const BakedSurface surf = torus.surface();
  const SurfaceSamples& samples = torus.samples;
  TruthCache cache;
  std::vector<float> first;
  ASSERT_TRUE(cache.light(surf, torus.lighting, torus.opt, samples, first));
  EXPECT_EQ(first, truth_from_scratch(surf, torus.lighting, torus.opt, samples));
  EXPECT_EQ(cache.counts().kept, 0u);
  EXPECT_EQ(cache.counts().lit, samples.triangle.size());
  cache.keep(std::move(first));

  const std::uint32_t v = 17;
  float* n = &torus.mesh.normals[3 * v];
  std::swap(n[0], n[1]);
  std::vector<float> second;
  ASSERT_TRUE(cache.light(surf, torus.lighting, torus.opt, samples, second));
  const std::uint64_t changed = samples_using(torus.mesh, samples, v);
  ASSERT_GT(changed, 0u);
  EXPECT_EQ(cache.counts().lit, samples.triangle.size() + changed);
  EXPECT_EQ(cache.counts().kept, samples.triangle.size() - changed);
  EXPECT_EQ(second, truth_from_scratch(surf, torus.lighting, torus.opt, samples));
}

// Each sample's rays are seeded by its position, not by its index: the same
// triangles in another order keep every sample, and the truth is the truth of
// the reordered mesh lit from scratch.
TEST(TruthCache, KeepsTrianglesAcrossAReorder) {
  Torus torus;
  TruthCache cache;
  std::vector<float> truth;
  ASSERT_TRUE(cache.light(torus.surface(), torus.lighting, torus.opt, torus.samples, truth));
  cache.keep(std::move(truth));

  const std::vector<std::uint32_t> triangles = torus.mesh.triangles;
  const std::size_t nt = torus.mesh.triangle_count();
  for (std::size_t t = 0; t < nt; ++t)  // the triangles back to front, each with its corners as they were
    std::copy_n(&triangles[3 * (nt - 1 - t)], 3, &torus.mesh.triangles[3 * t]);
  torus.resample();
  const BakedSurface moved = torus.surface();
  std::vector<float> again;
  ASSERT_TRUE(cache.light(moved, torus.lighting, torus.opt, torus.samples, again));
  EXPECT_EQ(cache.counts().kept, torus.samples.triangle.size());
  EXPECT_EQ(again, truth_from_scratch(moved, torus.lighting, torus.opt, torus.samples));
}

// Half the torus's triangles cut in four (each at its edges' midpoints, with
// the corners' mean normals), as a refinement pass cuts them: the mean
// triangle area falls to 0.4 of the input's, but in the input's unit every
// triangle left whole keeps its grid's k, so the cache keeps exactly their
// samples and lights only the new triangles', and the truth is the truth lit
// from scratch. (In the surface's own mean the whole triangles' k would grow,
// and nothing would be kept.)
TEST(TruthCache, ATriangleLeftWholeKeepsItsGridAndItsTruth) {
  Torus torus;
  const double unit = mean_area(torus.mesh);
  torus.opt.unit_area = unit;
  torus.resample();
  const SurfaceSamples before = torus.samples;
  TruthCache cache;
  std::vector<float> truth;
  ASSERT_TRUE(cache.light(torus.surface(), torus.lighting, torus.opt, before, truth));
  cache.keep(std::move(truth));

  Mesh& m = torus.mesh;
  const std::size_t nt = m.triangle_count(), cut = nt / 2;
  std::vector<std::uint32_t> tris(m.triangles.begin() + 3 * std::ptrdiff_t(cut), m.triangles.end());
  const auto midpoint = [&m](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t v = std::uint32_t(m.vertex_count());
    float n[3], len = 0.0f;
    for (int i = 0; i < 3; ++i) {
      m.positions.push_back(0.5f * (m.positions[3 * a + i] + m.positions[3 * b + i]));
      n[i] = m.normals[3 * a + i] + m.normals[3 * b + i];
      len += n[i] * n[i];
    }
    for (float c : n) m.normals.push_back(c / std::sqrt(len));
    return v;
  };
  for (std::size_t t = 0; t < cut; ++t) {
    const std::uint32_t a = m.triangles[3 * t], b = m.triangles[3 * t + 1], c = m.triangles[3 * t + 2];
    const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
    tris.insert(tris.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
  m.triangles = tris;
  torus.baked.assign(4 * m.vertex_count(), 0.5f);
  ASSERT_EQ(m.triangle_count(), (nt - cut) + 4 * cut);
  EXPECT_NEAR(mean_area(m), unit * double(nt) / double(m.triangle_count()), 1e-6 * unit);

  torus.resample();
  std::uint64_t whole = 0;  // the samples of the triangles left whole, now the first nt - cut
  for (std::size_t t = 0; t < nt - cut; ++t) {
    EXPECT_EQ(torus.samples.k[t], before.k[cut + t]) << "triangle " << cut + t;
    whole += 3 * std::uint64_t(torus.samples.k[t]) * torus.samples.k[t];
  }
  ASSERT_GT(whole, 0u);
  const BakedSurface surf = torus.surface();
  std::vector<float> second;
  ASSERT_TRUE(cache.light(surf, torus.lighting, torus.opt, torus.samples, second));
  EXPECT_EQ(cache.counts().kept, whole);
  EXPECT_EQ(cache.counts().lit, before.triangle.size() + torus.samples.triangle.size() - whole);
  EXPECT_EQ(second, truth_from_scratch(surf, torus.lighting, torus.opt, torus.samples));

  const SurfaceSamples own = surface_samples(m.positions.data(), m.triangles.data(), m.triangle_count(), 4.0);
  std::size_t grew = 0;
  for (std::size_t t = 0; t < nt - cut; ++t) grew += own.k[t] > before.k[cut + t];
  EXPECT_EQ(grew, nt - cut);
}

// A refined bake with shadows and AO keeps samples from pass to pass, and
// its error report is what measuring its output from scratch gives.
TEST(TruthCache, RefinedReportIsAFullMeasurement) {
  const Mesh mesh = make_torus(12, 8);
  const Scene scene = highlight_scene();
  BakeOptions opt;
  opt.rays.shadows = true;
  opt.rays.ao_samples = 8;
  opt.max_error = 4.0;
  opt.max_vertices = 4000;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, r));
  ASSERT_TRUE(r.report.refine && r.report.error);
  EXPECT_GE(r.report.refine->passes, 3u);
  EXPECT_GT(r.report.refine->samples_kept, 0u);
  EXPECT_GE(r.report.refine->samples_lit, r.report.error->samples);

  expect_report_is_full_measurement(r, mesh, litbake::test::surface_of(r.mesh), scene, opt);
}

// With bounces a sample's truth gathers from every vertex, which each split
// changes: nothing is kept, and every pass's samples count as lit (at least
// the first pass's and the last's, two passes at least).
TEST(TruthCache, WithBouncesEveryPassLightsEverySample) {
  const Mesh mesh = make_torus(12, 8);
  BakeOptions opt;
  opt.rays.bounces = 1;
  opt.rays.bounce_samples = 8;
  opt.max_error = 4.0;
  opt.max_vertices = 1000;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
  ASSERT_TRUE(r.report.refine && r.report.error);
  ASSERT_GE(r.report.refine->passes, 2u);
  EXPECT_EQ(r.report.refine->samples_kept, 0u);
  const std::uint64_t first =
      surface_samples(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), 4.0).triangle.size();
  EXPECT_GE(r.report.refine->samples_lit, r.report.error->samples + first);
}

// McGuire's Cornell box with its MTL materials under the rectangle light,
// soft shadows, refined: the kept truth covers materials and area lights,
// and the report is still the full measurement of the output.
TEST(TruthCache, RefinedCornellBoxReportIsAFullMeasurement) {
  LITBAKE_REQUIRE_SHARED(path, "mcguire/cornellbox/CornellBox-Original.obj");
  Mesh mesh;
  Warnings warnings;
  ASSERT_TRUE(load_mesh(path, mesh, warnings));
  Scene scene;
  ASSERT_TRUE(load_scene(litbake::test::project_path("scenes/cornellbox-area.json"), scene));
  BakeOptions opt;
  opt.rays.shadows = true;
  opt.rays.shadow_samples = 16;
  opt.max_error = 2.0;
  opt.max_vertices = 3000;
  opt.error_density = 1.0;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, r));
  ASSERT_TRUE(r.report.refine && r.report.error);
  EXPECT_GT(r.report.refine->samples_kept, 0u);

  BakedSurface surface = litbake::test::surface_of(r.mesh);
  std::vector<Material> materials;
  for (const NamedMaterial& m : r.mesh.materials) materials.push_back(m.material);
  ASSERT_EQ(r.mesh.triangle_material.size(), r.mesh.triangle_count());
  surface.triangle_material = r.mesh.triangle_material.data();
  surface.materials = materials.data();
  surface.material_count = materials.size();
  expect_report_is_full_measurement(r, mesh, surface, scene, opt);
}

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
    samples = surface_samples(mesh.positions.data(), mesh.triangles.data(), mesh.triangle_count(), opt.density);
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

// Measures `surface`, the output of the refined bake `r` of `scene` with
// `opt`, from scratch with the bake's rays and density: the report's figures
// exactly.
void expect_report_is_full_measurement(const BakeResult& r, const BakedSurface& surface, const Scene& scene,
                                       const BakeOptions& opt) {
  SurfaceErrorOptions measure;
  measure.rays = opt.rays;
  measure.density = opt.error_density;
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

  expect_report_is_full_measurement(r, litbake::test::surface_of(r.mesh), scene, opt);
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
  expect_report_is_full_measurement(r, surface, scene, opt);
}

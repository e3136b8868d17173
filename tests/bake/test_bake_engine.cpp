// bake/test_bake_engine.cpp: the bake engine (src/bake/engine.h) as the
// drivers see it: the lighting prepared once per bake (fit, error and every
// refinement pass included) and referring to its scene, BakeOptions::progress
// for every long stage (recorded calls: order, pass, totals, never two at
// once, a last call with done == total), and warnings a caller put in the
// report kept first.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/lighting.h>

#include "shade/preparations.h"

#include "support/surface_scenes.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using namespace litbake;
using litbake::test::highlight_scene;

// The calls a bake makes to BakeOptions::progress.
struct Recorder {
  std::mutex mutex;
  std::vector<BakeProgress> calls;
  std::atomic<int> in_flight{0};
  bool overlapped = false;

  void attach(BakeOptions& o) {
    o.progress = [this](const BakeProgress& p) {
      if (in_flight.fetch_add(1) != 0) overlapped = true;
      std::this_thread::sleep_for(std::chrono::microseconds(200));  // a second call would land inside this one
      {
        std::lock_guard<std::mutex> lock(mutex);
        calls.push_back(p);
      }
      in_flight.fetch_sub(1);
    };
  }

  // The calls of one stage (and pass), in order.
  std::vector<BakeProgress> of(Stage stage, std::size_t pass) const {
    std::vector<BakeProgress> out;
    for (const BakeProgress& p : calls)
      if (p.stage == stage && p.pass == pass) out.push_back(p);
    return out;
  }
};

// Each stage's calls: `done` never falls, `total` stays, and the last one is
// the stage's end (done == total), the only such call but for the rays'
// (whose reports are RayOptions::progress's). Returns that last call.
BakeProgress expect_ends(const Recorder& r, Stage stage, std::size_t pass) {
  const std::vector<BakeProgress> calls = r.of(stage, pass);
  EXPECT_FALSE(calls.empty()) << stage_info(stage).name << " pass " << pass;
  if (calls.empty()) return {};
  for (std::size_t i = 1; i < calls.size(); ++i) {
    EXPECT_GE(calls[i].done, calls[i - 1].done) << stage_info(stage).name;
    EXPECT_EQ(calls[i].total, calls[0].total) << stage_info(stage).name;
  }
  EXPECT_EQ(calls.back().done, calls.back().total) << stage_info(stage).name << " pass " << pass;
  if (stage != Stage::rays) {
    for (std::size_t i = 0; i + 1 < calls.size(); ++i) EXPECT_LT(calls[i].done, calls[i].total) << stage_info(stage).name;
  }
  return calls.back();
}

// The position of a stage's first call among all calls.
std::size_t first_call(const Recorder& r, Stage stage) {
  for (std::size_t i = 0; i < r.calls.size(); ++i)
    if (r.calls[i].stage == stage) return i;
  return r.calls.size();
}

BakeOptions fitted_and_measured() {
  BakeOptions o;
  o.rays.ao_samples = 8;
  o.rays.shadows = true;
  o.fit = ColorFit::least_squares;
  o.measure_error = true;
  o.threads = 2;
  return o;
}

TEST(BakeEngine, PreparedLightingRefersToItsScene) {
  const Scene scene = highlight_scene();
  PreparedLighting lighting;
  ASSERT_TRUE(prepare_lighting(scene, lighting));
  EXPECT_EQ(lighting.scene, &scene);
  EXPECT_EQ(lighting.lights.size(), scene.lights.size());
}

// One preparation for the whole bake: the shade, the rays, the fit's truth
// and the measurement all light with it.
TEST(BakeEngine, AFittedAndMeasuredBakePreparesTheLightingOnce) {
  const Mesh mesh = make_uv_sphere(8, 16);
  BakeResult r;
  const std::uint64_t before = detail::lighting_preparations();
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), fitted_and_measured(), r));
  EXPECT_EQ(detail::lighting_preparations() - before, 1u);
  ASSERT_TRUE(r.report.error.has_value());
  ASSERT_TRUE(r.report.counts.fit_clamped.has_value());
  ASSERT_TRUE(r.report.counts.ao_rays.has_value());
}

// Refinement bakes and measures several passes with the one preparation.
TEST(BakeEngine, ARefinedBakePreparesTheLightingOnce) {
  const Mesh mesh = make_uv_sphere(6, 12);
  BakeOptions o;
  o.fit = ColorFit::least_squares;
  o.max_error = 2.0;
  o.error_density = 1.0;
  BakeResult r;
  const std::uint64_t before = detail::lighting_preparations();
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), o, r));
  EXPECT_EQ(detail::lighting_preparations() - before, 1u);
  ASSERT_TRUE(r.report.refine.has_value());
  EXPECT_GT(r.report.refine->passes, 1u);
}

// Rays, the fit's samples, the solve's channels and the measurement, in
// pipeline order, each ending with done == total, never two calls at once.
TEST(BakeEngine, ProgressOfEveryLongStage) {
  const Mesh mesh = make_uv_sphere(12, 24);
  BakeOptions o = fitted_and_measured();
  Recorder rec;
  rec.attach(o);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), o, r));
  EXPECT_FALSE(rec.overlapped);
  expect_ends(rec, Stage::rays, 0);
  const BakeProgress fit = expect_ends(rec, Stage::fit, 0);
  const BakeProgress solve = expect_ends(rec, Stage::fit_solve, 0);
  const BakeProgress error = expect_ends(rec, Stage::error, 0);
  EXPECT_EQ(fit.total, r.report.error->samples);  // the fit lit the samples the error compares
  EXPECT_EQ(solve.total, 3u);                      // R, G, B
  EXPECT_EQ(error.total, r.report.error->samples);
  EXPECT_LT(first_call(rec, Stage::rays), first_call(rec, Stage::fit));
  EXPECT_LT(first_call(rec, Stage::fit), first_call(rec, Stage::fit_solve));
  EXPECT_LT(first_call(rec, Stage::fit_solve), first_call(rec, Stage::error));
  // The stages that report nothing: they are short.
  EXPECT_TRUE(rec.of(Stage::normals, 0).empty());
  EXPECT_TRUE(rec.of(Stage::shade, 0).empty());
  EXPECT_TRUE(rec.of(Stage::refine, 0).empty());
}

// Without a fit the measurement lights the samples itself (here with AO
// rays, about 3M of them, so that it lasts a while): its calls count them up
// to the total.
TEST(BakeEngine, ProgressOfTheMeasurementAlone) {
  const Mesh mesh = make_uv_sphere(12, 24);
  BakeOptions o;
  o.measure_error = true;
  o.error_density = 256.0;
  o.rays.ao_samples = 8;
  Recorder rec;
  rec.attach(o);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), o, r));
  const BakeProgress error = expect_ends(rec, Stage::error, 0);
  EXPECT_EQ(error.total, r.report.error->samples);
  // Throttled: a call before the end at most every 0.1 s of the stage.
  const std::size_t before_end = rec.of(Stage::error, 0).size() - 1;
  EXPECT_LE(double(before_end), 10.0 * *r.report.stages.error + 1.0);
  EXPECT_TRUE(rec.of(Stage::fit, 0).empty());
  expect_ends(rec, Stage::rays, 0);  // the vertices' own rays, before
  EXPECT_LT(first_call(rec, Stage::rays), first_call(rec, Stage::error));
}

// Shadows asked for, but no light casts them: the rays stage still ends, 0 of 0.
TEST(BakeEngine, ProgressOfARaysStageWithNothingToTrace) {
  const Mesh mesh = make_icosphere(1);
  Scene scene = default_scene();
  scene.lights[0].cast_shadows = false;
  BakeOptions o;
  o.rays.shadows = true;
  Recorder rec;
  rec.attach(o);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, scene, o, r));
  const std::vector<BakeProgress> rays = rec.of(Stage::rays, 0);
  ASSERT_EQ(rays.size(), 1u);
  EXPECT_EQ(rays[0].done, 0u);
  EXPECT_EQ(rays[0].total, 0u);
  EXPECT_EQ(*r.report.counts.shadow_rays, 0u);
}

// Refinement: every pass's stages report with their pass (1, 2, ...), and
// the refine stage after each pass, the last with every triangle counted.
TEST(BakeEngine, ProgressOfEachRefinementPass) {
  const Mesh mesh = make_uv_sphere(6, 12);
  BakeOptions o;
  o.max_error = 2.0;
  o.max_vertices = 4000;
  o.error_density = 1.0;
  o.rays.shadows = true;  // a point light: the same rays each pass, no noise to refine
  Recorder rec;
  rec.attach(o);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), o, r));
  EXPECT_FALSE(rec.overlapped);
  const std::size_t passes = r.report.refine->passes;
  ASSERT_GT(passes, 1u);
  for (std::size_t pass = 1; pass <= passes; ++pass) {
    expect_ends(rec, Stage::rays, pass);
    expect_ends(rec, Stage::error, pass);
  }
  EXPECT_TRUE(rec.of(Stage::error, 0).empty());
  EXPECT_TRUE(rec.of(Stage::error, passes + 1).empty());
  const BakeProgress last = expect_ends(rec, Stage::refine, passes);
  EXPECT_EQ(last.total, r.mesh.triangle_count());  // the last pass's triangles are the output's
  // A pass's refine call comes after its measurement and before the next pass.
  std::size_t seen_pass = 0;
  for (const BakeProgress& p : rec.calls) {
    EXPECT_GE(p.pass, seen_pass);
    seen_pass = p.pass;
  }
}

// Warnings a caller (bake_file: the load's) put in the report stay first,
// with refinement too.
TEST(BakeEngine, WarningsAlreadyInTheReportStayFirst) {
  const Mesh mesh = make_uv_sphere(6, 12);
  for (const double max_error : {0.0, 2.0}) {
    BakeOptions o;
    o.max_error = max_error;
    o.normals = NormalSource::file;  // the mesh has normals: no warning of the bake's own here
    Mesh plain = mesh;
    plain.normals.clear();           // ... but without them, "the file has no normals"
    BakeResult r;
    r.report.warnings.push_back("from the load");
    ASSERT_TRUE(bake_mesh(plain, highlight_scene(), o, r));
    ASSERT_GE(r.report.warnings.size(), 2u) << max_error;
    EXPECT_EQ(r.report.warnings[0].message, "from the load") << max_error;
    EXPECT_EQ(r.report.warnings[1].message, "the file has no normals: using angle-weighted normals") << max_error;
  }
}

}  // namespace

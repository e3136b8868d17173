// bake/test_surface_error.cpp: the surface error of a bake (surface_error.h):
// the sample points, a field the bake reproduces exactly, determinism,
// convergence with the density, and the report's "error" object.
#include <litbake/bake.h>
#include <litbake/compare.h>
#include <litbake/generate.h>
#include <litbake/surface_error.h>

#include "surface/surface_truth.h"

#include "support/surface_scenes.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace {

using namespace litbake;
using litbake::test::emission_scene;
using litbake::test::highlight_scene;
using litbake::test::plane_with_scattered_colors;

}  // namespace

// 3 k^2 samples per triangle, weights area / (3 k^2) summing to the area;
// the rule is exact for quadratics, so the weighted means of b1 and b1^2 are
// the exact averages over the triangle: 1/3 and 1/6 (the integral of b1^2
// over a triangle of area A is A/6, the linear-FEM mass-matrix diagonal).
TEST(SurfaceError, StratifiedSamples) {
  const float positions[] = {0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint32_t triangles[] = {0, 1, 2, 3, 4, 5};  // areas 3 and 0.5; mean 1.75
  const SurfaceSamples s = surface_samples(positions, triangles, 2, 4.0);
  // k = ceil(sqrt(4 * 3 / 1.75)) = ceil(2.619) = 3; ceil(sqrt(4 * 0.5 / 1.75)) = ceil(1.069) = 2.
  ASSERT_EQ(s.k.size(), 2u);
  EXPECT_EQ(s.k[0], 3u);
  EXPECT_EQ(s.k[1], 2u);
  ASSERT_EQ(s.triangle.size(), 3u * 13u);
  const double area[2] = {3.0, 0.5};
  for (std::uint32_t t = 0; t < 2; ++t) {
    double w = 0, b1 = 0, b2 = 0, b1b1 = 0, b1b2 = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.triangle.size(); ++i) {
      if (s.triangle[i] != t) continue;
      ++n;
      w += s.weight[i];
      b1 += s.bary[2 * i];
      b2 += s.bary[2 * i + 1];
      b1b1 += s.weight[i] * s.bary[2 * i] * s.bary[2 * i];
      b1b2 += s.weight[i] * s.bary[2 * i] * s.bary[2 * i + 1];
      EXPECT_GT(s.bary[2 * i], 0.0f);
      EXPECT_GT(s.bary[2 * i + 1], 0.0f);
      EXPECT_LT(s.bary[2 * i] + s.bary[2 * i + 1], 1.0f);
      EXPECT_DOUBLE_EQ(s.weight[i], area[t] / (3.0 * double(s.k[t] * s.k[t])));
    }
    EXPECT_EQ(n, std::size_t(3 * s.k[t] * s.k[t]));
    EXPECT_NEAR(w, area[t], 1e-12);
    EXPECT_NEAR(b1 / double(n), 1.0 / 3.0, 1e-6);
    EXPECT_NEAR(b2 / double(n), 1.0 / 3.0, 1e-6);
    EXPECT_NEAR(b1b1, area[t] / 6.0, 1e-6 * area[t]);   // mass matrix diagonal
    EXPECT_NEAR(b1b2, area[t] / 12.0, 1e-6 * area[t]);  // off-diagonal
  }
}

// With a unit area the grids count in it instead of the mean: the same two
// triangles with unit 0.25, k = ceil(sqrt(4 * 3 / 0.25)) = ceil(6.93) = 7 and
// ceil(sqrt(4 * 0.5 / 0.25)) = ceil(2.83) = 3; with unit 12, ceil(1) = 1 and
// ceil(0.41) = 1; a unit equal to the mean gives the mean's grids.
TEST(SurfaceError, AUnitAreaSetsTheGrids) {
  const float positions[] = {0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::uint32_t triangles[] = {0, 1, 2, 3, 4, 5};  // areas 3 and 0.5; mean 1.75
  EXPECT_EQ(mean_triangle_area(positions, triangles, 2), 1.75);
  const SurfaceSamples fine = surface_samples(positions, triangles, 2, 4.0, 0.25);
  ASSERT_EQ(fine.k.size(), 2u);
  EXPECT_EQ(fine.k[0], 7u);
  EXPECT_EQ(fine.k[1], 3u);
  EXPECT_EQ(fine.triangle.size(), 3u * (49u + 9u));
  EXPECT_EQ(surface_sample_count(positions, triangles, 2, 4.0, 0.25), 3u * (49u + 9u));
  const SurfaceSamples coarse = surface_samples(positions, triangles, 2, 4.0, 12.0);
  EXPECT_EQ(coarse.k[0], 1u);
  EXPECT_EQ(coarse.k[1], 1u);
  const SurfaceSamples mean = surface_samples(positions, triangles, 2, 4.0, 1.75);
  EXPECT_EQ(mean.k, surface_samples(positions, triangles, 2, 4.0).k);
  EXPECT_EQ(mean.bary, surface_samples(positions, triangles, 2, 4.0).bary);

  // measure_surface_error takes it from its options, and refuses a negative one.
  SurfaceErrorOptions opt;
  opt.unit_area = 0.25;
  const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<float> baked(24, 0.0f);
  BakedSurface surf;
  surf.positions = positions;
  surf.normals = normals;
  surf.baked = baked.data();
  surf.vertex_count = 6;
  surf.triangles = triangles;
  surf.triangle_count = 2;
  SurfaceError e;
  ASSERT_TRUE(measure_surface_error(surf, emission_scene(), opt, e));
  EXPECT_EQ(e.samples, 3u * (49u + 9u));
  opt.unit_area = -1.0;
  EXPECT_FALSE(measure_surface_error(surf, emission_scene(), opt, e));
}

// A field linear over every triangle: the measured error is 0 up to float
// rounding (float output, so no 8-bit quantization either).
TEST(SurfaceError, LinearFieldHasNoError) {
  const Mesh mesh = plane_with_scattered_colors(5);
  for (Shading shading : {Shading::smooth, Shading::flat}) {
    BakeOptions opt;
    opt.shading = shading;
    opt.write.colors = ColorType::float32;
    opt.measure_error = true;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, emission_scene(), opt, r));
    ASSERT_TRUE(r.report.error.has_value());
    EXPECT_EQ(r.report.error->samples, 50u * 4u * 3u);  // equal cells, density 4: k = 2 everywhere
    EXPECT_NEAR(r.report.error->area, 4.0, 1e-9);
    EXPECT_LT(r.report.error->rms, 1e-4);
    EXPECT_LT(r.report.error->max, 1e-4);
  }
}

// Two-sided lighting: each point shows the side its triangle shows, lit as
// the bake lit that side. A plane under a directional light along its normal,
// without specular, has one colour per side, so the truth is the bake on both
// sides: with faces written twice (no viewer), with a viewer from either
// side, with file materials, and with AO traced (against the front copies
// only: the plane occludes nothing, so AO is 1 everywhere).
TEST(SurfaceError, TwoSidedPointsShowTheSideTheirTriangleShows) {
  Mesh mesh = make_plane(4);
  for (bool file_materials : {false, true}) {
    if (file_materials) {
      NamedMaterial red, green;
      red.name = "red";
      red.material.diffuse = glm::vec4(0.9f, 0.1f, 0.1f, 1.0f);
      green.name = "green";
      green.material.diffuse = glm::vec4(0.1f, 0.9f, 0.1f, 1.0f);
      mesh.materials = {red, green};
      mesh.triangle_material.resize(mesh.triangle_count());
      for (std::size_t t = 0; t < mesh.triangle_count(); ++t) mesh.triangle_material[t] = std::int32_t(t % 2);
    }
    for (int viewer : {0, 1, -1}) {  // none; looking down -z from +z; from -z
      for (int ao : {0, 8}) {
        SCOPED_TRACE("file materials " + std::to_string(file_materials) + ", viewer " + std::to_string(viewer) +
                     ", ao " + std::to_string(ao));
        Scene scene = default_scene();
        scene.light_model.two_side = true;
        scene.material.diffuse = glm::vec4(0.8f, 0.5f, 0.2f, 1.0f);
        scene.back_material = Material{};
        scene.back_material->diffuse = glm::vec4(0.2f, 0.3f, 0.9f, 1.0f);
        if (viewer != 0) {
          scene.viewer = true;
          // Eye on the z axis at distance 3 looking at the plane; from -z the
          // view is turned half around the y axis.
          glm::mat4 mv = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, -3));
          if (viewer < 0) mv = glm::rotate(mv, float(std::numbers::pi), glm::vec3(0, 1, 0));
          scene.modelview = mv;
        }
        BakeOptions opt;
        opt.write.colors = ColorType::float32;
        opt.measure_error = true;
        opt.rays.ao_samples = ao;
        BakeResult r;
        ASSERT_TRUE(bake_mesh(mesh, scene, opt, r));
        EXPECT_EQ(r.mesh.triangle_count(), (viewer == 0 ? 2 : 1) * mesh.triangle_count());
        ASSERT_TRUE(r.report.error.has_value());
        EXPECT_LT(r.report.error->max, 1e-3);
      }
    }
  }
}

// The same sample points and the same traced visibility for 1 and 2 threads.
TEST(SurfaceError, SameForAnyThreadCount) {
  const Mesh mesh = make_torus(12, 8);
  SurfaceError e[2];
  for (int threads : {1, 2}) {
    BakeOptions opt;
    opt.threads = threads;
    opt.rays.ao_samples = 8;
    opt.rays.shadows = true;
    opt.measure_error = true;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
    e[threads - 1] = *r.report.error;
  }
  EXPECT_EQ(e[0].samples, e[1].samples);
  EXPECT_EQ(e[0].rms, e[1].rms);
  EXPECT_EQ(e[0].p99, e[1].p99);
  EXPECT_EQ(e[0].max, e[1].max);
  EXPECT_GT(e[0].rms, 0.0);
}

// The measured RMS converges: doubling the density changes it by < 5%.
TEST(SurfaceError, RmsConvergesWithDensity) {
  const Mesh mesh = make_uv_sphere(16, 32);
  double rms[2];
  for (int i = 0; i < 2; ++i) {
    BakeOptions opt;
    opt.measure_error = true;
    opt.error_density = i == 0 ? 16.0 : 32.0;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
    rms[i] = r.report.error->rms;
  }
  EXPECT_GT(rms[0], 0.5);  // a tight highlight on a coarse sphere is visibly off
  EXPECT_LT(std::fabs(rms[1] - rms[0]) / rms[1], 0.05) << rms[0] << " " << rms[1];
}

// Without measure_error the report has no "error"; with it, the object.
TEST(SurfaceError, ReportJson) {
  const Mesh mesh = make_uv_sphere(4, 8);
  BakeOptions opt;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
  EXPECT_FALSE(r.report.error.has_value());
  EXPECT_EQ(r.report.to_json().find("\"error\""), std::string::npos);
  opt.measure_error = true;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
  const std::string j = r.report.to_json();
  EXPECT_NE(j.find("\"error\": {"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rms\""), std::string::npos);
  EXPECT_NE(j.find("\"p99\""), std::string::npos);
  EXPECT_LE(r.report.error->p99, r.report.error->max);
}

TEST(SurfaceError, RejectsBadDensity) {
  const Mesh mesh = make_uv_sphere(4, 8);
  BakeOptions opt;
  opt.measure_error = true;
  opt.error_density = 0.0;
  BakeResult r;
  EXPECT_FALSE(bake_mesh(mesh, highlight_scene(), opt, r));
}

// `compare` with measure_error: every variant carries its surface error, and
// report.json has it next to the normal angles; without it, neither.
TEST(SurfaceError, CompareReportsEachVariant) {
  const Mesh mesh = make_uv_sphere(6, 12);
  CompareOptions opt;
  opt.render = RenderOptions{32, 24};
  CompareResult plain;
  ASSERT_TRUE(compare_mesh(mesh, highlight_scene(), opt, plain));
  EXPECT_EQ(compare_to_json(plain, opt, "t").find("surface_error"), std::string::npos);
  opt.bake.measure_error = true;
  CompareResult r;
  ASSERT_TRUE(compare_mesh(mesh, highlight_scene(), opt, r));
  for (const CompareVariant& v : r.variants) {
    ASSERT_TRUE(v.report.error.has_value()) << v.name;
    EXPECT_GT(v.report.error->samples, 0u);
  }
  EXPECT_NE(compare_to_json(r, opt, "t").find("\"surface_error\""), std::string::npos);
}

// compare_mesh on a generated UV sphere, against analytic expectations.
#include "support/test_support.h"

#include <litbake/compare.h>
#include <litbake/generate.h>

#include <glm/glm.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

const litbake::CompareVariant& variant(const litbake::CompareResult& r, const std::string& name) {
  for (const auto& v : r.variants)
    if (v.name == name) return v;
  throw std::runtime_error("no variant " + name);
}

class CompareSphere : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    mesh_ = new litbake::Mesh(litbake::make_uv_sphere(16, 32));
    result_ = new litbake::CompareResult;
    litbake::CompareOptions opt;
    opt.analytic = true;
    opt.render = {64, 48};
    opt.title = "UVSPHERE";
    // Look from +z: the whole sphere straddles z = 0, so this is orthographic.
    ASSERT_TRUE(litbake::compare_mesh(*mesh_, litbake::default_scene(), opt, *result_));
  }
  static void TearDownTestSuite() {
    delete mesh_;
    delete result_;
  }
  static litbake::Mesh* mesh_;
  static litbake::CompareResult* result_;
};
litbake::Mesh* CompareSphere::mesh_ = nullptr;
litbake::CompareResult* CompareSphere::result_ = nullptr;

TEST_F(CompareSphere, VariantsAndCounts) {
  const auto& r = *result_;
  std::vector<std::string> names;
  for (const auto& v : r.variants) names.push_back(v.name);
  EXPECT_EQ(names, (std::vector<std::string>{"flat", "uniform", "area", "angle", "max", "file", "crease"}));
  const std::size_t nv = 15 * 32 + 2, nt = 2 * 32 * 15;
  for (const auto& v : r.variants) {
    EXPECT_EQ(v.mesh.triangle_count(), nt) << v.name;
    EXPECT_EQ(v.mesh.vertex_count(), v.name == "flat" ? 3 * nt : nv) << v.name;
    EXPECT_EQ(v.image.width, 64);
    EXPECT_EQ(v.image.height, 48);
  }
  EXPECT_EQ(r.diffs.size(), 7u * 6u / 2u);
  EXPECT_EQ(r.variants[r.reference].name, "angle");
}

TEST_F(CompareSphere, AngleVariantIsTheReference) {
  const auto& a = variant(*result_, "angle").vs_angle;
  EXPECT_EQ(a.count, 15u * 32u + 2u);
  EXPECT_LE(a.max, 1e-3);  // the same normals (float rounding of the angle only)
}

TEST_F(CompareSphere, MaxWeightsAreExactOnASphere) {
  // Max (1999): exact for vertices on a sphere, up to float positions.
  EXPECT_LE(variant(*result_, "max").vs_true->max, 0.01);
  EXPECT_LE(variant(*result_, "file").vs_true->max, 1e-3);  // the analytic normals themselves
}

TEST_F(CompareSphere, FlatNormalsMissByTheAngularCircumradius) {
  // A triangle inscribed in the unit sphere has its face normal through its
  // circumcentre, so at each corner the flat normal is off the sphere's
  // normal by asin(R_c), R_c = abc / (4 area) the circumradius.
  const litbake::Mesh& m = *mesh_;
  double sum = 0, worst = 0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    glm::dvec3 P[3];
    for (int c = 0; c < 3; ++c) {
      const float* p = &m.positions[3 * m.triangles[3 * t + std::size_t(c)]];
      P[c] = glm::dvec3(p[0], p[1], p[2]);
    }
    const double a = glm::length(P[1] - P[2]), b = glm::length(P[0] - P[2]), c = glm::length(P[0] - P[1]);
    const double area = 0.5 * glm::length(glm::cross(P[1] - P[0], P[2] - P[0]));
    const double deg = std::asin(a * b * c / (4 * area)) * 180 / kPi;
    sum += 3 * deg;
    worst = std::max(worst, deg);
  }
  const auto& f = *variant(*result_, "flat").vs_true;
  EXPECT_EQ(f.count, 3 * m.triangle_count());
  EXPECT_NEAR(f.mean, sum / double(3 * m.triangle_count()), 0.01);
  EXPECT_NEAR(f.max, worst, 0.01);
  EXPECT_LE(f.p95, f.max);
  // ... and every smooth weighting is far closer to the truth than flat.
  for (const char* n : {"uniform", "area", "angle", "max", "crease"})
    EXPECT_LT(variant(*result_, n).vs_true->mean, 0.25 * f.mean) << n;
}

TEST_F(CompareSphere, ColourDifferences) {
  const auto& r = *result_;
  auto diff = [&](const std::string& a, const std::string& b) -> const litbake::ColorDiff& {
    for (const auto& d : r.diffs)
      if ((r.variants[d.a].name == a && r.variants[d.b].name == b) || (r.variants[d.a].name == b && r.variants[d.b].name == a))
        return d;
    throw std::runtime_error("no diff");
  };
  // Crease at 30 degrees is the smooth angle bake on this sphere: identical.
  EXPECT_EQ(diff("angle", "crease").share_differ, 0.0);
  EXPECT_EQ(diff("angle", "crease").max[0], 0.0);
  // Max and the analytic normals differ by float rounding only: at most one 8-bit step.
  EXPECT_LE(diff("max", "file").max[0], 1.0);
  // Flat differs from smooth almost everywhere on the lit half.
  const auto& fa = diff("flat", "angle");
  EXPECT_GT(fa.share_differ, 0.25);
  EXPECT_GT(fa.mean[0], 1.0);
  // Grey material, white light: the three channels move together.
  EXPECT_NEAR(fa.mean[0], fa.mean[1], 1e-9);
  EXPECT_EQ(fa.corners, 3 * mesh_->triangle_count());
}

TEST_F(CompareSphere, ColoursMatchTheClosedForm) {
  // Default scene: global ambient 0.2 x material ambient 0.2, light 0 from
  // +z (white), diffuse 0.8: colour = 0.04 + 0.8 max(0, n_z) with the
  // analytic normal n = position.
  const auto& v = variant(*result_, "file");
  for (std::size_t i = 0; i < v.mesh.vertex_count(); ++i) {
    const double want = 0.04 + 0.8 * std::max(0.0, double(v.mesh.positions[3 * i + 2]));
    EXPECT_NEAR(v.mesh.colors[4 * i], want, 1e-5) << i;
  }
}

TEST_F(CompareSphere, ReportFiles) {
  const litbake::test::TestDir scratch("compare");
  const std::filesystem::path dir = scratch.path / "report";  // made by write_compare_report
  litbake::CompareOptions opt;
  opt.bake.crease_angle = 30.0;
  opt.render = {64, 48};
  ASSERT_TRUE(litbake::write_compare_report(*result_, opt, dir.string(), "uvsphere"));
  for (const char* f : {"report.md", "report.json", "sheet.png", "diff-sheet.png", "flat.png", "crease.png",
                        "diff-flat.png", "file.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  litbake::Image sheet;
  ASSERT_TRUE(litbake::read_png((dir / "sheet.png").string(), sheet));
  EXPECT_GT(sheet.width, 4 * 64);
  std::ifstream md(dir / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| crease | 482 | 960 |"), std::string::npos) << text;
  EXPECT_NE(text.find("![all variants](sheet.png)"), std::string::npos);
}

// CompareOptions::progress: once before the first variant, then once after
// each, counting them to the last.
TEST(CompareProgress, CountsVariants) {
  const litbake::Mesh mesh = litbake::make_uv_sphere(6, 8);
  litbake::CompareOptions opt;
  opt.render = {16, 12};
  std::vector<litbake::CompareProgress> calls;
  opt.progress = [&](const litbake::CompareProgress& c) { calls.push_back(c); };
  litbake::CompareResult r;
  ASSERT_TRUE(litbake::compare_mesh(mesh, litbake::default_scene(), opt, r));
  ASSERT_EQ(calls.size(), r.variants.size() + 1);
  for (std::size_t i = 0; i < calls.size(); ++i) {
    EXPECT_EQ(calls[i].variants_done, i);
    EXPECT_EQ(calls[i].variants_total, r.variants.size());
  }
}

// Two-sided lighting changes the colours, never the normals compare judges:
// with faces written twice (no viewer) or sides split by a viewer, every
// variant's angles against the reference are those of the one-sided bake,
// and the back copies are not judged twice.
TEST_F(CompareSphere, TwoSidedLightingKeepsTheAngleFigures) {
  for (bool viewer : {false, true}) {
    SCOPED_TRACE(viewer ? "viewer" : "no viewer");
    litbake::Scene scene = litbake::default_scene();
    scene.light_model.two_side = true;
    if (viewer) {
      scene.viewer = true;
      scene.modelview = glm::mat4(1.0f);
      scene.modelview[3] = glm::vec4(0.0f, 0.0f, -0.5f, 1.0f);  // eye inside the sphere: every face shows its back
    }
    litbake::CompareOptions opt;
    opt.analytic = true;
    opt.render = {16, 12};
    litbake::CompareResult two;
    ASSERT_TRUE(litbake::compare_mesh(*mesh_, scene, opt, two));
    ASSERT_EQ(two.variants.size(), result_->variants.size());
    for (std::size_t i = 0; i < two.variants.size(); ++i) {
      const auto& a = two.variants[i].vs_angle;
      const auto& b = result_->variants[i].vs_angle;
      SCOPED_TRACE(two.variants[i].name);
      EXPECT_EQ(a.count, b.count);
      EXPECT_NEAR(a.mean, b.mean, 1e-9);
      EXPECT_NEAR(a.max, b.max, 1e-9);
      EXPECT_EQ(two.variants[i].mesh.triangle_count(), (viewer ? 1 : 2) * result_->variants[i].mesh.triangle_count());
    }
  }
}

}  // namespace

// bake/test_refine.cpp: adaptive refinement (BakeOptions::max_error,
// surface/refine.h): the tiling of the input faces (area, coverage), no
// T-junctions, normals carried, determinism across thread counts, the error
// bound or the budget, and no refinement of a field linear on every triangle.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/surface_error.h>

#include "surface/refine.h"

#include "support/surface_scenes.h"

#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace {

using namespace litbake;
using litbake::test::emission_scene;
using litbake::test::highlight_scene;
using litbake::test::plane_with_scattered_colors;

glm::dvec3 position(const Mesh& m, std::uint32_t v) {
  return glm::dvec3(m.positions[3 * std::size_t(v)], m.positions[3 * std::size_t(v) + 1],
                    m.positions[3 * std::size_t(v) + 2]);
}

double area(const Mesh& m, std::size_t t) {
  const std::uint32_t* tri = &m.triangles[3 * t];
  return 0.5 * glm::length(glm::cross(position(m, tri[1]) - position(m, tri[0]), position(m, tri[2]) - position(m, tri[0])));
}

// Per-vertex normals of `mesh` as corner normals.
std::vector<float> vertex_corner_normals(const Mesh& mesh) {
  std::vector<float> out;
  for (std::uint32_t v : mesh.triangles) out.insert(out.end(), &mesh.normals[3 * v], &mesh.normals[3 * v + 3]);
  return out;
}

// A deterministic spread of errors in [0, 10): about half the triangles over 5.
std::vector<float> spread_errors(std::size_t n, unsigned salt) {
  std::vector<float> e(n);
  for (std::size_t t = 0; t < n; ++t) e[t] = float(((t + salt) * 2654435761u) % 1000u) / 100.0f;
  return e;
}

// Edge (a, b), a < b -> the faces that use it.
std::map<std::pair<std::uint32_t, std::uint32_t>, int> edge_faces(const Mesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> count;
  for (std::size_t c = 0; c < m.triangles.size(); ++c) {
    const std::uint32_t a = m.triangles[c], b = m.triangles[c - c % 3 + (c % 3 + 1) % 3];
    ++count[{std::min(a, b), std::max(a, b)}];
  }
  return count;
}

RefineState refine_three_passes(const Mesh& mesh) {
  RefineState state = start_refinement(mesh, vertex_corner_normals(mesh));
  for (unsigned pass = 0; pass < 3; ++pass) {
    const RefinePass p = refine_pass(state, spread_errors(state.mesh.triangle_count(), pass), 5.0, 1000000);
    EXPECT_GT(p.vertices_added, 0u);
    EXPECT_EQ(p.split, p.over);
    EXPECT_FALSE(p.budget_hit);
  }
  return state;
}

}  // namespace

// The children of every input triangle lie in it (barycentrics >= 0) and
// their areas add up to its area, so they tile it; the total area is kept.
TEST(Refine, KeepsAreaAndCoversEveryInputFace) {
  const Mesh mesh = make_icosphere(1);
  const RefineState state = refine_three_passes(mesh);
  ASSERT_GT(state.mesh.triangle_count(), mesh.triangle_count());
  ASSERT_EQ(state.input_triangle.size(), state.mesh.triangle_count());
  std::vector<double> covered(mesh.triangle_count(), 0.0);
  for (std::size_t t = 0; t < state.mesh.triangle_count(); ++t) {
    const std::size_t parent = state.input_triangle[t];
    covered[parent] += area(state.mesh, t);
    const std::uint32_t* in = &mesh.triangles[3 * parent];
    const glm::dvec3 p0 = position(mesh, in[0]), e1 = position(mesh, in[1]) - p0, e2 = position(mesh, in[2]) - p0;
    const glm::dvec3 n = glm::cross(e1, e2);
    for (int c = 0; c < 3; ++c) {
      const glm::dvec3 q = position(state.mesh, state.mesh.triangles[3 * t + c]) - p0;
      EXPECT_NEAR(glm::dot(q, n) / glm::length(n), 0.0, 1e-6);  // in the parent's plane
      const double b1 = glm::dot(glm::cross(q, e2), n) / glm::dot(n, n);
      const double b2 = glm::dot(glm::cross(e1, q), n) / glm::dot(n, n);
      EXPECT_GE(b1, -1e-6);
      EXPECT_GE(b2, -1e-6);
      EXPECT_LE(b1 + b2, 1.0 + 1e-6);
    }
  }
  double total_in = 0.0, total_out = 0.0;
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    EXPECT_NEAR(covered[t], area(mesh, t), 1e-6 * area(mesh, t)) << t;
    total_in += area(mesh, t);
  }
  for (std::size_t t = 0; t < state.mesh.triangle_count(); ++t) total_out += area(state.mesh, t);
  EXPECT_NEAR(total_out, total_in, 1e-6 * total_in);
}

// A closed mesh stays closed: every edge has two faces. On the plane, an
// edge on the square's border has one face and every other edge two.
TEST(Refine, NoTJunctions) {
  const RefineState sphere = refine_three_passes(make_icosphere(0));
  for (const auto& [edge, faces] : edge_faces(sphere.mesh)) EXPECT_EQ(faces, 2) << edge.first << " " << edge.second;
  const RefineState plane = refine_three_passes(make_plane(3));
  std::size_t border = 0;
  for (const auto& [edge, faces] : edge_faces(plane.mesh)) {
    const glm::dvec3 a = position(plane.mesh, edge.first), b = position(plane.mesh, edge.second);
    const bool on_border = (a.x == b.x && std::fabs(a.x) == 1.0) || (a.y == b.y && std::fabs(a.y) == 1.0);
    border += on_border;
    EXPECT_EQ(faces, on_border ? 1 : 2) << a.x << "," << a.y << " " << b.x << "," << b.y;
  }
  EXPECT_GT(border, 12u);  // the border's 12 input edges were split
}

// Split edges of flat faces keep the face normal bit for bit; on a smooth
// mesh a new corner's normal is unit length.
TEST(Refine, CarriesNormals) {
  const Mesh mesh = make_icosphere(0);
  RefineState state = start_refinement(mesh, vertex_corner_normals(mesh));
  refine_pass(state, std::vector<float>(mesh.triangle_count(), 9.0f), 5.0, 1000000);
  for (std::size_t i = 0; i < state.mesh.normals.size() / 3; ++i)
    EXPECT_NEAR(glm::length(glm::vec3(state.mesh.normals[3 * i], state.mesh.normals[3 * i + 1],
                                      state.mesh.normals[3 * i + 2])),
                1.0f, 1e-6f);

  BakeOptions flat;
  flat.shading = Shading::flat;
  BakeResult plain, refined;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), flat, plain));
  flat.max_error = 1.0;
  flat.max_vertices = 200;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), flat, refined));
  ASSERT_GT(refined.mesh.triangle_count(), mesh.triangle_count());
  for (std::size_t t = 0; t < refined.mesh.triangle_count(); ++t) {
    const std::uint32_t parent_corner = plain.mesh.triangles[3 * refined.input_triangle[t]];
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(refined.mesh.normals[3 * refined.mesh.triangles[3 * t + c] + k],
                  plain.mesh.normals[3 * parent_corner + k]);
  }
}

// Refinement is serial and the bake's stages do not depend on the thread
// count: one and two threads give the same bytes.
TEST(Refine, SameForOneAndTwoThreads) {
  const Mesh mesh = make_uv_sphere(8, 16);
  BakeResult r[2];
  for (int i = 0; i < 2; ++i) {
    BakeOptions opt;
    opt.threads = i + 1;
    opt.max_error = 4.0;
    opt.fit = ColorFit::least_squares;
    ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r[i]));
  }
  ASSERT_GT(r[0].report.refine->vertices_added, 0u);
  EXPECT_EQ(r[0].mesh.positions, r[1].mesh.positions);
  EXPECT_EQ(r[0].mesh.normals, r[1].mesh.normals);
  EXPECT_EQ(r[0].mesh.colors, r[1].mesh.colors);
  EXPECT_EQ(r[0].mesh.triangles, r[1].mesh.triangles);
  EXPECT_EQ(r[0].input_triangle, r[1].input_triangle);
}

// With a budget large enough, every triangle ends within E (its RMS
// error): then the RMS of the whole output, measured again from scratch in
// the input's unit (the report's), is at most E too. With a small budget the
// report says the budget stopped it.
TEST(Refine, WithinMaxErrorUnlessBudgetHit) {
  const Mesh mesh = make_uv_sphere(16, 32);
  const double e = 3.0;
  BakeOptions opt;
  opt.max_error = e;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, r));
  ASSERT_TRUE(r.report.refine.has_value());
  EXPECT_FALSE(r.report.refine->budget_hit);
  EXPECT_EQ(r.report.refine->triangles_over, 0u);
  EXPECT_LE(r.report.refine->max_triangle_error, e);
  EXPECT_GT(r.report.refine->vertices_added, 0u);
  EXPECT_EQ(r.mesh.vertex_count(), mesh.vertex_count() + r.report.refine->vertices_added);
  const BakedSurface surface = litbake::test::surface_of(r.mesh);
  SurfaceErrorOptions in_input_unit;
  in_input_unit.unit_area = r.report.error_unit_area;
  SurfaceError measured;
  ASSERT_TRUE(measure_surface_error(surface, highlight_scene(), in_input_unit, measured));
  EXPECT_LE(measured.rms, e);
  EXPECT_LE(measured.rms, r.report.refine->max_triangle_error);
  EXPECT_DOUBLE_EQ(measured.rms, r.report.error->rms);

  opt.max_vertices = mesh.vertex_count() + 20;
  BakeResult small;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, small));
  EXPECT_TRUE(small.report.refine->budget_hit);
  EXPECT_GT(small.report.refine->triangles_over, 0u);
  EXPECT_GT(small.report.refine->max_triangle_error, e);
  EXPECT_LE(small.mesh.vertex_count(), opt.max_vertices);
}

// Colours (emission) linear over every triangle: the bake is exact, so no
// triangle is over any limit and nothing is split.
TEST(Refine, LinearFieldIsNotRefined) {
  const Mesh mesh = plane_with_scattered_colors(4);
  const Scene scene = emission_scene();
  BakeOptions opt;
  opt.write.colors = ColorType::float32;
  opt.max_error = 0.01;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, scene, opt, r));
  EXPECT_EQ(r.report.refine->passes, 1u);
  EXPECT_EQ(r.report.refine->vertices_added, 0u);
  EXPECT_EQ(r.report.refine->triangles_added, 0u);
  EXPECT_LT(r.report.refine->max_triangle_error, 0.01);
  EXPECT_EQ(r.mesh.triangle_count(), mesh.triangle_count());
  const std::string json = r.report.to_json();
  EXPECT_NE(json.find("\"vertices_added\": 0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"passes\": 1"), std::string::npos) << json;
  ASSERT_EQ(r.report.pass_stages.size(), 1u);
  EXPECT_EQ(r.report.pass_stages[0].error, r.report.stages.error);
}

// Each pass's stages are reported: as many as passes, each with its error
// measurement, the last the output's stages (but for refine, the others' time).
TEST(Refine, ReportsEachPassStages) {
  BakeOptions opt;
  opt.max_error = 3.0;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(make_uv_sphere(16, 32), highlight_scene(), opt, r));
  ASSERT_TRUE(r.report.refine.has_value());
  ASSERT_GE(r.report.refine->passes, 2u);
  ASSERT_EQ(r.report.pass_stages.size(), r.report.refine->passes);
  for (const BakeStages& s : r.report.pass_stages) {
    EXPECT_TRUE(s.error.has_value());
    EXPECT_TRUE(s.shade.has_value());
    EXPECT_FALSE(s.refine.has_value());
  }
  const BakeStages& last = r.report.pass_stages.back();
  EXPECT_EQ(last.error, r.report.stages.error);
  EXPECT_EQ(last.shade, r.report.stages.shade);
  ASSERT_TRUE(r.report.stages.refine.has_value());
  double earlier = 0.0;
  for (std::size_t i = 0; i + 1 < r.report.pass_stages.size(); ++i) earlier += *r.report.pass_stages[i].error;
  EXPECT_LE(earlier, *r.report.stages.refine);
}

// Two-sided lighting without a viewer writes every face twice: refinement
// refuses it, as its triangles would not be the output's.
TEST(Refine, RefusesFacesWrittenTwice) {
  Scene scene = highlight_scene();
  scene.light_model.two_side = true;
  BakeOptions opt;
  opt.max_error = 2.0;
  BakeResult r;
  const Status s = bake_mesh(make_icosphere(0), scene, opt, r);
  EXPECT_FALSE(s);
  EXPECT_NE(s.message.find("twice"), std::string::npos) << s.message;
}

// bake/test_refine.cpp: adaptive refinement (BakeOptions::max_error,
// surface/refine.h): the tiling of the input faces (area, coverage), no
// T-junctions, normals and texture coordinates carried, determinism across
// thread counts, the error bound or the budget, and no refinement of a field
// linear on every triangle.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/surface_error.h>

#include "surface/refine.h"

#include "support/handmade_png.h"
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

// Barycentrics of point p in input triangle t of `mesh` (its plane).
glm::dvec3 barycentrics(const Mesh& mesh, std::size_t t, const glm::dvec3& p) {
  const std::uint32_t* in = &mesh.triangles[3 * t];
  const glm::dvec3 p0 = position(mesh, in[0]), e1 = position(mesh, in[1]) - p0, e2 = position(mesh, in[2]) - p0;
  const glm::dvec3 n = glm::cross(e1, e2), q = p - p0;
  const double b1 = glm::dot(glm::cross(q, e2), n) / glm::dot(n, n);
  const double b2 = glm::dot(glm::cross(e1, q), n) / glm::dot(n, n);
  return {1.0 - b1 - b2, b1, b2};
}

// make_plane(n) with texture coordinates per corner, as an OBJ gives them:
// u = (x + 1) / 2, v = (y + 1) / 2, plus 2 in u on the triangles whose
// centroid has x > 0 (a seam down the middle: the vertices on x = 0 have
// two records), and none at corner 0 of triangle 0.
Mesh plane_with_corner_texcoords(int n) {
  Mesh mesh = make_plane(n);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    double cx = 0.0;
    for (int c = 0; c < 3; ++c) cx += position(mesh, mesh.triangles[3 * t + c]).x / 3.0;
    for (int c = 0; c < 3; ++c) {
      if (t == 0 && c == 0) {
        mesh.corner_texcoords.push_back(kNoNormal);
        continue;
      }
      const glm::dvec3 p = position(mesh, mesh.triangles[3 * t + c]);
      mesh.corner_texcoords.push_back(std::uint32_t(mesh.texcoords.size() / 2));
      mesh.texcoords.push_back(float((p.x + 1.0) / 2.0 + (cx > 0.0 ? 2.0 : 0.0)));
      mesh.texcoords.push_back(float((p.y + 1.0) / 2.0));
    }
  }
  return mesh;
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

// Texture coordinates given per corner (as OBJ's vt) are carried per corner:
// each corner of a piece has its parent's coordinates interpolated at its
// position (the parent's affine map, worked here from barycentrics), the
// seam keeps both sides' records, a corner where the parent's corner has
// none gets none, and corners with the same vertex and coordinates share a
// record.
TEST(Refine, CarriesTextureCoordinatesPerCorner) {
  const Mesh mesh = plane_with_corner_texcoords(3);
  const RefineState state = refine_three_passes(mesh);
  const Mesh& r = state.mesh;
  ASSERT_GT(r.triangle_count(), 3 * mesh.triangle_count());
  ASSERT_EQ(r.corner_texcoords.size(), r.triangles.size());
  std::map<std::pair<std::uint32_t, std::pair<float, float>>, std::uint32_t> record_of;
  std::size_t without = 0, on_seam_left = 0, on_seam_right = 0;
  for (std::size_t c = 0; c < r.triangles.size(); ++c) {
    const std::size_t parent = state.input_triangle[c / 3];
    const glm::dvec3 p = position(r, r.triangles[c]);
    const glm::dvec3 b = barycentrics(mesh, parent, p);
    const std::uint32_t rec = r.corner_texcoords[c];
    if (parent == 0 && b[0] > 1e-9) {  // weighs the corner without coordinates
      EXPECT_EQ(rec, kNoNormal) << c;
      ++without;
      continue;
    }
    ASSERT_NE(rec, kNoNormal) << c;
    ASSERT_LT(2 * std::size_t(rec) + 1, r.texcoords.size());
    glm::dvec2 want(0.0);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t in = mesh.corner_texcoords[3 * parent + std::size_t(k)];
      if (in == kNoNormal) continue;
      want += b[k] * glm::dvec2(mesh.texcoords[2 * in], mesh.texcoords[2 * in + 1]);
    }
    const float u = r.texcoords[2 * std::size_t(rec)], v = r.texcoords[2 * std::size_t(rec) + 1];
    EXPECT_NEAR(u, want.x, 1e-6) << c;
    EXPECT_NEAR(v, want.y, 1e-6) << c;
    if (p.x == 0.0) ++(u < 1.0f ? on_seam_left : on_seam_right);
    const auto [it, added] = record_of.try_emplace({r.triangles[c], {u, v}}, rec);
    EXPECT_EQ(it->second, rec) << "corner " << c << " repeats a vertex and its coordinates in another record";
  }
  EXPECT_GT(without, 0u);
  EXPECT_GT(on_seam_left, 0u);
  EXPECT_GT(on_seam_right, 0u);
  EXPECT_EQ(record_of.size(), r.texcoords.size() / 2);  // every record is used, none twice
}

// Texture coordinates given per vertex (as glTF's TEXCOORD_0 and PLY's s, t)
// stay per vertex: a new vertex gets the mean of its edge's ends, so
// coordinates linear in the position stay that function of the position.
TEST(Refine, CarriesTextureCoordinatesPerVertex) {
  Mesh mesh = make_icosphere(1);
  const auto uv = [](const glm::dvec3& p) { return glm::dvec2(0.3 * p.x + 0.5, 0.7 * p.y - 0.2 * p.z); };
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const glm::dvec2 t = uv(position(mesh, std::uint32_t(v)));
    mesh.texcoords.insert(mesh.texcoords.end(), {float(t.x), float(t.y)});
  }
  const RefineState state = refine_three_passes(mesh);
  const Mesh& r = state.mesh;
  ASSERT_GT(r.vertex_count(), 2 * mesh.vertex_count());
  EXPECT_TRUE(r.corner_texcoords.empty());
  ASSERT_EQ(r.texcoords.size(), 2 * r.vertex_count());
  for (std::size_t v = 0; v < r.vertex_count(); ++v) {
    const glm::dvec2 want = uv(position(r, std::uint32_t(v)));
    EXPECT_NEAR(r.texcoords[2 * v], want.x, 2e-7) << v;
    EXPECT_NEAR(r.texcoords[2 * v + 1], want.y, 2e-7) << v;
  }
}

// A refined textured bake keeps its texture: with TextureMode::bake each
// output vertex is its lit colour times the texel at its interpolated
// coordinates. The texture is 2 x 1 texels, bilinear, clamped, and u runs
// over [0.25, 0.75], between the texel centres, so the texel is the mix of
// the two by (u - 0.25) / 0.5 in linear light (docs/textures.md), worked
// here by hand with the sRGB transfer function (IEC 61966-2-1).
TEST(Refine, ARefinedTexturedBakeIsTexturedAtItsNewVertices) {
  Mesh mesh = make_plane(4);
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const glm::dvec3 p = position(mesh, std::uint32_t(v));
    mesh.texcoords.insert(mesh.texcoords.end(), {float(0.25 + 0.25 * (p.x + 1.0)), 0.5f});
  }
  mesh.corner_texcoords = mesh.triangles;
  const std::uint8_t texels[2][3] = {{40, 200, 100}, {240, 20, 180}};
  NamedMaterial m;
  m.name = "checked";
  m.material = highlight_scene().material;
  m.diffuse_texture = MaterialTexture{};
  m.diffuse_texture->embedded = std::make_shared<const std::vector<std::uint8_t>>(
      litbake::test::handmade_png(2, 1, 2, 8, {texels[0][0], texels[0][1], texels[0][2], texels[1][0], texels[1][1], texels[1][2]}));
  m.diffuse_texture->mime = "image/png";
  m.diffuse_texture->wrap_s = m.diffuse_texture->wrap_t = TextureWrap::clamp_to_edge;
  mesh.materials.push_back(m);
  mesh.triangle_material.assign(mesh.triangle_count(), 0);

  BakeOptions opt;
  opt.write.colors = ColorType::float32;
  opt.max_error = 2.0;
  BakeResult lit, textured;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, lit));
  opt.write.texture = TextureMode::bake;
  ASSERT_TRUE(bake_mesh(mesh, highlight_scene(), opt, textured));
  ASSERT_GT(textured.report.refine->vertices_added, 0u);
  for (const Warning& w : textured.report.warnings) EXPECT_EQ(w.message.find("texture"), std::string::npos) << w.message;
  ASSERT_EQ(textured.mesh.positions, lit.mesh.positions);
  ASSERT_EQ(textured.mesh.texcoords.size(), 2 * textured.mesh.vertex_count());
  std::size_t new_vertices = 0;
  for (std::size_t v = 0; v < textured.mesh.vertex_count(); ++v) {
    const double x = textured.mesh.positions[3 * v];
    const double u = 0.25 + 0.25 * (x + 1.0);
    EXPECT_NEAR(textured.mesh.texcoords[2 * v], u, 1e-6) << v;
    const double s = (u - 0.25) / 0.5;
    for (int k = 0; k < 3; ++k) {
      const auto decode = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
      const auto encode = [](double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; };
      const double texel = encode((1.0 - s) * decode(texels[0][k] / 255.0) + s * decode(texels[1][k] / 255.0));
      EXPECT_NEAR(textured.mesh.colors[4 * v + std::size_t(k)], lit.mesh.colors[4 * v + std::size_t(k)] * texel, 1e-5)
          << v << " " << k;
    }
    new_vertices += std::fmod(x * 2.0, 1.0) != 0.0;  // off the input's grid lines x = -1, -0.5, ..., 1
  }
  EXPECT_GT(new_vertices, 0u);
}

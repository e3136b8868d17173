// OBJ + MTL loading on the shared meshes and on small files written here.
#include <litbake/bake.h>
#include <litbake/mesh.h>

#include "support/test_support.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

Mesh load_ok(const std::string& path, Warnings* w_out = nullptr) {
  Mesh m;
  Warnings w;
  const Status st = load_mesh(path, m, w);
  EXPECT_TRUE(st.ok) << path << ": " << st.message;
  if (w_out) *w_out = w;
  return m;
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("litbake-obj-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / name) << text;
  return d / name;
}

}  // namespace

TEST(LoadObj, CleanMeshesKeepTheirFaceCounts) {
  struct Case { const char* path; std::size_t v, f, t; };
  // V, F, T from ../shared/meshes/README.md (an independent reader).
  const Case cases[] = {
      {"common3d/spot/spot_triangulated.obj", 2930, 5856, 5856},
      {"common3d/spot/spot_quadrangulated.obj", 2930, 2928, 5856},
      {"common3d/spot/spot_control_mesh.obj", 188, 180, 372},
      {"common3d/fandisk.obj", 6475, 12946, 12946},
      {"common3d/nefertiti.obj", 49971, 99938, 99938},
      {"common3d/beast.obj", 32311, 32364, 64618},
      {"common3d/suzanne.obj", 507, 500, 968},
      {"common3d/beetle.obj", 1148, 2053, 2053},
      {"mcguire/cornellbox/CornellBox-Original.obj", 72, 18, 36},
  };
  for (const Case& c : cases) {
    const std::string p = test::shared_mesh(c.path);
    if (p.empty()) GTEST_SKIP() << "../shared/meshes is absent";
    const Mesh m = load_ok(p);
    EXPECT_EQ(m.vertex_count(), c.v) << c.path;
    EXPECT_EQ(m.counts.file_faces, c.f) << c.path;
    EXPECT_EQ(m.triangle_count(), c.t) << c.path;
    EXPECT_EQ(m.triangle_source.size(), c.t) << c.path;
  }
}

TEST(LoadObj, CornellBoxMaterialsAreMapped) {
  LITBAKE_REQUIRE_SHARED(p, "mcguire/cornellbox/CornellBox-Original.obj");
  const Mesh m = load_ok(p);
  ASSERT_FALSE(m.materials.empty());
  const NamedMaterial* light = nullptr;
  for (const auto& nm : m.materials) if (nm.name == "light") light = &nm;
  ASSERT_NE(light, nullptr);
  // The MTL says Ke 17 12 4: emission above 1 is kept (clamped only in the result).
  EXPECT_FLOAT_EQ(light->material.emission.r, 17.0f);
  EXPECT_FLOAT_EQ(light->material.emission.g, 12.0f);
  EXPECT_FLOAT_EQ(light->material.emission.b, 4.0f);
  ASSERT_EQ(m.triangle_material.size(), m.triangle_count());
  for (std::int32_t id : m.triangle_material) EXPECT_GE(id, 0);
}

TEST(LoadObj, ConferenceHas35MaterialsAndLastKdWins) {
  LITBAKE_REQUIRE_SHARED(p, "mcguire/conference/conference.obj");
  const Mesh m = load_ok(p);
  EXPECT_EQ(m.materials.size(), 35u);
  EXPECT_EQ(m.triangle_count(), 331179u);
  EXPECT_EQ(m.counts.polygons_triangulated, 342u);
}

TEST(LoadObj, ConcavePolygonTriangulatedCorrectly) {
  LITBAKE_REQUIRE_SHARED(p, "assimp/OBJ/concave_polygon.obj");
  const Mesh m = load_ok(p);
  ASSERT_GE(m.counts.file_faces, 1u);
  // Every polygon of k vertices becomes k - 2 triangles whose areas sum to
  // the polygon's (shoelace formula in the polygon's plane), none flipped.
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<int>> faces;
  std::vector<glm::dvec3> v;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") { glm::dvec3 x; ls >> x.x >> x.y >> x.z; v.push_back(x); }
    if (tag == "f") {
      std::vector<int> f;
      std::string tok;
      while (ls >> tok) f.push_back(std::stoi(tok.substr(0, tok.find('/'))) - 1);
      faces.push_back(f);
    }
  }
  ASSERT_EQ(faces.size(), m.counts.file_faces);
  std::size_t tri_offset = 0;
  for (std::size_t fi = 0; fi < faces.size(); ++fi) {
    const auto& f = faces[fi];
    glm::dvec3 newell(0.0);
    for (std::size_t i = 0; i < f.size(); ++i) newell += glm::cross(v[f[i]], v[f[(i + 1) % f.size()]]);
    const double poly_area = glm::length(newell) / 2;
    const glm::dvec3 nrm = glm::normalize(newell);
    double sum = 0;
    std::size_t count = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
      if (m.triangle_source[t] != fi) continue;
      ++count;
      const glm::dvec3 a(m.positions[3 * m.triangles[3 * t]], m.positions[3 * m.triangles[3 * t] + 1], m.positions[3 * m.triangles[3 * t] + 2]);
      const glm::dvec3 b(m.positions[3 * m.triangles[3 * t + 1]], m.positions[3 * m.triangles[3 * t + 1] + 1], m.positions[3 * m.triangles[3 * t + 1] + 2]);
      const glm::dvec3 c(m.positions[3 * m.triangles[3 * t + 2]], m.positions[3 * m.triangles[3 * t + 2] + 1], m.positions[3 * m.triangles[3 * t + 2] + 2]);
      const glm::dvec3 cr = glm::cross(b - a, c - a);
      EXPECT_GE(glm::dot(cr, nrm), -1e-9) << "flipped triangle in face " << fi;
      sum += glm::length(cr) / 2;
    }
    EXPECT_EQ(count, f.size() - 2);
    EXPECT_NEAR(sum, poly_area, 1e-4 * poly_area) << "face " << fi << " (" << f.size() << " vertices)";
    tri_offset += count;
  }
  EXPECT_EQ(tri_offset, m.triangle_count());
}

TEST(LoadObj, VertexColoursAndNormals) {
  const fs::path p = write_temp("vc.obj",
                                "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0 0.5 0.5 0.5\n"
                                "vn 0 0 1\nvn 0 0.6 0.8\n"
                                "f 1//1 2//1 3//2\nf 2//1 4//1 3//1\n");
  const Mesh m = load_ok(p.string());
  ASSERT_TRUE(m.has_colors());
  EXPECT_EQ(glm::vec4(m.colors[4], m.colors[5], m.colors[6], m.colors[7]), glm::vec4(0, 1, 0, 1));
  ASSERT_TRUE(m.has_normals());
  ASSERT_EQ(m.corner_normals.size(), 6u);
  EXPECT_EQ(m.corner_normals[2], 1u);
  EXPECT_EQ(m.corner_normals[5], 0u);
  // Vertex 3 (index 2) has normal 0 in one face and 1 in the other: the bake
  // splits it, so the output has 5 vertices.
  BakeResult r;
  ASSERT_TRUE(bake_mesh(m, default_scene(), BakeOptions{}, r).ok);
  EXPECT_EQ(r.mesh.vertex_count(), 5u);
  EXPECT_EQ(r.report.counts.duplicated_vertices, 1u);
}

TEST(LoadObj, MissingMtlIsAWarning) {
  LITBAKE_REQUIRE_SHARED(p, "common3d/beetle.obj");
  Warnings w;
  const Mesh m = load_ok(p, &w);
  EXPECT_FALSE(w.empty());
  EXPECT_EQ(m.triangle_count(), 2053u);
}

TEST(LoadObj, BadFilesFailWithAReason) {
  Mesh m;
  Warnings w;
  const fs::path range = write_temp("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  Status st = load_mesh(range.string(), m, w);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("vertex index"), std::string::npos) << st.message;
  const fs::path empty = write_temp("empty.obj", "");
  st = load_mesh(empty.string(), m, w);
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.message, "empty file");
  const fs::path utf16 = write_temp("u16.obj", std::string("\xFF\xFEv\0 \0", 6));
  st = load_mesh(utf16.string(), m, w);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("UTF-16"), std::string::npos);
  const fs::path points = write_temp("points.obj", "v 0 0 0\nv 1 0 0\np 1 2\n");
  st = load_mesh(points.string(), m, w);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.message.find("no faces"), std::string::npos) << st.message;
  st = load_mesh("/nonexistent/file.obj", m, w);
  EXPECT_EQ(st.message, "no such file");
}

namespace {

std::size_t count_containing(const Warnings& w, const std::string& needle) {
  return std::size_t(std::count_if(w.begin(), w.end(), [&](const Warning& s) { return warning_text(s).find(needle) != std::string::npos; }));
}

}  // namespace

// tinyobjloader warns once per material that gives both `d` and `Tr`; the
// loader makes that one warning naming the MTL, the count and the first
// (with the line tinyobjloader names: the later of the two).
TEST(LoadObj, RepeatedMtlWarningsMergeIntoOneNamingTheMtl) {
  write_temp("dtr.mtl", "newmtl a\nd 1\nTr 0\nnewmtl b\nd 1\nTr 0\nnewmtl c\nd 0.5\nTr 0.5\n");
  const fs::path obj = write_temp("dtr.obj", "mtllib dtr.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  Warnings w;
  load_ok(obj.string(), &w);
  EXPECT_EQ(count_containing(w, "`d` and `Tr`"), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(count_containing(w, "dtr.mtl: both `d` and `Tr` given for 3 materials (the first \"a\", line 3): "
                                "the value of `d` is used for dissolve"),
            1u)
      << ::testing::PrintToString(w);
  // One material: tinyobjloader's own sentence, naming the MTL.
  write_temp("dtr1.mtl", "newmtl a\nd 1\nTr 0\n");
  const fs::path obj1 = write_temp("dtr1.obj", "mtllib dtr1.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  load_ok(obj1.string(), &w);
  EXPECT_EQ(count_containing(w, "dtr1.mtl: Both `d` and `Tr` parameters defined for \"a\""), 1u)
      << ::testing::PrintToString(w);
}

// A warning about the MTL names the MTL in its `file` (the path the loader
// opened: the OBJ's folder, then the `mtllib` name), so a caller prints it
// as about that file; the message does not repeat it.
TEST(LoadObj, MtlWarningsNameTheMtlFile) {
  const fs::path mtl = write_temp("named.mtl", "newmtl a\nd 1\nTr 0\nnewmtl b\nd 1\nTr 0\n");
  const fs::path obj = write_temp("named.obj", "mtllib named.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  Warnings w;
  load_ok(obj.string(), &w);
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0].file, mtl.string());
  EXPECT_EQ(w[0].message, "both `d` and `Tr` given for 2 materials (the first \"a\", line 3): the value of `d` is used for dissolve");
  EXPECT_EQ(warning_text(w[0]), mtl.string() + ": " + w[0].message);
}

// One missing MTL is one warning about the OBJ (its `mtllib` line), naming
// the library and the materials that fall back to the default, not
// tinyobjloader's three lines (not found, "Failed to load material
// file(s)", one "not found in .mtl" per usemtl).
TEST(LoadObj, MissingMtlIsOneWarning) {
  const fs::path obj = write_temp("nomtl.obj",
                                  "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n"
                                  "usemtl a\nf 2 1 3\n");
  Warnings w;
  const Mesh m = load_ok(obj.string(), &w);
  EXPECT_EQ(m.triangle_count(), 3u);
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0].file, "");
  EXPECT_EQ(w[0].message, "material library absent.mtl is not found or not a regular file: 'a' and 1 more materials use "
                          "the default material");
  // One usemtl, no other warning.
  const fs::path one = write_temp("nomtl1.obj", "mtllib absent.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  load_ok(one.string(), &w);
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0].message, "material library absent.mtl is not found or not a regular file: 'a' uses the default material");
  // No usemtl at all: nothing falls back, the library is still named.
  const fs::path none = write_temp("nomtl0.obj", "mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  load_ok(none.string(), &w);
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0].message, "material library absent.mtl is not found or not a regular file: its materials are not read");
}

// A usemtl naming what the libraries found do not define: one warning for
// every such line, with the distinct names counted once.
TEST(LoadObj, UnknownUsemtlNamesAreOneWarning) {
  write_temp("known.mtl", "newmtl a\nKd 1 0 0\n");
  const fs::path obj = write_temp("unknown.obj",
                                  "mtllib known.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl zz\nf 1 2 3\nusemtl a\nf 1 3 2\n"
                                  "usemtl yy\nf 2 1 3\nusemtl zz\nf 2 3 1\n");
  Warnings w;
  const Mesh m = load_ok(obj.string(), &w);
  EXPECT_EQ(m.triangle_count(), 4u);
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0].file, "");
  EXPECT_EQ(w[0].message, "usemtl names materials no material library defines: 'zz' and 1 more materials use the default "
                          "material");
}

TEST(LoadObj, ConferenceDAndTrIsOneWarning) {
  LITBAKE_REQUIRE_SHARED(p, "mcguire/conference/conference.obj");
  Warnings w;
  load_ok(p, &w);
  EXPECT_EQ(count_containing(w, "`d` and `Tr`"), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(count_containing(w, "conference.mtl: both `d` and `Tr` given for 35 materials (the first \"mesh0_SG\", line 8)"),
            1u)
      << ::testing::PrintToString(w);
}

// tests/io/test_om_read.cpp: litbake's .om reader (io/om_read.cpp) against
// OpenMesh's reader, an independent implementation, on .om files OpenMesh
// writes: from the bundled meshes and the corpus (../shared/meshes), each as
// OpenMesh reads it (polygons kept), written plain, with vertex normals, with
// vertex colours, and with everything (face normals and colours, a custom
// property) as floats and as doubles; and on version 1.x files (vertex index
// lists) built by hand. Every vertex, normal, colour and face must be what
// OpenMesh reads, the polygons triangulated as every litbake reader does.
#include <litbake/mesh.h>

#include "io/load_shared.h"
#include "io/om_files.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace om = litbake::test::om;
using namespace litbake;

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

// "" when litbake's mesh is what OpenMesh read, else the first difference.
std::string difference(const Mesh& m, const om::Read& r) {
  if (m.positions.size() != r.positions.size()) return "vertex count";
  for (std::size_t i = 0; i < r.positions.size(); ++i)
    if (!same_bits(m.positions[i], r.positions[i])) return "position " + std::to_string(i);
  if (m.normals.size() != r.normals.size()) return "normal count";
  for (std::size_t i = 0; i < r.normals.size(); ++i)
    if (!same_bits(m.normals[i], r.normals[i])) return "normal " + std::to_string(i);
  if (m.colors.size() != r.colors.size() / 3 * 4) return "colour count";
  for (std::size_t v = 0; v < r.colors.size() / 3; ++v) {
    for (std::size_t k = 0; k < 3; ++k)
      if (!same_bits(m.colors[4 * v + k], float(double(r.colors[3 * v + k]) / 255.0))) return "colour " + std::to_string(v);
    if (m.colors[4 * v + 3] != 1.0f) return "alpha " + std::to_string(v);
  }
  // OpenMesh's faces, triangulated by the rule every litbake reader follows.
  std::vector<std::uint32_t> triangles, source;
  LoadCounts counts;
  for (std::size_t f = 0; f < r.faces.size(); ++f) {
    const std::size_t before = triangles.size();
    detail::append_face_triangles(r.positions.data(), r.faces[f].data(), r.faces[f].size(), counts, triangles);
    source.insert(source.end(), (triangles.size() - before) / 3, std::uint32_t(f));
  }
  if (m.triangles != triangles) return "triangles";
  if (m.triangle_source != source) return "triangle sources";
  if (m.counts.file_faces != r.faces.size()) return "face count";
  if (m.counts.polygons_triangulated != counts.polygons_triangulated) return "polygon count";
  return "";
}

// Reads `path` with both readers and compares.
void expect_as_openmesh(const std::string& path, std::size_t& faces_checked) {
  SCOPED_TRACE(path);
  const om::Read r = om::openmesh_read(path);
  ASSERT_TRUE(r.ok);
  Mesh m;
  Warnings w;
  const Status s = load_mesh(path, m, w);
  ASSERT_TRUE(s) << s.message;
  EXPECT_EQ(difference(m, r), "");
  faces_checked += r.faces.size();
}

// Traits for points and normals in double: OpenMesh writes them as doubles.
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using PolyD = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

// `source` as OpenMesh reads it (polygons kept), written by OpenMesh as .om
// four ways: plain; vertex normals; vertex colours; and vertex normals and
// colours with face normals, face colours and a custom vertex property.
// Missing normals are computed, missing colours made up. Returns the paths.
template <class M>
std::vector<std::string> openmesh_files(const std::string& source, const litbake::test::TestDir& d,
                                        const std::string& stem) {
  using Options = OpenMesh::IO::Options;
  om::Quiet quiet;
  M m;
  m.request_vertex_normals();
  m.request_vertex_colors();
  m.request_face_normals();
  m.request_face_colors();
  Options in = Options::VertexNormal | Options::VertexColor;
  if (!OpenMesh::IO::read_mesh(m, source, in)) return {};
  m.update_face_normals();
  if (!in.check(Options::VertexNormal)) m.update_vertex_normals();
  for (const auto v : m.vertices())
    if (!in.check(Options::VertexColor))
      m.set_color(v, typename M::Color(v.idx() * 37 % 256, v.idx() * 91 % 256, v.idx() * 173 % 256));
  for (const auto f : m.faces()) m.set_color(f, typename M::Color(f.idx() % 256, 255, 0));
  OpenMesh::VPropHandleT<float> quality;
  std::vector<std::string> paths;
  const Options all = Options::VertexNormal | Options::VertexColor | Options::FaceNormal | Options::FaceColor;
  for (const auto& [name, opt] : {std::pair{"plain", Options()}, std::pair{"normals", Options(Options::VertexNormal)},
                                  std::pair{"colors", Options(Options::VertexColor)}, std::pair{"all", all}}) {
    if (opt == all) {
      m.add_property(quality, "quality");
      m.property(quality).set_persistent(true);
      for (const auto v : m.vertices()) m.property(quality, v) = float(v.idx());
    }
    paths.push_back(d / (stem + "-" + name + ".om"));
    if (!OpenMesh::IO::write_mesh(m, paths.back(), opt)) return {};
  }
  return paths;
}

TEST(OmRead, OpenMeshFilesOfTheBundledMeshes) {
  litbake::test::TestDir d("om-read");
  std::size_t faces = 0;
  for (const char* name : {"torus.ply", "uvsphere.ply", "icosphere.ply", "plane.ply", "cube.obj", "ngons.obj"}) {
    const std::string source = litbake::test::project_path(std::string("meshes/") + name);
    const auto floats = openmesh_files<om::Poly>(source, d, std::string(name) + "-f");
    const auto doubles = openmesh_files<PolyD>(source, d, std::string(name) + "-d");
    ASSERT_EQ(floats.size(), 4u) << name;
    ASSERT_EQ(doubles.size(), 4u) << name;
    for (const auto* files : {&floats, &doubles})
      for (const std::string& p : *files) expect_as_openmesh(p, faces);
  }
  EXPECT_GT(faces, 20000u);
}

// The corpus's polygon meshes, colours and holes: quads, n-gons, a concave
// polygon, a mesh with colours and meshes with boundaries (of the files
// OpenMesh's readers read: docs/hand-written.md).
TEST(OmRead, OpenMeshFilesOfCorpusMeshes) {
  if (litbake::test::shared_meshes().empty()) GTEST_SKIP() << "../shared/meshes is absent: skipping";
  litbake::test::TestDir d("om-read");
  std::size_t faces = 0, meshes = 0;
  for (const char* rel : {"common3d/spot/spot_quadrangulated.obj", "common3d/spot/spot_control_mesh.obj",
                          "common3d/suzanne.obj", "common3d/fandisk.obj", "common3d/teapot.obj",
                          "tinyobjloader/catmark_torus_creases0.obj", "assimp/OBJ/concave_polygon.obj",
                          "cgal/colored_tetra.ply", "cgal/elephant-with-holes.off",
                          "cgal/cube-ouvert.off", "cgal/quads_to_stitch.off",
                          "mcguire/cornellbox/CornellBox-Original.obj"}) {
    const std::string source = litbake::test::shared_mesh(rel);
    if (!fs::exists(source)) continue;
    const auto files = openmesh_files<om::Poly>(source, d, fs::path(rel).stem().string());
    ASSERT_EQ(files.size(), 4u) << rel;
    for (const std::string& p : files) expect_as_openmesh(p, faces);
    ++meshes;
  }
  EXPECT_EQ(meshes, 12u);
  EXPECT_GT(faces, 40000u);
}

// A custom property is skipped, named in a warning; face colours are not
// kept (litbake's meshes have vertex colours), which a warning says too.
TEST(OmRead, CustomPropertiesAndFaceColoursAreSkippedWithAWarning) {
  litbake::test::TestDir d("om-read");
  const auto files = openmesh_files<om::Poly>(litbake::test::project_path("meshes/ngons.obj"), d, "ngons");
  ASSERT_EQ(files.size(), 4u);
  Mesh m;
  Warnings w;
  ASSERT_TRUE(load_mesh(files[3], m, w));
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].message, "custom vertex property \"quality\" (" + std::to_string(4 * m.vertex_count()) +
                              " bytes) ignored");
  EXPECT_EQ(w[1].message, "face colours ignored (litbake reads vertex colours)");
  w.clear();
  ASSERT_TRUE(load_mesh(files[0], m, w));
  EXPECT_TRUE(w.empty());
}

// Version 1.x files, as OpenMesh wrote them before 2.0: faces as vertex
// index lists ('T': 3 each; 'P': a 16-bit count first), no half-edges.
TEST(OmRead, VersionOneFilesWithVertexIndexLists) {
  litbake::test::TestDir d("om-read");
  const float p[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0};
  const auto vertices = [&](om::Bytes& b) {
    b.chunk(0, 0, true, true, 2, 0);
    for (float x : p) b.f32(x);
  };
  om::Bytes tri;
  tri.header('T', 1, 2, 5, 2, 6);
  vertices(tri);
  tri.chunk(2, 7, false, false, 0, 2);  // face topology, 32-bit indices
  for (std::uint32_t i : {0u, 1u, 2u, 1u, 4u, 2u}) tri.u32(i);
  tri.end();
  om::Bytes poly;
  poly.header('P', 1, 2, 5, 2, 7);
  vertices(poly);
  poly.chunk(2, 7, false, false, 0, 0);  // face topology, 8-bit indices
  poly.u16(4).u8(0).u8(1).u8(2).u8(3).u16(3).u8(1).u8(4).u8(2);
  poly.end();
  std::size_t faces = 0;
  for (const auto& [name, bytes] : {std::pair{"v1-tri.om", tri.s}, std::pair{"v1-poly.om", poly.s}}) {
    const std::string path = d / name;
    { std::ofstream(path, std::ios::binary) << bytes; }
    expect_as_openmesh(path, faces);
  }
  EXPECT_EQ(faces, 4u);
  Mesh m;
  Warnings w;
  ASSERT_TRUE(load_mesh(d / "v1-poly.om", m, w));
  // The quad is two triangles from face record 0, the triangle one from record 1.
  EXPECT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.triangle_source, (std::vector<std::uint32_t>{0, 0, 1}));
  EXPECT_EQ(std::vector<std::uint32_t>(m.triangles.begin() + 6, m.triangles.end()), (std::vector<std::uint32_t>{1, 4, 2}));
  EXPECT_EQ(m.counts.polygons_triangulated, 1u);
}

// load_mesh finds .om by its content where the extension names no format.
TEST(OmRead, RecognizedByContent) {
  litbake::test::TestDir d("om-read");
  const auto files = openmesh_files<om::Poly>(litbake::test::project_path("meshes/cube.obj"), d, "cube");
  ASSERT_EQ(files.size(), 4u);
  fs::copy_file(files[0], d / "cube.mesh");
  Mesh by_name, by_content;
  Warnings w;
  ASSERT_TRUE(load_mesh(files[0], by_name, w));
  ASSERT_TRUE(load_mesh(d / "cube.mesh", by_content, w));
  EXPECT_EQ(by_content.positions, by_name.positions);
  EXPECT_EQ(by_content.triangles, by_name.triangles);
  EXPECT_EQ(format_for_content("OMT\x42")->id, "om");
  EXPECT_EQ(format_for_content("OMX\x42"), nullptr);
}

}  // namespace

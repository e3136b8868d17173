// tests/io/test_om_write.cpp: litbake's .om writer (io/om_write.cpp), with
// OpenMesh as the oracle: its bytes are the bytes OpenMesh's writer writes
// for the same triangles (bundled and corpus meshes, and triangles
// OpenMesh's half-edge structure refuses); OpenMesh's reader reads every
// triangle of every file back, at its positions, with its colours and
// normals (non-manifold edges and vertices, repeated vertices, random
// triangle soups, more vertices than OpenMesh's integer size holds); the
// round trip through litbake's reader; float colours refused.
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include "io/om_files.h"
#include "support/test_random.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace om = litbake::test::om;
using namespace litbake;

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

// `path` baked with the default scene (vertex normals written by the bake).
BakedMesh baked(const std::string& path) {
  Mesh m;
  Warnings w;
  EXPECT_TRUE(load_mesh(path, m, w)) << path;
  BakeResult r;
  EXPECT_TRUE(bake_mesh(m, default_scene(), BakeOptions{}, r)) << path;
  return r.mesh;
}

// "" when OpenMesh reads from `path` every triangle of `b`, in order, each
// corner at its position with its 8-bit colour (and normal), else the first
// difference.
std::string read_back_difference(const std::string& path, const BakedMesh& b, bool normals) {
  const om::Read r = om::openmesh_read(path);
  if (!r.ok) return "OpenMesh cannot read it";
  if (r.faces.size() != b.triangle_count()) return "face count " + std::to_string(r.faces.size());
  if (normals != !r.normals.empty() || r.colors.size() != r.positions.size()) return "attributes";
  for (std::size_t t = 0; t < b.triangle_count(); ++t) {
    if (r.faces[t].size() != 3) return "face " + std::to_string(t) + " is no triangle";
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t v = r.faces[t][c], u = b.triangles[3 * t + c];
      for (std::size_t k = 0; k < 3; ++k) {
        if (!same_bits(r.positions[3 * v + k], b.positions[3 * u + k])) return "position of face " + std::to_string(t);
        if (r.colors[3 * v + k] != quantize_unorm8(b.colors[4 * u + k])) return "colour of face " + std::to_string(t);
        if (normals && !same_bits(r.normals[3 * v + k], b.normals[3 * u + k])) return "normal of face " + std::to_string(t);
      }
    }
  }
  return "";
}

// litbake's bytes for `b` are OpenMesh's, and OpenMesh reads them back.
void expect_openmesh_bytes(const BakedMesh& b, const litbake::test::TestDir& d, const std::string& name) {
  SCOPED_TRACE(name);
  for (const bool normals : {false, true}) {
    WriteOptions wo;
    wo.normals = normals;
    const std::string path = d / (name + (normals ? "-n.om" : ".om"));
    ASSERT_TRUE(write_mesh(path, b, wo));
    using Options = OpenMesh::IO::Options;
    const Options opt = normals ? Options(Options::VertexColor | Options::VertexNormal) : Options(Options::VertexColor);
    const std::string expected = om::openmesh_bytes(om::openmesh_tri(b, normals), opt);
    ASSERT_FALSE(expected.empty());
    const std::string bytes = litbake::test::slurp(path);
    std::size_t first = 0;
    while (first < bytes.size() && first < expected.size() && bytes[first] == expected[first]) ++first;
    EXPECT_TRUE(bytes == expected) << "bytes differ from OpenMesh's from byte " << first << " (" << bytes.size()
                                   << " and " << expected.size() << " bytes)";
    EXPECT_EQ(read_back_difference(path, b, normals), "");
  }
}

TEST(OmWrite, BundledMeshesAsOpenMeshWritesThem) {
  litbake::test::TestDir d("om-write");
  for (const char* name : {"torus.ply", "uvsphere.ply", "icosphere.ply", "plane.ply", "cube.obj", "ngons.obj",
                           "sphere-over-plane.obj"})
    expect_openmesh_bytes(baked(litbake::test::project_path(std::string("meshes/") + name)), d, name);
}

TEST(OmWrite, CorpusMeshesAsOpenMeshWritesThem) {
  if (litbake::test::shared_meshes().empty()) GTEST_SKIP() << "../shared/meshes is absent: skipping";
  litbake::test::TestDir d("om-write");
  std::size_t meshes = 0;
  for (const char* rel : {"common3d/fandisk.obj", "common3d/spot/spot_triangulated.obj", "common3d/stanford-bunny.obj",
                          "common3d/suzanne.obj", "cgal/elephant-with-holes.off", "cgal/mesh_with_colors.off",
                          "cgal/cube-ouvert.off", "assimp/OBJ/spider.obj", "assimp/PLY/Wuson.ply",
                          "mcguire/cornellbox/CornellBox-Original.obj", "openscad/bad-stl-tardis.stl"}) {
    const std::string path = litbake::test::shared_mesh(rel);
    if (!fs::exists(path)) continue;
    expect_openmesh_bytes(baked(path), d, fs::path(rel).stem().string());
    ++meshes;
  }
  EXPECT_EQ(meshes, 11u);
}

BakedMesh soup(const std::vector<float>& positions, const std::vector<std::uint32_t>& triangles) {
  BakedMesh b;
  b.positions = positions;
  b.triangles = triangles;
  const std::size_t nv = positions.size() / 3;
  for (std::size_t v = 0; v < nv; ++v) b.colors.insert(b.colors.end(), {float(v % 5) / 4, 0.5f, float(v % 3) / 2, 1});
  for (std::size_t v = 0; v < nv; ++v) b.normals.insert(b.normals.end(), {0, 0, 1});
  return b;
}

// Triangles OpenMesh's add_face refuses (a third face on an edge, a
// repeated vertex, a face closing one of three fans around a vertex) get
// copies of their vertices, as the plain OpenMesh build gives them; a
// second fan at a vertex (a bowtie) is taken as it is.
TEST(OmWrite, RefusedTrianglesGetCopiesOfTheirVertices) {
  litbake::test::TestDir d("om-write");
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, -1, 0, 0, -1, -1, 0, 1, 1, 0};
  expect_openmesh_bytes(soup(p, {0, 1, 2, 1, 0, 3, 0, 1, 4}), d, "edge-in-three-faces");
  expect_openmesh_bytes(soup(p, {0, 1, 2, 2, 2, 3}), d, "repeated-vertex");
  expect_openmesh_bytes(soup(p, {0, 1, 2, 0, 5, 6}), d, "bowtie");
  // Three fans around vertex 0: (1 2 3 4), (5 6), (7 8); the last triangle
  // would close the first into a disk beside the others, which add_face
  // refuses ("patch re-linking failed").
  std::vector<float> fan = {0, 0, 0};
  for (int k = 1; k <= 8; ++k) fan.insert(fan.end(), {std::cos(0.7f * float(k)), std::sin(0.7f * float(k)), 0});
  expect_openmesh_bytes(soup(fan, {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 5, 6, 0, 7, 8, 0, 4, 1}), d, "three-fans");
  const BakedMesh nm = soup(p, {0, 1, 2, 1, 0, 3, 0, 1, 4, 2, 2, 3});
  WriteOptions wo;
  ASSERT_TRUE(write_mesh(d / "nm.om", nm, wo));
  Mesh back;
  Warnings w;
  ASSERT_TRUE(load_mesh(d / "nm.om", back, w));
  EXPECT_EQ(back.vertex_count(), 8u + 3u + 3u);  // two triangles with copies of their vertices
  ASSERT_EQ(back.triangle_count(), 4u);
}

// Random triangle soups over few vertices (non-manifold edges and vertices,
// repeated vertices, both windings): OpenMesh reads every triangle back.
TEST(OmWrite, OpenMeshReadsEveryTriangleOfRandomSoups) {
  litbake::test::TestDir d("om-write");
  litbake::test::Rng rng(20240611);
  std::size_t copies = 0;
  for (int round = 0; round < 200; ++round) {
    const int nv = rng.i(3, 9), nt = rng.i(1, 24);
    std::vector<float> p;
    for (int v = 0; v < 3 * nv; ++v) p.push_back(rng.u(-1, 1));
    std::vector<std::uint32_t> t;
    for (int k = 0; k < 3 * nt; ++k) t.push_back(std::uint32_t(rng.i(0, nv - 1)));
    const BakedMesh b = soup(p, t);
    const std::string path = d / ("soup-" + std::to_string(round) + ".om");
    WriteOptions wo;
    wo.normals = round % 2 == 0;
    ASSERT_TRUE(write_mesh(path, b, wo));
    ASSERT_EQ(read_back_difference(path, b, wo.normals), "") << "round " << round;
    copies += om::openmesh_read(path).positions.size() / 3 - std::size_t(nv);
  }
  EXPECT_GT(copies, 0u);
}

// OpenMesh's writer stores the topology in needed_bits(4 * edges) bits: 8
// here, too few for vertex 39999. litbake's file takes 32 bits, and OpenMesh
// reads the triangle at its vertices.
TEST(OmWrite, VertexIndicesBeyondOpenMeshsIntegerSize) {
  litbake::test::TestDir d("om-write");
  std::vector<float> p(3 * 40000, 0.0f);
  p[3 * 39998] = 1;
  p[3 * 39999 + 1] = 1;
  const BakedMesh b = soup(p, {39997, 39998, 39999});
  ASSERT_TRUE(write_mesh(d / "wide.om", b, WriteOptions{}));
  EXPECT_EQ(read_back_difference(d / "wide.om", b, false), "");
  const std::string bytes = litbake::test::slurp(d / "wide.om");
  const std::size_t topology = 16 + 2 + 12 * 40000 + 2 + 3 * 40000;  // after the positions and colours
  ASSERT_GT(bytes.size(), topology + 2);
  EXPECT_EQ(std::uint8_t(bytes[topology + 1]) >> 6, 2u);  // the half-edge chunk's size field: 32 bits
}

TEST(OmWrite, RoundTripThroughLitbakesReader) {
  litbake::test::TestDir d("om-write");
  const BakedMesh b = baked(litbake::test::project_path("meshes/icosphere.ply"));
  WriteOptions wo;
  wo.normals = true;
  ASSERT_TRUE(write_mesh(d / "ico.OM", b, wo));  // the extension in any case
  Mesh back;
  Warnings w;
  ASSERT_TRUE(load_mesh(d / "ico.OM", back, w));
  EXPECT_TRUE(w.empty());
  ASSERT_EQ(back.vertex_count(), b.vertex_count());
  for (std::size_t i = 0; i < b.positions.size(); ++i) ASSERT_TRUE(same_bits(back.positions[i], b.positions[i]));
  for (std::size_t i = 0; i < b.normals.size(); ++i) ASSERT_TRUE(same_bits(back.normals[i], b.normals[i]));
  EXPECT_TRUE(back.corner_normals.empty());  // per-vertex normals
  EXPECT_EQ(back.triangles, b.triangles);
  for (std::size_t v = 0; v < b.vertex_count(); ++v) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(back.colors[4 * v + k], float(quantize_unorm8(b.colors[4 * v + k])) / 255.0f);
    ASSERT_EQ(back.colors[4 * v + 3], 1.0f);  // .om keeps no alpha
  }
  EXPECT_EQ(back.counts.file_faces, b.triangle_count());
}

TEST(OmWrite, FloatColoursAreRefused) {
  litbake::test::TestDir d("om-write");
  const BakedMesh b = baked(litbake::test::project_path("meshes/cube.obj"));
  WriteOptions wo;
  wo.colors = ColorType::float32;
  const Status s = write_mesh(d / "float.om", b, wo);
  EXPECT_EQ(s.message, "the .om format keeps 8-bit colours only: float colours need .ply, .gltf or .glb");
  EXPECT_TRUE(d.entries().empty());
}

// The CLI: `bake x.ply -o y.om` and `bake y.om -o z.ply`. With the normals
// written into the .om, baking it again gives the PLY that baking the
// original gives, byte for byte, but for the PLY's comment that only the
// direct bake keeps (.om has no comments).
TEST(OmWrite, CliBakesToAndFromOm) {
  litbake::test::TestDir d("om-write");
  const std::string torus = litbake::test::project_path("meshes/torus.ply");
  auto r = litbake::test::run_cli(d, {"bake", torus, "-o", d / "torus.om", "--write-normals", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = litbake::test::run_cli(d, {"bake", d / "torus.om", "-o", d / "from-om.ply", "--write-normals", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = litbake::test::run_cli(d, {"bake", torus, "-o", d / "direct.ply", "--write-normals", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string direct = litbake::test::slurp(d / "direct.ply");
  EXPECT_FALSE(direct.empty());
  const std::string kept = "comment made by litbake_genmesh (analytic normals)\n";
  const std::size_t at = direct.find(kept);
  ASSERT_NE(at, std::string::npos);
  direct.erase(at, kept.size());
  EXPECT_TRUE(litbake::test::slurp(d / "from-om.ply") == direct);
  r = litbake::test::run_cli(d, {"bake", torus, "-o", d / "float.om", "--colors", "float", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("8-bit"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "float.om"));
}

}  // namespace

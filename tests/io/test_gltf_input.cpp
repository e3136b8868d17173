// glTF 2.0 as an input (load_mesh on .gltf/.glb): what is read, against
// values worked out by hand from the glTF 2.0 spec: litbake's own output
// read back, node transforms (TRS and matrix, composed down a tree,
// instancing, mirroring, normals by the inverse transpose), strips and fans,
// points and lines, sparse accessors, KHR_mesh_quantization, COLOR_0 types,
// materials, scene selection, the counts; Debian's assimp glTF2 test models
// with every triangle counted independently from their JSON; and the CLI.
#include <gtest/gtest.h>
#include <litbake/bake.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "io/gltf_files.h"
#include "support/test_support.h"

namespace {

using litbake::Mesh;
using litbake::Status;
using litbake::Warnings;
using namespace litbake::test::gltf;
namespace fs = std::filesystem;

// IEC 61966-2-1's inverse EOTF (linear -> display), written out here.
double display(double l) { return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; }

Mesh load_ok(const std::string& path, Warnings* warnings = nullptr, const litbake::LoadLimits& limits = {}) {
  Mesh m;
  Warnings w;
  const Status s = litbake::load_mesh(path, m, w, limits);
  EXPECT_TRUE(s.ok) << path << ": " << s.message;
  EXPECT_TRUE(litbake::validate_mesh(m).ok);
  EXPECT_EQ(m.triangle_source.size(), m.triangle_count());
  if (warnings) *warnings = w;
  return m;
}

// The builder's file, buffer 0 from its bytes (a data URI or the BIN chunk).
Mesh load_builder(Builder& b, const TempDir& d, bool glb = false, Warnings* warnings = nullptr) {
  if (!b.bin.empty()) b.j.erase("buffers");
  const std::string path = d.file(glb ? "x.glb" : "x.gltf");
  write_file(path, glb ? b.glb_bytes() : b.gltf_text());
  return load_ok(path, warnings);
}

void expect_vertex(const Mesh& m, std::size_t v, double x, double y, double z) {
  ASSERT_LT(v, m.vertex_count());
  EXPECT_NEAR(m.positions[3 * v], x, 1e-6) << "vertex " << v;
  EXPECT_NEAR(m.positions[3 * v + 1], y, 1e-6) << "vertex " << v;
  EXPECT_NEAR(m.positions[3 * v + 2], z, 1e-6) << "vertex " << v;
}

std::vector<std::uint32_t> range(std::uint32_t n) {
  std::vector<std::uint32_t> r(n);
  for (std::uint32_t i = 0; i < n; ++i) r[i] = i;
  return r;
}

// ---------------------------------------------------------------------------
// litbake's own output, read back.

litbake::BakedMesh baked_torus() {
  litbake::Scene scene;
  EXPECT_TRUE(litbake::load_scene(litbake::test::project_path("scenes/shiny.json"), scene));
  Mesh mesh;
  Warnings w;
  EXPECT_TRUE(litbake::load_mesh(litbake::test::project_path("meshes/torus.ply"), mesh, w));
  litbake::BakeResult r;
  EXPECT_TRUE(litbake::bake_mesh(mesh, scene, {}, r));
  return r.mesh;
}

class GltfInputRoundTrip : public ::testing::TestWithParam<std::tuple<bool, litbake::ColorType>> {};

TEST_P(GltfInputRoundTrip, BakedTorusReadsBack) {
  const auto [binary, ctype] = GetParam();
  TempDir d;
  const litbake::BakedMesh baked = baked_torus();
  ASSERT_EQ(baked.triangle_count(), 2304u);
  litbake::WriteOptions opt;
  opt.colors = ctype;
  const std::string path = d.file(binary ? "t.glb" : "t.gltf");
  ASSERT_TRUE(litbake::write_gltf(path, baked, opt, binary));
  const Mesh m = load_ok(path);
  EXPECT_EQ(m.positions, baked.positions);
  EXPECT_EQ(m.triangles, baked.triangles);
  EXPECT_EQ(m.triangle_source, range(2304));
  EXPECT_EQ(m.counts.file_faces, 2304u);
  EXPECT_EQ(m.counts.file_vertices, 1152u);
  EXPECT_EQ(m.counts.repeated_index_faces, 0u);
  EXPECT_EQ(m.counts.skipped_elements, 0u);
  EXPECT_FALSE(m.has_normals());
  ASSERT_TRUE(m.has_colors());
  // Display values back: 8-bit linear colours lose up to 6 steps in the
  // darkest values (gltf.h), floats nothing.
  for (std::size_t i = 0; i < m.vertex_count(); ++i)
    for (std::size_t k = 0; k < 4; ++k) {
      const float want = baked.colors[4 * i + k], got = m.colors[4 * i + k];
      if (ctype == litbake::ColorType::float32) {
        ASSERT_NEAR(got, want, 2e-6) << i << " " << k;
      } else {
        ASSERT_LE(std::abs(int(litbake::quantize_unorm8(got)) - int(litbake::quantize_unorm8(want))),
                  litbake::gltf_unorm8_roundtrip_error())
            << i << " " << k;
      }
    }
  // The unlit white material litbake writes, as an OpenGL material.
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.materials[0].name, "litbake_baked_unlit");
  EXPECT_EQ(m.materials[0].material.diffuse, glm::vec4(1.0f));
  EXPECT_EQ(m.materials[0].material.ambient, glm::vec4(1.0f));
  EXPECT_EQ(m.materials[0].material.specular, glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(m.triangle_material, std::vector<std::int32_t>(2304, 0));
}

INSTANTIATE_TEST_SUITE_P(Formats, GltfInputRoundTrip,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(litbake::ColorType::uchar, litbake::ColorType::float32)));

TEST(GltfInput, WrittenNormalsReadBack) {
  TempDir d;
  const litbake::BakedMesh baked = [] {
    litbake::Scene scene = litbake::default_scene();
    Mesh mesh;
    Warnings w;
    EXPECT_TRUE(litbake::load_mesh(litbake::test::project_path("meshes/torus.ply"), mesh, w));
    litbake::BakeOptions o;
    o.write.normals = true;
    litbake::BakeResult r;
    EXPECT_TRUE(litbake::bake_mesh(mesh, scene, o, r));
    return r.mesh;
  }();
  ASSERT_EQ(baked.normals.size(), baked.positions.size());
  litbake::WriteOptions opt;
  opt.normals = true;
  ASSERT_TRUE(litbake::write_gltf(d.file("n.glb"), baked, opt, true));
  const Mesh m = load_ok(d.file("n.glb"));
  ASSERT_EQ(m.normals.size(), baked.normals.size());
  EXPECT_TRUE(m.corner_normals.empty());  // every vertex has one: per vertex
  EXPECT_EQ(m.counts.invalid_normals, 0u);
  for (std::size_t i = 0; i < baked.normals.size(); i += 3) {
    const glm::vec3 n(baked.normals[i], baked.normals[i + 1], baked.normals[i + 2]);
    const glm::vec3 want = glm::normalize(n);
    EXPECT_NEAR(m.normals[i], want.x, 1e-6);
    EXPECT_NEAR(m.normals[i + 1], want.y, 1e-6);
    EXPECT_NEAR(m.normals[i + 2], want.z, 1e-6);
  }
}

// ---------------------------------------------------------------------------
// Transforms.

// node 0: T(10,0,0) R(90 deg about z), children 1 and 2; node 1: T(0,0,1)
// S(2); node 2: a matrix translating by (0,0,5); both place mesh 0, the
// triangle (0,0,0) (1,0,0) (0,1,0) with normals (0,0,1).
TEST(GltfInput, TwoNodeTransformTree) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.indices16({0, 1, 2});
  b.data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3", 3);
  b.mesh(json{{"attributes", {{"POSITION", 0}, {"NORMAL", 2}}}, {"indices", 1}});
  const double h = std::sqrt(0.5);
  b.node(json{{"translation", {10, 0, 0}}, {"rotation", {0, 0, h, h}}, {"children", {1, 2}}});
  b.node(json{{"translation", {0, 0, 1}}, {"scale", {2, 2, 2}}, {"mesh", 0}});
  b.node(json{{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"mesh", 0}});
  b.scene({0});
  for (bool glb : {false, true}) {
    SCOPED_TRACE(glb ? "glb" : "gltf");
    const Mesh m = load_builder(b, d, glb);
    ASSERT_EQ(m.vertex_count(), 6u);
    // T(10,0,0) R S(2) T(0,0,1): (x, y, z) -> (10 - 2y, 2x, 1).
    expect_vertex(m, 0, 10, 0, 1);
    expect_vertex(m, 1, 10, 2, 1);
    expect_vertex(m, 2, 8, 0, 1);
    // T(10,0,0) R T(0,0,5): (x, y, z) -> (10 - y, x, 5).
    expect_vertex(m, 3, 10, 0, 5);
    expect_vertex(m, 4, 10, 1, 5);
    expect_vertex(m, 5, 9, 0, 5);
    EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_EQ(m.counts.file_faces, 2u);
    EXPECT_EQ(m.counts.file_vertices, 6u);
    ASSERT_EQ(m.normals.size(), 18u);
    EXPECT_TRUE(m.corner_normals.empty());
    for (std::size_t v = 0; v < 6; ++v) {
      EXPECT_NEAR(m.normals[3 * v], 0, 1e-7);
      EXPECT_NEAR(m.normals[3 * v + 1], 0, 1e-7);
      EXPECT_NEAR(m.normals[3 * v + 2], 1, 1e-7);
    }
  }
}

// Geometric normal of triangle t (counter-clockwise = front).
glm::dvec3 face_normal(const Mesh& m, std::size_t t) {
  auto p = [&](std::size_t c) {
    const std::uint32_t v = m.triangles[3 * t + c];
    return glm::dvec3(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
  };
  return glm::cross(p(1) - p(0), p(2) - p(0));
}

TEST(GltfInput, MirroringTransformKeepsFrontFaces) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.indices16({0, 1, 2});
  b.data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3", 3);
  b.mesh(json{{"attributes", {{"POSITION", 0}, {"NORMAL", 2}}}, {"indices", 1}});
  b.node(json{{"scale", {-1, 1, 1}}, {"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  expect_vertex(m, 0, 0, 0, 0);
  expect_vertex(m, 1, -1, 0, 0);
  expect_vertex(m, 2, 0, 1, 0);
  // Reversed: (0, 2, 1), whose front faces +z like the untransformed
  // triangle's and like the normal, transformed by diag(-1, 1, 1)^-T.
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 2, 1}));
  EXPECT_GT(face_normal(m, 0).z, 0.0);
  for (std::size_t v = 0; v < 3; ++v)
    EXPECT_EQ(glm::vec3(m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]), glm::vec3(0, 0, 1));
  // A mirror in a matrix, composed with a parent's mirror: two mirrors keep
  // the winding.
  Builder c = b;
  c.j["nodes"] = json::array({json{{"scale", {1, 1, -1}}, {"children", {1}}},
                              json{{"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}, {"mesh", 0}}});
  const Mesh m2 = load_builder(c, d);
  EXPECT_EQ(m2.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
  expect_vertex(m2, 1, -1, 0, 0);
  EXPECT_NEAR(m2.normals[2], -1.0, 1e-7);  // diag(-1, 1, -1)^-T (0, 0, 1) = (0, 0, -1)
  EXPECT_LT(face_normal(m2, 0).z, 0.0);
}

// Scale (2, 1, 1): normal (1, 1, 0)/sqrt 2 goes by diag(1/2, 1, 1) to
// (1, 2, 0)/sqrt 5; a scale of 0 makes the normal unusable (counted).
TEST(GltfInput, NormalsByTheInverseTranspose) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const float s = float(std::sqrt(0.5));
  b.data(std::vector<float>{s, s, 0, s, s, 0, s, s, 0}, kFloat, "VEC3", 3);
  b.mesh(json{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}});
  b.node(json{{"scale", {2, 1, 1}}, {"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  EXPECT_NEAR(m.normals[0], 1 / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(m.normals[1], 2 / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(m.normals[2], 0, 1e-7);
  EXPECT_EQ(m.counts.invalid_normals, 0u);
  b.j["nodes"][0]["scale"] = {1, 1, 0};  // flattens along z: (1,1,0) -> cofactor (0, 0, 0)
  const Mesh flat = load_builder(b, d);
  EXPECT_EQ(flat.counts.invalid_normals, 3u);
}

// ---------------------------------------------------------------------------
// Topology.

// glTF 2.0 spec, "Meshes", topology types: strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}),
// fan triangle i = (v_{i+1}, v_{i+2}, v_0).
TEST(GltfInput, StripsAndFans) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0});
  b.indices16({0, 1, 2, 3, 4});
  b.indices16({4, 3, 2, 1, 0});
  b.j["meshes"] = json::array({json{{"primitives",
                                     {json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 5}},
                                      json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 6}},
                                      json{{"attributes", {{"POSITION", 0}}}, {"mode", 6}},
                                      json{{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"mode", 5}}}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  EXPECT_EQ(m.vertex_count(), 5u);                                                  // one POSITION accessor: shared
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4,     // strip 0..4
                                                     1, 2, 0, 2, 3, 0, 3, 4, 0,     // fan 0..4
                                                     1, 2, 0, 2, 3, 0, 3, 4, 0,     // fan, no indices
                                                     4, 3, 2, 3, 1, 2, 2, 1, 0}));  // strip 4..0
  EXPECT_EQ(m.triangle_source, range(12));
  EXPECT_EQ(m.counts.file_faces, 12u);
  EXPECT_EQ(m.counts.polygons_triangulated, 0u);
}

TEST(GltfInput, PointsAndLinesAreCountedAsSkipped) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  b.indices16({0, 1, 2});
  json prims = json::array({json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}});
  for (int mode : {0, 1, 2, 3}) prims.push_back(json{{"attributes", {{"POSITION", 0}}}, {"mode", mode}});
  b.j["meshes"] = json::array({json{{"primitives", prims}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  Warnings w;
  const Mesh m = load_builder(b, d, false, &w);
  EXPECT_EQ(m.triangle_count(), 1u);
  // POINTS 4, LINES 4/2, LINE_LOOP 4, LINE_STRIP 4 - 1.
  EXPECT_EQ(m.counts.skipped_elements, 4u + 2u + 4u + 3u);
  EXPECT_EQ(m.counts.file_faces, 1u);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], "13 points/lines ignored (they have no area to light)");
}

// Triangles with a repeated index are kept and counted; non-indexed
// TRIANGLES take the vertices in order.
TEST(GltfInput, EveryTriangleKept) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0});
  b.indices16({0, 0, 1, 0, 1, 2, 2, 2, 2});
  b.j["meshes"] = json::array(
      {json{{"primitives",
             {json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}, json{{"attributes", {{"POSITION", 0}}}}}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d, true);
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 0, 1, 0, 1, 2, 2, 2, 2, 0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(m.counts.repeated_index_faces, 2u);
  EXPECT_EQ(m.counts.file_faces, 5u);
}

// External buffers: relative to the glTF file (not the working directory),
// percent-decoded ("%20" is a space, '+' itself), ".." out of the folder
// only with LoadLimits::read_outside_folder (refused by default:
// tests/io/test_side_files.cpp); a file longer than byteLength is read up to
// byteLength; two buffers may name one file.
TEST(GltfInput, ExternalBufferFiles) {
  TempDir d;
  Builder b = triangle();
  const std::string bytes = b.bin + std::string(2, '\0') + "trailing bytes beyond byteLength";
  fs::create_directories(d.path() / "scene" / "bin");
  write_file((d.path() / "scene" / "bin" / "my data.bin").string(), bytes);
  write_file((d.path() / "a+b.bin").string(), bytes);
  b.j["buffers"] =
      json::array({json{{"byteLength", 44}, {"uri", "bin/my%20data.bin"}},
                   json{{"byteLength", 44}, {"uri", "../a+b.bin"}}, json{{"byteLength", 44}, {"uri", "../a+b.bin"}}});
  // The triangle's indices from buffer 2.
  b.j["bufferViews"][1]["buffer"] = 2;
  write_file((d.path() / "scene" / "x.gltf").string(), b.gltf_text());
  litbake::LoadLimits outside;
  outside.read_outside_folder = true;
  const Mesh m = load_ok((d.path() / "scene" / "x.gltf").string(), nullptr, outside);
  ASSERT_EQ(m.triangle_count(), 1u);
  expect_vertex(m, 1, 1, 0, 0);
  expect_vertex(m, 2, 0, 1, 0);
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
}

// .gltf and .glb are told apart by content, not by the name.
TEST(GltfInput, ContainerFromContent) {
  TempDir d;
  Builder b = triangle();
  write_file(d.file("binary.gltf"), b.glb_bytes());
  EXPECT_EQ(load_ok(d.file("binary.gltf")).triangle_count(), 1u);
  Builder c = triangle();
  write_file(d.file("text.glb"), c.gltf_text());
  EXPECT_EQ(load_ok(d.file("text.glb")).triangle_count(), 1u);
  write_file(d.file("T.GLB"), b.glb_bytes());  // extensions in any case
  EXPECT_EQ(load_ok(d.file("T.GLB")).triangle_count(), 1u);
  EXPECT_EQ(litbake::format_for_path("a/b.GlTf")->id, "gltf");
  EXPECT_EQ(litbake::format_for_path("b.glb")->id, "glb");
}

// ---------------------------------------------------------------------------
// Accessors.

TEST(GltfInput, SparseAccessors) {
  TempDir d;
  Builder b = triangle();
  const std::size_t idx = b.bytes(std::vector<std::uint8_t>{1});
  const std::size_t val = b.bytes(std::vector<float>{5, 5, 5});
  const std::size_t iv = b.view(idx, 1), vv = b.view(val, 12);
  b.j["accessors"][0]["sparse"] = {{"count", 1},
                                   {"indices", {{"bufferView", iv}, {"componentType", kUnsignedByte}}},
                                   {"values", {{"bufferView", vv}}}};
  const Mesh m = load_builder(b, d);
  expect_vertex(m, 0, 0, 0, 0);
  expect_vertex(m, 1, 5, 5, 5);
  expect_vertex(m, 2, 0, 1, 0);
  // Without a bufferView: zeros, then the sparse values.
  b.j["accessors"][0].erase("bufferView");
  const Mesh z = load_builder(b, d);
  expect_vertex(z, 0, 0, 0, 0);
  expect_vertex(z, 1, 5, 5, 5);
  expect_vertex(z, 2, 0, 0, 0);
}

// KHR_mesh_quantization: integer positions, normalized or not; byteStride 8
// for 6-byte elements.
TEST(GltfInput, QuantizedPositions) {
  TempDir d;
  Builder b;
  b.j["extensionsUsed"] = {"KHR_mesh_quantization"};
  b.j["extensionsRequired"] = {"KHR_mesh_quantization"};
  const std::vector<std::int16_t> p{0, 0, 0, 0, 32767, 0, 0, 0, -32767, 0, 0, 0};
  b.accessor(b.view(b.bytes(p), 24, 8), kShort, 3, "VEC3", true);
  const std::vector<std::int8_t> q{0, 0, 0, 0, 5, 0, 0, 0, 0, -3, 0, 0};
  b.accessor(b.view(b.bytes(q), 12, 4), kByte, 3, "VEC3");
  b.j["meshes"] = json::array(
      {json{{"primitives", {json{{"attributes", {{"POSITION", 0}}}}, json{{"attributes", {{"POSITION", 1}}}}}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  expect_vertex(m, 0, 0, 0, 0);
  expect_vertex(m, 1, 1, 0, 0);  // 32767 / 32767
  expect_vertex(m, 2, -1, 0, 0);
  expect_vertex(m, 4, 5, 0, 0);
  expect_vertex(m, 5, 0, -3, 0);
}

// COLOR_0 in each allowed type, to display values; white where a primitive
// has none; baseColorFactor and emissiveFactor as OpenGL material terms.
TEST(GltfInput, ColoursAndMaterials) {
  TempDir d;
  Builder b;
  const std::size_t p = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::size_t c8 =
      b.data(std::vector<std::uint8_t>{255, 0, 0, 0, 128, 0, 0, 0, 51}, kUnsignedByte, "VEC3", 3, true);
  const std::size_t c16 = b.data(std::vector<std::uint16_t>{65535, 0, 32768, 13107, 0, 0, 0, 65535, 0, 0, 0, 0},
                                 kUnsignedShort, "VEC4", 4, true);
  const std::size_t cf = b.data(std::vector<float>{0.5f, 0.25f, 0, 1, 1, 1, 1, 0.5f, 2, -1, 0, 1}, kFloat, "VEC4", 4);
  b.j["meshes"] = json::array(
      {json{{"primitives",
             {json{{"attributes", {{"POSITION", p}, {"COLOR_0", c8}}}, {"material", 0}},
              json{{"attributes", {{"POSITION", p}, {"COLOR_0", c16}}}, {"material", 1}},
              json{{"attributes", {{"POSITION", p}, {"COLOR_0", cf}}}}, json{{"attributes", {{"POSITION", p}}}}}}}});
  b.j["materials"] = json::array({json{{"name", "red"},
                                       {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 0.5}}}},
                                       {"emissiveFactor", {0.1, 0, 0}}},
                                  json::object()});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  ASSERT_EQ(m.vertex_count(), 12u);  // four attribute sets over one POSITION
  auto colour = [&](std::size_t v) {
    return glm::dvec4(m.colors[4 * v], m.colors[4 * v + 1], m.colors[4 * v + 2], m.colors[4 * v + 3]);
  };
  auto expect_colour = [&](std::size_t v, double r, double g, double bl, double a) {
    const glm::dvec4 c = colour(v);
    EXPECT_NEAR(c.r, r, 1e-6) << v;
    EXPECT_NEAR(c.g, g, 1e-6) << v;
    EXPECT_NEAR(c.b, bl, 1e-6) << v;
    EXPECT_NEAR(c.a, a, 1e-6) << v;
  };
  expect_colour(0, 1, 0, 0, 1);
  expect_colour(1, 0, display(128 / 255.0), 0, 1);
  expect_colour(2, 0, 0, display(51 / 255.0), 1);
  expect_colour(3, 1, 0, display(32768 / 65535.0), 0.2);
  expect_colour(4, 0, 0, 0, 1);
  expect_colour(5, 0, 0, 0, 0);
  expect_colour(6, display(0.5), display(0.25), 0, 1);
  expect_colour(7, 1, 1, 1, 0.5);
  expect_colour(8, 1, 0, 0, 1);  // 2 and -1 clamped to [0, 1]
  for (std::size_t v = 9; v < 12; ++v) expect_colour(v, 1, 1, 1, 1);

  ASSERT_EQ(m.materials.size(), 2u);
  const litbake::Material& red = m.materials[0].material;
  EXPECT_EQ(m.materials[0].name, "red");
  EXPECT_NEAR(red.diffuse.r, display(0.5), 1e-6);
  EXPECT_NEAR(red.diffuse.g, display(0.25), 1e-6);
  EXPECT_NEAR(red.diffuse.b, 1.0, 1e-6);
  EXPECT_EQ(red.diffuse.a, 0.5f);
  EXPECT_EQ(red.ambient, red.diffuse);
  EXPECT_EQ(red.specular, glm::vec4(0, 0, 0, 0.5f));
  EXPECT_NEAR(red.emission.r, display(0.1), 1e-6);
  EXPECT_EQ(red.emission.a, 0.5f);
  // A material without factors: glTF's defaults, white and no emission.
  EXPECT_EQ(m.materials[1].material.diffuse, glm::vec4(1.0f));
  EXPECT_EQ(m.materials[1].material.emission, glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(m.triangle_material, (std::vector<std::int32_t>{0, 1, -1, -1}));
}

// Primitives sharing POSITION share vertices; with and without NORMAL in one
// mesh the file normals go per corner.
TEST(GltfInput, SharedVerticesAndMixedNormals) {
  TempDir d;
  Builder b;
  const std::size_t p = b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const std::size_t i0 = b.indices16({0, 1, 2}), i1 = b.indices16({0, 2, 3});
  const std::size_t n = b.data(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, kFloat, "VEC3", 3);
  b.j["meshes"] = json::array({json{{"primitives",
                                     {json{{"attributes", {{"POSITION", p}}}, {"indices", i0}},
                                      json{{"attributes", {{"POSITION", p}}}, {"indices", i1}},
                                      json{{"attributes", {{"POSITION", p}, {"NORMAL", n}}}, {"indices", i1}}}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const Mesh m = load_builder(b, d);
  EXPECT_EQ(m.vertex_count(), 8u);  // (POSITION) and (POSITION, NORMAL): two sets of 4
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 4, 6, 7}));
  ASSERT_EQ(m.normals.size(), 12u);
  const std::uint32_t none = litbake::kNoNormal;
  EXPECT_EQ(m.corner_normals, (std::vector<std::uint32_t>{none, none, none, none, none, none, 0, 2, 3}));
}

// ---------------------------------------------------------------------------
// Scenes.

TEST(GltfInput, WhichNodesAreRead) {
  TempDir d;
  Builder b = triangle();
  b.j["nodes"] = json::array({json{{"mesh", 0}}, json{{"mesh", 0}, {"translation", {0, 0, 1}}}, json{{"children", {3}}},
                              json{{"mesh", 0}, {"translation", {0, 0, 2}}}});
  auto zs = [](const Mesh& m) {
    std::vector<float> z;
    for (std::size_t v = 0; v < m.vertex_count(); v += 3) z.push_back(m.positions[3 * v + 2]);
    return z;
  };
  // The default scene only.
  b.j["scenes"] = json::array({json{{"nodes", {0}}}, json{{"nodes", {1}}}});
  b.j["scene"] = 1;
  EXPECT_EQ(zs(load_builder(b, d)), (std::vector<float>{1}));
  // No default: every scene's nodes, each once.
  b.j.erase("scene");
  b.j["scenes"] = json::array({json{{"nodes", {0, 1}}}, json{{"nodes", {1, 2}}}});
  EXPECT_EQ(zs(load_builder(b, d)), (std::vector<float>{0, 1, 2}));
  // No scenes: every node without a parent (node 3 once, under node 2).
  b.j.erase("scenes");
  EXPECT_EQ(zs(load_builder(b, d)), (std::vector<float>{0, 1, 2}));
  // A skinned mesh in its bind pose: its node's transform is ignored.
  b.j["nodes"] = json::array({json{{"mesh", 0}, {"skin", 0}, {"translation", {0, 0, 7}}}, json::object()});
  b.j["skins"] = json::array({json{{"joints", {1}}}});
  EXPECT_EQ(zs(load_builder(b, d)), (std::vector<float>{0}));
}

// ---------------------------------------------------------------------------
// Debian's assimp-testmodels: every glTF 2.0 file either loads with the
// triangles counted here from its JSON, or fails with its reason.

// The JSON of a .gltf, or of a .glb's JSON chunk.
json file_json(const std::string& path) {
  const std::string bytes = litbake::test::slurp(path);
  if (bytes.compare(0, 4, "glTF") == 0) {
    std::uint32_t n;
    std::memcpy(&n, bytes.data() + 12, 4);
    return json::parse(bytes.substr(20, n));
  }
  return json::parse(bytes);
}

// Triangles of every primitive placed by the default scene's nodes (or every
// scene's, or the parentless nodes'), from the JSON alone: indices (or
// POSITION) count / 3, or - 2 for strips and fans.
std::size_t count_triangles(const json& j) {
  std::vector<std::size_t> roots;
  const std::size_t nodes = j.contains("nodes") ? j["nodes"].size() : 0;
  std::vector<bool> seen(nodes, false);
  if (j.contains("scene")) {
    for (std::size_t r : j["scenes"][j["scene"].get<std::size_t>()]["nodes"]) roots.push_back(r);
  } else if (j.contains("scenes")) {
    for (const json& s : j["scenes"])
      if (s.contains("nodes"))
        for (std::size_t r : s["nodes"])
          if (!seen[r]) seen[r] = true, roots.push_back(r);
  } else {
    std::vector<bool> child(nodes, false);
    for (const json& n : j["nodes"])
      if (n.contains("children"))
        for (std::size_t c : n["children"]) child[c] = true;
    for (std::size_t i = 0; i < nodes; ++i)
      if (!child[i]) roots.push_back(i);
  }
  std::size_t total = 0;
  std::vector<std::size_t> stack(roots.rbegin(), roots.rend());
  while (!stack.empty()) {
    const json& n = j["nodes"][stack.back()];
    stack.pop_back();
    if (n.contains("mesh"))
      for (const json& p : j["meshes"][n["mesh"].get<std::size_t>()]["primitives"]) {
        const std::size_t count =
            p.contains("indices")
                ? j["accessors"][p["indices"].get<std::size_t>()]["count"].get<std::size_t>()
                : j["accessors"][p["attributes"]["POSITION"].get<std::size_t>()]["count"].get<std::size_t>();
        const int mode = p.value("mode", 4);
        total += mode == 4 ? count / 3 : (mode == 5 || mode == 6) && count >= 3 ? count - 2 : 0;
      }
    if (n.contains("children"))
      for (auto c = n["children"].rbegin(); c != n["children"].rend(); ++c) stack.push_back(c->get<std::size_t>());
  }
  return total;
}

TEST(GltfInput, AssimpGltf2Models) {
  const fs::path root = "/usr/share/assimp/models/glTF2";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent (Debian package assimp-testmodels)";
  // The files that must fail, and why (substrings of the message).
  const std::map<std::string, std::string> errors{
      {"BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf", "uses KHR_technique_webgl, which litbake does not read"},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "(accessors[2]): element 0 is not finite"},
      {"IncorrectVertexArrays/Cube.gltf",
       "bufferViews[2]: byteOffset 504 + byteLength 432 runs past buffers[0] (514 bytes)"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "element 0 is 65535, the primitive restart value"},
      {"IndexOutOfRange/IndexOutOfRange.gltf", "element 0 is 255, but POSITION has 24 vertices"},
      {"MissingBin/BoxTextured.gltf", "buffers[0].uri 'BoxTextured0.bin': No such file or directory"},
      {"RecursiveNodes/RecursiveNodes.gltf", "nodes[0] is its own ancestor"},
      {"SchemaFailures/sceneWrongType.gltf", "scene: \"hello\" is not an index into scenes"},
      {"TestNoRootNode/NoScene.gltf", "scene: 0 is not an index into scenes (0 in the file)"},
      {"TestNoRootNode/SceneWithoutNodes.gltf", "no faces to bake"},
      {"wrongTypes/badArray.gltf", "meshes[0].primitives: must be a non-empty array"},
      // The base colour texture's transform is read (KHR_texture_transform).
      {"wrongTypes/badExtension.gltf",
       "materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform: must be an object"},
      {"wrongTypes/badUint.gltf", "baseColorTexture.index: -1 is not an index into textures"},
      {"wrongTypes/badObject.gltf", "materials[0].pbrMetallicRoughness: must be an object"},
  };
  std::size_t loaded = 0, failed = 0, triangles = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    const std::string rel = fs::relative(e.path(), root).string();
    SCOPED_TRACE(rel);
    Mesh m;
    Warnings w;
    const Status s = litbake::load_mesh(e.path().string(), m, w);
    const auto it = errors.find(rel);
    // Files of points and lines only (glTF-Asset-Generator's modes 0-3) have
    // no faces to bake.
    const std::size_t want = it == errors.end() ? count_triangles(file_json(e.path().string())) : 0;
    if (it != errors.end() || want == 0) {
      const std::string reason = it != errors.end() ? it->second : "no faces to bake";
      EXPECT_FALSE(s.ok);
      EXPECT_NE(s.message.find(reason), std::string::npos) << s.message;
      EXPECT_EQ(s.message.find('\n'), std::string::npos);
      ++failed;
      continue;
    }
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.triangle_count(), want);
    EXPECT_EQ(m.counts.file_faces, m.triangle_count());
    EXPECT_GT(m.triangle_count(), 0u);
    triangles += m.triangle_count();
    ++loaded;
  }
  std::printf("[ glTF2 ] %zu files loaded (%zu triangles), %zu failed as expected\n", loaded, triangles, failed);
  EXPECT_GT(loaded, 20u);
}

// ---------------------------------------------------------------------------
// The CLI.

TEST(GltfInput, CliBakesAndInspectsGltf) {
  TempDir d;
  const std::string torus = litbake::test::project_path("meshes/torus.ply");
  auto run = [&](const std::vector<std::string>& args) {
    std::vector<std::string> argv{LITBAKE_CLI};
    argv.insert(argv.end(), args.begin(), args.end());
    return litbake::test::run_child(argv, d.file("stdout"), d.file("stderr"));
  };
  ASSERT_EQ(run({"bake", torus, "-o", d.file("t.glb"), "-q"}).exit_code, 0);
  ASSERT_EQ(run({"bake", torus, "-o", d.file("t.gltf"), "-q"}).exit_code, 0);
  const auto baked = run({"bake", d.file("t.glb"), "-o", d.file("out.ply"), "-q"});
  ASSERT_EQ(baked.exit_code, 0) << baked.err;
  EXPECT_NE(litbake::test::slurp(d.file("out.ply")).find("\nelement face 2304\n"), std::string::npos);
  const auto info = run({"info", d.file("t.gltf")});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("2304 triangles"), std::string::npos) << info.out;
  const auto json_info = run({"info", "--json", d.file("t.glb")});
  ASSERT_EQ(json_info.exit_code, 0) << json_info.err;
  EXPECT_NE(json_info.out.find("\"triangles\": 2304,"), std::string::npos) << json_info.out;
  // A bad file: one line, exit 1, no output left.
  Builder b = triangle();
  b.j["accessors"][0]["count"] = std::uint64_t(1) << 62;
  write_file(d.file("bad.gltf"), b.gltf_text());
  const auto bad = run({"bake", d.file("bad.gltf"), "-o", d.file("bad.ply"), "-q"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, "litbake: error: " + d.file("bad.gltf") +
                         ": accessors[0]: 4611686018427387904 elements of 12 bytes, 12 apart from byte 0, do not fit "
                         "bufferViews[0] (36 bytes)\n");
  EXPECT_FALSE(fs::exists(d.file("bad.ply")));
}

}  // namespace

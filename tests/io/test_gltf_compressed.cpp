// Compressed glTF in (io/gltf_decompress.cpp): KHR_draco_mesh_compression
// and EXT_meshopt_compression files from real tools read as their
// uncompressed originals (the same triangles, positions within the
// quantization the tool applied, bounds derived below), data made here with
// Draco's and meshoptimizer's encoders read back exactly, and hostile
// compressed data refused with its one-line message.
#include <gtest/gtest.h>
#include <litbake/gltf.h>
#include <litbake/mesh.h>

#include <draco/attributes/attribute_quantization_transform.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>
#include <meshoptimizer.h>
#include <tiny_gltf.h>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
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

const fs::path kModels = "/usr/share/assimp/models/glTF2";

std::string data_file(const std::string& name) { return litbake::test::project_path("tests/io/compressed/" + name); }

Mesh load_ok(const std::string& path) {
  Mesh m;
  Warnings w;
  const Status s = litbake::load_mesh(path, m, w);
  EXPECT_TRUE(s.ok) << path << ": " << s.message;
  return m;
}

std::string error_of(const std::string& path) {
  Mesh m;
  Warnings w;
  const Status s = litbake::load_mesh(path, m, w);
  EXPECT_FALSE(s.ok) << path;
  EXPECT_EQ(m.triangle_count(), 0u);
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  return s.message;
}

// ---- Matching triangles within a tolerance ----

using Tri = std::array<glm::vec3, 3>;

std::vector<Tri> triangles_of(const Mesh& m) {
  std::vector<Tri> out(m.triangle_count());
  for (std::size_t t = 0; t < out.size(); ++t)
    for (int c = 0; c < 3; ++c) out[t][c] = glm::make_vec3(&m.positions[3 * m.triangles[3 * t + c]]);
  return out;
}

bool close(const glm::vec3& a, const glm::vec3& b, float tol) {
  return std::abs(a.x - b.x) <= tol && std::abs(a.y - b.y) <= tol && std::abs(a.z - b.z) <= tol;
}

// Two corners that may share one quantized position (each moves by at
// most `tol`): Draco's encoder drops such a triangle, which has no area
// once quantized.
bool degenerate(const Tri& t, float tol) {
  return close(t[0], t[1], 2 * tol) || close(t[1], t[2], 2 * tol) || close(t[0], t[2], 2 * tol);
}

struct Matching {
  std::size_t b_unmatched = 0;
  std::vector<Tri> a_unmatched;
};

// Pairs each triangle of `b` with a distinct triangle of `a` whose corners,
// in the same cyclic order (the winding kept), all lie within `tol`;
// candidates are found through a grid of cells of 4 * tol over the centroids.
Matching match(const std::vector<Tri>& a, const std::vector<Tri>& b, float tol) {
  // A tolerance of 0 (lossless data) still needs cells of some size; a
  // cell index is clamped so that the neighbours' indices never overflow.
  const double cell = std::max(4.0 * double(tol), 1e-6);
  auto index = [&](float v) { return (long long)std::clamp(std::floor(double(v) / cell), -1e15, 1e15); };
  auto key = [&](const Tri& t) {
    const glm::vec3 c = (t[0] + t[1] + t[2]) / 3.0f;
    return std::array<long long, 3>{index(c.x), index(c.y), index(c.z)};
  };
  std::map<std::array<long long, 3>, std::vector<std::size_t>> grid;
  for (std::size_t i = 0; i < a.size(); ++i) grid[key(a[i])].push_back(i);
  std::vector<bool> used(a.size(), false);
  Matching r;
  for (const Tri& t : b) {
    const auto k = key(t);
    bool found = false;
    for (long long dx = -1; dx <= 1 && !found; ++dx)
      for (long long dy = -1; dy <= 1 && !found; ++dy)
        for (long long dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (std::size_t i : it->second) {
            if (used[i]) continue;
            for (int rot = 0; rot < 3 && !found; ++rot)
              found = close(a[i][0], t[rot], tol) && close(a[i][1], t[(rot + 1) % 3], tol) &&
                      close(a[i][2], t[(rot + 2) % 3], tol);
            if (found) {
              used[i] = true;
              break;
            }
          }
        }
    if (!found) ++r.b_unmatched;
  }
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!used[i]) r.a_unmatched.push_back(a[i]);
  return r;
}

// ---- Files from gltfpack and glTF Transform (tests/io/compressed/README.md) ----

// BoxTextured spans [-0.5, 0.5]^3 (its POSITION min/max): both tools'
// default position quantization is 14 bits over the mesh's extent, so a
// coordinate moves by at most half a step, 1 / (2 * 16383), plus float
// rounding of the dequantized value.
constexpr float kBoxTolerance = 0.5f / 16383.0f + 1e-6f;

TEST(GltfCompressed, BoxTexturedFromGltfpackAndGltfTransform) {
  const Mesh original = load_ok((kModels / "BoxTextured-glTF-Binary/BoxTextured.glb").string());
  ASSERT_EQ(original.triangle_count(), 12u);
  for (const char* name : {"box-c.glb", "box-cc.glb", "box-meshopt-gt.glb", "box-draco-edgebreaker.glb",
                           "box-draco-sequential.glb"}) {
    SCOPED_TRACE(name);
    const Mesh m = load_ok(data_file(name));
    EXPECT_EQ(m.vertex_count(), 24u);
    EXPECT_EQ(m.triangle_count(), 12u);
    const Matching r = match(triangles_of(original), triangles_of(m), kBoxTolerance);
    EXPECT_EQ(r.b_unmatched, 0u);
    EXPECT_TRUE(r.a_unmatched.empty());
    // The box's normals are the axes; 8-bit (octahedral or signed
    // normalized) normals are within two 8-bit steps of them.
    ASSERT_EQ(m.normals.size(), m.positions.size());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
      const glm::vec3 n = glm::make_vec3(&m.normals[3 * v]);
      const float largest = std::max({std::abs(n.x), std::abs(n.y), std::abs(n.z)});
      EXPECT_NEAR(largest, 1.0f, 2.0f / 127.0f) << v;
      EXPECT_NEAR(glm::length(n), 1.0f, 1e-5f) << v;
    }
  }
}

// gltfpack -cc -vpf: the EXPONENTIAL filter (AnimatedMorphCube's float
// positions and morph targets). Positions within 2^-13 of the largest
// extent (the exponential encoding keeps a 14-bit mantissa of the shared
// exponent) of the uncompressed original.
TEST(GltfCompressed, ExponentialFilterOfGltfpack) {
  {
    const char* name = "morph-cc.glb";
    const fs::path original_path = kModels / "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
    const Mesh original = load_ok(original_path.string());
    const Mesh m = load_ok(data_file(name));
    float extent = 0;
    for (int axis = 0; axis < 3; ++axis) {
      float lo = HUGE_VALF, hi = -HUGE_VALF;
      for (std::size_t v = 0; v < original.vertex_count(); ++v)
        lo = std::min(lo, original.positions[3 * v + axis]), hi = std::max(hi, original.positions[3 * v + axis]);
      extent = std::max(extent, hi - lo);
    }
    ASSERT_GT(extent, 0.0f);
    const Matching r = match(triangles_of(original), triangles_of(m), extent / 8192.0f);
    EXPECT_EQ(m.triangle_count(), original.triangle_count());
    EXPECT_EQ(r.b_unmatched, 0u);
    EXPECT_TRUE(r.a_unmatched.empty());
  }
}

// gltfpack -cc on simple_skin: the QUATERNION filter (the joints' rotation
// keys) decodes. gltfpack stores the skinned positions as 14-bit integers
// and moves their dequantization into the inverse bind matrices, which
// litbake, reading a skinned mesh in its bind pose without posing joints
// (docs/pipeline.md), does not apply: the positions read are those
// integers, every one of them in [0, 16383].
TEST(GltfCompressed, QuaternionFilterOfGltfpack) {
  const Mesh original = load_ok((kModels / "simple_skin/simple_skin.gltf").string());
  const Mesh m = load_ok(data_file("skin-cc.glb"));
  EXPECT_EQ(m.vertex_count(), original.vertex_count());
  EXPECT_EQ(m.triangle_count(), original.triangle_count());
  for (float x : m.positions) {
    EXPECT_EQ(x, std::round(x));
    EXPECT_GE(x, 0.0f);
    EXPECT_LE(x, 16383.0f);
  }
}

// ---- 2CylinderEngine: the Draco copy against the uncompressed .glb ----

// Each node's world transform (glTF 2.0 spec, "Transformations"), composed
// root to leaf in double, by tinygltf (an independent reader).
void world_transforms(const tinygltf::Model& m, int node, const glm::dmat4& parent, std::vector<glm::dmat4>& out) {
  const tinygltf::Node& n = m.nodes[std::size_t(node)];
  glm::dmat4 local(1.0);
  if (n.matrix.size() == 16) {
    local = glm::make_mat4(n.matrix.data());
  } else {
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (n.translation.size() == 3) t = glm::translate(glm::dmat4(1.0), glm::make_vec3(n.translation.data()));
    if (n.rotation.size() == 4)
      r = glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (n.scale.size() == 3) s = glm::scale(glm::dmat4(1.0), glm::make_vec3(n.scale.data()));
    local = t * r * s;
  }
  const glm::dmat4 world = parent * local;
  if (n.mesh >= 0) out.push_back(world);
  for (int c : n.children) world_transforms(m, c, world, out);
}

// The largest row sum of absolute values of the upper 3x3 (the infinity
// norm): a displacement of at most e per coordinate moves by at most norm * e.
double max_norm(const std::vector<glm::dmat4>& worlds) {
  double best = 0;
  for (const glm::dmat4& w : worlds)
    for (int row = 0; row < 3; ++row)
      best = std::max(best, std::abs(w[0][row]) + std::abs(w[1][row]) + std::abs(w[2][row]));
  return best;
}

bool no_images(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// The largest half quantization step of the POSITION attributes of the
// Draco file's primitives, read from each bitstream by Draco with the
// quantization left in place (AttributeQuantizationTransform: the step is
// range / (2^bits - 1)), plus float rounding of the dequantized value (a few
// ulps of its magnitude).
double draco_position_tolerance(const fs::path& gltf) {
  const json j = json::parse(litbake::test::slurp(gltf.string()));
  const std::string bin = litbake::test::slurp((gltf.parent_path() / j["buffers"][0]["uri"].get<std::string>()).string());
  double tol = 0;
  for (const json& mesh : j["meshes"])
    for (const json& p : mesh["primitives"]) {
      const json& ext = p["extensions"]["KHR_draco_mesh_compression"];
      const json& v = j["bufferViews"][ext["bufferView"].get<std::size_t>()];
      draco::DecoderBuffer buffer;
      buffer.Init(bin.data() + v.value("byteOffset", 0), v["byteLength"].get<std::size_t>());
      draco::Decoder decoder;
      decoder.SetSkipAttributeTransform(draco::GeometryAttribute::POSITION);
      auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
      EXPECT_TRUE(decoded.ok());
      if (!decoded.ok()) return 0;
      const auto* att = decoded.value()->GetAttributeByUniqueId(ext["attributes"]["POSITION"].get<std::uint32_t>());
      draco::AttributeQuantizationTransform q;
      EXPECT_TRUE(att && q.InitFromAttribute(*att));
      if (!att || !q.is_initialized()) return 0;
      double magnitude = q.range();
      for (int axis = 0; axis < 3; ++axis) magnitude = std::max(magnitude, std::abs(double(q.min_value(axis))) + q.range());
      const double step = q.range() / double((1u << q.quantization_bits()) - 1);
      tol = std::max(tol, step / 2 + magnitude * std::ldexp(1.0, -21));
    }
  return tol;
}

TEST(GltfCompressed, DracoEngineMatchesTheUncompressedGlb) {
  const fs::path glb = kModels / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  const fs::path draco = kModels / "draco/2CylinderEngine.gltf";
  if (!fs::exists(glb) || !fs::exists(draco)) GTEST_SKIP() << kModels << " is absent (Debian package assimp-testmodels)";
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&no_images, nullptr);
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, glb.string())) << err;
  std::vector<glm::dmat4> worlds;
  for (int root : model.scenes[std::size_t(std::max(model.defaultScene, 0))].nodes)
    world_transforms(model, root, glm::dmat4(1.0), worlds);
  const double local = draco_position_tolerance(draco);
  ASSERT_GT(local, 0.0);
  const Mesh a = load_ok(glb.string());
  const Mesh b = load_ok(draco.string());
  float largest = 0;
  for (float x : a.positions) largest = std::max(largest, std::abs(x));
  // The node transform, then float rounding of the world position.
  const float tol = float(local * max_norm(worlds)) + largest * std::ldexp(1.0f, -21);
  std::printf("[ draco ] %zu of %zu triangles, tolerance %g (%zu nodes with meshes)\n", b.triangle_count(),
              a.triangle_count(), tol, worlds.size());
  const Matching r = match(triangles_of(a), triangles_of(b), tol);
  EXPECT_EQ(r.b_unmatched, 0u);
  // What Draco's encoder left out has no area once quantized.
  std::size_t with_area = 0, exact = 0;
  for (const Tri& t : r.a_unmatched) with_area += !degenerate(t, tol), exact += degenerate(t, 0.0f);
  std::printf("[ draco ] %zu left out: %zu with two corners at one position, %zu within the tolerance\n",
              r.a_unmatched.size(), exact, r.a_unmatched.size() - exact - with_area);
  EXPECT_EQ(with_area, 0u);
  EXPECT_EQ(r.a_unmatched.size(), a.triangle_count() - b.triangle_count());
}

// ---- EXT_meshopt_compression data made here ----

// A quad (two triangles over four vertices), its positions and indices
// compressed by meshoptimizer's encoders into buffers[0]; buffers[1] is the
// fallback placeholder the decoded data fills: bufferViews[0] positions
// (48 bytes), bufferViews[1] indices (12 bytes, UNSIGNED_SHORT).
const std::vector<float> kQuad = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<unsigned> kQuadIndices = {0, 1, 2, 0, 2, 3};

struct MeshoptQuad {
  Builder b;
  std::vector<unsigned char> vertices, indices;  // the compressed streams
  json& ext(std::size_t view) { return b.j["bufferViews"][view]["extensions"]["EXT_meshopt_compression"]; }
};

MeshoptQuad meshopt_quad(const char* index_mode) {
  MeshoptQuad q;
  q.vertices.resize(meshopt_encodeVertexBufferBound(4, 12));
  q.vertices.resize(meshopt_encodeVertexBuffer(q.vertices.data(), q.vertices.size(), kQuad.data(), 4, 12));
  const bool triangles = std::string(index_mode) == "TRIANGLES";
  q.indices.resize(triangles ? meshopt_encodeIndexBufferBound(6, 4) : meshopt_encodeIndexSequenceBound(6, 4));
  q.indices.resize(triangles ? meshopt_encodeIndexBuffer(q.indices.data(), q.indices.size(), kQuadIndices.data(), 6)
                             : meshopt_encodeIndexSequence(q.indices.data(), q.indices.size(), kQuadIndices.data(), 6));
  const std::size_t v = q.b.bytes(q.vertices), i = q.b.bytes(q.indices);
  Builder& b = q.b;
  b.j["bufferViews"] = json::array(
      {json{{"buffer", 1}, {"byteLength", 48}, {"byteStride", 12},
            {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", v}, {"byteLength", q.vertices.size()},
                                                         {"byteStride", 12}, {"count", 4}, {"mode", "ATTRIBUTES"}}}}}},
       json{{"buffer", 1}, {"byteOffset", 48}, {"byteLength", 12},
            {"extensions", {{"EXT_meshopt_compression", {{"buffer", 0}, {"byteOffset", i}, {"byteLength", q.indices.size()},
                                                         {"byteStride", 2}, {"count", 6}, {"mode", index_mode}}}}}}});
  b.accessor(0, kFloat, 4, "VEC3");
  b.accessor(1, kUnsignedShort, 6, "SCALAR");
  b.mesh(json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  b.j["extensionsUsed"] = b.j["extensionsRequired"] = {"EXT_meshopt_compression"};
  return q;
}

// buffers[0] as a data URI (.gltf) or the BIN chunk (.glb), then the placeholder.
std::string meshopt_file(MeshoptQuad& q, const TempDir& d, bool glb, std::uint64_t placeholder_bytes = 60) {
  q.b.buffer_entry(!glb);
  q.b.j["buffers"].push_back(
      json{{"byteLength", placeholder_bytes}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
  const std::string path = d.file(glb ? "q.glb" : "q.gltf");
  write_file(path, glb ? q.b.glb_bytes() : q.b.gltf_text());
  return path;
}

TEST(GltfCompressed, MeshoptDataMadeHereReadsBackExactly) {
  TempDir d;
  for (const char* mode : {"TRIANGLES", "INDICES"})
    for (bool glb : {false, true}) {
      SCOPED_TRACE(std::string(mode) + (glb ? " glb" : " gltf"));
      MeshoptQuad q = meshopt_quad(mode);
      const Mesh m = load_ok(meshopt_file(q, d, glb));
      EXPECT_EQ(m.positions, kQuad);
      EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>(kQuadIndices.begin(), kQuadIndices.end())));
    }
}

TEST(GltfCompressed, HostileMeshoptData) {
  TempDir d;
  const std::string v0 = "bufferViews[0].extensions.EXT_meshopt_compression";
  auto error = [&](auto&& change, std::uint64_t placeholder = 60) {
    MeshoptQuad q = meshopt_quad("TRIANGLES");
    change(q);
    return error_of(meshopt_file(q, d, false, placeholder));
  };
  // The compressed stream cut short, a header byte of another codec
  // version, more elements than the stream holds.
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["byteLength"] = q.vertices.size() - 1; }),
            "bufferViews[0] (EXT_meshopt_compression): the compressed data is malformed, cut short or too long");
  EXPECT_EQ(error([](MeshoptQuad& q) {
              q.vertices[0] ^= 1;
              q.b.bin.replace(q.ext(0)["byteOffset"].get<std::size_t>(), 1, 1, char(q.vertices[0]));
            }),
            "bufferViews[0] (EXT_meshopt_compression): the compressed data is not this mode's stream (wrong header "
            "byte)");
  EXPECT_EQ(error([](MeshoptQuad& q) {
              q.ext(1)["count"] = 9;
              q.b.j["bufferViews"][1]["byteLength"] = 18;
              q.b.j["accessors"][1]["count"] = 9;
            },
                  66),
            "bufferViews[1] (EXT_meshopt_compression): the compressed data is malformed, cut short or too long");
  // Lying counts are refused before memory is allocated.
  const std::uint64_t huge = std::uint64_t(1) << 40;
  EXPECT_EQ(error([&](MeshoptQuad& q) {
              q.ext(0)["count"] = huge;
              q.b.j["bufferViews"][0]["byteLength"] = 12 * huge;
              q.b.j["bufferViews"][1]["byteOffset"] = 12 * huge;
            },
                  12 * huge + 12),
            v0 + ": 13194139533312 bytes from " + std::to_string(meshopt_quad("TRIANGLES").vertices.size()) +
                " compressed bytes, more than the 64 per byte meshoptimizer's codecs can encode");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["count"] = 3; }),
            v0 + ": count 3 * byteStride 12 is not the bufferView's byteLength 48");
  // The extension spec's rules.
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["mode"] = "VERTICES"; }),
            v0 + ".mode: must be ATTRIBUTES, TRIANGLES or INDICES");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["filter"] = 1; }),
            v0 + ".filter: must be NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["filter"] = "OCTAHEDRAL"; }),
            v0 + ".byteStride: 12 (OCTAHEDRAL needs 4 or 8)");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["filter"] = "QUATERNION"; }),
            v0 + ".byteStride: 12 (QUATERNION needs 8)");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["byteStride"] = 6; }),
            v0 + ".byteStride: 6 (ATTRIBUTES needs a multiple of 4, at most 256)");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["byteStride"] = 16; }),
            v0 + ".byteStride: 16, the bufferView's is 12");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(1)["byteStride"] = 1; }),
            "bufferViews[1].extensions.EXT_meshopt_compression.byteStride: 1 (TRIANGLES and INDICES need 2 or 4)");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(1)["count"] = 4; }),
            "bufferViews[1].extensions.EXT_meshopt_compression.count: 4 is not a multiple of 3 (TRIANGLES)");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(1)["filter"] = "EXPONENTIAL"; }),
            "bufferViews[1].extensions.EXT_meshopt_compression.filter: TRIANGLES and INDICES take no filter");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0).erase("count"); }), v0 + ".count: missing");
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["byteLength"] = 0; }),
            v0 + ".byteLength: 0 is not a whole number >= 1");
  const MeshoptQuad ref = meshopt_quad("TRIANGLES");
  const std::size_t buffer0 = (ref.b.bin.size() + 3) / 4 * 4;
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["byteOffset"] = 1000; }),
            v0 + ": byteOffset 1000 + byteLength " + std::to_string(ref.vertices.size()) + " runs past buffers[0] (" +
                std::to_string(buffer0) + " bytes)");
  // EXT_meshopt_compression, "Fallback buffers": the extension never reads
  // one, a plain bufferView never uses one (it would read zeros), and one
  // longer than the whole input could decode to is refused before it is
  // allocated.
  EXPECT_EQ(error([](MeshoptQuad& q) { q.ext(0)["buffer"] = 1; }),
            v0 + ".buffer: buffers[1] is a fallback buffer, which holds no compressed data");
  EXPECT_EQ(error([](MeshoptQuad& q) {
              q.b.j["bufferViews"].push_back(json{{"buffer", 1}, {"byteLength", 4}});
            }),
            "buffers[1]: no uri");
  MeshoptQuad q = meshopt_quad("TRIANGLES");
  const std::uint64_t big = std::uint64_t(1) << 50;
  const std::string path = meshopt_file(q, d, false, big);
  EXPECT_EQ(error_of(path), "buffers[1]: a EXT_meshopt_compression fallback buffer of " + std::to_string(big) +
                                " bytes, more than the 64 per byte of the file and its buffers (" +
                                std::to_string(fs::file_size(path)) + " bytes) its compressed views can decode to");
}

// ---- KHR_draco_mesh_compression data made here ----

// The quad encoded by Draco's encoder without quantization (lossless):
// buffers[0] is the bitstream, bufferViews[0] all of it; accessors[0]
// POSITION (FLOAT VEC3, as many as the points Draco decodes), accessors[1]
// indices (UNSIGNED_SHORT, 6), neither with a bufferView.
struct DracoQuad {
  Builder b;
  std::string bitstream;
  std::uint32_t id = 0;    // POSITION's unique id
  std::size_t points = 0;  // what the bitstream decodes to
  json& ext() { return b.j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]; }
};

std::string draco_bitstream(int method, std::uint32_t& id, std::size_t& points) {
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(2);
  const int att = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (int f = 0; f < 2; ++f)
    builder.SetAttributeValuesForFace(att, draco::FaceIndex(f), &kQuad[3 * kQuadIndices[3 * f]],
                                      &kQuad[3 * kQuadIndices[3 * f + 1]], &kQuad[3 * kQuadIndices[3 * f + 2]]);
  const std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  draco::Encoder encoder;
  encoder.SetEncodingMethod(method);
  draco::EncoderBuffer out;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &out).ok());
  std::string bytes(out.data(), out.size());
  draco::DecoderBuffer in;
  in.Init(bytes.data(), bytes.size());
  auto decoded = draco::Decoder().DecodeMeshFromBuffer(&in);
  EXPECT_TRUE(decoded.ok());
  id = mesh->attribute(att)->unique_id();
  points = decoded.ok() ? decoded.value()->num_points() : 0;
  return bytes;
}

DracoQuad draco_quad(int method = draco::MESH_SEQUENTIAL_ENCODING) {
  DracoQuad q;
  q.bitstream = draco_bitstream(method, q.id, q.points);
  q.b.view(q.b.bytes(q.bitstream.data(), q.bitstream.size()), q.bitstream.size());
  q.b.j["accessors"] = json::array({json{{"componentType", kFloat}, {"count", q.points}, {"type", "VEC3"}},
                                    json{{"componentType", kUnsignedShort}, {"count", 6}, {"type", "SCALAR"}}});
  q.b.mesh(json{{"attributes", {{"POSITION", 0}}},
                {"indices", 1},
                {"extensions", {{"KHR_draco_mesh_compression", {{"bufferView", 0}, {"attributes", {{"POSITION", q.id}}}}}}}});
  q.b.node(json{{"mesh", 0}});
  q.b.scene({0});
  q.b.j["extensionsUsed"] = q.b.j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  return q;
}

// Replaces the bitstream (bufferViews[0] and buffers[0] follow its length).
void set_bitstream(DracoQuad& q, const std::string& bytes) {
  q.b.bin = bytes;
  q.b.j["bufferViews"][0]["byteLength"] = bytes.size();
  q.b.j.erase("buffers");
}

TEST(GltfCompressed, DracoDataMadeHereReadsBack) {
  TempDir d;
  const Mesh quad = [] {
    Mesh m;
    m.positions = kQuad;
    m.triangles.assign(kQuadIndices.begin(), kQuadIndices.end());
    return m;
  }();
  for (int method : {draco::MESH_SEQUENTIAL_ENCODING, draco::MESH_EDGEBREAKER_ENCODING})
    for (bool glb : {false, true}) {
      SCOPED_TRACE(std::to_string(method) + (glb ? " glb" : " gltf"));
      DracoQuad q = draco_quad(method);
      const std::string path = d.file(glb ? "q.glb" : "q.gltf");
      write_file(path, glb ? q.b.glb_bytes() : q.b.gltf_text());
      const Mesh m = load_ok(path);
      EXPECT_EQ(m.vertex_count(), q.points);
      // Draco may reorder points and faces; the triangles, winding and
      // positions (lossless) stay.
      const Matching r = match(triangles_of(quad), triangles_of(m), 0.0f);
      EXPECT_EQ(r.b_unmatched, 0u);
      EXPECT_TRUE(r.a_unmatched.empty());
    }
}

TEST(GltfCompressed, HostileDracoData) {
  TempDir d;
  const std::string p0 = "meshes[0].primitives[0]";
  const std::string dw = p0 + " (KHR_draco_mesh_compression, bufferViews[0])";
  auto error = [&](auto&& change) {
    DracoQuad q = draco_quad();
    change(q);
    write_file(d.file("q.gltf"), q.b.gltf_text());
    return error_of(d.file("q.gltf"));
  };
  // The bitstream: not Draco, another version, a point cloud, cut short.
  EXPECT_EQ(error([](DracoQuad& q) { set_bitstream(q, "DRACX" + q.bitstream.substr(5)); }),
            dw + ": not Draco data (no DRACO header)");
  EXPECT_EQ(error([](DracoQuad& q) { set_bitstream(q, q.bitstream.substr(0, 6) + '\1' + q.bitstream.substr(7)); }),
            dw + ": Draco bitstream version 2.1 (KHR_draco_mesh_compression uses 2.2)");
  EXPECT_EQ(error([](DracoQuad& q) { set_bitstream(q, q.bitstream.substr(0, 7) + '\0' + q.bitstream.substr(8)); }),
            dw + ": the Draco data is a point cloud, not a triangle mesh");
  EXPECT_EQ(error([](DracoQuad& q) { set_bitstream(q, q.bitstream.substr(0, 9)); }), dw + ": the Draco header is cut short");
  EXPECT_EQ(error([](DracoQuad& q) { set_bitstream(q, q.bitstream.substr(0, 11)); }),
            dw + ": the Draco connectivity header is cut short");
  const std::string cut = error([](DracoQuad& q) { set_bitstream(q, q.bitstream.substr(0, q.bitstream.size() / 2)); });
  EXPECT_EQ(cut.rfind(dw + ": Draco cannot decode it (", 0), 0u) << cut;
  // Counts that disagree with the accessors, or that the limits refuse
  // before Draco allocates for them (the sequential header: 11 bytes, then
  // the face and point counts as varints, here one byte each).
  ASSERT_EQ(draco_quad().bitstream[11], '\2');
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["accessors"][1]["count"] = 9; }),
            dw + ": 2 triangles, the indices (accessors[1]) count 9");
  auto faces = [](DracoQuad& q, std::uint64_t n) {
    std::string varint;
    for (std::uint64_t v = n; v >= 0x80; v >>= 7) varint += char(0x80 | (v & 0x7f));
    varint += char(n >> (7 * varint.size()));
    set_bitstream(q, q.bitstream.substr(0, 11) + varint + q.bitstream.substr(12));
    q.b.j["accessors"][1]["count"] = 3 * n;
  };
  EXPECT_EQ(error([&](DracoQuad& q) { faces(q, 2147483649u); }), dw + ": too many faces (2147483649)");
  const std::string budget = error([&](DracoQuad& q) { faces(q, 100000000u); });
  EXPECT_EQ(budget.rfind(dw + ": 100000000 triangles and ", 0), 0u) << budget;
  EXPECT_NE(budget.find("the file's size allows"), std::string::npos) << budget;
  const std::string pos = p0 + ".attributes.POSITION (accessors[0])";
  const std::size_t points = draco_quad().points;
  EXPECT_EQ(error([&](DracoQuad& q) { q.b.j["accessors"][0]["count"] = points + 1; }),
            pos + ": count " + std::to_string(points + 1) + ", the Draco data has " + std::to_string(points) + " points");
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["accessors"][0]["type"] = "VEC2"; }),
            pos + ": FLOAT with 2 components, the Draco attribute is FLOAT with 3");
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["accessors"][0]["componentType"] = kUnsignedShort; }),
            pos + ": UNSIGNED_SHORT with 3 components, the Draco attribute is FLOAT with 3");
  EXPECT_EQ(error([](DracoQuad& q) { q.ext()["attributes"]["POSITION"] = 7; }), pos + ": the Draco data has no attribute 7");
  // The extension's rules.
  EXPECT_EQ(error([](DracoQuad& q) { q.ext()["attributes"]["NORMAL"] = 1; }),
            p0 + ".extensions.KHR_draco_mesh_compression.attributes.NORMAL: the primitive has no such attribute");
  EXPECT_EQ(error([](DracoQuad& q) { q.ext()["bufferView"] = 1; }),
            p0 + ".extensions.KHR_draco_mesh_compression.bufferView: 1 is not a whole number in [0, 0]");
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["meshes"][0]["primitives"][0]["mode"] = 5; }),
            p0 + ": mode 5 with KHR_draco_mesh_compression (TRIANGLE_STRIP, which litbake does not read)");
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["meshes"][0]["primitives"][0]["mode"] = 0; }),
            p0 + ": mode 0 with KHR_draco_mesh_compression (the extension allows only triangles)");
  EXPECT_EQ(error([](DracoQuad& q) { q.b.j["meshes"][0]["primitives"][0].erase("indices"); }),
            p0 + ": a KHR_draco_mesh_compression primitive without indices");
  // One accessor filled from two different Draco bitstreams.
  EXPECT_EQ(error([](DracoQuad& q) {
              q.b.view(q.b.bytes(q.bitstream.data(), q.bitstream.size()), q.bitstream.size());
              json second = q.b.j["meshes"][0]["primitives"][0];
              second["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 1;
              q.b.j["meshes"][0]["primitives"].push_back(second);
            }),
            "meshes[0].primitives[1]: accessors[1] is also filled from other Draco data");
}

}  // namespace

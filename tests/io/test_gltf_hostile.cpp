// The glTF reader (load_gltf, read_gltf, load_mesh on .gltf/.glb) on hostile
// files: each case is built by hand (gltf_files.h) and must fail with its
// exact one-line message, in bounded time and memory, or, for what litbake
// ignores (images), load without touching it. Classes:
//   bounds: accessor counts, offsets and strides that overflow or run past
//     their bufferView, bufferViews past their buffer, misalignment, index
//     values, component types, GLB chunk lengths, integer indices beyond int;
//   work: node hierarchies that are not disjoint trees (repeated children,
//     cycles, two parents, scenes listing non-roots), instancing and shared
//     accessors that multiply the data, zero-filled accessors, deep JSON;
//   resources: buffer URIs naming FIFOs, devices, directories, absolute
//     paths, other schemes, missing or short files, malformed data URIs;
//     images (never opened or decoded); the main file itself;
//   unsupported: required extensions (KHR_meshopt_compression, unknown
//     ones), GPU instancing, glTF 1.0 (compressed data:
//     test_gltf_compressed.cpp).
#include <gtest/gtest.h>
#include <litbake/gltf.h>
#include <litbake/mesh.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <string>

#include "io/gltf_files.h"
#include "support/test_support.h"

namespace {

using litbake::Mesh;
using litbake::Status;
using litbake::Warnings;
using namespace litbake::test::gltf;
namespace fs = std::filesystem;

// load_mesh's failure message (the file must fail, leave the mesh empty and
// say why in one line).
std::string error_of(const std::string& path) {
  Mesh m;
  Warnings w;
  const Status s = litbake::load_mesh(path, m, w);
  EXPECT_FALSE(s.ok) << path;
  EXPECT_EQ(m.triangle_count(), 0u);
  EXPECT_EQ(m.vertex_count(), 0u);
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  return s.message;
}

std::string gltf_error(Builder& b, const TempDir& d) {
  write_file(d.file("x.gltf"), b.gltf_text());
  return error_of(d.file("x.gltf"));
}

std::string glb_error(const std::string& bytes, const TempDir& d) {
  write_file(d.file("x.glb"), bytes);
  return error_of(d.file("x.glb"));
}

// load_gltf in a child process: its message ("ok" on success), or "timed
// out" when it has not finished after `seconds` (the child is then killed),
// so a read that blocks fails the test instead of hanging it.
std::string error_in_child(const std::string& path, int seconds = 10) {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe failed";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    Mesh m;
    Warnings w;
    const Status s = litbake::load_gltf(path, m, w);
    const std::string msg = s.ok ? "ok" : s.message;
    if (::write(fds[1], msg.data(), msg.size()) < 0) ::_exit(2);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    pollfd p{fds[0], POLLIN, 0};
    if (left.count() <= 0 || ::poll(&p, 1, int(left.count())) <= 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      ::close(fds[0]);
      return "timed out";
    }
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    out.append(buf, std::size_t(n));
  }
  ::waitpid(pid, nullptr, 0);
  ::close(fds[0]);
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// ---------------------------------------------------------------------------
// Bounds.

TEST(GltfHostileBounds, AccessorCountNear2To62) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["count"] = std::uint64_t(1) << 62;
  EXPECT_EQ(gltf_error(b, d),
            "accessors[0]: 4611686018427387904 elements of 12 bytes, 12 apart from byte 0, do not fit bufferViews[0] "
            "(36 bytes)");
  Builder c = triangle();
  c.j["accessors"][1]["count"] = std::uint64_t(1) << 62;
  EXPECT_EQ(gltf_error(c, d),
            "accessors[1]: 4611686018427387904 elements of 2 bytes, 2 apart from byte 0, do not fit bufferViews[1] "
            "(6 bytes)");
}

// 12 * (count - 1) is 2^64 + 8: wrapped, offset + 8 + 12 would fit 36 bytes.
TEST(GltfHostileBounds, AccessorCountWhoseProductWraps) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["count"] = std::uint64_t(1537228672809129303u);
  EXPECT_EQ(gltf_error(b, d),
            "accessors[0]: 1537228672809129303 elements of 12 bytes, 12 apart from byte 0, do not fit bufferViews[0] "
            "(36 bytes)");
  Builder c = triangle();
  c.j["accessors"][0]["count"] = std::uint64_t(18446744073709551615u);
  EXPECT_EQ(gltf_error(c, d),
            "accessors[0]: 18446744073709551615 elements of 12 bytes, 12 apart from byte 0, do not fit "
            "bufferViews[0] (36 bytes)");
}

TEST(GltfHostileBounds, AccessorOffsetNear2To64) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["byteOffset"] = std::uint64_t(18446744073709551612u);
  EXPECT_EQ(gltf_error(b, d),
            "accessors[0]: 3 elements of 12 bytes, 12 apart from byte 18446744073709551612, do not fit "
            "bufferViews[0] (36 bytes)");
  // One element past the view's end.
  Builder c = triangle();
  c.j["accessors"][0]["byteOffset"] = 4;
  EXPECT_EQ(gltf_error(c, d),
            "accessors[0]: 3 elements of 12 bytes, 12 apart from byte 4, do not fit bufferViews[0] (36 bytes)");
}

TEST(GltfHostileBounds, BufferViewPastItsBuffer) {
  TempDir d;
  Builder b = triangle();
  b.j["bufferViews"][1]["byteOffset"] = 40;
  EXPECT_EQ(gltf_error(b, d), "bufferViews[1]: byteOffset 40 + byteLength 6 runs past buffers[0] (44 bytes)");
  Builder c = triangle();
  c.j["bufferViews"][0]["byteOffset"] = std::uint64_t(18446744073709551608u);
  c.j["bufferViews"][0]["byteLength"] = 16;
  EXPECT_EQ(gltf_error(c, d),
            "bufferViews[0]: byteOffset 18446744073709551608 + byteLength 16 runs past buffers[0] (44 bytes)");
  Builder e = triangle();
  e.j["bufferViews"][0]["byteLength"] = std::uint64_t(18446744073709551615u);
  EXPECT_EQ(gltf_error(e, d),
            "bufferViews[0]: byteOffset 0 + byteLength 18446744073709551615 runs past buffers[0] (44 bytes)");
  Builder f = triangle();
  f.j["bufferViews"][0]["buffer"] = 1;
  EXPECT_EQ(gltf_error(f, d), "bufferViews[0].buffer: 1 is not an index into buffers (1 in the file)");
}

TEST(GltfHostileBounds, ByteStrideRules) {
  TempDir d;
  Builder b = triangle();
  b.j["bufferViews"][0]["byteStride"] = 4;
  EXPECT_EQ(gltf_error(b, d), "accessors[0]: bufferViews[0].byteStride 4 is less than its 12-byte elements");
  b.j["bufferViews"][0]["byteStride"] = 14;
  EXPECT_EQ(gltf_error(b, d), "bufferViews[0].byteStride: 14 is not a multiple of 4");
  b.j["bufferViews"][0]["byteStride"] = 256;
  EXPECT_EQ(gltf_error(b, d), "bufferViews[0].byteStride: 256 is more than 252");
  b.j["bufferViews"][0]["byteStride"] = 0;
  EXPECT_EQ(gltf_error(b, d), "bufferViews[0].byteStride: 0 is less than 4");
  // A stride that fits one element but not three: 12 + 2 * 16 = 44 > 36.
  b.j["bufferViews"][0]["byteStride"] = 16;
  EXPECT_EQ(gltf_error(b, d),
            "accessors[0]: 3 elements of 12 bytes, 16 apart from byte 0, do not fit bufferViews[0] (36 bytes)");
}

TEST(GltfHostileBounds, Alignment) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["byteOffset"] = 2;
  EXPECT_EQ(gltf_error(b, d),
            "accessors[0]: not aligned to its 4-byte components (byteOffset 2, bufferView byteOffset 0, stride 12)");
  Builder c = triangle();
  c.j["bufferViews"][0]["byteOffset"] = 2;
  EXPECT_EQ(gltf_error(c, d),
            "accessors[0]: not aligned to its 4-byte components (byteOffset 0, bufferView byteOffset 2, stride 12)");
}

Builder triangle_with_indices(const std::vector<std::uint16_t>& idx) {
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  b.indices16(idx);
  b.mesh(json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  return b;
}

TEST(GltfHostileBounds, IndexValues) {
  TempDir d;
  Builder b = triangle_with_indices({0, 1, 7});
  EXPECT_EQ(gltf_error(b, d),
            "meshes[0].primitives[0].indices (accessors[1]): element 2 is 7, but POSITION has 3 vertices");
  Builder c = triangle_with_indices({0, 65535, 1});
  EXPECT_EQ(gltf_error(c, d),
            "meshes[0].primitives[0].indices (accessors[1]): element 1 is 65535, the primitive restart value, which "
            "glTF 2.0 does not allow");
  Builder e;
  e.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  e.indices32({0, 1, 4294967294u});
  e.mesh(json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}});
  e.node(json{{"mesh", 0}});
  e.scene({0});
  EXPECT_EQ(gltf_error(e, d),
            "meshes[0].primitives[0].indices (accessors[1]): element 2 is 4294967294, but POSITION has 3 vertices");
  Builder z = triangle();
  z.j["accessors"][1].erase("bufferView");
  EXPECT_EQ(gltf_error(z, d),
            "meshes[0].primitives[0].indices: accessors[1] has no bufferView (tinygltf reads no indices without one)");
  Builder f = triangle();
  f.j["meshes"][0]["primitives"][0]["indices"] = 2;
  EXPECT_EQ(gltf_error(f, d), "meshes[0].primitives[0].indices: 2 is not an index into accessors (2 in the file)");
}

TEST(GltfHostileBounds, ComponentTypesAndNormalized) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["componentType"] = 5124;  // INT: not in glTF 2.0
  EXPECT_EQ(gltf_error(b, d), "accessors[0].componentType: 5124 is not a glTF 2.0 component type");
  b.j["accessors"][0]["componentType"] = 5130;  // DOUBLE
  EXPECT_EQ(gltf_error(b, d), "accessors[0].componentType: 5130 is not a glTF 2.0 component type");
  b.j["accessors"][0]["componentType"] = kUnsignedInt;
  EXPECT_EQ(gltf_error(b, d),
            "meshes[0].primitives[0].attributes.POSITION (accessors[0]) is VEC3 of UNSIGNED_INT, not VEC3 of FLOAT");
  b.j["accessors"][0]["componentType"] = kShort;  // integer positions need KHR_mesh_quantization
  EXPECT_EQ(gltf_error(b, d),
            "meshes[0].primitives[0].attributes.POSITION (accessors[0]) is VEC3 of SHORT, not VEC3 of FLOAT");
  Builder c = triangle();
  c.j["accessors"][0]["type"] = "VEC2";
  EXPECT_EQ(gltf_error(c, d),
            "meshes[0].primitives[0].attributes.POSITION (accessors[0]) is VEC2 of FLOAT, not VEC3 of FLOAT");
  c.j["accessors"][0]["type"] = "VEC5";
  EXPECT_EQ(gltf_error(c, d), "accessors[0].type: must be one of SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4");
  Builder e = triangle();
  e.j["accessors"][0]["normalized"] = true;
  EXPECT_EQ(gltf_error(e, d), "accessors[0].normalized: must be false for FLOAT and UNSIGNED_INT components");
  Builder f = triangle();
  f.j["accessors"][1]["normalized"] = true;
  EXPECT_EQ(gltf_error(f, d),
            "meshes[0].primitives[0].indices (accessors[1]) is SCALAR of normalized UNSIGNED_SHORT, not SCALAR of "
            "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized");
  f.j["accessors"][1]["normalized"] = false;
  f.j["accessors"][1]["componentType"] = kFloat;
  EXPECT_EQ(gltf_error(f, d),
            "meshes[0].primitives[0].indices (accessors[1]) is SCALAR of FLOAT, not SCALAR of UNSIGNED_BYTE, "
            "UNSIGNED_SHORT or UNSIGNED_INT, not normalized");
}

TEST(GltfHostileBounds, CountsThatAreNotWholeNumbers) {
  TempDir d;
  Builder b = triangle();
  b.j["accessors"][0]["count"] = 0;
  EXPECT_EQ(gltf_error(b, d), "accessors[0].count: 0 is less than 1");
  b.j["accessors"][0]["count"] = -1;
  EXPECT_EQ(gltf_error(b, d), "accessors[0].count: -1 is not a whole number >= 1");
  b.j["accessors"][0]["count"] = 1.5;
  EXPECT_EQ(gltf_error(b, d), "accessors[0].count: 1.5 is not a whole number >= 1");
  b.j["accessors"][0]["count"] = "3";
  EXPECT_EQ(gltf_error(b, d), "accessors[0].count: \"3\" is not a whole number >= 1");
  b.j["accessors"][0].erase("count");
  EXPECT_EQ(gltf_error(b, d), "accessors[0].count: missing");
}

// tinygltf keeps indices in int: 4294967296 would become mesh 0.
TEST(GltfHostileBounds, IndicesBeyondInt) {
  TempDir d;
  Builder b = triangle();
  b.j["nodes"][0]["mesh"] = std::uint64_t(4294967296u);
  EXPECT_EQ(gltf_error(b, d), "nodes[0].mesh: 4294967296 is not an index into meshes (1 in the file)");
  b.j["nodes"][0]["mesh"] = 0.0;  // tinygltf would take the node as having no mesh
  EXPECT_EQ(gltf_error(b, d), "nodes[0].mesh: 0.0 is not an index into meshes (1 in the file)");
  Builder c = triangle();
  c.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = std::uint64_t(4294967296u);
  EXPECT_EQ(gltf_error(c, d),
            "meshes[0].primitives[0].attributes.POSITION: 4294967296 is not an index into accessors (2 in the file)");
  Builder e = triangle();
  e.j["scenes"][0]["nodes"][0] = -1;
  EXPECT_EQ(gltf_error(e, d), "scenes[0].nodes[0]: -1 is not an index into nodes (1 in the file)");
}

TEST(GltfHostileBounds, PrimitiveCounts) {
  TempDir d;
  Builder b = triangle_with_indices({0, 1, 2, 0});
  EXPECT_EQ(gltf_error(b, d), "meshes[0].primitives[0]: TRIANGLES with 4 vertices, not a multiple of 3");
  Builder c = triangle_with_indices({0, 1});
  c.j["meshes"][0]["primitives"][0]["mode"] = 5;
  EXPECT_EQ(gltf_error(c, d), "meshes[0].primitives[0]: TRIANGLE_STRIP with 2 vertices (at least 3)");
  c.j["meshes"][0]["primitives"][0]["mode"] = 7;
  EXPECT_EQ(gltf_error(c, d), "meshes[0].primitives[0].mode: 7 is more than 6");
  Builder e = triangle();
  e.j["accessors"].push_back(json{{"bufferView", 0}, {"componentType", kFloat}, {"count", 2}, {"type", "VEC3"}});
  e.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 2;
  EXPECT_EQ(gltf_error(e, d), "meshes[0].primitives[0]: accessors[2] has 2 elements, POSITION has 3");
  Builder f = triangle();
  f.j["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
  f.j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 0;
  EXPECT_EQ(gltf_error(f, d), "meshes[0].primitives[0]: no POSITION");
}

TEST(GltfHostileBounds, NonFiniteAndOverflowingPositions) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 1, 0});
  b.mesh(json{{"attributes", {{"POSITION", 0}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  EXPECT_EQ(gltf_error(b, d), "meshes[0].primitives[0].attributes.POSITION (accessors[0]): element 1 is not finite");
  Builder c = triangle();
  c.j["nodes"][0]["scale"] = {1e300, 1, 1};
  EXPECT_EQ(gltf_error(c, d), "meshes[0].primitives[0]: its node transform puts vertex 1 outside float range");
}

TEST(GltfHostileBounds, NodeTransforms) {
  TempDir d;
  Builder b = triangle();
  b.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.5, 0, 0, 0, 1};
  EXPECT_EQ(gltf_error(b, d), "nodes[0].matrix: not affine (its last row is not 0 0 0 1)");
  b.j["nodes"][0]["matrix"] = {1, 0, 0};
  EXPECT_EQ(gltf_error(b, d), "nodes[0].matrix: must be an array of 16 numbers");
  b.j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  b.j["nodes"][0]["translation"] = {1, 2, 3};
  EXPECT_EQ(gltf_error(b, d), "nodes[0]: has both a matrix and translation/rotation/scale");
  Builder c = triangle();
  c.j["nodes"][0]["rotation"] = {0, 0, 0, 0};
  EXPECT_EQ(gltf_error(c, d), "nodes[0].rotation: not a rotation (length 0)");
  c.j["nodes"][0]["rotation"] = {0, 0, "x", 1};
  EXPECT_EQ(gltf_error(c, d), "nodes[0].rotation: must be an array of 4 numbers");
}

// A GLB whose bytes the test then edits: JSON chunk of `json_size` bytes.
std::string triangle_glb(std::size_t& json_size) {
  Builder b = triangle();
  const std::string glb = b.glb_bytes();
  std::uint32_t n;
  std::memcpy(&n, glb.data() + 12, 4);
  json_size = n;
  return glb;
}

void put32(std::string& s, std::size_t at, std::uint32_t v) { std::memcpy(&s[at], &v, 4); }

TEST(GltfHostileBounds, GlbContainer) {
  TempDir d;
  std::size_t js = 0;
  const std::string good = triangle_glb(js);
  const std::size_t bin_at = 20 + js;  // the BIN chunk header
  ASSERT_EQ(good.size(), bin_at + 8 + 44);
  {
    Mesh m;
    Warnings w;
    write_file(d.file("ok.glb"), good);
    ASSERT_TRUE(litbake::load_mesh(d.file("ok.glb"), m, w).ok);
    EXPECT_EQ(m.triangle_count(), 1u);
  }
  // The BIN chunk's length covers its own 8-byte header: tinygltf 2.7.0 alone
  // reads 8 bytes past the file.
  std::string s = good;
  put32(s, bin_at, 52);
  EXPECT_EQ(glb_error(s, d), "the GLB's BIN chunk (52 bytes) does not fit the file");
  s = good;
  put32(s, bin_at, 42);
  EXPECT_EQ(glb_error(s, d), "the GLB's BIN chunk length 42 is not a positive multiple of 4");
  s = good;
  put32(s, bin_at + 4, 0x12345678);
  EXPECT_EQ(glb_error(s, d), "the GLB's second chunk is not BIN");
  s = good;
  put32(s, 8, 1000);
  EXPECT_EQ(glb_error(s, d), "the GLB header says 1000 bytes, the file has " + std::to_string(good.size()));
  s = good;
  put32(s, 4, 1);
  EXPECT_EQ(glb_error(s, d), "GLB version 1 (litbake reads glTF 2.0)");
  s = good;
  put32(s, 12, 0x80000000u);
  EXPECT_EQ(glb_error(s, d), "the GLB's JSON chunk (2147483648 bytes) does not fit the file");
  s = good;
  put32(s, 16, 0x004E4942);
  EXPECT_EQ(glb_error(s, d), "the GLB's first chunk is not JSON");
  EXPECT_EQ(glb_error(good.substr(0, 12), d),
            "truncated GLB: 12 bytes, less than the 12-byte header and a chunk header");
  // Cut after the JSON chunk plus 4 bytes (header length fixed to match).
  s = good.substr(0, bin_at + 4);
  put32(s, 8, std::uint32_t(s.size()));
  EXPECT_EQ(glb_error(s, d), "truncated GLB: 4 bytes after the JSON chunk, less than a chunk header");

  Builder big = triangle();
  big.j["buffers"] = json::array({json{{"byteLength", 100}}});
  EXPECT_EQ(glb_error(big.glb_bytes(), d), "buffers[0].byteLength: 100 is more than the GLB's BIN chunk (44 bytes)");
  Builder two = triangle();
  two.j["buffers"] = json::array({json{{"byteLength", 44}}, json{{"byteLength", 4}}});
  EXPECT_EQ(glb_error(two.glb_bytes(), d), "buffers[1]: no uri (only buffers[0] may be the GLB's BIN chunk)");
}

// ---------------------------------------------------------------------------
// Work.

// Each node lists the next twice: the old reader doubled its work at every
// level (20 levels 4.3 s, 22 levels > 30 s and 1 GB).
TEST(GltfHostileWork, RepeatedChildrenThirtyLevelsFailAtOnce) {
  TempDir d;
  Builder b = triangle();
  b.j["nodes"] = json::array();
  for (int i = 0; i < 30; ++i) b.j["nodes"].push_back(json{{"children", {i + 1, i + 1}}});
  b.j["nodes"].push_back(json{{"mesh", 0}});
  const auto t = std::chrono::steady_clock::now();
  EXPECT_EQ(gltf_error(b, d), "nodes[0].children: lists node 1 twice");
  EXPECT_LT(seconds_since(t), 2.0);
}

TEST(GltfHostileWork, NodesThatAreNotDisjointTrees) {
  TempDir d;
  Builder b = triangle();
  b.j["nodes"] = json::array({json{{"children", {1}}}, json{{"children", {2}}}, json{{"children", {0}}, {"mesh", 0}}});
  EXPECT_EQ(gltf_error(b, d), "nodes[0] is its own ancestor (its children form a cycle)");
  b.j["nodes"] = json::array({json{{"children", {0}}, {"mesh", 0}}});
  EXPECT_EQ(gltf_error(b, d), "nodes[0].children: lists the node itself");
  b.j["nodes"] =
      json::array({json{{"children", {1, 2}}}, json{{"children", {3}}}, json{{"children", {3}}}, json{{"mesh", 0}}});
  EXPECT_EQ(gltf_error(b, d), "node 3 is a child of both nodes[1] and nodes[2] (glTF 2.0 nodes form disjoint trees)");
  // Two nodes that are each other's child, beside a valid root.
  b.j["nodes"] = json::array({json{{"mesh", 0}}, json{{"children", {2}}}, json{{"children", {1}}}});
  EXPECT_EQ(gltf_error(b, d), "nodes[1] is its own ancestor (its children form a cycle)");
  b.j["nodes"] = json::array({json{{"children", {1}}}, json{{"mesh", 0}}});
  b.j["scenes"][0]["nodes"] = {0, 1};
  EXPECT_EQ(gltf_error(b, d), "scenes[0].nodes: node 1 is a child of nodes[0], not a root");
  b.j["scenes"][0]["nodes"] = {0, 0};
  EXPECT_EQ(gltf_error(b, d), "scenes[0].nodes: lists node 0 twice");
}

// A chain 100000 nodes deep: walked without recursion.
TEST(GltfHostileWork, DeepChainOfNodes) {
  TempDir d;
  Builder b = triangle();
  const int n = 100000;
  b.j["nodes"] = "NODES";
  std::string nodes = "[";
  for (int i = 0; i + 1 < n; ++i) nodes += "{\"children\":[" + std::to_string(i + 1) + "],\"translation\":[1,0,0]},";
  nodes += "{\"mesh\":0}]";
  std::string text = b.gltf_text();
  text.replace(text.find("\"NODES\""), 7, nodes);
  write_file(d.file("x.gltf"), text);
  Mesh m;
  Warnings w;
  const Status s = litbake::load_mesh(d.file("x.gltf"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_EQ(m.triangle_count(), 1u);
  EXPECT_EQ(m.positions[0], float(n - 1));  // 99999 translations of 1 along x
}

// 2000 nodes place one 1000-triangle mesh: 6e6 vertices and 2e6 triangles
// from about 70 kB.
TEST(GltfHostileWork, InstancingBeyondTheInputSize) {
  TempDir d;
  Builder b;
  std::vector<float> p(9000);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = float(i % 7);
  b.positions(p);
  b.mesh(json{{"attributes", {{"POSITION", 0}}}});
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < 2000; ++i) roots.push_back(b.node(json{{"mesh", 0}}));
  b.scene(roots);
  const std::string text = b.gltf_text();
  const std::string msg = gltf_error(b, d);
  EXPECT_EQ(msg,
            "the nodes place 6000000 vertices and 2000000 triangles, more than 64 per byte of the file and its "
            "buffers (" +
                std::to_string(text.size()) + " bytes)");
}

// 2000 primitives share one index accessor of 30000 indices: 2e7 triangles.
TEST(GltfHostileWork, PrimitivesSharingAnAccessor) {
  TempDir d;
  Builder b;
  b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  std::vector<std::uint16_t> idx(30000);
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = std::uint16_t(i % 3);
  b.indices16(idx);
  json prims = json::array();
  for (int i = 0; i < 2000; ++i) prims.push_back(json{{"attributes", {{"POSITION", 0}}}, {"indices", 1}});
  b.j["meshes"] = json::array({json{{"primitives", prims}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const std::string text = b.gltf_text();
  EXPECT_EQ(gltf_error(b, d),
            "the nodes place 3 vertices and 20000000 triangles, more than 64 per byte of the file "
            "and its buffers (" +
                std::to_string(text.size()) + " bytes)");
}

// An accessor without a bufferView is all zeros (glTF 2.0 spec, "Sparse Accessors"):
// its count is bounded by nothing in the file.
TEST(GltfHostileWork, ZeroFilledAccessorOfMillionsOfElements) {
  TempDir d;
  Builder b;
  b.j["accessors"] = json::array({json{{"componentType", kFloat}, {"count", 12582912}, {"type", "VEC3"}}});
  b.mesh(json{{"attributes", {{"POSITION", 0}}}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  const std::string text = b.gltf_text();
  EXPECT_EQ(gltf_error(b, d),
            "the nodes place 12582912 vertices and 4194304 triangles, more than 64 per byte of the "
            "file and its buffers (" +
                std::to_string(text.size()) + " bytes)");
  b.j["accessors"][0]["count"] = std::uint64_t(3) << 40;
  EXPECT_EQ(gltf_error(b, d), "too many vertices (3298534883328)");
}

// tinygltf converts extras recursively: 100000 levels would overflow its stack.
TEST(GltfHostileWork, DeeplyNestedJson) {
  TempDir d;
  const std::string head = R"({"asset":{"version":"2.0"},"extras":)";
  for (std::size_t levels : {200u, 100000u}) {
    const std::string text = head + std::string(levels, '[') + std::string(levels, ']') + "}";
    write_file(d.file("x.gltf"), text);
    EXPECT_EQ(error_of(d.file("x.gltf")), "JSON nested deeper than 128 levels") << levels;
  }
  // 120 levels (121 with the root) are read; the file then has no faces.
  const std::string text = head + std::string(120, '[') + std::string(120, ']') + "}";
  write_file(d.file("x.gltf"), text);
  Mesh m;
  Warnings w;
  EXPECT_TRUE(litbake::load_gltf(d.file("x.gltf"), m, w).ok);
  EXPECT_EQ(error_of(d.file("x.gltf")), "no faces to bake (the file has no polygons)");
}

TEST(GltfHostileWork, JsonSyntaxErrors) {
  TempDir d;
  write_file(d.file("x.gltf"), "{\"asset\": {\"version\": \"2.0\"},\n\"nodes\": [{,]}");
  EXPECT_EQ(error_of(d.file("x.gltf")), "invalid JSON at line 2, column 12");
  write_file(d.file("x.gltf"), R"({"asset":{"version":"2.0"},"extras":1e400})");
  EXPECT_EQ(error_of(d.file("x.gltf")), "invalid JSON at line 1, column 41: number out of range");
  write_file(d.file("x.gltf"), "solid cube\n");
  EXPECT_EQ(error_of(d.file("x.gltf")), "invalid JSON at line 1, column 1");
  write_file(d.file("x.gltf"), "[1, 2]");
  EXPECT_EQ(error_of(d.file("x.gltf")), "the JSON is not an object");
  write_file(d.file("x.gltf"), "{}");
  EXPECT_EQ(error_of(d.file("x.gltf")), "asset: missing (glTF 2.0 files have asset.version)");
}

// ---------------------------------------------------------------------------
// Resources.

// A triangle whose buffer is an external file `uri`.
std::string with_buffer_uri(const TempDir& d, const std::string& uri, std::uint64_t bytes = 44) {
  Builder b = triangle();
  b.j["buffers"] = json::array({json{{"byteLength", bytes}, {"uri", uri}}});
  write_file(d.file("x.gltf"), b.gltf_text());
  return d.file("x.gltf");
}

TEST(GltfHostileResources, BufferUriNamingAFifoDoesNotBlock) {
  TempDir d;
  ASSERT_EQ(::mkfifo(d.file("fifo.bin").c_str(), 0600), 0);
  const auto t = std::chrono::steady_clock::now();
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "fifo.bin")), "buffers[0].uri 'fifo.bin': not a regular file");
  EXPECT_LT(seconds_since(t), 5.0);
}

// Devices are refused by the side-file rule (a link to /dev/zero leads out
// of the folder) and, where links out are allowed, as not regular files.
TEST(GltfHostileResources, BufferUriNamingDevicesAndDirectories) {
  TempDir d;
  const std::string kNotRelative =
      "is not a relative path (litbake reads side files only by relative paths, from the mesh file's folder)";
  const std::string kLinkOut =
      "leads outside the mesh file's folder through a symbolic link (litbake reads side files from that folder "
      "and below; --read-outside-folder allows it)";
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "/dev/zero")), "buffers[0].uri '/dev/zero': " + kNotRelative);
  fs::create_symlink("/dev/zero", d.path() / "zero.bin");
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "zero.bin")), "buffers[0].uri 'zero.bin': " + kLinkOut);
  fs::create_symlink("/dev/null", d.path() / "null.bin");
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "null.bin")), "buffers[0].uri 'null.bin': " + kLinkOut);
  litbake::LoadLimits outside;
  outside.read_outside_folder = true;
  for (const char* name : {"zero.bin", "null.bin"}) {
    Mesh m;
    Warnings w;
    const Status s = litbake::load_mesh(with_buffer_uri(d, name), m, w, outside);
    EXPECT_EQ(s.message, std::string("buffers[0].uri '") + name + "': not a regular file");
  }
  fs::create_directory(d.path() / "sub");
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "sub")), "buffers[0].uri 'sub': is a directory");
  EXPECT_EQ(error_in_child(with_buffer_uri(d, ".")), "buffers[0].uri '.': is a directory");
  EXPECT_EQ(error_in_child(with_buffer_uri(d, "%2Fdev%2Fzero")),
            "buffers[0].uri '%2Fdev%2Fzero': has a '/' percent-encoded as %2F, which no file name holds");
}

TEST(GltfHostileResources, BufferUrisOutsideTheFilesFolder) {
  TempDir d;
  for (const char* uri : {"http://example.com/x.bin", "file:///etc/passwd", "/etc/passwd", "C:/x.bin"})
    EXPECT_EQ(error_of(with_buffer_uri(d, uri)),
              std::string("buffers[0].uri '") + uri +
                  "': is not a relative path (litbake reads side files only by relative paths, from the mesh "
                  "file's folder)");
  EXPECT_EQ(error_of(with_buffer_uri(d, "")), "buffers[0].uri: empty");
  EXPECT_EQ(error_of(with_buffer_uri(d, "a%2")), "buffers[0].uri 'a%2': malformed percent-encoding");
  EXPECT_EQ(error_of(with_buffer_uri(d, "a%00b")), "buffers[0].uri 'a%00b': names a file with a NUL byte");
}

TEST(GltfHostileResources, MissingAndShortBufferFiles) {
  TempDir d;
  EXPECT_EQ(error_of(with_buffer_uri(d, "missing.bin")), "buffers[0].uri 'missing.bin': No such file or directory");
  write_file(d.file("short.bin"), std::string(10, '\0'));
  EXPECT_EQ(error_of(with_buffer_uri(d, "short.bin")),
            "buffers[0].uri 'short.bin': the file has 10 bytes, byteLength is 44");
  // Not looked up in the working directory (tinygltf's second search path).
  const fs::path cwd = fs::current_path();
  fs::create_directory(d.path() / "cwd");
  write_file((d.path() / "cwd" / "elsewhere.bin").string(), triangle().bin + std::string(2, '\0'));
  fs::current_path(d.path() / "cwd");
  const std::string msg = error_of(with_buffer_uri(d, "elsewhere.bin"));
  fs::current_path(cwd);
  EXPECT_EQ(msg, "buffers[0].uri 'elsewhere.bin': No such file or directory");
}

TEST(GltfHostileResources, MalformedDataUris) {
  TempDir d;
  const std::string h = "data:application/octet-stream;base64,";
  auto with = [&](const std::string& uri, std::uint64_t bytes) {
    Builder b = triangle();
    b.j["buffers"] = json::array({json{{"byteLength", bytes}, {"uri", uri}}});
    return gltf_error(b, d);
  };
  EXPECT_EQ(with(h + "AAA*", 3), "buffers[0].uri: the data URI is not base64 ('*' at character 40)");
  EXPECT_EQ(with(h + "AA AA", 3), "buffers[0].uri: the data URI is not base64 (' ' at character 39)");
  EXPECT_EQ(with(h + "AAAAA", 3), "buffers[0].uri: the data URI's base64 text is cut short");
  EXPECT_EQ(with(h + "AA=", 1), "buffers[0].uri: the data URI's base64 text is cut short");
  EXPECT_EQ(with(h + "AAAA", 44), "buffers[0]: its data URI holds 3 bytes, byteLength is 44");
  EXPECT_EQ(with("data:text/plain,abc", 3),
            "buffers[0].uri: a data URI litbake does not read (base64 application/octet-stream or "
            "application/gltf-buffer)");
  EXPECT_EQ(with("data:application/octet-stream,AAAA", 3),
            "buffers[0].uri: a data URI litbake does not read (base64 application/octet-stream or "
            "application/gltf-buffer)");
  Builder b = triangle();
  b.j["buffers"] = json::array({json{{"byteLength", 44}}});
  EXPECT_EQ(gltf_error(b, d), "buffers[0]: no uri");
}

// Images are never opened or decoded: a FIFO image, a directory, a broken
// PNG and an image bufferView holding no image all load.
TEST(GltfHostileResources, ImagesAreNotRead) {
  TempDir d;
  ASSERT_EQ(::mkfifo(d.file("fifo.png").c_str(), 0600), 0);
  Builder b = triangle();
  b.j["images"] = json::array({json{{"uri", "fifo.png"}}, json{{"uri", "/dev/zero"}}, json{{"uri", "."}},
                               json{{"uri", "data:image/png;base64," + base64("\x89PNG\r\n\x1a\nnot a png")}},
                               json{{"bufferView", 0}, {"mimeType", "image/png"}}});
  b.j["textures"] = json::array({json{{"source", 0}}});
  b.j["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.j["meshes"][0]["primitives"][0]["material"] = 0;
  write_file(d.file("x.gltf"), b.gltf_text());
  EXPECT_EQ(error_in_child(d.file("x.gltf")), "ok");
  b.j["images"].push_back(json{{"bufferView", 9}});
  EXPECT_EQ(gltf_error(b, d), "images[5].bufferView: 9 is not an index into bufferViews (2 in the file)");
}

TEST(GltfHostileResources, TheFileItself) {
  TempDir d;
  ASSERT_EQ(::mkfifo(d.file("fifo.gltf").c_str(), 0600), 0);
  EXPECT_EQ(error_in_child(d.file("fifo.gltf")), "cannot read file: not a regular file");
  fs::create_directory(d.path() / "dir.glb");
  EXPECT_EQ(error_in_child(d.file("dir.glb")), "cannot read file: is a directory");
  EXPECT_EQ(error_in_child(d.file("missing.glb")), "cannot open file: No such file or directory");
  write_file(d.file("empty.gltf"), "");
  EXPECT_EQ(error_in_child(d.file("empty.gltf")), "empty file");
  // read_gltf (render) reads through the same code.
  litbake::BakedMesh baked;
  Warnings w;
  EXPECT_EQ(litbake::read_gltf(d.file("dir.glb"), baked, w).message, "cannot read file: is a directory");
}

// ---------------------------------------------------------------------------
// Unsupported.

TEST(GltfHostileUnsupported, RequiredExtensions) {
  TempDir d;
  for (const char* ext : {"KHR_meshopt_compression", "EXT_mesh_gpu_instancing", "KHR_technique_webgl", "EXT_foo"}) {
    Builder b = triangle();
    b.j["extensionsUsed"] = {ext};
    b.j["extensionsRequired"] = {ext};
    EXPECT_EQ(gltf_error(b, d), std::string("uses ") + ext + ", which litbake does not read");
  }
  // Appearance extensions change nothing litbake reads; the compressions
  // are decoded (test_gltf_compressed.cpp).
  Builder b = triangle();
  b.j["extensionsRequired"] = {"KHR_materials_unlit", "KHR_texture_transform", "EXT_texture_webp",
                               "KHR_lights_punctual", "KHR_draco_mesh_compression", "EXT_meshopt_compression"};
  write_file(d.file("ok.gltf"), b.gltf_text());
  Mesh m;
  Warnings w;
  EXPECT_TRUE(litbake::load_mesh(d.file("ok.gltf"), m, w).ok);
}

// Draco is decoded whether or not fallback data is there
// (KHR_draco_mesh_compression, "Conformance"): a bufferView that holds no
// Draco data fails either way.
TEST(GltfHostileUnsupported, DracoWithoutDracoData) {
  TempDir d;
  for (bool fallback : {false, true}) {
    Builder b = triangle();
    b.j["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    b.j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"] = {
        {"bufferView", 1}, {"attributes", {{"POSITION", 0}}}};
    if (!fallback) b.j["accessors"][0].erase("bufferView");
    EXPECT_EQ(gltf_error(b, d),
              "meshes[0].primitives[0] (KHR_draco_mesh_compression, bufferViews[1]): not Draco data (no DRACO header)");
  }
}

TEST(GltfHostileUnsupported, MeshoptFallbackBufferAndGpuInstancing) {
  TempDir d;
  Builder b = triangle();
  b.j["buffers"] =
      json::array({json{{"byteLength", 44},
                        {"uri", "data:application/octet-stream;base64," + base64(b.bin + std::string(2, '\0'))}},
                   json{{"byteLength", 44}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}});
  b.j["extensionsUsed"] = {"EXT_meshopt_compression"};
  // A fallback buffer no bufferView uses: read as zeros, and the triangle as it is.
  write_file(d.file("fallback.gltf"), b.gltf_text());
  Mesh m;
  Warnings w;
  ASSERT_TRUE(litbake::load_mesh(d.file("fallback.gltf"), m, w).ok);
  EXPECT_EQ(m.triangle_count(), 1u);
  Builder c = triangle();
  c.j["extensionsUsed"] = {"EXT_mesh_gpu_instancing"};
  c.j["nodes"][0]["extensions"]["EXT_mesh_gpu_instancing"] = {{"attributes", {{"TRANSLATION", 0}}}};
  EXPECT_EQ(gltf_error(c, d), "nodes[0] uses EXT_mesh_gpu_instancing, which litbake does not read");
}

// Parts litbake does not read are parsed by tinygltf, which names what it
// rejects, or nothing.
TEST(GltfHostileUnsupported, MalformedPartsLitbakeDoesNotRead) {
  TempDir d;
  Builder b = triangle();
  b.j["cameras"] = json::array({json{{"type", "perspective"}}});
  EXPECT_EQ(gltf_error(b, d), "tinygltf could not read the file: Perspective camera description not found.");
  b.j.erase("cameras");
  b.j["skins"] = json::array({json::object()});
  EXPECT_EQ(gltf_error(b, d),
            "tinygltf could not read the file (no reason given: a part litbake does not check, such as a skin, camera "
            "or animation, is malformed)");
}

TEST(GltfHostileUnsupported, GltfOne) {
  TempDir d;
  Builder b = triangle();
  b.j["asset"]["version"] = "1.0";
  EXPECT_EQ(gltf_error(b, d), "glTF 1.0 is not supported (litbake reads glTF 2.0)");
}

TEST(GltfHostileUnsupported, SparseIndicesOutOfOrder) {
  TempDir d;
  Builder b = triangle();
  const std::size_t idx = b.bytes(std::vector<std::uint8_t>{1, 1});
  const std::size_t val = b.bytes(std::vector<float>{5, 5, 5, 6, 6, 6});
  const std::size_t iv = b.view(idx, 2), vv = b.view(val, 24);
  b.j["accessors"][0]["sparse"] = {{"count", 2},
                                   {"indices", {{"bufferView", iv}, {"componentType", kUnsignedByte}}},
                                   {"values", {{"bufferView", vv}}}};
  EXPECT_EQ(gltf_error(b, d), "accessors[0].sparse.indices: index 1 at 1 does not increase");
  b.bin[std::size_t(idx)] = 0;
  b.bin[std::size_t(idx) + 1] = 3;
  b.j.erase("buffers");
  EXPECT_EQ(gltf_error(b, d), "accessors[0].sparse.indices: index 3 at 1 is not below count 3");
  b.j.erase("buffers");
  b.j["accessors"][0]["sparse"]["count"] = 4;
  EXPECT_EQ(gltf_error(b, d), "accessors[0].sparse.count: 4 is more than 3");
}

// ---------------------------------------------------------------------------
// tests/regressions/gltf-*: each file's "//" member (its first line) says
// what went wrong before; each now fails with its reason.

TEST(GltfRegressions, InputsFailWithTheirReason) {
  const std::pair<const char*, const char*> cases[] = {
      {"gltf-accessor-count-2-62.gltf",
       "accessors[0]: 4611686018427387904 elements of 12 bytes, 12 apart from byte 0, do not fit bufferViews[0] (36 "
       "bytes)"},
      {"gltf-repeated-children-30-levels.gltf", "nodes[0].children: lists node 1 twice"},
      {"gltf-mesh-index-beyond-int.gltf", "nodes[0].mesh: 4294967296 is not an index into meshes (1 in the file)"},
      {"gltf-primitive-dropped-by-tinygltf.gltf",
       "meshes[0].primitives[1].attributes.POSITION: \"0\" is not an index into accessors (2 in the file)"},
      {"gltf-glb-bin-chunk-past-end.glb", "the GLB's BIN chunk (52 bytes) does not fit the file"},
  };
  for (const auto& [name, message] : cases) {
    const std::string path = litbake::test::project_path(std::string("tests/regressions/") + name);
    ASSERT_TRUE(fs::exists(path)) << path;
    const auto t = std::chrono::steady_clock::now();
    EXPECT_EQ(error_of(path), message) << name;
    EXPECT_LT(seconds_since(t), 2.0) << name;
    // render reads through the same code.
    litbake::BakedMesh baked;
    Warnings w;
    EXPECT_EQ(litbake::read_gltf(path, baked, w).message, message) << name;
  }
}

}  // namespace

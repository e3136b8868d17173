// tests/io/test_om_hostile.cpp: litbake's .om reader on hostile files: the
// classes that make OpenMesh 9's reader abort (docs/hand-written.md: a
// header vertex count lower than the data, 1-4-byte corruptions of a valid
// file), a face count of 0, truncations at every length, huge counts,
// and each structural check by itself on a one-triangle file built byte by
// byte. Whatever the file, the load ends with a valid mesh (mesh.h's
// promises) or a one-line message and an empty mesh.
#include <litbake/export.h>
#include <litbake/mesh.h>

#include "io/om_files.h"
#include "support/test_random.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace om = litbake::test::om;
using namespace litbake;

using om::triangle_file;

struct Loaded {
  Status status;
  Mesh mesh;
  Warnings warnings;
};

Loaded load_bytes(const litbake::test::TestDir& d, const std::string& bytes, const LoadLimits& limits = {}) {
  const std::string path = d / "hostile.om";
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
  }
  Loaded l;
  l.status = load_mesh(path, l.mesh, l.warnings, limits);
  return l;
}

// mesh.h's promises: a valid mesh, or a one-line message and an empty mesh.
std::string broken_promise(const Loaded& l) {
  if (!l.status) {
    if (l.status.message.empty() || l.status.message.find('\n') != std::string::npos) return "message: " + l.status.message;
    if (!l.mesh.positions.empty() || !l.mesh.triangles.empty()) return "a mesh after a failure";
    return "";
  }
  if (!validate_mesh(l.mesh)) return "invalid mesh";
  if (l.mesh.triangle_count() == 0 || l.mesh.triangle_source.size() != l.mesh.triangle_count()) return "no triangles";
  for (float p : l.mesh.positions)
    if (!std::isfinite(p)) return "non-finite position";
  for (std::uint32_t t : l.mesh.triangle_source)
    if (t >= l.mesh.counts.file_faces) return "triangle source beyond the faces";
  return "";
}

std::string with_byte(std::string s, std::size_t at, unsigned value) {
  s[at] = char(value);
  return s;
}

std::string with_u32(std::string s, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s[at + std::size_t(k)] = char(v >> (8 * k));
  return s;
}

TEST(OmHostile, TheHandMadeTriangleIsWhatOpenMeshReads) {
  litbake::test::TestDir d("om-hostile");
  const Loaded l = load_bytes(d, triangle_file());
  ASSERT_TRUE(l.status) << l.status.message;
  EXPECT_EQ(l.mesh.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
  const om::Read r = om::openmesh_read(d / "hostile.om");
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.faces.size(), 1u);
  EXPECT_EQ(r.faces[0], (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(r.colors, (std::vector<std::uint8_t>{0, 40, 80, 120, 160, 200, 240, 24, 64}));
  // And what litbake's writer writes for it (as OpenMesh's writer: test_om_write.cpp).
  BakedMesh b;
  b.positions = l.mesh.positions;
  b.triangles = l.mesh.triangles;
  b.colors = l.mesh.colors;
  ASSERT_TRUE(write_mesh(d / "written.om", b, WriteOptions{}));
  EXPECT_TRUE(litbake::test::slurp(d / "written.om") == triangle_file());
}

// The .om file litbake writes for a bundled mesh (the bytes OpenMesh's
// writer writes, test_om_write.cpp), with grey colours and, where asked,
// constant normals.
std::string om_file_of(const litbake::test::TestDir& d, const std::string& mesh, bool normals) {
  Mesh m;
  Warnings w;
  EXPECT_TRUE(load_mesh(litbake::test::project_path("meshes/" + mesh), m, w));
  BakedMesh b;
  b.positions = m.positions;
  b.triangles = m.triangles;
  b.colors.assign(4 * m.vertex_count(), 0.5f);
  if (normals) b.normals.assign(3 * m.vertex_count(), 0.5f);
  WriteOptions wo;
  wo.normals = normals;
  EXPECT_TRUE(write_mesh(d / (mesh + ".om"), b, wo));
  return litbake::test::slurp(d / (mesh + ".om"));
}

std::string torus_file(const litbake::test::TestDir& d) { return om_file_of(d, "torus.ply", false); }

TEST(OmHostile, HeaderVertexCountLowerThanTheData) {
  litbake::test::TestDir d("om-hostile");
  const std::string torus = torus_file(d);
  for (std::uint32_t nv : {1151u, 1000u, 576u, 3u, 1u, 0u}) {
    SCOPED_TRACE(nv);
    const Loaded l = load_bytes(d, with_u32(torus, 4, nv));
    EXPECT_FALSE(l.status);
    EXPECT_EQ(broken_promise(l), "");
  }
  const Loaded low = load_bytes(d, with_u32(torus, 4, 1151));
  EXPECT_EQ(low.status.message.rfind("chunk 1 (at byte 13830): ", 0), 0u) << low.status.message;
}

TEST(OmHostile, HeaderFaceCountZero) {
  litbake::test::TestDir d("om-hostile");
  for (const std::string& file : {torus_file(d), triangle_file()}) {
    const Loaded l = load_bytes(d, with_u32(file, 8, 0));
    EXPECT_FALSE(l.status);
    EXPECT_EQ(broken_promise(l), "");
  }
}

// Seeded corruptions of 1 to 4 bytes (random positions; a random byte, or
// one bit flipped) of three valid files: the hand-made triangle, the cube
// with vertex normals as litbake writes it, and a polygon mesh as OpenMesh
// writes it with normals, colours, face colours and a custom property.
TEST(OmHostile, SeededCorruptionsNeverCrash) {
  litbake::test::TestDir d("om-hostile");
  std::vector<std::string> files = {triangle_file(), om_file_of(d, "cube.obj", true)};
  {
    om::Quiet quiet;
    om::Poly m;
    m.request_vertex_normals();
    m.request_vertex_colors();
    m.request_face_normals();
    m.request_face_colors();
    ASSERT_TRUE(OpenMesh::IO::read_mesh(m, litbake::test::project_path("meshes/ngons.obj")));
    m.update_normals();
    OpenMesh::VPropHandleT<int> tag;
    m.add_property(tag, "tag");
    m.property(tag).set_persistent(true);
    using Options = OpenMesh::IO::Options;
    files.push_back(om::openmesh_bytes(m, Options::VertexNormal | Options::VertexColor | Options::FaceColor));
  }
  litbake::test::Rng rng(509313);
  std::size_t loaded = 0, refused = 0;
  for (const std::string& file : files) {
    ASSERT_TRUE(load_bytes(d, file).status);
    for (int round = 0; round < 400; ++round) {
      std::string bytes = file;
      const int n = rng.i(1, 4);
      for (int k = 0; k < n; ++k) {
        const std::size_t at = std::size_t(rng.i(0, int(bytes.size()) - 1));
        bytes[at] = rng.coin() ? char(rng.i(0, 255)) : char(bytes[at] ^ (1 << rng.i(0, 7)));
      }
      const Loaded l = load_bytes(d, bytes);
      ASSERT_EQ(broken_promise(l), "") << "file " << &file - files.data() << ", round " << round;
      ++(l.status ? loaded : refused);
    }
  }
  EXPECT_EQ(loaded + refused, 1200u);
  EXPECT_GT(refused, 300u);  // most corruptions break the structure
  EXPECT_GT(loaded, 50u);    // some change only values
}

// Every prefix of the triangle, and prefixes of the torus, fail.
TEST(OmHostile, TruncationsAtEveryLength) {
  litbake::test::TestDir d("om-hostile");
  const std::string tri = triangle_file();
  for (std::size_t n = 0; n < tri.size(); ++n) {
    const Loaded l = load_bytes(d, tri.substr(0, n));
    EXPECT_FALSE(l.status) << n;
    EXPECT_EQ(broken_promise(l), "") << n;
  }
  EXPECT_EQ(load_bytes(d, tri.substr(0, 10)).status.message, "truncated .om file: the header is cut short");
  EXPECT_EQ(load_bytes(d, tri.substr(0, 93)).status.message, "truncated .om file: no end marker after byte 93");
  EXPECT_EQ(load_bytes(d, tri.substr(0, 60)).status.message,
            "chunk 1 (at byte 54): truncated .om file: vertex colours: 9 bytes, 4 left");
  const std::string torus = torus_file(d);
  for (std::size_t n = 16; n < torus.size(); n += 997) EXPECT_FALSE(load_bytes(d, torus.substr(0, n)).status) << n;
}

TEST(OmHostile, HugeCounts) {
  litbake::test::TestDir d("om-hostile");
  const std::string tri = triangle_file();
  EXPECT_EQ(load_bytes(d, with_u32(tri, 4, 0xffffffffu)).status.message,
            "the .om header claims 4294967295 vertices and 1 faces, more than the file's 95 bytes can hold");
  EXPECT_EQ(load_bytes(d, with_u32(tri, 8, 0xffffffffu)).status.message,
            "the .om header claims 3 vertices and 4294967295 faces, more than the file's 95 bytes can hold");
  EXPECT_EQ(load_bytes(d, with_u32(tri, 12, 0xffffffffu)).status.message,
            "chunk 2 (at byte 65): truncated .om file: half-edge topology: 25769803770 bytes, 28 left");
  // A custom property claiming 4 GiB.
  om::Bytes custom;
  custom.text(tri.substr(0, 93)).chunk(0, 6, false, false, 0, 0, true).u8(1).text("q").u8(5).text("float");
  custom.u32(0xffffffffu).end();
  EXPECT_EQ(load_bytes(d, custom.s).status.message,
            "chunk 5 (at byte 93): truncated .om file: a custom property: 4294967295 bytes, 2 left");
  LoadLimits limits;
  limits.max_vertices = 2;
  EXPECT_EQ(load_bytes(d, tri, limits).status.message,
            "the .om header claims more vertices or faces than the load limits allow");
}

// Each check by itself, on the triangle with one thing wrong.
TEST(OmHostile, EveryStructureCheck) {
  litbake::test::TestDir d("om-hostile");
  const std::string tri = triangle_file();
  const auto message = [&](const std::string& bytes) { return load_bytes(d, bytes).status.message; };
  EXPECT_EQ(message("OFF\n"), "not an OpenMesh .om file (no \"OM\" header)");
  struct OneByte {
    std::size_t at;
    unsigned value;
    const char* message;
  };
  for (const OneByte& c : std::vector<OneByte>{
           {2, 'X', "not an OpenMesh .om file (unknown mesh kind)"},
           {3, 3 << 5, "the .om file has version 3.0; litbake reads versions up to 2.2 (OpenMesh 9's)"},
           {16, 0xa0, "chunk 0 (at byte 16): unknown chunk type 5 for vertex data"},
           {16, 0x0c, "chunk 0 (at byte 16): unknown chunk entity 3"},
           {17, 0x0e, "chunk 0 (at byte 16): vertex positions that are not 3 floats or doubles"},
           {55, 0x18, "chunk 1 (at byte 54): colours that are not 3 bytes (OpenMesh writes 8-bit RGB)"},
           {68, 9, "half-edge 0 ends at vertex 9, but the file has 3 vertices"},
           {67, 6, "half-edge 0 is followed by half-edge 6, but the file has 6 half-edges"},
           {69, 1, "half-edge 0 names face 1, but the file has 1 faces"},
           {87, 7, "vertex 0 names half-edge 7, but the file has 6 half-edges"},
           {92, 6, "face 0 names half-edge 6, but the file has 6 half-edges"},
           {92, 1, "face 0: its half-edges do not close into a cycle of its own (half-edge 1)"},
           {73, 2, "face 0: half-edge 2 is not followed by one that starts where it ends"},
           // Boundary half-edge 1 naming the face, whose cycle (4, 0, 2) does not hold it.
           {72, 0, "half-edge 1 names face 0, but that face's cycle does not hold it"},
       })
    EXPECT_EQ(message(with_byte(tri, c.at, c.value)), c.message) << "byte " << c.at;
  // A face of two half-edges: the two of edge 0-1, each the other's next.
  std::string two = with_byte(with_byte(with_byte(with_byte(tri, 92, 0), 67, 1), 70, 0), 72, 0);
  EXPECT_EQ(message(two), "face 0 has 2 corners (a face has at least 3)");
  EXPECT_EQ(message(tri.substr(0, 65) + tri.substr(85)), "the .om file has 1 faces but no half-edge topology");
  EXPECT_EQ(message(tri.substr(0, 16) + tri.substr(54)), "the .om file has 3 vertices but no positions");
  EXPECT_EQ(message(tri.substr(0, 54) + tri.substr(16)), "chunk 1 (at byte 54): a second chunk of vertex positions");
  om::Bytes nameless;
  nameless.text(tri.substr(0, 93)).chunk(0, 6, false, false, 0, 0).u32(0).end();
  EXPECT_EQ(message(nameless.s), "chunk 5 (at byte 93): a custom property without a name");
  const Loaded trailing = load_bytes(d, tri + "xyz");
  ASSERT_TRUE(trailing.status);
  ASSERT_EQ(trailing.warnings.size(), 1u);
  EXPECT_EQ(trailing.warnings[0].message, "3 bytes after the .om end marker ignored");
}

}  // namespace

// Hostile OBJ and MTL input: bytes that tinyobjloader would read otherwise
// than written (wrapped indices, BOM, lone CR line ends, NUL, vertical tab
// and form feed, numbers beyond float range or its grammar, MTL values that
// are not finite floats). Each case asserts the exact geometry or material
// read, or the exact error with its line number; a few go through the CLI.
#include <litbake/mesh.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

class ObjHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("litbake-obj-hostile-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  std::string write(const std::string& name, const std::string& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
    return p.string();
  }

  // The load's error message ("" when it succeeds).
  std::string error_of(const std::string& text, const std::string& name = "t.obj") {
    Mesh m;
    Warnings w;
    const Status s = load_obj(write(name, text), m, w);
    if (!s.ok) {
      EXPECT_EQ(m.vertex_count(), 0u) << "a failed load left a mesh";
    }
    return s.ok ? std::string() : s.message;
  }

  Mesh load_ok(const std::string& text, Warnings* warnings = nullptr, const std::string& name = "t.obj") {
    Mesh m;
    Warnings w;
    const Status s = load_obj(write(name, text), m, w);
    EXPECT_TRUE(s.ok) << s.message;
    if (warnings) *warnings = w;
    return m;
  }

  fs::path dir_;
};

const std::string kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";  // lines 1-3

std::vector<float> positions(const Mesh& m) { return m.positions; }
std::vector<std::uint32_t> triangles(const Mesh& m) { return m.triangles; }

}  // namespace

// ---- indices that tinyobjloader's atoi + int would wrap -----------------

TEST_F(ObjHostile, IndicesBeyond32BitsAreErrors) {
  // atoi reads 4294967299 as 3 (2^32 + 3), -4294967295 as 1 and
  // 99999999999999999999 as -1 (the last vertex): each a valid vertex.
  EXPECT_EQ(error_of(kTri + "f 1 2 4294967299\n"), "line 4: vertex index 4294967299 is beyond 32 bits");
  EXPECT_EQ(error_of(kTri + "f 1 2 -4294967295\n"), "line 4: vertex index -4294967295 is beyond 32 bits");
  EXPECT_EQ(error_of(kTri + "f 1 2 99999999999999999999\n"),
            "line 4: vertex index 99999999999999999999 is beyond 32 bits");
  EXPECT_EQ(error_of(kTri + "f 2147483648 1 2\n"), "line 4: vertex index 2147483648 is beyond 32 bits");
  // Normal and texture indices wrap the same way (4294967297 -> normal 1).
  EXPECT_EQ(error_of(kTri + "vn 0 0 1\nf 1//4294967297 2//1 3//1\n"), "line 5: normal index 4294967297 is beyond 32 bits");
  EXPECT_EQ(error_of(kTri + "vt 0 0\nf 1/2147483648 2/1 3/1\n"), "line 5: texture index 2147483648 is beyond 32 bits");
  // The largest 32-bit index passes that check and names no vertex.
  EXPECT_EQ(error_of(kTri + "f 1 2 2147483647\n"), "line 4: a face uses vertex index 2147483647, but the file has 3 vertices");
  EXPECT_EQ(error_of(kTri + "f 1 2 3\nf 1 2 9\n"), "line 5: a face uses vertex index 9, but the file has 3 vertices");
}

TEST_F(ObjHostile, CornersThatAreNotIntegerIndicesAreErrors) {
  // atoi reads "1.5" as 1, "2x" as 2, "+-1" as 0.
  EXPECT_EQ(error_of(kTri + "f 1.5 2 3\n"), "line 4: face corner '1.5' has an index that is not an integer");
  EXPECT_EQ(error_of(kTri + "f 1 2x 3\n"), "line 4: face corner '2x' has an index that is not an integer");
  EXPECT_EQ(error_of(kTri + "f 1 2 3/+-1\n"), "line 4: face corner '3/+-1' has an index that is not an integer");
  EXPECT_EQ(error_of(kTri + "f 1/1/1/1 2 3\n"), "line 4: face corner '1/1/1/1' is not v, v/vt, v//vn or v/vt/vn");
  EXPECT_EQ(error_of(kTri + "f 1/ 2 3\n"), "line 4: face corner '1/' is not v, v/vt, v//vn or v/vt/vn");
  EXPECT_EQ(error_of(kTri + "f /1 2 3\n"), "line 4: face corner '/1' is not v, v/vt, v//vn or v/vt/vn");
  EXPECT_EQ(error_of(kTri + "f 0 1 2\n"), "line 4: vertex index 0 in face corner '0' (OBJ indices start at 1)");
  EXPECT_EQ(error_of(kTri + "f 1 2 3 # a comment\n"),
            "line 4: a comment after a face's corners (tinyobjloader reads it as a corner)");
}

TEST_F(ObjHostile, RelativeIndices) {
  // fixIndex makes -5 with 4 vertices index -1; it said "vertex index 0".
  EXPECT_EQ(error_of(kTri + "v 1 1 0\nf -5 1 2\n"),
            "line 5: relative vertex index -5 is before the first vertex (the file has 4 vertices before this line)");
  EXPECT_EQ(error_of("f -1 -2 -3\n" + kTri),
            "line 1: relative vertex index -1 is before the first vertex (the file has 0 vertices before this line)");
  // Relative indices count back from the line they are on.
  const Mesh m = load_ok(kTri + "f -3 -2 -1\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\nf -6 -2 -1\n");
  EXPECT_EQ(triangles(m), (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 0, 4, 5}));
  // A normal index before the first normal leaves the corner without one
  // (its normal is computed), with a warning naming the line.
  Warnings w;
  const Mesh n = load_ok(kTri + "vn 0 0 1\nf 1//-2 2//1 3//1\n", &w);
  ASSERT_EQ(n.corner_normals.size(), 3u);
  EXPECT_EQ(n.corner_normals[0], kNoNormal);
  EXPECT_EQ(n.corner_normals[1], 0u);
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w.back(),
            "line 5: relative normal index -2 is before the first normal (the file has 1 normal before this line): "
            "the normal is computed");
}

// ---- line structure: BOM, CR, NUL, vertical tab, form feed --------------

TEST_F(ObjHostile, Utf8ByteOrderMarkIsNotPartOfTheFirstLine) {
  // The BOM made the first `v` an unknown statement: the face then used the
  // second, third and fourth vertices written.
  const Mesh m = load_ok("\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nv 7 7 7\nf 1 2 3\n");
  EXPECT_EQ(positions(m), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 7, 7, 7}));
  EXPECT_EQ(triangles(m), (std::vector<std::uint32_t>{0, 1, 2}));
  // ... and a first `mtllib` was dropped with its materials.
  write("bom.mtl", "\xEF\xBB\xBFnewmtl red\nKd 0.25 0.5 0.75\n");
  const Mesh t = load_ok("\xEF\xBB\xBFmtllib bom.mtl\n" + kTri + "usemtl red\nf 1 2 3\n");
  ASSERT_EQ(t.materials.size(), 1u);
  EXPECT_EQ(t.materials[0].name, "red");  // the MTL's own BOM is gone too
  EXPECT_EQ(t.materials[0].material.diffuse, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  EXPECT_EQ(t.triangle_material, (std::vector<std::int32_t>{0}));
}

TEST_F(ObjHostile, LoneCarriageReturnsEndLines) {
  // tinyobjloader ends a line at a lone CR; the check must too, or the NaN
  // hides inside the "comment" and is read as 0.
  EXPECT_EQ(error_of("#\rv nan 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r"), "line 2: vertex 1 has a non-finite coordinate ('nan')");
  // A valid CR-only file loads.
  const Mesh m = load_ok("v 0 0 0\rv 1 0 0\rv 0 1 0\rv 1 1 0\rf 1 2 4 3\r");
  EXPECT_EQ(positions(m), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  EXPECT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.counts.file_faces, 1u);
  // Mixed line ends number lines as tinyobjloader does: "\r\n" is one,
  // "\r\r\n" two (the second empty).
  EXPECT_EQ(error_of("v 0 0 0\r\nv 1 0 0\rv 0 1 0\r\r\nv 1 x 0\n"),
            "line 5: vertex 4 has a coordinate that is not a number ('x')");
  const Mesh mixed = load_ok("v 0 0 0\r\nv 1 0 0\rv 0 1 0\nf 1 2 3\r\n");
  EXPECT_EQ(positions(mixed), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(triangles(mixed), (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST_F(ObjHostile, NulBytesAreErrorsNamingTheirLine) {
  using namespace std::string_literals;
  EXPECT_EQ(error_of(kTri + "\0f 1 2 3\n"s), "line 4: NUL byte (a text file has none)");  // dropped the face
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0\0 5\nv 0 1 0\nf 1 2 3\n"s), "line 2: NUL byte (a text file has none)");  // (1, 0, 0)
  EXPECT_EQ(error_of(kTri + "# a comment \0 too\nf 1 2 3\n"s), "line 4: NUL byte (a text file has none)");
  EXPECT_EQ(error_of("v 0 0 0\rv 1 0 0\rv 0\0 1 0\rf 1 2 3\r"s), "line 3: NUL byte (a text file has none)");
}

TEST_F(ObjHostile, VerticalTabAndFormFeedAreErrorsOutsideComments) {
  const std::string msg = "vertical tab or form feed (OBJ separates tokens with spaces and tabs only)";
  EXPECT_EQ(error_of(kTri + "f 1 2\v3\n"), "line 4: " + msg);  // tinyobjloader: a face of 2, dropped
  EXPECT_EQ(error_of("v 0 0 0\n\vv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "line 2: " + msg);  // an unknown statement
  EXPECT_EQ(error_of("v 0 0 0\nv 1\f0 0\nv 0 1 0\nf 1 2 3\n"), "line 2: " + msg);  // (1, 0, 0) by luck
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv\v0 1 0\nf 1 2 3\n"), "line 3: " + msg);
  // In a comment line they are harmless.
  const Mesh m = load_ok("# page\f break\v\n" + kTri + "f 1 2 3\n");
  EXPECT_EQ(triangles(m), (std::vector<std::uint32_t>{0, 1, 2}));
}

// ---- coordinates --------------------------------------------------------

TEST_F(ObjHostile, CoordinatesBeyondFloatRangeAreErrors) {
  // tryParseDouble's int exponent overflows: 1e2147483648 read as 0.
  EXPECT_EQ(error_of("v 0 0 0\nv 1e2147483648 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 2: vertex 2 has a coordinate beyond float range ('1e2147483648')");
  EXPECT_EQ(error_of("v 0 0 0\nv 1 -1e39 0\nv 0 1 0\nf 1 2 3\n"),
            "line 2: vertex 2 has a coordinate beyond float range ('-1e39')");
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 99999999999999999999999999999999999999999\nf 1 2 3\n"),
            "line 3: vertex 3 has a coordinate beyond float range ('" + std::string(37, '9') + "...')");
  // Just above the midpoint between FLT_MAX and 2^128 rounds to inf ...
  EXPECT_EQ(error_of("v 0 0 0\nv 3.4028236e38 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 2: vertex 2 has a coordinate beyond float range ('3.4028236e38')");
  // ... just below it to FLT_MAX.
  const Mesh m = load_ok("v 0 0 0\nv 3.4028235e38 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(m.positions[3], std::numeric_limits<float>::max());
  // Colours are checked as well.
  EXPECT_EQ(error_of("v 0 0 0 1 1 1e39\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 1: vertex 1 has a value beyond float range ('1e39')");
  // Exponents tinyobjloader cannot compute (pow(5, e) leaves double range).
  EXPECT_EQ(error_of("v 0 0 0\nv 1e-2147483649 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 2: vertex 2 has a coordinate with over 100 digits or an exponent outside -300..300 ('1e-2147483649')");
  EXPECT_EQ(error_of("v 0 0 0\nv 0e500 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 2: vertex 2 has a coordinate with over 100 digits or an exponent outside -300..300 ('0e500')");
}

TEST_F(ObjHostile, CoordinatesOutsideTheNumberGrammarAreErrors) {
  // tryParseDouble keeps the prefix ("1-2" -> 1, "1.2.3" -> 1.2, "1,5" -> 1)
  // or fails to 0 ("1e", "-", ".", "0x10" -> 0).
  for (const char* tok : {"1-2", "1.2.3", "1,5", "1e", "-", ".", "0x10", "e5", "1e+", "3.1+e2", "--1", "1e5.5"}) {
    SCOPED_TRACE(tok);
    EXPECT_EQ(error_of("v 0 0 0\nv 1 " + std::string(tok) + " 0\nv 0 1 0\nf 1 2 3\n"),
              "line 2: vertex 2 has a coordinate that is not a number ('" + std::string(tok) + "')");
  }
  for (const char* tok : {"nan", "-inf", "Infinity", "1.#IND", "-1.#QNAN", "NaN"}) {
    SCOPED_TRACE(tok);
    EXPECT_EQ(error_of("v 0 0 0\nv 1 " + std::string(tok) + " 0\nv 0 1 0\nf 1 2 3\n"),
              "line 2: vertex 2 has a non-finite coordinate ('" + std::string(tok) + "')");
  }
  // The grammar's corners read exactly.
  const Mesh m = load_ok("v 5. .5 +.5e1\nv -0 1E2 2.e-1\nv 1e-50 0 007\nf 1 2 3\n");
  EXPECT_EQ(positions(m), (std::vector<float>{5.0f, 0.5f, 5.0f, -0.0f, 100.0f, 0.2f, 0.0f, 0.0f, 7.0f}));
  EXPECT_TRUE(std::signbit(m.positions[3]));
}

TEST_F(ObjHostile, VertexValueCounts) {
  // A missing coordinate was read as 0.
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n"), "line 2: vertex 2 has 2 coordinates (3 needed)");
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0 # z\nv 0 1 0\nf 1 2 3\n"), "line 2: vertex 2 has 2 coordinates (3 needed)");
  EXPECT_EQ(error_of("v\t\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "line 1: vertex 1 has 0 coordinates (3 needed)");
  EXPECT_EQ(error_of("v 0 0 0 1 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 1: vertex 1 has 5 values (x y z, x y z w or x y z r g b)");
  EXPECT_EQ(error_of("v 0 0 0 1 1 1 1\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            "line 1: vertex 1 has 7 values (x y z, x y z w or x y z r g b)");
  // x y z w: w is not used; x y z r g b: a colour; tabs separate too.
  const Mesh w = load_ok("v 0 0 0 1\nv 1 0 0 0.5\nv 0 1 0 2 # w\nf 1 2 3\n");
  EXPECT_EQ(positions(w), (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_FALSE(w.has_colors());
  const Mesh c = load_ok("v\t0 0 0 1 0 0\nv 1\t0 0\t0 1 0\nv 0 1 0 0 0 0.5 # blue\nf 1 2 3\n");
  ASSERT_TRUE(c.has_colors());
  EXPECT_EQ(c.colors, (std::vector<float>{1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 0.5f, 1}));
}

TEST_F(ObjHostile, NormalRecords) {
  // "nan" and "inf" were read as 0: (nan, 0, 1) became the usable (0, 0, 1).
  // They are NaN now: an invalid normal, replaced by the computed one.
  const Mesh m = load_ok(kTri + "vn nan 0 1\nvn 0 0 1\nf 1//1 2//2 3//2\n");
  ASSERT_EQ(m.normals.size(), 6u);
  EXPECT_TRUE(std::isnan(m.normals[0]) && std::isnan(m.normals[1]) && std::isnan(m.normals[2]));
  EXPECT_EQ(m.normals[5], 1.0f);
  EXPECT_EQ(m.counts.invalid_normals, 1u);
  const Mesh big = load_ok(kTri + "vn 0 1e39 1\nf 1//1 2//1 3//1\n");
  EXPECT_EQ(big.counts.invalid_normals, 1u);
  EXPECT_EQ(error_of(kTri + "vn 0 abc 1\nf 1//1 2//1 3//1\n"), "line 4: normal 1 has a value that is not a number ('abc')");
  EXPECT_EQ(error_of(kTri + "vn 0 1\nf 1//1 2//1 3//1\n"), "line 4: normal 1 has 2 values (3 needed)");
  EXPECT_EQ(error_of(kTri + "vn 0 0 1 0\nf 1//1 2//1 3//1\n"), "line 4: normal 1 has 4 values (3 needed)");
}

// ---- MTL ----------------------------------------------------------------

TEST_F(ObjHostile, MtlValuesThatAreNotFiniteFloatsAreErrors) {
  using namespace std::string_literals;
  const std::string obj = "mtllib m.mtl\n" + kTri + "usemtl a\nf 1 2 3\n";
  struct Case { std::string mtl, message; };
  const Case cases[] = {
      {"newmtl a\nKd nan inf -inf\n", "m.mtl line 2: Kd has a value that is not a finite float ('nan')"},
      {"newmtl a\nKa 1e39 0 0\n", "m.mtl line 2: Ka has a value that is not a finite float ('1e39')"},
      {"newmtl a\nKs 1 1 -1e39\n", "m.mtl line 2: Ks has a value that is not a finite float ('-1e39')"},
      {"newmtl a\n\n  Ns inf\n", "m.mtl line 3: Ns has a value that is not a finite float ('inf')"},
      {"newmtl a\nd nan\n", "m.mtl line 2: d has a value that is not a finite float ('nan')"},
      {"newmtl a\nTr -inf\n", "m.mtl line 2: Tr has a value that is not a finite float ('-inf')"},
      {"newmtl a\nKe -1e40 0 0\n", "m.mtl line 2: Ke has a value that is not a finite float ('-1e40')"},
      {"newmtl a\rKd 0 0 1\rKe 1e2147483648 0 0\r",
       "m.mtl line 3: Ke has a value that is not a finite float ('1e2147483648')"},
      {"newmtl a\nKd abc 1 1\n", "m.mtl line 2: Kd has a value that is not a number ('abc')"},
      {"newmtl a\nKd spectral ident.rfl\n", "m.mtl line 2: Kd has a value that is not a number ('spectral')"},
      {"newmtl a\nKd 0.5 0.2\n", "m.mtl line 2: Kd has 2 values (r g b, or one for all three)"},
      {"newmtl a\nKd # none\n", "m.mtl line 2: Kd has no value"},
      {"newmtl a\nKd 1 0\0 5\n"s, "m.mtl line 2: NUL byte (a text file has none)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.mtl);
    write("m.mtl", c.mtl);
    EXPECT_EQ(error_of(obj), c.message);
  }
}

TEST_F(ObjHostile, MtlValuesReadExactly) {
  const std::string obj = "mtllib m.mtl\n" + kTri + "v 1 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 2 4 3\n";
  // One colour value stands for r, g and b (tinyobjloader read r 0 0);
  // values after the first three (or the first one) are ignored; a term
  // before the first newmtl belongs to no material.
  write("m.mtl",
        "Kd 0.9\n"
        "newmtl a\nKa 0.1 0.2 0.3\nKd 0.5 # grey\nKs 0.25\nKe 0 0 0\nNs 200\nd 0.5\n"
        "newmtl b\nKd 0.125 0.25 0.375 1\nKe 2\nTr 0  0\nNs 10\n");
  const Mesh m = load_ok(obj);
  ASSERT_EQ(m.materials.size(), 2u);
  const Material& a = m.materials[0].material;
  EXPECT_EQ(a.ambient, glm::vec4(0.1f, 0.2f, 0.3f, 0.5f));
  EXPECT_EQ(a.diffuse, glm::vec4(0.5f, 0.5f, 0.5f, 0.5f));
  EXPECT_EQ(a.specular, glm::vec4(0.25f, 0.25f, 0.25f, 0.5f));
  EXPECT_EQ(a.emission, glm::vec4(0, 0, 0, 0.5f));
  EXPECT_EQ(a.shininess, 128.0f);  // clamped from 200
  const Material& b = m.materials[1].material;
  EXPECT_EQ(b.diffuse, glm::vec4(0.125f, 0.25f, 0.375f, 1.0f));
  EXPECT_EQ(b.emission, glm::vec4(2, 2, 2, 1));
  EXPECT_EQ(b.shininess, 10.0f);
  EXPECT_EQ(m.triangle_material, (std::vector<std::int32_t>{0, 1}));
  // An MTL without newmtl: its one (unnamed) material gets the grey too.
  write("n.mtl", "Kd 0.75\n");
  const Mesh n = load_ok("mtllib n.mtl\n" + kTri + "f 1 2 3\n");
  ASSERT_EQ(n.materials.size(), 1u);
  EXPECT_EQ(n.materials[0].material.diffuse, glm::vec4(0.75f, 0.75f, 0.75f, 1.0f));
  // CR-only line ends.
  write("cr.mtl", "newmtl a\rKd 0.25 0.5 1\r");
  const Mesh cr = load_ok("mtllib cr.mtl\r" + std::string("v 0 0 0\rv 1 0 0\rv 0 1 0\r") + "usemtl a\rf 1 2 3\r");
  ASSERT_EQ(cr.materials.size(), 1u);
  EXPECT_EQ(cr.materials[0].material.diffuse, glm::vec4(0.25f, 0.5f, 1.0f, 1.0f));
}

// ---- the CLI: one error line, exit 1, no output -------------------------

TEST_F(ObjHostile, CliRejectsHostileObjAndMtlInOneLine) {
  using namespace std::string_literals;
  write("bad.mtl", "newmtl a\nKd 0.5 nan 0.5\n");
  struct Case { std::string name, text, reason; };
  const Case cases[] = {
      {"wrap.obj", kTri + "f 1 2 4294967299\n", "line 4: vertex index 4294967299 is beyond 32 bits"},
      {"cr.obj", "#\rv nan 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r", "line 2: vertex 1 has a non-finite coordinate ('nan')"},
      {"nul.obj", kTri + "\0f 1 2 3\n"s, "line 4: NUL byte (a text file has none)"},
      {"mtl.obj", "mtllib bad.mtl\n" + kTri + "usemtl a\nf 1 2 3\n",
       "bad.mtl line 2: Kd has a value that is not a finite float ('nan')"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string in = write(c.name, c.text);
    const std::string out = (dir_ / "out.ply").string();
    const test::ChildResult r =
        test::run_child({LITBAKE_CLI, "bake", in, "-o", out}, (dir_ / "stdout").string(), (dir_ / "stderr").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_EQ(r.err, "litbake: error: " + in + ": " + c.reason + "\n");
    EXPECT_FALSE(fs::exists(out));
  }
}

// ---- the regression inputs (tests/regressions/obj-*, mtl-*) -------------

TEST(ObjHostileRegressions, InputsFailWithTheirLineOrLoadExactly) {
  struct Case { const char* file; const char* message; };
  const Case cases[] = {
      {"obj-index-beyond-32-bits.obj", "line 6: vertex index 4294967299 is beyond 32 bits"},
      {"obj-lone-cr-hides-nan.obj", "line 2: vertex 1 has a non-finite coordinate ('nan')"},
      {"obj-nul-in-vertex-line.obj", "line 4: NUL byte (a text file has none)"},
      {"obj-vertical-tab-in-face.obj",
       "line 6: vertical tab or form feed (OBJ separates tokens with spaces and tabs only)"},
      {"obj-exponent-overflow.obj", "line 4: vertex 2 has a coordinate beyond float range ('1e2147483648')"},
      {"obj-relative-index-before-first.obj",
       "line 6: relative vertex index -5 is before the first vertex (the file has 4 vertices before this line)"},
      {"mtl-nonfinite-values.obj", "mtl-nonfinite-values.mtl line 4: Kd has a value that is not a finite float ('nan')"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    Mesh m;
    Warnings w;
    const Status s = load_mesh(test::project_path(std::string("tests/regressions/") + c.file), m, w);
    EXPECT_FALSE(s.ok);
    EXPECT_EQ(s.message, c.message);
  }
  Mesh m;
  Warnings w;
  const Status s = load_mesh(test::project_path("tests/regressions/obj-utf8-bom-mtllib.obj"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.materials[0].name, "red");
  EXPECT_EQ(m.materials[0].material.diffuse, glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(m.triangle_material, (std::vector<std::int32_t>{0}));
  EXPECT_TRUE(w.empty());
}

// ---- texture coordinates, short faces, points and lines ----------------

TEST_F(ObjHostile, TextureCoordinateRecords) {
  // Texture coordinates are read now: a value that is not a finite number
  // would reach the output, so it is an error naming the record.
  EXPECT_EQ(error_of(kTri + "vt nan 0\nf 1/1 2/1 3/1\n"), "line 4: texture coordinate 1 has a non-finite value ('nan')");
  EXPECT_EQ(error_of(kTri + "vt 0 0\nvt 0 1e39\nf 1/1 2/1 3/1\n"),
            "line 5: texture coordinate 2 has a value beyond float range ('1e39')");
  EXPECT_EQ(error_of(kTri + "vt 0 x\nf 1/1 2/1 3/1\n"), "line 4: texture coordinate 1 has a value that is not a number ('x')");
  EXPECT_EQ(error_of(kTri + "vt 0 0 0 0\nf 1/1 2/1 3/1\n"), "line 4: texture coordinate 1 has 4 values (u, u v or u v w)");
  EXPECT_EQ(error_of(kTri + "vt\t\nf 1/1 2/1 3/1\n"), "line 4: texture coordinate 1 has 0 values (u, u v or u v w)");
  // u, u v and u v w read as (u, 0), (u, v), (u, v); each corner its record.
  const Mesh m = load_ok(kTri + "vt 0.25\nvt 0.5 0.75\nvt 1 0 9 # w\nf 1/1 2/2 3/3\n");
  EXPECT_EQ(m.texcoords, (std::vector<float>{0.25f, 0, 0.5f, 0.75f, 1, 0}));
  EXPECT_EQ(m.corner_texcoords, (std::vector<std::uint32_t>{0, 1, 2}));
  // A quad's triangles take the records of the corners they are.
  const Mesh q = load_ok("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
  ASSERT_EQ(q.triangle_count(), 2u);
  for (std::size_t c = 0; c < 6; ++c) EXPECT_EQ(q.corner_texcoords[c], q.triangles[c]);
}

TEST_F(ObjHostile, TextureIndicesThatNameNoRecordLeaveTheCornerWithout) {
  Warnings w;
  const Mesh m = load_ok(kTri + "vt 0 0\nf 1/1 2/-2 3/5\n", &w);
  EXPECT_EQ(m.corner_texcoords, (std::vector<std::uint32_t>{0, kNoNormal, kNoNormal}));
  ASSERT_EQ(w.size(), 2u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0], "line 5: relative texture index -2 is before the first texture coordinate (the file has 1 texture "
                  "coordinate before this line): the corner has none");
  EXPECT_EQ(w[1], "line 5: a face uses texture index 5, but the file has 1 texture coordinate: corners naming none "
                  "have no texture coordinates");
  // A normal index beyond the normals: one warning, the normal computed.
  const Mesh n = load_ok(kTri + "vn 0 0 1\nf 1//1 2//1 3//7\n", &w);
  EXPECT_EQ(n.corner_normals, (std::vector<std::uint32_t>{0, 0, kNoNormal}));
  ASSERT_EQ(w.size(), 1u) << ::testing::PrintToString(w);
  EXPECT_EQ(w[0], "line 5: a face uses normal index 7, but the file has 1 normal: corners naming none get computed normals");
}

TEST_F(ObjHostile, FacesOfFewerThanThreeCornersPointsAndLinesAreCounted) {
  Warnings w;
  const Mesh m = load_ok(kTri + "f 1 2\nf 1 2 3\np 1 2 3\nl 1 2 3\nl 2 3\n", &w);
  EXPECT_EQ(m.triangle_count(), 1u);
  EXPECT_EQ(m.counts.file_faces, 2u);             // the short face is a record
  EXPECT_EQ(m.triangle_source, (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(m.counts.skipped_elements, 1u + 3u + 2u);  // the short face, 3 points, 2 line elements
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w.back(), "6 points/lines ignored (they have no area to light)");
}

// ---- the parallel chunks -------------------------------------------------

namespace {

// An OBJ of `n` rows of quads over a grid, every face with relative indices
// and every vertex with a colour from row `colour_from` on, "\r\n" line ends
// from row `crlf_from` on, so that the chunks the parser splits a file of
// some MB into see each of them.
std::string grid_obj(int n, int colour_from, int crlf_from) {
  std::string s = "# a grid\n";
  for (int r = 0; r <= n; ++r) {
    const char* end = r >= crlf_from ? "\r\n" : "\n";
    for (int c = 0; c <= n; ++c) {
      s += "v " + std::to_string(c) + " " + std::to_string(r) + " 0.125";
      if (r >= colour_from) s += " 0.5 0.25 1";
      s += end;
    }
    if (r == 0) continue;
    s += "vt 0.5 0.5";
    s += end;
    for (int c = 0; c < n; ++c) {
      // Corners of the quad between rows r - 1 and r, counted back from the
      // last vertex written.
      const int a = -(2 * (n + 1) - c), b = a + 1, d = -(n + 1 - c), e = d + 1;
      s += "f " + std::to_string(a) + "/-1 " + std::to_string(b) + " " + std::to_string(e) + " " + std::to_string(d) + end;
    }
    if (r % 50 == 0) s += std::string("g row") + std::to_string(r) + end;
  }
  return s;
}

}  // namespace

TEST_F(ObjHostile, ChunksGiveTheSameMeshAsOneReadWould) {
  const int n = 300;  // 90,601 vertices, 90,000 quads: about 4.5 MB, several chunks
  const std::string text = grid_obj(n, 200, 150);
  ASSERT_GT(text.size(), 3u << 20);
  const Mesh m = load_ok(text);
  ASSERT_EQ(m.vertex_count(), std::size_t(n + 1) * (n + 1));
  ASSERT_EQ(m.triangle_count(), std::size_t(2) * n * n);
  // Every quad (r, c) by hand: vertices (r - 1) (n + 1) + c, +1, r (n + 1) + c + 1, r (n + 1) + c.
  std::size_t wrong = 0;
  for (int r = 1; r <= n; ++r)
    for (int c = 0; c < n; ++c) {
      const std::size_t q = std::size_t(r - 1) * n + c;
      const std::uint32_t a = std::uint32_t((r - 1) * (n + 1) + c), b = a + 1, d = std::uint32_t(r * (n + 1) + c), e = d + 1;
      const std::vector<std::uint32_t> got(m.triangles.begin() + std::ptrdiff_t(6 * q), m.triangles.begin() + std::ptrdiff_t(6 * q + 6));
      wrong += got != std::vector<std::uint32_t>{a, b, e, a, e, d};
      wrong += m.triangle_source[2 * q] != q || m.triangle_source[2 * q + 1] != q;
      wrong += m.corner_texcoords[6 * q] != std::uint32_t(r - 1) || m.corner_texcoords[6 * q + 1] != kNoNormal;
    }
  EXPECT_EQ(wrong, 0u);
  // Colours from row 200 on; white before it.
  ASSERT_TRUE(m.has_colors());
  EXPECT_EQ(m.colors[0], 1.0f);
  const std::size_t v = std::size_t(200) * (n + 1);
  EXPECT_EQ(glm::vec4(m.colors[4 * v], m.colors[4 * v + 1], m.colors[4 * v + 2], m.colors[4 * v + 3]),
            glm::vec4(0.5f, 0.25f, 1.0f, 1.0f));
  EXPECT_EQ(m.positions[3 * (m.vertex_count() - 1)], float(n));
}

TEST_F(ObjHostile, TheFirstErrorInTheFileWinsWhateverChunkHoldsIt) {
  const int n = 300;
  std::string text = grid_obj(n, 1000, 1000);
  // Lines: 1 comment, then per row r >= 1 (n + 1) v, 1 vt, n f (+1 g every
  // 50 rows); row 0 has (n + 1) v.
  const auto line_of_row = [&](int r) {
    std::size_t line = 1 + std::size_t(n + 1);
    for (int k = 1; k < r; ++k) line += std::size_t(n + 1) + 1 + std::size_t(n) + (k % 50 == 0 ? 1 : 0);
    return line;
  };
  // A word in row 280's first vertex and a relative index before the first
  // vertex in row 250's last face: row 250 comes first.
  const auto row_start = [&](int r) {
    std::size_t at = 0;
    for (std::size_t l = 1; l < line_of_row(r) + 1; ++l) at = text.find('\n', at) + 1;
    return at;
  };
  const std::size_t word = row_start(280);
  text.replace(text.find(' ', word) + 1, 1, "x");
  const std::size_t face_line = line_of_row(250) + std::size_t(n + 1) + 1 + std::size_t(n);
  std::size_t at = 0;
  for (std::size_t l = 1; l < face_line; ++l) at = text.find('\n', at) + 1;
  text.replace(at, text.find('\n', at) - at, "f -99999999 1 2");
  EXPECT_EQ(error_of(text), "line " + std::to_string(face_line) +
                                ": relative vertex index -99999999 is before the first vertex (the file has " +
                                std::to_string(251 * (n + 1)) + " vertices before this line)");
  // Without it, the word: its vertex counted over the chunks before.
  text.replace(at, text.find('\n', at) - at, "f 1 2 3");
  EXPECT_EQ(error_of(text), "line " + std::to_string(line_of_row(280) + 1) + ": vertex " +
                                std::to_string(280 * (n + 1) + 1) + " has a coordinate that is not a number ('x')");
}

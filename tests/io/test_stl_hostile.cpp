// Hostile STL files: binary against ascii decided from the bytes (a binary
// STL whose header starts with "solid" and whose facet count is off, an
// ascii STL with a UTF-8 byte order mark, CR-only line ends, NUL padding,
// UTF-16), each with its exact message or the exact geometry read, through
// load_stl, load_mesh and the CLI.
#include "support/hostile_input.h"

#include <litbake/mesh.h>

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

using namespace litbake;
using namespace std::string_literals;
using test::HostileDir;

namespace {

using Facet = std::array<float, 9>;

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}
void put_f32(std::string& s, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(s, v);
}

// A little-endian binary STL: `header` padded to 80 bytes with spaces, then
// `count` (the facets' number unless given), then the facets with a zero
// normal and attribute 0.
std::string binary_stl(const std::string& header, const std::vector<Facet>& facets, long long count = -1) {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, count < 0 ? std::uint32_t(facets.size()) : std::uint32_t(count));
  for (const Facet& f : facets) {
    for (int i = 0; i < 3; ++i) put_f32(s, 0.0f);
    for (float v : f) put_f32(s, v);
    s += "\0\0"s;
  }
  return s;
}

// Facet k: the triangle (2k,0,0) (2k+1,0,0) (2k,1,0); no two facets share
// a position, so each adds 3 vertices.
std::vector<Facet> facets(int n) {
  std::vector<Facet> f;
  for (int k = 0; k < n; ++k) {
    const float x = float(2 * k);
    f.push_back({x, 0, 0, x + 1, 0, 0, x, 1, 0});
  }
  return f;
}

std::vector<float> positions_of(int n) {
  std::vector<float> p;
  for (const Facet& f : facets(n)) p.insert(p.end(), f.begin(), f.end());
  return p;
}

std::vector<std::uint32_t> triangles_of(int n) {
  std::vector<std::uint32_t> t;
  for (std::uint32_t i = 0; i < std::uint32_t(3 * n); ++i) t.push_back(i);
  return t;
}

// facets(2) in ascii, lines ended by `eol`.
std::string ascii_stl(const std::string& eol) {
  std::string s = "solid two" + eol;
  for (const Facet& f : facets(2)) {
    s += "  facet normal 0 0 1" + eol + "    outer loop" + eol;
    for (int v = 0; v < 3; ++v)
      s += "      vertex " + std::to_string(int(f[3 * v])) + " " + std::to_string(int(f[3 * v + 1])) + " " +
           std::to_string(int(f[3 * v + 2])) + eol;
    s += "    endloop" + eol + "  endfacet" + eol;
  }
  return s + "endsolid two" + eol;
}

struct Loaded {
  Status status;
  Mesh mesh;
  Warnings warnings;
};

Loaded stl(const std::string& path) {
  Loaded l;
  l.status = load_stl(path, l.mesh, l.warnings);
  return l;
}

Loaded mesh(const std::string& path) {
  Loaded l;
  l.status = load_mesh(path, l.mesh, l.warnings);
  return l;
}

const std::string kBinaryData =
    "binary data in an ascii STL after facet 2 (or a binary STL whose size does not match its facet count)";

}  // namespace

// ---- binary STLs whose header starts with "solid" ---------------------------

TEST(StlHostile, SolidHeaderWithWrongCountSaysSo) {
  HostileDir dir("stl-count");
  struct Case {
    const char* what;
    std::string bytes;
    std::string error;
  };
  std::string stray = binary_stl("solid three", facets(2), 3) + std::string(20, '\x01');
  const std::vector<Case> cases{
      {"5 claimed, 4 held", binary_stl("solid five", facets(4), 5),
       "binary STL header says 5 facets but the file holds 4 (284 bytes)"},
      {"1 claimed, none held", binary_stl("solid one", {}, 1),
       "binary STL header says 1 facet but the file holds 0 (84 bytes)"},
      {"3 claimed, 2 and 20 bytes held", stray, "binary STL header says 3 facets but the file holds 2 (204 bytes)"},
      {"blanks before solid", binary_stl("   solid x", facets(1), 2),
       "binary STL header says 2 facets but the file holds 1 (134 bytes)"},
      {"upper case SOLID", binary_stl("SOLID X", facets(6), 7),
       "binary STL header says 7 facets but the file holds 6 (384 bytes)"},
      {"solid alone, count 1000", binary_stl("solid", facets(3), 1000),
       "binary STL header says 1000 facets but the file holds 3 (234 bytes)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string path = dir.write("b.stl", c.bytes);
    const Loaded a = stl(path);
    EXPECT_FALSE(a.status.ok);
    EXPECT_EQ(a.status.message, c.error);
    EXPECT_EQ(a.mesh.vertex_count(), 0u);
    // load_mesh passes it on (not "no faces to bake", which reading it as
    // ascii would give: the "solid" line would swallow the binary bytes).
    const Loaded b = mesh(path);
    EXPECT_EQ(b.status.message, c.error);
    // Sniffed by content: the same.
    EXPECT_EQ(mesh(dir.write("b.bin", c.bytes)).status.message, c.error);
  }
}

TEST(StlHostile, SolidHeaderBinaryThatFitsLoads) {
  HostileDir dir("stl-fits");
  // Exact size.
  Loaded a = stl(dir.write("exact.stl", binary_stl("solid exact", facets(3))));
  ASSERT_TRUE(a.status.ok) << a.status.message;
  EXPECT_EQ(a.mesh.positions, positions_of(3));
  EXPECT_EQ(a.mesh.triangles, triangles_of(3));
  EXPECT_EQ(a.mesh.counts.file_faces, 3u);
  EXPECT_TRUE(a.warnings.empty());
  // One facet more than the count: the count's facets, and a warning.
  a = stl(dir.write("more.stl", binary_stl("solid more", facets(3), 2)));
  ASSERT_TRUE(a.status.ok) << a.status.message;
  EXPECT_EQ(a.mesh.positions, positions_of(2));
  EXPECT_EQ(a.mesh.triangles, triangles_of(2));
  ASSERT_EQ(a.warnings.size(), 1u);
  // 84 + 3 * 50 = 234 bytes: 3 whole facets.
  EXPECT_EQ(a.warnings[0], "binary STL header says 2 facets but the file holds 3 facets (234 bytes); only the first 2 "
                           "were read");
  a = stl(dir.write("one.stl", binary_stl("solid one", facets(2), 1)));
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_EQ(a.warnings[0], "binary STL header says 1 facet but the file holds 2 facets (184 bytes); only the first 1 "
                           "were read");
  EXPECT_EQ(a.mesh.triangles, triangles_of(1));
  // Bytes that are no whole facet: named as bytes.
  a = stl(dir.write("tail.stl", binary_stl("solid tail", facets(2)) + "1234567"));
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_EQ(a.warnings[0], "7 bytes after the last binary STL facet were ignored");
  // A header that is all "solid ..." text up to byte 80 and a zero count: an
  // empty binary STL (no faces to bake, which is true).
  a = stl(dir.write("empty.stl", binary_stl("solid " + std::string(74, 'x'), {})));
  ASSERT_TRUE(a.status.ok) << a.status.message;
  EXPECT_EQ(a.mesh.triangle_count(), 0u);
  EXPECT_EQ(mesh(dir / "empty.stl").status.message, "no faces to bake (the file has no polygons)");
}

TEST(StlHostile, TruncatedBinaryWithoutSolid) {
  HostileDir dir("stl-trunc");
  std::string t = binary_stl("exported by x", facets(2));
  t.resize(t.size() - 10);
  EXPECT_EQ(stl(dir.write("t.stl", t)).status.message, "truncated binary STL: 1 of 2 facets read");
  EXPECT_EQ(stl(dir.write("t0.stl", binary_stl("", {}, 4))).status.message,
            "truncated binary STL: 0 of 4 facets read");
}

// ---- ascii STLs ---------------------------------------------------------------

TEST(StlHostile, AsciiLineEndsAndByteOrderMark) {
  HostileDir dir("stl-ascii");
  const std::string bom = "\xEF\xBB\xBF";
  const std::vector<std::pair<const char*, std::string>> files{
      {"LF", ascii_stl("\n")},
      {"byte order mark", bom + ascii_stl("\n")},
      {"byte order mark, CRLF", bom + ascii_stl("\r\n")},
      {"byte order mark, blank line first", bom + "\n" + ascii_stl("\n")},
      {"CR-only", ascii_stl("\r")},
      {"byte order mark, CR-only", bom + ascii_stl("\r")},
      {"CRLF", ascii_stl("\r\n")},
  };
  for (const auto& [what, bytes] : files) {
    SCOPED_TRACE(what);
    for (const char* name : {"a.stl", "a.txt"}) {  // by extension, and sniffed
      const Loaded a = mesh(dir.write(name, bytes));
      ASSERT_TRUE(a.status.ok) << name << ": " << a.status.message;
      EXPECT_EQ(a.mesh.positions, positions_of(2));
      EXPECT_EQ(a.mesh.triangles, triangles_of(2));
      EXPECT_EQ(a.mesh.counts.file_faces, 2u);
      EXPECT_TRUE(a.warnings.empty()) << a.warnings.front().message;
    }
  }
}

TEST(StlHostile, AsciiWithBinaryBytes) {
  HostileDir dir("stl-bin");
  struct Case {
    const char* what;
    std::string bytes;
    std::string error;
  };
  const std::string solid_line_error =
      "binary data in the 'solid' line of an ascii STL (or a binary STL whose size does not match its facet "
      "count)";
  const std::vector<Case> cases{
      {"NUL padding after endsolid's line", ascii_stl("\n") + std::string(40, '\0'), kBinaryData},
      {"NUL padding on endsolid's line",
       ascii_stl("\n").substr(0, ascii_stl("\n").size() - 1) + std::string(40, '\0'),
       "binary data in the 'endsolid' line of an ascii STL (or a binary STL whose size does not match its facet "
       "count)"},
      {"a control byte between facets",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
       "\x02\nendsolid x\n",
       "binary data in an ascii STL after facet 1 (or a binary STL whose size does not match its facet count)"},
      // Under 84 bytes: no binary reading fits, and the "solid" line holds
      // binary bytes.
      {"short solid with NULs", "solid \0\0\0\0\0\0\0\0\0\0"s, solid_line_error},
      {"short solid with a count", "solid x\x05\x00\x00\x00\n"s, solid_line_error},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const Loaded a = stl(dir.write("a.stl", c.bytes));
    EXPECT_FALSE(a.status.ok);
    EXPECT_EQ(a.status.message, c.error);
    EXPECT_EQ(mesh(dir / "a.stl").status.message, c.error);
  }
}

TEST(StlHostile, NeitherReadingFits) {
  HostileDir dir("stl-neither");
  // Text without "solid": the count is bytes 80..83 of the text.
  const std::string text = ascii_stl("\n").substr(std::string("solid two\n").size());
  ASSERT_GE(text.size(), 84u);
  const std::uint32_t count = std::uint32_t(std::uint8_t(text[80])) | std::uint32_t(std::uint8_t(text[81])) << 8 |
                              std::uint32_t(std::uint8_t(text[82])) << 16 |
                              std::uint32_t(std::uint8_t(text[83])) << 24;
  EXPECT_EQ(stl(dir.write("t.stl", text)).status.message,
            "not an STL file: text without the 'solid' keyword of an ascii STL, and as a binary STL its header says " +
                std::to_string(count) + " facets but the file holds " + std::to_string((text.size() - 84) / 50) +
                " (" + std::to_string(text.size()) + " bytes)");
  EXPECT_EQ(stl(dir.write("tiny.stl", "tiny")).status.message,
            "not an STL file: 4 bytes, too short for a binary STL (84 bytes or more), and no 'solid' keyword (ascii "
            "STL)");
  EXPECT_EQ(stl(dir.write("short.stl", std::string(83, '\0'))).status.message,
            "not an STL file: 83 bytes, too short for a binary STL (84 bytes or more), and no 'solid' keyword (ascii "
            "STL)");
  const std::string utf16 =
      "UTF-16 text (it starts with a UTF-16 byte order mark); an ascii STL must be ASCII or UTF-8";
  std::string le = "\xFF\xFE";
  for (char c : ascii_stl("\n")) le += std::string(1, c) + '\0';
  EXPECT_EQ(stl(dir.write("le.stl", le)).status.message, utf16);
  std::string be = "\xFE\xFF";
  for (char c : ascii_stl("\n")) be += std::string(1, '\0') + c;
  EXPECT_EQ(stl(dir.write("be.stl", be)).status.message, utf16);
}

// ---- the regression inputs -----------------------------------------------------

TEST(StlHostile, RegressionFiles) {
  const Loaded a = mesh(test::project_path("tests/regressions/stl-solid-header-binary-count-too-high.stl"));
  EXPECT_EQ(a.status.message, "binary STL header says 5 facets but the file holds 4 (284 bytes)");
  const Loaded b = mesh(test::project_path("tests/regressions/stl-ascii-with-utf8-bom.stl"));
  ASSERT_TRUE(b.status.ok) << b.status.message;
  EXPECT_EQ(b.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}));
  EXPECT_EQ(b.mesh.triangles, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2}));
  const Loaded c = mesh(test::project_path("tests/regressions/stl-ascii-cr-only-lines.stl"));
  ASSERT_TRUE(c.status.ok) << c.status.message;
  EXPECT_EQ(c.mesh.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(c.mesh.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
}

// ---- the command line ------------------------------------------------------------

TEST(StlHostile, Cli) {
  HostileDir dir("stl-cli");
  std::filesystem::create_directories(dir / "out");
  const std::string bad = dir.write("five.stl", binary_stl("solid five", facets(4), 5));
  test::ChildResult r = test::run_cli({"bake", bad, "-o", dir / "out/lit.ply", "-q"}, dir / "err");
  test::expect_cli_error(r, bad, "binary STL header says 5 facets but the file holds 4 (284 bytes)");
  r = test::run_cli({"info", bad}, dir / "err");
  test::expect_cli_error(r, bad, "binary STL header says 5 facets but the file holds 4 (284 bytes)");
  const std::string pad = dir.write("pad.stl", ascii_stl("\n") + std::string(40, '\0'));
  r = test::run_cli({"bake", pad, "-o", dir / "out/lit.ply", "-q"}, dir / "err");
  test::expect_cli_error(r, pad, kBinaryData);
  EXPECT_TRUE(test::listing(dir / "out").empty());
  // The byte order mark file bakes: 2 facets in, 2 faces out.
  const std::string bom = dir.write("bom.stl", "\xEF\xBB\xBF" + ascii_stl("\r\n"));
  r = test::run_cli({"bake", bom, "-o", dir / "out/lit.ply", "-q"}, dir / "err");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  Mesh out;
  Warnings w;
  ASSERT_TRUE(load_mesh(dir / "out/lit.ply", out, w).ok);
  EXPECT_EQ(out.triangle_count(), 2u);
}

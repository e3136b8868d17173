// Every line the CLI prints stays one line and names the real problem
// (docs/robustness.md, "One line, whatever a name holds" and "Memory a
// command line asks for"): control characters in file names and in a
// file's text are escaped (escape_controls, status.h), and a bake whose
// options ask for more memory than the process may use is refused before
// it allocates, naming the input, the option and the estimate.
#include <litbake/scene.h>
#include <litbake/status.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using litbake::escape_controls;
using litbake::test::ChildResult;
using litbake::test::TestDir;

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

TEST(EscapeControls, EveryControlCharacterAndNothingElse) {
  EXPECT_EQ(escape_controls("bad\nname.ply"), "bad\\nname.ply");
  EXPECT_EQ(escape_controls("a\rb\tc"), "a\\rb\\tc");
  EXPECT_EQ(escape_controls(std::string("\x1b[31mred\x7f\0", 10)), "\\x1b[31mred\\x7f\\x00");
  EXPECT_EQ(escape_controls("\xc2\x9b" "2J"), "\\u009b2J");  // C1 CSI in UTF-8
  EXPECT_EQ(escape_controls("caf\xc3\xa9 \xe2\x82\xac \\n"), "caf\xc3\xa9 \xe2\x82\xac \\n");  // UTF-8 and a backslash kept
  EXPECT_EQ(escape_controls("\xc2\xa0"), "\xc2\xa0");  // U+00A0 is no control
  EXPECT_EQ(escape_controls(""), "");
}

// A library message is one line whatever the input held: Status::error and
// Warning keep their text as escape_controls shows it, and escaping twice
// (the CLI's shown) changes nothing more.
TEST(EscapeControls, EveryLibraryMessageIsOneLine) {
  EXPECT_EQ(litbake::Status::error("key \"a\nb\"").message, "key \"a\\nb\"");
  EXPECT_EQ(litbake::Warning("x\x1b[2J").message, "x\\x1b[2J");
  EXPECT_EQ(litbake::Warning("lib.mtl", "a\rb").message, "a\\rb");
  EXPECT_EQ(escape_controls(litbake::Status::error("a\tb").message), "a\\tb");
  // A scene key holding a newline (a JSON escape) is named in one line.
  litbake::Scene s;
  const litbake::Status st = litbake::parse_scene(R"({"lights": [{"constant_attenuati\n": 1}]})", s);
  ASSERT_FALSE(st.ok);
  EXPECT_EQ(st.message.find('\n'), std::string::npos) << st.message;
  EXPECT_NE(st.message.find("lights[0].constant_attenuati\\n"), std::string::npos) << st.message;
}

// The one error line of a file whose name holds a newline and an escape.
TEST(CliMessages, AFileNameWithControlCharactersGivesOneLine) {
  TestDir d("cli-messages");
  const std::string bad = d / "bad\nname\x1b[2J.ply";
  write_file(bad, "ply\nformat ascii 1.0\nelement vertex 1\n");
  const ChildResult r = litbake::test::run_cli(d, {"bake", bad, "-o", d / "out.ply", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("litbake: error: " + d.path.string() + "/bad\\nname\\x1b[2J.ply: ", 0), 0u) << r.err;
  // info and render name it the same way.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"info", bad}, {"render", bad, "-o", d / "p.png", "-q"}}) {
    const ChildResult i = litbake::test::run_cli(d, args);
    EXPECT_EQ(i.exit_code, 1);
    EXPECT_EQ(i.err.rfind("litbake: error: " + d.path.string() + "/bad\\nname\\x1b[2J.ply: ", 0), 0u) << i.err;
    EXPECT_EQ(std::count(i.err.begin(), i.err.end(), '\n'), 1) << i.err;
  }
}

// A warning from a file's text (an MTL library name holding an escape
// sequence and a bell) and the summary line: no raw control byte.
TEST(CliMessages, WarningsAndSummariesAreEscapedToo) {
  TestDir d("cli-messages");
  const std::string obj = d / "tri\tangle.obj";
  write_file(obj, "mtllib evil\x1b]0;title\x07.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const ChildResult r = litbake::test::run_cli(d, {"bake", obj, "-o", d / "o\x01ut.ply"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\x07'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\x01'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(".mtl is not found or not a regular file: its materials are not read\n"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("litbake: baked " + d.path.string() + "/tri\\tangle.obj -> " + d.path.string() +
                       "/o\\x01ut.ply\n"),
            std::string::npos)
      << r.err;
}

// gen: inputs: info describes the generated mesh (icosphere level 1:
// 10 * 4 + 2 = 42 vertices, 20 * 4 = 80 triangles); render, which draws a
// file's colours, refuses one as a usage error saying why, not "no such file".
TEST(CliMessages, GeneratedInputsInInfoAndRender) {
  TestDir d("cli-messages");
  const ChildResult i = litbake::test::run_cli(d, {"info", "gen:icosphere:1"});
  EXPECT_EQ(i.exit_code, 0) << i.err;
  EXPECT_NE(i.out.find("  vertices:              42\n"), std::string::npos) << i.out;
  EXPECT_NE(i.out.find("  faces:                 80 (80 triangles, 0 polygons triangulated)\n"), std::string::npos)
      << i.out;
  const ChildResult bad = litbake::test::run_cli(d, {"info", "gen:icosphere:4294967298"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err.rfind("litbake: error: gen:icosphere:4294967298: ", 0), 0u) << bad.err;
  const ChildResult r = litbake::test::run_cli(d, {"render", "gen:icosphere:1", "-o", d / "p.png"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "litbake: error: INPUT: render draws a mesh file's colours; gen:icosphere:1 is a generated mesh, "
                   "which has none (bake it to a file first) (see litbake render --help)\n");
  EXPECT_FALSE(std::filesystem::exists(d / "p.png"));
}

// A grid of 20 x 20 unit squares, two triangles each: 800 triangles of
// equal area.
std::string grid_obj() {
  std::string s;
  for (int y = 0; y <= 20; ++y)
    for (int x = 0; x <= 20; ++x) s += "v " + std::to_string(x) + " " + std::to_string(y) + " 0\n";
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      const int a = y * 21 + x + 1, b = a + 1, c = a + 22, e = a + 21;
      s += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n";
      s += "f " + std::to_string(a) + " " + std::to_string(c) + " " + std::to_string(e) + "\n";
    }
  return s;
}

// The issue's examples, refinement to 2^31 vertices and an error density of
// 1e6, and a fit at that density on a file: refused at once, before any
// allocation, naming the input and the option; exit 1, nothing written.
// The child's address space is limited to 8 GiB (not under ASan, whose
// shadow memory needs more), so that the estimates exceed what it may use
// on any machine.
TEST(CliMessages, MemoryTheOptionsAskForIsRefusedBeforeAllocating) {
  TestDir d("cli-messages");
  const std::string out = d / "out.ply", grid = d / "grid.obj";
  write_file(grid, grid_obj());
  struct Case {
    std::vector<std::string> args;
    std::string start;
  };
  // The uv sphere 16x32: 960 triangles; k = 1000 at density 1e6 for the mean
  // area, more or less for the others: 2882514240 samples (surface_samples).
  // The grid: k = 1000 for each of its 800 triangles, 3 k^2 samples each.
  const Case cases[] = {
      {{"bake", "gen:uvsphere:16x32", "-o", out, "--max-error", "0.01", "--max-vertices", "2147483648", "-q"},
       "litbake: error: gen:uvsphere:16x32: --max-vertices: 2147483648: refinement up to that many vertices "
       "(4294967292 triangles, "},
      {{"bake", "gen:uvsphere:16x32", "-o", out, "--error-density", "1000000", "--measure-error", "-q"},
       "litbake: error: gen:uvsphere:16x32: --error-density: 1000000: 2882514240 surface samples on this "
       "mesh's 960 triangles asks for about 104 GB of memory, and "},
      {{"bake", grid, "-o", out, "--error-density", "1000000", "--fit", "least-squares", "-q"},
       "litbake: error: " + grid + ": --error-density: 1000000: 2400000000 surface samples on this mesh's 800 "
       "triangles asks for about 86 GB of memory, and "},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = c.args;
    argv.insert(argv.begin(), LITBAKE_CLI);
    const auto t0 = std::chrono::steady_clock::now();
    const ChildResult r = litbake::test::run_child(argv, d / "stdout.txt", d / "stderr.txt", [] {
      if (litbake::test::kAddressSanitizer) return;
      const rlimit limit{rlim_t(8) << 30, rlim_t(8) << 30};
      ::setrlimit(RLIMIT_AS, &limit);
    });
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err.rfind(c.start, 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

}  // namespace

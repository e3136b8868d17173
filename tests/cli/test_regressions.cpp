// Regression tests: one per bug that the corpus run or the fuzzers found.
// Each input is a file under tests/regressions/ named after the
// bug; the file's first lines say what went wrong. Inputs named
// fuzz_<target>-<id> are libFuzzer finds, replayed by the ctest tests
// fuzz_replay.<target> (fuzz/CMakeLists.txt).
#include <litbake/bake.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

std::string regression(const std::string& name) { return test::project_path("tests/regressions/" + name); }

using test::slurp;

}  // namespace

// Corpus: assimp OBJ/box_longline.obj (one 936-vertex face) lost 768 of its
// 944 triangles: tinyobjloader's unsigned char face sizes wrap at 256.
TEST(Regressions, ObjFaceWith300Vertices) {
  Mesh m;
  Warnings w;
  const Status s = load_mesh(regression("obj-face-with-300-vertices.obj"), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.counts.file_faces, 2u);
  EXPECT_EQ(m.triangle_count(), 298u + 1u);
  // The triangle after the long face has its own vertices, not the long face's.
  EXPECT_EQ(m.triangles[3 * 298], 300u);
  EXPECT_EQ(m.triangles[3 * 298 + 2], 302u);
  EXPECT_EQ(m.triangle_source[298], 1u);
}

// Corpus: tinyobjloader/test-nan.obj loaded, its nan/inf coordinates read as 0.
TEST(Regressions, ObjNaNCoordinatesAreAnError) {
  Mesh m;
  Warnings w;
  const Status s = load_mesh(regression("obj-nan-coordinates.obj"), m, w);
  ASSERT_FALSE(s.ok);
  EXPECT_EQ(s.message, "line 5: vertex 3 has a non-finite coordinate ('nan')");
  LITBAKE_REQUIRE_SHARED(nan, "tinyobjloader/test-nan.obj");
  const Status t = load_mesh(nan, m, w);
  ASSERT_FALSE(t.ok);
  EXPECT_NE(t.message.find("non-finite coordinate"), std::string::npos) << t.message;
}

// A word where a coordinate belongs was read as 0 by tinyobjloader.
TEST(Regressions, ObjWordAsCoordinateIsAnError) {
  Mesh m;
  Warnings w;
  const Status s = load_mesh(regression("obj-word-as-coordinate.obj"), m, w);
  ASSERT_FALSE(s.ok);
  EXPECT_EQ(s.message, "line 4: vertex 2 has a coordinate that is not a number ('blah')");
}

// Corpus: assimp OBJ/regr01.obj and box_mat_with_spaces.obj have Latin-1
// material names; `info --json` threw nlohmann's type_error 316 and exited 1
// with a message that did not name the file. The JSON now replaces the
// invalid bytes.
TEST(Regressions, InfoJsonWithLatin1MaterialName) {
  const std::string in = regression("mtl-latin1-material-name.obj");
  const std::string out = (fs::temp_directory_path() / ("litbake-regr-" + std::to_string(::getpid()) + ".json")).string();
  const std::string cmd = std::string(LITBAKE_CLI) + " info --json '" + in + "' > '" + out + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("\"materials\""), std::string::npos) << slurp(out);
  fs::remove(out);
  // The bake's --stats JSON quotes warnings the same way.
  BakeReport r;
  r.warnings.push_back("material \xfc");
  EXPECT_NO_THROW((void)r.to_json());
}

// libFuzzer finds (tests/regressions/fuzz_<target>-*) are replayed by the
// ctest tests fuzz_replay.<target>: the fuzz target itself with a plain main()
// (fuzz/replay_main.cpp), so each find runs through the checks that found it.

// fuzz_obj: an `mtllib` that names a FIFO (or /dev/stdin, ../../dev/zero)
// made tinyobjloader's material reader block or read without end. Now only
// regular files are read as material libraries; the OBJ loads with a warning.
TEST(Regressions, ObjMtllibThatIsNotARegularFile) {
  const fs::path dir = fs::temp_directory_path() / ("litbake-regr-fifo-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo.mtl").c_str(), 0600), 0);
  {
    std::ofstream f(dir / "m.obj");
    f << "mtllib fifo.mtl\nmtllib ../../../../../../../../dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  Mesh m;
  Warnings w;
  const Status s = load_mesh((dir / "m.obj").string(), m, w);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_EQ(m.triangle_count(), 1u);
  bool warned = false;
  for (const Warning& x : w) warned = warned || x.message.find("not a regular file") != std::string::npos;
  EXPECT_TRUE(warned);
  fs::remove_all(dir);
}

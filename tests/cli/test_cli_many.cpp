// `bake` with several inputs and --output-dir, generated inputs, the light rig
// and --camera from the command line, and --max-warnings.
#include "support/test_support.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using litbake::test::ChildResult;
using litbake::test::project_path;

namespace {

struct Dir : litbake::test::TestDir {
  Dir() : TestDir("many") {}
};

ChildResult cli(const Dir& d, std::vector<std::string> args) { return litbake::test::run_cli(d, std::move(args)); }

std::size_t count(const std::string& s, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t p = s.find(needle); p != std::string::npos; p = s.find(needle, p + 1)) ++n;
  return n;
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> e;
  if (fs::is_directory(dir))
    for (const auto& it : fs::directory_iterator(dir)) e.push_back(it.path().filename().string());
  std::sort(e.begin(), e.end());
  return e;
}

TEST(CliMany, ThreeInputsOneBroken) {
  Dir d;
  fs::copy_file(project_path("meshes/torus.ply"), d / "a.ply");
  fs::copy_file(project_path("meshes/torus.ply"), d / "c.ply");
  std::ofstream(d / "b.obj") << "v 0 0 0\nf 1 2 3\n";  // face indices past the one vertex
  const ChildResult r = cli(d, {"bake", d / "a.ply", d / "b.obj", d / "c.ply", "--output-dir", d / "out"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(listing(d.path / "out"), (std::vector<std::string>{"a.ply", "c.ply"}));
  EXPECT_EQ(count(r.err, "litbake: error: "), 1u) << r.err;
  EXPECT_EQ(count(r.err, "litbake: error: " + (d / "b.obj") + ": "), 1u) << r.err;
  EXPECT_EQ(count(r.err, "litbake: baked "), 3u) << r.err;  // two summaries and the last line
  EXPECT_NE(r.err.find("litbake: baked 2 of 3 files\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.substr(r.err.size() - 28), "litbake: baked 2 of 3 files\n");
}

TEST(CliMany, AllOkFormatGlbAndGenerated) {
  Dir d;
  fs::copy_file(project_path("meshes/torus.ply"), d / "a.ply");
  const ChildResult r =
      cli(d, {"bake", d / "a.ply", "gen:icosphere:2", "--output-dir", d / "out", "--format", "glb", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(listing(d.path / "out"), (std::vector<std::string>{"a.glb", "icosphere-2.glb"}));
  EXPECT_EQ(r.err, "litbake: baked 2 of 2 files\n");
}

TEST(CliMany, SameStemIsRefusedBeforeAnyWork) {
  Dir d;
  fs::create_directories(d.path / "x");
  fs::copy_file(project_path("meshes/torus.ply"), d / "a.ply");
  fs::copy_file(project_path("meshes/torus.ply"), d / "x/a.ply");
  const ChildResult r = cli(d, {"bake", d / "a.ply", d / "x/a.ply", "--output-dir", d / "out"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(count(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find("litbake: error: "), std::string::npos) << r.err;
  EXPECT_TRUE(listing(d.path / "out").empty());
}

TEST(CliMany, OutputChoiceIsAUsageError) {
  Dir d;
  fs::copy_file(project_path("meshes/torus.ply"), d / "a.ply");
  EXPECT_EQ(cli(d, {"bake", d / "a.ply", d / "a.ply"}).exit_code, 2);  // neither -o nor --output-dir
  EXPECT_EQ(cli(d, {"bake", d / "a.ply", "gen:icosphere:1", "-o", d / "x.ply"}).exit_code, 2);
  EXPECT_EQ(cli(d, {"bake", d / "a.ply", "-o", d / "x.ply", "--output-dir", d / "o"}).exit_code, 2);
  EXPECT_FALSE(fs::exists(d / "x.ply"));
}

TEST(CliMany, GeneratedRigAndCamera) {
  Dir d;
  ChildResult r = cli(d, {"bake", "gen:uvsphere:16x32", "-o", d / "s.ply", "--lights", "auto", "--up", "z", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "s.ply"));
  r = cli(d, {"bake", "gen:torus:24x12", "-o", d / "t.obj", "--camera", "0,0,5,0,0,0,0,1,0", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = cli(d, {"bake", "gen:cube:3", "-o", d / "c.ply"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("unknown generated mesh"), std::string::npos) << r.err;
  r = cli(d, {"bake", "gen:icosphere:1", "-o", d / "c.ply", "--up", "w"});
  EXPECT_EQ(r.exit_code, 2);
  r = cli(d, {"bake", "gen:icosphere:1", "-o", d / "c.ply", "--camera", "0,0,0,0,0,0,0,1,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--camera: eye and target must differ"), std::string::npos) << r.err;
}

// An OBJ with a point warns once ("1 points/lines ignored"); --max-warnings 0
// prints only the count of the rest.
TEST(CliMany, MaxWarnings) {
  Dir d;
  std::ofstream(d / "w.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\np 1\n";
  ChildResult r = cli(d, {"bake", d / "w.obj", "-o", d / "w.ply"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count(r.err, "litbake: warning: "), 1u) << r.err;
  EXPECT_NE(r.err.find("points/lines ignored"), std::string::npos) << r.err;
  r = cli(d, {"bake", d / "w.obj", "-o", d / "w2.ply", "--max-warnings", "0", "--no-progress"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count(r.err, "litbake: warning: "), 1u) << r.err;
  EXPECT_NE(r.err.find("litbake: warning: " + (d / "w.obj") + ": ... and 1 more warnings\n"), std::string::npos)
      << r.err;
}

// Each warning line names the file it is about: the MTL's own problems its
// path, a missing MTL the OBJ (whose mtllib line names it), once.
TEST(CliMany, WarningsNameTheFileTheyAreAbout) {
  Dir d;
  std::ofstream(d / "dt.mtl") << "newmtl a\nd 1\nTr 0\nnewmtl b\nd 1\nTr 0\n";
  std::ofstream(d / "m.obj") << "mtllib dt.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
  std::ofstream(d / "n.obj") << "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n";
  // The library's warning names the library; what PLY output does not keep
  // of the OBJ names the OBJ.
  ChildResult r = cli(d, {"bake", d / "m.obj", "-o", d / "m.ply", "--no-progress"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count(r.err, "litbake: warning: "), 2u) << r.err;
  EXPECT_NE(r.err.find("litbake: warning: " + (d / "dt.mtl") + ": both `d` and `Tr` given for 2 materials"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("litbake: warning: " + (d / "m.obj") +
                       ": PLY output does not keep from the input: 1 usemtl line (a material use) and the material "
                       "library dt.mtl\n"),
            std::string::npos)
      << r.err;
  r = cli(d, {"bake", d / "n.obj", "-o", d / "n.ply", "--no-progress"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count(r.err, "litbake: warning: "), 2u) << r.err;
  EXPECT_NE(r.err.find("litbake: warning: " + (d / "n.obj") +
                       ": material library gone.mtl is not found or not a regular file: 'a' uses the default material\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("litbake: warning: " + (d / "n.obj") +
                       ": PLY output does not keep from the input: 1 usemtl line (a material use)\n"),
            std::string::npos)
      << r.err;
}

// compare takes the rig and the warning/progress options too.
TEST(CliMany, CompareWithTheRig) {
  Dir d;
  const ChildResult r = cli(d, {"compare", "gen:icosphere:2", "-o", d / "cmp", "--lights", "auto", "--up", "z",
                                "--max-warnings", "0", "--no-progress", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "cmp/sheet.png"));
}

}  // namespace

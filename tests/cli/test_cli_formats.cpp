// The formats through the program: info, render and compare read every
// format litbake reads (.om included), and the help of bake, info, render
// and compare lists the formats of the table (litbake/formats.h).
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using litbake::test::run_cli;
using litbake::test::slurp;
using litbake::test::TestDir;

// The torus baked once with its normals, written in every format litbake
// writes: the same vertices, triangles and 8-bit colours in each.
std::vector<std::string> baked_torus(const TestDir& d) {
  std::vector<std::string> paths;
  for (const char* ext : {"ply", "obj", "gltf", "glb", "om"}) {
    paths.push_back(d / (std::string("torus.") + ext));
    const auto r = run_cli(d, {"bake", litbake::test::project_path("meshes/torus.ply"), "-o", paths.back(),
                               "--write-normals", "-q", "--scene", litbake::test::project_path("scenes/shiny.json")});
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  return paths;
}

TEST(CliFormats, InfoReadsEveryFormat) {
  TestDir d("cli-formats");
  for (const std::string& path : baked_torus(d)) {
    SCOPED_TRACE(path);
    const auto r = run_cli(d, {"info", "--json", path});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["vertices"], 1152);  // meshes/torus.ply: 1152 vertices, 2304 triangles, closed
    EXPECT_EQ(j["triangles"], 2304);
    EXPECT_EQ(j["boundary_edges"], 0);
    EXPECT_EQ(j["colors"], true);
    EXPECT_EQ(j["normals"], true);  // --write-normals: every format here carries them
  }
}

// The .om torus draws as the PLY torus: the same mesh and 8-bit colours
// (the PLY's alpha is 255, the .om's none: 1).
TEST(CliFormats, RenderReadsOm) {
  TestDir d("cli-formats");
  const auto paths = baked_torus(d);
  for (const char* ext : {"ply", "om"}) {
    const auto r = run_cli(d, {"render", d / (std::string("torus.") + ext), "-o", d / (std::string(ext) + ".png"),
                               "--size", "64x48", "--threads", "2", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const std::string ply = slurp(d / "ply.png");
  EXPECT_FALSE(ply.empty());
  EXPECT_TRUE(slurp(d / "om.png") == ply);
}

// compare on the .om torus gives the pictures it gives on the PLY torus (the
// two sheets also carry the input's name as their title).
TEST(CliFormats, CompareReadsOm) {
  TestDir d("cli-formats");
  baked_torus(d);
  for (const char* ext : {"ply", "om"}) {
    const auto r = run_cli(d, {"compare", d / (std::string("torus.") + ext), "-o", d / (std::string("report-") + ext),
                               "--size", "48x36", "--threads", "2", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::size_t pictures = 0;
  for (const auto& e : fs::directory_iterator(d / "report-ply")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".png" || name.ends_with("sheet.png")) continue;
    EXPECT_TRUE(slurp(d / ("report-om/" + name)) == slurp(e.path().string())) << name;
    ++pictures;
  }
  EXPECT_GT(pictures, 5u);
}

TEST(CliFormats, HelpListsTheFormats) {
  TestDir d("cli-formats");
  const std::string read = ".obj, .ply, .off, .stl, .gltf, .glb or .om";
  const auto help = [&](const std::string& command) {
    const auto r = run_cli(d, {command, "--help"});
    EXPECT_EQ(r.exit_code, 0);
    return r.out;
  };
  const std::string bake = help("bake");
  EXPECT_NE(bake.find("Input meshes (" + read + ")"), std::string::npos) << bake;
  EXPECT_NE(bake.find("Output mesh (.obj, .ply, .gltf, .glb or .om)"), std::string::npos) << bake;
  EXPECT_NE(bake.find("{obj,ply,gltf,glb,om}"), std::string::npos) << bake;
  EXPECT_NE(help("info").find("Input mesh (" + read + ")"), std::string::npos);
  EXPECT_NE(help("compare").find("Input mesh (" + read + ")"), std::string::npos);
  EXPECT_NE(help("render").find("Mesh with vertex colours (.obj, .ply, .off, .gltf, .glb or .om; .stl drawn grey)"),
            std::string::npos);
}

TEST(CliFormats, UnknownFormatsNameTheTable) {
  TestDir d("cli-formats");
  auto r = run_cli(d, {"bake", litbake::test::project_path("meshes/cube.obj"), "-o", d / "out.xyz", "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "litbake: error: " + (d / "out.xyz") +
                       ": unknown output format (expected .obj, .ply, .gltf, .glb or .om)\n");
  { std::ofstream(d / "mesh.xyz") << "hello\n"; }
  r = run_cli(d, {"info", d / "mesh.xyz"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "litbake: error: " + (d / "mesh.xyz") +
                       ": unknown mesh format (expected .obj, .ply, .off, .stl, .gltf, .glb or .om)\n");
}

}  // namespace

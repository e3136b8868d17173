// Options that cannot change the output print one warning line each
// ("litbake: warning: ..."), and the run still bakes; the AO options'
// outputs (--ao-mode, --write-ao to glTF, --ao-to-alpha) from the program.
#include "support/test_support.h"

#include <litbake/mesh.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using litbake::test::ChildResult;
using litbake::test::slurp;

namespace {

// One Dir per test: the folder its outputs go to.
struct Dir : litbake::test::TestDir {
  Dir() : TestDir("idle") {}
};

ChildResult bake(const Dir& d, std::vector<std::string> args) {
  args.insert(args.begin(), {"bake", litbake::test::project_path("meshes/torus.ply")});
  return litbake::test::run_cli(d, std::move(args));
}

// The "litbake: warning: " lines of stderr that contain `needle`.
std::size_t warning_lines(const std::string& err, const std::string& needle) {
  std::size_t n = 0, at = 0;
  while (at < err.size()) {
    std::size_t end = err.find('\n', at);
    if (end == std::string::npos) end = err.size();
    const std::string line = err.substr(at, end - at);
    if (line.rfind("litbake: warning: ", 0) == 0 && line.find(needle) != std::string::npos) ++n;
    at = end + 1;
  }
  return n;
}

// Baking with `given` warns `warning` once (and still bakes); with any one of
// `uses` added, nothing is said about the option.
void expect_idle_unless(const Dir& d, const std::vector<std::string>& given, const std::string& warning,
                        const std::vector<std::vector<std::string>>& uses) {
  std::vector<std::string> args = {"-o", d / "t.ply"};
  args.insert(args.end(), given.begin(), given.end());
  ChildResult r = bake(d, args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, warning), 1u) << r.err;
  for (const std::vector<std::string>& use : uses) {
    std::vector<std::string> used = args;
    used.insert(used.end(), use.begin(), use.end());
    r = bake(d, used);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(warning_lines(r.err, given[0]), 0u) << use[0] << ": " << r.err;
  }
}

}  // namespace

TEST(CliIdleOptions, CreaseAngleWithoutCreaseShading) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "t.ply", "--crease-angle", "40"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--crease-angle has no effect without --shading crease"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--crease-angle", "40", "--shading", "crease"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--crease-angle"), 0u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--crease-angle", "40", "-q"});  // -q prints nothing but errors
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(CliIdleOptions, ShadowSamplesWithoutShadowsOrAreaLights) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "t.ply", "--shadow-samples", "8"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--shadow-samples has no effect without --shadows"), 1u) << r.err;
  // The default scene's light 0 is a point (directional) light: one ray.
  r = bake(d, {"-o", d / "t.ply", "--shadow-samples", "8", "--shadows"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--shadow-samples has no effect: no light of the scene has an \"area\""), 1u)
      << r.err;
  // A scene with a sphere light uses them.
  std::ofstream(d / "area.json") << R"({"lights": [{"position": [0, 0, 3, 1], "diffuse": [1, 1, 1, 1],
                                        "area": {"shape": "sphere", "radius": 0.5}}]})";
  r = bake(d, {"-o", d / "t.ply", "--shadow-samples", "8", "--shadows", "--scene", d / "area.json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--shadow-samples"), 0u) << r.err;
  // Without --shadow-samples on the command line, nothing is said.
  r = bake(d, {"-o", d / "t.ply", "--shadows"});
  EXPECT_EQ(warning_lines(r.err, "--shadow-samples"), 0u) << r.err;
}

TEST(CliIdleOptions, WriteAoToObjWarnsAndGltfCarriesIt) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "t.obj", "--ao", "4", "--write-ao"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--write-ao has no effect on OBJ output"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.obj", "--ao", "4", "--ao-to-alpha"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--ao-to-alpha has no effect on OBJ output"), 1u) << r.err;
  r = bake(d, {"--output-dir", d / "out", "--format", "obj", "--ao", "4", "--write-ao"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--write-ao has no effect on OBJ output"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.om", "--ao", "4", "--write-ao"});  // an error where OpenMesh is not built: said once
  EXPECT_EQ(warning_lines(r.err, "--write-ao has no effect on .om output"), 1u) << r.err;
  for (const char* name : {"t.ply", "t.gltf", "t.glb"}) {
    r = bake(d, {"-o", d / name, "--ao", "4", "--write-ao"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(warning_lines(r.err, "--write-ao"), 0u) << name << ": " << r.err;
  }
  EXPECT_NE(slurp(d / "t.gltf").find("\"_AO\""), std::string::npos);
  EXPECT_NE(slurp(d / "t.glb").find("\"_AO\""), std::string::npos);  // the GLB's JSON chunk
}

TEST(CliIdleOptions, AoWithBlackAmbientWarnsOnce) {
  Dir d;
  std::ofstream(d / "dark.json") << R"({"light_model": {"ambient": [0, 0, 0, 1]}})";
  const std::string mesh = litbake::test::project_path("meshes/torus.ply");
  ChildResult r = bake(d, {"-o", d / "t.ply", "--ao", "4", "--scene", d / "dark.json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, mesh + ": ambient occlusion has no visible effect"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--ao", "4", "--scene", d / "dark.json", "--ao-mode", "full"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "no visible effect"), 0u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--ao", "4"});  // the default scene's ambient is 0.2 * 0.2
  EXPECT_EQ(warning_lines(r.err, "no visible effect"), 0u) << r.err;
}

TEST(CliIdleOptions, AoModeAndAlphaNeedAo) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "t.ply", "--ao-mode", "full"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--ao-mode full has no effect without --ao N"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--ao-to-alpha"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--ao-to-alpha: needs --ao > 0"), std::string::npos) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--ao-mode", "half", "--ao", "4"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// --ao-mode full from the program: every channel of the --ao-to-alpha file
// (float colours) is the AO-free bake's times the alpha (the AO factor), up
// to the 8-bit rounding of the AO-free file: |round(255 c) / 255 - c| a <= 0.5 / 255.
TEST(CliIdleOptions, FullModeIsThePlainColourTimesAo) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "plain.ply"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = bake(d, {"-o", d / "full.ply", "--ao", "16", "--ao-distance", "inf", "--ao-mode", "full", "--ao-to-alpha",
               "--colors", "float"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  litbake::Mesh plain, full;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::load_mesh(d / "plain.ply", plain, w).ok);
  ASSERT_TRUE(litbake::load_mesh(d / "full.ply", full, w).ok);
  ASSERT_EQ(plain.vertex_count(), full.vertex_count());
  ASSERT_EQ(plain.colors.size(), full.colors.size());
  float min_ao = 1.0f;
  for (std::size_t v = 0; v < plain.vertex_count(); ++v) {
    const float ao = full.colors[4 * v + 3];
    min_ao = std::min(min_ao, ao);
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(full.colors[4 * v + c], plain.colors[4 * v + c] * ao, 0.5f / 255.0f + 1e-6f) << "vertex " << v;
  }
  EXPECT_LT(min_ao, 0.7f);
}

TEST(CliIdleOptions, FitSmoothingWithoutTheFit) {
  Dir d;
  ChildResult r = bake(d, {"-o", d / "t.ply", "--fit-smoothing", "1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--fit-smoothing has no effect without --fit least-squares"), 1u) << r.err;
  r = bake(d, {"-o", d / "t.ply", "--fit-smoothing", "1", "--fit", "least-squares"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--fit-smoothing"), 0u) << r.err;
  for (const char* bad : {"-1", "nan", "inf"}) {
    r = bake(d, {"-o", d / "t.ply", "--fit", "least-squares", "--fit-smoothing", bad});
    EXPECT_EQ(r.exit_code, 2) << bad << " " << r.err;
  }
}

TEST(CliIdleOptions, MaxVerticesWithoutMaxError) {
  Dir d;
  expect_idle_unless(d, {"--max-vertices", "5000"}, "--max-vertices has no effect without --max-error",
                     {{"--max-error", "50"}});
}

TEST(CliIdleOptions, ErrorDensityWithoutAMeasureOrAFit) {
  Dir d;
  expect_idle_unless(d, {"--error-density", "2"},
                     "--error-density has no effect without --measure-error, --fit least-squares or --max-error",
                     {{"--measure-error"}, {"--fit", "least-squares"}, {"--max-error", "50"}});
}

TEST(CliIdleOptions, UpWithoutTheRig) {
  Dir d;
  // A scene's rig takes --up too.
  std::ofstream(d / "rig.json") << R"({"rig": "auto"})";
  expect_idle_unless(d, {"--up", "z"}, "--up has no effect without --lights auto",
                     {{"--lights", "auto"}, {"--scene", d / "rig.json"}});
  // compare says it too.
  const ChildResult r = litbake::test::run_cli(d, {"compare", "gen:icosphere:1", "-o", d / "cmp", "--size", "32x24", "--up", "z",
                                 "--no-progress"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(warning_lines(r.err, "--up has no effect without --lights auto"), 1u) << r.err;
}

// The CLI as a front end over the option vocabulary (include/litbake/options.h):
// a bad value of any bake option is a usage error (exit 2) in one line that
// names the option with the library's rule, before any work and before any
// narrowing (4294967297 is not 1); gen: sizes are range-checked the same
// way; --format with -o is refused; --stats with --output-dir writes one
// JSON file for the batch; --camera, --lights auto and --up are the
// library's (scene_for_bake), so they give the bytes of the scene that says
// the same; the summary's stages come in pipeline order.
#include "support/test_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using litbake::test::ChildResult;
using litbake::test::project_path;
using litbake::test::slurp;

namespace {

struct Dir : litbake::test::TestDir {
  Dir() : TestDir("options") {}
};

ChildResult cli(const Dir& d, std::vector<std::string> args) { return litbake::test::run_cli(d, std::move(args)); }

std::size_t lines(const std::string& s) { return std::size_t(std::count(s.begin(), s.end(), '\n')); }

// A usage error: exit 2, one line "litbake: error: <option>: ... (see litbake <command> --help)".
void expect_usage_error(const ChildResult& r, const std::string& option, const std::string& command) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("litbake: error: " + option + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("(see litbake " + command + " --help)\n"), std::string::npos) << r.err;
}

}  // namespace

TEST(CliOptions, BakeNumbersAreCheckedByTheirRuleBeforeNarrowing) {
  Dir d;
  const std::string mesh = project_path("meshes/cube.obj");
  // {arguments, the option named, the message after "<option>: "}.
  const std::vector<std::tuple<std::vector<std::string>, std::string, std::string>> cases = {
      {{"--max-error", "nan"}, "--max-error",
       "must be 0 (off) or a positive number of 8-bit steps up to 255, got nan"},
      {{"--max-error", "-1"}, "--max-error", "must be 0 (off) or a positive number of 8-bit steps up to 255, got -1"},
      {{"--error-density", "nan", "--measure-error"}, "--error-density",
       "must be a positive number up to 1e6 (sub-triangles per triangle), got nan"},
      {{"--error-density", "0", "--measure-error"}, "--error-density",
       "must be a positive number up to 1e6 (sub-triangles per triangle), got 0"},
      {{"--fit-smoothing", "inf", "--fit", "least-squares"}, "--fit-smoothing", "must be a number from 0 to 1e6, got inf"},
      {{"--threads", "4294967297"}, "--threads", "must be from 0 (all cores) to 1024, got 4294967297"},
      {{"--threads", "1.5"}, "--threads", "must be from 0 (all cores) to 1024, got 1.5"},
      {{"--shadows", "--shadow-samples", "0"}, "--shadow-samples", "must be from 1 to 1048576 rays, got 0"},
      {{"--shadows", "--shadow-samples", "4294967297"}, "--shadow-samples",
       "must be from 1 to 1048576 rays, got 4294967297"},
      {{"--ao", "-1"}, "--ao", "must be from 0 (off) to 1048576 rays, got -1"},
      {{"--ao", "2.5"}, "--ao", "must be from 0 (off) to 1048576 rays, got 2.5"},
      {{"--ao", "4", "--ao-distance", "0"}, "--ao-distance",
       "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf, got 0"},
      {{"--max-error", "1", "--max-vertices", "0"}, "--max-vertices", "must be from 1 to 2147483648, got 0"},
      {{"--max-error", "1", "--max-vertices", "-1"}, "--max-vertices", "must be from 1 to 2147483648, got -1"},
      {{"--max-error", "1", "--max-vertices", "18446744073709551617"}, "--max-vertices",
       "must be from 1 to 2147483648, got 1.8446744073709552e+19"},
      {{"--lights", "auto", "--up", "w"}, "--up", "must be x, y, z, -x, -y or -z"},
      {{"--camera", "0,0,1,0,0,1,0,1,0"}, "--camera",
       "eye and target must differ and up must not be parallel to the view direction"},
      {{"--camera", "0,0,1,0,0,-1"}, "--camera", "expected 9 finite numbers eye,target,up, got '0,0,1,0,0,-1'"},
      {{"--write-ao"}, "--write-ao", "needs --ao > 0"},
      {{"--hdr"}, "--hdr", "keeps values outside [0, 1], which needs --colors float"},
  };
  for (const auto& [args, option, message] : cases) {
    std::vector<std::string> argv = {"bake", mesh, "-o", d / "x.ply"};
    argv.insert(argv.end(), args.begin(), args.end());
    SCOPED_TRACE(args[args.size() - 1]);
    const ChildResult r = cli(d, argv);
    expect_usage_error(r, option, "bake");
    EXPECT_EQ(r.err, "litbake: error: " + option + ": " + message + " (see litbake bake --help)\n");
    EXPECT_FALSE(fs::exists(d / "x.ply"));
  }
}

TEST(CliOptions, CompareAndRenderNumbersAreUsageErrors) {
  Dir d;
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--crease-angle", "nan"},
                                               {"--crease-angle", "-5"},
                                               {"--measure-error", "--error-density", "nan"},
                                               {"--threads", "-1"},
                                               {"--lights", "auto", "--up", "q"}}) {
    std::vector<std::string> argv = {"compare", "gen:icosphere:1", "-o", d / "cmp", "--size", "32x24"};
    argv.insert(argv.end(), args.begin(), args.end());
    const ChildResult r = cli(d, argv);
    expect_usage_error(r, args[args.size() - 2], "compare");
    EXPECT_FALSE(fs::exists(d / "cmp"));
  }
  const ChildResult r = cli(d, {"render", project_path("meshes/torus.ply"), "-o", d / "x.png", "--threads", "4294967296"});
  expect_usage_error(r, "--threads", "render");
  EXPECT_EQ(r.err,
            "litbake: error: --threads: must be from 0 (all cores) to 1024, got 4294967296 (see litbake render --help)\n");
}

TEST(CliOptions, ChoicesAreTheVocabularysNames) {
  Dir d;
  const std::string mesh = project_path("meshes/cube.obj");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--shading", "gouraud"}, {"--normals", "weighted"}, {"--fit", "lsq"},
        {"--kernel", "avx"}, {"--ao-mode", "half"}, {"--colors", "half"}, {"--lights", "rig"}}) {
    const ChildResult r = cli(d, {"bake", mesh, "-o", d / "x.ply", args[0], args[1]});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(args[0]), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(args[1]), std::string::npos) << r.err;
  }
  // Every name the vocabulary has is accepted.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--shading", "crease"}, {"--normals", "max"}, {"--fit", "least-squares"},
        {"--kernel", "scalar"}, {"--ao-mode", "full"}, {"--colors", "float"}, {"--lights", "auto"}}) {
    const ChildResult r = cli(d, {"bake", mesh, "-o", d / "x.ply", args[0], args[1], "-q"});
    EXPECT_EQ(r.exit_code, 0) << args[0] << " " << r.err;
  }
  EXPECT_EQ(cli(d, {"render", d / "x.ply", "-o", d / "x.png", "--projection", "fisheye"}).exit_code, 2);
  EXPECT_EQ(cli(d, {"render", d / "x.ply", "-o", d / "x.png", "--projection", "ortho", "-q"}).exit_code, 0);
}

// gen: sizes are read without narrowing: 4294967298 is not 2.
TEST(CliOptions, GeneratedSizesAreRangeChecked) {
  Dir d;
  for (const char* spec : {"gen:icosphere:4294967298", "gen:icosphere:9", "gen:icosphere:-1", "gen:icosphere:+2",
                           "gen:icosphere: 2", "gen:icosphere:2x", "gen:uvsphere:4294967298x16",
                           "gen:uvsphere:16x4294967299", "gen:uvsphere:1x16", "gen:uvsphere:16x2", "gen:torus:3x",
                           "gen:torus:4097x3", "gen:torus:x3", "gen:torus:8x8x8"}) {
    const ChildResult r = cli(d, {"bake", spec, "-o", d / "x.ply"});
    EXPECT_EQ(r.exit_code, 1) << spec << ": " << r.err;
    EXPECT_EQ(r.err.rfind(std::string("litbake: error: ") + spec + ": unknown generated mesh", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(d / "x.ply")) << spec;
  }
  // The smallest sizes, and a leading zero, are sizes: {spec, its triangles}.
  for (const auto& [spec, triangles] : {std::pair{"gen:icosphere:02", 320},  // 20 * 4^2
                                        std::pair{"gen:uvsphere:2x3", 6},    // two caps of 3
                                        std::pair{"gen:torus:3x3", 18}}) {   // 3 x 3 quads
    const ChildResult r = cli(d, {"bake", spec, "-o", d / "x.ply", "-q", "--stats", d / "s.json"});
    ASSERT_EQ(r.exit_code, 0) << spec << ": " << r.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(d / "s.json"))["counts"]["input_triangles"], triangles) << spec;
  }
}

TEST(CliOptions, FormatWithAnOutputIsRefusedNamingBoth) {
  Dir d;
  const ChildResult r = cli(d, {"bake", project_path("meshes/cube.obj"), "-o", d / "x.ply", "--format", "obj"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err, "litbake: error: --format obj applies to --output-dir only: with -o " + (d / "x.ply") +
                       " the output's name picks the format (see litbake bake --help)\n");
  EXPECT_FALSE(fs::exists(d / "x.ply"));
}

// --stats with --output-dir: {"files": [{"input", "output", "report" | "error"}]},
// each report the one a bake of that input alone writes.
TEST(CliOptions, BatchStatsHoldEveryFile) {
  Dir d;
  fs::copy_file(project_path("meshes/torus.ply"), d / "a.ply");
  std::ofstream(d / "b.obj") << "v 0 0 0\nf 1 2 3\n";  // a face past the one vertex
  const ChildResult r = cli(d, {"bake", d / "a.ply", d / "b.obj", "gen:torus:6x4", "--output-dir", d / "out",
                                "--stats", d / "stats.json", "--shading", "flat", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const nlohmann::json stats = nlohmann::json::parse(slurp(d / "stats.json"));
  ASSERT_EQ(stats["files"].size(), 3u) << stats.dump();
  const nlohmann::json& a = stats["files"][0];
  EXPECT_EQ(a["input"], d / "a.ply");
  EXPECT_EQ(a["output"], d / "out/a.ply");
  EXPECT_EQ(a.count("error"), 0u);
  const ChildResult alone = cli(d, {"bake", d / "a.ply", "-o", d / "alone.ply", "--stats", d / "alone.json",
                                    "--shading", "flat", "-q"});
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  const nlohmann::json single = nlohmann::json::parse(slurp(d / "alone.json"));
  EXPECT_EQ(a["report"]["counts"], single["counts"]);
  EXPECT_EQ(a["report"]["counts"]["output_vertices"], 3 * 2304);  // flat: 3 per triangle
  const nlohmann::json& b = stats["files"][1];
  EXPECT_EQ(b["output"], d / "out/b.ply");
  EXPECT_EQ(b.count("report"), 0u);
  EXPECT_EQ(b["error"].get<std::string>().rfind(d / "b.obj" + ": ", 0), 0u) << b.dump();
  EXPECT_NE(r.err.find("litbake: error: " + b["error"].get<std::string>() + "\n"), std::string::npos) << r.err;
  EXPECT_EQ(stats["files"][2]["input"], "gen:torus:6x4");
  EXPECT_EQ(stats["files"][2]["report"]["counts"]["input_triangles"], 48);
  // The stats file is an output like the others: it may not be an input.
  const ChildResult onto = cli(d, {"bake", d / "a.ply", "--output-dir", d / "out2", "--stats", d / "a.ply", "-q"});
  EXPECT_EQ(onto.exit_code, 1);
  EXPECT_NE(onto.err.find("--stats: refusing to overwrite the input file"), std::string::npos) << onto.err;
}

// --lights auto is the scene's {"rig": "auto"}, and --camera the scene's
// "camera" (a viewer: two-sided faces each show one side), byte for byte.
TEST(CliOptions, LightsUpAndCameraAreTheScenesKeys) {
  Dir d;
  const std::string torus = project_path("meshes/torus.ply");
  std::ofstream(d / "rig.json") << R"({"rig": {"up": "z"}})";
  ChildResult r = cli(d, {"bake", torus, "-o", d / "flag.ply", "--lights", "auto", "--up", "z", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = cli(d, {"bake", torus, "-o", d / "scene.ply", "--scene", d / "rig.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(d / "flag.ply"), slurp(d / "scene.ply"));
  r = cli(d, {"bake", torus, "-o", d / "y.ply", "--lights", "auto", "-q"});
  EXPECT_NE(slurp(d / "y.ply"), slurp(d / "flag.ply"));  // the up axis moves the rig

  const std::string plane = project_path("meshes/plane.ply");
  std::ofstream(d / "view.json") << R"({"light_model": {"two_side": true},
                                       "camera": {"eye": [0, 1, 3], "target": [0, 0, 0], "up": [0, 1, 0]}})";
  std::ofstream(d / "two.json") << R"({"light_model": {"two_side": true}})";
  r = cli(d, {"bake", plane, "-o", d / "cam.ply", "--scene", d / "two.json", "--camera", "0,1,3,0,0,0,0,1,0",
              "--stats", d / "cam.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("without a viewer"), std::string::npos) << r.err;
  r = cli(d, {"bake", plane, "-o", d / "view.ply", "--scene", d / "view.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(d / "cam.ply"), slurp(d / "view.ply"));
  EXPECT_EQ(nlohmann::json::parse(slurp(d / "cam.json"))["counts"]["output_faces"], 512);  // not 2 x 512
}

// The summary's stage line: the stages that ran, with the stage list's
// labels, in pipeline order.
TEST(CliOptions, SummaryStagesInPipelineOrder) {
  Dir d;
  const ChildResult r = cli(d, {"bake", project_path("meshes/sphere-over-plane.obj"), "-o", d / "x.ply", "--ao", "2",
                                "--fit", "least-squares", "--measure-error", "--error-density", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t at = r.err.find("  stages:   ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
  std::size_t last = 0;
  for (const char* label : {"load ", "normals ", "rays ", "shade ", "fit ", "fit solve ", "error ", "write "}) {
    const std::size_t p = line.find(std::string(label), last);
    ASSERT_NE(p, std::string::npos) << label << " in " << line;
    last = p + 1;
  }
  EXPECT_EQ(line.find("refine"), std::string::npos) << line;
}

// End-to-end runs of the litbake program: outputs, summaries, error messages
// and exit codes.
#include "support/test_support.h"

#include <litbake/mesh.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code = -1;
  std::string out;  // stdout + stderr
};

CliRun run(const std::string& args) {
  const std::string cmd = std::string(LITBAKE_CLI) + " " + args + " 2>&1";
  CliRun r;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path tmp() {
  const fs::path d = fs::temp_directory_path() / ("litbake-cli-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

std::string cube() { return litbake::test::project_path("meshes/cube.obj"); }

}  // namespace

TEST(Cli, VersionAndHelp) {
  CliRun r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("litbake 1."), std::string::npos);
  r = run("bake --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--shading"), std::string::npos);
  r = run("info --help");
  EXPECT_EQ(r.code, 0);
}

TEST(Cli, BakeWritesPlyAndObjWithSummaryAndStats) {
  const fs::path d = tmp();
  CliRun r = run("bake " + cube() + " -o " + (d / "c.ply").string() + " --stats " + (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("faces:"), std::string::npos);
  EXPECT_NE(r.out.find("stages:"), std::string::npos);
  std::ifstream sj(d / "s.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
  EXPECT_EQ(j["counts"]["input_faces"], 6);
  EXPECT_EQ(j["counts"]["output_faces"], 12);
  EXPECT_TRUE(j["counts"].contains("output_vertices"));
  EXPECT_TRUE(j["counts"].contains("degenerate_faces"));
  for (const char* s : {"load", "normals", "shade", "write"}) EXPECT_TRUE(j["stages"].contains(s)) << s;
  EXPECT_FALSE(j["stages"].contains("rays"));
  litbake::Mesh m;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::load_mesh((d / "c.ply").string(), m, w).ok);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_TRUE(m.has_colors());

  r = run("bake " + cube() + " -o " + (d / "c.obj").string() + " --shading flat -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << r.out;
  ASSERT_TRUE(litbake::load_mesh((d / "c.obj").string(), m, w).ok);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_EQ(m.vertex_count(), 36u);
  fs::remove_all(d);
}

// --noise: the summary's noise lines and the --stats objects for each
// adaptive term, and the refusal where no term takes rays.
TEST(Cli, NoiseIsReportedPerTermAndNeedsATermToBound) {
  const fs::path d = tmp();
  const std::string mesh = litbake::test::project_path("meshes/sphere-over-plane.obj");
  const std::string area = litbake::test::project_path("scenes/cornellbox-area.json");
  CliRun r = run("bake " + mesh + " -o " + (d / "a.ply").string() + " --scene " + area +
                 " --shadows --ao 8 --bounces 1 --bounce-samples 8 --noise 4 --max-samples 64 --stats " +
                 (d / "s.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* line : {"noise:    AO standard error", "noise:    soft shadows standard error",
                           "noise:    bounce gathering standard error"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  std::ifstream sj(d / "s.json");
  const nlohmann::json j = nlohmann::json::parse(sj);
  for (const char* key : {"ao_noise", "shadow_noise", "gather_noise"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    for (const char* q : {"p50", "p90", "p99", "max"}) EXPECT_TRUE(j[key].contains(q)) << key << " " << q;
    EXPECT_LE(j[key]["p50"].get<double>(), j[key]["max"].get<double>()) << key;
  }
  // The cap holds every vertex's gather to 64 rays.
  EXPECT_LE(j["counts"]["bounce_rays"].get<std::uint64_t>(), 64u * j["counts"]["output_vertices"].get<std::uint64_t>());
  r = run("bake " + mesh + " -o " + (d / "b.ply").string() + " --noise 4");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--noise: needs --ao N, --shadows or --bounces N"), std::string::npos) << r.out;
  fs::remove_all(d);
}

TEST(Cli, ErrorsAreOneLineWithFileAndExitCode) {
  const fs::path d = tmp();
  // Missing input.
  CliRun r = run("bake /nonexistent/x.obj -o " + (d / "o.ply").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "litbake: error: /nonexistent/x.obj: no such file\n");
  // Bad JSON.
  std::ofstream(d / "bad.json") << "{ \"lights\": [ ";
  r = run("bake " + cube() + " -o " + (d / "o.ply").string() + " --scene " + (d / "bad.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out.rfind("litbake: error: " + (d / "bad.json").string() + ": invalid JSON", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  // Unknown key.
  std::ofstream(d / "key.json") << R"({"material": {"colour": [1,1,1,1]}})";
  r = run("bake " + cube() + " -o " + (d / "o.ply").string() + " --scene " + (d / "key.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("material.colour: unknown key"), std::string::npos) << r.out;
  // Out of range.
  std::ofstream(d / "range.json") << R"({"lights": [{"spot_cutoff": 120}]})";
  r = run("bake " + cube() + " -o " + (d / "o.ply").string() + " --scene " + (d / "range.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("lights[0].spot_cutoff: must be in [0, 90] or 180, got 120"), std::string::npos) << r.out;
  // Unwritable output.
  r = run("bake " + cube() + " -o /nonexistent-dir/o.ply");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out.rfind("litbake: error: /nonexistent-dir/o.ply: ", 0), 0u) << r.out;
  // Unknown output format.
  r = run("bake " + cube() + " -o " + (d / "o.xyz").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("unknown output format"), std::string::npos);
  // Usage errors exit 2.
  r = run("bake " + cube());
  EXPECT_EQ(r.code, 2);
  r = run("bake " + cube() + " -o x.ply --shading shiny");
  EXPECT_EQ(r.code, 2);
  r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(d / "o.ply"));
  fs::remove_all(d);
}

TEST(Cli, NeverOverwritesTheInputWithoutForce) {
  const fs::path d = tmp();
  fs::copy_file(cube(), d / "in.obj", fs::copy_options::overwrite_existing);
  const auto before = fs::file_size(d / "in.obj");
  CliRun r = run("bake " + (d / "in.obj").string() + " -o " + (d / "in.obj").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("refusing to overwrite the input"), std::string::npos);
  EXPECT_EQ(fs::file_size(d / "in.obj"), before);
  r = run("bake " + (d / "in.obj").string() + " -o " + (d / "in.obj").string() + " --force -q");
  EXPECT_EQ(r.code, 0) << r.out;
  fs::remove_all(d);
}

TEST(Cli, InfoReportsCounts) {
  CliRun r = run("info " + cube() + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["vertices"], 8);
  EXPECT_EQ(j["faces"], 6);
  EXPECT_EQ(j["triangles"], 12);
  EXPECT_EQ(j["boundary_edges"], 0);
  EXPECT_EQ(j["nonmanifold_edges"], 0);
  r = run("info /nonexistent.ply");
  EXPECT_EQ(r.code, 1);
}

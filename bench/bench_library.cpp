// bench_library: a bake through the library (bake_file, in a program linked
// with glibc's malloc, as a C++ or Python caller runs it) against the same
// bake by the CLI (`litbake bake --stats`, linked with jemalloc and
// transparent huge pages, src/cli/allocator.cpp), stage by stage, each run
// in a fresh process: a generated torus (default 1000 x 1000: 1M vertices,
// 2M triangles) as binary PLY without normals (so the normals stage computes
// them) and as GLB, one directional light, the output binary PLY. Prints the
// median and least of each stage over the runs (one untimed run first), and
// the library's median over the CLI's.
//
//   litbake_bench_library [--runs 7] [--dir DIR] [--nu 1000 --nv 1000]
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/scene.h>

#include <nlohmann/json.hpp>

#include "bench_process.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

constexpr std::array<const char*, 4> kStages = {"load", "normals", "shade", "write"};

// `--bake-one IN OUT`: bake_file with the default scene, its stages as JSON
// on stdout.
int bake_one(const std::string& in, const std::string& out) {
  litbake::BakeReport report;
  std::string failed;
  const litbake::Status s = litbake::bake_file(in, out, litbake::default_scene(), litbake::BakeOptions{}, report, failed);
  if (!s.ok) {
    std::fprintf(stderr, "bench_library: %s: %s\n", failed.c_str(), s.message.c_str());
    return 1;
  }
  nlohmann::json j;
  const litbake::BakeStages& st = report.stages;
  j["load"] = st.load.value_or(0), j["normals"] = st.normals.value_or(0), j["shade"] = st.shade.value_or(0);
  j["write"] = st.write.value_or(0);
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

// Each stage's seconds over the runs.
using Runs = std::map<std::string, std::vector<double>>;

void add_stages(const nlohmann::json& stages, Runs& runs) {
  for (const char* s : kStages) runs[s].push_back(stages.value(s, 0.0));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

double least(const std::vector<double>& v) { return v.empty() ? 0 : *std::min_element(v.begin(), v.end()); }

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--bake-one") return bake_one(argv[2], argv[3]);
  int runs = 7, nu = 1000, nv = 1000;
  std::string dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--runs") runs = std::max(1, std::stoi(next()));
    else if (a == "--dir") dir = next();
    else if (a == "--nu") nu = std::stoi(next());
    else if (a == "--nv") nv = std::stoi(next());
    else {
      std::fprintf(stderr, "usage: %s [--runs N] [--dir DIR] [--nu N --nv N]\n", argv[0]);
      return 2;
    }
  }
  const bool own_dir = dir.empty();
  if (own_dir) dir = (fs::temp_directory_path() / ("litbake-bench-library-" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  litbake::BakeResult torus;
  if (!litbake::bake_mesh(litbake::make_torus(nu, nv), litbake::default_scene(), litbake::BakeOptions{}, torus).ok) {
    std::fprintf(stderr, "bench_library: the bake of the torus failed\n");
    return 1;
  }
  std::printf("torus %dx%d: %zu vertices, %zu triangles; %d runs after one untimed, each in a fresh process\n", nu, nv,
              torus.mesh.vertex_count(), torus.mesh.triangle_count(), runs);
  std::printf("%-6s %-8s %s\n", "input", "stage", "library (glibc): median, least s | CLI (jemalloc): median, least s | library / CLI");
  for (const std::string ext : {"ply", "glb"}) {
    const std::string in = dir + "/torus." + ext, out = dir + "/out.ply", stats = dir + "/stats.json";
    if (!litbake::write_mesh(in, torus.mesh, litbake::WriteOptions{}).ok) {
      std::fprintf(stderr, "bench_library: cannot write %s\n", in.c_str());
      return 1;
    }
    Runs lib, cli;
    for (int r = 0; r <= runs; ++r) {
      std::string text;
      if (!bench::run_captured({bench::self_path(), "--bake-one", in, out}, text)) {
        std::fprintf(stderr, "bench_library: the library's bake of %s failed\n", in.c_str());
        return 1;
      }
      if (r > 0) add_stages(nlohmann::json::parse(text), lib);
      if (!bench::run_captured({LITBAKE_CLI, "bake", in, "-o", out, "-q", "--no-progress", "--stats", stats}, text)) {
        std::fprintf(stderr, "bench_library: the CLI's bake of %s failed\n", in.c_str());
        return 1;
      }
      std::ifstream f(stats);
      if (r > 0) add_stages(nlohmann::json::parse(f)["stages"], cli);
    }
    for (const char* s : kStages)
      std::printf("%-6s %-8s %8.4f %8.4f | %8.4f %8.4f | %5.2f\n", ext.c_str(), s, median(lib[s]), least(lib[s]),
                  median(cli[s]), least(cli[s]), median(lib[s]) / std::max(median(cli[s]), 1e-9));
    fs::remove(in);
  }
  if (own_dir) fs::remove_all(dir);
  return 0;
}

// bench_error: the surface error of point and least-squares bakes
// (surface_error.h) against vertex count and run time, on the Cornell box
// with its area light and shadows, a coarse UV sphere under a close point
// light with a tight highlight, and spot and the Armadillo with AO 64. Writes
// a CSV (and, where gnuplot is installed, a PNG of RMS against the vertex
// count and against run time).
// The Cornell box and the sphere also get refined rows (BakeOptions::max_error
// at each E of --refine, budget --max-vertices; `refined` is E), the Cornell
// box with 64 shadow samples per point there (fewer leave Monte Carlo noise
// above 1 step RMS).
//
//   litbake_bench_error [--csv FILE] [--threads N] [--density D] [--meshes DIR] [--only NAME]
//                       [--refine E1,E2,...] [--max-vertices N]
// Meshes missing from DIR (default ../shared/meshes) are skipped.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace litbake;

namespace {

struct Case {
  std::string name;
  Mesh mesh;
  Scene scene;
  RayOptions rays;
  bool refine = false;  // refined rows too
  int refine_shadow_samples = 16;
};

// "4,2,1" -> {4, 2, 1}.
std::vector<double> parse_list(const std::string& text) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t j = std::min(text.find(',', i), text.size());
    out.push_back(std::atof(text.substr(i, j - i).c_str()));
    i = j + 1;
  }
  return out;
}

bool load_case(const std::string& name, const std::string& path, const std::string& scene_path, Case& out) {
  Warnings w;
  if (!fs::exists(path)) {
    std::fprintf(stderr, "bench_error: %s missing, skipped\n", path.c_str());
    return false;
  }
  if (Status s = load_mesh(path, out.mesh, w); !s) {
    std::fprintf(stderr, "bench_error: %s: %s\n", path.c_str(), s.message.c_str());
    return false;
  }
  out.scene = default_scene();
  if (!scene_path.empty()) {
    if (Status s = load_scene(scene_path, out.scene); !s) {
      std::fprintf(stderr, "bench_error: %s: %s\n", scene_path.c_str(), s.message.c_str());
      return false;
    }
  }
  out.name = name;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string csv = "bench_error.csv", meshes = std::string(LITBAKE_SOURCE_DIR_BENCH) + "/../shared/meshes", only;
  int threads = 0;
  double density = 4.0;
  std::vector<double> refine = {4.0, 2.0, 1.0};
  std::size_t max_vertices = 20000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--csv") csv = argv[i + 1];
    else if (a == "--threads") threads = std::atoi(argv[i + 1]);
    else if (a == "--density") density = std::atof(argv[i + 1]);
    else if (a == "--meshes") meshes = argv[i + 1];
    else if (a == "--only") only = argv[i + 1];
    else if (a == "--refine") refine = parse_list(argv[i + 1]);
    else if (a == "--max-vertices") max_vertices = std::size_t(std::atoll(argv[i + 1]));
  }
  std::vector<Case> cases;
  const std::string src = LITBAKE_SOURCE_DIR_BENCH;
  Case c;
  if ((only.empty() || only == "cornellbox") &&
      load_case("cornellbox", meshes + "/mcguire/cornellbox/CornellBox-Original.obj", src + "/scenes/cornellbox-area.json", c)) {
    c.rays.shadows = true;
    c.refine = true;
    c.refine_shadow_samples = 64;
    cases.push_back(std::move(c));
  }
  if (only.empty() || only == "uvsphere") {
    Case s;
    s.name = "uvsphere16x32";
    s.mesh = make_uv_sphere(16, 32);
    s.scene = default_scene();
    s.scene.lights[0].position = glm::vec4(0.6f, 0.8f, 2.5f, 1.0f);
    s.scene.material.specular = glm::vec4(1.0f);
    s.scene.material.shininess = 64.0f;
    s.refine = true;
    cases.push_back(std::move(s));
  }
  for (const auto& [name, path] : {std::pair<std::string, std::string>{"spot", meshes + "/common3d/spot/spot_triangulated.obj"},
                                   {"armadillo", meshes + "/stanford/Armadillo.ply"}}) {
    if (!only.empty() && only != name) continue;
    Case a;
    if (!load_case(name, path, "", a)) continue;
    a.rays.ao_samples = 64;
    a.scene.light_model.ambient = glm::vec4(0.4f, 0.4f, 0.4f, 1.0f);  // AO scales the ambient terms: make them visible
    cases.push_back(std::move(a));
  }

  std::ofstream out(csv);
  // samples_lit / samples_kept: over a refinement's passes, the surface
  // samples whose truth was lit and those kept from the pass before (0 unrefined).
  out << "mesh,fit,refined,vertices,triangles,rms,p99,max,bake_s,fit_s,error_s,fit_clamped,samples_lit,samples_kept\n";
  for (const Case& k : cases) {
    std::vector<double> levels = {0.0};
    if (k.refine) levels.insert(levels.end(), refine.begin(), refine.end());
    for (double level : levels)
    for (ColorFit fit : {ColorFit::point, ColorFit::least_squares}) {
      BakeOptions opt;
      opt.threads = threads;
      opt.rays = k.rays;
      if (level > 0.0) opt.rays.shadow_samples = k.refine_shadow_samples;
      opt.fit = fit;
      opt.measure_error = true;
      opt.error_density = density;
      opt.max_error = level;
      opt.max_vertices = max_vertices;
      BakeResult r;
      const auto t0 = Clock::now();
      if (Status s = bake_mesh(k.mesh, k.scene, opt, r); !s) {
        std::fprintf(stderr, "bench_error: %s: %s\n", k.name.c_str(), s.message.c_str());
        return 1;
      }
      const double total = std::chrono::duration<double>(Clock::now() - t0).count();
      const double error_s = r.report.stages.error.value_or(0.0);
      const double fit_s = r.report.stages.fit.value_or(0.0);
      const SurfaceError& e = *r.report.error;
      char line[512];
      // A refined bake's time is all of it: its passes measure as they go.
      const double bake_s = level > 0.0 ? total : total - error_s;
      const RefineReport refined = r.report.refine.value_or(RefineReport{});
      std::snprintf(line, sizeof line, "%s,%s,%g,%zu,%zu,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%llu,%llu,%llu\n",
                    k.name.c_str(), fit == ColorFit::point ? "point" : "least-squares", level, r.mesh.vertex_count(),
                    r.mesh.triangle_count(), e.rms, e.p99, e.max, bake_s, fit_s, error_s,
                    (unsigned long long)r.report.counts.fit_clamped.value_or(0),
                    (unsigned long long)refined.samples_lit, (unsigned long long)refined.samples_kept);
      out << line;
      std::fputs(line, stdout);
      std::fflush(stdout);
    }
  }
  out.close();
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    const std::string png = fs::path(csv).replace_extension(".png").string();
    // Two panels, RMS against output vertices and against bake seconds, each
    // point labelled "mesh fit" and, for a refined bake, "E=<limit>".
    const std::string label =
        "(stringcolumn(1).' '.stringcolumn(2).(column(3) > 0 ? ' E='.stringcolumn(3) : ''))";
    const std::string cmd = "gnuplot -e \"set terminal png size 1400,600; set output '" + png +
                            "'; set datafile separator ','; set multiplot layout 1,2; set logscale xy; "
                            "set ylabel 'RMS error (8-bit steps)'; set xlabel 'output vertices'; plot '" + csv +
                            "' every ::1 using 4:6:" + label + " with labels point pt 7 offset char 1,1 font ',7' "
                            "notitle; set xlabel 'bake seconds (excluding the final measurement)'; plot '" + csv +
                            "' every ::1 using 9:6:" + label + " with labels point pt 7 offset char 1,1 font ',7' "
                            "notitle; unset multiplot\"";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "bench_error: gnuplot failed\n");
  }
  return 0;
}

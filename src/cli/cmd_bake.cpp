// litbake bake: light a mesh and write it with vertex colours.
#include "commands.h"

#include <litbake/bake.h>
#include <litbake/scene.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

namespace litbake::cli {
namespace {

struct BakeParams {
  std::string input, output, scene, stats;
  std::string shading = "smooth", normals = "auto", colors = "uchar", materials = "file";
  bool ascii = false, write_normals = false, quiet = false, force = false, hdr = false;
  int threads = 0;
};

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

long long count(const litbake::BakeReport& r, const char* k) {
  auto it = r.counts.find(k);
  return it == r.counts.end() ? 0 : (long long)it->second;
}

int run_bake(const BakeParams& p) {
  litbake::Scene scene = litbake::default_scene();
  if (!p.scene.empty()) {
    if (litbake::Status s = litbake::load_scene(p.scene, scene); !s) return error(p.scene, s.message);
  }
  litbake::BakeOptions opt;
  opt.shading = p.shading == "flat" ? litbake::Shading::flat : litbake::Shading::smooth;
  static const std::map<std::string, litbake::NormalSource> normal_names{
      {"auto", litbake::NormalSource::automatic}, {"file", litbake::NormalSource::file},
      {"uniform", litbake::NormalSource::uniform}, {"area", litbake::NormalSource::area},
      {"angle", litbake::NormalSource::angle},     {"max", litbake::NormalSource::max}};
  opt.normals = normal_names.at(p.normals);
  opt.write.colors = p.colors == "float" ? litbake::ColorType::float32 : litbake::ColorType::uchar;
  opt.write.ascii = p.ascii;
  opt.write.normals = p.write_normals;
  opt.clamp = !p.hdr;
  opt.file_materials = p.materials == "file";
  opt.threads = p.threads;
  opt.force = p.force;
  if (p.hdr && opt.write.colors != litbake::ColorType::float32)
    return error("", "--hdr keeps values outside [0, 1], which needs --colors float");

  litbake::BakeReport report;
  std::string failed;
  if (litbake::Status s = litbake::bake_file(p.input, p.output, scene, opt, report, failed); !s)
    return error(failed, s.message);

  if (!p.quiet) {
    for (const std::string& w : report.warnings) std::fprintf(stderr, "litbake: warning: %s: %s\n", p.input.c_str(), w.c_str());
    std::fprintf(stderr, "litbake: baked %s -> %s\n", p.input.c_str(), p.output.c_str());
    std::fprintf(stderr, "  faces:    input %lld (%lld triangles), output %lld; degenerate %lld, repeated-index %lld, triangulated polygons %lld\n",
                 count(report, "input_faces"), count(report, "input_triangles"), count(report, "output_faces"),
                 count(report, "degenerate_faces"), count(report, "repeated_index_faces"),
                 count(report, "polygons_triangulated"));
    std::fprintf(stderr, "  vertices: input %lld, output %lld; duplicated %lld, unused %lld, fallback normals %lld\n",
                 count(report, "input_vertices"), count(report, "output_vertices"),
                 count(report, "duplicated_vertices"), count(report, "unused_vertices"),
                 count(report, "fallback_normals"));
    std::string stages;
    for (const char* k : {"load", "normals", "shade", "rays", "write"}) {
      auto it = report.stages.find(k);
      if (it == report.stages.end()) continue;
      stages += std::string(stages.empty() ? "" : ", ") + k + " " + fmt_seconds(it->second);
    }
    std::fprintf(stderr, "  stages:   %s\n", stages.c_str());
  }
  if (!p.stats.empty()) {
    std::ofstream f(p.stats);
    f << litbake::report_to_json(report) << "\n";
    f.close();
    if (!f) return error(p.stats, "cannot write the stats file");
  }
  return 0;
}


}  // namespace

Command add_bake_command(CLI::App& app) {
  auto params = std::make_shared<BakeParams>();
  BakeParams& bp = *params;
  CLI::App* bake = app.add_subcommand("bake", "Light a mesh and write it with vertex colours");
  bake->add_option("INPUT", bp.input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  bake->add_option("-o,--output", bp.output, "Output mesh (.ply or .obj)")->required();
  bake->add_option("--scene", bp.scene, "Scene JSON (default: OpenGL's default state with light 0)")->group("Lighting");
  bake->add_option("--shading", bp.shading, "smooth (shared vertices) or flat (a colour per face)")
      ->check(CLI::IsMember({"smooth", "flat"}))->group("Lighting");
  bake->add_option("--normals", bp.normals,
                   "auto (file normals if present, else angle), file, uniform, area, angle, max")
      ->check(CLI::IsMember({"auto", "file", "uniform", "area", "angle", "max"}))->group("Lighting");
  bake->add_option("--materials", bp.materials, "file (MTL materials where present) or scene (the scene's material)")
      ->check(CLI::IsMember({"file", "scene"}))->group("Lighting");
  bake->add_flag("--hdr", bp.hdr, "Keep values outside [0, 1] (needs --colors float)")->group("Lighting");
  bake->add_option("--colors", bp.colors, "PLY colour type: uchar (default) or float")
      ->check(CLI::IsMember({"uchar", "float"}))->group("Output");
  bake->add_flag("--ascii", bp.ascii, "Write ASCII PLY instead of binary")->group("Output");
  bake->add_flag("--write-normals", bp.write_normals, "Also write the normals used")->group("Output");
  bake->add_flag("--force", bp.force, "Allow the output to overwrite the input")->group("Output");
  bake->add_option("--threads", bp.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->group("Run");
  bake->add_flag("-q,--quiet", bp.quiet, "Print nothing but errors")->group("Run");
  bake->add_option("--stats", bp.stats, "Write counts and stage timings as JSON to this file")->group("Run");

  return Command{bake, [params] { return run_bake(*params); }};
}

}  // namespace litbake::cli

// litbake: the command-line program. It parses arguments, calls the library
// and prints; all the work is in the library (include/litbake/).
#include <litbake/bake.h>
#include <litbake/info.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

namespace {

constexpr int kExitError = 1;
constexpr int kExitUsage = 2;

int error(const std::string& file, const std::string& reason) {
  if (file.empty()) std::fprintf(stderr, "litbake: error: %s\n", reason.c_str());
  else std::fprintf(stderr, "litbake: error: %s: %s\n", file.c_str(), reason.c_str());
  return kExitError;
}

struct BakeParams {
  std::string input, output, scene, stats;
  std::string shading = "smooth", normals = "auto", colors = "uchar", materials = "file";
  bool ascii = false, write_normals = false, quiet = false, force = false, hdr = false;
  int threads = 0;
};

struct InfoParams {
  std::string input;
  bool json = false;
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

int run_info(const InfoParams& p) {
  litbake::Mesh mesh;
  litbake::Warnings warnings;
  if (litbake::Status s = litbake::load_mesh(p.input, mesh, warnings); !s) return error(p.input, s.message);
  const litbake::MeshInfo i = litbake::analyze_mesh(mesh);
  if (p.json) {
    nlohmann::json j;
    j["file"] = p.input;
    j["vertices"] = i.vertices;
    j["faces"] = i.file_faces;
    j["triangles"] = i.triangles;
    j["bounds"] = {{"min", {i.bounds_min.x, i.bounds_min.y, i.bounds_min.z}},
                   {"max", {i.bounds_max.x, i.bounds_max.y, i.bounds_max.z}}};
    j["normals"] = mesh.has_normals();
    j["colors"] = mesh.has_colors();
    j["materials"] = nlohmann::json::array();
    for (const auto& m : mesh.materials) j["materials"].push_back(m.name);
    j["degenerate_faces"] = i.degenerate_faces;
    j["repeated_index_faces"] = i.repeated_index_faces;
    j["duplicate_faces"] = i.duplicate_faces;
    j["boundary_edges"] = i.boundary_edges;
    j["nonmanifold_edges"] = i.nonmanifold_edges;
    j["duplicate_positions"] = i.duplicate_positions;
    j["unused_vertices"] = i.unused_vertices;
    j["polygons_triangulated"] = i.polygons_triangulated;
    j["skipped_points_lines"] = i.skipped_elements;
    j["warnings"] = warnings;
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  for (const std::string& w : warnings) std::fprintf(stderr, "litbake: warning: %s: %s\n", p.input.c_str(), w.c_str());
  std::printf("%s\n", p.input.c_str());
  std::printf("  vertices:              %zu\n", i.vertices);
  std::printf("  faces:                 %zu (%zu triangles, %zu polygons triangulated)\n", i.file_faces, i.triangles,
              i.polygons_triangulated);
  std::printf("  bounds:                [%g, %g, %g] .. [%g, %g, %g]\n", i.bounds_min.x, i.bounds_min.y, i.bounds_min.z,
              i.bounds_max.x, i.bounds_max.y, i.bounds_max.z);
  std::printf("  normals in file:       %s\n", mesh.has_normals() ? "yes" : "no");
  std::printf("  vertex colours:        %s\n", mesh.has_colors() ? "yes" : "no");
  std::printf("  materials:             %zu", mesh.materials.size());
  for (std::size_t k = 0; k < mesh.materials.size() && k < 8; ++k)
    std::printf("%s%s", k == 0 ? " (" : ", ", mesh.materials[k].name.c_str());
  std::printf("%s\n", mesh.materials.empty() ? "" : (mesh.materials.size() > 8 ? ", ...)" : ")"));
  std::printf("  degenerate faces:      %zu\n", i.degenerate_faces);
  std::printf("  repeated-index faces:  %zu\n", i.repeated_index_faces);
  std::printf("  duplicate faces:       %zu\n", i.duplicate_faces);
  std::printf("  boundary edges:        %zu\n", i.boundary_edges);
  std::printf("  non-manifold edges:    %zu\n", i.nonmanifold_edges);
  std::printf("  duplicate positions:   %zu\n", i.duplicate_positions);
  std::printf("  unused vertices:       %zu\n", i.unused_vertices);
  std::printf("  points/lines skipped:  %zu\n", i.skipped_elements);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"litbake: bakes OpenGL fixed-function lighting into mesh vertex colours"};
  app.set_version_flag("--version", std::string("litbake ") + LITBAKE_VERSION);
  app.require_subcommand(1);

  BakeParams bp;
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

  InfoParams ip;
  CLI::App* info = app.add_subcommand("info", "Print counts, bounds, materials and defects of a mesh");
  info->add_option("INPUT", ip.input, "Input mesh")->required();
  info->add_flag("--json", ip.json, "Print JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "litbake: error: %s (see litbake --help)\n", e.what());
    return kExitUsage;
  }
  try {
    if (*bake) return run_bake(bp);
    if (*info) return run_info(ip);
  } catch (const std::bad_alloc&) {
    return error("", "out of memory");
  } catch (const std::exception& e) {
    return error("", e.what());
  }
  return kExitUsage;
}

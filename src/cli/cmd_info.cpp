// cli/cmd_info.cpp: `litbake info`, counts, bounds, materials and defects of a mesh.
#include "commands.h"
#include "light_args.h"

#include <litbake/formats.h>
#include <litbake/info.h>
#include <litbake/mesh.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace litbake::cli {
namespace {

struct InfoParams {
  std::string input;
  bool json = false;
  bool read_outside_folder = false;
};

int run_info(const InfoParams& p) {
  litbake::Mesh mesh;
  litbake::Warnings warnings;
  litbake::LoadLimits limits;
  limits.read_outside_folder = p.read_outside_folder;
  if (litbake::Status s = load_input(p.input, mesh, warnings, limits); !s) return error(p.input, s.message);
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
    j["warnings"] = nlohmann::json::array();
    for (const litbake::Warning& w : warnings) j["warnings"].push_back(litbake::warning_text(w));
    // Material names and warnings may hold bytes that are not UTF-8 (Latin-1 MTL files): replaced, not thrown.
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return 0;
  }
  print_warnings(p.input, warnings);
  std::printf("%s\n", shown(p.input).c_str());
  std::printf("  vertices:              %zu\n", i.vertices);
  std::printf("  faces:                 %zu (%zu triangles, %zu polygons triangulated)\n", i.file_faces, i.triangles,
              i.polygons_triangulated);
  std::printf("  bounds:                [%g, %g, %g] .. [%g, %g, %g]\n", i.bounds_min.x, i.bounds_min.y, i.bounds_min.z,
              i.bounds_max.x, i.bounds_max.y, i.bounds_max.z);
  std::printf("  normals in file:       %s\n", mesh.has_normals() ? "yes" : "no");
  std::printf("  vertex colours:        %s\n", mesh.has_colors() ? "yes" : "no");
  std::printf("  materials:             %zu", mesh.materials.size());
  for (std::size_t k = 0; k < mesh.materials.size() && k < 8; ++k)
    std::printf("%s%s", k == 0 ? " (" : ", ",
                mesh.materials[k].name.empty() ? "unnamed" : shown(mesh.materials[k].name).c_str());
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

Command add_info_command(CLI::App& app) {
  auto params = std::make_shared<InfoParams>();
  InfoParams& ip = *params;
  CLI::App* info = app.add_subcommand("info", "Print counts, bounds, materials and defects of a mesh");
  info->add_option("INPUT", ip.input,
                   "Input mesh (" + litbake::format_extensions(litbake::FormatUse::read) +
                       "), or generated: gen:uvsphere:RxS, gen:icosphere:L, gen:torus:UxV")
      ->required();
  info->add_flag("--json", ip.json, "Print JSON");
  add_side_file_option(info, ip.read_outside_folder);

  return Command{info, [params] { return run_info(*params); }, &params->input};
}

}  // namespace litbake::cli

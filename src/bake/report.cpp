// bake/report.cpp: the bake's report as JSON (BakeReport::to_json, bake.h).
#include <litbake/bake.h>

#include "base/warning_json.h"

#include <nlohmann/json.hpp>

namespace litbake {
namespace {

nlohmann::json counts_json(const BakeCounts& c) {
  nlohmann::json j = nlohmann::json::object();
  const auto put = [&](const char* key, std::uint64_t value) { j[key] = std::int64_t(value); };
  put("input_faces", c.input_faces);
  put("input_vertices", c.input_vertices);
  put("input_triangles", c.input_triangles);
  put("output_faces", c.output_faces);
  put("output_vertices", c.output_vertices);
  put("degenerate_faces", c.degenerate_faces);
  put("repeated_index_faces", c.repeated_index_faces);
  put("polygons_triangulated", c.polygons_triangulated);
  put("skipped_points_lines", c.skipped_points_lines);
  put("unused_vertices", c.unused_vertices);
  put("duplicated_vertices", c.duplicated_vertices);
  put("fallback_normals", c.fallback_normals);
  put("invalid_file_normals", c.invalid_file_normals);
  put("lights", c.lights);
  put("materials", c.materials);
  put("file_normals_used", c.file_normals_used ? 1 : 0);
  if (c.shadow_rays) put("shadow_rays", *c.shadow_rays);
  if (c.ao_rays) put("ao_rays", *c.ao_rays);
  if (c.bounce_rays) put("bounce_rays", *c.bounce_rays);
  if (c.fit_clamped) put("fit_clamped", *c.fit_clamped);
  return j;
}

// The stages that ran, by their names in bake_stages().
nlohmann::json stages_json(const BakeStages& stages) {
  nlohmann::json j = nlohmann::json::object();
  for (const StageInfo& s : bake_stages())
    if (const std::optional<double>& seconds = stages.*s.seconds) j[s.name] = *seconds;
  return j;
}

nlohmann::json error_json(const SurfaceError& error, double density, double unit_area) {
  nlohmann::json e = nlohmann::json::object();
  e["area"] = error.area;
  e["density"] = density;
  e["unit_area"] = unit_area;
  e["max"] = error.max;
  e["p99"] = error.p99;
  e["rms"] = error.rms;
  e["samples"] = std::int64_t(error.samples);
  return e;
}

nlohmann::json refine_json(const RefineReport& refine) {
  nlohmann::json r = nlohmann::json::object();
  r["budget_hit"] = refine.budget_hit ? 1 : 0;
  r["max_triangle_error"] = refine.max_triangle_error;
  r["passes"] = std::int64_t(refine.passes);
  r["samples_kept"] = std::int64_t(refine.samples_kept);
  r["samples_lit"] = std::int64_t(refine.samples_lit);
  r["triangles_added"] = std::int64_t(refine.triangles_added);
  r["triangles_over"] = std::int64_t(refine.triangles_over);
  r["vertices_added"] = std::int64_t(refine.vertices_added);
  return r;
}

}  // namespace

std::string BakeReport::to_json() const {
  // nlohmann's objects keep their keys in alphabetical order.
  nlohmann::json j;
  j["counts"] = counts_json(counts);
  j["stages"] = stages_json(stages);
  j["warnings"] = warnings;
  if (error) j["error"] = error_json(*error, error_density, error_unit_area);
  if (refine) j["refine"] = refine_json(*refine);
  if (!pass_stages.empty()) {
    nlohmann::json passes = nlohmann::json::array();
    for (const BakeStages& s : pass_stages) passes.push_back(stages_json(s));
    j["pass_stages"] = std::move(passes);
  }
  const auto noise_json = [](const NoiseStats& n) {
    return nlohmann::json{{"max", n.max}, {"p50", n.p50}, {"p90", n.p90}, {"p99", n.p99}};
  };
  if (ao_noise) j["ao_noise"] = noise_json(*ao_noise);
  if (shadow_noise) j["shadow_noise"] = noise_json(*shadow_noise);
  if (gather_noise) j["gather_noise"] = noise_json(*gather_noise);
  // Warnings quote material names, which may not be UTF-8: replace, never throw.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace litbake

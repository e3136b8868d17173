// bake/test_bake_report.cpp: BakeReport::to_json, the text `litbake bake --stats` writes.
//
// The expected texts pin the format: keys in alphabetical order, counts as
// integers (file_normals_used as 0 or 1), the ray counts and each stage only
// where they ran, warnings with invalid UTF-8 replaced.
#include <litbake/bake.h>

#include <gtest/gtest.h>

#include <string>

namespace {

using namespace litbake;

BakeReport numbered_report() {
  BakeReport r;
  BakeCounts& c = r.counts;
  c.input_faces = 1;
  c.input_vertices = 2;
  c.input_triangles = 3;
  c.output_faces = 4;
  c.output_vertices = 5;
  c.degenerate_faces = 6;
  c.repeated_index_faces = 7;
  c.polygons_triangulated = 8;
  c.skipped_points_lines = 9;
  c.unused_vertices = 10;
  c.duplicated_vertices = 11;
  c.fallback_normals = 12;
  c.invalid_file_normals = 13;
  c.lights = 14;
  c.materials = 15;
  c.file_normals_used = true;
  return r;
}

}  // namespace

TEST(BakeReport, JsonWithoutRays) {
  BakeReport r = numbered_report();
  r.stages.normals = 0.25;
  r.stages.shade = 0.1;
  EXPECT_EQ(r.to_json(), R"({
  "counts": {
    "degenerate_faces": 6,
    "duplicated_vertices": 11,
    "fallback_normals": 12,
    "file_normals_used": 1,
    "input_faces": 1,
    "input_triangles": 3,
    "input_vertices": 2,
    "invalid_file_normals": 13,
    "lights": 14,
    "materials": 15,
    "output_faces": 4,
    "output_vertices": 5,
    "polygons_triangulated": 8,
    "repeated_index_faces": 7,
    "skipped_points_lines": 9,
    "unused_vertices": 10
  },
  "stages": {
    "normals": 0.25,
    "shade": 0.1
  },
  "warnings": []
})");
}

TEST(BakeReport, JsonWithRaysAndEveryStage) {
  BakeReport r = numbered_report();
  r.counts.file_normals_used = false;
  r.counts.shadow_rays = 123456789012u;
  r.counts.ao_rays = 0u;
  r.stages = {1.5, 0.25, 2e-05, 0.1, 3.0, std::nullopt, std::nullopt, std::nullopt, std::nullopt};  // no fit, error, refine
  r.warnings = {"the file has no normals: using angle-weighted normals", "material \xfc"};
  EXPECT_EQ(r.to_json(), R"({
  "counts": {
    "ao_rays": 0,
    "degenerate_faces": 6,
    "duplicated_vertices": 11,
    "fallback_normals": 12,
    "file_normals_used": 0,
    "input_faces": 1,
    "input_triangles": 3,
    "input_vertices": 2,
    "invalid_file_normals": 13,
    "lights": 14,
    "materials": 15,
    "output_faces": 4,
    "output_vertices": 5,
    "polygons_triangulated": 8,
    "repeated_index_faces": 7,
    "shadow_rays": 123456789012,
    "skipped_points_lines": 9,
    "unused_vertices": 10
  },
  "stages": {
    "load": 1.5,
    "normals": 0.25,
    "rays": 2e-05,
    "shade": 0.1,
    "write": 3.0
  },
  "warnings": [
    "the file has no normals: using angle-weighted normals",
    "material )" "\xef\xbf\xbd" R"("
  ]
})");
}

// A refined bake's report: "error" with its density and unit area, "refine",
// and "pass_stages", one object of stages per pass in the stages' format.
TEST(BakeReport, JsonWithErrorRefinementAndPassStages) {
  BakeReport r = numbered_report();
  r.stages.normals = 0.25;
  r.stages.error = 0.5;
  r.stages.refine = 2.0;
  r.error = SurfaceError{.rms = 1.5, .p99 = 2.25, .max = 3.0, .samples = 12, .area = 0.75};
  r.error_density = 4.0;
  r.error_unit_area = 0.125;
  r.refine = RefineReport{.passes = 2, .vertices_added = 3, .triangles_added = 6, .triangles_over = 1,
                          .max_triangle_error = 4.5, .budget_hit = true, .samples_lit = 30, .samples_kept = 9};
  BakeStages first, last;
  first.normals = 0.125;
  first.error = 1.0;
  last.normals = 0.25;
  last.error = 0.5;
  r.pass_stages = {first, last};
  const std::string json = r.to_json();
  const std::string from_error = json.substr(json.find("  \"error\""));
  EXPECT_EQ(from_error, R"(  "error": {
    "area": 0.75,
    "density": 4.0,
    "max": 3.0,
    "p99": 2.25,
    "rms": 1.5,
    "samples": 12,
    "unit_area": 0.125
  },
  "pass_stages": [
    {
      "error": 1.0,
      "normals": 0.125
    },
    {
      "error": 0.5,
      "normals": 0.25
    }
  ],
  "refine": {
    "budget_hit": 1,
    "max_triangle_error": 4.5,
    "passes": 2,
    "samples_kept": 9,
    "samples_lit": 30,
    "triangles_added": 6,
    "triangles_over": 1,
    "vertices_added": 3
  },
  "stages": {
    "error": 0.5,
    "normals": 0.25,
    "refine": 2.0
  },
  "warnings": []
})");
}

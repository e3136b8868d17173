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

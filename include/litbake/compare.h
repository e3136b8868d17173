// litbake/compare.h: flat vs smooth normals, side by side (`litbake compare`).
//
// compare_mesh bakes one mesh several times with the same scene: flat
// normals; smooth with each weighting (uniform, area, angle, Max; normals.h);
// the file's normals when it has them; crease-angle smoothing. For each
// variant it measures:
//   * the output's vertex and face counts;
//   * the angle, in degrees, between each output vertex's normal and the
//     angle-weighted normal of its mesh vertex (the reference; the "angle"
//     variant is 0 by construction), and, when the mesh's normals are exact
//     (generated meshes, CompareOptions::analytic), the angle to those: mean,
//     95th percentile (nearest rank) and max over the output vertices;
//   * with CompareOptions::bake.measure_error, the surface error of its bake
//     against per-pixel lighting (surface_error.h): RMS, 99th percentile and
//     max in 8-bit steps;
//   * a picture from the scene's camera (render.h), every variant the same
//     size and frame.
// Colour differences are measured per triangle corner, the one
// correspondence every variant shares (all keep the input's triangle order):
// |a - b| of the 8-bit display values, mean and max per channel (in 8-bit
// steps), and the share of the 8-bit R, G, B values that differ. Every pair
// of variants is compared.
#pragma once

#include <litbake/bake.h>
#include <litbake/image.h>
#include <litbake/mesh.h>
#include <litbake/render.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// How far compare_mesh is: variants baked, measured and drawn.
struct CompareProgress {
  std::size_t variants_done = 0, variants_total = 0;
  double elapsed_s = 0.0;  // since compare_mesh started
};

struct CompareOptions {
  // What every variant is baked with: its shading, normals and weighting are
  // the variant's, the rest these (crease_angle for the crease variant,
  // threads, kernel, shadows and AO, measure_error and error_density, the
  // least-squares fit, hdr). compare_mesh checks them (validate, options.h)
  // and lights the scene once as scene_for_bake gives it (camera, lights,
  // up, a rig); that scene's modelview is the pictures' camera.
  // Refinement (max_error) would change the triangles the variants are
  // compared by: refused.
  BakeOptions bake;
  bool analytic = false;                 // the mesh's (per-vertex) normals are exact: also measure against them
  RenderOptions render{480, 360};        // every variant's picture (its threads: bake.threads)
  int diff_gain = 8;                     // difference images show |a - b| * gain
  std::string title;                     // heads the sheets (e.g. the input's file name)
  // Called on the calling thread before the first variant, after each one
  // (variants_done == variants_total after the last).
  std::function<void(const CompareProgress&)> progress{};
};

struct AngleStats {
  double mean = 0, p95 = 0, max = 0;     // degrees
  std::size_t count = 0;                 // output vertices measured
};

struct CompareVariant {
  std::string name;                      // flat, uniform, area, angle, max, file, crease
  std::string label;                     // for the sheet, e.g. "CREASE 30"
  BakeOptions options;
  BakedMesh mesh;
  BakeReport report;
  AngleStats vs_angle;
  std::optional<AngleStats> vs_true;     // when CompareOptions::analytic
  Image image;
};

struct ColorDiff {
  std::size_t a = 0, b = 0;              // variant indices
  double mean[3] = {0, 0, 0}, max[3] = {0, 0, 0};  // 8-bit steps, per channel R, G, B
  double share_differ = 0;               // fraction of the corners' 8-bit R, G, B values that differ
  std::size_t corners = 0;
};

struct CompareResult {
  std::vector<CompareVariant> variants;
  std::vector<ColorDiff> diffs;          // every pair a < b
  std::size_t reference = 0;             // index of the angle-weighted variant
  View view;
  Image sheet;                           // every picture with its label
  std::vector<Image> diff_images;        // per variant: |variant - reference| * gain
  Image diff_sheet;
  Warnings warnings;
};

// Bakes and measures every variant. `mesh` must have at least one triangle.
Status compare_mesh(const Mesh& mesh, const Scene& scene, const CompareOptions& options, CompareResult& out);

// Writes into `dir` (created if missing): <variant>.png for each variant,
// sheet.png, diff-<variant>.png, diff-sheet.png, report.md and report.json.
// `title` heads the report and the sheet (e.g. the input's file name).
Status write_compare_report(const CompareResult& result, const CompareOptions& options, const std::string& dir,
                            const std::string& title);

// The report as JSON text (what report.json holds).
std::string compare_to_json(const CompareResult& result, const CompareOptions& options, const std::string& title);

#pragma GCC visibility pop
}  // namespace litbake

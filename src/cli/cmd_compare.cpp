// cli/cmd_compare.cpp: `litbake compare`, flat vs smooth normals (every weighting) and crease-angle
// smoothing, baked, measured and pictured into a report directory.
#include "commands.h"
#include "light_args.h"
#include "outputs.h"
#include "progress_bar.h"
#include "view_args.h"

#include <litbake/compare.h>
#include <litbake/formats.h>
#include <litbake/generate.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace litbake::cli {
namespace {

struct CompareParams {
  std::string input, output, scene;
  double crease_angle = 30.0;
  bool analytic = false, quiet = false, measure_error = false;
  double error_density = 4.0;
  int threads = 0, diff_gain = 8;
  ViewArgs view;
  LightArgs light;
  RunArgs run;
};

int run_compare(const CompareParams& p) {
  const auto t0 = std::chrono::steady_clock::now();
  litbake::Scene scene = litbake::default_scene();
  if (!p.scene.empty()) {
    if (litbake::Status s = load_lit_scene(p.scene, scene); !s) return error(p.scene, s.message);
  }
  litbake::CompareOptions opt;
  if (std::string e = apply_view_args(p.view, opt.render, opt.camera); !e.empty()) return usage_error("compare", e);
  opt.crease_angle = p.crease_angle;
  opt.threads = p.threads;
  opt.diff_gain = p.diff_gain;
  opt.analytic = p.analytic;
  opt.measure_error = p.measure_error;
  opt.error_density = p.error_density;

  litbake::Mesh mesh;
  std::string title;
  if (litbake::is_generated_spec(p.input)) {
    if (litbake::Status s = litbake::make_generated(p.input, mesh); !s) return error(p.input, s.message);
    opt.analytic = true;
    title = p.input.substr(4);
  } else {
    litbake::Warnings warnings;
    if (litbake::Status s = litbake::load_mesh(p.input, mesh, warnings); !s) return error(p.input, s.message);
    if (!p.quiet) print_warnings(p.input, warnings, std::size_t(p.run.max_warnings));
    title = std::filesystem::path(p.input).filename().string();
  }
  opt.title = title;
  // The rig (--lights auto or the scene's "rig") is placed from --camera, else
  // its default camera, which then also frames the pictures.
  apply_light_args(p.light, scene);
  // A chosen camera may be inside the mesh (render.h: the near plane).
  opt.render.explicit_camera = opt.camera.has_value() || !p.scene.empty() || scene.rig.has_value();
  if (litbake::Status s = litbake::apply_light_rig(mesh.positions, opt.camera, scene); !s) return error(p.input, s.message);
  litbake::CompareResult result;
  ProgressBar bar;
  bar.label = "compare:";
  if (progress_wanted(p.quiet, p.run))
    opt.progress = [&bar](const litbake::CompareProgress& c) {
      bar.update(double(c.variants_done), double(c.variants_total), c.elapsed_s,
                 std::to_string(c.variants_done) + " of " + std::to_string(c.variants_total) + " variants");
    };
  const litbake::Status compared = litbake::compare_mesh(mesh, scene, opt, result);
  bar.finish();
  if (!compared)
    return error(view_error_subject(compared.message, opt.camera.has_value(), p.scene, p.input), compared.message);
  // Every file of the report (write_compare_report's names) under the output guard.
  std::vector<NamedPath> outputs;
  const auto report_file = [&](const std::string& name) {
    outputs.push_back({(std::filesystem::path(p.output) / name).string(), "-o", true});
  };
  for (const litbake::CompareVariant& v : result.variants) {
    report_file(v.name + ".png");
    report_file("diff-" + v.name + ".png");
  }
  for (const char* name : {"sheet.png", "diff-sheet.png", "report.md", "report.json"}) report_file(name);
  std::vector<std::string> inputs;
  if (p.input.rfind("gen:", 0) != 0) inputs.push_back(p.input);
  if (!p.scene.empty()) inputs.push_back(p.scene);
  if (OutputProblem o = check_outputs(inputs, outputs, false)) return error(o.path, o.reason);
  if (litbake::Status s = litbake::write_compare_report(result, opt, p.output, title); !s)
    return error(p.output, s.message);
  if (!p.quiet) {
    print_warnings(p.input, result.warnings, std::size_t(p.run.max_warnings));
    std::fprintf(stderr, "litbake: compared %zu variants of %s -> %s/report.md\n", result.variants.size(),
                 p.input.c_str(), p.output.c_str());
    for (const litbake::CompareVariant& v : result.variants) {
      std::fprintf(stderr, "  %-8s vertices %8zu  faces %8zu  vs angle mean %.3f p95 %.3f max %.3f deg", v.name.c_str(),
                   v.mesh.vertex_count(), v.mesh.triangle_count(), v.vs_angle.mean, v.vs_angle.p95, v.vs_angle.max);
      if (v.vs_true)
        std::fprintf(stderr, "  vs true mean %.3f p95 %.3f max %.3f deg", v.vs_true->mean, v.vs_true->p95,
                     v.vs_true->max);
      std::fprintf(stderr, "\n");
    }
    std::fprintf(stderr, "  time:    %.3f s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto params = std::make_shared<CompareParams>();
  CompareParams& cp = *params;
  CLI::App* cmd = app.add_subcommand(
      "compare", "Bake flat, every smooth weighting and crease shading; write numbers and pictures to a report");
  cmd->add_option("INPUT", cp.input,
                  "Input mesh (" + litbake::format_extensions(litbake::FormatUse::read) +
                      "), or a generated one with exact normals: gen:uvsphere:RxS, gen:icosphere:L, gen:torus:UxV")
      ->required();
  cmd->add_option("-o,--output", cp.output, "Report directory (report.md, report.json, PNGs)")->required();
  cmd->add_option("--scene", cp.scene, "Scene JSON: lighting and camera (default: OpenGL's default state)")
      ->group("Lighting");
  cmd->add_option("--crease-angle", cp.crease_angle, "Crease variant: edges sharper than DEG degrees stay sharp (default 30)")
      ->check(CLI::Range(0.0, 180.0))->group("Lighting");
  cmd->add_flag("--measure-error", cp.measure_error,
                "Also measure each variant's surface error against per-pixel lighting (RMS, p99, max)")
      ->group("Error");
  cmd->add_option("--error-density", cp.error_density,
                  "With --measure-error: sub-triangles of an average triangle, 3 samples each (default 4)")
      ->check(CLI::Range(1e-6, 1e6))->group("Error");
  cmd->add_flag("--analytic", cp.analytic, "The file's per-vertex normals are exact: also measure against them")
      ->group("Lighting");
  add_view_options(cmd, cp.view, "480x360");
  cmd->add_option("--diff-gain", cp.diff_gain, "Difference images show |a - b| times this (default 8)")
      ->check(CLI::Range(1, 255))->group("Picture");
  cmd->add_option("--threads", cp.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->group("Run");
  cmd->add_flag("-q,--quiet", cp.quiet, "Print nothing but errors")->group("Run");
  add_light_options(cmd, cp.light);
  add_run_options(cmd, cp.run);
  return Command{cmd, [params] { return run_compare(*params); }, &params->input};
}

}  // namespace litbake::cli

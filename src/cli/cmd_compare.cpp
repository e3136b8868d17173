// cli/cmd_compare.cpp: `litbake compare`, flat vs smooth normals (every weighting) and crease-angle
// smoothing, baked, measured and pictured into a report directory.
#include "bake_args.h"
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
  bool analytic = false, quiet = false;
  int diff_gain = 8;
  BakeArgs args;  // the bake options compare takes (add_compare_bake_options)
  ViewArgs view;
  RunArgs run;
  const CLI::App* app = nullptr;
};

// The options as CompareOptions: the bake options (validated), the camera
// (--camera, which is also the scene's modelview, as for bake) and the
// pictures; "" or the usage error.
std::string compare_options(const CompareParams& p, CompareOptions& opt) {
  BakeArgs args = p.args;
  args.camera = p.view.camera;
  if (OptionError e = bake_options(args, given_options(p.app), "", opt.bake)) return option_text(e, OptionStyle::cli);
  opt.diff_gain = p.diff_gain;
  opt.analytic = p.analytic;
  return apply_view_args(p.view, opt.render);
}

// The options given that cannot change the report (idle_options), but for
// --crease-angle, which the crease variant uses whatever --shading is.
void print_idle_options(const CompareParams& p, const BakeOptions& bake, const Scene& scene) {
  std::vector<std::string> given = given_options(p.app);
  std::erase(given, std::string("crease-angle"));
  print_idle(idle_options(bake, given, scene, ""));
}

// The mesh (a file, or a generated one, whose normals are exact) and the
// report's title.
Status load_compared(const CompareParams& p, Mesh& mesh, std::string& title, CompareOptions& opt) {
  Warnings warnings;
  if (Status s = load_input(p.input, mesh, warnings, opt.bake.load); !s) return s;
  if (!p.quiet) print_warnings(p.input, warnings, std::size_t(p.run.max_warnings));
  if (is_generated_spec(p.input)) {
    opt.analytic = true;
    title = p.input.substr(4);
  } else {
    title = std::filesystem::path(p.input).filename().string();
  }
  return Status::success();
}

// Every file of the report (write_compare_report's names) under the output guard.
OutputProblem check_report_files(const CompareParams& p, const CompareResult& result, const LoadLimits& limits) {
  std::vector<NamedPath> outputs;
  const auto report_file = [&](const std::string& name) {
    outputs.push_back({(std::filesystem::path(p.output) / name).string(), "-o", true});
  };
  for (const CompareVariant& v : result.variants) {
    report_file(v.name + ".png");
    report_file("diff-" + v.name + ".png");
  }
  for (const char* name : {"sheet.png", "diff-sheet.png", "report.md", "report.json"}) report_file(name);
  std::vector<std::string> scene_file;
  if (!p.scene.empty()) scene_file.push_back(p.scene);
  return check_outputs(files_run_reads({p.input}, scene_file, limits), outputs, false);
}

void print_compared(const CompareParams& p, const CompareResult& result, double seconds) {
  print_warnings(p.input, result.warnings, std::size_t(p.run.max_warnings));
  std::fprintf(stderr, "litbake: compared %zu variants of %s -> %s/report.md\n", result.variants.size(),
               shown(p.input).c_str(), shown(p.output).c_str());
  for (const CompareVariant& v : result.variants) {
    std::fprintf(stderr, "  %-8s vertices %8zu  faces %8zu  vs angle mean %.3f p95 %.3f max %.3f deg", v.name.c_str(),
                 v.mesh.vertex_count(), v.mesh.triangle_count(), v.vs_angle.mean, v.vs_angle.p95, v.vs_angle.max);
    if (v.vs_true)
      std::fprintf(stderr, "  vs true mean %.3f p95 %.3f max %.3f deg", v.vs_true->mean, v.vs_true->p95,
                   v.vs_true->max);
    std::fprintf(stderr, "\n");
  }
  std::fprintf(stderr, "  time:    %.3f s\n", seconds);
}

int run_compare(const CompareParams& p) {
  const auto t0 = std::chrono::steady_clock::now();
  CompareOptions opt;
  if (std::string e = compare_options(p, opt); !e.empty()) return usage_error("compare", e);
  Scene scene = default_scene();
  if (!p.scene.empty()) {
    if (Status s = load_lit_scene(p.scene, scene); !s) return error(p.scene, s.message);
  }
  if (!p.quiet) print_idle_options(p, opt.bake, scene);
  Mesh mesh;
  if (Status s = load_compared(p, mesh, opt.title, opt); !s) return error(p.input, s.message);
  // A chosen camera may be inside the mesh (render.h: the near plane): --camera,
  // the scene's, or the rig's (placed from them, else framing the mesh).
  opt.render.explicit_camera = opt.bake.camera.has_value() || !p.scene.empty() ||
                               opt.bake.lights == LightSource::automatic || scene.rig.has_value();
  CompareResult result;
  ProgressBar bar{"compare:"};
  if (progress_wanted(p.quiet, p.run.no_progress))
    opt.progress = [&bar](const CompareProgress& c) {
      bar.update(double(c.variants_done), double(c.variants_total), c.elapsed_s,
                 std::to_string(c.variants_done) + " of " + std::to_string(c.variants_total) + " variants");
    };
  const Status compared = compare_mesh(mesh, scene, opt, result);
  bar.finish();
  if (!compared)
    return error(view_error_subject(compared.message, opt.bake.camera.has_value(), p.scene, p.input),
                 compared.message);
  if (OutputProblem o = check_report_files(p, result, opt.bake.load)) return error(o.path, o.reason);
  if (Status s = write_compare_report(result, opt, p.output, opt.title); !s) return error(p.output, s.message);
  if (!p.quiet)
    print_compared(p, result, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
  auto params = std::make_shared<CompareParams>();
  CompareParams& cp = *params;
  CLI::App* cmd = app.add_subcommand(
      "compare", "Bake flat, every smooth weighting and crease shading; write numbers and pictures to a report");
  cp.app = cmd;
  cmd->add_option("INPUT", cp.input,
                  "Input mesh (" + litbake::format_extensions(litbake::FormatUse::read) +
                      "), or a generated one with exact normals: gen:uvsphere:RxS, gen:icosphere:L, gen:torus:UxV")
      ->required();
  cmd->add_option("-o,--output", cp.output, "Report directory (report.md, report.json, PNGs)")->required();
  cmd->add_option("--scene", cp.scene, "Scene JSON: lighting and camera (default: OpenGL's default state)")
      ->group("Lighting");
  add_compare_bake_options(cmd, cp.args);
  cmd->add_flag("--analytic", cp.analytic, "The file's per-vertex normals are exact: also measure against them")
      ->group("Lighting");
  add_view_options(cmd, cp.view, "480x360",
                   "eye,target,up as 9 numbers (mesh space): the pictures' camera and the scene's modelview, where "
                   "--lights auto places its rig (default: the scene's)");
  cmd->add_option("--diff-gain", cp.diff_gain, "Difference images show |a - b| times this (default 8)")
      ->check(CLI::Range(1, 255))->group("Picture");
  cmd->add_flag("-q,--quiet", cp.quiet, "Print nothing but errors")->group("Run");
  add_run_options(cmd, cp.run);
  return Command{cmd, [params] { return run_compare(*params); }, &params->input};
}

}  // namespace litbake::cli

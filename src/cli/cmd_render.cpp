// cli/cmd_render.cpp: `litbake render`, a picture of a mesh's vertex colours (Embree primary rays).
#include "commands.h"
#include "light_args.h"
#include "outputs.h"
#include "progress_bar.h"
#include "view_args.h"

#include <litbake/formats.h>
#include <litbake/render.h>
#include <litbake/scene.h>

#include <cctype>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <memory>

namespace litbake::cli {
namespace {

struct RenderParams {
  std::string input, output, scene;
  ViewArgs view;
  double threads = 0;  // checked by its option's rule (check_number) before it is narrowed
  bool quiet = false;
  bool force = false;
  bool read_outside_folder = false;
  RunArgs run;
};

// render writes PNG only: a picture named x.jpg would be a PNG under a JPEG name.
bool png_name(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

int run_render(const RenderParams& p) {
  const auto t0 = std::chrono::steady_clock::now();
  litbake::RenderOptions ro;
  if (std::string e = apply_view_args(p.view, ro); !e.empty()) return usage_error("render", e);
  std::optional<litbake::Camera> camera;
  if (!p.view.camera.empty()) {
    camera.emplace();
    if (litbake::OptionError e = parse_camera(p.view.camera, *camera))
      return usage_error("render", option_text(e, litbake::OptionStyle::cli));
  }
  if (OptionError e = check_number("threads", p.threads)) return usage_error("render", option_text(e, OptionStyle::cli));
  ro.threads = int(p.threads);
  if (is_generated_spec(p.input))
    return usage_error("render", "INPUT: render draws a mesh file's colours; " + p.input +
                                     " is a generated mesh, which has none (bake it to a file first)");
  if (!png_name(p.output))
    return usage_error("render", "-o: render writes PNG pictures; the name must end in .png, got '" + p.output + "'");
  LoadLimits limits;
  limits.read_outside_folder = p.read_outside_folder;
  std::vector<std::string> scene_file;
  if (!p.scene.empty()) scene_file.push_back(p.scene);
  if (OutputProblem o = check_outputs(files_run_reads({p.input}, scene_file, limits), {{p.output, "-o"}}, p.force))
    return error(o.path, o.reason);
  // The view: --camera, else the scene's modelview (its "camera"), else the identity.
  glm::mat4 view(1.0f);
  if (!p.scene.empty()) {
    litbake::Scene scene;
    if (litbake::Status s = litbake::load_scene(p.scene, scene); !s) return error(p.scene, s.message);
    view = scene.modelview;
  }
  if (camera) view = litbake::look_at(*camera);
  ro.explicit_camera = camera.has_value() || !p.scene.empty();

  litbake::BakedMesh mesh;
  litbake::Warnings warnings;
  if (litbake::Status s = litbake::load_for_render(p.input, mesh, warnings, limits); !s)
    return error(p.input, s.message);
  if (!p.quiet) print_warnings(p.input, warnings, std::size_t(p.run.max_warnings));
  litbake::View v;
  if (litbake::Status s = litbake::fit_view(mesh.positions, view, ro, v); !s)
    return error(view_error_subject(s.message, camera.has_value(), p.scene, p.input), s.message);
  litbake::Image img;
  ProgressBar bar{"render:"};
  if (progress_wanted(p.quiet, p.run.no_progress))
    ro.progress = [&bar](const litbake::RenderProgress& r) { bar.update(r.rows_done, r.rows_total, r.elapsed_s); };
  const litbake::Status rendered = litbake::render_mesh(mesh, v, ro, img);
  bar.finish();
  if (!rendered) return error(p.input, rendered.message);
  if (litbake::Status s = litbake::write_png(p.output, img); !s) return error(p.output, s.message);
  if (!p.quiet) {
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "litbake: rendered %s -> %s (%dx%d, %s, %d rays per pixel, %zu triangles) in %.3f s\n",
                 shown(p.input).c_str(), shown(p.output).c_str(), ro.width, ro.height, v.perspective ? "perspective" : "orthographic",
                 ro.samples * ro.samples, mesh.triangle_count(), secs);
  }
  return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto params = std::make_shared<RenderParams>();
  RenderParams& rp = *params;
  CLI::App* cmd = app.add_subcommand("render", "Draw a mesh's vertex colours (unlit) to a PNG with Embree rays");
  const auto colored = [](const litbake::FormatInfo& f) { return f.read && f.carries.colors; };
  const auto grey = [](const litbake::FormatInfo& f) { return f.read && !f.carries.colors; };
  cmd->add_option("MESH", rp.input,
                  "Mesh with vertex colours (" + litbake::format_list(colored, litbake::FormatWord::extension) + "; " +
                      litbake::format_list(grey, litbake::FormatWord::extension) + " drawn grey)")
      ->required();
  cmd->add_option("-o,--output", rp.output, "Output picture (.png)")->required();
  cmd->add_option("--scene", rp.scene, "Scene JSON whose modelview (or camera) is the view")->group("Picture");
  add_view_options(cmd, rp.view, "800x600",
                   "eye,target,up as 9 numbers (mesh space): the view (default: the scene's modelview)");
  cmd->add_option("--threads", rp.threads, "Worker threads (0 = all cores)")->type_name("N")->group("Run");
  cmd->add_flag("--force", rp.force, "Allow the picture to overwrite an input file")->group("Picture");
  add_side_file_option(cmd, rp.read_outside_folder);
  cmd->add_flag("-q,--quiet", rp.quiet, "Print nothing but errors")->group("Run");
  add_run_options(cmd, rp.run);
  return Command{cmd, [params] { return run_render(*params); }, &params->input};
}

}  // namespace litbake::cli

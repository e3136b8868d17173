// cli/light_args.h: options shared by `bake`, `render` and `compare`: the
// lights (--lights auto, --up), generated inputs (gen:...) and how much the
// run prints (--max-warnings, --no-progress).
#pragma once

#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/options.h>
#include <litbake/rig.h>
#include <litbake/scene.h>

#include <CLI/CLI.hpp>

#include <string>

namespace litbake::cli {

struct LightArgs {
  std::string lights = "scene";  // a LightSource's name
  std::string up;                // "" = the rig's own (y)
};

// Reads a --scene file and checks that the lighting can use it (a singular
// modelview has no normal matrix): either failure is the scene file's, said
// before any mesh is read.
inline Status load_lit_scene(const std::string& path, Scene& scene) {
  if (Status s = load_scene(path, scene); !s) return s;
  PreparedLighting lighting;
  return prepare_lighting(scene, lighting);
}

inline void add_light_options(CLI::App* app, LightArgs& a) {
  app->add_option("--lights", a.lights,
                  "scene (the scene's lights, default) or auto: a key, fill and rim rig that frames the mesh "
                  "(replaces the scene's lights; docs/scene-format.md)")
      ->check(CLI::IsMember(option_names<LightSource>()))
      ->group("Lighting");
  app->add_option("--up", a.up, "The mesh's up axis for the light rig: x, y (default), z, -x, -y or -z")
      ->group("Lighting");
}

// BakeOptions::lights and ::up (the bake applies them: scene_for_bake; an
// unknown axis is validate()'s to refuse: up_option).
inline void light_options(const LightArgs& a, BakeOptions& o) {
  parse_option(a.lights, o.lights);  // checked by add_light_options
  if (!a.up.empty()) o.up = up_option(a.up);
}

struct RunArgs {
  int max_warnings = 5;
  bool no_progress = false;
};

inline void add_run_options(CLI::App* app, RunArgs& r) {
  app->add_option("--max-warnings", r.max_warnings, "Print at most N warnings per file, then a count (default 5)")
      ->check(CLI::Range(0, 1 << 30))
      ->group("Run");
  app->add_flag("--no-progress", r.no_progress, "Draw no progress bar (drawn only on a terminal, after a second)")
      ->group("Run");
}

// --read-outside-folder, every command's: a mesh's side files may lie
// outside its folder (LoadLimits::read_outside_folder; docs/robustness.md,
// "Side files").
inline void add_side_file_option(CLI::App* app, bool& outside) {
  app->add_flag("--read-outside-folder", outside,
                "Let the mesh's side files (MTL libraries, glTF buffers and images) be read from relative paths "
                "outside its folder (../textures/a.png) and through links that lead out of it; absolute paths and "
                "URLs stay refused")
      ->group("Input");
}

// A mesh file (load_mesh: any format litbake reads), or a generated mesh
// (make_generated) when the name starts with "gen:".
inline Status load_input(const std::string& input, Mesh& mesh, Warnings& warnings, const LoadLimits& limits) {
  if (is_generated_spec(input)) return make_generated(input, mesh);
  return load_mesh(input, mesh, warnings, limits);
}

}  // namespace litbake::cli

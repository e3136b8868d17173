// cli/bake_args.cpp: the bake options on the command line and their
// mapping onto BakeOptions (bake_args.h).
#include "bake_args.h"

#include "view_args.h"

#include <litbake/export.h>
#include <litbake/lighting.h>

namespace litbake::cli {
namespace {

// A choice whose accepted values are the vocabulary's names for E.
template <class E>
CLI::Option* add_choice(CLI::App* app, const std::string& name, std::string& value, const std::string& help,
                        const std::string& group) {
  return app->add_option(name, value, help)->check(CLI::IsMember(option_names<E>()))->group(group);
}

// A number, range-checked later by its option's rule (check_number).
CLI::Option* add_number(CLI::App* app, const std::string& name, double& value, const std::string& help,
                        const std::string& group, const char* type = "NUMBER") {
  return app->add_option(name, value, help)->type_name(type)->group(group);
}

void add_crease_angle(CLI::App* app, BakeArgs& a, const std::string& help) {
  add_number(app, "--crease-angle", a.crease_angle, help, "Lighting", "DEG");
}

void add_error_measure(CLI::App* app, BakeArgs& a, const std::string& measure_help) {
  app->add_flag("--measure-error", a.measure_error, measure_help)->group("Error");
  add_number(app, "--error-density", a.error_density,
             "With --measure-error (and --fit least-squares, --max-error): sub-triangles of an average "
             "triangle (with --max-error, of the input, in every pass), 3 samples each (default 4)",
             "Error", "D");
}

void add_threads(CLI::App* app, BakeArgs& a) {
  add_number(app, "--threads", a.threads, "Worker threads (0 = all cores)", "Run", "N");
}

void add_lighting(CLI::App* bake, BakeArgs& a) {
  add_choice<Shading>(bake, "--shading", a.shading,
                      "smooth (shared vertices), flat (a colour per face) or crease (split only at sharp edges)",
                      "Lighting");
  add_crease_angle(bake, a,
                   "With --shading crease: edges whose faces meet at more than DEG degrees stay sharp (default 30)");
  bake->add_option("--normals", a.normals, "auto (file normals if present, else angle), file, or a weighting")
      ->check(CLI::IsMember(normals_names()))
      ->group("Lighting");
  bake->add_option("--materials", a.materials, "file (MTL materials where present) or scene (the scene's material)")
      ->check(CLI::IsMember({"file", "scene"}))
      ->group("Lighting");
  add_choice<ColorFit>(bake, "--fit", a.fit,
                       "Vertex colours: point (lit at each vertex, default) or least-squares (fit to per-pixel "
                       "lighting)",
                       "Lighting");
  add_number(bake, "--fit-smoothing", a.fit_smoothing,
             "With --fit least-squares: weight W of the penalty on gradient jumps across edges (Mach bands; "
             "default 0: none)",
             "Lighting", "W");
  bake->add_flag("--hdr", a.hdr, "Keep values outside [0, 1] (needs --colors float)")->group("Lighting");
  add_camera_option(bake, a.camera, "eye,target,up as 9 numbers: the scene's modelview, and where --lights auto "
                                    "places its rig", "Lighting");
  add_light_options(bake, a.light);
}

void add_rays(CLI::App* bake, BakeArgs& a) {
  const std::string group = "Shadows and AO";
  bake->add_flag("--shadows", a.shadows, "Ray-traced shadows from the lights with cast_shadows (Embree)")->group(group);
  add_number(bake, "--shadow-samples", a.shadow_samples, "Rays per vertex for a light with an area (default 16)",
             group, "N");
  add_number(bake, "--ao", a.ao, "Ambient occlusion with N cosine-weighted rays per vertex (0 = off)", group, "N");
  add_number(bake, "--ao-distance", a.ao_distance,
             "AO ray length in mesh units, or inf (default: 10% of the bounding-box diagonal)", group, "D");
  add_choice<AoMode>(bake, "--ao-mode", a.ao_mode,
                     "What AO darkens: ambient (the ambient terms only, as OpenGL), full (the whole colour) or "
                     "auto (default: full under --lights auto or a scene's rig, whose lights have no ambient; "
                     "else ambient)",
                     group);
  add_number(bake, "--noise", a.noise,
             "With --ao N, --shadows or --bounces N: draw AO rays N at a time, the shadow rays of each light with "
             "a size --shadow-samples at a time and the bounce gather rays --bounce-samples at a time, until the "
             "standard error the AO factor and each light's visibility put in the colour, and that of the first "
             "bounce's gathered light, is at most E 8-bit steps, or --max-samples (default 0: fixed counts)",
             group, "E");
  add_number(bake, "--max-samples", a.max_samples, "With --noise: at most N AO rays, N shadow rays per light and N gather rays per vertex (default 1024)", group,
             "N");
  add_number(bake, "--bounces", a.bounces,
             "Diffuse inter-reflection: N bounces of diffuse light gathered from the surfaces around (default 0: "
             "none; rays that hit nothing see the scene's \"environment\")",
             group, "N");
  add_number(bake, "--bounce-samples", a.bounce_samples,
             "With --bounces: cosine-weighted gather rays per vertex, traced once for every bounce, and a point on "
             "the emitting triangles for every two where they cover at most a quarter of the area (default 64)",
             group, "N");
  bake->add_flag("--write-ao", a.write_ao, "Also write the AO factor as a vertex attribute (PLY float ao, glTF _AO)")
      ->group(group);
  bake->add_flag("--ao-to-alpha", a.ao_to_alpha,
                 "Write the AO factor as the vertex alpha (PLY alpha, glTF COLOR_0 alpha; OBJ has no alpha)")
      ->group(group);
}

void add_refinement(CLI::App* bake, BakeArgs& a) {
  add_error_measure(bake, a,
                    "Measure the bake against per-pixel lighting (RMS, p99, max in 8-bit steps; summary and --stats)");
  add_number(bake, "--max-error", a.max_error,
             "Refine: split triangles whose RMS error exceeds E 8-bit steps until none does or the vertex budget "
             "is spent (default 0: off)",
             "Error", "E");
  add_number(bake, "--max-vertices", a.max_vertices,
             "With --max-error: the mesh's vertex budget, input vertices included (default 1000000)", "Error", "N");
}

void add_output_and_run(CLI::App* bake, BakeArgs& a) {
  add_choice<ColorType>(bake, "--colors", a.colors, "PLY / glTF colour type: uchar (default) or float", "Output");
  add_choice<TextureMode>(bake, "--texture", a.texture,
                          "The diffuse (glTF base colour) texture: keep (default: kept, the viewer multiplies it by "
                          "the lit colour as GL_MODULATE), ignore, or bake (multiplied into the vertex colours)",
                          "Output");
  bake->add_flag("--ascii", a.ascii, "Write ASCII PLY instead of binary")->group("Output");
  bake->add_flag("--write-normals", a.write_normals, "Also write the normals used")->group("Output");
  bake->add_flag("--force", a.force, "Allow the output to overwrite the input")->group("Output");
  add_threads(bake, a);
  add_choice<KernelVariant>(bake, "--kernel", a.kernel,
                            "Lighting kernel: exact (SIMD float, default), double, fast (approximate rsqrt/pow, "
                            "~3e-3), scalar",
                            "Run");
}

// Stores a number in its field once its option's rule has passed it.
template <class T>
OptionError store(const char* option, double value, T& field) {
  if (OptionError e = check_number(option, value)) return e;
  field = T(value);
  return {};
}

OptionError numbers(const BakeArgs& a, const std::vector<std::string>& given, BakeOptions& o) {
  bool ao_distance_given = false;
  for (const std::string& g : given) ao_distance_given |= g == "ao-distance";
  for (OptionError e : {store("crease-angle", a.crease_angle, o.crease_angle), store("threads", a.threads, o.threads),
                        store("shadow-samples", a.shadow_samples, o.rays.shadow_samples),
                        store("ao", a.ao, o.rays.ao_samples),
                        store("noise", a.noise, o.rays.noise),
                        store("max-samples", a.max_samples, o.rays.max_samples),
                        store("bounces", a.bounces, o.rays.bounces),
                        store("bounce-samples", a.bounce_samples, o.rays.bounce_samples),
                        // Given, 0 is refused; the field's 0 is the default length.
                        ao_distance_given ? store("ao-distance", a.ao_distance, o.rays.ao_distance) : OptionError{},
                        store("error-density", a.error_density, o.error_density),
                        store("fit-smoothing", a.fit_smoothing, o.fit_smoothing),
                        store("max-error", a.max_error, o.max_error),
                        store("max-vertices", a.max_vertices, o.max_vertices)})
    if (e) return e;
  return {};
}

// The choices (checked by CLI::IsMember) and the flags.
void choices_and_flags(const BakeArgs& a, BakeOptions& o) {
  parse_option(a.shading, o.shading);
  parse_normals(a.normals, o.normals, o.weighting);
  o.file_materials = a.materials == "file";
  parse_option(a.fit, o.fit);
  parse_option(a.colors, o.write.colors);
  parse_option(a.texture, o.write.texture);
  parse_option(a.kernel, o.kernel);
  parse_option(a.ao_mode, o.ao_mode);
  o.clamp = !a.hdr;
  o.write.ascii = a.ascii;
  o.write.normals = a.write_normals;
  o.force = a.force;
  o.load.read_outside_folder = a.read_outside_folder;
  o.option_style = OptionStyle::cli;
  o.rays.shadows = a.shadows;
  o.write_ao = a.write_ao;
  o.ao_to_alpha = a.ao_to_alpha;
  o.measure_error = a.measure_error;
  light_options(a.light, o);
}

}  // namespace

void add_bake_options(CLI::App* bake, BakeArgs& a) {
  add_lighting(bake, a);
  add_rays(bake, a);
  add_refinement(bake, a);
  add_output_and_run(bake, a);
  add_side_file_option(bake, a.read_outside_folder);
}

void add_compare_bake_options(CLI::App* compare, BakeArgs& a) {
  add_crease_angle(compare, a, "Crease variant: edges sharper than DEG degrees stay sharp (default 30)");
  add_error_measure(compare, a, "Also measure each variant's surface error against per-pixel lighting (RMS, p99, max)");
  add_threads(compare, a);
  add_light_options(compare, a.light);
  add_side_file_option(compare, a.read_outside_folder);
}

std::vector<std::string> given_options(const CLI::App* app) {
  std::vector<std::string> given;
  for (const CLI::Option* opt : app->get_options())
    if (opt->count() > 0 && !opt->get_lnames().empty()) given.push_back(opt->get_lnames().front());
  return given;
}

OptionError bake_options(const BakeArgs& a, const std::vector<std::string>& given, const std::string& output,
                         BakeOptions& o) {
  if (OptionError e = numbers(a, given, o)) return e;
  choices_and_flags(a, o);
  if (!a.camera.empty()) {
    Camera camera;
    if (OptionError e = parse_camera(a.camera, camera)) return e;
    o.camera = camera;
  }
  return validate(o, output);
}

}  // namespace litbake::cli

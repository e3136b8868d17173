// cli/cmd_bake.cpp: `litbake bake`, light a mesh and write it with vertex colours.
#include "commands.h"
#include "light_args.h"
#include "outputs.h"
#include "progress_bar.h"
#include "view_args.h"

#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/formats.h>
#include <litbake/options.h>
#include <litbake/rig.h>
#include <litbake/scene.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace litbake::cli {
namespace {

struct BakeParams {
  std::string input, output, scene, stats;
  std::string shading = "smooth", normals = "auto", colors = "uchar", materials = "file";
  bool ascii = false, write_normals = false, quiet = false, force = false, hdr = false;
  int threads = 0;
  std::string kernel = "exact";
  double crease_angle = 30.0;
  bool shadows = false, write_ao = false, ao_to_alpha = false;
  int shadow_samples = 16, ao = 0;
  std::string ao_mode = "ambient";
  // Given on the command line (ignored_option_warnings).
  const CLI::Option* crease_angle_option = nullptr;
  const CLI::Option* shadow_samples_option = nullptr;
  double ao_distance = 0.0;
  bool measure_error = false;
  double error_density = 4.0;
  std::string fit = "point";
  double fit_smoothing = 0.0;
  double max_error = 0.0;
  std::size_t max_vertices = 1000000;
  // Many inputs, the rig, the camera and how much is printed (bake_inputs).
  std::vector<std::string> inputs;  // INPUT...; `input` is the one being baked
  std::string output_dir, format = "ply", camera;
  LightArgs light;
  RunArgs run;
};

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

// The summary on stderr: warnings, counts, stage times and rays.
void print_summary(const BakeParams& p, const litbake::BakeReport& report) {
  print_warnings(p.input, report.warnings, std::size_t(p.run.max_warnings));
  std::fprintf(stderr, "litbake: baked %s -> %s\n", p.input.c_str(), p.output.c_str());
  const litbake::BakeCounts& c = report.counts;
  std::fprintf(stderr, "  faces:    input %zu (%zu triangles), output %zu; degenerate %zu, repeated-index %zu, triangulated polygons %zu\n",
               c.input_faces, c.input_triangles, c.output_faces, c.degenerate_faces, c.repeated_index_faces,
               c.polygons_triangulated);
  std::fprintf(stderr, "  vertices: input %zu, output %zu; duplicated %zu, unused %zu, fallback normals %zu\n",
               c.input_vertices, c.output_vertices, c.duplicated_vertices, c.unused_vertices, c.fallback_normals);
  std::string stages;
  const litbake::BakeStages& st = report.stages;
  for (const auto& [name, seconds] : {std::pair{"load", st.load}, std::pair{"normals", st.normals},
                                      std::pair{"shade", st.shade}, std::pair{"rays", st.rays},
                                      std::pair{"write", st.write}, std::pair{"fit", st.fit},
                                      std::pair{"fit solve", st.fit_solve},
                                      std::pair{"error", st.error}, std::pair{"refine", st.refine}}) {
    if (!seconds) continue;
    stages += std::string(stages.empty() ? "" : ", ") + name + " " + fmt_seconds(*seconds);
  }
  std::fprintf(stderr, "  stages:   %s\n", stages.c_str());
  if (report.error)
    std::fprintf(stderr, "  error:    rms %.3f, p99 %.3f, max %.3f (8-bit steps; %zu samples, density %g)\n",
                 report.error->rms, report.error->p99, report.error->max, report.error->samples, report.error_density);
  if (c.shadow_rays)
    std::fprintf(stderr, "  rays:     shadow %llu, ambient occlusion %llu\n", (unsigned long long)*c.shadow_rays,
                 (unsigned long long)c.ao_rays.value_or(0));
  if (c.fit_clamped)
    std::fprintf(stderr, "  fit:      least squares, %llu values clamped to [0, 1]\n", (unsigned long long)*c.fit_clamped);
  if (const auto& r = report.refine)
    std::fprintf(stderr,
                 "  refine:   %zu passes, added %zu vertices and %zu triangles; largest triangle RMS error %.3f steps, "
                 "%zu triangles over the limit%s\n",
                 r->passes, r->vertices_added, r->triangles_added, r->max_triangle_error, r->triangles_over,
                 r->budget_hit ? " (the vertex budget stopped it)" : "");
}

// What a failed run leaves: nothing it changed (docs/robustness.md). The
// mesh is written first (atomically, by bake_file), then --stats; if the
// stats cannot be written, the mesh output is put back as it was: removed if
// it is new, or its old content restored from a hard link made before the
// bake (`.NAME.litbake-old-XXXXXX` beside it, deleted when the run ends and
// by the signal handlers while it exists).
class OutputRestorePoint {
 public:
  explicit OutputRestorePoint(const std::string& path) : path_(path) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0) return;  // new output: removing it restores the state
    existed_ = true;
    if (!S_ISREG(st.st_mode)) return;             // a device, a pipe or a link: written in place, nothing to keep
    for (int attempt = 0; attempt < 100 && backup_.empty(); ++attempt) {
      const std::string candidate = sibling(".litbake-old-" + std::to_string(::getpid()) + "-" + std::to_string(attempt));
      if (::link(path.c_str(), candidate.c_str()) == 0) backup_ = candidate;
      else if (errno != EEXIST) break;
    }
    if (!backup_.empty()) guard_ = std::make_unique<litbake::RemoveOnSignal>(backup_);
  }
  ~OutputRestorePoint() {
    if (!backup_.empty()) ::unlink(backup_.c_str());
  }
  OutputRestorePoint(const OutputRestorePoint&) = delete;
  OutputRestorePoint& operator=(const OutputRestorePoint&) = delete;

  // Puts the output back as it was before the run.
  void restore() {
    if (!existed_) ::unlink(path_.c_str());
    else if (!backup_.empty() && ::rename(backup_.c_str(), path_.c_str()) == 0) backup_.clear();
  }

 private:
  std::string sibling(const std::string& suffix) const {
    const std::size_t slash = path_.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path_ : path_.substr(slash + 1);
    return dir + "." + name + suffix;
  }
  std::string path_, backup_;
  bool existed_ = false;
  std::unique_ptr<litbake::RemoveOnSignal> guard_;
};

// CLI11's Range lets NaN through (every comparison with NaN is false).
CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) {
        try {
          std::size_t k = 0;
          const double v = std::stod(s, &k);
          if (k == s.size() && v >= lo && v <= hi) return std::string();
        } catch (...) {
        }
        return "must be a number from " + std::to_string(int(lo)) + " to " + std::to_string(int(hi)) + ", got " + s;
      },
      "NUMBER in [" + std::to_string(int(lo)) + ", " + std::to_string(int(hi)) + "]");
}

// One line per option given that cannot change the output (a warning, not an
// error: the bake is still what was asked, the option is merely idle).
std::vector<std::string> ignored_option_warnings(const BakeParams& p, const litbake::Scene& scene) {
  std::vector<std::string> w;
  if (p.crease_angle_option->count() > 0 && p.shading != "crease")
    w.push_back("--crease-angle has no effect without --shading crease");
  if (p.shadow_samples_option->count() > 0) {
    const bool area = std::any_of(scene.lights.begin(), scene.lights.end(), [](const litbake::Light& l) {
      return l.area.shape != litbake::LightShape::point;
    });
    if (!p.shadows) w.push_back("--shadow-samples has no effect without --shadows");
    else if (!area) w.push_back("--shadow-samples has no effect: no light of the scene has an \"area\" (a point light casts one ray)");
  }
  if (p.ao_mode == "full" && p.ao == 0) w.push_back("--ao-mode full has no effect without --ao N");
  if (p.fit_smoothing > 0.0 && p.fit != "least-squares")
    w.push_back("--fit-smoothing has no effect without --fit least-squares");
  // What the output's format cannot carry (an AO attribute, alpha): the
  // library's idle_options, from the format table.
  litbake::BakeOptions carried;
  carried.write_ao = p.write_ao;
  carried.ao_to_alpha = p.ao_to_alpha;
  const std::string output = p.output_dir.empty() ? p.output : "out." + p.format;
  for (const litbake::OptionError& e : litbake::idle_options(carried, {}, scene, output))
    if (e.option == "write-ao" || e.option == "ao-to-alpha") w.push_back("--" + e.option + " " + e.message);
  return w;
}

// Bakes p.input to p.output: bake_file for a plain file and scene; for a
// generated mesh or a scene with a
// light rig, bake_file's steps with the program's own reader (load_input)
// and the rig applied once the mesh is loaded.
litbake::Status bake_one(const BakeParams& p, const litbake::Scene& scene, const litbake::BakeOptions& opt,
                         litbake::BakeReport& report, std::string& failed) {
  if (!scene.rig && !litbake::is_generated_spec(p.input))
    return litbake::bake_file(p.input, p.output, scene, opt, report, failed);
  std::optional<glm::mat4> camera;
  if (!p.camera.empty()) parse_camera(p.camera, camera);  // checked in run_bake
  litbake::FileSteps steps;
  steps.load = load_input;
  steps.prepare_scene = [&camera](const litbake::Mesh& mesh, litbake::Scene& lit) {
    return litbake::apply_light_rig(mesh.positions, camera, lit);
  };
  return litbake::bake_file(p.input, p.output, scene, opt, steps, report, failed);
}

// The scene with --camera, --lights and --up applied; "" or an error message.
std::string prepare_scene(const BakeParams& p, litbake::Scene& scene) {
  if (!p.camera.empty()) {
    std::optional<glm::mat4> camera;
    if (std::string e = parse_camera(p.camera, camera); !e.empty()) return e;
    // The camera is the scene's modelview, as the scene's "camera" would be.
    scene.modelview = *camera;
  }
  apply_light_args(p.light, scene);
  return "";
}

// Several inputs (or --output-dir): each baked to OUT/<stem>.<format> with the
// same scene; a failure is one line and the others go on. Returns 0 when all
// were baked, 1 otherwise; the last line says how many.
int bake_inputs(const BakeParams& base, const litbake::Scene& scene, const litbake::BakeOptions& opt,
                ProgressBar& bar) {
  namespace fs = std::filesystem;
  std::vector<std::string> outputs;
  std::vector<NamedPath> named;
  std::vector<std::string> read;
  for (const std::string& in : base.inputs) {
    const std::string stem = litbake::is_generated_spec(in) ? in.substr(4) : fs::path(in).stem().string();
    std::string name = stem;
    for (char& c : name)
      if (c == ':' || c == '/') c = '-';  // gen:uvsphere:16x32 -> uvsphere-16x32
    outputs.push_back((fs::path(base.output_dir) / (name + "." + base.format)).string());
    named.push_back({outputs.back(), "--output-dir", true});  // the folder is made below
    if (!litbake::is_generated_spec(in)) read.push_back(in);
  }
  if (!base.scene.empty()) read.push_back(base.scene);
  // Two inputs with one stem give one output name: refused here, before any work.
  if (OutputProblem o = check_outputs(read, named, base.force)) return error(o.path, o.reason);
  std::error_code ec;
  fs::create_directories(base.output_dir, ec);
  if (ec) return error(base.output_dir, "cannot create the output directory: " + ec.message());
  std::size_t ok = 0;
  for (std::size_t i = 0; i < base.inputs.size(); ++i) {
    BakeParams p = base;
    p.input = base.inputs[i];
    p.output = outputs[i];
    litbake::BakeReport report;
    std::string failed;
    const litbake::Status s = bake_one(p, scene, opt, report, failed);
    bar.finish();
    if (!s) {
      error(failed.empty() ? p.input : failed, s.message);
      continue;
    }
    ++ok;
    if (!p.quiet) print_summary(p, report);
  }
  std::fprintf(stderr, "litbake: baked %zu of %zu files\n", ok, base.inputs.size());
  return ok == base.inputs.size() ? 0 : kExitError;
}

int run_bake(const BakeParams& params) {
  BakeParams p = params;
  if (p.output_dir.empty()) {
    if (p.output.empty()) return usage_error("bake", "give -o OUTPUT (one input) or --output-dir DIR");
    if (p.inputs.size() != 1) return usage_error("bake", "several inputs need --output-dir DIR instead of -o");
  } else if (!p.output.empty()) {
    return usage_error("bake", "give -o or --output-dir, not both");
  }
  p.input = p.inputs.front();
  litbake::Scene scene = litbake::default_scene();
  if (!p.scene.empty()) {
    if (litbake::Status s = load_lit_scene(p.scene, scene); !s) return error(p.scene, s.message);
  }
  if (std::string e = prepare_scene(p, scene); !e.empty()) return usage_error("bake", e);
  litbake::BakeOptions opt;
  opt.shading = p.shading == "flat"     ? litbake::Shading::flat
                : p.shading == "crease" ? litbake::Shading::crease
                                        : litbake::Shading::smooth;
  opt.crease_angle = p.crease_angle;
  litbake::parse_normals(p.normals, opt.normals, opt.weighting);  // checked by CLI::IsMember below
  opt.write.colors = p.colors == "float" ? litbake::ColorType::float32 : litbake::ColorType::uchar;
  opt.write.ascii = p.ascii;
  opt.write.normals = p.write_normals;
  opt.clamp = !p.hdr;
  opt.file_materials = p.materials == "file";
  opt.threads = p.threads;
  litbake::parse_kernel_variant(p.kernel, opt.kernel);  // checked by CLI::IsMember below
  opt.force = p.force;
  opt.rays.shadows = p.shadows;
  opt.rays.shadow_samples = p.shadow_samples;
  opt.rays.ao_samples = p.ao;
  opt.rays.ao_distance = p.ao_distance;
  opt.write_ao = p.write_ao;
  opt.ao_mode = p.ao_mode == "full" ? litbake::AoMode::full : litbake::AoMode::ambient;
  opt.ao_to_alpha = p.ao_to_alpha;
  opt.measure_error = p.measure_error;
  opt.error_density = p.error_density;
  opt.fit = p.fit == "least-squares" ? litbake::ColorFit::least_squares : litbake::ColorFit::point;
  opt.fit_smoothing = p.fit_smoothing;
  opt.max_error = p.max_error;
  opt.max_vertices = p.max_vertices;
  if (p.write_ao && p.ao == 0) return usage_error("bake", "--write-ao needs --ao N (N > 0)");
  if (p.ao_to_alpha && p.ao == 0) return usage_error("bake", "--ao-to-alpha needs --ao N (N > 0)");
  if (p.hdr && opt.write.colors != litbake::ColorType::float32)
    return usage_error("bake", "--hdr keeps values outside [0, 1], which needs --colors float");
  if (p.output_dir.empty()) {  // bake_inputs guards its own outputs
    std::vector<NamedPath> outputs = {{p.output, "-o"}};
    if (!p.stats.empty()) outputs.push_back({p.stats, "--stats"});
    std::vector<std::string> inputs;
    if (!litbake::is_generated_spec(p.input)) inputs.push_back(p.input);
    if (!p.scene.empty()) inputs.push_back(p.scene);
    if (OutputProblem o = check_outputs(inputs, outputs, p.force)) return error(o.path, o.reason);
  }
  if (!p.quiet)
    for (const std::string& w : ignored_option_warnings(p, scene)) std::fprintf(stderr, "litbake: warning: %s\n", w.c_str());
  auto bar = std::make_shared<ProgressBar>();
  bar->label = "rays:";
  if (progress_wanted(p.quiet, p.run))
    opt.rays.progress = [bar](const litbake::RayProgress& r) {
      const double rate = r.elapsed_s > 0.0 ? double(r.rays_done) / r.elapsed_s : 0.0;
      char text[32];
      std::snprintf(text, sizeof text, "%.2f Mrays/s", rate * 1e-6);
      bar->update(double(r.rays_done), double(r.rays_total), r.elapsed_s, text);
    };
  if (!p.output_dir.empty()) {
    return bake_inputs(p, scene, opt, *bar);
  }

  OutputRestorePoint restore_point(p.output);
  litbake::BakeReport report;
  std::string failed;
  const litbake::Status bs = bake_one(p, scene, opt, report, failed);
  bar->finish();
  if (!bs) return error(failed, bs.message);
  if (!p.stats.empty()) {
    if (litbake::Status s = litbake::write_text_file(p.stats, report.to_json() + "\n"); !s) {
      restore_point.restore();
      return error(p.stats, s.message + " (the baked mesh was not kept)");
    }
  }
  if (!p.quiet) print_summary(p, report);
  return 0;
}

// --output-dir, --format and --camera (bake_inputs, prepare_scene).
void add_many_files_options(CLI::App* bake, BakeParams& bp) {
  bake->add_option("--output-dir", bp.output_dir, "Bake every input to DIR/<stem>.<format> (instead of -o)")
      ->group("Output");
  std::vector<std::string> formats;  // the extensions of the formats litbake writes, without the dot
  for (const litbake::FormatInfo& f : litbake::mesh_formats())
    if (f.write)
      for (std::string_view ext : f.extensions) formats.emplace_back(ext.substr(1));
  bake->add_option("--format", bp.format,
                   "With --output-dir: " +
                       litbake::format_list([](const litbake::FormatInfo& f) { return f.write; },
                                            litbake::FormatWord::extension) +
                       " without the dot (default ply)")
      ->check(CLI::IsMember(formats))
      ->group("Output");
  bake->add_option("--camera", bp.camera,
                   "eye,target,up as 9 numbers: the scene's modelview, and where --lights auto places its rig")
      ->group("Lighting");
}

}  // namespace

Command add_bake_command(CLI::App& app) {
  auto params = std::make_shared<BakeParams>();
  BakeParams& bp = *params;
  CLI::App* bake = app.add_subcommand("bake", "Light a mesh and write it with vertex colours");
  bake->add_option("INPUT", bp.inputs,
                   "Input meshes (" + litbake::format_extensions(litbake::FormatUse::read) +
                       "), or generated: gen:uvsphere:RxS, gen:icosphere:L, gen:torus:UxV")
      ->required();
  bake->add_option("-o,--output", bp.output,
                   "Output mesh (" + litbake::format_extensions(litbake::FormatUse::write) + "), for one input");
  add_many_files_options(bake, bp);
  bake->add_option("--scene", bp.scene, "Scene JSON (default: OpenGL's default state with light 0)")->group("Lighting");
  bake->add_option("--shading", bp.shading,
                   "smooth (shared vertices), flat (a colour per face) or crease (split only at sharp edges)")
      ->check(CLI::IsMember({"smooth", "flat", "crease"}))->group("Lighting");
  bp.crease_angle_option = bake->add_option("--crease-angle", bp.crease_angle,
                   "With --shading crease: edges whose faces meet at more than DEG degrees stay sharp (default 30)")
      ->check(finite_in(0.0, 180.0))->group("Lighting");
  bake->add_option("--normals", bp.normals,
                   "auto (file normals if present, else angle), file, uniform, area, angle, max")
      ->check(CLI::IsMember({"auto", "file", "uniform", "area", "angle", "max"}))->group("Lighting");
  bake->add_option("--materials", bp.materials, "file (MTL materials where present) or scene (the scene's material)")
      ->check(CLI::IsMember({"file", "scene"}))->group("Lighting");
  bake->add_flag("--shadows", bp.shadows, "Ray-traced shadows from the lights with cast_shadows (Embree)")
      ->group("Shadows and AO");
  bp.shadow_samples_option = bake->add_option("--shadow-samples", bp.shadow_samples, "Rays per vertex for a light with an area (default 16)")
      ->check(CLI::Range(1, 1 << 20))->group("Shadows and AO");
  bake->add_option("--ao", bp.ao, "Ambient occlusion with N cosine-weighted rays per vertex (0 = off)")
      ->check(CLI::Range(0, 1 << 20))->group("Shadows and AO");
  bake->add_option("--ao-distance", bp.ao_distance,
                   "AO ray length in mesh units, or inf (default: 10% of the bounding-box diagonal)")
      ->check([](const std::string& s) {
        // The ray length is a float: a positive double that rounds to 0 in
        // float would silently mean the default.
        const std::string why = "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf";
        try {
          std::size_t k = 0;
          const double v = std::stod(s, &k);
          if (k != s.size() || std::isnan(v) || !(v >= double(FLT_MIN))) return why;
        } catch (...) {
          return why;
        }
        return std::string();
      })
      ->group("Shadows and AO");
  bake->add_option("--ao-mode", bp.ao_mode,
                   "What AO darkens: ambient (the ambient terms only, as OpenGL; default) or full (the whole colour)")
      ->check(CLI::IsMember({"ambient", "full"}))->group("Shadows and AO");
  bake->add_flag("--write-ao", bp.write_ao, "Also write the AO factor as a vertex attribute (PLY float ao, glTF _AO)")
      ->group("Shadows and AO");
  bake->add_flag("--ao-to-alpha", bp.ao_to_alpha,
                 "Write the AO factor as the vertex alpha (PLY alpha, glTF COLOR_0 alpha; OBJ has no alpha)")
      ->group("Shadows and AO");
  bake->add_option("--fit", bp.fit,
                   "Vertex colours: point (lit at each vertex, default) or least-squares (fit to per-pixel lighting)")
      ->check(CLI::IsMember({"point", "least-squares"}))->group("Lighting");
  bake->add_option("--fit-smoothing", bp.fit_smoothing,
                   "With --fit least-squares: weight W of the penalty on gradient jumps across edges (Mach bands; "
                   "default 0: none)")
      ->check(finite_in(0.0, 1e6))->group("Lighting");
  bake->add_flag("--measure-error", bp.measure_error,
                 "Measure the bake against per-pixel lighting (RMS, p99, max in 8-bit steps; summary and --stats)")
      ->group("Error");
  bake->add_option("--error-density", bp.error_density,
                   "With --measure-error: sub-triangles of an average triangle, 3 samples each (default 4)")
      ->check(CLI::Range(1e-6, 1e6))->group("Error");
  bake->add_option("--max-error", bp.max_error,
                   "Refine: split triangles whose RMS error exceeds E 8-bit steps until none does or the "
                   "vertex budget is spent (default 0: off)")
      ->check(CLI::Range(0.0, 255.0))->group("Error");
  bake->add_option("--max-vertices", bp.max_vertices,
                   "With --max-error: the mesh's vertex budget, input vertices included (default 1000000)")
      ->check(CLI::Range(std::size_t(1), std::size_t(1) << 31))->group("Error");
  bake->add_flag("--hdr", bp.hdr, "Keep values outside [0, 1] (needs --colors float)")->group("Lighting");
  bake->add_option("--colors", bp.colors, "PLY / glTF colour type: uchar (default) or float")
      ->check(CLI::IsMember({"uchar", "float"}))->group("Output");
  bake->add_flag("--ascii", bp.ascii, "Write ASCII PLY instead of binary")->group("Output");
  bake->add_flag("--write-normals", bp.write_normals, "Also write the normals used")->group("Output");
  bake->add_flag("--force", bp.force, "Allow the output to overwrite the input")->group("Output");
  bake->add_option("--threads", bp.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->group("Run");
  bake->add_option("--kernel", bp.kernel,
                   "Lighting kernel: exact (SIMD float, default), double, fast (approximate rsqrt/pow, ~3e-3), scalar")
      ->check(CLI::IsMember({"exact", "double", "fast", "scalar"}))->group("Run");
  bake->add_flag("-q,--quiet", bp.quiet, "Print nothing but errors")->group("Run");
  bake->add_option("--stats", bp.stats, "Write counts and stage timings as JSON to this file")->group("Run");
  add_light_options(bake, bp.light);
  add_run_options(bake, bp.run);

  return Command{bake, [params] { return run_bake(*params); }, &params->input};
}

}  // namespace litbake::cli

// cli/cmd_bake.cpp: `litbake bake`, light a mesh and write it with vertex
// colours. The arguments become BakeOptions (bake_args.h); the library
// bakes (bake_file, which checks the options and lights the scene
// scene_for_bake gives: camera, automatic lights, up, a scene's rig); this
// file prints what comes back.
#include "bake_args.h"
#include "commands.h"
#include "light_args.h"
#include "outputs.h"
#include "progress_bar.h"

#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/formats.h>
#include <litbake/generate.h>
#include <litbake/options.h>
#include <litbake/scene.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

namespace litbake::cli {
namespace {

struct BakeParams {
  std::vector<std::string> inputs;  // INPUT...
  std::string input;                // the one being baked (names errors that escape run_bake)
  std::string output, output_dir, format = "ply", scene, stats;
  bool quiet = false;
  BakeArgs args;
  RunArgs run;
  const CLI::App* app = nullptr;  // for the options given (given_options)
};

std::string fmt_seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

// "load 0.001 s, normals 0.000 s, ...": the stages that ran, in the order
// and with the labels of the stage list (bake_stages).
std::string stage_line(const BakeStages& st) {
  std::string line;
  for (const StageInfo& s : bake_stages())
    if (const std::optional<double>& seconds = st.*s.seconds)
      line += std::string(line.empty() ? "" : ", ") + s.label + " " + fmt_seconds(*seconds);
  return line;
}

// The summary on stderr: warnings, counts, stage times, the error, rays,
// the fit and refinement.
void print_summary(const std::string& input, const std::string& output, const BakeReport& report,
                   std::size_t max_warnings) {
  print_warnings(input, report.warnings, max_warnings);
  std::fprintf(stderr, "litbake: baked %s -> %s\n", shown(input).c_str(), shown(output).c_str());
  const BakeCounts& c = report.counts;
  std::fprintf(stderr, "  faces:    input %zu (%zu triangles), output %zu; degenerate %zu, repeated-index %zu, triangulated polygons %zu\n",
               c.input_faces, c.input_triangles, c.output_faces, c.degenerate_faces, c.repeated_index_faces,
               c.polygons_triangulated);
  std::fprintf(stderr, "  vertices: input %zu, output %zu; duplicated %zu, unused %zu, fallback normals %zu\n",
               c.input_vertices, c.output_vertices, c.duplicated_vertices, c.unused_vertices, c.fallback_normals);
  std::fprintf(stderr, "  stages:   %s\n", stage_line(report.stages).c_str());
  if (report.error)
    std::fprintf(stderr, "  error:    rms %.3f, p99 %.3f, max %.3f (8-bit steps; %zu samples, density %g)\n",
                 report.error->rms, report.error->p99, report.error->max, report.error->samples, report.error_density);
  if (c.shadow_rays)
    std::fprintf(stderr, "  rays:     shadow %llu, ambient occlusion %llu%s\n", (unsigned long long)*c.shadow_rays,
                 (unsigned long long)c.ao_rays.value_or(0),
                 c.bounce_rays ? (", bounce " + std::to_string(*c.bounce_rays)).c_str() : "");
  if (const auto& n = report.ao_noise)
    std::fprintf(stderr, "  noise:    AO standard error p50 %.3f, p90 %.3f, p99 %.3f, max %.3f (8-bit steps)\n",
                 double(n->p50), double(n->p90), double(n->p99), double(n->max));
  if (const auto& n = report.shadow_noise)
    std::fprintf(stderr, "  noise:    soft shadows standard error p50 %.3f, p90 %.3f, p99 %.3f, max %.3f (8-bit steps)\n",
                 double(n->p50), double(n->p90), double(n->p99), double(n->max));
  if (const auto& n = report.gather_noise)
    std::fprintf(stderr, "  noise:    bounce gathering standard error p50 %.3f, p90 %.3f, p99 %.3f, max %.3f (8-bit steps)\n",
                 double(n->p50), double(n->p90), double(n->p99), double(n->max));
  if (c.fit_clamped)
    std::fprintf(stderr, "  fit:      least squares, %llu values held at a bound of [0, 1]\n", (unsigned long long)*c.fit_clamped);
  if (const auto& r = report.refine)
    std::fprintf(stderr,
                 "  refine:   %zu passes, added %zu vertices and %zu triangles; largest triangle RMS error %.3f steps, "
                 "%zu triangles over the limit%s; samples lit %llu, kept from the pass before %llu\n",
                 r->passes, r->vertices_added, r->triangles_added, r->max_triangle_error, r->triangles_over,
                 r->budget_hit ? " (the vertex budget stopped it)" : "", (unsigned long long)r->samples_lit,
                 (unsigned long long)r->samples_kept);
}

// One input to one output: bake_file for a file, bake_file of the mesh in
// memory for a generated one. Running out of memory fails this input (a
// batch goes on with the next).
Status bake_one(const std::string& input, const std::string& output, const Scene& scene, const BakeOptions& opt,
                BakeReport& report, std::string& failed) {
  try {
    if (!is_generated_spec(input)) return bake_file(input, output, scene, opt, report, failed);
    Mesh mesh;
    if (Status s = make_generated(input, mesh); !s) {
      failed = input;
      return s;
    }
    return bake_file(std::move(mesh), output, scene, opt, report, failed);
  } catch (const std::bad_alloc&) {
    failed = input;
    return Status::error(kOutOfMemory);
  }
}

// OUT/<stem>.<format> for each input (gen:uvsphere:16x32 -> uvsphere-16x32).
std::vector<std::string> batch_outputs(const BakeParams& p) {
  namespace fs = std::filesystem;
  std::vector<std::string> outputs;
  for (const std::string& in : p.inputs) {
    std::string name = is_generated_spec(in) ? in.substr(4) : fs::path(in).stem().string();
    for (char& c : name)
      if (c == ':' || c == '/') c = '-';
    outputs.push_back((fs::path(p.output_dir) / (name + "." + p.format)).string());
  }
  return outputs;
}

// The files a run reads (every input with its side files, the scene) and
// writes (every output with the files its writer writes beside it,
// --stats), checked before any work (outputs.h).
OutputProblem check_files(const BakeParams& p, const std::vector<std::string>& outputs, const LoadLimits& limits) {
  std::vector<NamedPath> written;
  for (const std::string& o : outputs)
    add_mesh_output(written, o, p.output_dir.empty() ? "-o" : "--output-dir", !p.output_dir.empty());
  if (!p.stats.empty()) written.push_back({p.stats, "--stats"});
  std::vector<std::string> others;
  if (!p.scene.empty()) others.push_back(p.scene);
  return check_outputs(files_run_reads(p.inputs, others, limits), written, p.args.force);
}

// What a bake's progress draws (BakeOptions::progress), where the run wants bars.
std::shared_ptr<StageBar> stage_bar(const BakeParams& p, BakeOptions& opt) {
  auto bar = std::make_shared<StageBar>();
  if (progress_wanted(p.quiet, p.run.no_progress))
    opt.progress = [bar](const BakeProgress& progress) { bar->update(progress); };
  return bar;
}

// Several inputs (--output-dir): each baked to its output with the same
// scene and options; a failure is one line and the others go on. --stats
// writes one JSON file for the batch: {"files": [{"input", "output", and
// "report" (the bake's --stats object) or "error" (the line printed)}]}.
// Returns 0 when all were baked (and the stats written), 1 otherwise; the
// last line says how many.
int bake_inputs(const BakeParams& p, const std::vector<std::string>& outputs, const Scene& scene,
                BakeOptions opt) {
  std::error_code ec;
  std::filesystem::create_directories(p.output_dir, ec);
  if (ec) return error(p.output_dir, "cannot create the output directory: " + ec.message());
  const std::shared_ptr<StageBar> bar = stage_bar(p, opt);
  ProgressBar files{"files:"};
  const bool bars = progress_wanted(p.quiet, p.run.no_progress);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const std::size_t n = p.inputs.size();
  nlohmann::json stats = {{"files", nlohmann::json::array()}};
  std::size_t ok = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bars) {
      files.update(double(i), double(n), elapsed(), "file " + std::to_string(i + 1) + " of " + std::to_string(n));
      files.finish();
    }
    BakeReport report;
    std::string failed;
    const Status s = bake_one(p.inputs[i], outputs[i], scene, opt, report, failed);
    bar->finish();
    nlohmann::json entry = {{"input", p.inputs[i]}, {"output", outputs[i]}};
    if (s) {
      ++ok;
      entry["report"] = nlohmann::json::parse(report.to_json());
      if (!p.quiet) print_summary(p.inputs[i], outputs[i], report, std::size_t(p.run.max_warnings));
    } else {
      const std::string subject = failed.empty() ? p.inputs[i] : failed;
      error(subject, s.message);
      entry["error"] = subject + ": " + s.message;
    }
    stats["files"].push_back(std::move(entry));
  }
  if (bars) {
    files.update(double(n), double(n), elapsed(), std::to_string(n) + " of " + std::to_string(n) + " files");
    files.finish();
  }
  std::fprintf(stderr, "litbake: baked %zu of %zu files\n", ok, n);
  if (!p.stats.empty()) {
    const std::string text = stats.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    if (Status s = write_text_file(p.stats, text); !s) return error(p.stats, s.message);
  }
  return ok == n ? 0 : kExitError;
}

// One input to -o: the mesh, then --stats; a failed stats write puts the
// mesh output back as it was.
int bake_single(const BakeParams& p, const Scene& scene, BakeOptions opt) {
  const std::shared_ptr<StageBar> bar = stage_bar(p, opt);
  OutputRestorePoint restore_point(p.output);
  BakeReport report;
  std::string failed;
  const Status bs = bake_one(p.input, p.output, scene, opt, report, failed);
  bar->finish();
  if (!bs) return error(failed.empty() ? p.input : failed, bs.message);
  if (!p.stats.empty()) {
    if (Status s = write_text_file(p.stats, report.to_json() + "\n"); !s) {
      restore_point.restore();
      return error(p.stats, s.message + " (the baked mesh was not kept)");
    }
  }
  if (!p.quiet) print_summary(p.input, p.output, report, std::size_t(p.run.max_warnings));
  return 0;
}

// -o and --output-dir: one of them, -o for one input only, --format for
// --output-dir only; "" or the usage error.
std::string output_usage(const BakeParams& p, const std::vector<std::string>& given) {
  if (p.output_dir.empty()) {
    if (p.output.empty()) return "give -o OUTPUT (one input) or --output-dir DIR";
    if (p.inputs.size() != 1) return "several inputs need --output-dir DIR instead of -o";
    for (const std::string& g : given)
      if (g == "format")
        return "--format " + p.format + " applies to --output-dir only: with -o " + p.output +
               " the output's name picks the format";
  } else if (!p.output.empty()) {
    return "give -o or --output-dir, not both";
  }
  return "";
}

int run_bake(BakeParams& p) {
  const std::vector<std::string> given = given_options(p.app);
  if (std::string e = output_usage(p, given); !e.empty()) return usage_error("bake", e);
  p.input = p.inputs.front();
  const std::vector<std::string> outputs = p.output_dir.empty() ? std::vector<std::string>{p.output} : batch_outputs(p);
  BakeOptions opt;
  if (OptionError e = bake_options(p.args, given, outputs.front(), opt))
    return usage_error("bake", option_text(e, OptionStyle::cli));
  Scene scene = default_scene();
  if (!p.scene.empty()) {
    if (Status s = load_lit_scene(p.scene, scene); !s) return error(p.scene, s.message);
  }
  if (OutputProblem o = check_files(p, outputs, opt.load)) return error(o.path, o.reason);
  if (!p.quiet) print_idle(idle_options(opt, given, scene, outputs.front()));
  if (!p.output_dir.empty()) return bake_inputs(p, outputs, scene, std::move(opt));
  return bake_single(p, scene, std::move(opt));
}

}  // namespace

Command add_bake_command(CLI::App& app) {
  auto params = std::make_shared<BakeParams>();
  BakeParams& bp = *params;
  CLI::App* bake = app.add_subcommand("bake", "Light a mesh and write it with vertex colours");
  bp.app = bake;
  bake->add_option("INPUT", bp.inputs,
                   "Input meshes (" + litbake::format_extensions(litbake::FormatUse::read) +
                       "), or generated: gen:uvsphere:RxS, gen:icosphere:L, gen:torus:UxV")
      ->required();
  bake->add_option("-o,--output", bp.output,
                   "Output mesh (" + litbake::format_extensions(litbake::FormatUse::write) + "), for one input");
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
  bake->add_option("--scene", bp.scene, "Scene JSON (default: OpenGL's default state with light 0)")->group("Lighting");
  add_bake_options(bake, bp.args);
  bake->add_flag("-q,--quiet", bp.quiet, "Print nothing but errors")->group("Run");
  bake->add_option("--stats", bp.stats,
                   "Write counts and stage timings as JSON to this file (with --output-dir: every file's)")
      ->group("Run");
  add_run_options(bake, bp.run);

  return Command{bake, [params] { return run_bake(*params); }, &params->input};
}

}  // namespace litbake::cli

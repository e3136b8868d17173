// bake/bake.cpp: the drivers of bake.h on the bake engine (bake/engine.h):
// bake_mesh (an input's arrays, or a refinement) and bake_file (read, bake,
// write).
#include <litbake/bake.h>
#include <litbake/options.h>

#include "bake/bake_file.h"
#include "bake/engine.h"
#include "base/timing.h"

#include <filesystem>
#include <utility>

namespace litbake {

Status bake_mesh(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  return detail::bake(detail::input_of(mesh), scene, opt, detail::EngineOptions{}, out);
}

Status bake_mesh(Mesh&& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  return detail::bake(detail::input_of(mesh, &mesh), scene, opt, detail::EngineOptions{}, out);
}

Status detail::bake_file_with(const std::string& input, const std::string& output, const Scene& scene,
                              const BakeOptions& opt, const MeshReader& read, const MeshWriter& write,
                              BakeReport& report, std::string& failed_path) {
  namespace fs = std::filesystem;
  failed_path.clear();
  if (OptionError e = validate(opt, output)) return Status::error(option_text(e, OptionStyle::keyword));
  failed_path = output;
  std::error_code ec;
  if (!input.empty() && !opt.force && fs::exists(output, ec) && fs::equivalent(input, output, ec))
    return Status::error("refusing to overwrite the input file (use --force)");

  failed_path = input;
  auto t0 = Clock::now();
  Mesh mesh;
  BakeResult result;
  if (Status s = read(input, mesh, result.report.warnings); !s) return s;
  const double load_s = seconds_since(t0);
  if (Status s = bake_mesh(std::move(mesh), scene, opt, result); !s) return s;
  result.report.stages.load = load_s;

  failed_path = output;
  t0 = Clock::now();
  mesh = Mesh{};  // free what is left of the input before writing
  if (Status s = write(output, result.mesh, opt.write); !s) return s;
  result.report.stages.write = seconds_since(t0);
  report = std::move(result.report);
  failed_path.clear();
  return Status::success();
}

namespace {

// bake_file's own check of the output's format, before any work.
Status check_output_format(const std::string& output, std::string& failed_path) {
  failed_path = output;
  OutputFormat fmt;
  if (!output_format_from_path(output, fmt)) return Status::error("unknown output format (expected .ply, .obj, .gltf or .glb)");
  return Status::success();
}

}  // namespace

Status bake_file(const std::string& input, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  if (Status s = check_output_format(output, failed_path); !s) return s;
  const detail::MeshReader read = [](const std::string& path, Mesh& out, Warnings& warnings) {
    return load_mesh(path, out, warnings);
  };
  return detail::bake_file_with(input, output, scene, opt, read, write_mesh, report, failed_path);
}

Status bake_file(Mesh&& mesh, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  if (Status s = check_output_format(output, failed_path); !s) return s;
  const detail::MeshReader hand_over = [&mesh](const std::string&, Mesh& out, Warnings&) {
    out = std::move(mesh);
    return Status::success();
  };
  return detail::bake_file_with(std::string(), output, scene, opt, hand_over, write_mesh, report, failed_path);
}

}  // namespace litbake

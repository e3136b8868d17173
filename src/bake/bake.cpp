// bake/bake.cpp: the drivers of bake.h on the bake engine (bake/engine.h):
// bake_mesh (an input's arrays, or a refinement) and bake_file (check, read,
// bake, write).
#include <litbake/bake.h>
#include <litbake/formats.h>
#include <litbake/options.h>

#include "bake/engine.h"
#include "base/file_identity.h"
#include "base/parallel.h"
#include "base/timing.h"

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace litbake {

using detail::Clock;
using detail::seconds_since;

Status bake_mesh(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  return detail::bake(detail::input_of(mesh), scene, opt, detail::EngineOptions{}, out);
}

Status bake_mesh(Mesh&& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  return detail::bake(detail::input_of(mesh, &mesh), scene, opt, detail::EngineOptions{}, out);
}

namespace {

// The files `written` (an output and what its writer writes beside it) that
// replace a file of `read` (Mesh::read_files: the mesh file, then its side
// files), by the one rule of the same file (base/file_identity.h); refused
// unless BakeOptions::force. `failed_path` names the output.
Status check_unread(const std::vector<std::string>& written, const std::vector<std::string>& read, bool force,
                    std::string& failed_path) {
  if (force) return Status::success();
  std::vector<detail::FileIdentity> inputs;
  for (const std::string& r : read) inputs.push_back(detail::file_identity(r));
  for (const std::string& w : written) {
    const detail::FileIdentity out = detail::file_identity(w);
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      if (!detail::same_file(out, inputs[i])) continue;
      failed_path = w;
      return Status::error(i == 0 ? "refusing to overwrite the input file (use --force)"
                                  : "refusing to overwrite a file that the input " + read[0] + " reads (use --force)");
    }
  }
  return Status::success();
}

// bake_file's checks before any work: the options (validate, with what
// writing `output` needs), the output's format, and the input never
// overwritten unless BakeOptions::force.
Status check_bake_file(const std::string& input, const std::string& output, const BakeOptions& opt,
                       std::string& failed_path) {
  failed_path.clear();
  if (OptionError e = validate(opt, output)) return Status::error(option_text(e, opt.option_style));
  failed_path = output;
  const FormatInfo* format = format_for_path(output);
  if (!format || !format->write) return Status::error(unknown_format_message(FormatUse::write));
  if (!input.empty()) return check_unread(written_files(output), {input}, opt.force, failed_path);
  return Status::success();
}

// The materials the bake's triangles use that have a diffuse texture.
std::vector<std::size_t> textured_materials(const BakedMesh& mesh) {
  std::vector<char> used(mesh.materials.size(), 0);
  for (std::int32_t m : mesh.triangle_material)
    if (m >= 0 && std::size_t(m) < used.size()) used[std::size_t(m)] = 1;
  std::vector<std::size_t> textured;
  for (std::size_t m = 0; m < used.size(); ++m)
    if (used[m] && mesh.materials[m].diffuse_texture) textured.push_back(m);
  return textured;
}

// What writing `output` drops of the input, one warning each: the input
// asset's parts its format cannot keep (SourceAsset::lost_in), the textures
// neither kept nor baked, one warning per reason (TextureMode,
// texture_not_written), and what a kept texture cannot show as OpenGL does
// (docs/textures.md).
void warn_dropped(const BakedMesh& mesh, const std::string& output, const Scene& scene, const BakeOptions& opt,
                  Warnings& warnings) {
  const FormatInfo* format = format_for_path(output);
  const std::string lost = mesh.asset && format ? mesh.asset->lost_in(format->id) : "";
  if (!lost.empty()) warnings.push_back(std::string(format->name) + " output does not keep from the input: " + lost);
  bool shown = false;  // a texture kept or baked
  std::vector<std::pair<std::string, std::string>> dropped;  // reason, the materials' names
  for (std::size_t m : textured_materials(mesh)) {
    const std::string why =
        opt.write.texture == TextureMode::bake ? std::string() : texture_not_written(output, mesh, m, opt.write);
    if (why.empty()) {
      shown = true;
      continue;
    }
    auto it = std::find_if(dropped.begin(), dropped.end(), [&](const auto& d) { return d.first == why; });
    if (it == dropped.end()) it = dropped.insert(dropped.end(), {why, std::string()});
    it->second += (it->second.empty() ? "'" : ", '") + mesh.materials[m].name + "'";
  }
  for (const auto& [why, names] : dropped)
    warnings.push_back("the diffuse textures of " + names + " are neither kept (" + why +
                       ") nor baked (--texture bake multiplies them into the vertex colours)");
  if (shown && scene.light_model.color_control == ColorControl::separate_specular_color)
    warnings.push_back("separate_specular_color: the specular colour is part of the lit colour that the texture "
                       "multiplies; OpenGL adds it after texturing (docs/textures.md)");
}

// bake_mesh and the atomic write of its result, each timed; `load_s` is the
// load's time (none for a mesh that was not read from a file). Nothing is
// written over a file the mesh's load read (Mesh::read_files).
Status bake_and_write(Mesh&& mesh, std::optional<double> load_s, const std::string& output, const Scene& scene,
                      const BakeOptions& opt, BakeResult& result, BakeReport& report, std::string& failed_path) {
  const std::vector<std::string> read = std::move(mesh.read_files);
  if (Status s = check_unread(written_files(output), read, opt.force, failed_path); !s) return s;
  if (Status s = bake_mesh(std::move(mesh), scene, opt, result); !s) return s;
  result.report.stages.load = load_s;
  failed_path = output;
  if (Status s = check_unread(written_files(output, &result.mesh), read, opt.force, failed_path); !s) return s;
  const auto t0 = Clock::now();
  mesh = Mesh{};  // free what is left of the input before writing
  warn_dropped(result.mesh, output, scene, opt, result.report.warnings);
  if (Status s = write_mesh(output, result.mesh, opt.write); !s) return s;
  result.report.stages.write = seconds_since(t0);
  report = std::move(result.report);
  failed_path.clear();
  return Status::success();
}

}  // namespace

Status bake_file(const std::string& input, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  if (Status s = check_bake_file(input, output, opt, failed_path); !s) return s;
  const auto threads = detail::limit_threads(opt.threads);  // the load and the write as well as the bake
  failed_path = input;
  const auto t0 = Clock::now();
  Mesh mesh;
  BakeResult result;
  if (Status s = load_mesh(input, mesh, result.report.warnings, opt.load); !s) return s;
  return bake_and_write(std::move(mesh), seconds_since(t0), output, scene, opt, result, report, failed_path);
}

Status bake_file(Mesh&& mesh, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  if (Status s = check_bake_file(std::string(), output, opt, failed_path); !s) return s;
  const auto threads = detail::limit_threads(opt.threads);  // the write as well as the bake
  failed_path.clear();  // the bake's own failures are about the mesh, which has no path
  BakeResult result;
  return bake_and_write(std::move(mesh), std::nullopt, output, scene, opt, result, report, failed_path);
}

}  // namespace litbake

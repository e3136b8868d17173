// bake/engine.cpp: the bake engine (engine.h): the setup, then the stages of
// a pass (normals, rays, shade, outputs, fit, error), and the whole bake.
#include "bake/engine.h"

#include <litbake/formats.h>
#include <litbake/options.h>
#include <litbake/rays.h>
#include <litbake/surface_error.h>
#include <litbake/texture.h>

#include "bake/bounces.h"
#include "bake/layout.h"
#include "base/memory.h"
#include "base/parallel.h"
#include "base/timing.h"
#include "shade/shade_groups.h"
#include "surface/least_squares.h"
#include "surface/refine.h"
#include "surface/surface_truth.h"
#include "surface/truth_cache.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <optional>
#include <string>

namespace litbake::detail {

BakeInput input_of(const Mesh& mesh, Mesh* owned) {
  BakeInput in(mesh.positions.data(), mesh.vertex_count(), mesh.triangles);
  in.normals = mesh.normals;
  in.corner_normals = mesh.corner_normals;
  in.colors = mesh.has_colors() ? mesh.colors.data() : nullptr;
  in.triangle_material = mesh.triangle_material;
  in.materials = mesh.materials;
  in.counts = mesh.counts;
  in.texcoords = mesh.texcoords;
  in.corner_texcoords = mesh.corner_texcoords;
  in.asset = mesh.asset;
  in.mesh = &mesh;
  in.owned = owned;
  return in;
}

std::string asset_not_kept(const SourceAsset& asset) {
  const FormatInfo* format = format_named(asset.format);
  const std::string held = asset.lost_in("");
  return "it does not keep what the input's " + std::string(format ? format->name : asset.format) +
         " file holds beyond the mesh" + (held.empty() ? std::string() : " (" + held + ")");
}

namespace {

// BakeOptions::progress as the report of a ThrottledProgress for `stage`;
// empty without a callback.
ThrottledProgress::Report stage_report(const BakeOptions& options, Stage stage, std::size_t pass) {
  if (!options.progress) return {};
  return [&options, stage, pass](std::uint64_t done, std::uint64_t total, double elapsed_s) {
    options.progress(BakeProgress{stage, pass, done, total, elapsed_s});
  };
}

}  // namespace

StageProgress::StageProgress(const BakeOptions& options, Stage stage, std::size_t pass, std::uint64_t total)
    : progress_(stage_report(options, stage, pass), ThrottledProgress::Clock::now(), total), total_(total) {}

void StageProgress::at(std::uint64_t done) {
  std::uint64_t seen = done_.load();
  while (done > seen && !done_.compare_exchange_weak(seen, done)) {
  }
  if (done <= seen) return;
  progress_.add(done - seen);
  if (done < total_) progress_.report(false);  // the end reports done == total, once
}

void StageProgress::end() {
  if (!ended_.exchange(true)) progress_.report(true);
}

namespace {

// ---------------------------------------------------------------------------
// AO that cannot be seen.

// True if material `m`'s ambient term is not black on some channel under
// the scene's ambient light: a_cm times the light model's a_cs plus every
// light's a_cli (OpenGL 2.1 equation 2.1). With GL_COLOR_MATERIAL on the
// ambient, a_cm is the tracked colour, taken as visible.
bool ambient_shows(const Scene& scene, const Material& m) {
  glm::vec3 light(scene.light_model.ambient);
  for (const Light& l : scene.lights) light += glm::vec3(l.ambient);
  if (light == glm::vec3(0.0f)) return false;
  const ColorMaterial cm = scene.color_material;
  if (cm == ColorMaterial::ambient || cm == ColorMaterial::ambient_and_diffuse) return true;
  return glm::vec3(m.ambient) * light != glm::vec3(0.0f);
}

// True if some material the bake uses shows an ambient term: the scene's
// own (the front one, and the back one when two-sided) where a triangle
// uses it, and the input's where one does.
bool ambient_visible(const BakeInput& in, const Scene& scene, bool file_materials) {
  const auto scene_shows = [&] {
    return ambient_shows(scene, scene.material) || (scene.light_model.two_side && ambient_shows(scene, scene.back()));
  };
  if (!file_materials) return scene_shows();
  std::vector<char> used(in.materials.size() + 1, 0);  // [0]: the scene's material (-1)
  for (std::int32_t m : in.triangle_material)
    if (m >= -1 && std::size_t(m + 1) < used.size()) used[std::size_t(m + 1)] = 1;
  if (used[0] && scene_shows()) return true;
  for (std::size_t m = 0; m < in.materials.size(); ++m)
    if (used[m + 1] && ambient_shows(scene, in.materials[m].material)) return true;
  return false;
}

// AO that changes no colour by a full 8-bit step is said to have no visible
// effect, with the likely reason: in ambient mode every ambient term black
// (checked over the materials the triangles use), or dim; in full mode, an
// AO factor near 1 wherever the colour is not black. `largest_change` is
// the shade stage's measure (AoChange), in [0, 1].
void warn_if_ao_unseen(const BakeInput& in, const Scene& scene, AoMode mode, bool file_materials,
                       float largest_change, Warnings& warnings) {
  if (!(largest_change * 255.0f < 1.0f)) return;
  char amount[96] = "it changes no colour at all; ";
  if (largest_change > 0.0f)
    std::snprintf(amount, sizeof amount, "it changes no colour by a full 8-bit step (at most %.2f of one); ",
                  double(largest_change) * 255.0);
  std::string text = "ambient occlusion has no visible effect: " + std::string(amount);
  if (mode == AoMode::full) {
    text += "every vertex whose colour is not black sees the sky almost unoccluded within the AO distance "
            "(--ao-distance)";
  } else {
    text += ambient_visible(in, scene, file_materials)
                ? "it scales only the ambient terms, which are dim here"
                : "it scales only the ambient terms, and every one is black";
    text += " (the light model's and the lights' ambient times the materials' ambient, MTL Ka); "
            "AO mode full (--ao-mode full) scales the whole colour";
  }
  warnings.emplace_back(std::move(text));
}

// ---------------------------------------------------------------------------
// A pass: what its stages hand on.

struct Visibility {  // per output vertex; empty where not traced
  std::vector<float> light;  // lights per vertex
  std::vector<float> ao;     // 1 per vertex
  GatherHits gather;         // with bounces: the gather rays' hits
  RayStats stats;
};

// Positions and colours per output vertex, gathered from the input's; empty
// for the identity layout, which shades the input's own arrays.
struct GatheredVertices {
  std::vector<float> positions;  // 3 per vertex
  std::vector<float> colors;     // 4 per vertex, when the scene's colour material uses them
};

struct Pass {
  Pass(const BakeInput& in_, const PreparedLighting& lighting_, const BakeOptions& opt_, const EngineOptions& engine_)
      : in(in_), lighting(lighting_), opt(opt_), engine(engine_) {}

  const BakeInput& in;
  const PreparedLighting& lighting;
  const BakeOptions& opt;
  const EngineOptions& engine;
  bool file_materials = false;
  bool colors = false;  // the input's colours feed the colour material
  NormalStats normal_stats;
  Layout layout;
  Visibility visibility;
  GatheredVertices gathered;
  // With bounces: the sides and the emission (before the gather rays), L_0
  // and rho, lit once (by adaptive gathering's estimate in the rays stage,
  // else by the shade stage).
  std::optional<BounceStart> bounce;
  ShadeOptions shade_options;
  std::vector<float> rgba;
  // The largest change AO makes to an RGB channel of `rgba` (the shade
  // stage's, where AO is traced into the colours); -1: not measured.
  float ao_change = -1.0f;

  const Scene& scene() const { return *lighting.scene; }
  // The colour-material input per output vertex, or null.
  const float* input_colors() const {
    return !colors ? nullptr : layout.identity ? in.colors : gathered.colors.data();
  }
};

// Stage::normals: the layout and the sides.
void normals_stage(Pass& p, BakeReport& report) {
  const auto t0 = Clock::now();
  p.layout = choose_layout(p.in, p.opt, p.normal_stats, report.warnings);
  choose_sides(p.in, p.scene(), p.engine.side_copies, p.layout, report.warnings);
  report.stages.normals = seconds_since(t0);
}

GatheredVertices gather_vertices(const BakeInput& in, const Layout& layout, bool colors) {
  GatheredVertices out;
  if (layout.identity) return out;
  const std::size_t count = layout.vertex_count;
  resize_huge(out.positions, 3 * count);
  for (std::size_t i = 0; i < count; ++i) std::copy_n(&in.positions[3 * std::size_t(layout.source[i])], 3, &out.positions[3 * i]);
  if (colors) {
    resize_huge(out.colors, 4 * count);
    for (std::size_t i = 0; i < count; ++i) std::copy_n(&in.colors[4 * std::size_t(layout.source[i])], 4, &out.colors[4 * i]);
  }
  return out;
}

// What the shade stage (and adaptive gathering's estimate) lights: the
// output vertices' arrays with the rays' visibility, their materials and
// sides, and the colour pass's options (unclamped with bounces, which are
// added before the clamp). `materials` holds what `by` points into.
struct ShadeInputs {
  VertexArrays vertices;
  VertexMaterials by;
  std::vector<Material> materials;
  ShadeOptions colour;
};

void shade_inputs(Pass& p, ShadeInputs& out) {
  const Layout& layout = p.layout;
  if (!layout.identity && p.gathered.positions.empty()) p.gathered = gather_vertices(p.in, layout, p.colors);
  p.shade_options.clamp = p.opt.clamp;
  p.shade_options.variant = p.opt.kernel;
  p.shade_options.ao_mode = p.opt.ao_mode;
  VertexArrays& vertices = out.vertices;
  vertices.positions = layout.identity ? p.in.positions : p.gathered.positions.data();
  vertices.normals = output_normals(layout, p.in);
  vertices.colors = p.input_colors();
  vertices.count = layout.vertex_count;
  vertices.light_visibility = p.visibility.light.empty() ? nullptr : p.visibility.light.data();
  vertices.ambient_occlusion = p.visibility.ao.empty() ? nullptr : p.visibility.ao.data();
  if (p.file_materials) {
    for (const NamedMaterial& m : p.in.materials) out.materials.push_back(m.material);
    out.by.materials = out.materials;
    out.by.material = layout.material.data();
  }
  if (!layout.back.empty()) out.by.back = layout.back.data();
  out.colour = p.shade_options;
  if (p.opt.rays.bounces > 0) out.colour.clamp = false;
}

BounceInput bounce_input(const Pass& p, const ShadeInputs& s) {
  return BounceInput{&p.scene(), s.vertices, s.by, s.colour, &output_triangles(p.layout, p.in), p.in.triangle_count(),
                     p.layout.faces_per_side, &p.layout.back, &p.visibility.gather, p.opt.rays.bounces};
}

// The noise bound's weights for the output vertices (noise_weights,
// shade/shade_groups.h), lit as the shade stage lights them. Where the AO
// factor is written too (write_ao, ao_to_alpha), a unit of it moves that
// output by 1, so its weight is at least 1.
NoiseWeightArrays vertex_noise_weights(Pass& p) {
  if (p.opt.rays.noise <= 0.0) return {};
  ShadeInputs s;
  shade_inputs(p, s);
  NoiseWeightArrays w = noise_weights(p.lighting, s.vertices, s.by, s.colour, p.opt.rays);
  if (p.opt.write_ao || p.opt.ao_to_alpha)
    for (float& a : w.ao) a = std::max(a, 1.0f);
  return w;
}

// Stage::rays: options.rays, its progress reported as BakeProgress too (a
// last call where no ray was traced, which compute_visibility does not report).
Status rays_stage(Pass& p, BakeReport& report) {
  if (!p.opt.rays.shadows && p.opt.rays.ao_samples <= 0 && p.opt.rays.bounces <= 0) return Status::success();
  const auto t0 = Clock::now();
  const Layout& layout = p.layout;
  const std::size_t nv = p.in.vertex_count;
  std::vector<std::uint32_t> identity_source;  // the identity layout's receivers are the input's vertices
  if (layout.identity) {
    resize_huge(identity_source, nv);
    std::iota(identity_source.begin(), identity_source.end(), 0u);
  }
  const RayGeometry geometry{p.in.positions, nv, p.in.triangles.data(), p.in.triangle_count()};
  const RayReceivers receivers{layout.identity ? identity_source.data() : layout.source.data(),
                               output_normals(layout, p.in), layout.vertex_count};
  RayOptions rays = p.opt.rays;
  bool ended = false;
  if (p.opt.progress)
    rays.progress = [&](const RayProgress& r) {
      if (p.opt.rays.progress) p.opt.rays.progress(r);
      p.opt.progress(BakeProgress{Stage::rays, p.engine.pass, r.rays_done, r.rays_total, r.elapsed_s});
      ended = r.rays_done == r.rays_total;
    };
  Visibility& v = p.visibility;
  // Adaptive gathering's estimate: rho times the light leaving the point
  // hit at the first bounce, L_0 (bake/bounces.h), once the shadows are in.
  const glm::dvec3 environment(p.scene().environment);
  GatherEstimate estimate;
  // With bounces, what the surfaces emit, for the emitter samples.
  std::optional<GatherEmission> emission;
  if (p.opt.rays.bounces > 0) {
    ShadeInputs unlit;
    shade_inputs(p, unlit);
    if (Status s = bounce_emitters(bounce_input(p, unlit), p.bounce.emplace()); !s) return s;
    emission = gather_emission(p.bounce->sides, p.bounce->emission, p.bounce->emits);
  }
  if (p.opt.rays.noise > 0.0 && p.opt.rays.bounces > 0) {
    estimate.prepare = [&] {
      ShadeInputs shaded;
      shade_inputs(p, shaded);
      return bounce_start(bounce_input(p, shaded), *p.bounce);
    };
    estimate.value = [&](std::uint32_t r, std::uint32_t triangle, float u, float v, const double* emitted,
                         float rgb[3]) {
      const BounceStart& b = *p.bounce;
      gather_ray_value(b.sides, b.direct, b.emission, environment, b.albedo, r, triangle, u, v, emitted, rgb);
    };
  }
  const NoiseWeightArrays weights = vertex_noise_weights(p);
  const NoiseWeights weight_view = weights.view();
  if (Status s = compute_visibility(geometry, receivers, p.lighting, rays, v.light, v.ao, &v.stats, &v.gather,
                                    estimate.value ? &estimate : nullptr, emission ? &*emission : nullptr,
                                    &weight_view);
      !s)
    return s;
  if (p.opt.progress && !ended) p.opt.progress(BakeProgress{Stage::rays, p.engine.pass, 0, 0, seconds_since(t0)});
  report.stages.rays = seconds_since(t0);
  report.counts.shadow_rays = v.stats.shadow_rays;
  report.counts.ao_rays = v.stats.ao_rays;
  if (p.opt.rays.bounces > 0) report.counts.bounce_rays = v.stats.gather_rays + v.stats.emitter_rays;
  report.ao_noise = v.stats.ao_noise;
  report.shadow_noise = v.stats.shadow_noise;
  report.gather_noise = v.stats.gather_noise;
  return Status::success();
}

// What AO changes: the largest difference, over the output vertices and
// their R, G and B, between the shaded colours and the same vertices shaded
// without AO (a second shade, cheap beside the AO rays).
float ao_change(const Pass& p, VertexArrays vertices, const VertexMaterials& by, const ShadeOptions& options) {
  vertices.ambient_occlusion = nullptr;
  std::vector<float> plain(p.rgba.size());
  shade_by_material(p.lighting, vertices, by, options, plain.data());
  float change = 0.0f;
  for (std::size_t i = 0; i < plain.size(); ++i)
    if (i % 4 != 3) change = std::max(change, std::abs(p.rgba[i] - plain[i]));
  return change;
}

// Stage::shade: RGBA per output vertex, each with its material and side
// (shade/shade_groups.h), plus the bounce light (bake/bounces.h) with
// bounces, to which the colour is clamped only after that light is added;
// the AO factor as alpha with ao_to_alpha.
Status shade_stage(Pass& p, BakeReport& report) {
  const auto t0 = Clock::now();
  ShadeInputs in;
  shade_inputs(p, in);
  resize_huge(p.rgba, 4 * p.layout.vertex_count);
  shade_by_material(p.lighting, in.vertices, in.by, in.colour, p.rgba.data());
  if (in.vertices.ambient_occlusion && !p.opt.ao_to_alpha) p.ao_change = ao_change(p, in.vertices, in.by, in.colour);
  if (p.opt.rays.bounces > 0) {
    const BounceInput bounce = bounce_input(p, in);
    if (!p.bounce) p.bounce.emplace();
    if (!p.bounce->lit)
      if (Status s = bounce_start(bounce, *p.bounce); !s) return s;
    add_bounce_light(bounce, *p.bounce, p.shade_options.clamp, p.rgba);
  }
  if (p.opt.ao_to_alpha)
    for (std::size_t v = 0; v < p.visibility.ao.size(); ++v) p.rgba[4 * v + 3] = p.visibility.ao[v];
  report.stages.shade = seconds_since(t0);
  return Status::success();
}

// How many input vertices the output vertices come from.
std::size_t distinct_sources(const Layout& layout, std::size_t input_vertices) {
  if (layout.identity) return input_vertices;
  std::size_t distinct = 0;
  std::vector<char> seen(input_vertices, 0);
  for (std::uint32_t v : layout.source) {
    distinct += seen[v] ? 0 : 1;
    seen[v] = 1;
  }
  return distinct;
}

// The report's counts but the rays' (set by the rays stage). Before
// take_outputs: it reads the layout.
void count_bake(const Pass& p, BakeCounts& counts) {
  const LoadCounts& loaded = p.in.counts;
  const NormalStats& normals = p.normal_stats;
  counts.input_faces = loaded.file_faces;
  counts.input_vertices = p.in.vertex_count;
  counts.input_triangles = p.in.triangle_count();
  counts.output_faces = output_triangles(p.layout, p.in).size() / 3;
  counts.output_vertices = p.layout.vertex_count;
  counts.degenerate_faces = normals.degenerate_faces;
  counts.repeated_index_faces = loaded.repeated_index_faces;
  counts.polygons_triangulated = loaded.polygons_triangulated;
  counts.skipped_points_lines = loaded.skipped_elements;
  counts.unused_vertices = normals.unused_vertices;
  counts.fallback_normals = normals.fallback_vertices;
  counts.lights = p.scene().lights.size();
  counts.duplicated_vertices = p.layout.vertex_count - distinct_sources(p.layout, p.in.vertex_count);
  counts.invalid_file_normals = loaded.invalid_normals;
  counts.materials = p.file_materials ? p.in.materials.size() : 0;
  counts.file_normals_used = p.layout.file_normals_used;
}

// One of the input's arrays, `count` values at `data`: moved out of `owned`'s
// `member` where there is an owner, else copied.
template <class T>
std::vector<T> take(const T* data, std::size_t count, Mesh* owned, std::vector<T> Mesh::*member) {
  if (owned) return std::vector<T>(std::move(owned->*member));
  std::vector<T> copy;
  assign_huge(copy, data, data + count);
  return copy;
}

// What the writer needs to keep the input's asset: each output vertex's
// mesh vertex, its texture coordinates, the materials and the asset itself.
void take_asset(const BakeInput& in, const Layout& layout, BakedMesh& out) {
  if (!layout.identity) assign_huge(out.source, layout.source.begin(), layout.source.end());
  if (!layout.texcoord.empty()) {
    // Per corner: each output vertex's record (its corners share it); (0, 0)
    // for a vertex whose corners have none.
    out.texcoords.assign(2 * layout.texcoord.size(), 0.0f);
    for (std::size_t i = 0; i < layout.texcoord.size(); ++i)
      if (const std::size_t r = layout.texcoord[i]; r != kNoNormal && 2 * r + 1 < in.texcoords.size())
        std::copy_n(&in.texcoords[2 * r], 2, &out.texcoords[2 * i]);
  } else if (in.corner_texcoords.empty() && in.texcoords.size() == 2 * in.vertex_count && in.vertex_count > 0) {
    if (layout.identity) {
      out.texcoords.assign(in.texcoords.begin(), in.texcoords.end());
    } else {
      out.texcoords.resize(2 * layout.source.size());
      for (std::size_t i = 0; i < layout.source.size(); ++i)
        std::copy_n(&in.texcoords[2 * std::size_t(layout.source[i])], 2, &out.texcoords[2 * i]);
    }
  }
  out.materials.assign(in.materials.begin(), in.materials.end());
  assign_huge(out.triangle_material, in.triangle_material.begin(), in.triangle_material.end());
  out.asset = in.asset;
}

// The output arrays: the layout's and the shade's, or the input's own where
// the layout uses them as they are. Last, as the rays and the kernel read the
// input. Without EngineOptions::geometry, no positions or normals.
void take_outputs(Pass& p, BakedMesh& out) {
  const BakeInput& in = p.in;
  Layout& layout = p.layout;
  if (p.engine.geometry) {
    out.positions = layout.identity ? take(in.positions, 3 * in.vertex_count, in.owned, &Mesh::positions)
                                    : std::move(p.gathered.positions);
    out.normals = layout.input_normals ? take(in.normals.data(), in.normals.size(), in.owned, &Mesh::normals)
                                       : std::move(layout.normals);
    out.triangles = layout.identity ? take(in.triangles.data(), in.triangles.size(), in.owned, &Mesh::triangles)
                                    : std::move(layout.triangles);
  } else if (!layout.identity) {
    out.triangles = std::move(layout.triangles);
  }
  out.colors = std::move(p.rgba);
  if (p.opt.write_ao && !p.visibility.ao.empty()) out.ao = std::move(p.visibility.ao);
  out.faces_per_side = layout.faces_per_side;
  out.back = std::move(layout.back);
  take_asset(in, layout, out);
}

// ---------------------------------------------------------------------------
// Fit and error (surface_error.h): the finished outputs against per-pixel
// lighting, the samples lit once for both. Output triangle t is input
// triangle t in every layout (with faces written twice, t and its back copy
// t + n), so its material is the input triangle's.

struct SurfaceStages {
  std::vector<Material> materials;
  BakedSurface surface;
  SurfaceErrorOptions options;
  SurfaceSamples samples;
  std::vector<float> truth;  // R, G, B per sample
  double truth_s = 0.0;
};

// The baked surface as surface_error.h takes it, and the samples.
void start_surface(const Pass& p, const BakedMesh& baked, SurfaceStages& s) {
  if (p.file_materials)
    for (const NamedMaterial& m : p.in.materials) s.materials.push_back(m.material);
  BakedSurface& surface = s.surface;
  surface.positions = baked.positions.data();
  surface.normals = baked.normals.data();
  surface.baked = baked.colors.data();
  surface.input_colors = p.input_colors();
  surface.vertex_count = baked.vertex_count();
  surface.triangles = baked.triangles.data();
  surface.triangle_count = baked.triangle_count();
  surface.triangle_material = p.file_materials ? p.in.triangle_material.data() : nullptr;
  surface.materials = s.materials.data();
  surface.material_count = s.materials.size();
  surface.back = baked.back.empty() ? nullptr : baked.back.data();
  surface.faces_per_side = baked.faces_per_side;
  s.options.density = p.opt.error_density;
  s.options.quantized = p.opt.write.colors == ColorType::uchar;
  s.options.shade = p.shade_options;
  s.options.rays = p.opt.rays;
  s.samples = surface_samples(surface.positions, surface.triangles, surface.triangle_count, s.options.density,
                              p.engine.sample_unit_area);
  s.options.unit_area = s.samples.unit;
}

// The truth at the samples, its progress reported to `progress`.
Status light_truth(const Pass& p, SurfaceStages& s, StageProgress& progress) {
  const auto t0 = Clock::now();
  const SamplesLit lit = [&progress](std::uint64_t done) { progress.at(done); };
  TruthCache* cache = p.engine.truth_cache;
  if (Status st = cache ? cache->light(s.surface, p.lighting, s.options, s.samples, s.truth, lit)
                        : surface_truth(s.surface, p.lighting, s.options, s.samples, s.truth, lit);
      !st)
    return st;
  s.truth_s = seconds_since(t0);
  return Status::success();
}

// Stage::fit (the truth lit) and Stage::fit_solve: the least-squares colours
// replace the point bake's.
Status fit_stage(const Pass& p, SurfaceStages& s, BakeResult& out) {
  StageProgress lit(p.opt, Stage::fit, p.engine.pass, s.samples.triangle.size());
  if (Status st = light_truth(p, s, lit); !st) return st;
  lit.end();
  const auto t0 = Clock::now();
  StageProgress solved(p.opt, Stage::fit_solve, p.engine.pass, 3);
  std::vector<float> fitted;
  LeastSquaresStats stats;
  const BakedSurface& f = s.surface;
  if (Status st = solve_least_squares(f.positions, f.triangles, f.triangle_count, f.vertex_count, s.samples,
                                      s.truth.data(), f.baked, s.options.shade.clamp, fitted, &stats,
                                      p.opt.fit_smoothing, [&solved](std::uint64_t done) { solved.at(done); });
      !st)
    return st;
  solved.end();
  out.mesh.colors = std::move(fitted);
  s.surface.baked = out.mesh.colors.data();
  out.report.counts.fit_clamped = stats.clamped;
  out.report.stages.fit_solve = stats.solve_s;
  out.report.stages.fit = s.truth_s + seconds_since(t0);  // the truth's time goes to the fit
  return Status::success();
}

// Stage::error: the (fitted) colours against the truth, lit here unless the
// fit lit it; with `triangle_error`, each triangle's RMS error too.
Status error_stage(const Pass& p, SurfaceStages& s, bool fitted, BakeResult& out,
                   std::vector<float>* triangle_error) {
  StageProgress progress(p.opt, Stage::error, p.engine.pass, s.samples.triangle.size());
  if (!fitted) {
    if (Status st = light_truth(p, s, progress); !st) return st;
  }
  const auto t0 = Clock::now();
  SurfaceError error;
  measure_against(s.surface, s.options, s.samples, s.truth.data(), error, triangle_error);
  progress.end();
  error.seconds = seconds_since(t0) + (fitted ? 0.0 : s.truth_s);
  out.report.stages.error = error.seconds;
  out.report.error = error;
  out.report.error_density = p.opt.error_density;
  out.report.error_unit_area = s.options.unit_area;
  return Status::success();
}

// TextureMode::bake: each output vertex's colour times its diffuse texture
// at its texture coordinates (sample_textures, texture.h), as OpenGL's
// GL_MODULATE multiplies the lit colour by the texel; after the fit and the
// error, which compare lighting with lighting.
Status texture_stage(const Pass& p, BakedMesh& out) {
  if (p.opt.write.texture != TextureMode::bake || !p.file_materials) return Status::success();
  std::vector<std::int32_t> material = out.triangle_material;  // per output triangle: a face's copies share it
  if (out.faces_per_side) material.insert(material.end(), out.triangle_material.begin(), out.triangle_material.end());
  std::vector<float> scale;
  if (Status s = sample_textures(out.materials, material, out, scale); !s) return s;
  for (std::size_t i = 0; i < out.colors.size(); ++i) out.colors[i] *= scale[i];
  return Status::success();
}

Status fit_and_error_stages(const Pass& p, BakeResult& out, std::vector<float>* triangle_error) {
  const bool fit = p.opt.fit == ColorFit::least_squares;
  if (!p.opt.measure_error && !fit && !triangle_error) return Status::success();
  if (!p.engine.geometry) return Status::error("the fit and the error measurement need the output's geometry");
  SurfaceStages s;
  start_surface(p, out.mesh, s);
  if (fit) {
    if (Status st = fit_stage(p, s, out); !st) return st;
  }
  if (p.opt.measure_error || triangle_error)
    if (Status st = error_stage(p, s, fit, out, triangle_error); !st) return st;
  if (p.engine.truth_cache) p.engine.truth_cache->keep(std::move(s.truth));
  return Status::success();
}

// Bytes per element the estimate counts, a little under what the bake holds
// at its peak (the Release build, measured with /usr/bin/time's %M on
// generated spheres: about 39 bytes per surface sample, 1.85 kB per vertex
// a refinement adds with its samples at the default density).
constexpr double kBytesPerSample = 36.0, kBytesPerVertex = 150.0, kBytesPerTriangle = 100.0;

std::string count_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1e15 ? "%.0f" : "%.3g", v);
  return buf;
}

// The bounce-gather hits (GatherHits: a triangle and two barycentrics, 12
// bytes a ray, and 24 bytes a receiver for the emitted light of its gather,
// GatherHits::emitted) of every output vertex, counted as the input's
// vertices (a corner each with flat shading) or the refinement's vertex
// budget; the error tools hold a second set for the truth's own vertex
// gather (surface/surface_bounces.h) and a block of 2^20 sample rays: an
// error naming bounce-samples where they exceed `available`.
OptionError check_gather_memory(const BakeInput& in, const BakeOptions& opt, std::uint64_t available) {
  if (opt.rays.bounces <= 0) return {};
  const bool refine = opt.max_error > 0.0, truth = refine || opt.measure_error || opt.fit == ColorFit::least_squares;
  double receivers = opt.shading == Shading::flat ? 3.0 * double(in.triangle_count()) : double(in.vertex_count);
  if (refine) receivers = std::max(receivers, double(opt.max_vertices));
  // Adaptive gathering (--noise) may take up to max-samples rays per vertex,
  // held twice while they are laid out; the truth's sample blocks
  // (surface/surface_truth.h) likewise.
  const bool adaptive = opt.rays.noise > 0.0;
  const double samples = double(opt.rays.bounce_samples);
  const double cap = std::max(samples, double(opt.rays.max_samples));
  const double block = truth ? truth_block_gather_rays(opt.rays) : 0.0;
  const double rays = receivers * ((adaptive ? 2.0 * cap : samples) + (truth ? samples : 0.0)) + block;
  const double gathers = receivers * (truth ? 2.0 : 1.0) + (truth ? double(truth_block_samples(opt.rays)) : 0.0);
  const double bytes = 12.0 * rays + 24.0 * gathers;
  if (bytes <= double(available)) return {};
  const std::string option = adaptive ? "max-samples" : "bounce-samples";
  return OptionError{option, count_text(adaptive ? cap : samples) + ": " + count_text(rays) +
                                 " gather rays on this mesh's " + count_text(receivers) + " vertices ask for about " +
                                 memory_text(bytes) + " of memory, and " + memory_text(double(available)) +
                                 " is available (lower --" + option + ")"};
}

}  // namespace

OptionError check_memory(const BakeInput& in, const BakeOptions& opt, std::uint64_t available) {
  if (OptionError e = check_gather_memory(in, opt, available)) return e;
  const bool refine = opt.max_error > 0.0;
  if (!refine && !opt.measure_error && opt.fit != ColorFit::least_squares) return {};
  const double t0 = double(in.triangle_count()), v0 = double(in.vertex_count);
  const double samples0 =
      double(surface_sample_count(in.positions, in.triangles.data(), in.triangle_count(), opt.error_density));
  // A refined mesh: each vertex added splits an edge, adding at most 2
  // triangles, and splits keep the area. Every pass samples in the input's
  // unit (its mean triangle area), where the triangles' x_t = D area_t / unit
  // sum to D t0, so with k_t = ceil(sqrt(x_t)) <= sqrt(x_t) + 1 and Cauchy-
  // Schwarz the tf triangles have at most 3 (D t0 + 2 sqrt(D t0 tf) + tf)
  // samples.
  const double vf = refine ? std::max(v0, double(opt.max_vertices)) : v0, tf = t0 + 2.0 * (vf - v0);
  const double d = opt.error_density;
  const double samples =
      refine ? std::max(samples0, 3.0 * (d * t0 + 2.0 * std::sqrt(d * t0 * tf) + tf)) : samples0;
  // Refinement also keeps the last pass's truth (surface/truth_cache.h).
  const double bytes = samples * kBytesPerSample +
                       (refine ? vf * kBytesPerVertex + tf * kBytesPerTriangle +
                                     TruthCache::bytes(tf, samples, in.colors != nullptr)
                               : 0.0);
  if (bytes <= double(available)) return {};
  const std::string needs = "asks for about " + memory_text(bytes) + " of memory, and " + memory_text(double(available)) +
                            " is available";
  if (refine)
    return OptionError{"max-vertices", count_text(double(opt.max_vertices)) + ": refinement up to that many vertices (" +
                                           count_text(tf) + " triangles, " + count_text(samples) +
                                           " surface samples at --error-density " + count_text(opt.error_density) +
                                           ") " + needs + " (lower --max-vertices or --error-density)"};
  return OptionError{"error-density", count_text(opt.error_density) + ": " + count_text(samples) +
                                          " surface samples on this mesh's " + count_text(t0) + " triangles " + needs +
                                          " (lower --error-density)"};
}

Status light_scene(const Scene& scene, const BakeOptions& opt, std::span<const float> positions, LitScene& out) {
  if (OptionError e = validate(opt)) return Status::error(option_text(e, opt.option_style));
  if (Status s = scene_for_bake(scene, opt, positions, out.scene); !s) return s;
  return prepare_lighting(out.scene, out.lighting);
}

Status bake_pass(const BakeInput& in, const PreparedLighting& lighting, const BakeOptions& opt,
                 const EngineOptions& engine, BakeResult& out, std::vector<float>* triangle_error) {
  Pass p(in, lighting, opt, engine);
  p.file_materials = uses_file_materials(in, opt);
  p.colors = in.colors && p.scene().color_material != ColorMaterial::none;
  BakeReport& report = out.report;
  normals_stage(p, report);
  if (Status s = rays_stage(p, report); !s) return s;
  if (Status s = shade_stage(p, report); !s) return s;
  if (p.ao_change >= 0.0f)
    warn_if_ao_unseen(in, p.scene(), opt.ao_mode, p.file_materials, p.ao_change, report.warnings);
  count_bake(p, report.counts);
  take_outputs(p, out.mesh);
  if (Status s = fit_and_error_stages(p, out, triangle_error); !s) return s;
  return texture_stage(p, out.mesh);
}

std::vector<float> lit_corner_normals(const BakeInput& in, const BakeOptions& opt, NormalStats& stats,
                                      Warnings& warnings, bool& file_normals_used) {
  const Layout layout = choose_layout(in, opt, stats, warnings);
  file_normals_used = layout.file_normals_used;
  const float* normals = output_normals(layout, in);
  const std::vector<std::uint32_t>& corners = output_triangles(layout, in);
  std::vector<float> out(3 * corners.size());
  for (std::size_t c = 0; c < corners.size(); ++c) std::copy_n(&normals[3 * std::size_t(corners[c])], 3, &out[3 * c]);
  return out;
}

namespace {

// An asset describes the mesh its reader made (SourceAsset::vertex_count,
// triangle_count): the bake of a mesh of `vertices` and `triangles` with
// other counts, one edited since its load, is written as a mesh of its own,
// and a warning says so. (A refinement's asset describes the refined mesh:
// surface/refine.cpp.)
bool of_another_mesh(const SourceAsset* a, std::size_t vertices, std::size_t triangles) {
  return a && (a->vertex_count != vertices || a->triangle_count != triangles);
}

void drop_asset_of_another_mesh(std::size_t vertices, std::size_t triangles, BakeResult& out) {
  const SourceAsset* a = out.mesh.asset.get();
  if (!a) return;
  const auto counts = [](std::size_t v, std::size_t t) {
    return std::to_string(v) + (v == 1 ? " vertex and " : " vertices and ") + std::to_string(t) +
           (t == 1 ? " triangle" : " triangles");
  };
  out.report.warnings.push_back("the mesh has " + counts(vertices, triangles) + ", not the " +
                                counts(a->vertex_count, a->triangle_count) +
                                " it was read with, so the output is a mesh of its own: " + asset_not_kept(*a));
  out.mesh.asset.reset();
}

}  // namespace

Status bake(const BakeInput& in, const Scene& scene, const BakeOptions& given, const EngineOptions& engine,
            BakeResult& out) {
  BakeOptions opt = given;
  opt.ao_mode = ao_mode_for(given, scene);  // before scene_for_bake applies (and clears) a rig
  LitScene lit;
  if (Status s = light_scene(scene, opt, std::span<const float>(in.positions, 3 * in.vertex_count), lit); !s) return s;
  if (OptionError e = check_memory(in, opt, memory_available())) return Status::error(option_text(e, opt.option_style));
  const std::unique_ptr<tbb::global_control> threads = limit_threads(opt.threads);
  if (opt.max_error > 0.0 && !in.mesh) return Status::error("refinement needs a mesh to refine");
  const std::size_t vertices = in.vertex_count, triangles = in.triangle_count();  // the outputs may take the arrays
  const bool another_mesh = of_another_mesh(in.asset.get(), vertices, triangles);
  const Status s = opt.max_error == 0.0 ? bake_pass(in, lit.lighting, opt, engine, out)
                                        : refine_and_bake(*in.mesh, lit.lighting, opt, out);
  if (s && another_mesh) drop_asset_of_another_mesh(vertices, triangles, out);
  return s;
}

}  // namespace litbake::detail

// bake/bake.cpp: the pipeline, load -> normals -> rays -> shade -> export (bake.h).
//
// bake() runs named stages: lay out the output vertices with their normals
// (flat, identity or split layout), choose the side each shows with two-sided
// lighting (splitting or doubling vertices), trace their visibility (shadows and AO,
// optional), shade them (one material, or one group per material), take the
// output arrays and count.
#include <litbake/bake.h>
#include <litbake/options.h>

#include "bake/ao_options.h"
#include "bake/back_facing.h"
#include "bake/counts.h"
#include "surface/refine.h"
#include "base/threads.h"
#include "shade/shade_groups.h"
#include "base/warning_json.h"
#include "surface/surface_truth.h"
#include "base/timing.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <numeric>
#include <unordered_map>

namespace litbake {
namespace {

using detail::Clock;
using detail::seconds_since;


// True if the bake uses the mesh's own (MTL) materials.
bool uses_file_materials(const Mesh& mesh, const BakeOptions& opt) {
  return opt.file_materials && !mesh.triangle_material.empty() && !mesh.materials.empty();
}

// Triangle t's material: an index into mesh.materials, or -1 for the scene's.
std::int32_t triangle_material(const Mesh& mesh, bool file_materials, std::size_t t) {
  return file_materials ? mesh.triangle_material[t] : -1;
}

// True if some material the bake uses shows an ambient term
// (detail::ambient_shows). Without one, AoMode::ambient changes nothing.
bool ambient_visible(const Mesh& mesh, const Scene& scene, bool file_materials) {
  if (!file_materials) return detail::scene_ambient_shows(scene);
  std::vector<char> used(mesh.materials.size() + 1, 0);  // [0]: the scene's material (-1)
  for (std::int32_t m : mesh.triangle_material)
    if (m >= -1 && std::size_t(m + 1) < used.size()) used[std::size_t(m + 1)] = 1;
  if (used[0] && detail::scene_ambient_shows(scene)) return true;
  for (std::size_t m = 0; m < mesh.materials.size(); ++m)
    if (used[m + 1] && detail::ambient_shows(scene, mesh.materials[m].material)) return true;
  return false;
}

// ---------------------------------------------------------------------------
// Layout: the output vertices, each a (source vertex, normal, material)
// combination that one or more triangle corners use.

struct Layout {
  // Identity layout: output vertex i is mesh vertex i and the triangles are
  // the mesh's (`source`, `material` and `triangles` stay empty). With
  // `mesh_normals` as well, the normals are the file's, untouched (`normals`
  // stays empty too).
  bool identity = false;
  bool mesh_normals = false;
  bool file_normals_used = false;       // the file's normals, where usable
  std::size_t vertex_count = 0;         // output vertices
  std::vector<std::uint32_t> source;    // output vertex -> mesh vertex
  std::vector<float> normals;           // 3 per output vertex
  std::vector<std::int32_t> material;   // per output vertex (-1: scene material)
  std::vector<std::uint32_t> triangles; // 3 per triangle, into output vertices
  // Two-sided lighting (sides stage): 1 where the output vertex shows the back
  // (its normal in `normals` already negated), 0 for the front; empty: every
  // vertex is shaded with ShadeOptions::side as the kernel chooses it.
  std::vector<std::uint8_t> back;
  bool faces_per_side = false;          // every face written twice, once per side
};

// The normals of the output vertices, 3 per vertex.
const float* output_normals(const Layout& layout, const Mesh& mesh) {
  return layout.mesh_normals ? mesh.normals.data() : layout.normals.data();
}

// Flat: one vertex per triangle corner, so every face carries its own
// colour in any viewer (OpenGL's GL_FLAT takes the provoking vertex's).
Layout flat_layout(const Mesh& mesh, bool file_materials, NormalStats& stats) {
  const std::size_t nt = mesh.triangle_count();
  const std::vector<float> face_normals = compute_face_normals(mesh.positions, mesh.triangles, stats);
  Layout layout;
  layout.source.assign(mesh.triangles.begin(), mesh.triangles.end());
  layout.triangles.resize(3 * nt);
  layout.normals.resize(9 * nt);
  layout.material.resize(3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c) {
      std::copy_n(&face_normals[3 * t], 3, &layout.normals[9 * t + 3 * c]);
      layout.material[3 * t + c] = triangle_material(mesh, file_materials, t);
      layout.triangles[3 * t + c] = std::uint32_t(3 * t + c);
    }
  }
  layout.vertex_count = layout.source.size();
  return layout;
}

// Where the smooth and crease layouts take each corner's normal from.
struct NormalSources {
  bool crease = false;           // Shading::crease: the fan normals in `creased`, never the file's
  bool file = false;             // the file's normals are used, where usable_normal
  bool per_vertex_file = false;  // ... and they are per vertex (PLY, OFF): record i is vertex i's
  bool need_computed = true;     // some corner has no usable file normal
  std::vector<float> computed;   // 3 per mesh vertex: the weighted vertex normals, where needed
  CornerNormals creased;         // Shading::crease
};

// True if some corner of a mesh with file normals has none, or one that is
// not usable_normal (NaN, infinite or zero; docs/robustness.md).
bool file_normals_incomplete(const Mesh& mesh) {
  bool incomplete = false;
  if (!mesh.corner_normals.empty())
    incomplete = std::find(mesh.corner_normals.begin(), mesh.corner_normals.end(), kNoNormal) !=
                 mesh.corner_normals.end();
  for (std::size_t i = 0; !incomplete && i < mesh.normals.size() / 3; ++i)
    incomplete = !usable_normal(&mesh.normals[3 * i]);
  return incomplete;
}

NormalSources choose_normal_sources(const Mesh& mesh, const BakeOptions& opt, NormalStats& stats,
                                    Warnings& warnings) {
  NormalSources src;
  src.crease = opt.shading == Shading::crease;
  const bool want_file = !src.crease && (opt.normals == NormalSource::file ||
                                         (opt.normals == NormalSource::automatic && mesh.has_normals()));
  if (opt.normals == NormalSource::file && !mesh.has_normals() && !src.crease)
    warnings.push_back("the file has no normals: using angle-weighted normals");
  src.file = want_file && mesh.has_normals();
  src.per_vertex_file = src.file && mesh.corner_normals.empty();
  src.need_computed = !src.file || file_normals_incomplete(mesh);
  const NormalWeighting weighting = opt.weighting;
  if (src.crease)
    src.creased = compute_crease_normals(mesh.positions, mesh.triangles, weighting, opt.crease_angle, stats);
  else if (src.need_computed)
    src.computed = compute_vertex_normals(mesh.positions, mesh.triangles, weighting, stats);
  else
    stats.degenerate_faces += count_degenerate_triangles(mesh.positions, mesh.triangles);  // same summary
  return src;
}

// Shared vertices (one material; computed normals or the file's per-vertex
// ones): output vertex i is mesh vertex i. Takes src.computed.
Layout identity_layout(const Mesh& mesh, NormalSources& src) {
  const std::size_t nv = mesh.vertex_count();
  Layout layout;
  layout.identity = true;
  layout.vertex_count = nv;
  if (!src.per_vertex_file) {
    layout.normals = std::move(src.computed);
  } else if (!src.need_computed) {
    layout.mesh_normals = true;  // every file normal is usable
  } else {
    layout.normals = mesh.normals;
    for (std::size_t v = 0; v < nv; ++v)
      if (!usable_normal(&mesh.normals[3 * v])) std::copy_n(&src.computed[3 * v], 3, &layout.normals[3 * v]);
  }
  return layout;
}

// The normal id of a triangle corner in the split layout: a file normal
// record, a crease fan, or kNoNormal for the computed normal of its vertex.
std::uint32_t corner_normal_id(const Mesh& mesh, const NormalSources& src, std::size_t corner) {
  if (src.file) return src.per_vertex_file ? mesh.triangles[corner] : mesh.corner_normals[corner];
  if (src.crease) return src.creased.corner[corner];
  return kNoNormal;
}

// The 3 floats of normal `normal_id` at mesh vertex `vertex`: a file normal
// that is not usable_normal gives way to the computed one.
const float* normal_for(const Mesh& mesh, const NormalSources& src, std::uint32_t vertex, std::uint32_t normal_id) {
  if (src.crease) return &src.creased.normals[3 * std::size_t(normal_id)];
  if (normal_id == kNoNormal || !usable_normal(&mesh.normals[3 * std::size_t(normal_id)]))
    return &src.computed[3 * std::size_t(vertex)];
  return &mesh.normals[3 * std::size_t(normal_id)];
}

std::uint64_t key3(std::uint32_t a, std::uint32_t b, std::int32_t m) {
  // Vertex and normal ids fit in 32 bits each; the material id is mixed in by
  // the caller's map only when there is more than one material.
  return (std::uint64_t(a) << 32) ^ (std::uint64_t(b) * 0x9E3779B97F4A7C15ull) ^ std::uint64_t(std::uint32_t(m)) << 7;
}

// The split layout under construction. Most vertices keep one (normal,
// material) combination: the first one seen is remembered per vertex
// (`first`), and only the others go through the hash map.
struct SplitVertices {
  const Mesh& mesh;
  const NormalSources& src;
  Layout layout;
  std::vector<std::uint32_t> first;                     // per mesh vertex; kNoNormal: none yet
  std::unordered_map<std::uint64_t, std::uint32_t> map; // key3 (probed on collision) -> output vertex
  std::vector<std::uint32_t> normal_id;                 // per output vertex, for collision checks

  std::uint32_t add(std::uint32_t v, std::uint32_t nid, std::int32_t m) {
    const std::uint32_t id = std::uint32_t(layout.source.size());
    layout.source.push_back(v);
    normal_id.push_back(nid);
    layout.material.push_back(m);
    const float* n = normal_for(mesh, src, v, nid);
    layout.normals.insert(layout.normals.end(), n, n + 3);
    return id;
  }

  // The output vertex for (v, nid, m), added if new.
  std::uint32_t find_or_add(std::uint32_t v, std::uint32_t nid, std::int32_t m) {
    std::uint32_t& f = first[v];
    if (f == kNoNormal) {
      f = add(v, nid, m);
      return f;
    }
    if (normal_id[f] == nid && layout.material[f] == m) return f;
    const std::uint64_t k = key3(v, nid, m);
    auto [it, inserted] = map.try_emplace(k, std::uint32_t(layout.source.size()));
    // Guard against key collisions: verify the triple, probe on mismatch.
    std::uint64_t probe = k;
    while (!inserted &&
           (layout.source[it->second] != v || normal_id[it->second] != nid || layout.material[it->second] != m)) {
      probe = probe * 0x100000001B3ull + 1;
      std::tie(it, inserted) = map.try_emplace(probe, std::uint32_t(layout.source.size()));
    }
    if (inserted) add(v, nid, m);
    return it->second;
  }
};

// A vertex splits where its corners disagree on normal or material.
Layout split_layout(const Mesh& mesh, bool file_materials, const NormalSources& src) {
  const std::size_t nt = mesh.triangle_count(), nv = mesh.vertex_count();
  SplitVertices split{mesh, src, Layout{}, std::vector<std::uint32_t>(nv, kNoNormal), {}, {}};
  Layout& layout = split.layout;
  layout.triangles.resize(3 * nt);
  layout.source.reserve(nv);
  split.normal_id.reserve(nv);
  layout.material.reserve(nv);
  layout.normals.reserve(3 * nv);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t m = triangle_material(mesh, file_materials, t);
    for (std::size_t corner = 3 * t; corner < 3 * t + 3; ++corner)
      layout.triangles[corner] = split.find_or_add(mesh.triangles[corner], corner_normal_id(mesh, src, corner), m);
  }
  layout.vertex_count = layout.source.size();
  return std::move(split.layout);
}

// The normals stage: the layout for the shading mode, and the normals it uses.
Layout choose_layout(const Mesh& mesh, const BakeOptions& opt, bool file_materials, NormalStats& stats,
                     Warnings& warnings) {
  if (opt.shading == Shading::flat) return flat_layout(mesh, file_materials, stats);
  NormalSources src = choose_normal_sources(mesh, opt, stats, warnings);
  // Per-vertex file normals (PLY, OFF) split nothing either: one normal per vertex.
  const bool one_normal_per_vertex = !src.file || src.per_vertex_file;
  Layout layout = one_normal_per_vertex && !file_materials && !src.crease ? identity_layout(mesh, src)
                                                                          : split_layout(mesh, file_materials, src);
  layout.file_normals_used = src.file;
  return layout;
}

// ---------------------------------------------------------------------------
// Sides: which side each output vertex shows with two-sided lighting.
//
// OpenGL 2.1 section 2.14.1 lights a back-facing polygon with the back
// material and the negated normal, and decides back facing per polygon from
// the sign of its area in window coordinates (section 3.5.1; counter-clockwise
// is front, glFrontFace's default). For a triangle with eye-space corners
// p0, p1, p2 and n = (p1 - p0) x (p2 - p0), that sign is the sign of
// n . (eye - p0) with the eye at the origin under a perspective projection,
// and of n . (0, 0, 1) under an orthographic one. A vertex whose faces show
// different sides becomes one output vertex per side.

// Makes an identity layout explicit (source, material, triangles filled in),
// as the sides stage adds vertices.
void make_explicit(const Mesh& mesh, Layout& layout) {
  if (!layout.identity) return;
  const std::size_t nv = layout.vertex_count;
  layout.source.resize(nv);
  std::iota(layout.source.begin(), layout.source.end(), 0u);
  if (layout.mesh_normals) layout.normals = mesh.normals;
  layout.material.assign(nv, -1);
  layout.triangles = mesh.triangles;
  layout.identity = false;
  layout.mesh_normals = false;
}

// A copy of output vertex v, showing the back when `back`.
std::uint32_t copy_vertex(Layout& layout, std::uint32_t v, std::uint8_t back) {
  const std::uint32_t id = std::uint32_t(layout.source.size());
  layout.source.push_back(layout.source[v]);
  layout.material.push_back(layout.material[v]);
  const float n[3] = {layout.normals[3 * std::size_t(v)], layout.normals[3 * std::size_t(v) + 1],
                      layout.normals[3 * std::size_t(v) + 2]};
  layout.normals.insert(layout.normals.end(), n, n + 3);
  layout.back.push_back(back);
  return id;
}

// True if triangle t is back facing for the scene's viewer. A zero-area
// triangle (no fragments in OpenGL) counts as front facing, so it splits nothing.
bool back_facing(const Mesh& mesh, const Scene& scene, std::size_t t) {
  return detail::back_facing(mesh.positions.data(), &mesh.triangles[3 * t], scene);  // bake/back_facing.h
}

// With a viewer: one output vertex per (vertex, side) pair the faces use.
void split_sides(const Mesh& mesh, const Scene& scene, Layout& layout) {
  const std::size_t nv = layout.vertex_count;
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::vector<std::uint8_t> state(nv, 2);      // 2: no face yet; else the side its faces show
  std::vector<std::uint32_t> other(nv, kNone); // the copy showing the other side
  layout.back.assign(nv, 0);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint8_t side = back_facing(mesh, scene, t) ? 1 : 0;
    for (std::size_t corner = 3 * t; corner < 3 * t + 3; ++corner) {
      const std::uint32_t v = layout.triangles[corner];
      if (state[v] == 2) state[v] = side;
      if (state[v] == side) continue;
      if (other[v] == kNone) other[v] = copy_vertex(layout, v, side);
      layout.triangles[corner] = other[v];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) layout.back[v] = state[v] == 1 ? 1 : 0;
}

// Without a viewer: every face twice, the front copy as given and the back
// copy with reversed winding on vertices that show the back, so that a viewer
// culling back faces shows the side facing it from any direction.
void duplicate_sides(Layout& layout) {
  const std::size_t nv = layout.vertex_count, corners = layout.triangles.size();
  layout.back.assign(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) copy_vertex(layout, v, 1);
  layout.triangles.resize(2 * corners);
  for (std::size_t c = 0; c < corners; c += 3) {
    layout.triangles[corners + c] = layout.triangles[c] + std::uint32_t(nv);
    layout.triangles[corners + c + 1] = layout.triangles[c + 2] + std::uint32_t(nv);
    layout.triangles[corners + c + 2] = layout.triangles[c + 1] + std::uint32_t(nv);
  }
  layout.faces_per_side = true;
}

// The sides stage; nothing without two-sided lighting.
void choose_sides(const Mesh& mesh, const Scene& scene, Layout& layout, Warnings& warnings) {
  if (!scene.light_model.two_side) return;
  make_explicit(mesh, layout);
  if (scene.viewer) {
    split_sides(mesh, scene, layout);
  } else {
    duplicate_sides(layout);
    warnings.push_back(
        "two_side without a viewer (no \"camera\" or \"modelview\" in the scene): every face is written twice, "
        "the front and the back with opposite winding and their own colours; view with back-face culling "
        "to see the side that faces the viewer");
  }
  layout.vertex_count = layout.source.size();
  for (std::size_t v = 0; v < layout.vertex_count; ++v)
    if (layout.back[v])
      for (int k = 0; k < 3; ++k) layout.normals[3 * v + k] = -layout.normals[3 * v + k];
}

// ---------------------------------------------------------------------------
// Rays (shadows, ambient occlusion; rays.h)

// Per output vertex; empty where not traced.
struct Visibility {
  std::vector<float> light;  // lights per vertex
  std::vector<float> ao;     // 1 per vertex
  RayStats stats;
};

Status trace_visibility(const Mesh& mesh, const Layout& layout, const PreparedLighting& lighting,
                        const RayOptions& options, Visibility& out) {
  const std::size_t nv = mesh.vertex_count();
  std::vector<std::uint32_t> identity_source;  // the identity layout's receivers are the mesh's vertices
  if (layout.identity) {
    identity_source.resize(nv);
    std::iota(identity_source.begin(), identity_source.end(), 0u);
  }
  const RayGeometry geometry{mesh.positions.data(), nv, mesh.triangles.data(), mesh.triangle_count()};
  const RayReceivers receivers{layout.identity ? identity_source.data() : layout.source.data(),
                               output_normals(layout, mesh), layout.vertex_count};
  return compute_visibility(geometry, receivers, lighting, options, out.light, out.ao, &out.stats);
}

// ---------------------------------------------------------------------------
// Shade

// Positions and colours per output vertex, gathered from the mesh's; empty for
// the identity layout, which shades the mesh's own arrays.
struct GatheredVertices {
  std::vector<float> positions;  // 3 per vertex
  std::vector<float> colors;     // 4 per vertex, when the scene's colour material uses them
};

GatheredVertices gather_vertices(const Mesh& mesh, const Layout& layout, bool colors) {
  GatheredVertices out;
  if (layout.identity) return out;
  const std::size_t count = layout.vertex_count;
  out.positions.resize(3 * count);
  for (std::size_t i = 0; i < count; ++i) std::copy_n(&mesh.positions[3 * layout.source[i]], 3, &out.positions[3 * i]);
  if (colors) {
    out.colors.resize(4 * count);
    for (std::size_t i = 0; i < count; ++i) std::copy_n(&mesh.colors[4 * layout.source[i]], 4, &out.colors[4 * i]);
  }
  return out;
}

struct ShadeInputs {
  VertexArrays vertices;   // every output vertex
  // With file materials: the mesh's, and each output vertex's index into them
  // (-1: the scene's material); null: the scene's material everywhere.
  const std::vector<NamedMaterial>* materials = nullptr;
  const std::int32_t* vertex_material = nullptr;
  // Two-sided lighting: 1 per output vertex showing the back (Layout::back); null: none.
  const std::uint8_t* back = nullptr;
};

ShadeInputs shade_inputs(const Mesh& mesh, const Layout& layout, const GatheredVertices& gathered,
                         const Visibility& visibility, bool colors, bool file_materials) {
  ShadeInputs in;
  in.vertices.positions = layout.identity ? mesh.positions.data() : gathered.positions.data();
  in.vertices.normals = output_normals(layout, mesh);
  in.vertices.colors = !colors ? nullptr : layout.identity ? mesh.colors.data() : gathered.colors.data();
  in.vertices.count = layout.vertex_count;
  in.vertices.light_visibility = visibility.light.empty() ? nullptr : visibility.light.data();
  in.vertices.ambient_occlusion = visibility.ao.empty() ? nullptr : visibility.ao.data();
  if (file_materials) {
    in.materials = &mesh.materials;
    in.vertex_material = layout.material.data();
  }
  if (!layout.back.empty()) in.back = layout.back.data();
  return in;
}

// One kernel call per (material, side) over the vertices that use it,
// gathered into contiguous arrays. A vertex showing the back carries the
// negated normal already, so its group is lit as a front side with the back
// material: what OpenGL does for a back-facing polygon (section 2.14.1).
void shade_groups(const PreparedLighting& lighting, const Scene& scene, const ShadeInputs& in,
                  const ShadeOptions& so, float* rgba) {
  const detail::ShadeGroups groups = detail::material_side_groups(
      scene, in.materials ? in.materials->size() : 0, [&](std::size_t k) -> const Material& {
        return (*in.materials)[k].material;
      }, in.back != nullptr);
  std::vector<std::uint32_t> group_of(in.vertices.count);
  for (std::size_t i = 0; i < group_of.size(); ++i)
    group_of[i] = detail::material_side_group(in.vertex_material ? in.vertex_material[i] : -1, in.back ? in.back[i] : 0);
  detail::shade_grouped(lighting, in.vertices, group_of, groups, so, rgba);
}

// RGBA per output vertex.
std::vector<float> shade(const PreparedLighting& lighting, const Scene& scene, const ShadeInputs& in,
                         const ShadeOptions& so) {
  std::vector<float> rgba(4 * in.vertices.count);
  if (!in.materials && !in.back) shade_vertices(lighting, scene.material, scene.back(), in.vertices, so, rgba.data());
  else shade_groups(lighting, scene, in, so, rgba.data());
  return rgba;
}

// ---------------------------------------------------------------------------
// Outputs and counts

// How many mesh vertices the output vertices come from.
std::size_t distinct_sources(const Layout& layout, std::size_t mesh_vertices) {
  if (layout.identity) return mesh_vertices;
  std::size_t distinct = 0;
  std::vector<char> seen(mesh_vertices, 0);
  for (std::uint32_t v : layout.source) {
    distinct += seen[v] ? 0 : 1;
    seen[v] = 1;
  }
  return distinct;
}

// The report's counts but the rays' (set by the rays stage). Before
// take_outputs: it reads the mesh and the layout.
void count_bake(const Mesh& mesh, const Layout& layout, const NormalStats& normal_stats, const Scene& scene,
                bool file_materials, BakeCounts& counts) {
  const LoadCounts& loaded = mesh.counts;
  counts.input_faces = loaded.file_faces;
  counts.input_vertices = mesh.vertex_count();
  counts.input_triangles = mesh.triangle_count();
  counts.output_faces = layout.identity ? mesh.triangle_count() : layout.triangles.size() / 3;
  counts.output_vertices = layout.vertex_count;
  detail::count_common(loaded, normal_stats, scene, counts);
  counts.duplicated_vertices = layout.vertex_count - distinct_sources(layout, mesh.vertex_count());
  counts.invalid_file_normals = loaded.invalid_normals;
  counts.materials = file_materials ? mesh.materials.size() : 0;
  counts.file_normals_used = layout.file_normals_used;
}

// One of the mesh's arrays: moved out of `owned` where there is one, else copied.
template <class T>
std::vector<T> take(const Mesh& mesh, Mesh* owned, std::vector<T> Mesh::*member) {
  return owned ? std::vector<T>(std::move(owned->*member)) : std::vector<T>(mesh.*member);
}

// The output arrays: the layout's and the shade's, or the mesh's own where the
// layout uses them as they are. Last, as the rays and the kernel read the mesh.
void take_outputs(const Mesh& mesh, Mesh* owned, Layout& layout, GatheredVertices& gathered, std::vector<float>& rgba,
                  std::vector<float>& ao, bool write_ao, BakedMesh& out) {
  out.positions = layout.identity ? take(mesh, owned, &Mesh::positions) : std::move(gathered.positions);
  out.normals = layout.mesh_normals ? take(mesh, owned, &Mesh::normals) : std::move(layout.normals);
  out.colors = std::move(rgba);
  out.triangles = layout.identity ? take(mesh, owned, &Mesh::triangles) : std::move(layout.triangles);
  if (write_ao && !ao.empty()) out.ao = std::move(ao);
  out.faces_per_side = layout.faces_per_side;
  out.back = std::move(layout.back);
}

// ---------------------------------------------------------------------------
// Error (surface_error.h): the finished outputs against per-pixel lighting.
// Output triangle t is input triangle t in every layout (with faces written
// twice, t and its back copy t + n), so its material is the input triangle's.

// The baked surface as surface_error.h takes it; `materials` holds its
// materials while it is used.
BakedSurface baked_surface(const Mesh& mesh, bool file_materials, const float* input_colors, const BakedMesh& baked,
                           const std::uint8_t* back, std::vector<Material>& materials) {
  materials.clear();
  if (file_materials)
    for (const NamedMaterial& m : mesh.materials) materials.push_back(m.material);
  BakedSurface surface;
  surface.positions = baked.positions.data();
  surface.normals = baked.normals.data();
  surface.baked = baked.colors.data();
  surface.input_colors = input_colors;
  surface.vertex_count = baked.vertex_count();
  surface.triangles = baked.triangles.data();
  surface.triangle_count = baked.triangle_count();
  surface.triangle_material = file_materials ? mesh.triangle_material.data() : nullptr;
  surface.materials = materials.data();
  surface.material_count = materials.size();
  surface.back = back;
  surface.faces_per_side = baked.faces_per_side;
  return surface;
}

SurfaceErrorOptions error_options(const BakeOptions& opt, const ShadeOptions& shade_options) {
  SurfaceErrorOptions eo;
  eo.density = opt.error_density;
  eo.quantized = opt.write.colors == ColorType::uchar;
  eo.shade = shade_options;
  eo.rays = opt.rays;
  eo.fit_smoothing = opt.fit_smoothing;
  return eo;
}

// The fit and the measurement, on the finished outputs. After take_outputs:
// the input colours (the mesh's, or the gathered ones) are not among the
// arrays it takes. With `triangle_error` the measurement runs and gives
// each output triangle's RMS error (measure_against).
Status fit_and_measure(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, bool file_materials,
                       const float* input_colors, const std::uint8_t* back, const ShadeOptions& shade_options,
                       BakeResult& out, std::vector<float>* triangle_error) {
  std::vector<Material> materials;
  const SurfaceErrorOptions eo = error_options(opt, shade_options);
  if (!(eo.density > 0.0) || !std::isfinite(eo.density)) return Status::error("error density must be a positive number");
  BakeReport& report = out.report;
  // One set of samples and one truth for the fit and the measurement.
  auto t0 = Clock::now();
  const BakedSurface point = baked_surface(mesh, file_materials, input_colors, out.mesh, back, materials);
  const SurfaceSamples samples = surface_samples(point.positions, point.triangles, point.triangle_count, eo.density);
  std::vector<float> truth;
  if (Status s = surface_truth(point, scene, eo, samples, truth); !s) return s;
  const double truth_s = seconds_since(t0);
  double fit_s = 0.0;
  if (opt.fit == ColorFit::least_squares) {
    t0 = Clock::now();
    std::vector<float> fitted;
    LeastSquaresStats stats;
    if (Status s = solve_least_squares(point.positions, point.triangles, point.triangle_count, point.vertex_count,
                                       samples, truth.data(), point.baked, eo.shade.clamp, fitted, &stats,
                                       eo.fit_smoothing);
        !s)
      return s;
    out.mesh.colors = std::move(fitted);
    fit_s = seconds_since(t0);
    report.counts.fit_clamped = stats.clamped;
    report.stages.fit_solve = stats.solve_s;
  }
  // The truth's time goes to the fit when there is one, else to the measurement.
  if (opt.fit == ColorFit::least_squares) report.stages.fit = truth_s + fit_s;
  if (opt.measure_error || triangle_error) {
    t0 = Clock::now();
    SurfaceError error;
    measure_against(baked_surface(mesh, file_materials, input_colors, out.mesh, back, materials), eo, samples, truth.data(),
                    error, triangle_error);
    error.seconds = seconds_since(t0) + (opt.fit == ColorFit::least_squares ? 0.0 : truth_s);
    report.stages.error = error.seconds;
    report.error = error;
    report.error_density = opt.error_density;
  }
  return Status::success();
}

// bake_mesh with an optional owner: where the output's positions, normals or
// triangles are the mesh's own (identity layout), they are moved from `owned`
// instead of copied. With `triangle_error`, each output triangle's RMS
// error (fit_and_measure).
Status bake(const Mesh& mesh, Mesh* owned, const Scene& scene, const BakeOptions& opt, BakeResult& out,
            std::vector<float>* triangle_error = nullptr) {
  BakeReport& report = out.report;
  const std::unique_ptr<tbb::global_control> threads = detail::limit_threads(opt.threads);
  PreparedLighting lighting;
  if (Status s = prepare_lighting(scene, lighting); !s) return s;
  const bool file_materials = uses_file_materials(mesh, opt);
  if (Status s = detail::check_ao_options(opt); !s) return s;
  detail::warn_if_ao_unseen(opt, [&] { return ambient_visible(mesh, scene, file_materials); }, report.warnings);

  auto t0 = Clock::now();
  NormalStats normal_stats;
  Layout layout = choose_layout(mesh, opt, file_materials, normal_stats, report.warnings);
  choose_sides(mesh, scene, layout, report.warnings);
  report.stages.normals = seconds_since(t0);

  Visibility visibility;
  if (opt.rays.shadows || opt.rays.ao_samples > 0) {
    t0 = Clock::now();
    if (Status s = trace_visibility(mesh, layout, lighting, opt.rays, visibility); !s) return s;
    report.stages.rays = seconds_since(t0);
    report.counts.shadow_rays = visibility.stats.shadow_rays;
    report.counts.ao_rays = visibility.stats.ao_rays;
  }

  t0 = Clock::now();
  const bool colors = mesh.has_colors() && scene.color_material != ColorMaterial::none;
  GatheredVertices gathered = gather_vertices(mesh, layout, colors);
  ShadeOptions shade_options;
  shade_options.clamp = opt.clamp;
  shade_options.variant = opt.kernel;
  shade_options.ao_mode = opt.ao_mode;
  std::vector<float> rgba = shade(
      lighting, scene, shade_inputs(mesh, layout, gathered, visibility, colors, file_materials),
      shade_options);
  if (opt.ao_to_alpha)
    for (std::size_t v = 0; v < visibility.ao.size(); ++v) rgba[4 * v + 3] = visibility.ao[v];
  report.stages.shade = seconds_since(t0);

  count_bake(mesh, layout, normal_stats, scene, file_materials, report.counts);
  take_outputs(mesh, owned, layout, gathered, rgba, visibility.ao, opt.write_ao, out.mesh);
  if (opt.measure_error || opt.fit == ColorFit::least_squares || triangle_error) {
    const float* input_colors = !colors ? nullptr : layout.identity ? mesh.colors.data() : gathered.colors.data();
    const std::uint8_t* back = out.mesh.back.empty() ? nullptr : out.mesh.back.data();
    if (Status s =
            fit_and_measure(mesh, scene, opt, file_materials, input_colors, back, shade_options, out, triangle_error);
        !s)
      return s;
  }
  return Status::success();
}

// ---------------------------------------------------------------------------
// Refine (BakeOptions::max_error; surface/refine.h): bake, measure each
// triangle's error, split the triangles over the limit, and again, until
// none is over or the vertex budget is spent. The refined mesh carries the
// normals of the input's layout per corner (as file normals), so new
// vertices get interpolated normals and flat faces keep their face normal.

// The normal each triangle corner of `mesh` is lit with (3 floats per
// corner), from the layout `opt` gives it; `file_normals_used` as the layout's.
std::vector<float> layout_corner_normals(const Mesh& mesh, const BakeOptions& opt, NormalStats& stats,
                                         Warnings& warnings, bool& file_normals_used) {
  const Layout layout = choose_layout(mesh, opt, uses_file_materials(mesh, opt), stats, warnings);
  file_normals_used = layout.file_normals_used;
  const float* normals = output_normals(layout, mesh);
  const std::vector<std::uint32_t>& corners = layout.identity ? mesh.triangles : layout.triangles;
  std::vector<float> out(3 * corners.size());
  for (std::size_t c = 0; c < corners.size(); ++c) std::copy_n(&normals[3 * std::size_t(corners[c])], 3, &out[3 * c]);
  return out;
}

// The report of a refined bake: the last bake's, counted against the input mesh.
void report_refinement(const Mesh& mesh, const NormalStats& stats, bool file_normals_used, const RefineState& state,
                       const std::vector<float>& errors, double max_error, RefineReport refine, BakeReport& report) {
  BakeCounts& c = report.counts;
  c.input_vertices = mesh.vertex_count();
  c.input_triangles = mesh.triangle_count();
  c.degenerate_faces = stats.degenerate_faces;
  c.unused_vertices = stats.unused_vertices;
  c.fallback_normals = stats.fallback_vertices;
  c.file_normals_used = file_normals_used;
  refine.vertices_added = state.mesh.vertex_count() - mesh.vertex_count();
  refine.triangles_added = state.mesh.triangle_count() - mesh.triangle_count();
  refine.max_triangle_error = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
  refine.triangles_over = std::size_t(std::count_if(errors.begin(), errors.end(), [&](float e) { return e > max_error; }));
  report.refine = refine;
}

Status refine_and_bake(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  if (!(opt.max_error > 0.0) || !std::isfinite(opt.max_error))
    return Status::error("the maximum error must be a positive number of 8-bit steps");
  // Output triangle t is refined triangle t, except where every face is written twice.
  if (scene.light_model.two_side && !scene.viewer)
    return Status::error("refinement needs one face per triangle: two-sided lighting without a viewer writes every "
                         "face twice (give the scene a \"camera\" or \"modelview\")");
  const auto t0 = Clock::now();
  const std::unique_ptr<tbb::global_control> threads = detail::limit_threads(opt.threads);
  NormalStats stats;
  Warnings warnings;
  bool file_normals_used = false;
  RefineState state = start_refinement(mesh, layout_corner_normals(mesh, opt, stats, warnings, file_normals_used));
  BakeOptions inner = opt;
  inner.max_error = 0.0;
  inner.shading = Shading::smooth;
  inner.normals = NormalSource::file;
  RefineReport refine;
  std::vector<float> errors;
  double last_bake_s = 0.0;
  for (;;) {
    const auto t1 = Clock::now();
    out = BakeResult{};
    if (Status s = bake(state.mesh, nullptr, scene, inner, out, &errors); !s) return s;
    last_bake_s = seconds_since(t1);
    ++refine.passes;
    const RefinePass pass = refine_pass(state, errors, opt.max_error, opt.max_vertices);
    refine.budget_hit = pass.budget_hit;
    if (pass.vertices_added == 0) break;
  }
  // refine_pass left the mesh as the last bake had it (it added nothing).
  out.input_triangle = state.input_triangle;
  out.report.warnings.insert(out.report.warnings.begin(), warnings.begin(), warnings.end());
  report_refinement(mesh, stats, file_normals_used, state, errors, opt.max_error, refine, out.report);
  out.report.stages.refine = seconds_since(t0) - last_bake_s;
  return Status::success();
}


// The options checked (options.h) and the scene every driver lights (scene_for_bake).
Status checked_scene(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, Scene& lit) {
  if (OptionError e = validate(opt)) return Status::error(option_text(e, OptionStyle::keyword));
  return scene_for_bake(scene, opt, mesh.positions, lit);
}

}  // namespace

Status bake_mesh(const Mesh& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  Scene lit;
  if (Status s = checked_scene(mesh, scene, opt, lit); !s) return s;
  if (opt.max_error != 0.0) return refine_and_bake(mesh, lit, opt, out);
  return bake(mesh, nullptr, lit, opt, out);
}

Status bake_mesh(Mesh&& mesh, const Scene& scene, const BakeOptions& opt, BakeResult& out) {
  Scene lit;
  if (Status s = checked_scene(mesh, scene, opt, lit); !s) return s;
  if (opt.max_error != 0.0) return refine_and_bake(mesh, lit, opt, out);
  return bake(mesh, &mesh, lit, opt, out);
}

Status bake_file(Mesh&& mesh, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  FileSteps steps;
  steps.load = [&mesh](const std::string&, Mesh& out, Warnings&) {
    out = std::move(mesh);
    return Status::success();
  };
  return bake_file(std::string(), output, scene, opt, steps, report, failed_path);
}

Status bake_file(const std::string& input, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 BakeReport& report, std::string& failed_path) {
  failed_path = output;
  MeshFormat fmt;
  if (!output_format_from_path(output, fmt)) return Status::error(unknown_format_message(FormatUse::write));
  return bake_file(input, output, scene, opt, FileSteps{}, report, failed_path);
}

Status bake_file(const std::string& input, const std::string& output, const Scene& scene, const BakeOptions& opt,
                 const FileSteps& steps, BakeReport& report, std::string& failed_path) {
  namespace fs = std::filesystem;
  failed_path.clear();
  if (OptionError e = validate(opt, output)) return Status::error(option_text(e, OptionStyle::keyword));
  failed_path = output;
  std::error_code ec;
  if (!opt.force && fs::exists(output, ec) && fs::equivalent(input, output, ec))
    return Status::error("refusing to overwrite the input file (use --force)");

  failed_path = input;
  auto t0 = Clock::now();
  Mesh mesh;
  Warnings warnings;
  if (Status s = steps.load ? steps.load(input, mesh, warnings) : load_mesh(input, mesh, warnings); !s) return s;
  const double load_s = seconds_since(t0);
  Scene prepared;
  if (steps.prepare_scene) {
    prepared = scene;
    if (Status s = steps.prepare_scene(mesh, prepared); !s) return s;
  }

  BakeResult result;
  result.report.warnings = warnings;
  if (Status s = bake_mesh(std::move(mesh), steps.prepare_scene ? prepared : scene, opt, result); !s) return s;
  result.report.stages.load = load_s;

  failed_path = output;
  t0 = Clock::now();
  mesh = Mesh{};  // free what is left of the input before writing
  if (Status s = steps.write ? steps.write(output, result.mesh, opt.write) : write_mesh(output, result.mesh, opt.write); !s)
    return s;
  result.report.stages.write = seconds_since(t0);
  report = std::move(result.report);
  failed_path.clear();
  return Status::success();
}

std::string BakeReport::to_json() const {
  const BakeCounts& c = counts;
  // nlohmann's objects keep their keys in alphabetical order.
  nlohmann::json count_json = nlohmann::json::object();
  const auto put = [&](const char* key, std::uint64_t value) { count_json[key] = std::int64_t(value); };
  put("input_faces", c.input_faces);
  put("input_vertices", c.input_vertices);
  put("input_triangles", c.input_triangles);
  put("output_faces", c.output_faces);
  put("output_vertices", c.output_vertices);
  put("degenerate_faces", c.degenerate_faces);
  put("repeated_index_faces", c.repeated_index_faces);
  put("polygons_triangulated", c.polygons_triangulated);
  put("skipped_points_lines", c.skipped_points_lines);
  put("unused_vertices", c.unused_vertices);
  put("duplicated_vertices", c.duplicated_vertices);
  put("fallback_normals", c.fallback_normals);
  put("invalid_file_normals", c.invalid_file_normals);
  put("lights", c.lights);
  put("materials", c.materials);
  put("file_normals_used", c.file_normals_used ? 1 : 0);
  if (c.shadow_rays) put("shadow_rays", *c.shadow_rays);
  if (c.ao_rays) put("ao_rays", *c.ao_rays);
  if (c.fit_clamped) put("fit_clamped", *c.fit_clamped);

  nlohmann::json stage_json = nlohmann::json::object();
  const auto stage = [&](const char* key, const std::optional<double>& seconds) {
    if (seconds) stage_json[key] = *seconds;
  };
  stage("load", stages.load);
  stage("normals", stages.normals);
  stage("rays", stages.rays);
  stage("shade", stages.shade);
  stage("write", stages.write);
  stage("fit", stages.fit);
  stage("fit_solve", stages.fit_solve);
  stage("error", stages.error);
  stage("refine", stages.refine);

  nlohmann::json j;
  j["counts"] = std::move(count_json);
  j["stages"] = std::move(stage_json);
  j["warnings"] = warnings;
  if (error) {
    nlohmann::json e = nlohmann::json::object();
    e["area"] = error->area;
    e["density"] = error_density;
    e["max"] = error->max;
    e["p99"] = error->p99;
    e["rms"] = error->rms;
    e["samples"] = std::int64_t(error->samples);
    j["error"] = std::move(e);
  }
  if (refine) {
    nlohmann::json r = nlohmann::json::object();
    r["budget_hit"] = refine->budget_hit ? 1 : 0;
    r["max_triangle_error"] = refine->max_triangle_error;
    r["passes"] = std::int64_t(refine->passes);
    r["triangles_added"] = std::int64_t(refine->triangles_added);
    r["triangles_over"] = std::int64_t(refine->triangles_over);
    r["vertices_added"] = std::int64_t(refine->vertices_added);
    j["refine"] = std::move(r);
  }
  // Warnings quote material names, which may not be UTF-8: replace, never throw.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace litbake

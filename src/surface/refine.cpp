// surface/refine.cpp: conforming longest-edge bisection of the triangles whose
// bake error is over the limit, and the refinement driver (refine.h).
#include "surface/refine.h"

#include <litbake/formats.h>

#include "bake/engine.h"
#include "base/timing.h"
#include "io/assets.h"
#include "surface/truth_cache.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_map>

namespace litbake {
namespace {

// Records of N floats (normals, texture coordinates), one per distinct
// (vertex, value bits): corners that share a vertex and a value share a
// record, so the layout shares their output vertex.
template <int N>
class RecordTable {
 public:
  std::uint32_t id(std::uint32_t vertex, const float* value) {
    Key key{vertex, {}};
    std::memcpy(key.bits, value, sizeof key.bits);
    const auto [it, added] = ids_.try_emplace(key, std::uint32_t(values_.size() / N));
    if (added) values_.insert(values_.end(), value, value + N);
    return it->second;
  }
  std::vector<float> take() { return std::move(values_); }

 private:
  struct Key {
    std::uint32_t vertex;
    std::uint32_t bits[N];
    bool operator==(const Key& o) const { return vertex == o.vertex && std::memcmp(bits, o.bits, sizeof bits) == 0; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = k.vertex * 0x9E3779B97F4A7C15ull;
      for (std::uint32_t b : k.bits) h = (h ^ b) * 0xFF51AFD7ED558CCDull;
      return std::size_t(h ^ (h >> 31));
    }
  };
  std::unordered_map<Key, std::uint32_t, Hash> ids_;
  std::vector<float> values_;
};

// How the mesh carries texture coordinates (Mesh::texcoords): a record per
// corner (corner_texcoords, as OBJ), a record per vertex (as glTF and PLY),
// or none the bake would use (the layout's rule, bake/layout.cpp).
enum class Texcoords { none, per_corner, per_vertex };

Texcoords texcoords_of(const Mesh& mesh) {
  if (mesh.texcoords.empty() || mesh.triangles.empty()) return Texcoords::none;
  if (mesh.corner_texcoords.size() == mesh.triangles.size()) return Texcoords::per_corner;
  if (mesh.corner_texcoords.empty() && mesh.texcoords.size() == 2 * mesh.vertex_count()) return Texcoords::per_vertex;
  return Texcoords::none;
}

// The edges of the mesh: ids in order of first use (triangle by triangle),
// each with its ends (a < b) and the faces using it.
struct Edges {
  std::vector<std::uint32_t> of_corner;  // 3 per triangle: edge c joins corners c and c + 1
  std::vector<std::uint32_t> ends;       // 2 per edge
  std::vector<std::uint32_t> face_start, faces;  // CSR: faces of edge e at [face_start[e], face_start[e + 1])
};

Edges find_edges(const std::vector<std::uint32_t>& triangles) {
  Edges e;
  const std::size_t corners = triangles.size();
  e.of_corner.resize(corners);
  std::unordered_map<std::uint64_t, std::uint32_t> ids;
  ids.reserve(corners);
  for (std::size_t c = 0; c < corners; ++c) {
    const std::uint32_t a = triangles[c], b = triangles[c - c % 3 + (c % 3 + 1) % 3];
    const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
    const auto [it, added] = ids.try_emplace((std::uint64_t(lo) << 32) | hi, std::uint32_t(e.ends.size() / 2));
    if (added) e.ends.insert(e.ends.end(), {lo, hi});
    e.of_corner[c] = it->second;
  }
  const std::size_t ne = e.ends.size() / 2;
  e.face_start.assign(ne + 1, 0);
  for (std::uint32_t id : e.of_corner) ++e.face_start[id + 1];
  std::partial_sum(e.face_start.begin(), e.face_start.end(), e.face_start.begin());
  e.faces.resize(corners);
  std::vector<std::uint32_t> fill(e.face_start.begin(), e.face_start.end() - 1);
  for (std::size_t c = 0; c < corners; ++c) e.faces[fill[e.of_corner[c]]++] = std::uint32_t(c / 3);
  return e;
}

double squared_length(const std::vector<float>& positions, std::uint32_t a, std::uint32_t b) {
  double s = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = double(positions[3 * std::size_t(a) + k]) - double(positions[3 * std::size_t(b) + k]);
    s += d * d;
  }
  return s;
}

// Per triangle: the corner c whose edge (c, c + 1) is the longest; ties go
// to the edge with the smaller (a, b) ends, so both faces of an edge rank it alike.
std::vector<std::uint8_t> longest_edges(const Mesh& mesh, const Edges& edges) {
  const std::size_t nt = mesh.triangle_count();
  std::vector<std::uint8_t> longest(nt, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    double best = -1.0;
    std::uint64_t best_key = 0;
    for (std::uint8_t c = 0; c < 3; ++c) {
      const std::uint32_t e = edges.of_corner[3 * t + c];
      const std::uint32_t a = edges.ends[2 * std::size_t(e)], b = edges.ends[2 * std::size_t(e) + 1];
      const double len = squared_length(mesh.positions, a, b);
      const std::uint64_t key = (std::uint64_t(a) << 32) | b;
      if (len > best || (len == best && key < best_key)) {
        best = len;
        best_key = key;
        longest[t] = c;
      }
    }
  }
  return longest;
}

// Marks the edges to split: for each triangle over the limit, largest error
// first, its longest edge and the closure (every face of a marked edge gets
// its longest edge marked), while the vertex budget allows.
std::vector<char> mark_edges(const Mesh& mesh, const Edges& edges, const std::vector<std::uint8_t>& longest,
                             const std::vector<float>& error, double max_error, std::size_t max_vertices,
                             RefinePass& pass) {
  std::vector<char> marked(edges.ends.size() / 2, 0);
  std::vector<std::uint32_t> order;
  for (std::size_t t = 0; t < error.size(); ++t)
    if (error[t] > max_error) order.push_back(std::uint32_t(t));
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return error[a] > error[b] || (error[a] == error[b] && a < b); });
  pass.over = order.size();
  std::size_t vertices = mesh.vertex_count();
  std::vector<std::uint32_t> stack, tentative;
  for (std::uint32_t t : order) {
    stack.assign(1, t);
    tentative.clear();
    while (!stack.empty()) {
      const std::uint32_t f = stack.back();
      stack.pop_back();
      const std::uint32_t e = edges.of_corner[3 * std::size_t(f) + longest[f]];
      if (marked[e]) continue;
      marked[e] = 1;
      tentative.push_back(e);
      for (std::uint32_t i = edges.face_start[e]; i < edges.face_start[e + 1]; ++i) stack.push_back(edges.faces[i]);
    }
    if (vertices + tentative.size() > max_vertices) {
      for (std::uint32_t e : tentative) marked[e] = 0;
      pass.budget_hit = true;
      break;
    }
    vertices += tentative.size();
    ++pass.split;
  }
  pass.vertices_added = vertices - mesh.vertex_count();
  return marked;
}

// The mean of two corner normals, renormalized; equal normals are kept as they are.
glm::vec3 mean_normal(const float* a, const float* b) {
  if (std::memcmp(a, b, 3 * sizeof(float)) == 0) return glm::vec3(a[0], a[1], a[2]);
  const glm::dvec3 s = glm::dvec3(a[0], a[1], a[2]) + glm::dvec3(b[0], b[1], b[2]);
  const double len = glm::length(s);
  if (!(len > 0.0) || !std::isfinite(len)) return glm::vec3(a[0], a[1], a[2]);
  return glm::vec3(s / len);
}

// Appends a vertex at the midpoint of each marked edge; midpoint[e] is its
// index, and its ends are appended to `ends`.
std::vector<std::uint32_t> add_midpoints(Mesh& mesh, const Edges& edges, const std::vector<char>& marked,
                                         std::vector<std::uint32_t>& ends) {
  std::vector<std::uint32_t> midpoint(marked.size(), 0);
  const bool vertex_texcoords = texcoords_of(mesh) == Texcoords::per_vertex;
  for (std::size_t e = 0; e < marked.size(); ++e) {
    if (!marked[e]) continue;
    const std::size_t a = edges.ends[2 * e], b = edges.ends[2 * e + 1];
    midpoint[e] = std::uint32_t(mesh.positions.size() / 3);
    ends.insert(ends.end(), {std::uint32_t(a), std::uint32_t(b)});
    for (int k = 0; k < 3; ++k) mesh.positions.push_back(detail::midpoint_value(mesh.positions[3 * a + k], mesh.positions[3 * b + k]));
    if (mesh.has_colors())
      for (int k = 0; k < 4; ++k) mesh.colors.push_back(detail::midpoint_value(mesh.colors[4 * a + k], mesh.colors[4 * b + k]));
    if (vertex_texcoords)
      for (int k = 0; k < 2; ++k) mesh.texcoords.push_back(detail::midpoint_value(mesh.texcoords[2 * a + k], mesh.texcoords[2 * b + k]));
  }
  return midpoint;
}

// The refined faces under construction: corners, their normals and texture
// coordinates (Texcoords::per_corner), and each face's origin.
struct Faces {
  std::vector<std::uint32_t> triangles, input_triangle, source;
  std::vector<std::int32_t> material;
  std::vector<float> corner_normals;    // 9 per triangle
  std::vector<float> corner_texcoords;  // 6 per triangle, with per_corner texture coordinates
  std::vector<char> corner_has_texcoord;  // 3 per triangle, likewise
};

// A corner: its vertex, its normal and (Texcoords::per_corner) its texture
// coordinates, if it has any.
struct Corner {
  std::uint32_t v;
  glm::vec3 n;
  glm::vec2 uv{0.0f};
  bool has_uv = false;
};

// The texture coordinates of corner c of `mesh` (Texcoords::per_corner).
Corner with_texcoord(const Mesh& mesh, std::size_t c, Corner corner) {
  const std::size_t r = mesh.corner_texcoords[c];
  if (r != kNoNormal && 2 * r + 1 < mesh.texcoords.size()) {
    corner.uv = glm::vec2(mesh.texcoords[2 * r], mesh.texcoords[2 * r + 1]);
    corner.has_uv = true;
  }
  return corner;
}

// Splits triangle t of `mesh` by the marked edges (see refine.h) into `out`.
void split_triangle(const RefineState& state, std::size_t t, const Edges& edges, const std::vector<std::uint8_t>& longest,
                    const std::vector<char>& marked, const std::vector<std::uint32_t>& midpoint, Faces& out) {
  const Mesh& mesh = state.mesh;
  const bool corner_uvs = texcoords_of(mesh) == Texcoords::per_corner;
  const auto emit = [&](const Corner& a, const Corner& b, const Corner& c) {
    for (const Corner* k : {&a, &b, &c}) {
      out.triangles.push_back(k->v);
      out.corner_normals.insert(out.corner_normals.end(), {k->n.x, k->n.y, k->n.z});
      if (corner_uvs) {
        out.corner_texcoords.insert(out.corner_texcoords.end(), {k->uv.x, k->uv.y});
        out.corner_has_texcoord.push_back(k->has_uv);
      }
    }
    out.input_triangle.push_back(state.input_triangle[t]);
    if (!mesh.triangle_source.empty()) out.source.push_back(mesh.triangle_source[t]);
    if (!mesh.triangle_material.empty()) out.material.push_back(mesh.triangle_material[t]);
  };
  Corner v[3];
  const float* n[3];
  for (int c = 0; c < 3; ++c) {
    n[c] = &mesh.normals[3 * std::size_t(mesh.corner_normals[3 * t + c])];
    v[c] = Corner{mesh.triangles[3 * t + c], glm::vec3(n[c][0], n[c][1], n[c][2])};
    if (corner_uvs) v[c] = with_texcoord(mesh, 3 * t + c, v[c]);
  }
  const auto edge = [&](int c) { return edges.of_corner[3 * t + std::size_t(c)]; };
  const int i = longest[t], j = (i + 1) % 3, k = (i + 2) % 3;
  if (!marked[edge(i)]) {
    emit(v[0], v[1], v[2]);
    return;
  }
  const auto mid = [&](int c) {
    const int d = (c + 1) % 3;
    Corner m{midpoint[edge(c)], mean_normal(n[c], n[d])};
    if (v[c].has_uv && v[d].has_uv) {
      m.uv = glm::vec2(detail::midpoint_value(v[c].uv.x, v[d].uv.x), detail::midpoint_value(v[c].uv.y, v[d].uv.y));
      m.has_uv = true;
    }
    return m;
  };
  const Corner m = mid(i);
  // Half (v_i, m, v_k), with edge (v_k, v_i) = edge k; half (m, v_j, v_k), with edge (v_j, v_k) = edge j.
  if (marked[edge(k)]) {
    const Corner mk = mid(k);
    emit(v[i], m, mk);
    emit(m, v[k], mk);
  } else {
    emit(v[i], m, v[k]);
  }
  if (marked[edge(j)]) {
    const Corner mj = mid(j);
    emit(m, v[j], mj);
    emit(m, mj, v[k]);
  } else {
    emit(m, v[j], v[k]);
  }
}

// Stores `faces` in the state, the corner normals and texture coordinates as
// shared records.
void store_faces(RefineState& state, Faces& faces) {
  Mesh& mesh = state.mesh;
  RecordTable<3> normals;
  mesh.corner_normals.resize(faces.triangles.size());
  for (std::size_t c = 0; c < faces.triangles.size(); ++c)
    mesh.corner_normals[c] = normals.id(faces.triangles[c], &faces.corner_normals[3 * c]);
  mesh.normals = normals.take();
  if (!faces.corner_has_texcoord.empty()) {
    RecordTable<2> texcoords;
    mesh.corner_texcoords.resize(faces.triangles.size());
    for (std::size_t c = 0; c < faces.triangles.size(); ++c)
      mesh.corner_texcoords[c] = faces.corner_has_texcoord[c]
                                     ? texcoords.id(faces.triangles[c], &faces.corner_texcoords[2 * c])
                                     : std::uint32_t(kNoNormal);
    mesh.texcoords = texcoords.take();
  } else {
    mesh.corner_texcoords.clear();  // per-vertex coordinates, or none
  }
  mesh.triangles = std::move(faces.triangles);
  state.input_triangle = std::move(faces.input_triangle);
  if (!mesh.triangle_source.empty()) mesh.triangle_source = std::move(faces.source);
  if (!mesh.triangle_material.empty()) mesh.triangle_material = std::move(faces.material);
}

}  // namespace

RefineState start_refinement(const Mesh& mesh, const std::vector<float>& corner_normals) {
  RefineState state;
  state.mesh = mesh;
  state.input_triangle.resize(mesh.triangle_count());
  std::iota(state.input_triangle.begin(), state.input_triangle.end(), 0u);
  Faces faces;
  faces.triangles = mesh.triangles;
  faces.input_triangle = state.input_triangle;
  faces.source = mesh.triangle_source;
  faces.material = mesh.triangle_material;
  faces.corner_normals = corner_normals;
  switch (texcoords_of(mesh)) {
    case Texcoords::per_corner:
      for (std::size_t c = 0; c < mesh.triangles.size(); ++c) {
        const Corner k = with_texcoord(mesh, c, Corner{});
        faces.corner_texcoords.insert(faces.corner_texcoords.end(), {k.uv.x, k.uv.y});
        faces.corner_has_texcoord.push_back(k.has_uv);
      }
      break;
    case Texcoords::per_vertex:
      break;
    case Texcoords::none:  // records the bake would not use: none are carried
      state.mesh.texcoords.clear();
      state.mesh.corner_texcoords.clear();
      break;
  }
  store_faces(state, faces);
  return state;
}

RefinePass refine_pass(RefineState& state, const std::vector<float>& triangle_error, double max_error,
                       std::size_t max_vertices) {
  RefinePass pass;
  Mesh& mesh = state.mesh;
  const Edges edges = find_edges(mesh.triangles);
  const std::vector<std::uint8_t> longest = longest_edges(mesh, edges);
  const std::vector<char> marked = mark_edges(mesh, edges, longest, triangle_error, max_error, max_vertices, pass);
  if (pass.vertices_added == 0) return pass;
  const std::vector<std::uint32_t> midpoint = add_midpoints(mesh, edges, marked, state.midpoint_ends);
  Faces faces;
  const std::size_t nt = mesh.triangle_count();
  faces.triangles.reserve(3 * nt + 9 * pass.vertices_added);
  for (std::size_t t = 0; t < nt; ++t) split_triangle(state, t, edges, longest, marked, midpoint, faces);
  store_faces(state, faces);
  return pass;
}

namespace {

// A refined mesh is not the mesh the input's asset (SourceAsset) was read
// with: the asset goes on where its format can follow the refinement
// (io/assets.h: an OBJ's groups, material uses and libraries before the
// pieces of their triangles; a PLY's properties and a glTF's attributes,
// with values for the new vertices); otherwise (a skinned glTF, for one) the
// output is written as a mesh of its own, and a warning says so.
// (An asset of another mesh than the input, one edited since its load, is
// left as it is: the engine drops it, and says so.)
void asset_of_refined(const Mesh& input, const RefineState& state, BakeResult& out) {
  const std::size_t added = out.report.refine ? out.report.refine->vertices_added : 0;
  const SourceAsset* a = out.mesh.asset.get();
  if (added == 0 || !a || a->vertex_count != input.vertex_count() || a->triangle_count != input.triangle_count()) return;
  if (auto refined = detail::refined_asset(*out.mesh.asset, {state.mesh, state.input_triangle, state.midpoint_ends})) {
    out.mesh.asset = std::move(refined);
    return;
  }
  out.report.warnings.push_back("refinement added " + std::to_string(added) +
                                " vertices, so the output is a mesh of its own: " + detail::asset_not_kept(*out.mesh.asset));
  out.mesh.asset.reset();
}

// The report of a refined bake: the last pass's, counted against the input mesh.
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

}  // namespace

Status refine_and_bake(const Mesh& mesh, const PreparedLighting& lighting, const BakeOptions& opt, BakeResult& out) {
  // Output triangle t is refined triangle t, except where every face is written twice.
  if (lighting.scene->light_model.two_side && !lighting.scene->viewer)
    return Status::error("refinement needs one face per triangle: two-sided lighting without a viewer writes every "
                         "face twice (give the scene a \"camera\" or \"modelview\")");
  const auto t0 = detail::Clock::now();
  NormalStats stats;
  Warnings warnings = std::move(out.report.warnings);
  bool file_normals_used = false;
  RefineState state = start_refinement(
      mesh, detail::lit_corner_normals(detail::input_of(mesh), opt, stats, warnings, file_normals_used));
  BakeOptions inner = opt;
  inner.max_error = 0.0;
  inner.shading = Shading::smooth;
  inner.normals = NormalSource::file;
  TruthCache truth;
  detail::EngineOptions engine;
  engine.truth_cache = &truth;
  RefineReport refine;
  std::vector<float> errors;
  std::vector<BakeStages> pass_stages;
  double last_bake_s = 0.0;
  for (;;) {
    const auto t1 = detail::Clock::now();
    engine.pass = refine.passes + 1;
    detail::StageProgress progress(opt, Stage::refine, engine.pass, state.mesh.triangle_count());
    out = BakeResult{};
    if (Status s = detail::bake_pass(detail::input_of(state.mesh), lighting, inner, engine, out, &errors); !s) return s;
    last_bake_s = detail::seconds_since(t1);
    pass_stages.push_back(out.report.stages);
    // Every pass samples in the first's unit, the input's mean triangle
    // area, so a triangle left whole keeps its grid and its samples' truth.
    if (refine.passes == 0) engine.sample_unit_area = out.report.error_unit_area;
    ++refine.passes;
    progress.at(std::uint64_t(std::count_if(errors.begin(), errors.end(), [&](float e) { return e <= opt.max_error; })));
    const RefinePass pass = refine_pass(state, errors, opt.max_error, opt.max_vertices);
    progress.end();  // the pass is over, whether or not every triangle is within the bound
    refine.budget_hit = pass.budget_hit;
    if (pass.vertices_added == 0) break;
  }
  // refine_pass left the mesh as the last pass had it (it added nothing).
  out.input_triangle = state.input_triangle;
  out.report.warnings.insert(out.report.warnings.begin(), warnings.begin(), warnings.end());
  refine.samples_lit = truth.counts().lit;
  refine.samples_kept = truth.counts().kept;
  report_refinement(mesh, stats, file_normals_used, state, errors, opt.max_error, refine, out.report);
  asset_of_refined(mesh, state, out);
  out.report.pass_stages = std::move(pass_stages);
  out.report.stages.refine = detail::seconds_since(t0) - last_bake_s;
  return Status::success();
}

}  // namespace litbake

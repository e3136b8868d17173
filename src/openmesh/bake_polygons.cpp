// openmesh/bake_polygons.cpp: bake_polygons (litbake/openmesh.h), the
// engine of bake_openmesh: bake_mesh's lighting on borrowed polygon arrays,
// with per-vertex (smooth) or per-face (flat) colours. It needs no OpenMesh
// header; OpenMesh's types stay in the header's templates.
#include <litbake/openmesh.h>

#include <litbake/lighting.h>
#include <litbake/normals.h>
#include <litbake/rays.h>

#include "bake/ao_options.h"
#include "bake/back_facing.h"
#include "bake/counts.h"
#include "base/threads.h"
#include "shade/shade_groups.h"
#include "io/load_shared.h"
#include "normals/normals_internal.h"
#include "base/timing.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <string>

namespace litbake {
namespace {

using detail::Clock;
using detail::seconds_since;


// The checks load_mesh's validate_mesh makes, on borrowed arrays: indices in
// range and coordinates finite (the rays and the kernels assume both).
Status validate(const PolygonArrays& m) {
  if (m.vertex_count > 0 && !m.positions) return Status::error("positions missing");
  if (m.face_count > 0 && (!m.face_starts || !m.face_vertices)) return Status::error("faces missing");
  for (std::size_t i = 0; i < 3 * m.vertex_count; ++i)
    if (!std::isfinite(m.positions[i]))
      return Status::error("vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
  for (std::size_t f = 0; f < m.face_count; ++f) {
    if (m.face_starts[f + 1] < m.face_starts[f]) return Status::error("face " + std::to_string(f) + " ends before it starts");
    for (std::uint32_t i = m.face_starts[f]; i < m.face_starts[f + 1]; ++i)
      if (m.face_vertices[i] >= m.vertex_count)
        return Status::error("face " + std::to_string(f) + " uses vertex index " + std::to_string(m.face_vertices[i]) +
                             ", but there are " + std::to_string(m.vertex_count) + " vertices");
  }
  return Status::success();
}

glm::dvec3 pos(const float* p, std::uint32_t i) { return glm::dvec3(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }

// The triangulated mesh: triangles over the mesh's vertices, and the face
// each came from.
struct Triangles {
  std::vector<std::uint32_t> corners;  // 3 per triangle
  std::vector<std::uint32_t> face;     // 1 per triangle
  LoadCounts counts;
  std::size_t count() const { return face.size(); }
};

Triangles triangulate(const PolygonArrays& m) {
  Triangles t;
  t.corners.reserve(3 * m.face_count);
  t.face.reserve(m.face_count);
  for (std::size_t f = 0; f < m.face_count; ++f) {
    const std::size_t n = m.face_starts[f + 1] - m.face_starts[f];
    if (detail::append_face_triangles(m.positions, m.face_vertices + m.face_starts[f], n, t.counts, t.corners))
      t.face.insert(t.face.end(), n - 2, std::uint32_t(f));
  }
  t.counts.file_faces = m.face_count;
  t.counts.file_vertices = m.vertex_count;
  return t;
}

// Smooth shading's normals, per vertex, as bake_mesh's identity layout takes
// them: the mesh's where asked for and usable, computed otherwise.
// `storage` holds them unless the mesh's own array is used as it is.
const float* smooth_normals(const PolygonArrays& m, const Triangles& t, const BakeOptions& opt, BakeReport& rep,
                            NormalStats& stats, std::vector<float>& storage, bool& used_mesh) {
  const bool want_mesh =
      opt.normals == NormalSource::file || (opt.normals == NormalSource::automatic && m.vertex_normals);
  if (opt.normals == NormalSource::file && !m.vertex_normals)
    rep.warnings.push_back("the mesh has no vertex normals: using angle-weighted normals");
  used_mesh = want_mesh && m.vertex_normals;
  bool need_computed = !used_mesh;
  for (std::size_t v = 0; !need_computed && v < m.vertex_count; ++v) need_computed = !usable_normal(&m.vertex_normals[3 * v]);
  if (!need_computed) {
    stats.degenerate_faces += detail::count_degenerate_triangles(m.positions, t.corners);
    return m.vertex_normals;
  }
  storage = detail::compute_vertex_normals(m.positions, m.vertex_count, t.corners, opt.weighting, stats);
  if (used_mesh)  // the usable ones are the mesh's
    for (std::size_t v = 0; v < m.vertex_count; ++v)
      if (usable_normal(&m.vertex_normals[3 * v])) std::copy_n(&m.vertex_normals[3 * v], 3, &storage[3 * v]);
  return storage.data();
}

// Flat shading's normal per face: the mesh's where asked for and usable,
// else a triangle's compute_face_normals normal, or for a polygon the unit
// sum of its triangles' cross products ((0, 0, 1) if that is zero).
std::vector<float> face_normals(const PolygonArrays& m, const Triangles& t, const BakeOptions& opt, BakeReport& rep,
                                NormalStats& stats, bool& used_mesh) {
  const bool want_mesh = opt.normals == NormalSource::file || (opt.normals == NormalSource::automatic && m.face_normals);
  if (opt.normals == NormalSource::file && !m.face_normals)
    rep.warnings.push_back("the mesh has no face normals: using computed face normals");
  used_mesh = want_mesh && m.face_normals;
  const std::vector<float> tri = detail::compute_face_normals(m.positions, t.corners, stats);
  std::vector<glm::dvec3> sum(m.face_count, glm::dvec3(0.0));
  std::vector<std::uint32_t> first(m.face_count, 0), triangles(m.face_count, 0);
  for (std::size_t i = t.count(); i-- > 0;) {
    const std::uint32_t f = t.face[i];
    first[f] = std::uint32_t(i);
    ++triangles[f];
    const std::uint32_t* c = &t.corners[3 * i];
    const glm::dvec3 a = pos(m.positions, c[0]);
    sum[f] += glm::cross(pos(m.positions, c[1]) - a, pos(m.positions, c[2]) - a);
  }
  std::vector<float> out(3 * m.face_count);
  for (std::size_t f = 0; f < m.face_count; ++f) {
    float* n = &out[3 * f];
    if (used_mesh && usable_normal(&m.face_normals[3 * f])) {
      std::copy_n(&m.face_normals[3 * f], 3, n);
    } else if (triangles[f] == 1) {
      std::copy_n(&tri[3 * std::size_t(first[f])], 3, n);
    } else {
      const double l = glm::length(sum[f]);
      const glm::dvec3 u = l > 0.0 && std::isfinite(l) ? sum[f] / l : glm::dvec3(0, 0, 1);
      n[0] = float(u.x);
      n[1] = float(u.y);
      n[2] = float(u.z);
    }
  }
  return out;
}

// Two-sided lighting: 1 per receiver showing the back, as bake_mesh's sides
// stage decides it for the vertices it keeps first. With a viewer a triangle
// shows the side its screen winding selects (bake/back_facing.h); a face
// shows its first triangle's side, and a vertex (smooth) the side of the
// first triangle that uses it, which is bake_mesh's output vertex for it (a
// vertex whose faces show both sides is split there, into a copy appended
// after the mesh's vertices). Without a viewer bake_mesh writes every face
// twice, the front copies first: every receiver shows the front.
std::vector<std::uint8_t> sides(const PolygonArrays& m, const Triangles& t, const Scene& scene, bool flat,
                                std::size_t receivers, Warnings& warnings) {
  std::vector<std::uint8_t> back(receivers, 0);
  if (!scene.viewer) {
    warnings.push_back("two_side without a viewer: the colours are the front sides' (bake_mesh writes every "
                       "face twice, once per side); give the scene a \"camera\" or \"modelview\"");
    return back;
  }
  constexpr std::uint8_t kNone = 2;
  std::vector<std::uint8_t> face_side(m.face_count, kNone), vertex_side(m.vertex_count, kNone);
  std::vector<std::uint8_t> mixed(m.vertex_count, 0);  // used by faces showing both sides
  for (std::size_t i = 0; i < t.count(); ++i) {
    const std::uint8_t side = detail::back_facing(m.positions, &t.corners[3 * i], scene) ? 1 : 0;
    if (face_side[t.face[i]] == kNone) face_side[t.face[i]] = side;
    for (int c = 0; c < 3; ++c) {
      std::uint8_t& v = vertex_side[t.corners[3 * i + c]];
      if (v == kNone) v = side;
      else if (v != side) mixed[t.corners[3 * i + c]] = 1;
    }
  }
  if (flat) {
    std::size_t r = 0;
    for (std::size_t f = 0; f < m.face_count; ++f) {
      const std::size_t n = m.face_starts[f + 1] - m.face_starts[f];
      if (n < 3) continue;
      for (std::size_t i = 0; i < n; ++i, ++r) back[r] = face_side[f] == 1 ? 1 : 0;
    }
  } else {
    for (std::size_t v = 0; v < m.vertex_count; ++v) back[v] = vertex_side[v] == 1 ? 1 : 0;
    const std::size_t both = std::size_t(std::count(mixed.begin(), mixed.end(), std::uint8_t(1)));
    if (both)
      warnings.push_back(std::to_string(both) + " vertices are used by faces showing different sides: each has the "
                         "colour of the side its first face shows (bake_mesh splits them)");
  }
  return back;
}

// Two-sided lighting: the receivers showing each side lit apart, as
// bake_mesh's shade stage lights its groups: a back receiver carries the
// negated normal already and is lit as a front side with the back material
// (OpenGL's back-facing polygon, section 2.14.1).
void shade_sides(const PreparedLighting& lighting, const Scene& scene, const VertexArrays& all,
                 const std::vector<std::uint8_t>& back, const ShadeOptions& so, float* rgba) {
  const auto none = [&](std::size_t) -> const Material& { return scene.material; };
  const detail::ShadeGroups sides = detail::material_side_groups(scene, 0, none, true);
  std::vector<std::uint32_t> group_of(back.size());
  for (std::size_t i = 0; i < back.size(); ++i) group_of[i] = detail::material_side_group(-1, back[i]);
  detail::shade_grouped(lighting, all, group_of, sides, so, rgba);
}

// The receivers of the lighting: the vertices (smooth), or each face's
// corners (flat), with their normals, positions and colours. The pointers
// point into the mesh or into the struct's own arrays.
struct Receivers {
  std::vector<float> normal_storage, corner_positions, corner_colors;
  std::vector<std::uint32_t> source;  // per receiver: its mesh vertex
  const float* normals = nullptr;
  const float* positions = nullptr;
  const float* colors = nullptr;
  bool used_mesh_normals = false;
  std::size_t count() const { return source.size(); }
};

Receivers receivers_of(const PolygonArrays& m, const Triangles& t, const BakeOptions& opt, bool colors, bool flat,
                       BakeReport& rep, NormalStats& nstats) {
  Receivers r;
  r.positions = m.positions;
  r.colors = colors ? m.vertex_colors : nullptr;
  if (!flat) {
    r.normals = smooth_normals(m, t, opt, rep, nstats, r.normal_storage, r.used_mesh_normals);
    r.source.resize(m.vertex_count);
    std::iota(r.source.begin(), r.source.end(), 0u);
    return r;
  }
  const std::vector<float> fn = face_normals(m, t, opt, rep, nstats, r.used_mesh_normals);
  const std::size_t corners = m.face_count ? m.face_starts[m.face_count] - m.face_starts[0] : 0;
  r.source.reserve(corners);
  r.normal_storage.reserve(3 * corners);
  for (std::size_t f = 0; f < m.face_count; ++f) {
    if (m.face_starts[f + 1] - m.face_starts[f] < 3) continue;  // a point or line: no corners lit
    for (std::uint32_t i = m.face_starts[f]; i < m.face_starts[f + 1]; ++i) {
      r.source.push_back(m.face_vertices[i]);
      r.normal_storage.insert(r.normal_storage.end(), &fn[3 * f], &fn[3 * f] + 3);
    }
  }
  r.corner_positions.resize(3 * r.count());
  for (std::size_t i = 0; i < r.count(); ++i) std::copy_n(&m.positions[3 * r.source[i]], 3, &r.corner_positions[3 * i]);
  if (colors) {
    r.corner_colors.resize(4 * r.count());
    for (std::size_t i = 0; i < r.count(); ++i)
      std::copy_n(&m.vertex_colors[4 * r.source[i]], 4, &r.corner_colors[4 * i]);
    r.colors = r.corner_colors.data();
  }
  r.normals = r.normal_storage.data();
  r.positions = r.corner_positions.data();
  return r;
}

// Two-sided lighting: the side each receiver shows (empty without it), with
// the normals of the back sides negated, as a back side is lit.
std::vector<std::uint8_t> choose_sides(const PolygonArrays& m, const Triangles& t, const Scene& scene, bool flat,
                                       Receivers& r, Warnings& warnings) {
  if (!scene.light_model.two_side) return {};
  std::vector<std::uint8_t> back = sides(m, t, scene, flat, r.count(), warnings);
  if (r.normals != r.normal_storage.data()) r.normal_storage.assign(r.normals, r.normals + 3 * r.count());
  for (std::size_t i = 0; i < r.count(); ++i)
    if (back[i])
      for (int k = 0; k < 3; ++k) r.normal_storage[3 * i + k] = -r.normal_storage[3 * i + k];
  r.normals = r.normal_storage.data();
  return back;
}

// Per-face colours (flat): the mean of each face's corners (in double, so
// that equal corners give their colour exactly); likewise the AO.
void face_means(const PolygonArrays& m, const std::vector<float>& rgba, const std::vector<float>& ao, bool keep_ao,
                PolygonBake& out) {
  out.colors.assign(4 * m.face_count, 0.0f);
  if (keep_ao) out.ao.assign(m.face_count, 0.0f);
  std::size_t r = 0;
  for (std::size_t f = 0; f < m.face_count; ++f) {
    const std::size_t n = m.face_starts[f + 1] - m.face_starts[f];
    if (n < 3) continue;
    double sum[4] = {0, 0, 0, 0}, ao_sum = 0.0;
    for (std::size_t i = 0; i < n; ++i, ++r) {
      for (int k = 0; k < 4; ++k) sum[k] += double(rgba[4 * r + k]);
      if (keep_ao) ao_sum += double(ao[r]);
    }
    for (int k = 0; k < 4; ++k) out.colors[4 * f + k] = float(sum[k] / double(n));
    if (keep_ao) out.ao[f] = float(ao_sum / double(n));
  }
}

void count_polygon_bake(const PolygonArrays& m, const Triangles& t, const NormalStats& nstats, const Scene& scene,
                        bool used_mesh_normals, BakeCounts& c) {
  c.input_faces = m.face_count;
  c.input_vertices = m.vertex_count;
  c.input_triangles = t.count();
  c.output_faces = m.face_count;
  c.output_vertices = m.vertex_count;
  detail::count_common(t.counts, nstats, scene, c);
  c.file_normals_used = used_mesh_normals;
}

Status check_polygon_options(const PolygonArrays& m, const BakeOptions& opt) {
  if (opt.shading == Shading::crease)
    return Status::error("crease shading splits vertices, which per-vertex and per-face colours cannot hold: "
                         "use smooth or flat shading");
  if (opt.fit != ColorFit::point || opt.measure_error || opt.max_error != 0.0)
    return Status::error("the least-squares fit, the surface-error measurement and refinement are bake_mesh's only");
  if (Status s = validate(m); !s) return s;
  return detail::check_ao_options(opt);
}

}  // namespace

// The stages of bake_mesh on polygons: normals (and sides), rays, shade, then
// per-face means for flat colours.
Status bake_polygons(const PolygonArrays& m, const Scene& scene, const BakeOptions& opt, PolygonBake& out) {
  out = PolygonBake{};
  BakeReport& rep = out.report;
  if (Status s = check_polygon_options(m, opt); !s) return s;
  const std::unique_ptr<tbb::global_control> threads = detail::limit_threads(opt.threads);
  PreparedLighting lighting;
  if (Status s = prepare_lighting(scene, lighting); !s) return s;
  detail::warn_if_ao_unseen(opt, [&] { return detail::scene_ambient_shows(scene); }, rep.warnings);

  auto t0 = Clock::now();
  const Triangles t = triangulate(m);
  const bool flat = opt.shading == Shading::flat;
  const bool colors = m.vertex_colors && scene.color_material != ColorMaterial::none;
  NormalStats nstats;
  Receivers r = receivers_of(m, t, opt, colors, flat, rep, nstats);
  const std::vector<std::uint8_t> back = choose_sides(m, t, scene, flat, r, rep.warnings);
  rep.stages.normals = seconds_since(t0);

  std::vector<float> vis, ao;
  if (opt.rays.shadows || opt.rays.ao_samples > 0) {
    t0 = Clock::now();
    const RayGeometry geo{m.positions, m.vertex_count, t.corners.data(), t.count()};
    const RayReceivers rec{r.source.data(), r.normals, r.count()};
    RayStats rs;
    if (Status s = compute_visibility(geo, rec, lighting, opt.rays, vis, ao, &rs); !s) return s;
    rep.stages.rays = seconds_since(t0);
    rep.counts.shadow_rays = rs.shadow_rays;
    rep.counts.ao_rays = rs.ao_rays;
  }

  t0 = Clock::now();
  std::vector<float> rgba(4 * r.count());
  ShadeOptions so;
  so.clamp = opt.clamp;
  so.variant = opt.kernel;
  so.ao_mode = opt.ao_mode;
  const VertexArrays all{r.positions, r.normals, r.colors, r.count(), vis.empty() ? nullptr : vis.data(),
                         ao.empty() ? nullptr : ao.data()};
  if (back.empty()) shade_vertices(lighting, scene.material, scene.back(), all, so, rgba.data());
  else shade_sides(lighting, scene, all, back, so, rgba.data());
  if (opt.ao_to_alpha)
    for (std::size_t i = 0; i < ao.size(); ++i) rgba[4 * i + 3] = ao[i];
  const bool keep_ao = opt.write_ao && !ao.empty();
  if (flat) {
    face_means(m, rgba, ao, keep_ao, out);
  } else {
    out.colors = std::move(rgba);
    if (keep_ao) out.ao = std::move(ao);
  }
  rep.stages.shade = seconds_since(t0);
  count_polygon_bake(m, t, nstats, scene, r.used_mesh_normals, rep.counts);
  return Status::success();
}

}  // namespace litbake

// openmesh/bake_polygons.cpp: bake_polygons (litbake/openmesh.h), the
// engine of bake_openmesh: the polygon arrays as the bake engine's input
// (src/bake/engine.h), triangulated as every litbake reader triangulates with
// the face each triangle came from, the mesh's vertex normals as the
// engine's file normals (smooth) or its face normals as the engine's flat
// normals (flat); then the engine's output vertices mapped back to the
// mesh's vertices (smooth) or to means over each face's corners (flat). It
// needs no OpenMesh header; OpenMesh's types stay in the header's templates.
#include <litbake/openmesh.h>

#include "bake/engine.h"
#include "base/timing.h"
#include "io/load_shared.h"

#include <cmath>
#include <string>

namespace litbake {
namespace {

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

Status check_polygon_options(const PolygonArrays& m, const BakeOptions& opt) {
  if (opt.shading == Shading::crease)
    return Status::error("crease shading splits vertices, which per-vertex and per-face colours cannot hold: "
                         "use smooth or flat shading");
  if (opt.fit != ColorFit::point || opt.measure_error || opt.max_error != 0.0)
    return Status::error("the least-squares fit, the surface-error measurement and refinement are bake_mesh's only");
  return validate(m);
}

// The normals the engine takes from the mesh, as BakeOptions::normals asks:
// smooth, its vertex normals as the engine's file normals (per vertex);
// flat, its face normals as the engine's face normals. Where the mesh has
// none or they are not asked for, the engine computes them (with
// BakeOptions::weighting; flat: each face's own). `options` gets the source
// the engine is to use.
void choose_normals(const PolygonArrays& m, bool flat, BakeOptions& options, detail::BakeInput& in,
                    Warnings& warnings) {
  const float* given = flat ? m.face_normals : m.vertex_normals;
  const NormalSource asked = options.normals;
  if (asked == NormalSource::file && !given)
    warnings.push_back(flat ? "the mesh has no face normals: using computed face normals"
                            : "the mesh has no vertex normals: using angle-weighted normals");
  const bool use = given && (asked == NormalSource::file || asked == NormalSource::automatic);
  options.normals = use ? NormalSource::file : NormalSource::computed;
  if (!use) return;
  if (flat) in.face_normals = std::span<const float>(given, 3 * m.face_count);
  else in.normals = std::span<const float>(given, 3 * m.vertex_count);
}

// Per-face colours (flat) from the engine's output vertices, one per (face,
// vertex): the mean of each face's corners in the face's order (in double,
// so that equal corners give their colour exactly); likewise the AO.
void face_means(const PolygonArrays& m, const Triangles& t, const BakedMesh& baked, PolygonBake& out) {
  const bool keep_ao = !baked.ao.empty();
  out.colors.assign(4 * m.face_count, 0.0f);
  if (keep_ao) out.ao.assign(m.face_count, 0.0f);
  std::vector<std::uint32_t> at(m.vertex_count, 0);  // the face's output vertex at each of its vertices
  std::size_t tri = 0;
  for (std::size_t f = 0; f < m.face_count; ++f) {
    const std::size_t n = m.face_starts[f + 1] - m.face_starts[f];
    if (n < 3) continue;  // a point or line: no triangles, no corners lit
    for (; tri < t.count() && t.face[tri] == f; ++tri)
      for (std::size_t c = 3 * tri; c < 3 * tri + 3; ++c) at[t.corners[c]] = baked.triangles[c];
    double sum[4] = {0, 0, 0, 0}, ao_sum = 0.0;
    for (std::uint32_t i = m.face_starts[f]; i < m.face_starts[f + 1]; ++i) {
      const std::size_t r = at[m.face_vertices[i]];
      for (int k = 0; k < 4; ++k) sum[k] += double(baked.colors[4 * r + k]);
      if (keep_ao) ao_sum += double(baked.ao[r]);
    }
    for (int k = 0; k < 4; ++k) out.colors[4 * f + k] = float(sum[k] / double(n));
    if (keep_ao) out.ao[f] = float(ao_sum / double(n));
  }
}

}  // namespace

Status bake_polygons(const PolygonArrays& m, const Scene& scene, const BakeOptions& options, PolygonBake& out) {
  out = PolygonBake{};
  if (Status s = check_polygon_options(m, options); !s) return s;
  const auto t0 = detail::Clock::now();
  const Triangles t = triangulate(m);
  const bool flat = options.shading == Shading::flat;
  detail::BakeInput in(m.positions, m.vertex_count, t.corners);
  in.colors = m.vertex_colors;
  in.counts = t.counts;
  if (flat) {
    in.triangle_face = t.face;
    in.face_count = m.face_count;
  }
  BakeOptions opt = options;
  BakeResult result;
  choose_normals(m, flat, opt, in, result.report.warnings);
  const double triangulate_s = detail::seconds_since(t0);
  detail::EngineOptions engine;
  engine.side_copies = false;  // one colour per vertex or face: one side each
  engine.geometry = false;     // only the colours come back
  const Status s = detail::bake(in, scene, opt, engine, result);
  out.report = std::move(result.report);
  if (!s) return s;
  if (flat) {
    face_means(m, t, result.mesh, out);
  } else {  // output vertex v is mesh vertex v
    out.colors = std::move(result.mesh.colors);
    out.ao = std::move(result.mesh.ao);
  }
  BakeCounts& c = out.report.counts;
  c.output_faces = m.face_count;
  c.output_vertices = m.vertex_count;
  c.duplicated_vertices = 0;
  if (out.report.stages.normals) *out.report.stages.normals += triangulate_s;
  return Status::success();
}

}  // namespace litbake

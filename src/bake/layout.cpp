// bake/layout.cpp: the engine's normals stage (layout.h): the flat, identity
// and split layouts of the output vertices, and the sides two-sided lighting
// shows.
#include "bake/layout.h"

#include "base/memory.h"
#include "normals/normals_internal.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

namespace litbake::detail {

bool uses_file_materials(const BakeInput& in, const BakeOptions& opt) {
  return opt.file_materials && !in.triangle_material.empty() && !in.materials.empty();
}

const float* output_normals(const Layout& layout, const BakeInput& in) {
  return layout.input_normals ? in.normals.data() : layout.normals.data();
}

const std::vector<std::uint32_t>& output_triangles(const Layout& layout, const BakeInput& in) {
  return layout.identity ? in.triangles : layout.triangles;
}

bool corner_texcoords(const BakeInput& in) {
  return !in.texcoords.empty() && !in.triangles.empty() && in.corner_texcoords.size() == in.triangles.size();
}

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

// Triangle t's material: an index into in.materials, or -1 for the scene's.
std::int32_t triangle_material(const BakeInput& in, bool file_materials, std::size_t t) {
  return file_materials ? in.triangle_material[t] : -1;
}

glm::dvec3 position(const float* p, std::uint32_t i) {
  return glm::dvec3(p[3 * std::size_t(i)], p[3 * std::size_t(i) + 1], p[3 * std::size_t(i) + 2]);
}

// ---------------------------------------------------------------------------
// Flat: one vertex per face corner, so every face carries its own colour in
// any viewer (OpenGL's GL_FLAT takes the provoking vertex's).

// Per face (in.triangle_face), from the triangles' normals `tri`: the input's
// face normal where given and usable, else for a face of one triangle that
// triangle's normal, and for a polygon the unit sum of its triangles' cross
// products ((0, 0, 1) if that is zero).
std::vector<float> polygon_normals(const BakeInput& in, const std::vector<float>& tri) {
  const std::size_t nf = in.face_count;
  std::vector<glm::dvec3> sum(nf, glm::dvec3(0.0));
  std::vector<std::uint32_t> first(nf, 0), triangles(nf, 0);
  for (std::size_t t = in.triangle_count(); t-- > 0;) {
    const std::uint32_t f = in.triangle_face[t];
    first[f] = std::uint32_t(t);
    ++triangles[f];
    const std::uint32_t* c = &in.triangles[3 * t];
    const glm::dvec3 a = position(in.positions, c[0]);
    sum[f] += glm::cross(position(in.positions, c[1]) - a, position(in.positions, c[2]) - a);
  }
  std::vector<float> out(3 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    float* n = &out[3 * f];
    if (!in.face_normals.empty() && usable_normal(&in.face_normals[3 * f])) {
      std::copy_n(&in.face_normals[3 * f], 3, n);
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

// Every triangle a face: output vertex 3 t + c is corner c of triangle t.
Layout corner_layout(const BakeInput& in, bool file_materials, const std::vector<float>& face_normals) {
  const std::size_t nt = in.triangle_count();
  Layout layout;
  assign_huge(layout.source, in.triangles.begin(), in.triangles.end());
  resize_huge(layout.triangles, 3 * nt);
  resize_huge(layout.normals, 9 * nt);
  resize_huge(layout.material, 3 * nt);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int c = 0; c < 3; ++c) {
      std::copy_n(&face_normals[3 * t], 3, &layout.normals[9 * t + 3 * c]);
      layout.material[3 * t + c] = triangle_material(in, file_materials, t);
      layout.triangles[3 * t + c] = std::uint32_t(3 * t + c);
    }
  }
  if (corner_texcoords(in)) layout.texcoord.assign(in.corner_texcoords.begin(), in.corner_texcoords.end());
  layout.vertex_count = layout.source.size();
  return layout;
}

// Faces of several triangles: one output vertex per (face, vertex), in the
// order the triangles first use them (with the texture coordinate record of
// that first corner).
Layout face_layout(const BakeInput& in, bool file_materials, const std::vector<float>& face_normals) {
  const std::size_t nt = in.triangle_count();
  const bool texcoords = corner_texcoords(in);
  Layout layout;
  resize_huge(layout.triangles, 3 * nt);
  std::vector<std::uint32_t> face_of(in.vertex_count, kNone), id_of(in.vertex_count, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t f = in.triangle_face[t];
    for (std::size_t corner = 3 * t; corner < 3 * t + 3; ++corner) {
      const std::uint32_t v = in.triangles[corner];
      if (face_of[v] != f) {
        face_of[v] = f;
        id_of[v] = std::uint32_t(layout.source.size());
        layout.source.push_back(v);
        layout.normals.insert(layout.normals.end(), &face_normals[3 * std::size_t(f)], &face_normals[3 * std::size_t(f)] + 3);
        layout.material.push_back(triangle_material(in, file_materials, t));
        if (texcoords) layout.texcoord.push_back(in.corner_texcoords[corner]);
      }
      layout.triangles[corner] = id_of[v];
    }
  }
  layout.vertex_count = layout.source.size();
  layout.file_normals_used = !in.face_normals.empty();
  return layout;
}

Layout flat_layout(const BakeInput& in, bool file_materials, NormalStats& stats) {
  const std::vector<float> tri = compute_face_normals(in.positions, in.triangles, stats);
  if (in.triangle_face.empty()) return corner_layout(in, file_materials, tri);
  return face_layout(in, file_materials, polygon_normals(in, tri));
}

// ---------------------------------------------------------------------------
// Smooth and crease.

// Where the smooth and crease layouts take each corner's normal from.
struct NormalSources {
  bool crease = false;           // Shading::crease: the fan normals in `creased`, never the file's
  bool file = false;             // the file's normals are used, where usable_normal
  bool per_vertex_file = false;  // ... and they are per vertex (PLY, OFF): record i is vertex i's
  bool need_computed = true;     // some corner has no usable file normal
  std::vector<float> computed;   // 3 per input vertex: the weighted vertex normals, where needed
  CornerNormals creased;         // Shading::crease
};

// True if some corner of an input with file normals has none, or one that
// is not usable_normal (NaN, infinite or zero; docs/robustness.md).
bool file_normals_incomplete(const BakeInput& in) {
  bool incomplete = std::find(in.corner_normals.begin(), in.corner_normals.end(), kNoNormal) != in.corner_normals.end();
  for (std::size_t i = 0; !incomplete && i < in.normals.size() / 3; ++i) incomplete = !usable_normal(&in.normals[3 * i]);
  return incomplete;
}

NormalSources choose_normal_sources(const BakeInput& in, const BakeOptions& opt, NormalStats& stats,
                                    Warnings& warnings) {
  NormalSources src;
  const bool has_normals = !in.normals.empty();
  src.crease = opt.shading == Shading::crease;
  const bool want_file = !src.crease && (opt.normals == NormalSource::file ||
                                         (opt.normals == NormalSource::automatic && has_normals));
  if (opt.normals == NormalSource::file && !has_normals && !src.crease)
    warnings.push_back("the file has no normals: using angle-weighted normals");
  src.file = want_file && has_normals;
  src.per_vertex_file = src.file && in.corner_normals.empty();
  src.need_computed = !src.file || file_normals_incomplete(in);
  const NormalWeighting weighting = opt.weighting;
  if (src.crease)
    src.creased = compute_crease_normals(in.positions, in.vertex_count, in.triangles, weighting, opt.crease_angle, stats);
  else if (src.need_computed)
    src.computed = compute_vertex_normals(in.positions, in.vertex_count, in.triangles, weighting, stats);
  else
    stats.degenerate_faces += count_degenerate_triangles(in.positions, in.triangles);  // same summary
  return src;
}

// Shared vertices (one material; computed normals or the file's per-vertex
// ones): output vertex i is input vertex i. Takes src.computed.
Layout identity_layout(const BakeInput& in, NormalSources& src) {
  const std::size_t nv = in.vertex_count;
  Layout layout;
  layout.identity = true;
  layout.vertex_count = nv;
  if (!src.per_vertex_file) {
    layout.normals = std::move(src.computed);
  } else if (!src.need_computed) {
    layout.input_normals = true;  // every file normal is usable
  } else {
    layout.normals.assign(in.normals.begin(), in.normals.end());
    for (std::size_t v = 0; v < nv; ++v)
      if (!usable_normal(&in.normals[3 * v])) std::copy_n(&src.computed[3 * v], 3, &layout.normals[3 * v]);
  }
  return layout;
}

// The normal id of a triangle corner in the split layout: a file normal
// record, a crease fan, or kNoNormal for the computed normal of its vertex.
std::uint32_t corner_normal_id(const BakeInput& in, const NormalSources& src, std::size_t corner) {
  if (src.file) return src.per_vertex_file ? in.triangles[corner] : in.corner_normals[corner];
  if (src.crease) return src.creased.corner[corner];
  return kNoNormal;
}

// The 3 floats of normal `normal_id` at input vertex `vertex`: a file normal
// that is not usable_normal gives way to the computed one.
const float* normal_for(const BakeInput& in, const NormalSources& src, std::uint32_t vertex, std::uint32_t normal_id) {
  if (src.crease) return &src.creased.normals[3 * std::size_t(normal_id)];
  if (normal_id == kNoNormal || !usable_normal(&in.normals[3 * std::size_t(normal_id)]))
    return &src.computed[3 * std::size_t(vertex)];
  return &in.normals[3 * std::size_t(normal_id)];
}

// The hash map's key of a (vertex, normal, material, texture coordinate)
// combination; SplitVertices compares the combination itself.
std::uint64_t split_key(std::uint32_t v, std::uint32_t n, std::int32_t m, std::uint32_t x) {
  return (std::uint64_t(v) << 32) ^ (std::uint64_t(n) * 0x9E3779B97F4A7C15ull) ^ std::uint64_t(std::uint32_t(m)) << 7 ^
         (std::uint64_t(x) * 0xC2B2AE3D27D4EB4Full);
}

// The split layout under construction. Most vertices keep one (normal,
// material, texture coordinate) combination: the first one seen is
// remembered per vertex (`first`), and only the others go through the hash
// map.
struct SplitVertices {
  const BakeInput& in;
  const NormalSources& src;
  bool texcoords;  // corner_texcoords(in): the layout's `texcoord` is filled
  Layout layout;
  std::vector<std::uint32_t> first;                     // per input vertex; kNoNormal: none yet
  std::unordered_map<std::uint64_t, std::uint32_t> map; // split_key (probed on collision) -> output vertex
  std::vector<std::uint32_t> normal_id;                 // per output vertex, for collision checks

  std::uint32_t add(std::uint32_t v, std::uint32_t nid, std::int32_t m, std::uint32_t x) {
    const std::uint32_t id = std::uint32_t(layout.source.size());
    layout.source.push_back(v);
    normal_id.push_back(nid);
    layout.material.push_back(m);
    if (texcoords) layout.texcoord.push_back(x);
    const float* n = normal_for(in, src, v, nid);
    layout.normals.insert(layout.normals.end(), n, n + 3);
    return id;
  }

  bool same(std::uint32_t id, std::uint32_t v, std::uint32_t nid, std::int32_t m, std::uint32_t x) const {
    return layout.source[id] == v && normal_id[id] == nid && layout.material[id] == m &&
           (!texcoords || layout.texcoord[id] == x);
  }

  // The output vertex for (v, nid, m, x), added if new.
  std::uint32_t find_or_add(std::uint32_t v, std::uint32_t nid, std::int32_t m, std::uint32_t x) {
    std::uint32_t& f = first[v];
    if (f == kNoNormal) {
      f = add(v, nid, m, x);
      return f;
    }
    if (same(f, v, nid, m, x)) return f;
    const std::uint64_t k = split_key(v, nid, m, x);
    auto [it, inserted] = map.try_emplace(k, std::uint32_t(layout.source.size()));
    // Guard against key collisions: verify the combination, probe on mismatch.
    std::uint64_t probe = k;
    while (!inserted && !same(it->second, v, nid, m, x)) {
      probe = probe * 0x100000001B3ull + 1;
      std::tie(it, inserted) = map.try_emplace(probe, std::uint32_t(layout.source.size()));
    }
    if (inserted) add(v, nid, m, x);
    return it->second;
  }
};

// A vertex splits where its corners disagree on normal, material or texture
// coordinate record.
Layout split_layout(const BakeInput& in, bool file_materials, const NormalSources& src) {
  const std::size_t nt = in.triangle_count(), nv = in.vertex_count;
  const bool texcoords = corner_texcoords(in);
  SplitVertices split{in, src, texcoords, Layout{}, {}, {}, {}};
  assign_huge(split.first, nv, kNoNormal);
  Layout& layout = split.layout;
  resize_huge(layout.triangles, 3 * nt);
  reserve_huge(layout.source, nv);  // one output vertex per input vertex, more where normals split one
  reserve_huge(split.normal_id, nv);
  reserve_huge(layout.material, nv);
  reserve_huge(layout.normals, 3 * nv);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t m = triangle_material(in, file_materials, t);
    for (std::size_t corner = 3 * t; corner < 3 * t + 3; ++corner)
      layout.triangles[corner] = split.find_or_add(in.triangles[corner], corner_normal_id(in, src, corner), m,
                                                   texcoords ? in.corner_texcoords[corner] : kNoNormal);
  }
  layout.vertex_count = layout.source.size();
  return std::move(split.layout);
}

}  // namespace

Layout choose_layout(const BakeInput& in, const BakeOptions& opt, NormalStats& stats, Warnings& warnings) {
  const bool file_materials = uses_file_materials(in, opt);
  if (opt.shading == Shading::flat) return flat_layout(in, file_materials, stats);
  NormalSources src = choose_normal_sources(in, opt, stats, warnings);
  // Per-vertex file normals (PLY, OFF) split nothing either: one normal per vertex.
  const bool one_normal_per_vertex = !src.file || src.per_vertex_file;
  Layout layout = one_normal_per_vertex && !file_materials && !src.crease && !corner_texcoords(in)
                      ? identity_layout(in, src)
                      : split_layout(in, file_materials, src);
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
// and of n . (0, 0, 1) under an orthographic one.

namespace {

// True if the triangle `corners` (3 indices into `positions`) is back facing
// for the scene's viewer. A zero-area triangle (no fragments in OpenGL)
// counts as front facing, so it splits nothing.
bool back_facing(const float* positions, const std::uint32_t* corners, const Scene& scene) {
  glm::dvec3 p[3];
  const glm::dmat4 mv(scene.modelview);
  for (int c = 0; c < 3; ++c) p[c] = glm::dvec3(mv * glm::dvec4(position(positions, corners[c]), 1.0));
  const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
  const double facing = scene.projection == ViewProjection::orthographic ? n.z : -glm::dot(n, p[0]);
  return facing < 0.0;
}

// The side (1: back) triangle t shows, asked in triangle order: its own, or
// with faces (BakeInput::triangle_face) its face's first triangle's.
class TriangleSides {
 public:
  TriangleSides(const BakeInput& in, const Scene& scene) : in_(in), scene_(scene), face_side_(in.face_count, 2) {}
  std::uint8_t operator()(std::size_t t) {
    if (in_.triangle_face.empty()) return side(t);
    std::uint8_t& s = face_side_[in_.triangle_face[t]];
    if (s == 2) s = side(t);
    return s;
  }

 private:
  std::uint8_t side(std::size_t t) const { return back_facing(in_.positions, &in_.triangles[3 * t], scene_) ? 1 : 0; }
  const BakeInput& in_;
  const Scene& scene_;
  std::vector<std::uint8_t> face_side_;  // 2: not known yet
};

// Makes an identity layout explicit (source, material, triangles filled in),
// as the sides stage changes vertices.
void make_explicit(const BakeInput& in, Layout& layout) {
  if (!layout.identity) return;
  const std::size_t nv = layout.vertex_count;
  resize_huge(layout.source, nv);
  std::iota(layout.source.begin(), layout.source.end(), 0u);
  if (layout.input_normals) assign_huge(layout.normals, in.normals.begin(), in.normals.end());
  assign_huge(layout.material, nv, std::int32_t(-1));
  layout.triangles = in.triangles;
  layout.identity = false;
  layout.input_normals = false;
}

// A copy of output vertex v, showing the back when `back`.
std::uint32_t copy_vertex(Layout& layout, std::uint32_t v, std::uint8_t back) {
  const std::uint32_t id = std::uint32_t(layout.source.size());
  layout.source.push_back(layout.source[v]);
  layout.material.push_back(layout.material[v]);
  if (!layout.texcoord.empty()) layout.texcoord.push_back(layout.texcoord[v]);
  const float n[3] = {layout.normals[3 * std::size_t(v)], layout.normals[3 * std::size_t(v) + 1],
                      layout.normals[3 * std::size_t(v) + 2]};
  layout.normals.insert(layout.normals.end(), n, n + 3);
  layout.back.push_back(back);
  return id;
}

// With a viewer: each output vertex shows the side of the first face that
// uses it. With `copies`, a vertex whose faces show both sides gets one copy
// for the other side; without, it keeps its one side and is counted.
void split_sides(const BakeInput& in, const Scene& scene, bool copies, Layout& layout, Warnings& warnings) {
  const std::size_t nv = layout.vertex_count;
  std::vector<std::uint8_t> state(nv, 2);      // 2: no face yet; else the side its faces show
  std::vector<std::uint32_t> other(nv, kNone); // the copy showing the other side
  std::vector<std::uint8_t> mixed(copies ? 0 : nv, 0);
  TriangleSides sides(in, scene);
  layout.back.assign(nv, 0);
  for (std::size_t t = 0; t < in.triangle_count(); ++t) {
    const std::uint8_t side = sides(t);
    for (std::size_t corner = 3 * t; corner < 3 * t + 3; ++corner) {
      const std::uint32_t v = layout.triangles[corner];
      if (state[v] == 2) state[v] = side;
      if (state[v] == side) continue;
      if (!copies) {
        mixed[v] = 1;
        continue;
      }
      if (other[v] == kNone) other[v] = copy_vertex(layout, v, side);
      layout.triangles[corner] = other[v];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) layout.back[v] = state[v] == 1 ? 1 : 0;
  const std::size_t both = std::size_t(std::count(mixed.begin(), mixed.end(), std::uint8_t(1)));
  if (both)
    warnings.push_back(std::to_string(both) + " vertices are used by faces showing different sides: each has the "
                       "colour of the side its first face shows (bake_mesh splits them)");
}

// Without a viewer: every face twice, the front copy as given and the back
// copy with reversed winding on vertices that show the back, so that a viewer
// culling back faces shows the side facing it from any direction.
void duplicate_sides(Layout& layout) {
  const std::size_t nv = layout.vertex_count, corners = layout.triangles.size();
  layout.back.assign(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) copy_vertex(layout, v, 1);
  resize_huge(layout.triangles, 2 * corners);
  for (std::size_t c = 0; c < corners; c += 3) {
    layout.triangles[corners + c] = layout.triangles[c] + std::uint32_t(nv);
    layout.triangles[corners + c + 1] = layout.triangles[c + 2] + std::uint32_t(nv);
    layout.triangles[corners + c + 2] = layout.triangles[c + 1] + std::uint32_t(nv);
  }
  layout.faces_per_side = true;
}

// Why the scene has no viewer, for the warnings: a modelview other than the
// identity without one is the light rig's framing camera (scene_for_bake),
// which places the lights only.
std::string no_viewer(const Scene& scene) {
  if (scene.modelview == glm::mat4(1.0f)) return "two_side without a viewer (no \"camera\" or \"modelview\" in the scene)";
  return "two_side without a viewer (the modelview, --lights auto's framing camera, places the lights but is no "
         "viewer; --camera, or a \"camera\" or \"modelview\" in the scene, is one)";
}

// Without a viewer and without copies: every vertex shows the front.
void front_sides(const Scene& scene, Layout& layout, Warnings& warnings) {
  layout.back.assign(layout.vertex_count, 0);
  warnings.push_back(no_viewer(scene) + ": the colours are the front sides' (bake_mesh writes every face twice, "
                     "once per side); give the scene a viewer to choose each face's side");
}

}  // namespace

void choose_sides(const BakeInput& in, const Scene& scene, bool side_copies, Layout& layout, Warnings& warnings) {
  if (!scene.light_model.two_side) return;
  make_explicit(in, layout);
  if (scene.viewer) {
    split_sides(in, scene, side_copies, layout, warnings);
  } else if (!side_copies) {
    front_sides(scene, layout, warnings);
  } else {
    duplicate_sides(layout);
    warnings.push_back(
        no_viewer(scene) + ": every face is written twice, the front and the back with opposite winding and their "
        "own colours, so that a viewer culling back faces shows the side that faces it; glTF marks the copies "
        "single-sided, but PLY and OBJ cannot: viewers that draw back faces (Blender's viewport, MeshLab) draw "
        "both copies in one place, so either may show from either side (they z-fight), until back-face culling "
        "is on (Blender: Viewport Shading, Backface Culling)");
  }
  layout.vertex_count = layout.source.size();
  for (std::size_t v = 0; v < layout.vertex_count; ++v)
    if (layout.back[v])
      for (int k = 0; k < 3; ++k) layout.normals[3 * v + k] = -layout.normals[3 * v + k];
}

}  // namespace litbake::detail

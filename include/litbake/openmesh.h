// litbake/openmesh.h: OpenMesh meshes baked in place (target
// litbake::openmesh, built when OpenMesh is found; docs/library.md,
// "OpenMesh"). OpenMesh's .om files are read and written by the core itself
// (load_mesh, write_mesh: formats.h), without OpenMesh.
//
// bake_openmesh lights an OpenMesh::TriMesh_ArrayKernelT<> or
// PolyMesh_ArrayKernelT<> (any traits) where it is and writes the colours into
// the mesh: smooth shading into its vertex colours, flat shading into its face
// colours. It reads the mesh's points where they lie (the array kernel keeps
// them contiguous: with Vec3f points nothing is copied), takes its vertex or
// face normals where it has them, and triangulates polygons the way every
// litbake reader does (a k-gon gives k - 2 triangles by ear clipping). The
// lighting is bake_mesh's: for the same positions, triangles and normals the
// vertex colours are bit-for-bit those bake_mesh gives the mesh's vertices
// (smooth; with two-sided lighting see bake_polygons).
//
// Flat shading: the colour of a face is the mean of the lit colours at its
// corners, each corner lit at its own position with the face's normal (and
// its own shadow and AO rays; a vertex the face repeats is one point, lit
// once); with directional lights and an infinite viewer the corners agree,
// and the face colour is that colour exactly. For a triangle the corners are
// bake_mesh's flat output vertices.
#pragma once

#include <litbake/bake.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>
#include <litbake/status.h>

#include <OpenMesh/Core/Geometry/VectorT.hh>

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// A polygon mesh on borrowed arrays: what bake_openmesh hands over from an
// OpenMesh mesh, usable directly for any polygon arrays. Nothing is copied or
// kept; the arrays must stay valid during the call.
struct PolygonArrays {
  const float* positions = nullptr;              // 3 * vertex_count
  std::size_t vertex_count = 0;
  const std::uint32_t* face_vertices = nullptr;  // each face's vertex indices in order (counter-clockwise = front)
  const std::uint32_t* face_starts = nullptr;    // face_count + 1: face f is face_vertices[face_starts[f] .. face_starts[f + 1])
  std::size_t face_count = 0;
  const float* vertex_normals = nullptr;         // null, or 3 * vertex_count (smooth shading's normals)
  const float* face_normals = nullptr;           // null, or 3 * face_count (flat shading's normals)
  const float* vertex_colors = nullptr;          // null, or 4 * vertex_count RGBA in [0, 1] (GL_COLOR_MATERIAL)
};

struct PolygonBake {
  std::vector<float> colors;  // RGBA: 4 per vertex (smooth) or 4 per face (flat)
  std::vector<float> ao;      // with BakeOptions::write_ao and AO rays: 1 per vertex or per face (the corners' mean)
  BakeReport report;          // counts and stages as bake_mesh's, where they apply
};

// Lights the polygon mesh `mesh` as bake_mesh lights a loaded one: it runs
// bake_mesh's engine (src/bake/engine.h) on the triangulated polygons, so the
// options are checked by validate (options.h), the scene is scene_for_bake's
// (camera, lights, up, the scene's rig) and BakeOptions::progress hears of
// the rays. Uses BakeOptions' shading (smooth or flat; crease splits
// vertices, which per vertex and per face colours cannot hold, and is
// refused), normals, clamp, threads, kernel, rays and the AO options;
// `write`, `file_materials` and `force` do not apply, and
// ColorFit::least_squares, measure_error and max_error are refused.
// Two-sided lighting: with a viewer (Scene::viewer) a face shows the side its
// first triangle's screen winding selects, and a vertex (smooth) the side of
// the first triangle that uses it: bake_mesh's colour for that vertex, where
// bake_mesh would also add a copy for the other side (a warning counts such
// vertices). Without a viewer every receiver shows the front, bake_mesh's
// first copy of each face (with a warning). Normals: `automatic` and `file` take vertex_normals (smooth) or
// face_normals (flat) where given (normals that are NaN, infinite or zero are
// replaced by computed ones, as bake_mesh does), else they are computed:
// smooth by angle weighting (uniform, area, angle, max choose it), flat as
// the unit sum of the face's triangles' cross products (a triangle's own
// normal, exactly compute_face_normals').
Status bake_polygons(const PolygonArrays& mesh, const Scene& scene, const BakeOptions& options, PolygonBake& out);

// How bake_openmesh takes normals beyond BakeOptions::normals.
struct OpenMeshOptions {
  // Light with OpenMesh's own normals: request vertex and face normals where
  // the mesh has none, call mesh.update_normals(), and use them as the mesh's
  // normals (as NormalSource::file). The mesh keeps them.
  bool update_normals = false;
};

#pragma GCC visibility pop

namespace openmesh_detail {

// What had to be converted or gathered for bake_polygons (the rest is
// borrowed from the mesh).
struct Arrays {
  std::vector<float> positions, vertex_normals, face_normals, vertex_colors;
  std::vector<std::uint32_t> face_vertices, face_starts;
  std::vector<int> faces;  // the face handle index of each face handed over
};

// A 3-float vector type whose array the kernels can read as it is.
template <class V>
inline constexpr bool is_float3 = std::is_same_v<V, OpenMesh::Vec3f>;

// Borrowed where the element type is Vec3f, converted to floats otherwise.
template <class V>
const float* float3_array(const V* data, std::size_t n, std::vector<float>& copy) {
  if constexpr (is_float3<V>) {
    static_assert(sizeof(V) == 3 * sizeof(float), "Vec3f holds its 3 floats and nothing else");
    return reinterpret_cast<const float*>(data);
  } else {
    copy.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) copy[3 * i + k] = float(data[i][k]);
    return copy.data();
  }
}

// An OpenMesh colour (3 or 4 channels, unsigned char or floating point) as
// RGBA floats: 8-bit channels as the readers read them (unorm8_to_float,
// mesh.h).
template <class C>
void color_to_rgba(const C& c, float* rgba) {
  using S = typename C::value_type;
  static_assert(C::size() == 3 || C::size() == 4, "colours have 3 or 4 channels");
  static_assert(std::is_same_v<S, unsigned char> || std::is_floating_point_v<S>,
                "colour channels are unsigned char or floating point");
  for (std::size_t k = 0; k < C::size(); ++k) {
    if constexpr (std::is_same_v<S, unsigned char>) rgba[k] = unorm8_to_float(c[k]);
    else rgba[k] = float(c[k]);
  }
  if constexpr (C::size() == 3) rgba[3] = 1.0f;
}

// RGBA floats as an OpenMesh colour: 8-bit channels quantized as every 8-bit
// writer does (quantize_unorm8, lighting.h), floating-point ones as they are;
// a 3-channel colour drops alpha.
template <class C>
C rgba_to_color(const float* rgba) {
  using S = typename C::value_type;
  C c;
  for (std::size_t k = 0; k < C::size(); ++k) {
    if constexpr (std::is_same_v<S, unsigned char>) c[k] = quantize_unorm8(rgba[k]);
    else c[k] = S(rgba[k]);
  }
  return c;
}

// The arrays bake_polygons reads, from `mesh` (deleted faces left out).
template <class MeshT>
PolygonArrays arrays_of(const MeshT& mesh, bool with_colors, Arrays& a) {
  PolygonArrays in;
  in.vertex_count = mesh.n_vertices();
  in.positions = float3_array(mesh.points(), in.vertex_count, a.positions);
  a.face_starts.reserve(mesh.n_faces() + 1);
  a.face_starts.push_back(0);
  a.faces.reserve(mesh.n_faces());
  for (const auto fh : mesh.faces()) {
    for (const auto vh : mesh.fv_range(fh)) a.face_vertices.push_back(std::uint32_t(vh.idx()));
    a.face_starts.push_back(std::uint32_t(a.face_vertices.size()));
    a.faces.push_back(fh.idx());
  }
  in.face_vertices = a.face_vertices.data();
  in.face_starts = a.face_starts.data();
  in.face_count = a.faces.size();
  if (mesh.has_vertex_normals()) in.vertex_normals = float3_array(mesh.vertex_normals(), in.vertex_count, a.vertex_normals);
  if (mesh.has_face_normals()) {
    const auto* normals = mesh.property(mesh.face_normals_pph()).data();  // one per face, deleted ones too
    if (in.face_count == mesh.n_faces()) {
      in.face_normals = float3_array(normals, in.face_count, a.face_normals);
    } else {  // some faces are deleted: gather the others' normals
      a.face_normals.resize(3 * in.face_count);
      for (std::size_t f = 0; f < in.face_count; ++f)
        for (int k = 0; k < 3; ++k) a.face_normals[3 * f + k] = float(normals[a.faces[f]][k]);
      in.face_normals = a.face_normals.data();
    }
  }
  if (with_colors && mesh.has_vertex_colors()) {
    a.vertex_colors.resize(4 * in.vertex_count);
    const auto* colors = mesh.vertex_colors();
    for (std::size_t v = 0; v < in.vertex_count; ++v) color_to_rgba(colors[v], &a.vertex_colors[4 * v]);
    in.vertex_colors = a.vertex_colors.data();
  }
  return in;
}

}  // namespace openmesh_detail

// Bakes `mesh` in place (see the top of this file): with Shading::smooth the
// lit colours go to the vertex colours, with Shading::flat to the face
// colours, the property requested first where the mesh has none. `report`
// gets bake_polygons' counts, stages and warnings. On failure the mesh's
// colours are unchanged (normals from options.update_normals stay).
template <class MeshT>
Status bake_openmesh(MeshT& mesh, const Scene& scene, const BakeOptions& options, BakeReport& report,
                     const OpenMeshOptions& om = {}) {
  BakeOptions opt = options;
  if (om.update_normals) {
    if (!mesh.has_vertex_normals()) mesh.request_vertex_normals();
    if (!mesh.has_face_normals()) mesh.request_face_normals();
    mesh.update_normals();
    opt.normals = NormalSource::file;
  }
  openmesh_detail::Arrays arrays;
  const PolygonArrays in = openmesh_detail::arrays_of(mesh, scene.color_material != ColorMaterial::none, arrays);
  PolygonBake out;
  const Status s = bake_polygons(in, scene, opt, out);
  report = std::move(out.report);
  if (!s) return s;
  using Color = typename MeshT::Color;
  if (opt.shading == Shading::flat) {
    if (!mesh.has_face_colors()) mesh.request_face_colors();
    for (std::size_t f = 0; f < arrays.faces.size(); ++f)
      mesh.set_color(mesh.face_handle(unsigned(arrays.faces[f])),
                     openmesh_detail::rgba_to_color<Color>(&out.colors[4 * f]));
  } else {
    if (!mesh.has_vertex_colors()) mesh.request_vertex_colors();
    for (std::size_t v = 0; v < in.vertex_count; ++v)
      mesh.set_color(mesh.vertex_handle(unsigned(v)), openmesh_detail::rgba_to_color<Color>(&out.colors[4 * v]));
  }
  return Status::success();
}

}  // namespace litbake

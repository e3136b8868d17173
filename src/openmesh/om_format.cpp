// openmesh/om_format.cpp: OpenMesh's .om format through OpenMesh's IO
// (load_om, write_om), and load_mesh / write_mesh / bake_file with .om as one
// more format (litbake/openmesh.h).
#include <litbake/openmesh.h>

#include <litbake/export.h>
#include <litbake/lighting.h>
#include <litbake/normals.h>

#include "bake/bake_file.h"
#include "base/path_ext.h"
#include "base/file_data.h"
#include "io/load_shared.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace litbake {
namespace {

// Default traits: Vec3f points and normals, Vec3uc colours (what .om stores).
using OmPoly = OpenMesh::PolyMesh_ArrayKernelT<>;
using OmTri = OpenMesh::TriMesh_ArrayKernelT<>;

// OpenMesh reports to its global streams (omerr, omlog, omout); the library
// never prints, so they are off while OpenMesh's IO runs here. The streams are
// process-wide: the first of overlapping calls turns them off and the last
// one restores what it found.
class QuietOpenMesh {
 public:
  QuietOpenMesh() {
    std::lock_guard<std::mutex> lock(mutex());
    if (depth()++ > 0) return;
    saved() = {::omerr().is_enabled(), ::omlog().is_enabled(), ::omout().is_enabled()};
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~QuietOpenMesh() {
    std::lock_guard<std::mutex> lock(mutex());
    if (--depth() > 0) return;
    if (saved()[0]) ::omerr().enable();
    if (saved()[1]) ::omlog().enable();
    if (saved()[2]) ::omout().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& depth() {
    static int d = 0;
    return d;
  }
  static std::array<bool, 3>& saved() {
    static std::array<bool, 3> s{};
    return s;
  }
};

// True if OpenMesh's add_face would take the triangle (a, b, c) as it is: its
// vertices distinct, each with a free boundary gap, each edge new or still a
// boundary, and, where two of its edges exist but do not follow each other,
// another gap to move the fan between them to (OpenMesh's "patch re-linking").
// add_face reports its refusals to omerr; asking first keeps every triangle.
bool can_add_triangle(const OmTri& m, const OmTri::VertexHandle (&v)[3]) {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return false;
  OmTri::HalfedgeHandle he[3];
  for (int i = 0; i < 3; ++i) {
    if (!m.is_boundary(v[i])) return false;
    he[i] = m.find_halfedge(v[i], v[(i + 1) % 3]);
    if (he[i].is_valid() && !m.is_boundary(he[i])) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const OmTri::HalfedgeHandle inner_prev = he[i], inner_next = he[(i + 1) % 3];
    if (!inner_prev.is_valid() || !inner_next.is_valid() || m.next_halfedge_handle(inner_prev) == inner_next) continue;
    // Walk around the shared vertex from outside inner_next to the next
    // boundary half-edge other than inner_prev: the gap the fan would move to.
    OmTri::HalfedgeHandle boundary_prev = m.opposite_halfedge_handle(inner_next);
    std::size_t steps = 0;
    do {
      boundary_prev = m.opposite_halfedge_handle(m.next_halfedge_handle(boundary_prev));
      if (++steps > m.n_halfedges()) return false;
    } while (!m.is_boundary(boundary_prev) || boundary_prev == inner_prev);
    if (m.next_halfedge_handle(boundary_prev) == inner_next) return false;
  }
  return true;
}

// The 16 bytes OpenMesh writes first: "OM", the mesh kind ('T' triangles,
// 'Q' quads, 'P' polygons), the format version, then the vertex, face and
// edge counts as 32-bit little-endian integers.
struct OmHeader {
  std::uint32_t vertices = 0, faces = 0;
};

Status read_om_header(std::string_view bytes, const LoadLimits& limits, OmHeader& h) {
  if (bytes.substr(0, 2) != "OM") return Status::error("not an OpenMesh .om file (no \"OM\" header)");
  if (bytes.size() < 16) return Status::error("truncated .om file: the header is cut short");
  if (bytes[2] != 'T' && bytes[2] != 'Q' && bytes[2] != 'P')
    return Status::error("not an OpenMesh .om file (unknown mesh kind)");
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | std::uint8_t(bytes[at + std::size_t(k)]);
    return v;
  };
  h.vertices = u32(4);
  h.faces = u32(8);
  // Every vertex takes at least its three float coordinates, every face at
  // least a byte: a header may not claim more than the file can hold.
  if (12.0 * h.vertices + double(h.faces) > double(bytes.size()))
    return Status::error("the .om header claims " + std::to_string(h.vertices) + " vertices and " +
                         std::to_string(h.faces) + " faces, more than the file's " + std::to_string(bytes.size()) +
                         " bytes can hold");
  if (h.vertices > limits.max_vertices || h.faces > limits.max_faces)
    return Status::error("the .om header claims more vertices or faces than the load limits allow");
  return Status::success();
}

}  // namespace

bool is_om_path(const std::string& path) { return detail::lower_extension(path) == ".om"; }

Status load_om(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return detail::guarded_read("OM", out, [&]() -> Status {
    detail::FileData file;
    if (Status s = file.open(path); !s) return s;
    // OpenMesh's stream reader takes a stream without the "OM" magic, or cut
    // short, for a smaller mesh: the header is checked here, and the counts
    // read against it below.
    OmHeader header;
    if (Status s = read_om_header(file.view(), limits, header); !s) return s;
    std::istringstream in{std::string(file.view())};
    OmPoly om;
    om.request_vertex_normals();
    om.request_vertex_colors();
    OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
    bool read = false;
    {
      QuietOpenMesh quiet;
      read = OpenMesh::IO::read_mesh(om, in, ".om", opt);
    }
    if (!read) return Status::error("not a readable OpenMesh .om file");
    if (om.n_vertices() < header.vertices || om.n_faces() < header.faces)
      return Status::error("truncated .om file: " + std::to_string(om.n_vertices()) + " of " +
                           std::to_string(header.vertices) + " vertices and " + std::to_string(om.n_faces()) + " of " +
                           std::to_string(header.faces) + " faces read");

    const std::size_t nv = om.n_vertices();
    out.counts.file_vertices = nv;
    out.counts.file_faces = om.n_faces();
    out.positions.resize(3 * nv);
    for (std::size_t v = 0; v < nv; ++v)
      for (int k = 0; k < 3; ++k) out.positions[3 * v + k] = om.points()[v][k];
    if (opt.check(OpenMesh::IO::Options::VertexNormal)) {
      out.normals.resize(3 * nv);
      for (std::size_t v = 0; v < nv; ++v) {
        for (int k = 0; k < 3; ++k) out.normals[3 * v + k] = om.vertex_normals()[v][k];
        if (!usable_normal(&out.normals[3 * v])) ++out.counts.invalid_normals;
      }
    }
    if (opt.check(OpenMesh::IO::Options::VertexColor)) {
      out.colors.resize(4 * nv);
      for (std::size_t v = 0; v < nv; ++v) openmesh_detail::color_to_rgba(om.vertex_colors()[v], &out.colors[4 * v]);
    }
    std::vector<std::uint32_t> face;
    std::uint32_t record = 0;
    for (const auto fh : om.faces()) {
      face.clear();
      for (const auto vh : om.fv_range(fh)) face.push_back(std::uint32_t(vh.idx()));
      detail::add_face(out, face.data(), face.size(), record++);
    }
    if (out.triangles.empty() && nv > 0) warnings.push_back("the file has vertices but no faces");
    if (Status s = validate_mesh(out); !s) {
      out = Mesh{};
      return s;
    }
    return Status::success();
  });
}

Status write_om(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  if (options.colors == ColorType::float32)
    return Status::error("the .om format keeps 8-bit colours only: float colours need .ply or .gltf");
  const std::size_t nv = mesh.vertex_count();
  if (mesh.positions.size() != 3 * nv || mesh.colors.size() != 4 * nv)
    return Status::error("internal: colour array does not match the vertices");
  const bool normals = options.normals && !mesh.normals.empty();
  if (normals && mesh.normals.size() != 3 * nv) return Status::error("internal: normal array mismatch");
  for (std::uint32_t i : mesh.triangles)
    if (i >= nv) return Status::error("internal: triangle index out of range");

  OmTri om;
  om.request_vertex_colors();
  if (normals) om.request_vertex_normals();
  om.reserve(nv, 3 * mesh.triangle_count(), mesh.triangle_count());
  // A vertex as OpenMesh keeps it; `copy_of` adds another vertex like `v`.
  const auto add_vertex = [&](std::size_t v) {
    const OmTri::VertexHandle h = om.add_vertex(OmTri::Point(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                                                              mesh.positions[3 * v + 2]));
    om.set_color(h, openmesh_detail::rgba_to_color<OmTri::Color>(&mesh.colors[4 * v]));
    if (normals) om.set_normal(h, OmTri::Normal(mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]));
    return h;
  };
  for (std::size_t v = 0; v < nv; ++v) add_vertex(v);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* c = &mesh.triangles[3 * t];
    OmTri::VertexHandle v[3] = {om.vertex_handle(c[0]), om.vertex_handle(c[1]), om.vertex_handle(c[2])};
    if (!can_add_triangle(om, v))
      for (int k = 0; k < 3; ++k) v[k] = add_vertex(c[k]);  // its own copies: always a valid face
    om.add_face(v[0], v[1], v[2]);
  }

  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexColor;
  if (normals) opt += OpenMesh::IO::Options::VertexNormal;
  std::ostringstream bytes;
  bool written = false;
  {
    QuietOpenMesh quiet;
    written = OpenMesh::IO::write_mesh(om, bytes, ".om", opt);
  }
  if (!written) return Status::error("OpenMesh could not write the mesh as .om");
  return write_text_file(path, bytes.str());
}

Status load_mesh_any(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return is_om_path(path) ? load_om(path, out, warnings, limits) : load_mesh(path, out, warnings, limits);
}

Status write_mesh_any(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  return is_om_path(path) ? write_om(path, mesh, options) : write_mesh(path, mesh, options);
}

Status bake_file_any(const std::string& input, const std::string& output, const Scene& scene,
                     const BakeOptions& opt, BakeReport& report, std::string& failed_path) {
  if (!is_om_path(input) && !is_om_path(output)) return bake_file(input, output, scene, opt, report, failed_path);
  failed_path = output;
  OutputFormat fmt;
  if (!is_om_path(output) && !output_format_from_path(output, fmt))
    return Status::error("unknown output format (expected .ply, .obj, .gltf, .glb or .om)");
  const detail::MeshReader read = [](const std::string& path, Mesh& out, Warnings& warnings) {
    return load_mesh_any(path, out, warnings);
  };
  return detail::bake_file_with(input, output, scene, opt, read, write_mesh_any, report, failed_path);
}

}  // namespace litbake

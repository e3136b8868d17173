// io/om_write.cpp: the writer of OpenMesh's binary .om format (io/om_format.h
// describes it) for baked meshes, written by hand (docs/hand-written.md) so
// that the core needs no OpenMesh. It writes the bytes OpenMesh 9's OMWriter
// writes for an OpenMesh::TriMesh_ArrayKernelT<> built from the mesh: the
// vertices in order, each triangle added with add_face in order, 8-bit RGB
// vertex colours and, where asked, vertex normals.
//
// Version 2.2 files hold OpenMesh's half-edge topology, so the writer builds
// the half-edge structure as OpenMesh builds it: HalfEdges below transcribes
// PolyConnectivity::add_face of OpenMesh 9 (PolyConnectivity.cc in
// OpenMesh's sources) for triangles, with the ArrayKernel's element order
// (edge e holds half-edges 2e and 2e + 1) and its stored previous half-edges.
// A triangle OpenMesh's add_face would refuse, or link wrongly, gets copies
// of its three vertices (appended after the others, in order), so every
// triangle is written and OpenMesh reads every file back.
//
// OMWriter stores the topology integers in needed_bits(4 * edges) bits
// (8, 16 or 32), which can be too few for a vertex index when the mesh has
// many vertices no triangle uses; the writer then takes the next size that
// holds every index (where OpenMesh 9 would write wrapped indices).
#include <litbake/export.h>
#include <litbake/formats.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "io/om_format.h"
#include "io/write_shared.h"

#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace litbake::detail {
namespace {

// OpenMesh's connectivity of a triangle mesh: per half-edge its next (and
// previous) half-edge, its to-vertex and its face; per vertex an outgoing
// half-edge; per face one of its half-edges. -1: none.
class HalfEdges {
 public:
  std::vector<int> next, prev, to, face;  // per half-edge
  std::vector<int> vertex_halfedge;       // per vertex
  std::vector<int> face_halfedge;         // per face

  int add_vertex() {
    vertex_halfedge.push_back(-1);
    return int(vertex_halfedge.size() - 1);
  }
  std::size_t edges() const { return to.size() / 2; }

  bool can_add(const int (&v)[3]) const;
  void add_face(const int (&v)[3]);

 private:
  static int opposite(int h) { return h ^ 1; }
  bool boundary(int h) const { return face[std::size_t(h)] < 0; }
  bool boundary_vertex(int v) const {
    const int h = vertex_halfedge[std::size_t(v)];
    return h < 0 || boundary(h);
  }
  // OpenMesh's vertex-outgoing-half-edge circulator (clockwise: the next of
  // the opposite), from the vertex's half-edge; calls f(h) until it is true.
  template <class F>
  int find_outgoing(int v, F f) const {
    const int start = vertex_halfedge[std::size_t(v)];
    for (int h = start, laps = 0; h >= 0 && (h != start || laps == 0);) {
      if (f(h)) return h;
      h = next[std::size_t(opposite(h))];
      if (h == start) ++laps;
    }
    return -1;
  }
  int find_halfedge(int from, int to_vertex) const {
    return find_outgoing(from, [&](int h) { return to[std::size_t(h)] == to_vertex; });
  }
  void set_next(int h, int n) {
    next[std::size_t(h)] = n;
    prev[std::size_t(n)] = h;
  }
  int new_edge(int from, int to_vertex) {
    for (int v : {to_vertex, from}) {
      next.push_back(-1);
      prev.push_back(-1);
      to.push_back(v);
      face.push_back(-1);
    }
    return int(to.size() - 2);
  }
  void setup_corner(const int (&v)[3], const int (&he)[3], const bool (&is_new)[3], int i, int fh, bool (&adjust)[3]);

  std::vector<std::pair<int, int>> links_;  // OpenMesh's next_cache: add_face's links, applied in order at its end
};

// OpenMesh's add_face accepts the triangle when its vertices and existing
// edges are on the boundary and, where two of its edges exist without
// following each other, the walk around their shared vertex finds another
// gap to move the fan between them to; a gap whose next half-edge is the
// triangle's own edge would link two half-edges to one, so it is refused
// too, as are repeated vertices.
bool HalfEdges::can_add(const int (&v)[3]) const {
  if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) return false;
  int he[3];
  for (int i = 0; i < 3; ++i) {
    if (!boundary_vertex(v[i])) return false;
    he[i] = find_halfedge(v[i], v[(i + 1) % 3]);
    if (he[i] >= 0 && !boundary(he[i])) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int inner_prev = he[i], inner_next = he[(i + 1) % 3];
    if (inner_prev < 0 || inner_next < 0 || next[std::size_t(inner_prev)] == inner_next) continue;
    int boundary_prev = opposite(inner_next);
    std::size_t steps = 0;
    do {
      const int n = next[std::size_t(boundary_prev)];
      if (n < 0 || ++steps > to.size()) return false;
      boundary_prev = opposite(n);
    } while (!boundary(boundary_prev));
    if (boundary_prev == inner_prev || next[std::size_t(boundary_prev)] == inner_next) return false;
  }
  return true;
}

// PolyConnectivity::add_face's "setup halfedges" step for corner i + 1 (the
// vertex between edge i and edge i + 1): the outer links it queues, the
// vertex's half-edge, the face of edge i.
void HalfEdges::setup_corner(const int (&v)[3], const int (&he)[3], const bool (&is_new)[3], int i, int fh,
                             bool (&adjust)[3]) {
  const int ii = (i + 1) % 3, vh = v[ii];
  const int inner_prev = he[i], inner_next = he[ii];
  const int id = (is_new[i] ? 1 : 0) | (is_new[ii] ? 2 : 0);
  if (id) {
    const int outer_prev = opposite(inner_next), outer_next = opposite(inner_prev);
    int& vertex_he = vertex_halfedge[std::size_t(vh)];
    if (id == 1) {  // prev is new, next is old
      links_.push_back({prev[std::size_t(inner_next)], outer_next});
      vertex_he = outer_next;
    } else if (id == 2) {  // next is new, prev is old
      const int boundary_next = next[std::size_t(inner_prev)];
      links_.push_back({outer_prev, boundary_next});
      vertex_he = boundary_next;
    } else if (vertex_he < 0) {  // both are new, the vertex is isolated
      vertex_he = outer_next;
      links_.push_back({outer_prev, outer_next});
    } else {  // both are new
      const int boundary_next = vertex_he, boundary_prev = prev[std::size_t(boundary_next)];
      links_.push_back({boundary_prev, outer_next});
      links_.push_back({outer_prev, boundary_next});
    }
    links_.push_back({inner_prev, inner_next});
  } else {
    adjust[ii] = vertex_halfedge[std::size_t(vh)] == inner_next;
  }
  face[std::size_t(he[i])] = fh;
}

// PolyConnectivity::add_face for a triangle that can_add accepts.
void HalfEdges::add_face(const int (&v)[3]) {
  int he[3];
  bool is_new[3], adjust[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    he[i] = find_halfedge(v[i], v[(i + 1) % 3]);
    is_new[i] = he[i] < 0;
  }
  links_.clear();
  for (int i = 0; i < 3; ++i) {  // re-link patches
    const int ii = (i + 1) % 3;
    if (is_new[i] || is_new[ii]) continue;
    const int inner_prev = he[i], inner_next = he[ii];
    if (next[std::size_t(inner_prev)] == inner_next) continue;
    int boundary_prev = opposite(inner_next);
    do boundary_prev = opposite(next[std::size_t(boundary_prev)]);
    while (!boundary(boundary_prev));
    const int boundary_next = next[std::size_t(boundary_prev)];
    links_.push_back({boundary_prev, next[std::size_t(inner_prev)]});
    links_.push_back({prev[std::size_t(inner_next)], boundary_next});
    links_.push_back({inner_prev, inner_next});
  }
  for (int i = 0; i < 3; ++i)
    if (is_new[i]) he[i] = new_edge(v[i], v[(i + 1) % 3]);
  const int fh = int(face_halfedge.size());
  face_halfedge.push_back(he[2]);
  for (int i = 0; i < 3; ++i) setup_corner(v, he, is_new, i, fh, adjust);
  for (const auto& [h, n] : links_) set_next(h, n);
  for (int i = 0; i < 3; ++i)  // adjust_outgoing_halfedge: the first boundary half-edge
    if (adjust[i]) {
      const int b = find_outgoing(v[i], [&](int h) { return boundary(h); });
      if (b >= 0) vertex_halfedge[std::size_t(v[i])] = b;
    }
}

// The structure of `mesh`, and which input vertex each written vertex is.
void build(const BakedMesh& mesh, HalfEdges& m, std::vector<std::uint32_t>& source) {
  const std::size_t nv = mesh.vertex_count();
  source.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    source[v] = std::uint32_t(v);
    m.add_vertex();
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* c = &mesh.triangles[3 * t];
    int v[3] = {int(c[0]), int(c[1]), int(c[2])};
    if (!m.can_add(v))
      for (int k = 0; k < 3; ++k) {  // its own copies: always a valid face
        v[k] = m.add_vertex();
        source.push_back(c[k]);
      }
    m.add_face(v);
  }
}

// OMFormat::needed_bits(4 * edges), widened until every stored vertex index fits.
unsigned integer_size(const HalfEdges& m) {
  const std::uint64_t n = 4 * std::uint64_t(m.edges());
  unsigned bits = n <= 0x100 ? 0 : n <= 0x10000 ? 1 : 2;
  std::int64_t largest = 0;
  for (int v : m.to) largest = std::max<std::int64_t>(largest, v);
  while (bits < 2 && largest >= (std::int64_t(1) << (8 * om::integer_bytes(bits) - 1))) ++bits;
  return bits;
}

void put_le(Out& o, std::uint64_t v, unsigned bytes) {
  unsigned char b[8];
  for (unsigned k = 0; k < bytes; ++k) b[k] = std::uint8_t(v >> (8 * k));
  o.bytes(b, bytes);
}

void put_chunk(Out& o, unsigned entity, unsigned type, bool is_signed, bool is_float, unsigned dim, unsigned bits) {
  om::ChunkHeader h;
  h.entity = entity;
  h.type = type;
  h.is_signed = is_signed;
  h.is_float = is_float;
  h.dim = dim;
  h.bits = bits;
  put_le(o, om::encode(h), 2);
}

void put_floats(Out& o, const std::vector<float>& values, const std::vector<std::uint32_t>& source) {
  for (std::uint32_t v : source)
    for (int k = 0; k < 3; ++k) {
      const float x = finite_value(values[3 * std::size_t(v) + std::size_t(k)]);
      std::uint32_t u;
      std::memcpy(&u, &x, 4);
      put_le(o, u, 4);
    }
}

// The chunks in OMWriter::write_binary's order: positions, normals, colours,
// half-edge, vertex and face topology, the end marker.
void put_mesh(Out& o, const BakedMesh& mesh, bool normals, const HalfEdges& m, const std::vector<std::uint32_t>& source) {
  const std::size_t nv = source.size(), nf = m.face_halfedge.size(), ne = m.edges();
  o.bytes("OMT", 3);
  put_le(o, om::kVersion, 1);
  for (std::size_t n : {nv, nf, ne}) put_le(o, n, 4);
  if (nv > 0) {
    put_chunk(o, om::vertex, om::pos, true, true, 2, 0);
    put_floats(o, mesh.positions, source);
    if (normals) {
      put_chunk(o, om::vertex, om::normal, true, true, 2, 0);
      put_floats(o, mesh.normals, source);
    }
    put_chunk(o, om::vertex, om::color, false, false, 2, 0);
    for (std::uint32_t v : source)
      for (int k = 0; k < 3; ++k) put_le(o, quantize_unorm8(mesh.colors[4 * std::size_t(v) + std::size_t(k)]), 1);
  }
  const unsigned bits = integer_size(m), bytes = om::integer_bytes(bits);
  const auto put_int = [&](int x) { put_le(o, std::uint64_t(std::int64_t(x)), bytes); };
  if (ne > 0) {
    put_chunk(o, om::halfedge, om::topology, true, true, 2, bits);
    for (std::size_t h = 0; h < 2 * ne; ++h) {
      put_int(m.next[h]);
      put_int(m.to[h]);
      put_int(m.face[h]);
    }
  }
  if (nv > 0) {
    put_chunk(o, om::vertex, om::topology, true, true, 0, bits);
    for (int h : m.vertex_halfedge) put_int(h);
  }
  put_chunk(o, om::face, om::topology, true, true, 0, bits);
  for (int h : m.face_halfedge) put_int(h);
  put_le(o, om::sentinel << 2, 2);
}

}  // namespace

Status write_om(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  if (options.colors == ColorType::float32)
    return Status::error("the .om format keeps 8-bit colours only: float colours need " +
                         format_list([](const FormatInfo& f) { return f.write && f.carries.float_colors; },
                                     FormatWord::extension));
  if (Status s = check_baked_arrays(mesh); !s) return s;
  const std::size_t nv = mesh.vertex_count();
  for (std::uint32_t i : mesh.triangles)
    if (i >= nv) return Status::error("internal: triangle index out of range");
  // OpenMesh's handles are ints: every vertex (copies included) and half-edge.
  if (nv + 3 * mesh.triangle_count() > std::size_t(INT_MAX) / 2)
    return Status::error("too many vertices and triangles for the .om format");
  HalfEdges m;
  std::vector<std::uint32_t> source;
  build(mesh, m, source);
  const bool normals = options.normals && !mesh.normals.empty();
  return write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    put_mesh(o, mesh, normals, m, source);
    return o.flush();
  });
}

}  // namespace litbake::detail

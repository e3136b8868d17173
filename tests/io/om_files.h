// tests/io/om_files.h: OpenMesh's .om files for the tests of litbake's .om
// reader and writer: OpenMesh (the tests' oracle, an independent reader and
// writer) reading a file and writing its meshes, and files built byte by byte
// after OpenMesh/Core/IO/OMFormat.hh.
#pragma once

#include <litbake/export.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstdint>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace litbake::test::om {

using Poly = OpenMesh::PolyMesh_ArrayKernelT<>;  // Vec3f points and normals, Vec3uc colours
using Tri = OpenMesh::TriMesh_ArrayKernelT<>;

// OpenMesh's messages off while an object lives: its streams (add_face's
// refusals) and std::clog (OMWriter prints "#bytes written" there).
struct Quiet {
  Quiet() : clog(std::clog.rdbuf(nullptr)) {
    ::omerr().disable();
    ::omlog().disable();
    ::omout().disable();
  }
  ~Quiet() {
    ::omerr().enable();
    ::omlog().enable();
    ::omout().enable();
    std::clog.clear();
    std::clog.rdbuf(clog);
  }
  Quiet(const Quiet&) = delete;
  Quiet& operator=(const Quiet&) = delete;
  std::streambuf* clog;
};

// What OpenMesh's reader reads from an .om file, element by element.
struct Read {
  bool ok = false;
  std::vector<float> positions, normals;  // normals: empty where the file has none
  std::vector<std::uint8_t> colors;       // RGB; empty where the file has none
  std::vector<std::vector<std::uint32_t>> faces;  // each face's vertices, OpenMesh's face-vertex order
};

inline Read openmesh_read(const std::string& path) {
  Quiet quiet;
  Poly m;
  m.request_vertex_normals();
  m.request_vertex_colors();
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  Read r;
  r.ok = OpenMesh::IO::read_mesh(m, path, opt);
  if (!r.ok) return r;
  for (const auto v : m.vertices())
    for (int k = 0; k < 3; ++k) r.positions.push_back(m.point(v)[k]);
  if (opt.check(OpenMesh::IO::Options::VertexNormal))
    for (const auto v : m.vertices())
      for (int k = 0; k < 3; ++k) r.normals.push_back(m.normal(v)[k]);
  if (opt.check(OpenMesh::IO::Options::VertexColor))
    for (const auto v : m.vertices())
      for (int k = 0; k < 3; ++k) r.colors.push_back(m.color(v)[k]);
  for (const auto f : m.faces()) {
    std::vector<std::uint32_t> face;
    for (const auto v : m.fv_range(f)) face.push_back(std::uint32_t(v.idx()));
    r.faces.push_back(face);
  }
  return r;
}

// The bytes OpenMesh's writer writes for `m` with `opt`.
template <class M>
std::string openmesh_bytes(const M& m, OpenMesh::IO::Options opt) {
  Quiet quiet;
  std::ostringstream os;
  if (!OpenMesh::IO::write_mesh(m, os, ".om", opt)) return {};
  return os.str();
}

// The mesh litbake's .om writer is asked to write, built as an OpenMesh
// triangle mesh the plain way: the vertices in order, then each triangle
// with add_face; a triangle add_face refuses, or one that repeats a vertex,
// gets copies of its vertices (appended in order).
inline Tri openmesh_tri(const BakedMesh& b, bool normals) {
  Quiet quiet;
  Tri m;
  m.request_vertex_colors();
  if (normals) m.request_vertex_normals();
  const auto add = [&](std::size_t v) {
    const Tri::VertexHandle h = m.add_vertex(Tri::Point(b.positions[3 * v], b.positions[3 * v + 1], b.positions[3 * v + 2]));
    m.set_color(h, Tri::Color(quantize_unorm8(b.colors[4 * v]), quantize_unorm8(b.colors[4 * v + 1]),
                              quantize_unorm8(b.colors[4 * v + 2])));
    if (normals) m.set_normal(h, Tri::Normal(b.normals[3 * v], b.normals[3 * v + 1], b.normals[3 * v + 2]));
    return h;
  };
  for (std::size_t v = 0; v < b.vertex_count(); ++v) add(v);
  for (std::size_t t = 0; t < b.triangle_count(); ++t) {
    const std::uint32_t* c = &b.triangles[3 * t];
    const bool repeated = c[0] == c[1] || c[1] == c[2] || c[0] == c[2];
    if (repeated || !m.add_face(m.vertex_handle(c[0]), m.vertex_handle(c[1]), m.vertex_handle(c[2])).is_valid()) {
      const Tri::VertexHandle a = add(c[0]), b1 = add(c[1]), b2 = add(c[2]);  // in this order
      m.add_face(a, b1, b2);
    }
  }
  return m;
}

// An .om file byte by byte (OMFormat.hh: a 16-byte header, chunks, an end marker).
struct Bytes {
  std::string s;
  Bytes& u8(unsigned v) {
    s += char(v & 0xffu);
    return *this;
  }
  Bytes& u16(unsigned v) { return u8(v).u8(v >> 8); }
  Bytes& u32(std::uint32_t v) { return u16(v & 0xffffu).u16(v >> 16); }
  Bytes& f32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    return u32(u);
  }
  Bytes& f64(double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    return u32(std::uint32_t(u)).u32(std::uint32_t(u >> 32));
  }
  Bytes& text(const std::string& t) {
    s += t;
    return *this;
  }
  // "OM", the mesh kind, the version (major << 5 | minor) and the counts.
  Bytes& header(char kind, unsigned major, unsigned minor, std::uint32_t v, std::uint32_t f, std::uint32_t e) {
    return text(std::string("OM") + kind).u8(major << 5 | minor).u32(v).u32(f).u32(e);
  }
  // A chunk header (OMFormat.cc's packing: name bit 1, entity bits 2-4, type
  // 5-8, signed 9, float 10, dimension - 1 in 11-13, size 14-15).
  Bytes& chunk(unsigned entity, unsigned type, bool is_signed, bool is_float, unsigned dim, unsigned bits,
               bool name = false) {
    return u16(unsigned(name) << 1 | entity << 2 | type << 5 | unsigned(is_signed) << 9 | unsigned(is_float) << 10 |
               dim << 11 | bits << 14);
  }
  Bytes& end() { return chunk(7, 0, false, false, 0, 0); }
};

// One triangle (0, 1, 2) as OpenMesh 9 writes it, offsets in comments:
// edges 0-1, 1-2, 2-0 are half-edges 0/1, 2/3, 4/5; 0, 2, 4 are the face's,
// 1, 3, 5 the boundary loop.
inline std::string triangle_file() {
  Bytes b;
  b.header('T', 2, 2, 3, 1, 3);                     // 0
  b.chunk(0, 0, true, true, 2, 0);                   // 16: positions
  for (float x : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.f32(x);
  b.chunk(0, 4, false, false, 2, 0);                 // 54: colours
  for (int k = 0; k < 9; ++k) b.u8(40 * k);
  b.chunk(6, 7, true, true, 2, 0);                   // 65: half-edges: next, to-vertex, face; from 67
  const int he[6][3] = {{2, 1, 0}, {5, 0, -1}, {4, 2, 0}, {1, 1, -1}, {0, 0, 0}, {3, 2, -1}};
  for (const auto& h : he)
    for (int x : h) b.u8(std::uint8_t(x));
  b.chunk(0, 7, true, true, 0, 0);                   // 85: each vertex's outgoing half-edge
  for (int h : {5, 1, 3}) b.u8(std::uint8_t(h));
  b.chunk(2, 7, true, true, 0, 0);                   // 90: the face's half-edge, at 92
  b.u8(4);
  b.end();                                           // 93
  return b.s;
}

}  // namespace litbake::test::om

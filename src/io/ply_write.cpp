// io/ply_write.cpp: the PLY writer for baked meshes (ascii and
// binary_little_endian).
//
// Written by hand rather than with OpenMesh's writers (docs/hand-written.md):
// those need an OpenMesh mesh, whose half-edge structure cannot hold the
// non-manifold and degenerate faces litbake keeps (building one would re-add
// or drop faces). Numbers are formatted with std::to_chars (shortest
// round-trip form), so ASCII files read back to the same floats.
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "io/write_shared.h"

#include <cstdio>
#include <cstring>
#include <string>

namespace litbake {

using detail::finite_value;
using detail::Out;

namespace {

// What a PLY vertex record holds, in the header's property order.
struct PlyLayout {
  bool ascii = false;
  bool normals = false;       // nx ny nz
  bool float_colors = false;  // float red..alpha instead of uchar
  bool ao = false;            // float ao
};

void write_ply_header(Out& o, const PlyLayout& l, std::size_t nv, std::size_t nt) {
  o.str("ply\n");
  o.str(l.ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n");
  o.str("comment made by litbake " LITBAKE_VERSION_STRING "\n");
  o.str("element vertex ");
  o.num((unsigned long long)nv);
  o.str("\nproperty float x\nproperty float y\nproperty float z\n");
  if (l.normals) o.str("property float nx\nproperty float ny\nproperty float nz\n");
  o.str(l.float_colors ? "property float red\nproperty float green\nproperty float blue\nproperty float alpha\n"
                       : "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n");
  if (l.ao) o.str("property float ao\n");
  o.str("element face ");
  o.num((unsigned long long)nt);
  o.str("\nproperty list uchar uint vertex_indices\nend_header\n");
}

void write_ply_ascii(Out& o, const PlyLayout& l, const BakedMesh& m) {
  const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
  for (std::size_t v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) { o.num(finite_value(m.positions[3 * v + c])); o.ch(' '); }
    if (l.normals)
      for (int c = 0; c < 3; ++c) { o.num(finite_value(m.normals[3 * v + c])); o.ch(' '); }
    for (int c = 0; c < 4; ++c) {
      if (l.float_colors) o.num(finite_value(m.colors[4 * v + c]));
      else o.num((unsigned long long)quantize_unorm8(m.colors[4 * v + c]));
      o.ch(c < 3 || l.ao ? ' ' : '\n');
    }
    if (l.ao) { o.num(finite_value(m.ao[v])); o.ch('\n'); }
    o.maybe_flush();
  }
  for (std::size_t t = 0; t < nt; ++t) {
    o.str("3 ");
    o.num((unsigned long long)m.triangles[3 * t]); o.ch(' ');
    o.num((unsigned long long)m.triangles[3 * t + 1]); o.ch(' ');
    o.num((unsigned long long)m.triangles[3 * t + 2]); o.ch('\n');
    o.maybe_flush();
  }
}

// Little-endian host assumed (x86-64, aarch64); the record layout is
// exactly the header's property order.
void write_ply_binary(Out& o, const PlyLayout& l, const BakedMesh& m) {
  static_assert(sizeof(float) == 4);
  const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
  unsigned char rec[64];
  for (std::size_t v = 0; v < nv; ++v) {
    std::size_t k = 0;
    for (int c = 0; c < 3; ++c) { const float x = finite_value(m.positions[3 * v + c]); std::memcpy(rec + k, &x, 4); k += 4; }
    if (l.normals)
      for (int c = 0; c < 3; ++c) { const float x = finite_value(m.normals[3 * v + c]); std::memcpy(rec + k, &x, 4); k += 4; }
    if (l.float_colors) {
      for (int c = 0; c < 4; ++c) { const float x = finite_value(m.colors[4 * v + c]); std::memcpy(rec + k, &x, 4); k += 4; }
    } else {
      for (int c = 0; c < 4; ++c) rec[k++] = quantize_unorm8(m.colors[4 * v + c]);
    }
    if (l.ao) { const float x = finite_value(m.ao[v]); std::memcpy(rec + k, &x, 4); k += 4; }
    o.bytes(rec, k);
  }
  for (std::size_t t = 0; t < nt; ++t) {
    rec[0] = 3;
    std::memcpy(rec + 1, &m.triangles[3 * t], 12);
    o.bytes(rec, 13);
  }
}

}  // namespace

Status write_ply(const std::string& path, const BakedMesh& m, const WriteOptions& opt) {
  if (Status s = detail::check_baked_arrays(m); !s) return s;
  PlyLayout layout;
  layout.ascii = opt.ascii;
  layout.normals = opt.normals && !m.normals.empty();
  layout.float_colors = opt.colors == ColorType::float32;
  layout.ao = !m.ao.empty();
  return detail::write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    write_ply_header(o, layout, m.vertex_count(), m.triangle_count());
    if (layout.ascii) write_ply_ascii(o, layout, m);
    else write_ply_binary(o, layout, m);
    return o.flush();
  });
}

}  // namespace litbake

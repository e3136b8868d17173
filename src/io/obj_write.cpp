// io/obj_write.cpp: the OBJ writer for baked meshes, with the `v x y z r g b`
// vertex-colour extension (MeshLab, Blender, CloudCompare read it).
//
// Written by hand (docs/hand-written.md): OpenMesh 9's OBJ writer cannot
// write vertex colours. Positions and normals are formatted with
// std::to_chars (shortest round-trip form), so they read back to the same
// floats; colours as 6 decimals of the 8-bit value.
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "io/write_shared.h"

#include <cstdio>
#include <string>

namespace litbake {

using detail::finite_value;
using detail::Out;

Status write_obj(const std::string& path, const BakedMesh& m, const WriteOptions& opt) {
  if (Status s = detail::check_baked_arrays(m); !s) return s;
  const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
  const bool normals = opt.normals && !m.normals.empty();
  return detail::write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    o.str("# made by litbake " LITBAKE_VERSION_STRING ": v x y z r g b (vertex colours, display values in [0, 1])\n");
    for (std::size_t v = 0; v < nv; ++v) {
      o.str("v ");
      for (int c = 0; c < 3; ++c) { o.num(finite_value(m.positions[3 * v + c])); o.ch(' '); }
      for (int c = 0; c < 3; ++c) {
        // The value that re-quantizes to the same byte the PLY writer writes.
        o.fixed6(float(quantize_unorm8(m.colors[4 * v + c])) / 255.0f);
        o.ch(c < 2 ? ' ' : '\n');
      }
      o.maybe_flush();
    }
    if (normals) {
      for (std::size_t v = 0; v < nv; ++v) {
        o.str("vn ");
        for (int c = 0; c < 3; ++c) { o.num(finite_value(m.normals[3 * v + c])); o.ch(c < 2 ? ' ' : '\n'); }
        o.maybe_flush();
      }
    }
    for (std::size_t t = 0; t < nt; ++t) {
      o.str("f ");
      for (int c = 0; c < 3; ++c) {
        const unsigned long long i = (unsigned long long)m.triangles[3 * t + c] + 1;
        o.num(i);
        if (normals) { o.str("//"); o.num(i); }
        o.ch(c < 2 ? ' ' : '\n');
      }
      o.maybe_flush();
    }
    return o.flush();
  });
}

}  // namespace litbake

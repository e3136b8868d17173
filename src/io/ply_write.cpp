// io/ply_write.cpp: the PLY writer for baked meshes (ascii and
// binary_little_endian).
//
// Written by hand rather than with OpenMesh's writers (docs/hand-written.md):
// those need an OpenMesh mesh, whose half-edge structure cannot hold the
// non-manifold and degenerate faces litbake keeps (building one would re-add
// or drop faces). Numbers are formatted with std::to_chars (shortest
// round-trip form), so ASCII files read back to the same floats.
//
// A bake of a PLY keeps what the reader kept of it (io/ply_asset.h): after
// the properties the writer writes (x y z, the normals it is asked for, the
// baked colours, the AO), every other vertex property of the input, in its
// type, for each output vertex from its source vertex (the input's nx ny nz
// are the writer's own: the normals are written only when asked for, and
// then they are the bake's); every face property
// but the index list, for each output triangle from its face record; and
// the header's comment and obj_info lines (docs/pipeline.md, "PLY").
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "io/assets.h"
#include "io/ply_asset.h"
#include "io/write_shared.h"

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {

using detail::finite_value;
using detail::Out;
using detail::PlyAsset;
using detail::PlyColumn;
using detail::PlyType;

namespace detail {

std::string PlyAsset::lost_in(std::string_view format_id) const {
  if (format_id == "ply") return "";
  const bool texcoords_kept = detail::writes_mesh_texcoords(format_id);
  const auto names = [&](const std::vector<PlyColumn>& columns) {
    std::string out;
    for (const PlyColumn& c : columns)
      if (c.role == PlyColumn::other || (c.role == PlyColumn::texcoord && !texcoords_kept))
        out += (out.empty() ? "" : " ") + c.name;
    return out;
  };
  std::vector<std::string> words;
  if (const std::string v = names(vertex); !v.empty()) words.push_back("the vertex properties " + v);
  if (const std::string f = names(face); !f.empty()) words.push_back("the face properties " + f);
  if (!comments.empty()) words.push_back(std::to_string(comments.size()) + (comments.size() == 1 ? " comment" : " comments"));
  return detail::listed(words);
}

namespace {

// `c` with a record for every midpoint of a refinement, appended in order
// (Refinement::midpoint_ends): a float or double scalar is the mean of its
// edge's ends (the value at the midpoint of anything linear along the edge,
// texture coordinates among them); an integer scalar, which may be a label
// or a flag with no mean, and a list take the value of the end with the
// lower index. False where the column does not hold `records` records.
bool add_midpoint_records(PlyColumn& c, std::size_t records, const std::vector<std::uint32_t>& ends) {
  const std::size_t size = ply_type_size(c.type), added = ends.size() / 2;
  if (c.is_list) {
    if (c.offsets.size() != records + 1 || c.data.size() != c.offsets.back() * size) return false;
    for (std::size_t i = 0; i < added; ++i) {
      const std::size_t a = ends[2 * i];
      const std::size_t first = c.offsets[a], count = c.offsets[a + 1] - first;
      c.data.resize(c.data.size() + count * size);
      std::memmove(c.data.data() + c.offsets.back() * size, c.data.data() + first * size, count * size);
      c.offsets.push_back(c.offsets.back() + count);
    }
    return true;
  }
  if (c.data.size() != records * size) return false;
  c.data.resize((records + added) * size);
  unsigned char* d = c.data.data();
  for (std::size_t i = 0; i < added; ++i) {
    const std::size_t a = ends[2 * i], b = ends[2 * i + 1];
    unsigned char* to = d + (records + i) * size;
    if (c.type == PlyType::f32) {
      float x, y;
      std::memcpy(&x, d + a * size, 4);
      std::memcpy(&y, d + b * size, 4);
      const float m = midpoint_value(x, y);
      std::memcpy(to, &m, 4);
    } else if (c.type == PlyType::f64) {
      double x, y;
      std::memcpy(&x, d + a * size, 8);
      std::memcpy(&y, d + b * size, 8);
      const double m = 0.5 * x + 0.5 * y;
      std::memcpy(to, &m, 8);
    } else {
      std::memcpy(to, d + a * size, size);
    }
  }
  return true;
}

}  // namespace

// The comments and the face properties as they are (each piece of a face
// is that face's record); the vertex properties with a record per midpoint
// (add_midpoint_records). A face list property (MeshLab's per-corner
// `texcoord`, for one) holds a value per corner of the whole face, which no
// piece has: such an asset does not follow.
std::shared_ptr<const SourceAsset> refined_ply_asset(const SourceAsset& asset, const Refinement& r) {
  const auto* a = dynamic_cast<const PlyAsset*>(&asset);
  const std::size_t n = a ? a->vertex_count : 0, added = r.midpoint_ends.size() / 2;
  if (!a || r.mesh.vertex_count() != n + added || r.input_triangle.size() != r.mesh.triangle_count()) return nullptr;
  for (const PlyColumn& c : a->face)
    if (c.is_list) return nullptr;
  for (std::size_t i = 0; i < 2 * added; ++i)
    if (r.midpoint_ends[i] >= n + i / 2) return nullptr;  // an end is an input vertex or an earlier midpoint
  auto out = std::make_shared<PlyAsset>(*a);
  out->vertex_count = r.mesh.vertex_count();
  out->triangle_count = r.mesh.triangle_count();
  for (PlyColumn& c : out->vertex)
    if (!add_midpoint_records(c, n, r.midpoint_ends)) return nullptr;
  if (!a->triangle_face.empty()) {
    out->triangle_face.resize(r.input_triangle.size());
    for (std::size_t t = 0; t < r.input_triangle.size(); ++t) {
      if (r.input_triangle[t] >= a->triangle_face.size()) return nullptr;
      out->triangle_face[t] = a->triangle_face[r.input_triangle[t]];
    }
  }
  return out;
}

}  // namespace detail

namespace {

// What a PLY vertex record holds, in the header's property order.
struct PlyLayout {
  bool ascii = false;
  bool normals = false;       // nx ny nz
  bool float_colors = false;  // float red..alpha instead of uchar
  bool ao = false;            // float ao
  bool texcoords = false;     // float s t (BakedMesh::texcoords, without an asset)
  const PlyAsset* asset = nullptr;  // the input's other properties and comments
};

// The asset's vertex columns written: all but the input's normals (the
// writer's own property: PlyLayout::normals writes the bake's).
bool written(const PlyLayout&, const PlyColumn& c) { return c.role != PlyColumn::normal; }

void write_property(Out& o, const PlyColumn& c) {
  o.str("property ");
  if (c.is_list) o.str("list " + c.count_type_name + " ");
  o.str(c.type_name + " " + c.name + "\n");
}

void write_ply_header(Out& o, const PlyLayout& l, std::size_t nv, std::size_t nt) {
  o.str("ply\n");
  o.str(l.ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n");
  o.str("comment made by litbake " LITBAKE_VERSION_STRING "\n");
  if (l.asset)
    for (const std::string& c : l.asset->comments)
      if (c.rfind("comment made by litbake ", 0) != 0) o.str(c + "\n");  // the writer's own comment is new
  o.str("element vertex ");
  o.num((unsigned long long)nv);
  o.str("\nproperty float x\nproperty float y\nproperty float z\n");
  if (l.normals) o.str("property float nx\nproperty float ny\nproperty float nz\n");
  o.str(l.float_colors ? "property float red\nproperty float green\nproperty float blue\nproperty float alpha\n"
                       : "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n");
  if (l.ao) o.str("property float ao\n");
  if (l.texcoords) o.str("property float s\nproperty float t\n");
  if (l.asset)
    for (const PlyColumn& c : l.asset->vertex)
      if (written(l, c)) write_property(o, c);
  o.str("element face ");
  o.num((unsigned long long)nt);
  o.str("\nproperty list uchar uint vertex_indices\n");
  if (l.asset)
    for (const PlyColumn& c : l.asset->face) write_property(o, c);
  o.str("end_header\n");
}

// ---- The kept columns ---------------------------------------------------

// One value of type `t` at `b` (host order): ascii as a number, binary as
// its bytes; float values made finite (finite_value).
void write_value(Out& o, bool ascii, PlyType t, const unsigned char* b) {
  if (t == PlyType::f32 || t == PlyType::f64) {
    float f = 0.0f;
    double d = 0.0;
    if (t == PlyType::f32) std::memcpy(&f, b, 4);
    else std::memcpy(&d, b, 8);
    f = finite_value(f);
    d = finite_value(d);
    if (ascii) t == PlyType::f32 ? o.num(f) : o.num(d);
    else t == PlyType::f32 ? o.bytes(&f, 4) : o.bytes(&d, 8);
    return;
  }
  if (!ascii) {
    o.bytes(b, detail::ply_type_size(t));
    return;
  }
  switch (t) {
    case PlyType::i8: { std::int8_t v; std::memcpy(&v, b, 1); o.num((long long)v); break; }
    case PlyType::i16: { std::int16_t v; std::memcpy(&v, b, 2); o.num((long long)v); break; }
    case PlyType::i32: { std::int32_t v; std::memcpy(&v, b, 4); o.num((long long)v); break; }
    case PlyType::u8: o.num((unsigned long long)b[0]); break;
    case PlyType::u16: { std::uint16_t v; std::memcpy(&v, b, 2); o.num((unsigned long long)v); break; }
    case PlyType::u32: { std::uint32_t v; std::memcpy(&v, b, 4); o.num((unsigned long long)v); break; }
    default: break;
  }
}

// A list's count in its count type (it was read in that type, so it fits).
void write_count(Out& o, bool ascii, PlyType t, std::size_t n) {
  if (ascii) {
    o.num((unsigned long long)n);
    return;
  }
  unsigned char b[8];
  const auto v = std::uint32_t(n);
  if (detail::ply_type_size(t) == 1) b[0] = std::uint8_t(v);
  else if (detail::ply_type_size(t) == 2) { const auto w = std::uint16_t(v); std::memcpy(b, &w, 2); }
  else std::memcpy(b, &v, 4);
  o.bytes(b, detail::ply_type_size(t));
}

// Record `r` of each column in `cols` (those `keep` says), ascii values
// each after a space.
template <class Keep>
void write_columns(Out& o, bool ascii, const std::vector<PlyColumn>& cols, std::size_t r, Keep&& keep) {
  for (const PlyColumn& c : cols) {
    if (!keep(c)) continue;
    const std::size_t size = detail::ply_type_size(c.type);
    std::size_t first = r, count = 1;
    if (c.is_list) {
      first = c.offsets[r];
      count = c.offsets[r + 1] - first;
      if (ascii) o.ch(' ');
      write_count(o, ascii, c.count_type, count);
    }
    for (std::size_t i = 0; i < count; ++i) {
      if (ascii) o.ch(' ');
      write_value(o, ascii, c.type, c.data.data() + (first + i) * size);
    }
  }
}

// The mesh vertex and face record output vertex v and triangle t come from.
std::size_t source_vertex(const BakedMesh& m, std::size_t v) { return m.source.empty() ? v : m.source[v]; }
std::size_t source_face(const BakedMesh& m, const PlyAsset& a, std::size_t t) {
  return a.triangle_face[detail::source_corner(m, t, 0).triangle];
}

// ---- The records ------------------------------------------------------------

void write_ply_ascii(Out& o, const PlyLayout& l, const BakedMesh& m) {
  const auto kept = [&](const PlyColumn& c) { return written(l, c); };
  write_in_order(o, m.vertex_count(), [&](Out& o, std::size_t first, std::size_t last) {
    for (std::size_t v = first; v < last; ++v) {
      for (int c = 0; c < 3; ++c) { o.num(finite_value(m.positions[3 * v + c])); o.ch(' '); }
      if (l.normals)
        for (int c = 0; c < 3; ++c) { o.num(finite_value(m.normals[3 * v + c])); o.ch(' '); }
      for (int c = 0; c < 4; ++c) {
        if (l.float_colors) o.num(finite_value(m.colors[4 * v + c]));
        else o.num((unsigned long long)quantize_unorm8(m.colors[4 * v + c]));
        if (c < 3) o.ch(' ');
      }
      if (l.ao) { o.ch(' '); o.num(finite_value(m.ao[v])); }
      if (l.texcoords)
        for (int c = 0; c < 2; ++c) { o.ch(' '); o.num(finite_value(m.texcoords[2 * v + c])); }
      if (l.asset) write_columns(o, true, l.asset->vertex, source_vertex(m, v), kept);
      o.ch('\n');
      o.maybe_flush();
    }
  });
  write_in_order(o, m.triangle_count(), [&](Out& o, std::size_t first, std::size_t last) {
    for (std::size_t t = first; t < last; ++t) {
      o.str("3 ");
      o.num((unsigned long long)m.triangles[3 * t]); o.ch(' ');
      o.num((unsigned long long)m.triangles[3 * t + 1]); o.ch(' ');
      o.num((unsigned long long)m.triangles[3 * t + 2]);
      if (l.asset && !l.asset->face.empty())
        write_columns(o, true, l.asset->face, source_face(m, *l.asset, t), [](const PlyColumn&) { return true; });
      o.ch('\n');
      o.maybe_flush();
    }
  });
}

// Little-endian host assumed (x86-64, aarch64); the record layout is
// exactly the header's property order.
void write_ply_binary(Out& o, const PlyLayout& l, const BakedMesh& m) {
  static_assert(sizeof(float) == 4);
  const auto kept = [&](const PlyColumn& c) { return written(l, c); };
  write_in_order(o, m.vertex_count(), [&](Out& o, std::size_t first, std::size_t last) {
    unsigned char rec[64];
    for (std::size_t v = first; v < last; ++v) {
      std::size_t k = 0;
      const auto put = [&](float x) { x = finite_value(x); std::memcpy(rec + k, &x, 4); k += 4; };
      for (int c = 0; c < 3; ++c) put(m.positions[3 * v + c]);
      if (l.normals)
        for (int c = 0; c < 3; ++c) put(m.normals[3 * v + c]);
      if (l.float_colors) {
        for (int c = 0; c < 4; ++c) put(m.colors[4 * v + c]);
      } else {
        for (int c = 0; c < 4; ++c) rec[k++] = quantize_unorm8(m.colors[4 * v + c]);
      }
      if (l.ao) put(m.ao[v]);
      if (l.texcoords)
        for (int c = 0; c < 2; ++c) put(m.texcoords[2 * v + c]);
      o.bytes(rec, k);
      if (l.asset) write_columns(o, false, l.asset->vertex, source_vertex(m, v), kept);
    }
  });
  write_in_order(o, m.triangle_count(), [&](Out& o, std::size_t first, std::size_t last) {
    unsigned char rec[13];
    for (std::size_t t = first; t < last; ++t) {
      rec[0] = 3;
      std::memcpy(rec + 1, &m.triangles[3 * t], 12);
      o.bytes(rec, 13);
      if (l.asset && !l.asset->face.empty())
        write_columns(o, false, l.asset->face, source_face(m, *l.asset, t), [](const PlyColumn&) { return true; });
    }
  });
}

// The PlyAsset of `m` when it is a bake of the mesh the asset was read with.
const PlyAsset* fitting_asset(const BakedMesh& m) {
  const auto* a = dynamic_cast<const PlyAsset*>(m.asset.get());
  return a && detail::bakes_mesh_of(m, a->vertex_count, a->triangle_count) ? a : nullptr;
}

}  // namespace

Status write_ply(const std::string& path, const BakedMesh& m, const WriteOptions& opt) {
  if (Status s = detail::check_baked_arrays(m); !s) return s;
  PlyLayout layout;
  layout.ascii = opt.ascii;
  layout.normals = opt.normals && !m.normals.empty();
  layout.float_colors = opt.colors == ColorType::float32;
  layout.ao = !m.ao.empty();
  layout.asset = fitting_asset(m);
  layout.texcoords = !layout.asset && !m.texcoords.empty();
  return detail::write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    write_ply_header(o, layout, m.vertex_count(), m.triangle_count());
    if (layout.ascii) write_ply_ascii(o, layout, m);
    else write_ply_binary(o, layout, m);
    return o.flush();
  });
}

}  // namespace litbake

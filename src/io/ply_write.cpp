// io/export.cpp: the PLY and OBJ writers for baked meshes, and the format
// dispatch (write_mesh).
//
// Written by hand rather than with OpenMesh's writers (docs/hand-written.md):
// those need an OpenMesh mesh, whose half-edge structure cannot hold the
// non-manifold and degenerate faces litbake keeps (building one would re-add
// or drop faces), and OpenMesh 9's OBJ writer cannot write vertex colours. Both formats are
// a few dozen lines; numbers are formatted with std::to_chars (shortest
// round-trip form), so ASCII files read back to the same floats.
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/path_ext.h"
#include "base/atomic_file.h"
#include "io/write_shared.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace litbake {
namespace {

// Append-only text/binary buffer flushed to the FILE in large blocks.
class Out {
 public:
  explicit Out(std::FILE* f) : f_(f) { buf_.reserve(kBlock + 256); }
  bool ok() const { return ok_; }
  void bytes(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n);
    maybe_flush();
  }
  void str(const char* s) { bytes(s, std::strlen(s)); }
  void str(const std::string& s) { bytes(s.data(), s.size()); }
  void ch(char c) { buf_.push_back(c); }
  void num(float v) {
    char tmp[32];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.insert(buf_.end(), tmp, r.ptr);
  }
  void num(unsigned long long v) {
    char tmp[32];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.insert(buf_.end(), tmp, r.ptr);
  }
  // Fixed 6-decimal form for OBJ colours (what MeshLab and Blender expect).
  void fixed6(float v) {
    char tmp[48];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, 6);
    buf_.insert(buf_.end(), tmp, r.ptr);
  }
  void maybe_flush() {
    if (buf_.size() >= kBlock) flush();
  }
  bool flush() {
    if (!buf_.empty() && ok_) ok_ = std::fwrite(buf_.data(), 1, buf_.size(), f_) == buf_.size();
    buf_.clear();
    return ok_;
  }

 private:
  static constexpr std::size_t kBlock = 1 << 20;
  std::FILE* f_;
  std::vector<char> buf_;
  bool ok_ = true;
};

using detail::finite_value;

Status check_mesh(const BakedMesh& m) { return detail::check_baked_arrays(m); }

}  // namespace

bool output_format_from_path(const std::string& path, OutputFormat& out) {
  const std::string ext = detail::lower_extension(path);
  if (ext == ".ply") { out = OutputFormat::ply; return true; }
  if (ext == ".obj") { out = OutputFormat::obj; return true; }
  if (ext == ".gltf") { out = OutputFormat::gltf; return true; }
  if (ext == ".glb") { out = OutputFormat::glb; return true; }
  return false;
}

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
  if (Status s = check_mesh(m); !s) return s;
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

Status write_obj(const std::string& path, const BakedMesh& m, const WriteOptions& opt) {
  if (Status s = check_mesh(m); !s) return s;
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

Status write_mesh(const std::string& path, const BakedMesh& mesh, const WriteOptions& options) {
  OutputFormat f;
  if (!output_format_from_path(path, f))
    return Status::error("unknown output format (expected .ply, .obj, .gltf or .glb)");
  switch (f) {
    case OutputFormat::ply: return write_ply(path, mesh, options);
    case OutputFormat::obj: return write_obj(path, mesh, options);
    case OutputFormat::gltf: return write_gltf(path, mesh, options, false);
    case OutputFormat::glb: return write_gltf(path, mesh, options, true);
  }
  return Status::error("unknown output format");
}

Status write_text_file(const std::string& path, const std::string& text) {
  return detail::write_atomically(path, [&](std::FILE* f) {
    return std::fwrite(text.data(), 1, text.size(), f) == text.size();
  });
}

void remove_partial_outputs_on_signals() { detail::remove_temporaries_on_signals(); }

RemoveOnSignal::RemoveOnSignal(const std::string& path) : slot_(detail::track_temporary(path)) {}
RemoveOnSignal::~RemoveOnSignal() { detail::untrack_temporary(slot_); }

}  // namespace litbake

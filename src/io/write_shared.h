// io/write_shared.h: what the mesh writers (io/*_write.cpp) do the same way:
// the arrays they accept, the floats they write, and the buffer the text and
// binary writers fill (Out). Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/status.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace litbake::detail {

// A BakedMesh's colours are 4 per vertex, its normals empty or 3 per vertex, its AO empty or 1 per vertex.
inline Status check_baked_arrays(const BakedMesh& m) {
  const std::size_t nv = m.vertex_count();
  if (m.colors.size() != 4 * nv) return Status::error("internal: colour array does not match the vertices");
  if (!m.normals.empty() && m.normals.size() != 3 * nv) return Status::error("internal: normal array mismatch");
  if (!m.ao.empty() && m.ao.size() != nv) return Status::error("internal: ao array mismatch");
  return Status::success();
}

// Whether `m` is a bake of a mesh of `vertices` vertices and `triangles`
// triangles, so that a format's asset read with that mesh (SourceAsset)
// describes it: output vertex i is mesh vertex source[i] (i itself for an
// empty source), and output triangle t is mesh triangle t (with
// faces_per_side, t and t + n/2 are its front and back). A refined mesh, or
// another mesh, is not.
inline bool bakes_mesh_of(const BakedMesh& m, std::size_t vertices, std::size_t triangles) {
  if (m.triangle_count() != (m.faces_per_side ? 2 * triangles : triangles)) return false;
  if (m.source.empty()) return m.vertex_count() == vertices;
  return m.source.size() == m.vertex_count() &&
         std::all_of(m.source.begin(), m.source.end(), [&](std::uint32_t v) { return v < vertices; });
}

// The mesh triangle and corner that corner `c` of output triangle `t` is
// (bakes_mesh_of): the same for a front triangle; for the back copy of
// triangle t - n (faces_per_side, reversed winding: corners 0, 2, 1) that
// triangle's corner. `back` says which.
struct SourceCorner {
  std::size_t triangle;
  int corner;
  bool back;
};
inline SourceCorner source_corner(const BakedMesh& m, std::size_t t, int c) {
  const std::size_t n = m.faces_per_side ? m.triangle_count() / 2 : m.triangle_count();
  if (t < n) return {t, c, false};
  static constexpr int kBack[3] = {0, 2, 1};
  return {t - n, kBack[c], true};
}

// Non-finite floats never reach a file: NaN -> 0, +-Inf -> +-FLT_MAX
// (+-DBL_MAX for a double).
inline float finite_value(float v) {
  if (v != v) return 0.0f;
  return std::clamp(v, -3.402823466e38f, 3.402823466e38f);
}
inline double finite_value(double v) {
  if (v != v) return 0.0;
  return std::clamp(v, -1.7976931348623157e308, 1.7976931348623157e308);
}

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
  void num(long long v) {
    char tmp[32];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.insert(buf_.end(), tmp, r.ptr);
  }
  void num(double v) {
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

}  // namespace litbake::detail

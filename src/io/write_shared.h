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

// Non-finite floats never reach a file: NaN -> 0, +-Inf -> +-FLT_MAX.
inline float finite_value(float v) {
  if (v != v) return 0.0f;
  return std::clamp(v, -3.402823466e38f, 3.402823466e38f);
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

// io/write_shared.h: what the mesh writers (io/*_write.cpp) do the same way:
// the arrays they accept, the floats they write, and the buffer the text and
// binary writers fill (Out). Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/formats.h>
#include <litbake/status.h>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

namespace litbake::detail {

// A BakedMesh's colours are 4 per vertex, its normals empty or 3 per vertex, its AO empty or 1 per vertex.
inline Status check_baked_arrays(const BakedMesh& m) {
  const std::size_t nv = m.vertex_count();
  if (m.colors.size() != 4 * nv) return Status::error("internal: colour array does not match the vertices");
  if (!m.normals.empty() && m.normals.size() != 3 * nv) return Status::error("internal: normal array mismatch");
  if (!m.ao.empty() && m.ao.size() != nv) return Status::error("internal: ao array mismatch");
  if (!m.texcoords.empty() && m.texcoords.size() != 2 * nv)
    return Status::error("internal: texture coordinate array does not match the vertices");
  return Status::success();
}

// Words for a warning: "a, b and c".
inline std::string listed(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) out += (i == 0 ? "" : i + 1 == words.size() ? " and " : ", ") + words[i];
  return out;
}

// Whether the writer of format `id` writes a mesh's own texture coordinates
// (BakedMesh::texcoords): every writer whose format carries them
// (FormatCarries::texcoords: OBJ, PLY, glTF and GLB; not OFF, STL or .om).
inline bool writes_mesh_texcoords(std::string_view id) {
  const FormatInfo* f = format_named(id);
  return f && f->carries.texcoords;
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

// The material of output triangle t (a back copy has its front's): its
// index in BakedMesh::materials, or -1 for none (or one out of range).
inline std::int32_t output_triangle_material(const BakedMesh& m, std::size_t t) {
  const std::size_t front = source_corner(m, t, 0).triangle;
  const std::int32_t k = front < m.triangle_material.size() ? m.triangle_material[front] : -1;
  return k >= 0 && std::size_t(k) < m.materials.size() ? k : -1;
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

// Append-only text/binary buffer flushed to the FILE in large blocks; with
// no FILE (nullptr), a buffer in memory that keeps what it is given (the
// chunks of write_in_order). Numbers are formatted in place at the end
// (std::to_chars into room made first), so that appending one is a few
// stores rather than a copy through a vector's insert.
class Out {
 public:
  explicit Out(std::FILE* f) : f_(f), buf_(new char[kBlock + kRoom]), capacity_(kBlock + kRoom) {}
  bool ok() const { return ok_; }
  void bytes(const void* p, std::size_t n) {
    std::memcpy(room(n), p, n);
    size_ += n;
    maybe_flush();
  }
  void str(const char* s) { bytes(s, std::strlen(s)); }
  void str(const std::string& s) { bytes(s.data(), s.size()); }
  void ch(char c) {
    *room(1) = c;
    ++size_;
  }
  void num(float v) { put_chars(v); }
  void num(unsigned long long v) { put_chars(v); }
  void num(long long v) { put_chars(v); }
  void num(double v) { put_chars(v); }
  // Fixed 6-decimal form for OBJ colours (what MeshLab and Blender expect).
  void fixed6(float v) { put_chars(v, std::chars_format::fixed, 6); }
  void maybe_flush() {
    if (f_ && size_ >= kBlock) flush();
  }
  bool flush() { return write_out(*this); }
  // Writes what `chunk` (an Out without a FILE) holds after what this one
  // holds, and empties both.
  bool flush_after(Out& chunk) {
    flush();
    return write_out(chunk);
  }

 private:
  static constexpr std::size_t kBlock = 1 << 20;
  // The most one number takes (a double's shortest form is at most 24
  // characters; a float's fixed form with 6 decimals at most 46).
  static constexpr std::size_t kRoom = 48;
  // At least n writable bytes at the end, the buffer grown (doubled) if need be.
  char* room(std::size_t n) {
    if (capacity_ - size_ < n) {
      const std::size_t capacity = std::max(2 * capacity_, size_ + n);
      std::unique_ptr<char[]> grown(new char[capacity]);
      std::memcpy(grown.get(), buf_.get(), size_);
      buf_ = std::move(grown);
      capacity_ = capacity;
    }
    return buf_.get() + size_;
  }
  // std::to_chars(v, format...) at the end.
  template <class T, class... Format>
  void put_chars(T v, Format... format) {
    char* p = room(kRoom);
    size_ = std::size_t(std::to_chars(p, p + kRoom, v, format...).ptr - buf_.get());
  }
  // What `from` holds, to this Out's FILE (after a failed write, nothing);
  // `from` emptied.
  bool write_out(Out& from) {
    if (from.size_ && ok_) ok_ = std::fwrite(from.buf_.get(), 1, from.size_, f_) == from.size_;
    from.size_ = 0;
    return ok_;
  }
  std::FILE* f_;
  std::unique_ptr<char[]> buf_;  // [0, size_) written, of capacity_ bytes (not cleared first)
  std::size_t capacity_ = 0, size_ = 0;
  bool ok_ = true;
};

// The records per chunk of write_in_order: 0.2-0.6 MiB of binary PLY
// records, about 1.5 MiB of text (larger and smaller chunks measured no
// faster).
inline constexpr std::size_t kChunkRecords = std::size_t(1) << 14;

// The records of items [0, n) written to `o` in their order, encoded in
// parallel: encode(Out& chunk, first, last) appends the records of items
// [first, last) to a chunk (an Out without a FILE), chunks of kChunkRecords
// items; the chunks reach o's file in order as they are done (a TBB
// pipeline: one serial stage hands out the ranges, the encoding runs on
// every thread, one serial stage writes). The bytes are those of
// encode(o, 0, n), which is what runs where there is one chunk or one
// thread. At most twice the threads' chunks are held at once, each reused
// (chunk k in slot k mod tokens: the chunks in flight are consecutive, as
// both serial stages keep the order). Returns o.ok().
template <class Encode>
bool write_in_order(Out& o, std::size_t n, Encode&& encode) {
  const std::size_t chunks = (n + kChunkRecords - 1) / kChunkRecords;
  const std::size_t threads = std::size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  if (chunks <= 1 || threads == 1) {
    encode(o, 0, n);
    return o.ok();
  }
  const std::size_t tokens = 2 * threads;
  struct alignas(64) Slot {  // a cache line each: the encoding threads write their ends
    Out out{nullptr};
  };
  std::vector<Slot> slots(tokens);
  std::size_t next = 0;
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next == chunks) fc.stop();
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                     [&](std::size_t k) {
                                                       encode(slots[k % tokens].out, k * kChunkRecords,
                                                              std::min(n, (k + 1) * kChunkRecords));
                                                       return k;
                                                     }) &
          tbb::make_filter<std::size_t, void>(tbb::filter_mode::serial_in_order,
                                              [&](std::size_t k) { o.flush_after(slots[k % tokens].out); }));
  return o.ok();
}

}  // namespace litbake::detail

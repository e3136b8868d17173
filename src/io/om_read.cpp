// io/om_read.cpp: the reader of OpenMesh's binary .om format (io/om_format.h
// describes it), written by hand (docs/hand-written.md): OpenMesh's own
// reader trusts the file's counts and aborts or crashes on hostile bytes.
//
// The reader checks the whole structure before it trusts any count, in
// stages:
//   1. read_header: the magic, mesh kind and version (up to 2.2, what
//      OpenMesh 9 reads), and the counts against the file's size and the
//      LoadLimits;
//   2. scan_chunks: every chunk's header, its name and its data size against
//      the bytes left, each chunk type known for its entity (an unknown one is
//      refused: its size cannot be known), custom properties skipped with a
//      warning, until the end marker; nothing is read yet but where each
//      chunk litbake uses lies;
//   3. read_vertices: positions (float or double), vertex normals and 8-bit
//      RGB vertex colours;
//   4. read_halfedge_faces (version 2.x) or read_index_faces (before 2.0):
//      every index checked for its range and every face's half-edges for a
//      closed cycle of at least 3 corners before its polygon is triangulated
//      as every reader does (io/load_shared.h).
// Memory is reserved only for what the checked chunks hold.
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "io/load_shared.h"
#include "io/om_format.h"

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace litbake::detail {
namespace {

std::uint64_t unsigned_le(const char* p, unsigned bytes) {
  std::uint64_t v = 0;
  for (unsigned k = bytes; k-- > 0;) v = (v << 8) | std::uint8_t(p[k]);
  return v;
}

// A two's-complement integer of 1, 2, 4 or 8 bytes.
std::int64_t signed_le(const char* p, unsigned bytes) {
  const std::uint64_t v = unsigned_le(p, bytes);
  if (bytes == 8) return std::bit_cast<std::int64_t>(v);
  const std::uint64_t sign = std::uint64_t(1) << (8 * bytes - 1);
  return std::int64_t(v ^ sign) - std::int64_t(sign);
}

float float_le(const char* p) { return std::bit_cast<float>(std::uint32_t(unsigned_le(p, 4))); }

// A double as the nearest float; beyond FLT_MAX, an infinity (the checks
// after the read refuse non-finite positions and count such normals).
float double_le(const char* p) {
  const double d = std::bit_cast<double>(unsigned_le(p, 8));
  if (std::isnan(d)) return NAN;
  if (d > double(FLT_MAX)) return INFINITY;
  if (d < -double(FLT_MAX)) return -INFINITY;
  return float(d);
}

std::string num(std::uint64_t x) { return std::to_string(x); }

struct Header {
  char kind = 'T';
  std::uint8_t version = 0;
  std::uint64_t vertices = 0, faces = 0, edges = 0;
  bool halfedge_faces() const { return om::major_version(version) >= 2; }
};

// A chunk's data litbake reads: where it lies and the size of one number.
struct Data {
  const char* at = nullptr;
  unsigned bytes = 0;  // per number (4 or 8 for floats; 1, 2, 4 or 8 for integers)
  std::size_t size = 0;
};

// Where the chunks litbake reads lie (scan_chunks).
struct Chunks {
  Data positions, normals, colors;      // per vertex
  Data halfedges, vertex_halfedges;     // version 2.x topology: per half-edge, per vertex
  Data faces;                           // per face: a half-edge (2.x) or the vertex indices (before 2.0)
  bool face_colors = false;
};

Status read_header(std::string_view bytes, const LoadLimits& limits, Header& h) {
  if (bytes.substr(0, 2) != "OM") return Status::error("not an OpenMesh .om file (no \"OM\" header)");
  if (bytes.size() < 16) return Status::error("truncated .om file: the header is cut short");
  h.kind = bytes[2];
  if (h.kind != 'T' && h.kind != 'Q' && h.kind != 'P') return Status::error("not an OpenMesh .om file (unknown mesh kind)");
  h.version = std::uint8_t(bytes[3]);
  if (h.version > om::kVersion)
    return Status::error("the .om file has version " + num(om::major_version(h.version)) + "." +
                         num(om::minor_version(h.version)) + "; litbake reads versions up to 2.2 (OpenMesh 9's)");
  h.vertices = unsigned_le(bytes.data() + 4, 4);
  h.faces = unsigned_le(bytes.data() + 8, 4);
  h.edges = unsigned_le(bytes.data() + 12, 4);
  // Every vertex takes at least its three float coordinates, every face at
  // least a byte: a header may not claim more than the file can hold.
  if (12 * h.vertices + h.faces > bytes.size() - 16)
    return Status::error("the .om header claims " + num(h.vertices) + " vertices and " + num(h.faces) +
                         " faces, more than the file's " + num(bytes.size()) + " bytes can hold");
  if (h.vertices > limits.max_vertices || h.faces > limits.max_faces)
    return Status::error("the .om header claims more vertices or faces than the load limits allow");
  return Status::success();
}

const char* entity_name(unsigned entity) {
  switch (entity) {
    case om::vertex: return "vertex";
    case om::face: return "face";
    case om::edge: return "edge";
    case om::halfedge: return "half-edge";
    default: return "mesh";
  }
}

// Reads the chunks one after another. Each method returns "" or what is wrong.
class Scanner {
 public:
  Scanner(std::string_view bytes, const Header& h, Chunks& chunks, Warnings& warnings)
      : bytes_(bytes), h_(h), c_(chunks), warnings_(warnings), at_(16) {}

  Status run() {
    for (std::size_t index = 0;; ++index) {
      start_ = at_;
      const std::string where = "chunk " + num(index) + " (at byte " + num(start_) + ")";
      if (bytes_.size() - at_ < 2)
        return Status::error("truncated .om file: no end marker after byte " + num(at_));
      const om::ChunkHeader ch = om::decode(std::uint16_t(unsigned_le(bytes_.data() + at_, 2)));
      at_ += 2;
      if (ch.entity == om::sentinel) break;
      std::string name;
      if (ch.name) {
        if (std::string e = take_name(name); !e.empty()) return Status::error(where + ": " + e);
      }
      if (std::string e = chunk(ch, name); !e.empty()) return Status::error(where + ": " + e);
    }
    if (at_ < bytes_.size()) warnings_.push_back(num(bytes_.size() - at_) + " bytes after the .om end marker ignored");
    return Status::success();
  }

 private:
  // `n` bytes of data, if the file has them.
  std::string take(std::uint64_t n, const char*& p, const char* what) {
    if (n > bytes_.size() - at_)
      return "truncated .om file: " + std::string(what) + ": " + num(n) + " bytes, " + num(bytes_.size() - at_) +
             " left";
    p = bytes_.data() + at_;
    at_ += std::size_t(n);
    return "";
  }

  // A property name: a length byte, then that many bytes.
  std::string take_name(std::string& name) {
    const char* p = nullptr;
    if (std::string e = take(1, p, "a property name"); !e.empty()) return e;
    const std::size_t n = std::uint8_t(*p);
    if (std::string e = take(n, p, "a property name"); !e.empty()) return e;
    name.assign(p, n);
    return "";
  }

  std::uint64_t elements(unsigned entity) const {
    switch (entity) {
      case om::vertex: return h_.vertices;
      case om::face: return h_.faces;
      case om::edge: return h_.edges;
      case om::halfedge: return 2 * h_.edges;
      default: return 1;
    }
  }

  std::string chunk(const om::ChunkHeader& ch, const std::string& name);
  std::string custom(const om::ChunkHeader& ch, const std::string& name);
  std::string index_faces(const om::ChunkHeader& ch);
  // Data of `per` bytes per element of the chunk's entity, kept in `into`
  // (or skipped where null); a second chunk of the same data is refused.
  std::string fixed(const om::ChunkHeader& ch, unsigned per, unsigned number, Data* into, const char* what) {
    if (into && into->at) return std::string("a second chunk of ") + what;
    const char* p = nullptr;
    const std::uint64_t n = elements(ch.entity) * per;
    if (std::string e = take(n, p, what); !e.empty()) return e;
    if (into) *into = Data{p, number, std::size_t(n)};
    return "";
  }

  std::string_view bytes_;
  const Header& h_;
  Chunks& c_;
  Warnings& warnings_;
  std::size_t at_ = 0, start_ = 0;
};

// A vector of 3 floats (bits 0) or doubles (bits 1), as OpenMesh writes
// positions and normals.
bool float3(const om::ChunkHeader& ch, unsigned& bytes) {
  if (!ch.is_float || ch.dim != 2 || ch.bits > 1) return false;
  bytes = ch.bits == 0 ? 4 : 8;
  return true;
}

// 3 unsigned bytes, as OpenMesh writes colours (Vec3uc).
bool rgb8(const om::ChunkHeader& ch) { return !ch.is_float && ch.dim == 2 && ch.bits == 0; }

std::string Scanner::chunk(const om::ChunkHeader& ch, const std::string& name) {
  unsigned n = 0;
  const bool vertex = ch.entity == om::vertex, face = ch.entity == om::face;
  const unsigned integer = om::integer_bytes(ch.bits);
  if (ch.entity != om::vertex && ch.entity != om::mesh && ch.entity != om::face && ch.entity != om::edge &&
      ch.entity != om::halfedge)
    return "unknown chunk entity " + num(ch.entity);
  if (ch.type == om::custom) return custom(ch, name);
  // OpenMesh's StatusInfo: 32 bits per element; litbake keeps no status.
  if (ch.type == om::status && ch.entity != om::mesh) return fixed(ch, 4, 4, nullptr, "status flags");
  if (vertex && ch.type == om::pos) {
    if (!float3(ch, n)) return "vertex positions that are not 3 floats or doubles";
    return fixed(ch, 3 * n, n, &c_.positions, "vertex positions");
  }
  if ((vertex || face) && ch.type == om::normal) {
    if (!float3(ch, n)) return "normals that are not 3 floats or doubles";
    return fixed(ch, 3 * n, n, vertex ? &c_.normals : nullptr, vertex ? "vertex normals" : "face normals");
  }
  if ((vertex || face) && ch.type == om::color) {
    if (!rgb8(ch)) return "colours that are not 3 bytes (OpenMesh writes 8-bit RGB)";
    c_.face_colors = c_.face_colors || face;
    return fixed(ch, 3, 1, vertex ? &c_.colors : nullptr, vertex ? "vertex colours" : "face colours");
  }
  if (vertex && ch.type == om::texcoord) {
    if (!ch.is_float || ch.dim != 1 || ch.bits != 0) return "texture coordinates that are not 2 floats";
    return fixed(ch, 8, 4, nullptr, "texture coordinates");
  }
  if (ch.type == om::topology && h_.halfedge_faces()) {
    if (vertex) return fixed(ch, integer, integer, &c_.vertex_halfedges, "vertex topology");
    if (ch.entity == om::halfedge) return fixed(ch, 3 * integer, integer, &c_.halfedges, "half-edge topology");
    if (face) return fixed(ch, integer, integer, &c_.faces, "face topology");
  }
  if (face && ch.type == om::topology) return index_faces(ch);
  return "unknown chunk type " + num(ch.type) + " for " + entity_name(ch.entity) + " data";
}

// OMReader's custom property: a type name (from version 2.2), a 32-bit byte
// count, the bytes. litbake keeps none of them.
std::string Scanner::custom(const om::ChunkHeader& ch, const std::string& name) {
  if (!ch.name) return "a custom property without a name";
  std::string type;
  if (h_.version > ((2 << 5) | 1)) {
    if (std::string e = take_name(type); !e.empty()) return e;
  }
  const char* p = nullptr;
  if (std::string e = take(4, p, "a custom property's size"); !e.empty()) return e;
  const std::uint64_t size = unsigned_le(p, 4);
  if (std::string e = take(size, p, "a custom property"); !e.empty()) return e;
  warnings_.push_back("custom " + std::string(entity_name(ch.entity)) + " property \"" + shorten(name) + "\" (" +
                      num(size) + " bytes) ignored");
  return "";
}

// Faces before version 2.0: the vertex indices of each, as unsigned
// integers; 3 per face in 'T' files, 4 in 'Q' files, and in 'P' files a
// 16-bit count first. The sizes are checked here, the indices when read.
std::string Scanner::index_faces(const om::ChunkHeader& ch) {
  if (c_.faces.at) return "a second chunk of faces";
  const unsigned integer = om::integer_bytes(ch.bits);
  const char* first = bytes_.data() + at_;
  const char* p = nullptr;
  if (h_.kind != 'P') {
    if (std::string e = fixed(ch, (h_.kind == 'T' ? 3 : 4) * integer, integer, &c_.faces, "faces"); !e.empty()) return e;
    return "";
  }
  for (std::uint64_t f = 0; f < h_.faces; ++f) {
    if (std::string e = take(2, p, "face vertex counts"); !e.empty()) return e;
    if (std::string e = take(unsigned_le(p, 2) * integer, p, "face vertex indices"); !e.empty()) return e;
  }
  c_.faces = Data{first, integer, std::size_t(bytes_.data() + at_ - first)};
  return "";
}

Status read_vertices(const Header& h, const Chunks& c, Mesh& out) {
  const std::size_t nv = std::size_t(h.vertices);
  if (nv > 0 && !c.positions.at) return Status::error("the .om file has " + num(nv) + " vertices but no positions");
  out.positions.resize(3 * nv);
  const auto get = [](const Data& d, std::size_t i) {
    return d.bytes == 4 ? float_le(d.at + 4 * i) : double_le(d.at + 8 * i);
  };
  for (std::size_t i = 0; i < 3 * nv; ++i) out.positions[i] = get(c.positions, i);
  if (c.normals.at && nv > 0) {
    out.normals.resize(3 * nv);
    for (std::size_t i = 0; i < 3 * nv; ++i) out.normals[i] = get(c.normals, i);
    for (std::size_t v = 0; v < nv; ++v)
      if (!usable_normal(&out.normals[3 * v])) ++out.counts.invalid_normals;
  }
  if (c.colors.at && nv > 0) {
    out.colors.resize(4 * nv);
    for (std::size_t v = 0; v < nv; ++v) {
      for (std::size_t k = 0; k < 3; ++k) out.colors[4 * v + k] = unorm8_to_float(std::uint8_t(c.colors.at[3 * v + k]));
      out.colors[4 * v + 3] = 1.0f;
    }
  }
  return Status::success();
}

// The half-edge records of version 2.x: next, to-vertex and face of each.
class HalfedgeTable {
 public:
  HalfedgeTable(const Data& d, std::uint64_t count) : d_(d), count_(count) {}
  std::uint64_t size() const { return count_; }
  std::int64_t next(std::uint64_t h) const { return at(3 * h); }
  std::int64_t to(std::uint64_t h) const { return at(3 * h + 1); }
  std::int64_t face(std::uint64_t h) const { return at(3 * h + 2); }

 private:
  std::int64_t at(std::uint64_t i) const { return signed_le(d_.at + i * d_.bytes, d_.bytes); }
  Data d_;
  std::uint64_t count_;
};

// Every half-edge's and vertex's index in range: to-vertices name vertices,
// next half-edges half-edges (or none), faces faces (or none).
Status check_halfedge_ranges(const Header& h, const Chunks& c, const HalfedgeTable& he) {
  const auto in = [](std::int64_t x, std::int64_t lo, std::uint64_t end) { return x >= lo && (x < 0 || std::uint64_t(x) < end); };
  for (std::uint64_t i = 0; i < he.size(); ++i) {
    if (!in(he.to(i), 0, h.vertices))
      return Status::error("half-edge " + num(i) + " ends at vertex " + std::to_string(he.to(i)) + ", but the file has " +
                           num(h.vertices) + " vertices");
    if (!in(he.next(i), -1, he.size()))
      return Status::error("half-edge " + num(i) + " is followed by half-edge " + std::to_string(he.next(i)) +
                           ", but the file has " + num(he.size()) + " half-edges");
    if (!in(he.face(i), -1, h.faces))
      return Status::error("half-edge " + num(i) + " names face " + std::to_string(he.face(i)) + ", but the file has " +
                           num(h.faces) + " faces");
  }
  if (c.vertex_halfedges.at)
    for (std::uint64_t v = 0; v < h.vertices; ++v) {
      const std::int64_t x = signed_le(c.vertex_halfedges.at + v * c.vertex_halfedges.bytes, c.vertex_halfedges.bytes);
      if (!in(x, -1, he.size()))
        return Status::error("vertex " + num(v) + " names half-edge " + std::to_string(x) + ", but the file has " +
                             num(he.size()) + " half-edges");
    }
  return Status::success();
}

// Faces of version 2.x: each face's half-edge, then next half-edges until
// the first comes again, each on that face and starting where the one
// before ends; the corners are the to-vertices in that order (OpenMesh's
// face-vertex circulator). Each half-edge is visited once.
Status read_halfedge_faces(const Header& h, const Chunks& c, Mesh& out) {
  if (h.faces > 0 && (!c.faces.at || !c.halfedges.at))
    return Status::error("the .om file has " + num(h.faces) + " faces but no " +
                         (c.faces.at ? "half-edge" : "face") + " topology");
  const HalfedgeTable he(c.halfedges, c.halfedges.at ? 2 * h.edges : 0);
  if (Status s = check_halfedge_ranges(h, c, he); !s) return s;
  std::vector<std::uint8_t> visited(std::size_t(he.size()), 0);
  std::vector<std::uint32_t> corners;
  for (std::uint64_t f = 0; f < h.faces; ++f) {
    const std::int64_t first = signed_le(c.faces.at + f * c.faces.bytes, c.faces.bytes);
    if (first < 0 || std::uint64_t(first) >= he.size())
      return Status::error("face " + num(f) + " names half-edge " + std::to_string(first) + ", but the file has " +
                           num(he.size()) + " half-edges");
    corners.clear();
    std::int64_t e = first;
    do {
      const std::uint64_t i = std::uint64_t(e);
      if (he.face(i) != std::int64_t(f) || visited[i])
        return Status::error("face " + num(f) + ": its half-edges do not close into a cycle of its own (half-edge " +
                             num(i) + ")");
      visited[i] = 1;
      const std::int64_t n = he.next(i);
      if (n < 0 || he.to(std::uint64_t(n) ^ 1) != he.to(i))
        return Status::error("face " + num(f) + ": half-edge " + num(i) + " is not followed by one that starts where it ends");
      corners.push_back(std::uint32_t(he.to(i)));
      e = n;
    } while (e != first);
    if (corners.size() < 3)
      return Status::error("face " + num(f) + " has " + num(corners.size()) + " corners (a face has at least 3)");
    add_face(out, corners.data(), corners.size(), std::uint32_t(f));
  }
  for (std::uint64_t i = 0; i < visited.size(); ++i)
    if (he.face(i) >= 0 && !visited[i])
      return Status::error("half-edge " + num(i) + " names face " + std::to_string(he.face(i)) +
                           ", but that face's cycle does not hold it");
  return Status::success();
}

// Faces before version 2.0: vertex index lists (Scanner::index_faces).
Status read_index_faces(const Header& h, const Chunks& c, Mesh& out) {
  if (h.faces > 0 && !c.faces.at) return Status::error("the .om file has " + num(h.faces) + " faces but no face chunk");
  const char* p = c.faces.at;
  const unsigned bytes = c.faces.bytes;
  std::vector<std::uint32_t> corners;
  for (std::uint64_t f = 0; f < h.faces; ++f) {
    std::size_t count = h.kind == 'T' ? 3 : 4;
    if (h.kind == 'P') {
      count = std::size_t(unsigned_le(p, 2));
      p += 2;
    }
    corners.resize(count);
    for (std::size_t k = 0; k < count; ++k, p += bytes) {
      const std::uint64_t v = unsigned_le(p, bytes);
      if (v >= h.vertices)
        return Status::error("face " + num(f) + " uses vertex index " + num(v) + ", but the file has " +
                             num(h.vertices) + " vertices");
      corners[k] = std::uint32_t(v);
    }
    add_face(out, corners.data(), count, std::uint32_t(f));
  }
  return Status::success();
}

}  // namespace

Status load_om(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  const Status result = guarded_read(".om", out, [&]() -> Status {
    FileData file;
    if (Status s = file.open(path); !s) return s;
    const std::string_view bytes = file.view();
    Header header;
    if (Status s = read_header(bytes, limits, header); !s) return s;
    Chunks chunks;
    Warnings found;
    if (Status s = Scanner(bytes, header, chunks, found).run(); !s) return s;
    if (chunks.face_colors) found.push_back("face colours ignored (litbake reads vertex colours)");
    out.counts.file_vertices = std::size_t(header.vertices);
    out.counts.file_faces = std::size_t(header.faces);
    if (Status s = read_vertices(header, chunks, out); !s) return s;
    const Status faces = header.halfedge_faces() ? read_halfedge_faces(header, chunks, out)
                                                 : read_index_faces(header, chunks, out);
    if (!faces) return faces;
    if (out.triangles.empty() && out.vertex_count() > 0) found.push_back("the file has vertices but no faces");
    if (Status s = validate_mesh(out); !s) return s;
    out.read_files = {path};
    warnings.insert(warnings.end(), found.begin(), found.end());
    return Status::success();
  });
  if (!result) out = Mesh{};
  return result;
}

}  // namespace litbake::detail

// io/stl_read.cpp: the STL reader (ascii and binary), written by hand
// (docs/hand-written.md).
//
// STL stores three positions per facet and no connectivity; vertices with
// equal positions are welded (base/weld.h: bit-identical floats, -0 == +0) so
// that smooth normals can be computed. Every facet is kept, degenerate ones
// included, and the file's facet normals are ignored: litbake computes
// per-vertex normals itself.
#include <litbake/mesh.h>

#include "base/file_data.h"
#include "base/memory.h"
#include "base/weld.h"
#include "io/load_shared.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace litbake {
namespace {

using detail::FileData;
using detail::is_binary_byte;
using detail::is_space;
using detail::printable;
using detail::shorten;

// Welds while reading: each position is stored once, in the order it first
// appears (the weld rule of base/weld.h).
class Welder {
 public:
  explicit Welder(Mesh& m, std::size_t expected_facets) : m_(m) { map_.reserve(expected_facets); }

  std::uint32_t add(const float p[3]) {
    const auto [it, inserted] = map_.try_emplace(detail::position_key(p), std::uint32_t(m_.positions.size() / 3));
    if (inserted) m_.positions.insert(m_.positions.end(), p, p + 3);
    return it->second;
  }

 private:
  Mesh& m_;
  std::unordered_map<detail::PositionKey, std::uint32_t, detail::PositionKeyHash> map_;
};

// Adds one facet; false if a coordinate is NaN or infinite.
bool add_facet(Mesh& m, Welder& w, const float v[9], std::uint32_t facet) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(v[i])) return false;
  std::uint32_t idx[3];
  for (int i = 0; i < 3; ++i) idx[i] = w.add(v + 3 * i);
  if (detail::has_repeated_index(idx, 3)) ++m.counts.repeated_index_faces;
  m.triangles.insert(m.triangles.end(), idx, idx + 3);
  m.triangle_source.push_back(facet);
  return true;
}

std::string non_finite(std::size_t facet) {
  return "facet " + std::to_string(facet) + " has a non-finite vertex coordinate";
}

// The file starts with the keyword "solid" (any case), after blanks and line
// breaks (space, \t, \r, \n), and a white-space byte or the end follows it.
bool starts_with_solid(std::string_view d) {
  std::size_t i = 0;
  while (i < d.size() && (d[i] == ' ' || d[i] == '\t' || d[i] == '\r' || d[i] == '\n')) ++i;
  if (d.size() - i < 5) return false;
  for (int k = 0; k < 5; ++k)
    if (std::tolower(static_cast<unsigned char>(d[i + k])) != "solid"[k]) return false;
  return d.size() - i == 5 || is_space(d[i + 5]);
}

// For messages: what a binary STL header's facet count says against what
// the file's size holds ("header says 5 facets but the file holds 4 (284
// bytes)").
std::string count_mismatch(std::size_t size, std::uint32_t n) {
  const std::size_t held = size < 84 ? 0 : (size - 84) / 50;
  return "header says " + std::to_string(n) + (n == 1 ? " facet" : " facets") + " but the file holds " +
         std::to_string(held) + " (" + std::to_string(size) + " bytes)";
}

Status weld_facet_by_facet(std::string_view d, std::uint32_t n, Mesh& m);

// The `n` binary facets of `d` (little-endian, as the host) welded in
// parallel (base/weld.h's weld_in_order: the vertices and triangles
// add_facet gives, facet by facet); returns n, or the first facet with a
// non-finite coordinate.
std::size_t weld_binary(std::string_view d, std::uint32_t n, Mesh& m) {
  const std::size_t corners = 3 * std::size_t(n);
  detail::reserve_huge(m.triangles, corners);
  m.triangles.resize(corners);
  const detail::RecordPositions in{reinterpret_cast<const unsigned char*>(d.data()) + 84 + 12, 50, 3, 12};
  if (const std::size_t bad = detail::weld_in_order(in, corners, m.triangles.data(), m.positions); bad < corners)
    return bad / 3;
  detail::reserve_huge(m.triangle_source, n);
  m.triangle_source.resize(n);
  m.counts.repeated_index_faces = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 1 << 16), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& b, std::size_t repeated) {
        for (std::size_t f = b.begin(); f < b.end(); ++f) {
          m.triangle_source[f] = std::uint32_t(f);
          repeated += detail::has_repeated_index(&m.triangles[3 * f], 3);
        }
        return repeated;
      },
      std::plus<>());
  return n;
}

// 80-byte header, facet count, then `n` 50-byte facets (normal, three
// vertices, attribute word), little-endian.
Status load_binary(std::string_view d, std::uint32_t n, Mesh& m, Warnings& warnings, const LoadLimits& limits) {
  const std::uint64_t expected = 84 + 50ull * n;
  if (d.size() < expected)
    return Status::error("truncated binary STL: " + std::to_string((d.size() - 84) / 50) + " of " +
                         std::to_string(n) + " facets read");
  // Whole facets past the count are named as such: a header's count too
  // small is the likely cause, and those facets are not read.
  const auto facet_count = [](std::uint64_t k) { return std::to_string(k) + (k == 1 ? " facet" : " facets"); };
  if (const std::uint64_t extra = d.size() - expected; d.size() > expected && extra % 50 == 0)
    warnings.push_back("binary STL header says " + facet_count(n) + " but the file holds " +
                       facet_count(n + extra / 50) + " (" + std::to_string(d.size()) + " bytes); only the first " +
                       std::to_string(n) + " were read");
  else if (d.size() > expected)
    warnings.push_back(std::to_string(extra) + " bytes after the last binary STL facet were ignored");
  if (n > limits.max_faces)
    return Status::error("binary STL claims " + std::to_string(n) + " facets, more than the limit of " +
                         std::to_string(limits.max_faces));
  if (std::endian::native == std::endian::little && 3 * std::size_t(n) < detail::kWeldInOrderMax) {
    if (const std::size_t bad = weld_binary(d, n, m); bad < n) return Status::error(non_finite(bad));
  } else if (Status s = weld_facet_by_facet(d, n, m); !s) {
    return s;
  }
  m.counts.file_faces = n;
  m.counts.file_vertices = 3 * std::size_t(n);
  return Status::success();
}

// The `n` binary facets of `d` welded facet by facet (add_facet), in file
// order.
Status weld_facet_by_facet(std::string_view d, std::uint32_t n, Mesh& m) {
  m.triangles.reserve(3 * std::size_t(n));
  m.triangle_source.reserve(n);
  Welder w(m, n);
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* rec = d.data() + 84 + 50 * std::size_t(f);
    float v[9];
    std::memcpy(v, rec + 12, sizeof v);  // skip the facet normal; little-endian floats
    if constexpr (std::endian::native == std::endian::big)
      for (float& x : v) {
        std::uint32_t b;
        std::memcpy(&b, &x, 4);
        b = __builtin_bswap32(b);
        std::memcpy(&x, &b, 4);
      }
    if (!add_facet(m, w, v, f)) return Status::error(non_finite(f));
  }
  return Status::success();
}

// An ascii STL's words, separated by white space.
class Tokens {
 public:
  explicit Tokens(std::string_view d) : d_(d) {}
  bool next(std::string_view& t) {
    while (p_ < d_.size() && is_space(d_[p_])) ++p_;
    if (p_ >= d_.size()) return false;
    const std::size_t b = p_;
    while (p_ < d_.size() && !is_space(d_[p_])) ++p_;
    t = d_.substr(b, p_ - b);
    return true;
  }
  // "solid <name...>": a name may hold anything, up to the end of the line
  // ('\n', or '\r' for files with classic Mac line ends).
  std::string_view skip_line() {
    const std::size_t b = p_;
    while (p_ < d_.size() && d_[p_] != '\n' && d_[p_] != '\r') ++p_;
    return d_.substr(b, p_ - b);
  }

 private:
  std::string_view d_;
  std::size_t p_ = 0;
};

// Keywords match in any case ("SOLID", "Facet").
bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

bool parse_float(std::string_view t, float& v) {
  double d;  // via double: "1e39" is then +inf (caught), not a parse error
  if (!detail::parse_number(t, d)) return false;
  v = float(d);
  return true;
}

// solid / facet normal / outer loop / vertex x3 / endloop / endfacet /
// endsolid, keywords in any case; several solids are merged.
Status load_ascii(std::string_view d, Mesh& m, Warnings& warnings, const LoadLimits& limits) {
  Tokens tk(d);
  std::string_view t;
  Welder w(m, d.size() / 256);  // an ascii facet takes about 250 bytes
  std::size_t facet = 0, skipped = 0, solids = 0;
  bool in_facet = false;
  std::vector<float> verts;  // of the current facet; more than 3 happen (openscad's toomanyvertices.stl)
  while (tk.next(t)) {
    if (iequals(t, "solid") || iequals(t, "endsolid")) {
      if (iequals(t, "solid")) ++solids;
      const std::string_view name = tk.skip_line();
      if (std::any_of(name.begin(), name.end(), is_binary_byte))
        return Status::error("binary data in the '" + printable(t) +
                             "' line of an ascii STL (or a binary STL whose size does not match its facet count)");
    } else if (iequals(t, "facet")) {
      if (in_facet) return Status::error("facet " + std::to_string(facet) + " has no endfacet");
      in_facet = true;
      verts.clear();
    } else if (iequals(t, "normal")) {
      // The facet normal is ignored, but it must be three numbers.
      for (int k = 0; k < 3; ++k) {
        float v;
        if (!tk.next(t) || !parse_float(t, v))
          return Status::error("bad normal in facet " + std::to_string(facet));
      }
    } else if (iequals(t, "vertex")) {
      if (!in_facet) return Status::error("vertex outside a facet (after facet " + std::to_string(facet) + ")");
      for (int k = 0; k < 3; ++k) {
        float v;
        if (!tk.next(t)) return Status::error("truncated ascii STL: facet " + std::to_string(facet) + " ends early");
        if (!parse_float(t, v))
          return Status::error("bad vertex coordinate '" + shorten(t) + "' in facet " + std::to_string(facet));
        verts.push_back(v);
      }
      ++m.counts.file_vertices;
    } else if (iequals(t, "endfacet")) {
      if (!in_facet) return Status::error("endfacet without facet (after facet " + std::to_string(facet) + ")");
      in_facet = false;
      if (facet >= limits.max_faces)
        return Status::error("ascii STL has more than the limit of " + std::to_string(limits.max_faces) + " facets");
      if (verts.size() == 9) {
        if (!add_facet(m, w, verts.data(), std::uint32_t(facet))) return Status::error(non_finite(facet));
      } else {
        // Not a triangle: there is no telling which of its vertices are real,
        // so the facet is dropped (the corpus's counts in
        // ../shared/meshes/README.md do the same).
        ++skipped;
      }
      ++facet;
    } else if (iequals(t, "outer") || iequals(t, "loop") || iequals(t, "endloop")) {
      // structure only
    } else {
      if (std::any_of(t.begin(), t.end(), is_binary_byte))
        return Status::error("binary data in an ascii STL after facet " + std::to_string(facet) +
                             " (or a binary STL whose size does not match its facet count)");
      return Status::error("unexpected '" + shorten(t) + "' in ascii STL (facet " + std::to_string(facet) + ")");
    }
  }
  if (in_facet) return Status::error("truncated ascii STL: facet " + std::to_string(facet) + " has no endfacet");
  m.counts.file_faces = facet;
  m.counts.skipped_elements = skipped;
  if (skipped > 0)
    warnings.push_back(std::to_string(skipped) + " ascii STL facets without exactly 3 vertices were skipped");
  if (solids > 1) warnings.push_back("ascii STL has " + std::to_string(solids) + " solids; merged into one mesh");
  return Status::success();
}

// Which reading fits the file. STL has no magic number
// (https://en.wikipedia.org/wiki/STL_(file_format), after 3D Systems'
// StereoLithography Interface Specification, 1989), and many binary STLs
// start their free 80-byte header with "solid", so:
//   - binary if the facet count in bytes 80..83 accounts for the file size
//     exactly (84 + 50 * count);
//   - ascii if the text (after a UTF-8 byte order mark) starts with the
//     keyword "solid" and bytes 80..83 are text too: text bytes there make
//     the count at least 0x09000000, a binary STL of 7.5 GB or more, while a
//     binary STL's count below that has a control byte (its high byte);
//   - else binary if the file is larger than the count needs (the bytes
//     after the last facet are ignored with a warning) or if it is not text
//     (a truncated binary STL);
//   - else neither fits, and the message says why in numbers: a "solid"
//     header whose binary count the size does not fit, or text without
//     "solid".
struct Layout {
  enum Kind { binary, ascii, neither } kind = neither;
  std::uint32_t facets = 0;  // binary: the header's count
  std::string_view text;     // ascii: the data after a byte order mark
  std::string reason;        // neither: the message
};

Layout classify(std::string_view data) {
  Layout l;
  if (detail::has_utf16_bom(data)) {
    l.reason = "UTF-16 text (it starts with a UTF-16 byte order mark); an ascii STL must be ASCII or UTF-8";
    return l;
  }
  std::string_view text = data;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte order mark
  const bool solid = starts_with_solid(text);
  if (data.size() < 84) {
    if (solid) {
      l.kind = Layout::ascii;
      l.text = text;
    } else {
      l.reason = "not an STL file: " + std::to_string(data.size()) +
                 " bytes, too short for a binary STL (84 bytes or more), and no 'solid' keyword (ascii STL)";
    }
    return l;
  }
  std::uint32_t n;
  std::memcpy(&n, data.data() + 80, 4);
  if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
  const std::uint64_t binary_size = 84 + 50ull * n;
  const std::string_view count_bytes = data.substr(80, 4);
  const bool count_is_text = std::none_of(count_bytes.begin(), count_bytes.end(), is_binary_byte);
  if (solid && count_is_text && data.size() != binary_size) {
    l.kind = Layout::ascii;
    l.text = text;
  } else if (data.size() >= binary_size || (!solid && !count_is_text)) {
    // The count fits, with bytes to spare or none; or binary bytes without
    // "solid", too short for the count: load_binary says "truncated binary
    // STL: M of N facets read".
    l.kind = Layout::binary;
    l.facets = n;
  } else if (solid) {
    // "solid", then a binary count that the size does not fit: binary, but
    // the header or the file is wrong, and reading it as ascii would find
    // no facets.
    l.reason = "binary STL " + count_mismatch(data.size(), n);
  } else {
    l.reason = "not an STL file: text without the 'solid' keyword of an ascii STL, and as a binary STL its " +
               count_mismatch(data.size(), n);
  }
  return l;
}

Status load(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  FileData file;
  if (Status s = file.open(path); !s) return s;
  const std::string_view data = file.view();
  if (data.empty()) return Status::error("empty file");
  Mesh m;
  Status s;
  switch (const Layout layout = classify(data); layout.kind) {
    case Layout::binary: s = load_binary(data, layout.facets, m, warnings, limits); break;
    case Layout::ascii: s = load_ascii(layout.text, m, warnings, limits); break;
    case Layout::neither: return Status::error(layout.reason);
  }
  if (!s) return s;
  if (m.vertex_count() > limits.max_vertices)
    return Status::error("STL has " + std::to_string(m.vertex_count()) + " distinct vertices, more than the limit of " +
                         std::to_string(limits.max_vertices));
  if (Status v = validate_mesh(m); !v) return v;
  m.read_files = {path};
  out = std::move(m);
  return Status::success();
}

}  // namespace

Status load_stl(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return detail::guarded_read("STL", out, [&] { return load(path, out, warnings, limits); });
}

}  // namespace litbake

// io/off_read.cpp: the OFF reader ([ST][C][N]OFF: OFF, COFF, NOFF, CNOFF...),
// written by hand (docs/hand-written.md).
//
// OFF is read line by line: face lines may carry a colour after their
// indices, and vertex lines a colour after their coordinates, so where a
// record ends matters. '#' starts a comment anywhere on a line (CGAL files
// have leading comment blocks and trailing "#red" notes).
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "io/load_shared.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {
namespace {

using detail::FileData;
using detail::is_binary_byte;
using detail::is_space;
using detail::parse_number;
using detail::shorten;

// Yields the tokens of each non-empty line, comments removed. A lone '\r'
// (the "2\r20" in the corpus's assimp/OFF/invalid.off) is white space, not a
// line break, except in a file without any '\n': there '\r' ends the lines
// (classic Mac OS line ends). A token holding a byte no text holds (a C0
// control other than white space, or DEL: NUL padding, binary data) stops
// the reading with error() saying which line.
class Lines {
 public:
  explicit Lines(std::string_view data) : data_(data) {
    if (data_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
    if (data_.find('\n') == std::string_view::npos && data_.find('\r') != std::string_view::npos) eol_ = '\r';
  }

  bool next(std::vector<std::string_view>& tokens) {
    if (!error_.ok) return false;
    while (pos_ < data_.size()) {
      std::size_t eol = data_.find(eol_, pos_);
      if (eol == std::string_view::npos) eol = data_.size();
      std::string_view line = data_.substr(pos_, eol - pos_);
      pos_ = eol + 1;
      ++line_;
      if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
      tokens.clear();
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        std::size_t j = i;
        for (; j < line.size() && !is_space(line[j]); ++j)
          if (is_binary_byte(line[j])) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "0x%02x", unsigned(static_cast<unsigned char>(line[j])));
            error_ = Status::error("line " + std::to_string(line_) + ": binary data (byte " + hex +
                                   ") in a text OFF file");
            return false;
          }
        if (j > i) tokens.push_back(line.substr(i, j - i));
        i = j;
      }
      if (!tokens.empty()) return true;
    }
    return false;
  }
  std::size_t bytes_left() const { return pos_ < data_.size() ? data_.size() - pos_ : 0; }
  // Set when next() stopped at binary data; success otherwise.
  const Status& error() const { return error_; }
  // error() if set, else `message`: what a caller reports when next() fails.
  Status fail(std::string message) const { return error_.ok ? Status::error(std::move(message)) : error_; }
  std::size_t line() const { return line_; }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;  // lines consumed so far: the last one next() returned
  char eol_ = '\n';
  Status error_ = Status::success();
};

// What the keyword's prefixes declare for every vertex line.
struct Keyword {
  bool color = false, normal = false, texture = false;  // C, N, ST
};

// [ST][C][N]OFF; 4OFF / nOFF (other dimensions) are not meshes we can bake.
Status parse_keyword(std::string_view tok, Keyword& k) {
  std::string_view prefix = tok.substr(0, tok.size() - 3);
  if (prefix.substr(0, 2) == "ST") {
    k.texture = true;
    prefix.remove_prefix(2);
  }
  for (char c : prefix) {
    if (c == 'C' && !k.color) {
      k.color = true;
    } else if (c == 'N' && !k.normal) {
      k.normal = true;
    } else {
      // Appended piecewise: `"'" + std::string` trips GCC 12's bogus -Wrestrict.
      std::string msg = c == '4' || c == 'n' ? "OFF of another dimension is not supported: "
                                             : "unknown OFF keyword: ";
      msg += shorten(tok);
      return Status::error(msg);
    }
  }
  return Status::success();
}

bool ends_with_off(std::string_view t) { return t.size() >= 3 && t.substr(t.size() - 3) == "OFF"; }

struct OffHeader {
  Keyword keyword;
  std::uint64_t vertices = 0, faces = 0;
};

// Stage 1: the keyword line and the counts (on the keyword's line or the
// next), checked against the limits and against what the bytes left can hold
// before anything is allocated ("0 0 0\n" is the shortest vertex line, "0\n"
// the shortest face).
Status read_header(Lines& lines, const LoadLimits& limits, OffHeader& h, Warnings& warnings) {
  std::vector<std::string_view> tok;
  if (!lines.next(tok)) return lines.fail("OFF file has no header (only comments or blanks)");
  std::vector<std::string_view> counts;
  if (ends_with_off(tok[0])) {
    if (Status s = parse_keyword(tok[0], h.keyword); !s) return s;
    if (tok.size() > 1 && tok[1] == "BINARY") return Status::error("binary OFF is not supported");
    counts.assign(tok.begin() + 1, tok.end());  // counts may share the keyword's line
  } else {
    std::uint64_t probe;
    if (!parse_number(tok[0], probe)) return Status::error("not an OFF file (no OFF keyword)");
    warnings.push_back("OFF file has no OFF keyword; reading it as plain OFF");
    counts = tok;
  }
  if (counts.empty()) {
    if (!lines.next(tok)) return lines.fail("OFF header has no vertex and face counts");
    counts = tok;
  }
  std::uint64_t& nv = h.vertices;
  std::uint64_t& nf = h.faces;
  if (counts.size() < 2 || !parse_number(counts[0], nv) || !parse_number(counts[1], nf))
    return Status::error("bad OFF counts line (expected 'vertices faces edges')");

  const std::size_t left = lines.bytes_left();
  if (nv > limits.max_vertices || nv > 0xffffffffu)
    return Status::error("OFF header claims " + std::to_string(nv) + " vertices, more than the limit of " +
                         std::to_string(std::min<std::uint64_t>(limits.max_vertices, 0xffffffffu)));
  if (nf > limits.max_faces)
    return Status::error("OFF header claims " + std::to_string(nf) + " faces, more than the limit of " +
                         std::to_string(limits.max_faces));
  if (nv > left / 6 + 1 || nf > left / 2 + 1 || (nv + nf) > left / 2 + 1)
    return Status::error("OFF header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                         " faces, but the " + std::to_string(left) + " bytes after it cannot hold them");
  return Status::success();
}

// Colours as written, scaled once the whole file is seen.
struct RawColors {
  std::vector<float> rgba;       // 4 per vertex
  std::vector<bool> alpha_given;
  float max = 0;
};

// One COFF vertex line's colour: the `rest` values from tok[first] on, 3 or
// 4 of them.
Status read_vertex_color(const std::vector<std::string_view>& tok, std::size_t first, std::size_t rest,
                         std::size_t v, RawColors& colors) {
  if (rest != 3 && rest != 4)
    return Status::error("COFF vertex " + std::to_string(v) + " has " + std::to_string(rest) +
                         " colour values, expected 3 or 4");
  for (std::size_t k = 0; k < rest; ++k) {
    double c;
    if (!parse_number(tok[first + k], c))
      return Status::error("bad colour '" + shorten(tok[first + k]) + "' in vertex " + std::to_string(v));
    colors.rgba[4 * v + k] = float(c);
    colors.max = std::max(colors.max, float(c));
  }
  colors.alpha_given[v] = rest == 4;
  return Status::success();
}

// CGAL writes 0..255 integers, Geomview 0..1 floats; one rule per file, so a
// (1, 1, 1) among 0..255 colours stays nearly black, as written. Missing
// alpha is 1.
std::vector<float> scale_colors(const RawColors& raw, std::size_t nv) {
  const float scale = raw.max > 1.0f ? 1.0f / 255.0f : 1.0f;
  std::vector<float> colors(4 * nv);
  for (std::size_t v = 0; v < nv; ++v) {
    for (int k = 0; k < 3; ++k) colors[4 * v + k] = raw.rgba[4 * v + k] * scale;
    colors[4 * v + 3] = raw.alpha_given[v] ? raw.rgba[4 * v + 3] * scale : 1.0f;
  }
  return colors;
}

// Stage 2: the vertex lines: position, [normal], [colour], [texture
// coordinates, ignored]. Fills m's positions, normals and colours.
Status read_vertices(Lines& lines, const OffHeader& h, Mesh& m, Warnings& warnings) {
  const Keyword& kw = h.keyword;
  const std::size_t nv = std::size_t(h.vertices);
  m.counts.file_vertices = nv;
  m.positions.resize(3 * nv);
  if (kw.normal) m.normals.resize(3 * nv);
  RawColors raw;
  if (kw.color) {
    raw.rgba.resize(4 * nv);
    raw.alpha_given.resize(nv);
  }
  std::size_t extra_vertex_values = 0;

  const std::size_t fixed = 3 + (kw.normal ? 3 : 0);
  const std::size_t tex = kw.texture ? 2 : 0;
  std::vector<std::string_view> tok;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!lines.next(tok))
      return lines.fail("truncated OFF: " + std::to_string(v) + " of " + std::to_string(nv) + " vertices read");
    if (tok.size() < fixed + tex)
      return Status::error("vertex " + std::to_string(v) + " has " + std::to_string(tok.size()) + " values, expected " +
                           std::to_string(fixed + tex) + " or more");
    double val[7];
    for (std::size_t i = 0; i < fixed; ++i)
      if (!parse_number(tok[i], val[i]))
        return Status::error("bad number '" + shorten(tok[i]) + "' in vertex " + std::to_string(v));
    for (int k = 0; k < 3; ++k) {
      const float c = float(val[k]);
      if (!std::isfinite(c))
        return Status::error("vertex " + std::to_string(v) + " has a non-finite coordinate (" + shorten(tok[k]) + ")");
      m.positions[3 * v + k] = c;
    }
    if (kw.normal) {
      float* n = &m.normals[3 * v];
      for (int k = 0; k < 3; ++k) n[k] = float(val[3 + k]);
      if (!usable_normal(n)) ++m.counts.invalid_normals;
    }
    const std::size_t rest = tok.size() - fixed - tex;  // the colour's values, or undeclared ones
    if (kw.color) {
      if (Status s = read_vertex_color(tok, fixed, rest, v, raw); !s) return s;
    } else if (rest > 0) {
      ++extra_vertex_values;
    }
  }
  if (kw.color) m.colors = scale_colors(raw, nv);
  if (extra_vertex_values > 0)
    warnings.push_back(std::to_string(extra_vertex_values) +
                       " OFF vertex lines carry values the header does not declare (ignored)");
  return Status::success();
}

// Stage 3: the face lines: a vertex count, that many indices, and an
// optional face colour (ignored). Appends m's triangles.
Status read_faces(Lines& lines, const OffHeader& h, Mesh& m, Warnings& warnings) {
  const std::uint64_t nv = h.vertices, nf = h.faces;
  m.triangles.reserve(3 * std::size_t(nf));
  m.triangle_source.reserve(std::size_t(nf));
  std::vector<std::string_view> tok;
  std::vector<std::uint32_t> poly;
  std::size_t colored_faces = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    if (!lines.next(tok))
      return lines.fail("truncated OFF: " + std::to_string(f) + " of " + std::to_string(nf) + " faces read");
    std::size_t k;
    if (!parse_number(tok[0], k))
      return Status::error("bad vertex count '" + shorten(tok[0]) + "' in face " + std::to_string(f));
    if (tok.size() - 1 < k)
      return Status::error("face " + std::to_string(f) + " declares " + std::to_string(k) + " vertices but lists " +
                           std::to_string(tok.size() - 1));
    poly.clear();
    for (std::size_t i = 0; i < k; ++i) {
      std::int64_t idx;
      if (!parse_number(tok[1 + i], idx))
        return Status::error("bad vertex index '" + shorten(tok[1 + i]) + "' in face " + std::to_string(f));
      if (idx < 0 || std::uint64_t(idx) >= nv)
        return Status::error("face " + std::to_string(f) + " uses vertex index " + std::to_string(idx) +
                             ", but the file has " + std::to_string(nv) + " vertices");
      poly.push_back(std::uint32_t(idx));
    }
    if (tok.size() > 1 + k) ++colored_faces;  // face colour: not a vertex attribute, ignored
    ++m.counts.file_faces;
    detail::add_face(m, poly.data(), k, std::uint32_t(f));
  }
  if (colored_faces > 0)
    warnings.push_back(std::to_string(colored_faces) + " OFF faces carry a face colour (ignored)");
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) +
                       " OFF faces with fewer than 3 vertices (points or lines) were skipped");
  return Status::success();
}

Status load(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  FileData file;
  if (Status s = file.open(path); !s) return s;
  const std::string_view data = file.view();
  if (data.empty()) return Status::error("empty file");
  if (detail::has_utf16_bom(data))
    return Status::error("UTF-16 text (it starts with a UTF-16 byte order mark); an OFF file must be ASCII or UTF-8");
  Lines lines(data);
  OffHeader h;
  if (Status s = read_header(lines, limits, h, warnings); !s) return s;
  Mesh m;
  if (Status s = read_vertices(lines, h, m, warnings); !s) return s;
  if (Status s = read_faces(lines, h, m, warnings); !s) return s;
  std::vector<std::string_view> tok;
  std::size_t trailing = 0;
  while (lines.next(tok)) ++trailing;
  if (trailing > 0)
    warnings.push_back(std::to_string(trailing) + " line(s) after the " + std::to_string(h.faces) +
                       " declared faces were ignored");
  // Binary data after the last declared face (NUL padding) is not part of
  // the mesh: ignored like other trailing lines.
  if (!lines.error().ok)
    warnings.push_back("binary data after the " + std::to_string(h.faces) + " declared faces (from line " +
                       std::to_string(lines.line()) + ") was ignored");
  if (Status v = validate_mesh(m); !v) return v;
  m.read_files = {path};
  out = std::move(m);
  return Status::success();
}

}  // namespace

Status load_off(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return detail::guarded_read("OFF", out, [&] { return load(path, out, warnings, limits); });
}

}  // namespace litbake

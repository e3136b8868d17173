// io/obj_read.cpp: the OBJ + MTL reader, through tinyobjloader (its float
// build, target tinyobjloader::tinyobjloader).
//
// tinyobjloader gives positions, normals, per-`v` colours and per-face
// materials; litbake triangulates the polygons itself (tinyobjloader's own
// triangulation is a fan, wrong for concave polygons) and maps MTL terms to
// OpenGL's material (see mesh.h: Ka, Kd, Ks, Ke, Ns clamped to [0, 128], d).
//
// tinyobjloader reads whatever it cannot parse as a default (a word or "nan"
// as 0, an index of 4294967299 as 3, a colour term of one value as r 0 0), so
// litbake checks the raw lines beside it (scan_obj_lines, check_mtl). Both
// look at the same bytes split the same way: the rules below are
// tinyobjloader 2.0.0rc10's (tiny_obj_loader.h: safeGetline, IS_SPACE,
// tryParseDouble, parseReal, parseTriple, fixIndex, LoadObj, LoadMtl).
// docs/robustness.md lists what is checked.
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "base/side_file.h"
#include "io/load_shared.h"
#include "io/triangulate.h"

#include <tiny_obj_loader.h>

#include <sys/stat.h>

#include <tbb/task_group.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <istream>
#include <limits>
#include <map>
#include <new>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {
namespace {

glm::vec4 rgba(const tinyobj::real_t* c, float alpha) { return glm::vec4(c[0], c[1], c[2], alpha); }

// tinyobjloader reads bytes as ASCII; a UTF-16 file would parse as nothing.
Status check_encoding(std::string_view bytes) {
  if (bytes.size() >= 2) {
    const unsigned char b0 = static_cast<unsigned char>(bytes[0]), b1 = static_cast<unsigned char>(bytes[1]);
    if ((b0 == 0xFF && b1 == 0xFE) || (b0 == 0xFE && b1 == 0xFF))
      return Status::error("UTF-16 encoded OBJ is not supported (convert it to UTF-8 or ASCII)");
  }
  return Status::success();
}

// A UTF-8 byte order mark is not part of the first line: tinyobjloader would
// read "\xEF\xBB\xBFmtllib a.mtl" or "\xEF\xBB\xBFv 1 2 3" as an unknown
// statement and drop it. Both readers get the bytes after it.
std::string_view without_utf8_bom(std::string_view bytes) {
  if (bytes.size() >= 3 && bytes.substr(0, 3) == "\xEF\xBB\xBF") bytes.remove_prefix(3);
  return bytes;
}

// tinyobjloader's warning or error text, one entry per non-empty line
// (trailing '\r' and spaces removed).
void split_warnings(const std::string& text, Warnings& out) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out.push_back(line);
    start = end + 1;
  }
}

// The lines of an OBJ or MTL file as tinyobjloader's safeGetline splits
// them: a line ends at "\r\n", at a lone '\r' or at '\n', and the end of the
// data ends the last line (no empty line after a final line end). Lines are
// numbered from 1 as tinyobjloader numbers them in its messages.
class TinyObjLines {
 public:
  explicit TinyObjLines(std::string_view data) : d_(data) {
    next_lf_ = find('\n', 0);
    next_cr_ = find('\r', 0);
  }

  bool next(std::string_view& line) {
    if (pos_ >= d_.size()) return false;
    if (next_lf_ < pos_) next_lf_ = find('\n', pos_);
    if (next_cr_ < pos_) next_cr_ = find('\r', pos_);
    const std::size_t end = std::min(next_lf_, next_cr_);
    line = d_.substr(pos_, end - pos_);
    pos_ = end + 1;
    if (end < d_.size() && d_[end] == '\r' && pos_ < d_.size() && d_[pos_] == '\n') ++pos_;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }  // of the line `next` gave last
  std::size_t offset() const { return pos_; }      // of the next line

 private:
  std::size_t find(char c, std::size_t from) const {
    const void* p = std::memchr(d_.data() + from, c, d_.size() - from);
    return p ? std::size_t(static_cast<const char*>(p) - d_.data()) : d_.size();
  }

  std::string_view d_;
  std::size_t pos_ = 0, number_ = 0;
  std::size_t next_lf_ = 0, next_cr_ = 0;
};

// The number of the line that holds byte `offset` of `data`.
std::size_t line_of(std::string_view data, std::size_t offset) {
  TinyObjLines lines(data);
  std::string_view line;
  while (lines.next(line) && lines.offset() <= offset) {
  }
  return lines.number();
}

std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

// A NUL byte ends tinyobjloader's view of a line (it reads the line as a C
// string), so "v 1 0\0 5" would read as (1, 0, 0) and "\0f 1 2 3" as nothing.
// A text file has none: the first is an error naming its line.
Status check_no_nul(std::string_view data) {
  const void* nul = std::memchr(data.data(), '\0', data.size());
  if (!nul) return Status::success();
  const std::size_t at = std::size_t(static_cast<const char*>(nul) - data.data());
  return Status::error(line_prefix(line_of(data, at)) + "NUL byte (a text file has none)");
}

// tinyobjloader's separator between tokens (IS_SPACE): space and tab only.
bool obj_space(char c) { return c == ' ' || c == '\t'; }

// The next token of `s` from `i` on (space and tab separate tokens; empty at
// the end), `i` moved past it.
std::string_view next_token(std::string_view s, std::size_t& i) {
  while (i < s.size() && obj_space(s[i])) ++i;
  const std::size_t b = i;
  while (i < s.size() && !obj_space(s[i])) ++i;
  return s.substr(b, i - b);
}

// What a number token is, read the way tinyobjloader's tryParseDouble and a
// cast to float read it.
enum class Real {
  ok,            // tinyobjloader reads its value (within a float's rounding)
  not_a_number,  // e.g. "blah", "1-2", "1e", "1,5", ".": read as 0 or as a prefix
  non_finite,    // "nan", "inf", "1.#IND": not numbers to tinyobjloader either (read as 0)
  beyond_float,  // "1e39", "1e2147483648": infinite as a float, or read as 0 (exponent overflow)
  unreadable,    // over 100 digits or an exponent outside -300..300: see check_real
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Whether a token that is not a number looks like a NaN or infinity as C
// libraries print them ("nan", "-inf", "Infinity", MSVC's "1.#IND").
bool looks_non_finite(std::string_view t) {
  std::string low(t);
  for (char& c : low) c = char(std::tolower(static_cast<unsigned char>(c)));
  return low.find("nan") != std::string::npos || low.find("inf") != std::string::npos ||
         low.find("#ind") != std::string::npos;
}

// `t` against tryParseDouble's grammar, the whole token:
//   [+-] ( digits [ "." digits ] | "." digits ) [ (e|E) [+-] digits ]
// (tryParseDouble stops at the first byte outside it and keeps the prefix, or
// fails and leaves the default 0). Within the grammar its arithmetic
// (mantissa in a double, times pow(5, e), ldexp by e) is within a double's
// rounding of the true value while the token has at most 100 digits and an
// exponent within -300..300 (mantissa and pow(5, e) stay far inside double
// range); beyond that it can overflow to inf or NaN, underflow a 0.1 to 0,
// or wrap its int exponent, so such tokens are `unreadable`. Values at or
// beyond FLT_MAX's rounding boundary are `beyond_float`.
Real check_real(std::string_view t) {
  std::size_t i = 0;
  const std::size_t n = t.size();
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  long lead = 0;  // decimal exponent of the first non-zero digit, before the exponent part
  bool nonzero = false;
  for (; i < n && is_digit(t[i]); ++i, ++digits) {
    if (nonzero) ++lead;
    else if (t[i] != '0') nonzero = true;
  }
  if (i < n && t[i] == '.') {
    ++i;
    long frac_pos = 0;
    for (; i < n && is_digit(t[i]); ++i, ++digits) {
      ++frac_pos;
      if (!nonzero && t[i] != '0') {
        nonzero = true;
        lead = -frac_pos;
      }
    }
  }
  if (digits == 0) return looks_non_finite(t) ? Real::non_finite : Real::not_a_number;
  long exponent = 0;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    bool negative = false;
    if (i < n && (t[i] == '+' || t[i] == '-')) negative = t[i++] == '-';
    const std::size_t first = i;
    for (; i < n && is_digit(t[i]); ++i)
      if (exponent < 1000000) exponent = exponent * 10 + (t[i] - '0');
    if (i == first) return Real::not_a_number;
    if (negative) exponent = -exponent;
  }
  if (i != n) return looks_non_finite(t) ? Real::non_finite : Real::not_a_number;
  const long magnitude = lead + exponent;  // the value lies in [10^magnitude, 10^(magnitude + 1))
  if (nonzero && magnitude >= 39) return Real::beyond_float;  // >= 1e39 > FLT_MAX (3.4e38)
  if (digits > 100 || exponent > 300 || exponent < -300) return Real::unreadable;
  if (nonzero && magnitude == 38) {
    // Between 1e38 and 1e39: the cast to float gives inf from the midpoint
    // between FLT_MAX and 2^128 on (round to nearest, ties to even).
    const char* b = t.data() + (t[0] == '+' ? 1 : 0);
    double d = 0;
    std::from_chars(b, t.data() + n, d);
    if (std::fabs(d) >= 0x1.ffffffp+127) return Real::beyond_float;
  }
  return Real::ok;
}

// "'<first 40 characters of token>'", for messages.
// (Appended piecewise: GCC 12 warns -Wrestrict on "'" + std::string&&.)
std::string quoted(std::string_view token) {
  std::string q = "'";
  q += detail::shorten(token, 40);
  q += '\'';
  return q;
}

// The message for a number token `t` of kind `r` (not ok): "<subject> has
// <what> ...".
std::string real_problem(Real r, const std::string& subject, const char* value, std::string_view t) {
  switch (r) {
    case Real::non_finite: return subject + " has a non-finite " + value + " (" + quoted(t) + ")";
    case Real::beyond_float: return subject + " has a " + value + " beyond float range (" + quoted(t) + ")";
    case Real::unreadable:
      return subject + " has a " + value + " with over 100 digits or an exponent outside -300..300 (" + quoted(t) + ")";
    case Real::not_a_number:
    case Real::ok: break;
  }
  return subject + " has a " + value + " that is not a number (" + quoted(t) + ")";
}

// What scan_obj_lines found beside the error, if any.
struct ObjScan {
  Status status = Status::success();
  std::vector<std::size_t> face_sizes;         // with want_face_sizes: true vertex count of each kept f line
  std::vector<std::size_t> nonfinite_normals;  // 0-based `vn` records written as nan / inf / beyond float
  Warnings warnings;
};

// The three kinds of index an `f` corner holds (v/vt/vn).
struct IndexKind {
  const char* name;    // of the index: "texture"
  const char* noun;    // of a record: "texture coordinate"
  const char* plural;  // "texture coordinates"
  std::size_t count = 0;          // records of the kind so far
  std::int64_t greatest = 0;      // largest positive index seen
  std::size_t greatest_line = 0;  // ... first on this line

  std::string records(std::size_t n) const {
    return std::to_string(n) + " " + (n == 1 ? noun : plural);
  }
};

// The raw-line check beside tinyobjloader. Its statement rules are
// LoadObj's: leading spaces and tabs skipped, '#' starts a comment line, a
// statement is its keyword and a space or tab ("v\t1 2 3" is a vertex,
// "v\v1 2 3" nothing).
//  * NUL bytes, and vertical tabs and form feeds outside comment lines, are
//    errors: tinyobjloader ends a line at NUL, and does not take \v or \f for
//    white space (C's isspace and a reader of the file would).
//  * `v`: 3 coordinates, 4 (x y z w; w is not used) or 6 (x y z r g b), each
//    a number tinyobjloader reads exactly (check_real; it reads anything
//    else as 0 or as a prefix and a missing one as 0).
//  * `vn`: 3 numbers; "nan", "inf" and values beyond float range are
//    recorded in nonfinite_normals (tinyobjloader reads the first two as 0,
//    a usable-looking normal), the caller makes them NaN so they count as
//    invalid normals and are replaced (docs/robustness.md).
//  * `f`: each corner v, v/vt, v//vn or v/vt/vn with integer indices
//    (tinyobjloader's atoi reads "1.5" as 1 and wraps 4294967299 to 3), none
//    0, none beyond 32 bits, no vertex index before the first vertex or
//    beyond the file's vertices (checked at the end; see index() for
//    normals).
//  * tinyobjloader stores a face's vertex count in an unsigned char
//    (num_face_vertices), so a face of 256 or more vertices wraps around and
//    the faces after it are read from the wrong indices. With
//    `want_face_sizes`, the true count of each `f` line of 3 or more
//    vertices (tinyobjloader drops shorter ones) is kept in face_sizes.
class ObjLineCheck {
 public:
  explicit ObjLineCheck(bool want_face_sizes) : want_face_sizes_(want_face_sizes) {}

  ObjScan run(std::string_view data) {
    if (Status s = check_no_nul(data); !s) return fail(s);
    const bool control = std::memchr(data.data(), '\v', data.size()) || std::memchr(data.data(), '\f', data.size());
    TinyObjLines lines(data);
    std::string_view line;
    while (lines.next(line)) {
      line_ = lines.number();
      std::size_t i = 0;
      while (i < line.size() && obj_space(line[i])) ++i;
      if (i == line.size() || line[i] == '#') continue;
      if (control && line.find_first_of("\v\f", i) != std::string_view::npos)
        return fail(error("vertical tab or form feed (OBJ separates tokens with spaces and tabs only)"));
      const std::string_view t = line.substr(i);
      Status s = Status::success();
      if (t.size() >= 2 && t[0] == 'v' && obj_space(t[1])) s = vertex(t.substr(2));
      else if (t.size() >= 3 && t[0] == 'v' && t[1] == 'n' && obj_space(t[2])) s = normal(t.substr(3));
      else if (t.size() >= 3 && t[0] == 'v' && t[1] == 't' && obj_space(t[2])) ++kinds_[1].count;
      else if (t.size() >= 2 && t[0] == 'f' && obj_space(t[1])) s = face(t.substr(2));
      if (!s) return fail(s);
    }
    const IndexKind& k = kinds_[0];
    if (k.greatest > 0 && std::size_t(k.greatest) > k.count)
      return fail(Status::error(line_prefix(k.greatest_line) + "a face uses vertex index " + std::to_string(k.greatest) +
                                ", but the file has " + k.records(k.count)));
    return std::move(out_);
  }

 private:
  Status error(const std::string& what) const { return Status::error(line_prefix(line_) + what); }
  ObjScan fail(Status s) {
    out_.status = std::move(s);
    return std::move(out_);
  }

  Status vertex(std::string_view rest) {
    const std::size_t v = ++kinds_[0].count;
    const auto subject = [v] { return "vertex " + std::to_string(v); };
    std::size_t i = 0, n = 0;
    for (std::string_view tok = next_token(rest, i); !tok.empty() && tok[0] != '#'; tok = next_token(rest, i), ++n)
      if (const Real r = check_real(tok); r != Real::ok)
        return error(real_problem(r, subject(), n < 3 ? "coordinate" : "value", tok));
    if (n < 3)
      return error(subject() + " has " + std::to_string(n) + " coordinate" + (n == 1 ? "" : "s") + " (3 needed)");
    if (n == 5 || n > 6)
      return error(subject() + " has " + std::to_string(n) + " values (x y z, x y z w or x y z r g b)");
    return Status::success();
  }

  Status normal(std::string_view rest) {
    const std::size_t k = ++kinds_[2].count;
    const auto subject = [k] { return "normal " + std::to_string(k); };
    std::size_t i = 0, n = 0;
    bool nonfinite = false;
    for (std::string_view tok = next_token(rest, i); !tok.empty() && tok[0] != '#'; tok = next_token(rest, i), ++n) {
      const Real r = check_real(tok);
      if (r == Real::non_finite || r == Real::beyond_float) nonfinite = true;
      else if (r != Real::ok) return error(real_problem(r, subject(), "value", tok));
    }
    if (n != 3) return error(subject() + " has " + std::to_string(n) + " value" + (n == 1 ? "" : "s") + " (3 needed)");
    if (nonfinite) out_.nonfinite_normals.push_back(k - 1);
    return Status::success();
  }

  // One index field of a corner (`kind` 0 vertex, 1 texture, 2 normal).
  Status index(std::string_view field, std::string_view corner, int kind) {
    IndexKind& k = kinds_[kind];
    std::size_t i = 0;
    const bool negative = !field.empty() && field[0] == '-';
    if (!field.empty() && (field[0] == '+' || field[0] == '-')) ++i;
    if (i == field.size()) return error("face corner " + quoted(corner) + " has an index that is not an integer");
    std::int64_t value = 0;
    for (; i < field.size(); ++i) {
      if (!is_digit(field[i])) return error("face corner " + quoted(corner) + " has an index that is not an integer");
      if (value <= std::numeric_limits<std::int32_t>::max()) value = value * 10 + (field[i] - '0');
    }
    if (value > std::numeric_limits<std::int32_t>::max())
      return error(std::string(k.name) + " index " + detail::shorten(field, 40) + " is beyond 32 bits");
    if (value == 0) return error(std::string(k.name) + " index 0 in face corner " + quoted(corner) +
                                 " (OBJ indices start at 1)");
    // Ranges: vertex indices must name a vertex. A normal index that names
    // no normal leaves the corner without one (its normal is computed), as
    // tinyobjloader's "Vertex normal indices out of bounds" warning says
    // for indices beyond the last (tinyobjloader/catmark_torus_creases0.obj
    // and smoothing-group-two-squares.obj in the corpus use normals they do
    // not have); one before the first gets a warning here. Texture
    // coordinates are not used.
    if (negative && std::size_t(value) > k.count) {
      const std::string what = "relative " + std::string(k.name) + " index -" + std::to_string(value) +
                               " is before the first " + k.noun + " (the file has " + k.records(k.count) +
                               " before this line)";
      if (kind == 0) return error(what);
      if (kind == 2 && out_.warnings.empty()) out_.warnings.push_back(line_prefix(line_) + what + ": the normal is computed");
    } else if (!negative && kind == 0 && value > k.greatest) {
      k.greatest = value;
      k.greatest_line = line_;
    }
    return Status::success();
  }

  Status face(std::string_view rest) {
    std::size_t i = 0, corners = 0;
    for (std::string_view tok = next_token(rest, i); !tok.empty(); tok = next_token(rest, i), ++corners) {
      const std::size_t s1 = tok.find('/');
      const std::size_t s2 = s1 == std::string_view::npos ? s1 : tok.find('/', s1 + 1);
      const bool forms = s1 != 0 && (s2 == std::string_view::npos || tok.find('/', s2 + 1) == std::string_view::npos) &&
                         (s1 == std::string_view::npos || s1 + 1 < tok.size()) &&
                         (s2 == std::string_view::npos || s2 + 1 < tok.size());
      if (tok[0] == '#') return error("a comment after a face's corners (tinyobjloader reads it as a corner)");
      if (!forms) return error("face corner " + quoted(tok) + " is not v, v/vt, v//vn or v/vt/vn");
      if (Status s = index(tok.substr(0, s1), tok, 0); !s) return s;
      if (s1 == std::string_view::npos) continue;
      const std::string_view vt = tok.substr(s1 + 1, s2 == std::string_view::npos ? std::string_view::npos : s2 - s1 - 1);
      if (!vt.empty())
        if (Status s = index(vt, tok, 1); !s) return s;
      if (s2 != std::string_view::npos)
        if (Status s = index(tok.substr(s2 + 1), tok, 2); !s) return s;
    }
    if (want_face_sizes_ && corners >= 3) out_.face_sizes.push_back(corners);
    return Status::success();
  }

  bool want_face_sizes_;
  std::size_t line_ = 0;
  IndexKind kinds_[3] = {{"vertex", "vertex", "vertices"},
                         {"texture", "texture coordinate", "texture coordinates"},
                         {"normal", "normal", "normals"}};
  ObjScan out_;
};

ObjScan scan_obj_lines(std::string_view data, bool want_face_sizes) { return ObjLineCheck(want_face_sizes).run(data); }

// One MTL colour term of a single value ("Kd 0.5"): the MTL format takes it
// for r = g = b (Wavefront's MTL description, paulbourke.net/dataformats/mtl:
// g and b are optional and equal r when left out), where tinyobjloader's
// parseReal3 reads r 0 0. `material` counts the `newmtl` lines before it
// (0: none).
struct MtlGrey {
  std::size_t material;
  int term;  // 0 Ka, 1 Kd, 2 Ks, 3 Ke
};

// The raw-line check of an MTL file, for the terms litbake uses (Ka, Kd, Ks,
// Ke, Ns, d, Tr), with LoadMtl's rules: lines split as in OBJ, trailing
// spaces and tabs trimmed, leading ones skipped, '#' lines skipped, a term
// is its keyword and a space or tab. A term's values must be numbers that
// tinyobjloader reads exactly and that are finite floats (check_real): it
// reads "nan" or a word as 0 and keeps an overflow as inf, and the colour
// would then depend on the kernel. Colours take 3 values or 1 (MtlGrey);
// Ns, d and Tr take 1; further values are ignored, as tinyobjloader does.
// Counts the `newmtl` lines into `newmtl`.
Status check_mtl(std::string_view data, std::vector<MtlGrey>& greys, std::size_t& newmtl) {
  if (Status s = check_no_nul(data); !s) return s;
  static constexpr std::string_view colours[] = {"Ka", "Kd", "Ks", "Ke"};
  TinyObjLines lines(data);
  std::string_view line;
  newmtl = 0;
  while (lines.next(line)) {
    while (!line.empty() && obj_space(line.back())) line.remove_suffix(1);
    std::size_t i = 0;
    while (i < line.size() && obj_space(line[i])) ++i;
    const std::string_view t = line.substr(i);
    if (t.empty() || t[0] == '#') continue;
    if (t.size() > 6 && t.substr(0, 6) == "newmtl" && obj_space(t[6])) {
      ++newmtl;
      continue;
    }
    int term = -1;
    bool scalar = false;
    for (int c = 0; c < 4; ++c)
      if (t.size() > 2 && t.substr(0, 2) == colours[c] && obj_space(t[2])) term = c;
    if (term < 0 && ((t.size() > 2 && (t.substr(0, 2) == "Ns" || t.substr(0, 2) == "Tr") && obj_space(t[2])) ||
                     (t.size() > 1 && t[0] == 'd' && obj_space(t[1]))))
      scalar = true;
    if (term < 0 && !scalar) continue;
    const std::string_view key = t.substr(0, t[0] == 'd' ? 1 : 2);
    const std::string where = line_prefix(lines.number()) + std::string(key);
    std::size_t j = key.size(), n = 0;
    const std::size_t wanted = scalar ? 1 : 3;
    for (std::string_view tok = next_token(t, j); !tok.empty() && tok[0] != '#'; tok = next_token(t, j), ++n) {
      if (n >= wanted) continue;
      const Real r = check_real(tok);
      if (r == Real::non_finite || r == Real::beyond_float)
        return Status::error(where + " has a value that is not a finite float (" + quoted(tok) + ")");
      if (r != Real::ok) return Status::error(real_problem(r, where, "value", tok));
    }
    if (n == 0) return Status::error(where + " has no value");
    if (!scalar && n == 2) return Status::error(where + " has 2 values (r g b, or one for all three)");
    if (!scalar && n == 1) greys.push_back({newmtl, term});
  }
  return Status::success();
}

// The file's bytes as a std::istream for tinyobjloader (it reads through
// std::istream only): the mapped file is read once, in place.
class MemoryBuffer : public std::streambuf {
 public:
  explicit MemoryBuffer(std::string_view bytes) {
    char* p = const_cast<char*>(bytes.data());  // get area only: never written
    setg(p, p, p + bytes.size());
  }
};

// LoadMtl's warnings (one per line), each about the MTL file `file`. Its
// "Both `d` and `Tr` parameters defined for "NAME". Use the value of `d` for
// dissolve (line N in .mtl.)", one per material (35 on McGuire's
// conference.mtl), become one warning with the count and the first material.
void add_mtl_warnings(const std::string& file, const std::string& text, Warnings& out) {
  static constexpr std::string_view both = "Both `d` and `Tr` parameters defined for ";
  Warnings lines;
  split_warnings(text, lines);
  std::string first;
  std::size_t repeats = 0;
  for (Warning& line : lines) {
    if (line.message.rfind(both, 0) == 0) {
      if (repeats++ == 0) first = line.message.substr(both.size());
      continue;
    }
    out.emplace_back(file, std::move(line.message));
  }
  if (repeats == 1) out.emplace_back(file, std::string(both) + first);
  if (repeats > 1) {
    // first: "NAME". Use the value of `d` for dissolve (line N in .mtl.)
    const std::size_t dot = first.find(". Use");
    const std::string name = first.substr(0, dot);
    const std::size_t paren = first.find("(line ");
    const std::string where = paren == std::string::npos ? "" : ", " + first.substr(paren + 1, first.find(" in", paren) - paren - 1);
    out.emplace_back(file, "both `d` and `Tr` given for " + std::to_string(repeats) + " materials (the first " + name +
                               where + "): the value of `d` is used for dissolve");
  }
}

// tinyobjloader's MaterialFileReader opens whatever `mtllib` names: a FIFO,
// /dev/stdin or ../../dev/zero beside the OBJ would hang the load or read
// without end. This one finds the file by the side-file rule
// (base/side_file.h: a relative path, in the OBJ's folder unless `outside`),
// opens regular files only, checks each with check_mtl before LoadMtl reads
// it (BOM removed), and gives single-value colour terms to all three
// channels. A check failure stops the load: failure() holds it, "<mtllib
// name> line N: ...". read_files() lists the files it read.
class RegularFileMaterialReader : public tinyobj::MaterialReader {
 public:
  RegularFileMaterialReader(const std::string& obj_path, bool outside)
      : obj_path_(obj_path), dir_(std::filesystem::path(obj_path).parent_path().string()), outside_(outside) {}
  bool operator()(const std::string& id, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warn, std::string* err) override {
    if (!failure_) return false;
    const std::string shown = detail::shorten(id, 60);  // the name as messages give it
    std::string file;
    if (std::string why = detail::side_file_path(obj_path_, id, outside_, file); !why.empty()) {
      missing_.push_back({shown, why});
      return false;
    }
    if (!detail::is_regular_file(file)) {
      missing_.push_back({shown, "is not found or not a regular file"});
      return false;
    }
    detail::FileData data;
    if (!data.open(file)) {
      missing_.push_back({shown, "cannot be opened"});
      return false;
    }
    read_files_.push_back(file);
    const std::string_view bytes = without_utf8_bom(data.view());
    std::vector<MtlGrey> greys;
    std::size_t newmtl = 0;
    if (Status s = check_mtl(bytes, greys, newmtl); !s) {
      failure_ = Status::error(shown + " " + s.message);
      return false;
    }
    const std::size_t base = materials->size();
    MemoryBuffer buf(bytes);
    std::istream in(&buf);
    std::string mtl_warnings;
    tinyobj::LoadMtl(names, materials, &in, &mtl_warnings, err);
    add_mtl_warnings(dir_.empty() ? shown : dir_ + "/" + shown, mtl_warnings, warnings_);
    // LoadMtl adds one material per `newmtl` (or one unnamed material for a
    // file without any); terms before the first `newmtl` belong to a
    // material it drops when there is one.
    if (materials->size() - base == std::max<std::size_t>(newmtl, 1)) {
      for (const MtlGrey& g : greys) {
        if (g.material == 0 && newmtl > 0) continue;
        tinyobj::material_t& mt = (*materials)[base + (g.material == 0 ? 0 : g.material - 1)];
        tinyobj::real_t* c = g.term == 0 ? mt.ambient : g.term == 1 ? mt.diffuse : g.term == 2 ? mt.specular : mt.emission;
        c[1] = c[2] = c[0];
      }
    }
    return true;
  }
  const Status& failure() const { return failure_; }

  struct Missing {
    std::string name;    // as `mtllib` gives it, shortened
    std::string reason;  // "is not found or not a regular file", "cannot be opened"
  };
  std::vector<Missing>& missing() { return missing_; }
  Warnings& warnings() { return warnings_; }  // about the MTL files read
  std::vector<std::string>& read_files() { return read_files_; }

 private:
  std::string obj_path_, dir_;
  bool outside_ = false;
  std::vector<std::string> read_files_;
  Status failure_ = Status::success();
  std::vector<Missing> missing_;
  Warnings warnings_;
};

// The names an `mtllib` line gives (`rest`: the line after "mtllib "), as
// tinyobjloader splits them (SplitString: ' ' separates, '\\' escapes the
// next character), each also without trailing tabs and CRs, which
// tinyobjloader keeps: the files RegularFileMaterialReader may be asked for.
void mtllib_names(std::string_view rest, std::vector<std::string>& names) {
  std::string token;
  bool escaping = false;
  const auto add = [&] {
    names.push_back(token);
    const std::size_t end = token.find_last_not_of("\t\r");
    if (end != std::string::npos && end + 1 < token.size()) names.push_back(token.substr(0, end + 1));
  };
  for (char c : rest) {
    if (!escaping && c == '\\') {
      escaping = true;
      continue;
    }
    if (!escaping && c == ' ') {
      if (!token.empty()) add();
      token.clear();
      continue;
    }
    escaping = false;
    token += c;
  }
  if (!token.empty()) add();
}

// tinyobj::ObjReader's interface, with the material reader above.
struct ObjParse {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warning, error;
  Status material_failure = Status::success();  // RegularFileMaterialReader::failure()
  std::vector<RegularFileMaterialReader::Missing> missing_libraries;
  Warnings mtl_warnings;
  std::vector<std::string> mtl_files;  // the MTL files read
  bool parse(const std::string& path, std::string_view bytes, bool outside) {
    MemoryBuffer buf(bytes);
    std::istream in(&buf);
    RegularFileMaterialReader mtl(path, outside);
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warning, &error, &in, &mtl,
                                     /*triangulate=*/false, /*default_vcols_fallback=*/true);
    material_failure = mtl.failure();
    missing_libraries = std::move(mtl.missing());
    mtl_warnings = std::move(mtl.warnings());
    mtl_files = std::move(mtl.read_files());
    return ok;
  }
};

// What tinyobjloader read, with each face record's true vertex count.
struct ObjRead {
  ObjParse parse;
  bool recovered_sizes = false;         // sizes come from the raw lines (a face of 256+ vertices)
  std::vector<std::size_t> face_sizes;  // with recovered_sizes: one per face record, in file order

  // Vertex count of face `f` of `shape`, face record `record` of the file.
  std::size_t face_size(const tinyobj::mesh_t& shape, std::size_t f, std::size_t record) const {
    return recovered_sizes ? face_sizes[record] : shape.num_face_vertices[f];
  }
};

// tinyobjloader's warnings about the OBJ, with those a missing material
// library causes merged into one: its "Failed to load material file(s). Use
// default material." and one "material [ 'NAME' ] not found in .mtl" per
// `usemtl` line become "material library NAME.mtl is not found ...: 'a' and
// 2 more materials use the default material". A `usemtl` naming what no
// library defines, with the libraries found, is one warning as well.
void add_obj_warnings(const ObjParse& reader, Warnings& out) {
  static constexpr std::string_view failed = "Failed to load material file(s).";
  static constexpr std::string_view not_found = "material [ ", not_found_end = " ] not found in .mtl";
  Warnings lines;
  split_warnings(reader.warning, lines);
  std::vector<std::string> unknown;  // distinct material names, in file order
  for (Warning& w : lines) {
    const std::string& m = w.message;
    if (m.rfind(failed, 0) == 0) continue;  // implied by the missing library
    if (m.rfind(not_found, 0) == 0 && m.size() > not_found.size() + not_found_end.size() &&
        m.compare(m.size() - not_found_end.size(), not_found_end.size(), not_found_end) == 0) {
      std::string name = m.substr(not_found.size(), m.size() - not_found.size() - not_found_end.size());
      if (std::find(unknown.begin(), unknown.end(), name) == unknown.end()) unknown.push_back(std::move(name));
      continue;
    }
    out.push_back(std::move(w));
  }
  const auto& missing = reader.missing_libraries;
  std::string users;
  if (!unknown.empty())
    users = detail::shorten(unknown.front(), 60) +
            (unknown.size() > 1 ? " and " + std::to_string(unknown.size() - 1) + " more materials use" : " uses") +
            " the default material";
  if (!missing.empty()) {
    std::string m = "material library " + missing.front().name + " " + missing.front().reason;
    if (missing.size() > 1) m += " (and " + std::to_string(missing.size() - 1) + " more libraries)";
    out.emplace_back(m + ": " + (users.empty() ? "its materials are not read" : users));
  } else if (!unknown.empty()) {
    out.emplace_back("usemtl names materials no material library defines: " + users);
  }
}

// Stage 1: the file parsed by tinyobjloader while scan_obj_lines checks the
// raw lines beside it (on the second core, or after it with one thread), so
// the check costs no wall time. The check's error comes first (it names the
// line and the real reason), then an MTL check's, then tinyobjloader's.
// tinyobjloader's warnings, and its errors when it still succeeded, go to
// `warnings`. Normals the check found non-finite are made NaN.
Status parse_obj(const std::string& path, std::string_view bytes, bool outside, ObjParse& reader, Warnings& warnings) {
  ObjScan scanned;
  tbb::task_group scan;
  scan.run([&] { scanned = scan_obj_lines(bytes, false); });
  bool ok = false;
  bool out_of_memory = false;
  try {
    ok = reader.parse(path, bytes, outside);
  } catch (const std::bad_alloc&) {
    out_of_memory = true;
  }
  scan.wait();
  if (out_of_memory) return Status::error("out of memory while parsing OBJ");
  if (!scanned.status) return scanned.status;
  if (!reader.material_failure) return reader.material_failure;
  add_obj_warnings(reader, warnings);
  warnings.insert(warnings.end(), reader.mtl_warnings.begin(), reader.mtl_warnings.end());
  warnings.insert(warnings.end(), scanned.warnings.begin(), scanned.warnings.end());
  if (!ok) {
    Warnings errs;
    split_warnings(reader.error, errs);
    return Status::error(errs.empty() ? "cannot parse OBJ" : errs.front().message);
  }
  if (!reader.error.empty()) split_warnings(reader.error, warnings);
  std::vector<float>& normals = reader.attrib.normals;
  for (const std::size_t k : scanned.nonfinite_normals)
    if (3 * k + 2 < normals.size())
      normals[3 * k] = normals[3 * k + 1] = normals[3 * k + 2] = std::numeric_limits<float>::quiet_NaN();
  return Status::success();
}

// Stage 2: the face sizes tinyobjloader reports must account for every index
// it read; otherwise a face had 256+ vertices (see ObjLineCheck), and the
// raw lines are read again for their true sizes.
Status recover_face_sizes(std::string_view bytes, ObjRead& read) {
  std::size_t counted = 0, indices = 0, records = 0;
  for (const tinyobj::shape_t& shape : read.parse.shapes) {
    for (unsigned char k : shape.mesh.num_face_vertices) counted += k;
    indices += shape.mesh.indices.size();
    records += shape.mesh.num_face_vertices.size();
  }
  read.recovered_sizes = counted != indices;
  if (!read.recovered_sizes) return Status::success();
  ObjScan scan = scan_obj_lines(bytes, true);
  if (!scan.status) return scan.status;
  read.face_sizes = std::move(scan.face_sizes);
  std::size_t total = 0;
  for (std::size_t k : read.face_sizes) total += k;
  if (total != indices || read.face_sizes.size() != records)
    return Status::error("a face has 256 or more vertices and its size cannot be recovered");
  return Status::success();
}

// Stage 3: positions (moved out of `attrib`) and colours into `m`, after the
// vertex limit and a finite check.
Status convert_vertices(tinyobj::attrib_t& attrib, const LoadLimits& limits, Mesh& m) {
  const std::size_t nv = attrib.vertices.size() / 3;
  if (nv > limits.max_vertices) return Status::error("too many vertices (" + std::to_string(nv) + ")");
  m.counts.file_vertices = nv;
  for (std::size_t i = 0; i < attrib.vertices.size(); ++i) {
    if (!std::isfinite(attrib.vertices[i]))
      return Status::error("vertex " + std::to_string(i / 3 + 1) + " has a non-finite coordinate");
  }
  // tinyobjloader fills colours with 1 where a `v` line has none; all-white
  // colours are the same as OpenGL's default current colour, so they are
  // treated as "no colours".
  if (attrib.colors.size() == attrib.vertices.size() &&
      std::any_of(attrib.colors.begin(), attrib.colors.end(), [](float c) { return c != 1.0f; })) {
    m.colors.resize(4 * nv);
    for (std::size_t v = 0; v < nv; ++v) {
      m.colors[4 * v] = attrib.colors[3 * v];
      m.colors[4 * v + 1] = attrib.colors[3 * v + 1];
      m.colors[4 * v + 2] = attrib.colors[3 * v + 2];
      m.colors[4 * v + 3] = 1.0f;
    }
  }
  std::vector<float>().swap(attrib.colors);
  m.positions = std::move(attrib.vertices);  // tinyobj::real_t is float in this build
  return Status::success();
}

// Stage 4: MTL materials in OpenGL terms (mesh.h's NamedMaterial).
std::vector<NamedMaterial> convert_materials(const std::vector<tinyobj::material_t>& materials) {
  std::vector<NamedMaterial> out;
  for (const tinyobj::material_t& mt : materials) {
    NamedMaterial nm;
    nm.name = mt.name;
    const float d = std::clamp(float(mt.dissolve), 0.0f, 1.0f);
    nm.material.ambient = rgba(mt.ambient, d);
    nm.material.diffuse = rgba(mt.diffuse, d);
    nm.material.specular = rgba(mt.specular, d);
    nm.material.emission = rgba(mt.emission, d);
    // MTL's Ns runs 0..1000; OpenGL's GL_SHININESS is limited to [0, 128].
    nm.material.shininess = std::isfinite(mt.shininess) ? std::clamp(float(mt.shininess), 0.0f, 128.0f) : 0.0f;
    out.push_back(nm);
  }
  return out;
}

// Room for every triangle up front: the arrays never move while growing.
void reserve_triangles(const ObjRead& read, Mesh& m) {
  std::size_t triangles = 0, record = 0;
  for (const tinyobj::shape_t& shape : read.parse.shapes) {
    for (std::size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++record) {
      const std::size_t k = read.face_size(shape.mesh, f, record);
      triangles += k >= 3 ? k - 2 : 0;
    }
  }
  m.triangles.reserve(3 * triangles);
  m.corner_normals.reserve(3 * triangles);
  m.triangle_source.reserve(triangles);
  if (!m.materials.empty()) m.triangle_material.reserve(triangles);
}

// One face's `count` corners from `indices`: vertex indices into `poly`
// (checked against `nv`; `record` is the face's 0-based record, for the
// message) and normal records into `poly_normals` (kNoNormal where the corner
// has none of the `nn` normals). Sets `any_corner_normal` when one has.
Status gather_face(const tinyobj::index_t* indices, std::size_t count, std::size_t nv, std::size_t nn,
                   std::size_t record, std::vector<std::uint32_t>& poly, std::vector<std::uint32_t>& poly_normals,
                   bool& any_corner_normal) {
  poly.clear();
  poly_normals.clear();
  for (std::size_t j = 0; j < count; ++j) {
    const tinyobj::index_t& ix = indices[j];
    if (ix.vertex_index < 0 || std::size_t(ix.vertex_index) >= nv)
      return Status::error("face " + std::to_string(record + 1) + " uses vertex index " +
                           std::to_string(ix.vertex_index + 1) + ", but the file has " + std::to_string(nv) +
                           " vertices");
    poly.push_back(std::uint32_t(ix.vertex_index));
    if (ix.normal_index >= 0 && std::size_t(ix.normal_index) < nn) {
      poly_normals.push_back(std::uint32_t(ix.normal_index));
      any_corner_normal = true;
    } else {
      poly_normals.push_back(kNoNormal);
    }
  }
  return Status::success();
}

// Appends a polygon's triangles (3 or more corners) to `m`: indices, each
// corner's normal record, and per triangle the face record and `material`.
// A triangle is its own triangulation (triangulate_polygon's first case) and
// its corners are the polygon's; a polygon's triangles name vertices, whose
// corner normals are found through their position in it. `tri` is scratch.
void add_polygon(const std::vector<std::uint32_t>& poly, const std::vector<std::uint32_t>& poly_normals,
                 std::int32_t material, std::size_t record, Mesh& m, std::vector<std::uint32_t>& tri) {
  const std::size_t k = poly.size();
  tri.clear();
  if (k == 3) tri.assign(poly.begin(), poly.end());
  else triangulate_polygon(m.positions.data(), poly.data(), k, tri);
  for (std::size_t t = 0; t < tri.size(); ++t) {
    m.triangles.push_back(tri[t]);
    std::uint32_t nidx = kNoNormal;
    if (k == 3) {
      nidx = poly_normals[t];
    } else {
      for (std::size_t j = 0; j < k; ++j)
        if (poly[j] == tri[t]) { nidx = poly_normals[j]; break; }
    }
    m.corner_normals.push_back(nidx);
  }
  for (std::size_t t = 0; t < tri.size() / 3; ++t) {
    m.triangle_source.push_back(std::uint32_t(record));
    if (!m.materials.empty()) m.triangle_material.push_back(material);
  }
}

// Stage 5: every face record of every shape into `m`'s triangles, in file
// order; points and lines only counted. `nn` is the number of normal records.
Status convert_faces(const ObjRead& read, std::size_t nn, Mesh& m, bool& any_corner_normal) {
  const std::size_t nv = m.vertex_count();
  std::vector<std::uint32_t> poly, poly_normals, tri;
  std::size_t record = 0;
  for (const tinyobj::shape_t& shape : read.parse.shapes) {
    const tinyobj::mesh_t& sm = shape.mesh;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < sm.num_face_vertices.size(); ++f, ++record) {
      const std::size_t k = read.face_size(sm, f, record);
      if (Status s = gather_face(sm.indices.data() + offset, k, nv, nn, record, poly, poly_normals, any_corner_normal);
          !s)
        return s;
      offset += k;
      ++m.counts.file_faces;
      if (!detail::count_face(poly.data(), k, m.counts)) continue;
      const int mat = f < sm.material_ids.size() ? sm.material_ids[f] : -1;
      const std::int32_t tri_mat = mat >= 0 && std::size_t(mat) < m.materials.size() ? mat : -1;
      add_polygon(poly, poly_normals, tri_mat, record, m, tri);
    }
    // Points and lines are not faces: nothing to light, but say so.
    m.counts.skipped_elements += shape.lines.num_line_vertices.size();
    m.counts.skipped_elements += shape.points.indices.size();
  }
  return Status::success();
}

// Stage 6: the file's normal records, kept (and the unusable ones counted)
// when some corner uses one; otherwise no normals and no corner_normals.
void attach_normals(std::vector<float>& normals, bool any_corner_normal, Mesh& m) {
  if (!any_corner_normal) {
    m.corner_normals.clear();
    return;
  }
  m.normals = std::move(normals);
  for (std::size_t i = 0; i < m.normals.size() / 3; ++i)
    if (!usable_normal(&m.normals[3 * i])) ++m.counts.invalid_normals;
}

}  // namespace

Status load_obj(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = Mesh{};
  detail::FileData file;
  if (Status s = file.open(path); !s) return s;
  if (Status s = check_encoding(file.view()); !s) return s;
  const std::string_view bytes = without_utf8_bom(file.view());
  ObjRead read;
  if (Status s = parse_obj(path, bytes, limits.read_outside_folder, read.parse, warnings); !s) return s;
  if (Status s = recover_face_sizes(bytes, read); !s) return s;

  tinyobj::attrib_t& attrib = read.parse.attrib;
  Mesh m;
  if (Status s = convert_vertices(attrib, limits, m); !s) return s;
  m.materials = convert_materials(read.parse.materials);
  reserve_triangles(read, m);
  bool any_corner_normal = false;
  if (Status s = convert_faces(read, attrib.normals.size() / 3, m, any_corner_normal); !s) return s;
  if (m.counts.file_faces > limits.max_faces) return Status::error("too many faces");
  attach_normals(attrib.normals, any_corner_normal, m);
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) + " points/lines ignored (they have no area to light)");
  if (Status s = validate_mesh(m); !s) return s;
  m.read_files = {path};
  m.read_files.insert(m.read_files.end(), read.parse.mtl_files.begin(), read.parse.mtl_files.end());
  out = std::move(m);
  return Status::success();
}

namespace detail {

// Every `mtllib` line (a line whose first token is "mtllib", lines split as
// tinyobjloader splits them: at \n, \r\n or a lone \r) and the MTL files its
// names lead to by the side-file rule, as RegularFileMaterialReader finds
// them; those that exist are listed.
Status obj_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files) {
  detail::FileData file;
  if (Status s = file.open(path); !s) return s;
  const std::string_view bytes = without_utf8_bom(file.view());
  constexpr std::string_view kKeyword = "mtllib";
  std::vector<std::string> names;
  for (std::size_t at = bytes.find(kKeyword); at != std::string_view::npos; at = bytes.find(kKeyword, at + 1)) {
    std::size_t start = at;
    while (start > 0 && (bytes[start - 1] == ' ' || bytes[start - 1] == '\t')) --start;
    const bool line_start = start == 0 || bytes[start - 1] == '\n' || bytes[start - 1] == '\r';
    const std::size_t after = at + kKeyword.size();
    if (!line_start || after >= bytes.size() || (bytes[after] != ' ' && bytes[after] != '\t')) continue;
    const std::size_t end = bytes.find_first_of("\r\n", after);
    mtllib_names(bytes.substr(after + 1, end == std::string_view::npos ? end : end - after - 1), names);
  }
  for (const std::string& name : names) {
    std::string found;
    struct stat st {};
    if (detail::side_file_path(path, name, limits.read_outside_folder, found).empty() &&
        ::stat(found.c_str(), &st) == 0 && std::find(files.begin(), files.end(), found) == files.end())
      files.push_back(found);
  }
  return Status::success();
}

}  // namespace detail

}  // namespace litbake

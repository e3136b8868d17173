// io/obj_parse.cpp: litbake's OBJ parser (obj_parse.h). One pass over the
// bytes both reads and checks every line: the file is split at line ends
// into chunks, each chunk parsed on its own (in parallel, TBB), then the
// chunks' relative indices resolved against the records before them, the
// first error by line reported, and the records joined into the mesh
// (in parallel again). Numbers are read by fast_float (Debian's
// libfast-float-dev), which is exact: each is the float nearest its decimal.
#include "io/obj_parse.h"

#include <litbake/normals.h>

#include "base/file_data.h"
#include "base/memory.h"
#include "io/load_shared.h"
#include "io/triangulate.h"

#include <fast_float/fast_float.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace litbake::detail {

// ---- Lines and numbers ------------------------------------------------------

std::string line_prefix(std::size_t line) { return "line " + std::to_string(line) + ": "; }

namespace {

// The number of the line that holds byte `offset` of `data`.
std::size_t line_of(std::string_view data, std::size_t offset) {
  ObjLines lines(data);
  std::string_view line;
  while (lines.next(line) && lines.offset() <= offset) {
  }
  return lines.number();
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Whether a token that is not a number looks like a NaN or infinity as C
// libraries print them ("nan", "-inf", "Infinity", MSVC's "1.#IND").
bool looks_non_finite(std::string_view t) {
  std::string low(t);
  for (char& c : low) c = char(std::tolower(static_cast<unsigned char>(c)));
  return low.find("nan") != std::string::npos || low.find("inf") != std::string::npos ||
         low.find("#ind") != std::string::npos;
}

// fast_float's from_chars for a token of the grammar: it takes '-' but not
// '+', which tryParseDouble allows.
fast_float::from_chars_result parse_float(const char* b, const char* e, float& value) {
  return fast_float::from_chars(b < e && *b == '+' ? b + 1 : b, e, value);
}

}  // namespace

Status check_no_nul(std::string_view data) {
  const void* nul = std::memchr(data.data(), '\0', data.size());
  if (!nul) return Status::success();
  const std::size_t at = std::size_t(static_cast<const char*>(nul) - data.data());
  return Status::error(line_prefix(line_of(data, at)) + "NUL byte (a text file has none)");
}

std::string_view next_token(std::string_view s, std::size_t& i) {
  while (i < s.size() && obj_space(s[i])) ++i;
  const std::size_t b = i;
  while (i < s.size() && !obj_space(s[i])) ++i;
  return s.substr(b, i - b);
}

// (Appended piecewise: GCC 12 warns -Wrestrict on "'" + std::string&&.)
std::string quoted(std::string_view token) {
  std::string q = "'";
  q += shorten(token, 40);
  q += '\'';
  return q;
}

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
  return Real::ok;
}

// The fast path takes a token of at most 100 bytes that starts, after one
// sign, with a digit or '.', when fast_float reads all of it: then it is of
// the grammar (fast_float's is the same with '+' left out; inf and nan start
// otherwise), of at most 100 digits, and a result that is not zero has an
// exponent within -146..138. A zero with an exponent part ("0e500",
// "1e-400") goes through check_real for the exponent's range.
Real read_real(const char* b, const char* e, float& value) {
  const char* m = b < e && (*b == '+' || *b == '-') ? b + 1 : b;
  if (m < e && (is_digit(*m) || *m == '.') && e - b <= 100) {
    const auto r = parse_float(b, e, value);
    if (r.ptr == e && r.ec == std::errc()) {
      if (std::isinf(value)) return Real::beyond_float;
      if (value != 0.0f || std::find_if(m, e, [](char c) { return c == 'e' || c == 'E'; }) == e) return Real::ok;
    }
  }
  const Real r = check_real(std::string_view(b, std::size_t(e - b)));
  if (r != Real::ok) return r;
  parse_float(b, e, value);
  return std::isinf(value) ? Real::beyond_float : Real::ok;
}

std::string real_problem(Real r, const char* value, std::string_view t) {
  switch (r) {
    case Real::non_finite: return std::string("has a non-finite ") + value + " (" + quoted(t) + ")";
    case Real::beyond_float: return std::string("has a ") + value + " beyond float range (" + quoted(t) + ")";
    case Real::unreadable:
      return std::string("has a ") + value + " with over 100 digits or an exponent outside -300..300 (" + quoted(t) +
             ")";
    case Real::not_a_number:
    case Real::ok: break;
  }
  return std::string("has a ") + value + " that is not a number (" + quoted(t) + ")";
}

// ---- The chunks --------------------------------------------------------------

namespace {

constexpr std::size_t kNoOffset = std::size_t(-1);

// The three kinds of record a face corner names (v/vt/vn).
enum Kind { kVertex = 0, kTexture = 1, kNormal = 2 };

struct KindNames {
  const char* index;   // "texture": "texture index 0 ..."
  const char* noun;    // "texture coordinate"
  const char* plural;  // "texture coordinates"
};
constexpr KindNames kNames[3] = {{"vertex", "vertex", "vertices"},
                                 {"texture", "texture coordinate", "texture coordinates"},
                                 {"normal", "normal", "normals"}};

std::string records(int kind, std::size_t n) {
  return std::to_string(n) + " " + (n == 1 ? kNames[kind].noun : kNames[kind].plural);
}

// A corner index written relative (-k): resolved once the records of the
// chunks before are counted.
struct RelativeIndex {
  std::size_t corner;  // into the chunk's corner arrays
  int kind;
  std::size_t before;  // records of the kind before its line, in the chunk
  std::int64_t back;   // k
  std::size_t line;    // in the chunk
  std::size_t offset;  // of its corner, in the chunk
};

// The largest positive index of a kind and the first line (in the chunk)
// that uses it.
struct Greatest {
  std::int64_t index = 0;
  std::size_t line = 0;
};

// A chunk's first error: "line <line>: [<noun> <record>] <text>", line and
// record counted in the chunk until the chunks are joined.
struct ChunkError {
  bool failed = false;
  std::size_t line = 0;
  std::size_t offset = 0;  // of the token it is about, in the chunk
  int kind = -1;           // the record it names (Kind), -1: none
  std::size_t record = 0;
  std::string text;
};

}  // namespace

struct ObjChunk {
  std::string_view text;
  std::size_t nul = kNoOffset;  // offset of its first NUL byte
  std::size_t lines = 0;
  std::vector<float> positions;  // 3 per `v`
  std::vector<float> colors;     // empty, or 3 per `v` (1 1 1 where the line has none)
  std::vector<float> normals;    // 3 per `vn` (NaN for one written non-finite)
  std::vector<float> texcoords;  // 2 per `vt`
  std::vector<std::uint32_t> face_sizes;  // corners of each `f` line
  // Per corner, 0-based records, -1 none; ct and cn empty where no corner
  // of the chunk has one.
  std::vector<std::int32_t> cv, ct, cn;
  std::vector<RelativeIndex> relative;
  std::vector<ObjStatement> statements;  // line and face counted in the chunk
  std::size_t triangles = 0;  // of its faces of 3 or more corners
  std::size_t skipped = 0;    // points and line segments
  Greatest greatest[3];
  ChunkError error;
  // Counted in the file, once the chunks before are known (join_chunks).
  std::size_t first_line = 0, first_face = 0, first_triangle = 0, first_corner = 0;
  std::size_t first[3] = {0, 0, 0};  // records of each kind before the chunk
};

ObjParse::ObjParse() = default;
ObjParse::~ObjParse() = default;
ObjParse::ObjParse(ObjParse&&) noexcept = default;
ObjParse& ObjParse::operator=(ObjParse&&) noexcept = default;

namespace {

// Whether [p, e) starts with keyword `k` followed by a separator (`alone`:
// or by the line end).
bool keyword(const char* p, const char* e, std::string_view k, bool alone = false) {
  const std::size_t n = k.size();
  if (std::size_t(e - p) < n || std::memcmp(p, k.data(), n) != 0) return false;
  return (std::size_t(e - p) > n && obj_space(p[n])) || (alone && std::size_t(e - p) == n);
}

// The statement parser of one chunk. Its rules are LoadObj's: leading
// spaces and tabs skipped, '#' starts a comment line, a statement is its
// keyword and a space or tab ("v\t1 2 3" is a vertex, "v\v1 2 3" nothing),
// tokens are separated by spaces and tabs, and a token starting with '#'
// ends a `v`, `vn` or `vt` line.
//  * NUL bytes, and vertical tabs and form feeds outside comment lines, are
//    errors: tinyobjloader ends a line at NUL, and does not take \v or \f for
//    white space (C's isspace and a reader of the file would).
//  * `v`: 3 coordinates, 4 (x y z w; w is not used) or 6 (x y z r g b), each
//    a number of the grammar within float range (read_real).
//  * `vn`: 3 numbers; "nan", "inf" and values beyond float range make the
//    normal NaN (tinyobjloader reads the first two as 0, a usable-looking
//    normal): an invalid normal, replaced by the computed one
//    (docs/robustness.md).
//  * `vt`: u, u v or u v w, finite numbers (w is not used).
//  * `f`: each corner v, v/vt, v//vn or v/vt/vn with integer indices
//    (tinyobjloader's atoi reads "1.5" as 1 and wraps 4294967299 to 3), none
//    0, none beyond 32 bits, no vertex index before the first vertex or
//    beyond the file's vertices (checked when the chunks are joined).
//  * `p` and `l`: counted (one per point index, one per `l` line), not read.
//  * mtllib, usemtl, g, o and s: kept (ObjStatement).
class ChunkParser {
 public:
  explicit ChunkParser(ObjChunk& c) : c_(c) {}

  void run() {
    const std::string_view d = c_.text;
    const bool control = std::memchr(d.data(), '\v', d.size()) || std::memchr(d.data(), '\f', d.size());
    ObjLines lines(d);
    std::string_view text;
    while (lines.next(text)) {
      line_ = lines.number();
      const char* p = text.data();
      const char* e = p + text.size();
      while (p < e && obj_space(*p)) ++p;
      if (p == e || *p == '#') continue;
      token_offset_ = at(p);
      line_bytes_ = text.size() + 1;
      rest_bytes_ = d.size() - at(text.data());
      if (control && std::find_if(p, e, [](char c) { return c == '\v' || c == '\f'; }) != e) {
        fail("vertical tab or form feed (OBJ separates tokens with spaces and tabs only)");
        return;
      }
      if (!statement(p, e)) return;
    }
    c_.lines = lines.number();
  }

 private:
  // Room in `v` for `per` values a line for as many lines as the rest of
  // the chunk holds were each as long as this one: one reservation for an
  // array where a vector's doublings would copy it over and over (and pages
  // reserved but never written are never touched), in huge pages
  // (reserve_huge_estimate, base/memory.h). Made once, when `v` gets its
  // first values.
  template <class T>
  void make_room(std::vector<T>& v, std::size_t per) const {
    if (v.capacity() == 0) detail::reserve_huge_estimate(v, per * (rest_bytes_ / line_bytes_ + 1));
  }

  bool fail(std::string text, int kind = -1, std::size_t record = 0) {
    c_.error = ChunkError{true, line_, token_offset_, kind, record, std::move(text)};
    return false;
  }

  bool statement(const char* p, const char* e) {
    switch (*p) {
      case 'v':
        if (keyword(p, e, "v")) return vertex(p + 2, e);
        if (keyword(p, e, "vn")) return normal(p + 3, e);
        if (keyword(p, e, "vt")) return texcoord(p + 3, e);
        return true;
      case 'f': return keyword(p, e, "f") ? face(p + 2, e) : true;
      case 'l':
        if (keyword(p, e, "l")) ++c_.skipped;
        return true;
      case 'p':
        if (keyword(p, e, "p")) points(p + 2, e);
        return true;
      default: keep(p, e); return true;
    }
  }

  // The next token from `p` on, up to `e`: [b, p) after the call; false at
  // the line end or (with `comment_ends`) at a token starting with '#'.
  static bool token(const char*& p, const char* e, const char*& b, bool comment_ends) {
    while (p < e && obj_space(*p)) ++p;
    if (p == e || (comment_ends && *p == '#')) return false;
    b = p;
    while (p < e && !obj_space(*p)) ++p;
    return true;
  }

  // Up to `max` numbers of a `v`, `vn` or `vt` line into `out` (the rest
  // counted in `n`), each checked with `check(Real, index, token)`.
  template <class Check>
  static bool numbers(const char* p, const char* e, float* out, int max, int& n, Check&& check) {
    n = 0;
    const char* b = nullptr;
    while (token(p, e, b, true)) {
      float x = 0.0f;
      const Real r = read_real(b, p, x);
      if (!check(r, n, std::string_view(b, std::size_t(p - b)), x)) return false;
      if (n < max) out[n] = x;
      ++n;
    }
    return true;
  }

  bool vertex(const char* p, const char* e) {
    const std::size_t record = c_.positions.size() / 3 + 1;
    float v[6];
    int n = 0;
    const bool ok = numbers(p, e, v, 6, n, [&](Real r, int k, std::string_view t, float&) {
      return r == Real::ok || fail(real_problem(r, k < 3 ? "coordinate" : "value", t), kVertex, record);
    });
    if (!ok) return false;
    if (n < 3)
      return fail("has " + std::to_string(n) + " coordinate" + (n == 1 ? "" : "s") + " (3 needed)", kVertex, record);
    if (n == 5 || n > 6)
      return fail("has " + std::to_string(n) + " values (x y z, x y z w or x y z r g b)", kVertex, record);
    make_room(c_.positions, 3);
    c_.positions.insert(c_.positions.end(), v, v + 3);
    if (n == 6 && c_.colors.empty()) {
      detail::reserve_huge_estimate(c_.colors, c_.positions.capacity());
      c_.colors.assign(3 * (record - 1), 1.0f);
    }
    if (n == 6) c_.colors.insert(c_.colors.end(), v + 3, v + 6);
    else if (!c_.colors.empty()) c_.colors.insert(c_.colors.end(), 3, 1.0f);
    return true;
  }

  bool normal(const char* p, const char* e) {
    const std::size_t record = c_.normals.size() / 3 + 1;
    float v[3];
    int n = 0;
    bool nonfinite = false;
    const bool ok = numbers(p, e, v, 3, n, [&](Real r, int, std::string_view t, float&) {
      if (r == Real::non_finite || r == Real::beyond_float) nonfinite = true;
      else if (r != Real::ok) return fail(real_problem(r, "value", t), kNormal, record);
      return true;
    });
    if (!ok) return false;
    if (n != 3) return fail("has " + std::to_string(n) + " value" + (n == 1 ? "" : "s") + " (3 needed)", kNormal, record);
    if (nonfinite) v[0] = v[1] = v[2] = std::numeric_limits<float>::quiet_NaN();
    make_room(c_.normals, 3);
    c_.normals.insert(c_.normals.end(), v, v + 3);
    return true;
  }

  bool texcoord(const char* p, const char* e) {
    const std::size_t record = c_.texcoords.size() / 2 + 1;
    float v[3] = {0.0f, 0.0f, 0.0f};
    int n = 0;
    const bool ok = numbers(p, e, v, 3, n, [&](Real r, int, std::string_view t, float&) {
      return r == Real::ok || fail(real_problem(r, "value", t), kTexture, record);
    });
    if (!ok) return false;
    if (n < 1 || n > 3)
      return fail("has " + std::to_string(n) + " value" + (n == 1 ? "" : "s") + " (u, u v or u v w)", kTexture, record);
    make_room(c_.texcoords, 2);
    c_.texcoords.insert(c_.texcoords.end(), v, v + 2);
    return true;
  }

  bool face(const char* p, const char* e);
  bool corner(std::string_view tok, std::int32_t (&index)[3]);
  bool index(std::string_view field, std::string_view corner, int kind, std::int32_t& out);

  void points(const char* p, const char* e) {
    const char* b = nullptr;
    while (token(p, e, b, true)) ++c_.skipped;
  }

  // mtllib, usemtl, g, o and s; anything else is not read (as LoadObj).
  void keep(const char* p, const char* e) {
    ObjStatement s;
    if (keyword(p, e, "mtllib")) {
      s.kind = ObjStatement::mtllib;
      s.argument.assign(p + 7, e);  // LoadObj: the text after "mtllib" and one separator
    } else if (keyword(p, e, "usemtl", true)) {
      s.kind = ObjStatement::usemtl;
      std::size_t i = 6;
      const std::string_view rest(p, std::size_t(e - p));
      s.argument = std::string(next_token(rest, i));
    } else if (keyword(p, e, "g", true)) {
      s.kind = ObjStatement::group;
    } else if (keyword(p, e, "o", true)) {
      s.kind = ObjStatement::object;
    } else if (keyword(p, e, "s", true)) {
      s.kind = ObjStatement::smoothing;
    } else {
      return;
    }
    s.line = line_;
    s.face = c_.face_sizes.size();
    s.text.assign(p, e);
    c_.statements.push_back(std::move(s));
  }

  // The offset in the chunk of the token being read.
  std::size_t at(const char* p) const { return std::size_t(p - c_.text.data()); }

  ObjChunk& c_;
  std::size_t line_ = 0;
  std::size_t token_offset_ = 0;
  std::size_t line_bytes_ = 1, rest_bytes_ = 0;  // of the line being read (with its end), and from it to the chunk's end
  bool texture_column_ = false, normal_column_ = false;  // c_.ct, c_.cn are filled
};

bool ChunkParser::face(const char* p, const char* e) {
  std::uint32_t corners = 0;
  const char* b = nullptr;
  while (token(p, e, b, false)) {
    token_offset_ = at(b);
    std::int32_t ix[3] = {-1, -1, -1};
    if (!corner(std::string_view(b, std::size_t(p - b)), ix)) return false;
    const bool texture = ix[kTexture] != -1, normal = ix[kNormal] != -1;
    if (texture && !texture_column_) {
      detail::reserve_huge_estimate(c_.ct, c_.cv.capacity());
      c_.ct.assign(c_.cv.size(), -1);
      texture_column_ = true;
    }
    if (normal && !normal_column_) {
      detail::reserve_huge_estimate(c_.cn, c_.cv.capacity());
      c_.cn.assign(c_.cv.size(), -1);
      normal_column_ = true;
    }
    c_.cv.push_back(ix[kVertex]);
    if (texture_column_) c_.ct.push_back(ix[kTexture]);
    if (normal_column_) c_.cn.push_back(ix[kNormal]);
    ++corners;
  }
  if (c_.face_sizes.empty()) {
    // The first face: room for faces as long as it (make_room), each of
    // its corner count.
    make_room(c_.face_sizes, 1);
    const std::size_t room = std::max<std::size_t>(corners, 1) * c_.face_sizes.capacity();
    detail::reserve_huge_estimate(c_.cv, room);
    if (texture_column_) detail::reserve_huge_estimate(c_.ct, room);
    if (normal_column_) detail::reserve_huge_estimate(c_.cn, room);
  }
  c_.face_sizes.push_back(corners);
  if (corners >= 3) c_.triangles += corners - 2;
  return true;
}

// One corner token: v, v/vt, v//vn or v/vt/vn. A relative index gets the
// placeholder -2 until it is resolved.
bool ChunkParser::corner(std::string_view tok, std::int32_t (&ix)[3]) {
  constexpr std::size_t npos = std::string_view::npos;
  const std::size_t s1 = tok.find('/');
  const std::size_t s2 = s1 == npos ? s1 : tok.find('/', s1 + 1);
  const bool forms = s1 != 0 && (s2 == npos || tok.find('/', s2 + 1) == npos) && (s1 == npos || s1 + 1 < tok.size()) &&
                     (s2 == npos || s2 + 1 < tok.size());
  if (tok[0] == '#') return fail("a comment after a face's corners (tinyobjloader reads it as a corner)");
  if (!forms) return fail("face corner " + quoted(tok) + " is not v, v/vt, v//vn or v/vt/vn");
  if (!index(tok.substr(0, s1), tok, kVertex, ix[kVertex])) return false;
  if (s1 == npos) return true;
  const std::string_view vt = tok.substr(s1 + 1, s2 == npos ? npos : s2 - s1 - 1);
  if (!vt.empty() && !index(vt, tok, kTexture, ix[kTexture])) return false;
  if (s2 != npos && !index(tok.substr(s2 + 1), tok, kNormal, ix[kNormal])) return false;
  return true;
}

// One index field of a corner: 1-based, or -k for the k-th record before the
// line. A texture or normal index that names no record leaves the corner
// without one (join_chunks warns); the vertex index must name a vertex.
bool ChunkParser::index(std::string_view field, std::string_view corner, int kind, std::int32_t& out) {
  std::size_t i = 0;
  const bool negative = !field.empty() && field[0] == '-';
  if (!field.empty() && (field[0] == '+' || field[0] == '-')) ++i;
  if (i == field.size()) return fail("face corner " + quoted(corner) + " has an index that is not an integer");
  std::int64_t value = 0;
  for (; i < field.size(); ++i) {
    if (!is_digit(field[i])) return fail("face corner " + quoted(corner) + " has an index that is not an integer");
    if (value <= std::numeric_limits<std::int32_t>::max()) value = value * 10 + (field[i] - '0');
  }
  if (value > std::numeric_limits<std::int32_t>::max())
    return fail(std::string(kNames[kind].index) + " index " + shorten(field, 40) + " is beyond 32 bits");
  if (value == 0)
    return fail(std::string(kNames[kind].index) + " index 0 in face corner " + quoted(corner) +
                " (OBJ indices start at 1)");
  if (negative) {
    const std::size_t before = kind == kVertex    ? c_.positions.size() / 3
                               : kind == kNormal ? c_.normals.size() / 3
                                                 : c_.texcoords.size() / 2;
    c_.relative.push_back(RelativeIndex{c_.cv.size(), kind, before, value, line_, token_offset_});
    out = -2;
    return true;
  }
  out = std::int32_t(value - 1);
  if (value > c_.greatest[kind].index) c_.greatest[kind] = Greatest{value, line_};
  return true;
}

// ---- Splitting and joining ---------------------------------------------------

// Chunks of about `target` bytes, each ending just after a '\n' (a line end
// whatever the line ends around it: ObjLines), the last at the data's end.
std::vector<ObjChunk> split_chunks(std::string_view d) {
  const std::size_t threads = std::size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  const std::size_t target = std::max<std::size_t>(std::size_t(1) << 20, d.size() / (4 * threads) + 1);
  std::vector<ObjChunk> chunks;
  std::size_t begin = 0;
  while (begin < d.size()) {
    std::size_t end = d.size();
    if (d.size() - begin > target) {
      const void* nl = std::memchr(d.data() + begin + target, '\n', d.size() - begin - target);
      if (nl) end = std::size_t(static_cast<const char*>(nl) - d.data()) + 1;
    }
    chunks.emplace_back();
    chunks.back().text = d.substr(begin, end - begin);
    begin = end;
  }
  return chunks;
}

void parse_chunk(ObjChunk& c) {
  const void* nul = std::memchr(c.text.data(), '\0', c.text.size());
  if (nul) {
    c.nul = std::size_t(static_cast<const char*>(nul) - c.text.data());
    return;
  }
  ChunkParser(c).run();
}

// The message of a chunk's error, its line and record counted in the file.
Status chunk_status(const ObjChunk& c) {
  const ChunkError& e = c.error;
  std::string m = line_prefix(c.first_line + e.line);
  if (e.kind >= 0) m += std::string(kNames[e.kind].noun) + " " + std::to_string(c.first[e.kind] + e.record) + " ";
  return Status::error(m + e.text);
}

// What resolving a chunk's relative indices found: the first vertex index
// before the first vertex (an error), the first texture or normal index
// before the first of its records (a warning).
struct Resolved {
  bool failed = false;
  std::size_t offset = 0;  // of its corner, in the chunk
  std::string error;
  std::string warning[3];
};

void resolve_relative(ObjChunk& c, Resolved& out) {
  for (const RelativeIndex& r : c.relative) {
    const std::size_t before = c.first[r.kind] + r.before;
    const std::int64_t record = std::int64_t(before) - r.back;
    std::vector<std::int32_t>& column = r.kind == kVertex ? c.cv : r.kind == kTexture ? c.ct : c.cn;
    // (A corner whose later field failed was never stored: only the error
    // counts then.)
    if (r.corner < column.size()) column[r.corner] = record >= 0 ? std::int32_t(record) : -1;
    if (record >= 0) continue;
    const std::size_t line = c.first_line + r.line;
    const std::string what = "relative " + std::string(kNames[r.kind].index) + " index -" + std::to_string(r.back) +
                             " is before the first " + kNames[r.kind].noun + " (the file has " +
                             records(r.kind, before) + " before this line)";
    if (r.kind == kVertex) {
      out.failed = true;
      out.offset = r.offset;
      out.error = line_prefix(line) + what;
      return;
    }
    if (out.warning[r.kind].empty())
      out.warning[r.kind] = line_prefix(line) + what +
                            (r.kind == kNormal ? ": the normal is computed" : ": the corner has none");
  }
}

// The chunks' positions in the file: the lines, records, faces, corners and
// triangles before each (valid up to the first chunk that failed).
void place_chunks(ObjParse& p) {
  std::size_t line = 0, face = 0, triangle = 0, corner = 0, rec[3] = {0, 0, 0};
  for (ObjChunk& c : p.chunks) {
    c.first_line = line;
    c.first_face = face;
    c.first_triangle = triangle;
    c.first_corner = corner;
    for (int k = 0; k < 3; ++k) c.first[k] = rec[k];
    line += c.lines;
    face += c.face_sizes.size();
    triangle += c.triangles;
    corner += c.cv.size();
    rec[kVertex] += c.positions.size() / 3;
    rec[kTexture] += c.texcoords.size() / 2;
    rec[kNormal] += c.normals.size() / 3;
  }
  p.vertices = rec[kVertex];
  p.texcoords = rec[kTexture];
  p.normals = rec[kNormal];
  p.faces = face;
}

// The largest positive index of `kind` over the chunks, its line counted
// in the file (the first that uses it).
Greatest greatest_in_file(const ObjParse& p, int kind) {
  Greatest g;
  for (const ObjChunk& c : p.chunks)
    if (c.greatest[kind].index > g.index) g = Greatest{c.greatest[kind].index, c.first_line + c.greatest[kind].line};
  return g;
}

// A face's texture or normal index beyond the file's records: one warning
// for each kind, naming the first line with the largest.
void add_range_warnings(const ObjParse& p, Warnings& warnings) {
  for (int kind : {kTexture, kNormal}) {
    const Greatest g = greatest_in_file(p, kind);
    const std::size_t have = kind == kNormal ? p.normals : p.texcoords;
    if (g.index > 0 && std::size_t(g.index) > have)
      warnings.push_back(line_prefix(g.line) + "a face uses " + kNames[kind].index + " index " + std::to_string(g.index) +
                         ", but the file has " + records(kind, have) +
                         (kind == kNormal ? ": corners naming none get computed normals"
                                          : ": corners naming none have no texture coordinates"));
  }
}

// The first error of the file, by line: a NUL byte anywhere first (the
// whole file is text or not), then each chunk's parse error or relative
// vertex index before the first vertex, then a vertex index beyond the
// file's vertices.
Status first_error(std::string_view bytes, ObjParse& p, Warnings& warnings) {
  std::size_t offset = 0;
  for (const ObjChunk& c : p.chunks) {
    if (c.nul != kNoOffset) return check_no_nul(bytes.substr(0, offset + c.nul + 1));
    offset += c.text.size();
  }
  place_chunks(p);
  std::vector<Resolved> resolved(p.chunks.size());
  tbb::parallel_for(std::size_t(0), p.chunks.size(), [&](std::size_t i) { resolve_relative(p.chunks[i], resolved[i]); });
  Resolved warned;
  for (std::size_t i = 0; i < p.chunks.size(); ++i) {
    const ObjChunk& c = p.chunks[i];
    const Resolved& r = resolved[i];
    // Within a chunk the one earlier in the text wins; a relative index is
    // checked before the fields after it in its corner.
    if (r.failed && (!c.error.failed || r.offset <= c.error.offset)) return Status::error(r.error);
    if (c.error.failed) return chunk_status(c);
    for (int k : {kTexture, kNormal})
      if (warned.warning[k].empty()) warned.warning[k] = r.warning[k];
  }
  const Greatest g = greatest_in_file(p, kVertex);
  if (g.index > 0 && std::size_t(g.index) > p.vertices)
    return Status::error(line_prefix(g.line) + "a face uses vertex index " + std::to_string(g.index) +
                         ", but the file has " + records(kVertex, p.vertices));
  for (int k : {kNormal, kTexture})
    if (!warned.warning[k].empty()) warnings.push_back(warned.warning[k]);
  add_range_warnings(p, warnings);
  return Status::success();
}

}  // namespace

Status parse_obj_text(std::string_view bytes, ObjParse& out, Warnings& warnings) {
  ObjParse p;
  p.chunks = split_chunks(bytes);
  if (p.chunks.size() == 1) parse_chunk(p.chunks[0]);
  else tbb::parallel_for(std::size_t(0), p.chunks.size(), [&](std::size_t i) { parse_chunk(p.chunks[i]); });
  if (Status s = first_error(bytes, p, warnings); !s) return s;
  for (ObjChunk& c : p.chunks) {
    p.skipped += c.skipped;
    p.colors = p.colors || !c.colors.empty();
    for (ObjStatement& s : c.statements) {
      s.line += c.first_line;
      s.face += c.first_face;
      p.statements.push_back(std::move(s));
    }
    c.statements.clear();
  }
  out = std::move(p);
  return Status::success();
}

// ---- The mesh ---------------------------------------------------------------

namespace {

// Copies each chunk's `field` (`per` floats per record, records counted by
// `first[kind]`) into `out`, in parallel.
void gather_records(const ObjParse& p, std::vector<float> ObjChunk::*field, int kind, std::size_t per,
                    std::vector<float>& out) {
  const std::size_t total = kind == kVertex ? p.vertices : kind == kNormal ? p.normals : p.texcoords;
  detail::resize_huge(out, per * total);
  tbb::parallel_for(std::size_t(0), p.chunks.size(), [&](std::size_t i) {
    const ObjChunk& c = p.chunks[i];
    std::copy((c.*field).begin(), (c.*field).end(), out.data() + per * c.first[kind]);
  });
}

// The positions and, where some `v` line has r g b that is not white, the
// colours (tinyobjloader's default 1 1 1 for the others: OpenGL's default
// current colour, so all-white colours are no colours).
void build_vertices(const ObjParse& p, Mesh& m) {
  gather_records(p, &ObjChunk::positions, kVertex, 3, m.positions);
  m.counts.file_vertices = p.vertices;
  const auto white = [](const ObjChunk& c) {
    return std::all_of(c.colors.begin(), c.colors.end(), [](float x) { return x == 1.0f; });
  };
  if (!p.colors || std::all_of(p.chunks.begin(), p.chunks.end(), white)) return;
  detail::resize_huge(m.colors, 4 * p.vertices);
  tbb::parallel_for(std::size_t(0), p.chunks.size(), [&](std::size_t i) {
    const ObjChunk& c = p.chunks[i];
    const std::size_t n = c.positions.size() / 3;
    float* dst = m.colors.data() + 4 * c.first[kVertex];
    for (std::size_t v = 0; v < n; ++v) {
      if (c.colors.empty()) std::fill_n(dst + 4 * v, 3, 1.0f);
      else std::copy_n(&c.colors[3 * v], 3, dst + 4 * v);
      dst[4 * v + 3] = 1.0f;
    }
  });
}

// What one chunk's faces add: the counts, and whether a corner names a
// normal or a texture coordinate record of the file.
struct FaceStats {
  LoadCounts counts;
  bool corner_normal = false, corner_texcoord = false;
};

// Where build_faces writes.
struct FaceOutput {
  Mesh& m;
  bool normals, texcoords, materials;  // whether corner_normals, corner_texcoords, triangle_material are filled
  const std::vector<ObjMaterialChange>& changes;
  std::size_t nn, nt;  // normal and texture coordinate records in the file
};

// A corner's record of a kind with `count` records, kNoNormal where it
// names none.
std::uint32_t corner_record(const std::vector<std::int32_t>& column, std::size_t corner, std::size_t count) {
  if (column.empty()) return kNoNormal;
  const std::int32_t r = column[corner];
  return r >= 0 && std::size_t(r) < count ? std::uint32_t(r) : kNoNormal;
}

// The material of face record `face`: the last change at or before it.
std::int32_t material_of(const std::vector<ObjMaterialChange>& changes, std::size_t& next, std::int32_t& current,
                         std::size_t face) {
  while (next < changes.size() && changes[next].face <= face) current = changes[next++].material;
  return current;
}

// Chunk `c`'s faces into the mesh at its place: each polygon's count - 2
// triangles (a triangle is its own; triangulate_polygon's otherwise), each
// triangle corner with the record of the polygon corner it is (found by
// vertex: a polygon's triangles name its vertices).
void build_chunk_faces(const ObjChunk& c, const FaceOutput& o, FaceStats& st) {
  Mesh& m = o.m;
  std::size_t next = 0;
  std::int32_t material = -1;
  std::vector<std::uint32_t> tri;
  std::size_t corner = 0, t = c.first_triangle;
  for (std::size_t f = 0; f < c.face_sizes.size(); ++f) {
    const std::size_t k = c.face_sizes[f], first = corner;
    corner += k;
    // (The corner indices are records of the file by now: non-negative.)
    const std::uint32_t* face = reinterpret_cast<const std::uint32_t*>(c.cv.data() + first);
    const std::int32_t mat = material_of(o.changes, next, material, c.first_face + f);
    if (!count_face(face, k, st.counts)) continue;
    tri.clear();
    if (k == 3) tri.assign(face, face + 3);
    else triangulate_polygon(m.positions.data(), face, k, tri);
    for (std::size_t j = 0; j < tri.size(); ++j) {
      std::size_t at = first;
      if (k > 3)
        while (at + 1 < first + k && std::uint32_t(c.cv[at]) != tri[j]) ++at;
      else at = first + j;
      m.triangles[3 * t + j] = tri[j];
      const std::uint32_t n = corner_record(c.cn, at, o.nn), x = corner_record(c.ct, at, o.nt);
      st.corner_normal = st.corner_normal || n != kNoNormal;
      st.corner_texcoord = st.corner_texcoord || x != kNoNormal;
      if (o.normals) m.corner_normals[3 * t + j] = n;
      if (o.texcoords) m.corner_texcoords[3 * t + j] = x;
    }
    for (std::size_t j = 0; j < k - 2; ++j, ++t) {
      m.triangle_source[t] = std::uint32_t(c.first_face + f);
      if (o.materials) m.triangle_material[t] = mat;
    }
  }
}

void add_counts(const LoadCounts& from, LoadCounts& to) {
  to.polygons_triangulated += from.polygons_triangulated;
  to.repeated_index_faces += from.repeated_index_faces;
  to.skipped_elements += from.skipped_elements;
}

// Every chunk's faces, in parallel, into arrays sized for all of them.
void build_faces(const ObjParse& p, const std::vector<ObjMaterialChange>& changes, Mesh& m, FaceStats& total) {
  std::size_t triangles = 0;
  bool any_normal = false, any_texcoord = false;
  for (const ObjChunk& c : p.chunks) {
    triangles += c.triangles;
    any_normal = any_normal || !c.cn.empty();
    any_texcoord = any_texcoord || !c.ct.empty();
  }
  FaceOutput o{m, any_normal && p.normals > 0, any_texcoord && p.texcoords > 0, !m.materials.empty(), changes,
               p.normals, p.texcoords};
  detail::resize_huge(m.triangles, 3 * triangles);
  detail::resize_huge(m.triangle_source, triangles);
  if (o.normals) detail::resize_huge(m.corner_normals, 3 * triangles);
  if (o.texcoords) detail::resize_huge(m.corner_texcoords, 3 * triangles);
  if (o.materials) detail::resize_huge(m.triangle_material, triangles);
  std::vector<FaceStats> stats(p.chunks.size());
  tbb::parallel_for(std::size_t(0), p.chunks.size(), [&](std::size_t i) { build_chunk_faces(p.chunks[i], o, stats[i]); });
  for (const FaceStats& s : stats) {
    add_counts(s.counts, total.counts);
    total.corner_normal = total.corner_normal || s.corner_normal;
    total.corner_texcoord = total.corner_texcoord || s.corner_texcoord;
  }
}

}  // namespace

void build_obj_mesh(const ObjParse& p, const std::vector<ObjMaterialChange>& materials, Mesh& m,
                    std::vector<float>& normals, std::vector<float>& texcoords) {
  build_vertices(p, m);
  gather_records(p, &ObjChunk::normals, kNormal, 3, normals);
  gather_records(p, &ObjChunk::texcoords, kTexture, 2, texcoords);
  FaceStats st;
  build_faces(p, materials, m, st);
  m.counts.file_faces = p.faces;
  add_counts(st.counts, m.counts);
  m.counts.skipped_elements += p.skipped;
  if (st.corner_normal) {
    m.normals = normals;
    for (std::size_t i = 0; i < m.normals.size() / 3; ++i)
      if (!usable_normal(&m.normals[3 * i])) ++m.counts.invalid_normals;
  } else {
    m.corner_normals.clear();
  }
  if (st.corner_texcoord) m.texcoords = texcoords;
  else m.corner_texcoords.clear();
}

}  // namespace litbake::detail

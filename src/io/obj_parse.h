// io/obj_parse.h: litbake's OBJ parser (obj_parse.cpp): the lines of an OBJ
// file read and checked in one pass, in parallel chunks split at line
// boundaries, then the records joined into a Mesh. obj_read.cpp runs it and
// reads the MTL libraries between the two steps; its MTL check and the OBJ
// writer's MTL copy use the line and number rules declared here. Internal.
//
// The rules are those tinyobjloader 2.0.0rc10 reads by (tiny_obj_loader.h:
// safeGetline, IS_SPACE, tryParseDouble, fixIndex, LoadObj), where a file
// means one thing: what tinyobjloader would read otherwise than written (a
// word as 0, an index beyond 32 bits wrapped, a NUL ending a line) is an
// error naming the line instead (docs/robustness.md). tinyobjloader stays
// the tests' oracle: every OBJ of the corpus gives the same mesh through both
// (tests/io/test_obj_oracle.cpp).
#pragma once

#include <litbake/mesh.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace litbake::detail {

// ---- Lines ---------------------------------------------------------------

// The lines of an OBJ or MTL file as tinyobjloader's safeGetline splits
// them: a line ends at "\r\n", at a lone '\r' or at '\n', and the end of the
// data ends the last line (no empty line after a final line end). Lines are
// numbered from 1.
class ObjLines {
 public:
  explicit ObjLines(std::string_view data) : d_(data) {
    next_lf_ = find('\n', 0);
    next_cr_ = find('\r', 0);
  }

  bool next(std::string_view& line) {
    if (pos_ >= d_.size()) return false;
    if (next_lf_ < pos_) next_lf_ = find('\n', pos_);
    if (next_cr_ < pos_) next_cr_ = find('\r', pos_);
    const std::size_t end = next_lf_ < next_cr_ ? next_lf_ : next_cr_;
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

// "line 12: ", the prefix of a message about a line.
std::string line_prefix(std::size_t line);

// A NUL byte ends tinyobjloader's view of a line (it reads a line as a C
// string), so "v 1 0\0 5" would read as (1, 0, 0): a text file has none, and
// the first is an error naming its line.
Status check_no_nul(std::string_view data);

// The separator between tokens (tinyobjloader's IS_SPACE): space and tab.
inline bool obj_space(char c) { return c == ' ' || c == '\t'; }

// The next token of `s` from `i` on (space and tab separate tokens; empty at
// the end), `i` moved past it.
std::string_view next_token(std::string_view s, std::size_t& i);

// "'<first 40 characters of token>'", for messages.
std::string quoted(std::string_view token);

// ---- Numbers ---------------------------------------------------------------

// What a number token is, against tinyobjloader's tryParseDouble grammar
//   [+-] ( digits [ "." digits ] | "." digits ) [ (e|E) [+-] digits ]
// for the whole token (tryParseDouble stops at the first byte outside it and
// keeps the prefix, or leaves the default 0).
enum class Real {
  ok,            // a float: read exactly (fast_float, correctly rounded)
  not_a_number,  // e.g. "blah", "1-2", "1e", "1,5", ".": tinyobjloader reads 0 or a prefix
  non_finite,    // "nan", "inf", "1.#IND": no numbers to tinyobjloader either (read as 0)
  beyond_float,  // "1e39", "3.4028236e38": infinite as a float
  unreadable,    // over 100 digits or an exponent outside -300..300 (check_real)
};

// The class of token `t` by the grammar alone (a value beyond float range
// is found by read_real): tryParseDouble's arithmetic (mantissa in a double,
// times pow(5, e), ldexp by e) overflows, underflows or wraps its int
// exponent for tokens of over 100 digits or an exponent outside -300..300,
// so those are `unreadable`, as values of 1e39 or more are `beyond_float`.
Real check_real(std::string_view t);

// Token [b, e) read as a float into `value` (exact: fast_float), with its
// class; `value` is meaningful only for Real::ok.
Real read_real(const char* b, const char* e, float& value);

// "has a <value> that is not a number ('x')" and the like for a token of
// class `r` (not ok); the caller puts the subject before it.
std::string real_problem(Real r, const char* value, std::string_view t);

// ---- The parse -------------------------------------------------------------

// A statement of the file kept for the materials and for the OBJ writer
// (ObjAsset): where it is and what it says.
struct ObjStatement {
  enum Kind : std::uint8_t { mtllib, usemtl, group, object, smoothing };
  Kind kind = group;
  std::size_t line = 0;  // 1-based, in the file
  std::size_t face = 0;  // face records (`f` lines) before it in the file
  std::string text;      // the statement, from its keyword to the line end
  // mtllib: the text after "mtllib" and one separator; usemtl: the name.
  std::string argument;
};

// One chunk's records; what parse_obj_text fills and build_obj_mesh reads.
struct ObjChunk;

// The parse of a whole file: its chunks and the counts over them.
struct ObjParse {
  ObjParse();
  ~ObjParse();
  ObjParse(ObjParse&&) noexcept;
  ObjParse& operator=(ObjParse&&) noexcept;

  std::vector<ObjChunk> chunks;
  std::size_t vertices = 0, normals = 0, texcoords = 0;  // records
  std::size_t faces = 0;                                 // `f` lines
  std::size_t skipped = 0;       // points and line segments (`p` indices, `l` lines)
  bool colors = false;           // some `v` line has r g b
  std::vector<ObjStatement> statements;  // in file order, lines and faces counted in the file
};

// Stage 1: the lines of `bytes` (a UTF-8 byte order mark already removed)
// read and checked, in chunks split at line ends, in parallel. On failure
// the error names the line (the first error in the file, by line).
// Warnings: corners whose normal or texture coordinate names no record.
Status parse_obj_text(std::string_view bytes, ObjParse& out, Warnings& warnings);

// The material of the faces from record `face` on (a usemtl), in face order.
struct ObjMaterialChange {
  std::size_t face;
  std::int32_t material;  // index into Mesh::materials, -1: none
};

// Stage 2: the records into `m` (its materials already set: triangle
// materials are kept only where there are any): positions, colours (none
// when every `v` line's colour is white or absent), triangles with each
// corner's normal and texture coordinate record, triangle_source and
// triangle_material, the counts. `normals` and `texcoords` get every record
// of the file; `m` gets them only where a corner uses one (its
// corner_normals and corner_texcoords are then set, else empty).
void build_obj_mesh(const ObjParse& parse, const std::vector<ObjMaterialChange>& materials, Mesh& m,
                    std::vector<float>& normals, std::vector<float>& texcoords);

}  // namespace litbake::detail

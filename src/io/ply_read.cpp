// io/ply_read.cpp: the PLY reader (ascii, binary little- and big-endian;
// face and tristrips elements).
//
// Written by hand (docs/hand-written.md): OpenMesh 9.0's reader mis-reads
// face elements with a property before vertex_indices (stanford/Armadillo.ply
// in the corpus, ../shared/meshes) and ignores `tristrips`
// (common3d/igea.ply).
//
// The file is mapped (base/file_data.h); binary data is decoded with memcpy
// (and a byte swap for big-endian), ascii with std::from_chars. Every count
// in the header is checked against the bytes that follow it before anything
// is allocated, so a hostile header fails at once instead of exhausting
// memory. A binary vertex element, and a face element of triangles, is read
// in parallel slices (read_element_parallel).
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "base/memory.h"
#include "base/parallel.h"
#include "io/load_shared.h"
#include "io/ply_asset.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace litbake {
namespace {

using detail::FileData;
using detail::is_space;
using detail::parse_number;

// For messages: PLY quotes up to 60 characters of the file.
std::string shorten(std::string_view s) { return detail::shorten(s, 60); }

using Type = detail::PlyType;
using detail::PlyAsset;
using detail::PlyColumn;

std::size_t type_size(Type t) { return detail::ply_type_size(t); }

bool is_integer(Type t) { return t != Type::f32 && t != Type::f64; }

bool parse_type(std::string_view s, Type& t) {
  static constexpr std::pair<std::string_view, Type> names[] = {
      {"char", Type::i8},    {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},
      {"short", Type::i16},  {"int16", Type::i16},   {"ushort", Type::u16}, {"uint16", Type::u16},
      {"int", Type::i32},    {"int32", Type::i32},   {"uint", Type::u32},   {"uint32", Type::u32},
      {"float", Type::f32},  {"float32", Type::f32}, {"double", Type::f64}, {"float64", Type::f64}};
  for (const auto& [name, type] : names)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

// Vertex attributes a vertex property can feed.
enum Slot { kX, kY, kZ, kNX, kNY, kNZ, kR, kG, kB, kA, kS, kT, kSlots };
constexpr int kNoTarget = -1;
constexpr int kIndexList = 100;  // face / tristrips vertex_indices

int vertex_slot(std::string_view n) {
  if (n == "x") return kX;
  if (n == "y") return kY;
  if (n == "z") return kZ;
  if (n == "nx" || n == "normal_x") return kNX;
  if (n == "ny" || n == "normal_y") return kNY;
  if (n == "nz" || n == "normal_z") return kNZ;
  if (n == "red" || n == "r" || n == "diffuse_red") return kR;
  if (n == "green" || n == "g" || n == "diffuse_green") return kG;
  if (n == "blue" || n == "b" || n == "diffuse_blue") return kB;
  if (n == "alpha" || n == "a" || n == "diffuse_alpha") return kA;
  // Texture coordinates, as MeshLab, Blender and Open3D name them.
  if (n == "s" || n == "u" || n == "texture_u" || n == "texture_s") return kS;
  if (n == "t" || n == "v" || n == "texture_v" || n == "texture_t") return kT;
  return kNoTarget;
}

struct Property {
  std::string name;
  std::string type_name, count_type_name;  // as the header spells them
  bool is_list = false;
  Type type = Type::f32;        // scalar type, or a list's item type
  Type count_type = Type::u8;   // list only
  int target = kNoTarget;
  double scale = 1.0;           // colours: integer c -> c / max
  int keep = -1;                // the asset's column it is kept in (PlyAsset::vertex or face), -1: none
};

enum class Kind { vertex, face, tristrips, other };

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
  Kind kind = Kind::other;

  bool fixed_size() const {
    return std::none_of(props.begin(), props.end(), [](const Property& p) { return p.is_list; });
  }
  // Smallest binary record: every list empty.
  std::size_t min_binary_size() const {
    std::size_t s = 0;
    for (const Property& p : props) s += type_size(p.is_list ? p.count_type : p.type);
    return s;
  }
  // "vertices" / "faces" / "'edge' records", for messages.
  std::string plural() const {
    if (kind == Kind::vertex) return "vertices";
    if (kind == Kind::face) return "faces";
    return "'" + name + "' records";
  }
};

enum class Format { ascii, binary_le, binary_be };

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;
  std::vector<std::string> comments;  // "comment ..." and "obj_info ..." lines, trimmed
};

// Header lines are trimmed of spaces, tabs and '\r' and split into words at
// spaces and tabs (a narrower set than is_space, which the ascii data uses).
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// One "element <name> <count>" line: a new element at the end of h.elements.
Status parse_element(const std::vector<std::string_view>& tok, std::string_view line, Header& h) {
  if (tok.size() < 3) return Status::error("PLY element line needs a name and a count: '" + shorten(line) + "'");
  Element e;
  e.name = std::string(tok[1]);
  const auto [p, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
  if (ec != std::errc() || p != tok[2].data() + tok[2].size())
    return Status::error("PLY element '" + shorten(e.name) + "' has a bad count '" + shorten(tok[2]) + "'");
  if (e.name == "vertex") e.kind = Kind::vertex;
  else if (e.name == "face") e.kind = Kind::face;
  else if (e.name == "tristrips") e.kind = Kind::tristrips;
  h.elements.push_back(std::move(e));
  return Status::success();
}

// One "property <type> <name>" or "property list <count type> <type> <name>"
// line: a property of the last element.
Status parse_property(const std::vector<std::string_view>& tok, std::string_view line, Header& h) {
  if (h.elements.empty()) return Status::error("PLY property before any element: '" + shorten(line) + "'");
  Element& e = h.elements.back();
  Property prop;
  if (tok.size() >= 2 && tok[1] == "list") {
    if (tok.size() < 5) return Status::error("PLY list property needs two types and a name: '" + shorten(line) + "'");
    prop.is_list = true;
    if (!parse_type(tok[2], prop.count_type) || !parse_type(tok[3], prop.type))
      return Status::error("unknown PLY property type in '" + shorten(line) + "'");
    if (!is_integer(prop.count_type))
      return Status::error("PLY list '" + shorten(tok[4]) + "' has a non-integer count type");
    prop.name = std::string(tok[4]);
    prop.count_type_name = std::string(tok[2]);
    prop.type_name = std::string(tok[3]);
  } else {
    if (tok.size() < 3) return Status::error("PLY property needs a type and a name: '" + shorten(line) + "'");
    if (!parse_type(tok[1], prop.type)) return Status::error("unknown PLY property type '" + shorten(tok[1]) + "'");
    prop.name = std::string(tok[2]);
    prop.type_name = std::string(tok[1]);
  }
  e.props.push_back(std::move(prop));
  return Status::success();
}

// The header's lines, from "ply" to "end_header": format, elements and their
// properties into `h`, h.data_offset set to the first byte after it.
Status parse_header_lines(std::string_view data, Header& h, Warnings& warnings) {
  if (data.empty()) return Status::error("empty file");
  std::size_t pos = 0;
  bool first = true, have_format = false;
  std::size_t unknown_lines = 0;
  std::string first_unknown;
  while (true) {
    if (pos >= data.size()) return Status::error("PLY header has no end_header line");
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string_view::npos) eol = data.size();
    const std::string_view line = trim(data.substr(pos, eol - pos));
    pos = std::min(eol + 1, data.size());
    if (first) {
      if (line != "ply") return Status::error("not a PLY file (it does not start with 'ply')");
      first = false;
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string_view> tok = split(line);
    const std::string_view key = tok[0];
    if (key == "end_header") break;
    if (key == "comment" || key == "obj_info") {
      h.comments.emplace_back(line);
      continue;
    }
    if (key == "format") {
      if (tok.size() < 2) return Status::error("PLY format line has no format");
      if (tok[1] == "ascii") h.format = Format::ascii;
      else if (tok[1] == "binary_little_endian") h.format = Format::binary_le;
      else if (tok[1] == "binary_big_endian") h.format = Format::binary_be;
      else return Status::error("unsupported PLY format '" + shorten(tok[1]) + "'");
      have_format = true;
    } else if (key == "element") {
      if (Status s = parse_element(tok, line, h); !s) return s;
    } else if (key == "property") {
      if (Status s = parse_property(tok, line, h); !s) return s;
    } else {
      // E.g. assimp/PLY/Wuson.ply has a bare "Created by Blender3D ..."
      // line: harmless, so it is reported, not fatal.
      if (unknown_lines++ == 0) first_unknown = shorten(line);
    }
  }
  if (!have_format) return Status::error("PLY header has no format line");
  if (unknown_lines > 0)
    warnings.push_back("ignored " + std::to_string(unknown_lines) + " unknown PLY header line(s), first: '" +
                       first_unknown + "'");
  // Binary data starts right after "end_header\n" (or "\r\n", handled by trim).
  h.data_offset = pos;
  return Status::success();
}

// Binds each property to what it feeds (Property::target, and a colour's
// scale); a face or tristrips element with records must have an index list.
Status bind_properties(Header& h) {
  for (Element& e : h.elements) {
    for (Property& p : e.props) {
      if (e.kind == Kind::vertex && !p.is_list) {
        p.target = vertex_slot(p.name);
        if (p.target >= kR && p.target <= kA) {
          switch (p.type) {
            case Type::i8: case Type::u8: case Type::i32: case Type::u32: p.scale = 1.0 / 255.0; break;
            case Type::i16: case Type::u16: p.scale = 1.0 / 65535.0; break;
            case Type::f32: case Type::f64: p.scale = 1.0; break;
          }
        }
      } else if ((e.kind == Kind::face || e.kind == Kind::tristrips) && p.is_list &&
                 (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!is_integer(p.type)) return Status::error("PLY " + e.name + " list '" + p.name + "' has a non-integer type");
        // The first index list wins; a second one is data we do not use.
        if (std::none_of(e.props.begin(), e.props.end(), [](const Property& q) { return q.target == kIndexList; }))
          p.target = kIndexList;
      }
    }
    if ((e.kind == Kind::face || e.kind == Kind::tristrips) && e.count > 0 &&
        std::none_of(e.props.begin(), e.props.end(), [](const Property& q) { return q.target == kIndexList; }))
      return Status::error("PLY " + e.name + " element has no vertex_indices list");
  }
  return Status::success();
}

Status parse_header(std::string_view data, Header& h, Warnings& warnings) {
  if (Status s = parse_header_lines(data, h, warnings); !s) return s;
  return bind_properties(h);
}

// ---- what the writer keeps (PlyAsset) -------------------------------------

PlyColumn column_of(const Property& p, std::size_t records) {
  PlyColumn c;
  c.name = p.name;
  c.type_name = p.type_name;
  c.count_type_name = p.count_type_name;
  c.type = p.type;
  c.count_type = p.count_type;
  c.is_list = p.is_list;
  c.role = p.target >= kNX && p.target <= kNZ ? PlyColumn::normal
           : p.target == kS || p.target == kT ? PlyColumn::texcoord
                                               : PlyColumn::other;
  if (c.is_list) {
    c.offsets.reserve(std::size_t(records) + 1);
    c.offsets.push_back(0);
  } else {
    c.data.resize(std::size_t(records) * type_size(c.type));
  }
  return c;
}

// The properties the writer does not replace, each given a column of
// `asset` (Property::keep): of the first vertex element every one but x, y,
// z and the colours; of the face element, where it is the file's only one
// with faces (no second face element, no tristrips), every one but its
// vertex index list. check_counts has bounded the counts by the data.
void choose_kept(Header& h, PlyAsset& asset) {
  Element* vertex = nullptr;
  Element* face = nullptr;
  std::size_t face_elements = 0;
  for (Element& e : h.elements) {
    if (e.kind == Kind::vertex && !vertex) vertex = &e;
    if (e.kind == Kind::face || (e.kind == Kind::tristrips && e.count > 0)) ++face_elements;
    if (e.kind == Kind::face && !face) face = &e;
  }
  for (Property& p : vertex->props) {
    if ((p.target >= kX && p.target <= kZ) || (p.target >= kR && p.target <= kA)) continue;
    p.keep = int(asset.vertex.size());
    asset.vertex.push_back(column_of(p, std::size_t(vertex->count)));
  }
  if (!face || face_elements != 1) return;
  for (Property& p : face->props) {
    if (p.target == kIndexList) continue;
    p.keep = int(asset.face.size());
    asset.face.push_back(column_of(p, std::size_t(face->count)));
  }
}

// A value's bytes (host order) as a double.
double decode(Type t, const unsigned char* b) {
  switch (t) {
    case Type::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
    case Type::u8: return b[0];
    case Type::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case Type::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case Type::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case Type::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
    case Type::f64: { double v; std::memcpy(&v, b, 8); return v; }
  }
  return 0.0;
}

// `v` (read from ascii) in the bytes of type `t`: false where it is not a
// value of the type (an integer out of its range, or not an integer).
bool encode(Type t, double v, unsigned char* out) {
  const auto fits = [&](double lo, double hi) { return v == std::floor(v) && v >= lo && v <= hi; };
  switch (t) {
    case Type::i8: { if (!fits(-128, 127)) return false; const std::int8_t x = std::int8_t(v); std::memcpy(out, &x, 1); return true; }
    case Type::u8: { if (!fits(0, 255)) return false; out[0] = std::uint8_t(v); return true; }
    case Type::i16: { if (!fits(-32768, 32767)) return false; const std::int16_t x = std::int16_t(v); std::memcpy(out, &x, 2); return true; }
    case Type::u16: { if (!fits(0, 65535)) return false; const std::uint16_t x = std::uint16_t(v); std::memcpy(out, &x, 2); return true; }
    case Type::i32: { if (!fits(-2147483648.0, 2147483647.0)) return false; const std::int32_t x = std::int32_t(v); std::memcpy(out, &x, 4); return true; }
    case Type::u32: { if (!fits(0, 4294967295.0)) return false; const std::uint32_t x = std::uint32_t(v); std::memcpy(out, &x, 4); return true; }
    case Type::f32: { const float x = float(v); std::memcpy(out, &x, 4); return true; }
    case Type::f64: std::memcpy(out, &v, 8); return true;
  }
  return false;
}

// ---- value readers -------------------------------------------------------

// What reading a value gave: ok; eof, the data ends (a truncated file);
// eol, an ascii record's line ends before its values do (a record with too
// few values); bad, a value that is not a number of its type.
enum class Got { ok, eof, eol, bad };

template <class T>
T byteswap(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <bool Swap>
class BinaryReader {
 public:
  static constexpr bool binary = true;
  static constexpr bool swapped = Swap;
  BinaryReader(const char* p, const char* end) : p_(p), end_(end) {}

  std::size_t remaining() const { return std::size_t(end_ - p_); }

  Got number(Type t, double& v) {
    switch (t) {
      case Type::i8: return get<std::int8_t>(v);
      case Type::u8: return get<std::uint8_t>(v);
      case Type::i16: return get<std::int16_t>(v);
      case Type::u16: return get<std::uint16_t>(v);
      case Type::i32: return get<std::int32_t>(v);
      case Type::u32: return get<std::uint32_t>(v);
      case Type::f32: return get<float>(v);
      case Type::f64: return get<double>(v);
    }
    return Got::bad;
  }
  Got integer(Type t, std::int64_t& v) {
    switch (t) {
      case Type::i8: return get<std::int8_t>(v);
      case Type::u8: return get<std::uint8_t>(v);
      case Type::i16: return get<std::int16_t>(v);
      case Type::u16: return get<std::uint16_t>(v);
      case Type::i32: return get<std::int32_t>(v);
      case Type::u32: return get<std::uint32_t>(v);
      default: return Got::bad;  // header checks keep floats out of here
    }
  }
  Got skip(Type t, std::uint64_t n) {
    const std::size_t size = type_size(t);
    if (n > remaining() / size) return Got::eof;
    p_ += n * size;
    return Got::ok;
  }
  // Most a list of n items could hold; used to reject absurd list counts.
  bool can_hold(Type t, std::uint64_t n) const { return n <= remaining() / type_size(t); }
  // A value's bytes in the host's order (big-endian data swapped).
  Got raw(Type t, unsigned char* out) {
    const std::size_t n = type_size(t);
    if (remaining() < n) return Got::eof;
    std::memcpy(out, p_, n);
    if constexpr (Swap) std::reverse(out, out + n);
    p_ += n;
    return Got::ok;
  }
  const char* position() const { return p_; }
  void advance(std::size_t n) { p_ += n; }
  std::size_t unread() const { return remaining(); }
  std::string_view last_token() const { return {}; }
  // Binary records have no boundaries to check.
  Got begin_record() { return Got::ok; }
  bool end_record() { return true; }

 private:
  template <class T, class Out>
  Got get(Out& out) {
    if (remaining() < sizeof(T)) return Got::eof;
    T v;
    std::memcpy(&v, p_, sizeof(T));
    if constexpr (Swap && sizeof(T) > 1) v = byteswap(v);
    p_ += sizeof(T);
    out = Out(v);
    return Got::ok;
  }

  const char* p_;
  const char* end_;
};

// Ascii data: one record per line, as the PLY format defines it ("the
// vertices and faces are each described one to a line", Greg Turk, The PLY
// Polygon File Format). A record's values are read from its line only: a
// missing or extra value is an error naming the line (read_failure,
// count_mismatch) instead of shifting every later value. Lines end at '\n'
// ("\r\n" too: '\r' is white space, as \t, \v and \f are). Blank lines
// (white space only) are skipped anywhere; there are no comments in the data
// (a "comment" line is a record whose first value is not a number).
class AsciiReader {
 public:
  static constexpr bool binary = false;
  // `line` is the number of the line at `p`.
  AsciiReader(const char* p, const char* end, std::size_t line) : begin_(p), p_(p), end_(end), line_(line) {}

  // Moves to the next record's line, past blank lines; eof when no data is left.
  Got begin_record() {
    for (;;) {
      skip_blanks();
      if (p_ == end_) return Got::eof;
      if (*p_ != '\n') break;
      ++p_;
      ++line_;
    }
    record_ = p_;
    record_line_ = line_;
    in_record_ = true;
    return Got::ok;
  }
  // After a record's values: true (and past its line end) when nothing but
  // white space is left on the line.
  bool end_record() {
    skip_blanks();
    if (p_ < end_ && *p_ != '\n') return false;
    if (p_ < end_) {
      ++p_;
      ++line_;
    }
    in_record_ = false;
    return true;
  }

  Got number(Type, double& v) {
    if (const Got g = next_token(); g != Got::ok) return g;
    return parse_number(last_token(), v) ? Got::ok : Got::bad;
  }
  Got integer(Type, std::int64_t& v) {
    if (const Got g = next_token(); g != Got::ok) return g;
    return parse_integer(last_token(), v) ? Got::ok : Got::bad;
  }
  Got skip(Type, std::uint64_t n) {
    for (std::uint64_t i = 0; i < n; ++i)
      if (const Got g = next_token(); g != Got::ok) return g;
    return Got::ok;
  }
  // The next value as the bytes of type `t` (encode): bad where it is not a
  // value of the type.
  Got raw(Type t, unsigned char* out) {
    if (const Got g = next_token(); g != Got::ok) return g;
    double v = 0.0;
    if (t == Type::f32 || t == Type::f64) {
      if (!parse_number(last_token(), v)) return Got::bad;
    } else {
      std::int64_t i = 0;
      if (!parse_integer(last_token(), i)) return Got::bad;
      v = double(i);
    }
    return encode(t, v, out) ? Got::ok : Got::bad;
  }
  // An ascii value takes at least 2 bytes ("0 "), so a list count above half
  // the bytes left on the record's line cannot be real.
  bool can_hold(Type, std::uint64_t n) const { return n <= std::size_t(line_end(p_) - p_) / 2 + 1; }
  std::string_view last_token() const { return {tok_begin_, std::size_t(tok_end_ - tok_begin_)}; }
  // Bytes from the next token on, if there is one; the line it is on is
  // then line().
  std::size_t unread() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    return std::size_t(end_ - p_);
  }
  std::size_t line() const { return line_; }
  // The last line that holds more than white space.
  std::size_t last_data_line() const {
    const char* q = end_;
    while (q > begin_ && is_space(q[-1])) --q;
    if (q >= p_) return line_ + std::size_t(std::count(p_, q, '\n'));
    return line_ - std::size_t(std::count(q, p_, '\n'));
  }
  std::size_t record_line() const { return record_line_; }
  // Between begin_record and end_record: a record's line is being read.
  bool in_record() const { return in_record_; }
  // The current record's line, from its first value to the line end.
  std::string_view record_text() const { return {record_, std::size_t(line_end(record_) - record_)}; }

  // A whole token as an integer; some writers print integers as "3.0", so a
  // float is accepted if it is one.
  static bool parse_integer(std::string_view t, std::int64_t& v) {
    if (parse_number(t, v)) return true;
    double d;
    if (parse_number(t, d) && std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e15) {
      v = std::int64_t(d);
      return true;
    }
    return false;
  }

 private:
  void skip_blanks() {
    while (p_ < end_ && *p_ != '\n' && is_space(*p_)) ++p_;
  }
  const char* line_end(const char* from) const {
    const void* nl = std::memchr(from, '\n', std::size_t(end_ - from));
    return nl ? static_cast<const char*>(nl) : end_;
  }
  // The next token of the record's line: eol where the line ends first, eof
  // where the data ends (or only white space follows: a truncated file).
  Got next_token() {
    skip_blanks();
    if (p_ == end_ || *p_ == '\n') {
      const char* q = p_;
      while (q < end_ && is_space(*q)) ++q;
      return q == end_ ? Got::eof : Got::eol;
    }
    tok_begin_ = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    tok_end_ = p_;
    return Got::ok;
  }

  const char* begin_;
  const char* p_;
  const char* end_;
  std::size_t line_;
  const char* record_ = nullptr;
  std::size_t record_line_ = 0;
  bool in_record_ = false;
  const char* tok_begin_ = nullptr;
  const char* tok_end_ = nullptr;
};

// ---- element readers -----------------------------------------------------

// What the element readers fill, and how faces wait for the vertices.
struct Loaded {
  std::uint64_t vertex_count = 0;  // from the header, known before any element is read
  bool have_normals = false, have_colors = false, have_texcoords = false;
  Mesh mesh;
  PlyAsset* asset = nullptr;  // the kept properties' columns (Property::keep)
  bool positions_ready = false;   // the vertex element has been read
  // Faces seen before the vertex element (any element order is legal) wait
  // here until positions exist, and so do all faces after them, which keeps
  // triangle_source in file order.
  std::vector<std::uint32_t> deferred_indices;
  std::vector<std::uint32_t> deferred_sizes;
  std::uint64_t deferred_first_record = 0;
  std::vector<std::uint32_t> poly;   // scratch: one face's indices
  std::vector<std::uint32_t> strip;  // scratch: one strip

  // Whether faces go straight into the mesh (so reserving room is worth it).
  bool adding_directly() const { return positions_ready && deferred_sizes.empty(); }

  // The column property `p` of element `e` is kept in.
  PlyColumn& column(const Element& e, const Property& p) {
    return (e.kind == Kind::vertex ? asset->vertex : asset->face)[std::size_t(p.keep)];
  }

  // Face record number mesh.counts.file_faces (then counted) with `k`
  // indices: added now, or deferred until flush_deferred.
  void add_face(const std::uint32_t* f, std::size_t k) {
    const std::uint64_t record = mesh.counts.file_faces++;
    if (!adding_directly()) {
      if (deferred_sizes.empty()) deferred_first_record = record;
      deferred_indices.insert(deferred_indices.end(), f, f + k);
      deferred_sizes.push_back(std::uint32_t(k));
      return;
    }
    detail::add_face(mesh, f, k, std::uint32_t(record));
  }

  void flush_deferred() {
    std::size_t offset = 0;
    for (std::size_t i = 0; i < deferred_sizes.size(); ++i) {
      detail::add_face(mesh, deferred_indices.data() + offset, deferred_sizes[i],
                       std::uint32_t(deferred_first_record + i));
      offset += deferred_sizes[i];
    }
    deferred_indices = {};
    deferred_sizes = {};
  }
};

// "vertex", "face" or "'edge' record", for messages.
std::string record_name(const Element& e) {
  return e.kind == Kind::vertex ? "vertex" : e.kind == Kind::face ? "face" : "'" + e.name + "' record";
}

// An ascii record whose line holds more or fewer values than its properties
// take: "line 14: face 2 has 5 values; its properties (vertex_indices:
// count 3) take 4". A list takes its count and that many items.
std::string count_mismatch(const AsciiReader& r, const Element& e, std::uint64_t record) {
  const std::string_view text = r.record_text();
  std::vector<std::string_view> tokens;
  for (std::size_t i = 0; i < text.size();) {
    while (i < text.size() && is_space(text[i])) ++i;
    const std::size_t b = i;
    while (i < text.size() && !is_space(text[i])) ++i;
    if (i > b) tokens.push_back(text.substr(b, i - b));
  }
  std::uint64_t take = 0;
  bool known = true;
  std::string names;
  std::size_t named = 0;
  for (const Property& p : e.props) {
    if (++named <= 8) {
      if (!names.empty()) names += ' ';
      names += shorten(p.name);  // appended piecewise: GCC 12 warns -Wrestrict on " " + std::string&&
    } else if (named == 9) {
      names += " ...";
    }
    if (!p.is_list) {
      ++take;
      continue;
    }
    std::int64_t n = -1;
    if (take < tokens.size() && AsciiReader::parse_integer(tokens[std::size_t(take)], n) && n >= 0) {
      if (named <= 8) names += ": count " + std::to_string(n);
      take += 1 + std::uint64_t(n);
    } else {
      known = false;  // the count is missing: the record's size is not known
      break;
    }
  }
  const std::size_t have = tokens.size();
  return "line " + std::to_string(r.record_line()) + ": " + record_name(e) + " " + std::to_string(record) + " has " +
         std::to_string(have) + (have == 1 ? " value" : " values") + "; its properties (" + names + ") take " +
         (known ? std::to_string(take) : "at least " + std::to_string(take + 1));
}

// The error for a value of record `record` of `e` that could not be read.
template <class R>
Status read_failure(Got g, R& r, const Element& e, std::uint64_t record, const char* value = "value") {
  constexpr bool ascii = !R::binary;
  if (g == Got::eof) {
    std::string m = std::string(ascii ? "truncated ascii PLY: " : "truncated binary PLY: ") + std::to_string(record) +
                    " of " + std::to_string(e.count) + " " + e.plural() + " read";
    // Ascii: what the last line holds, when the data ends inside a record.
    if constexpr (ascii) {
      if (r.in_record()) m += " (" + count_mismatch(r, e, record) + ")";
      else m += " (the data ends on line " + std::to_string(r.last_data_line()) + ")";
    }
    return Status::error(m);
  }
  if constexpr (ascii) {
    if (g == Got::eol) return Status::error(count_mismatch(r, e, record));
    return Status::error("line " + std::to_string(r.record_line()) + ": bad " + value + " '" +
                         shorten(r.last_token()) + "' in " + record_name(e) + " " + std::to_string(record));
  }
  return Status::error(std::string("bad ") + value + " in " + record_name(e) + " " + std::to_string(record));
}

std::string index_error(const char* what, std::uint64_t record, std::int64_t index, std::uint64_t nv) {
  return std::string(what) + " " + std::to_string(record) + " uses vertex index " + std::to_string(index) +
         ", but the file has " + std::to_string(nv) + " vertices";
}

// A face's index list of `n` items (record `rec`), added to the mesh.
template <class R>
Status read_face_indices(R& r, const Element& e, const Property& p, std::int64_t n, std::uint64_t rec,
                         Loaded& loaded) {
  const std::uint64_t nv = loaded.vertex_count;
  loaded.poly.resize(std::size_t(n));
  for (std::int64_t j = 0; j < n; ++j) {
    std::int64_t idx;
    const Got g = r.integer(p.type, idx);
    if (g != Got::ok) return read_failure(g, r, e, rec, "vertex index");
    if (idx < 0 || std::uint64_t(idx) >= nv)
      return Status::error(index_error("face", loaded.mesh.counts.file_faces, idx, nv));
    loaded.poly[std::size_t(j)] = std::uint32_t(idx);
  }
  loaded.add_face(loaded.poly.data(), loaded.poly.size());
  return Status::success();
}

// A tristrips index list of `n` items (record `rec`): -1 restarts a strip;
// triangle i of a strip is (s[i], s[i+1], s[i+2]) for even i and (s[i+1],
// s[i], s[i+2]) for odd i, which keeps one winding across the strip. Every
// strip triangle is added, also the zero-area ones that some tools use as
// joints (they then count as repeated_index_faces): mesh.h keeps degenerate
// faces, and it is the exact reading. common3d/igea.ply has no such joints:
// both rules give its 268,686 triangles.
template <class R>
Status read_strips(R& r, const Element& e, const Property& p, std::int64_t n, std::uint64_t rec, Loaded& loaded) {
  const std::uint64_t nv = loaded.vertex_count;
  Mesh& m = loaded.mesh;
  loaded.strip.clear();
  if (loaded.adding_directly()) {
    // n indices give at most n-2 triangles; saves regrowing 10 MB of arrays.
    m.triangles.reserve(m.triangles.size() + 3 * std::size_t(n));
    m.triangle_source.reserve(m.triangle_source.size() + std::size_t(n));
  }
  for (std::int64_t j = 0; j <= n; ++j) {
    std::int64_t idx = -1;  // j == n: the end of the list ends the strip
    if (j < n) {
      const Got g = r.integer(p.type, idx);
      if (g != Got::ok) return read_failure(g, r, e, rec);
    }
    if (idx == -1) {
      for (std::size_t t = 0; t + 2 < loaded.strip.size(); ++t) {
        const bool odd = (t & 1) != 0;
        const std::uint32_t tri[3] = {loaded.strip[t + (odd ? 1 : 0)], loaded.strip[t + (odd ? 0 : 1)],
                                      loaded.strip[t + 2]};
        loaded.add_face(tri, 3);
      }
      loaded.strip.clear();
      continue;
    }
    if (idx < 0 || std::uint64_t(idx) >= nv) return Status::error(index_error("tristrips record", rec, idx, nv));
    loaded.strip.push_back(std::uint32_t(idx));
  }
  return Status::success();
}

// A kept list of `n` items (record `rec`) into its column.
template <class R>
Status keep_list(R& r, const Element& e, const Property& p, std::uint64_t rec, std::int64_t n, Loaded& loaded) {
  PlyColumn& c = loaded.column(e, p);
  const std::size_t size = type_size(p.type), at = c.data.size();
  c.data.resize(at + std::size_t(n) * size);
  for (std::size_t i = 0; i < std::size_t(n); ++i)
    if (const Got g = r.raw(p.type, c.data.data() + at + i * size); g != Got::ok) return read_failure(g, r, e, rec);
  c.offsets.push_back(c.offsets.back() + std::size_t(n));
  return Status::success();
}

// A list property of record `rec`: its length, then the index list read
// (face or tristrips), a kept list into its column, or any other list
// skipped.
template <class R>
Status read_list(R& r, const Element& e, const Property& p, std::uint64_t rec, Loaded& loaded) {
  std::int64_t n;
  Got g = r.integer(p.count_type, n);
  if (g != Got::ok) return read_failure(g, r, e, rec, "list length");
  if (n < 0) {
    std::string m = "bad list length " + std::to_string(n) + " in " + e.name + " " + std::to_string(rec);
    if constexpr (!R::binary) m = "line " + std::to_string(r.record_line()) + ": " + m;
    return Status::error(m);
  }
  // A count the rest of the data (binary) or of the line (ascii) cannot hold.
  if (!r.can_hold(p.type, std::uint64_t(n))) return read_failure(R::binary ? Got::eof : Got::eol, r, e, rec);
  if (p.target != kIndexList && p.keep >= 0) return keep_list(r, e, p, rec, n, loaded);
  if (p.target != kIndexList) {
    g = r.skip(p.type, std::uint64_t(n));
    if (g != Got::ok) return read_failure(g, r, e, rec);
    return Status::success();
  }
  if (e.kind == Kind::face) return read_face_indices(r, e, p, n, rec, loaded);
  return read_strips(r, e, p, n, rec, loaded);
}

// Record `rec` of `e`, property by property: scalars that feed a vertex slot
// into `slot` (scaled), kept ones into their columns too, lists through
// read_list, the rest skipped.
template <class R>
Status read_record(R& r, const Element& e, std::uint64_t rec, Loaded& loaded, double (&slot)[kSlots]) {
  for (const Property& p : e.props) {
    if (p.is_list) {
      if (Status s = read_list(r, e, p, rec, loaded); !s) return s;
      continue;
    }
    if (p.keep >= 0) {
      unsigned char* raw = loaded.column(e, p).data.data() + std::size_t(rec) * type_size(p.type);
      if (const Got g = r.raw(p.type, raw); g != Got::ok) return read_failure(g, r, e, rec);
      if (p.target >= 0) slot[p.target] = decode(p.type, raw) * p.scale;
      continue;
    }
    double v = 0;
    const Got g = p.target >= 0 ? r.number(p.type, v) : r.skip(p.type, 1);
    if (g != Got::ok) return read_failure(g, r, e, rec);
    if (p.target >= 0) slot[p.target] = v * p.scale;
  }
  return Status::success();
}

// Vertex `v` from its slots: a finite position, the normal (unusable ones
// counted in `invalid_normals`) and the colour where the file has them.
// Vertices apart may be stored at the same time (read_vertices_parallel).
Status store_vertex(const double (&slot)[kSlots], std::size_t v, Loaded& loaded, std::size_t& invalid_normals) {
  Mesh& m = loaded.mesh;
  float* pos = &m.positions[3 * v];
  for (int k = 0; k < 3; ++k) {
    pos[k] = float(slot[kX + k]);
    if (!std::isfinite(pos[k])) {
      const double d = slot[kX + k];
      return Status::error("vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                           (std::isnan(d) ? "NaN" : std::isinf(d) ? "infinite" : "beyond float range") + ")");
    }
  }
  if (loaded.have_normals) {
    float* nrm = &m.normals[3 * v];
    for (int k = 0; k < 3; ++k) nrm[k] = float(slot[kNX + k]);
    if (!usable_normal(nrm)) ++invalid_normals;
  }
  if (loaded.have_colors) {
    float* c = &m.colors[4 * v];
    for (int k = 0; k < 4; ++k) c[k] = float(slot[kR + k]);
  }
  if (loaded.have_texcoords) {
    m.texcoords[2 * v] = float(slot[kS]);
    m.texcoords[2 * v + 1] = float(slot[kT]);
  }
  return Status::success();
}

// ---- binary elements in parallel slices ------------------------------------
// A binary vertex element has records of one size (no lists), and so has a
// face element whose every record is a triangle (its only list holds 3
// indices): record i then starts at i times that size, and slices of records
// are read at once, each on its own thread, straight into the mesh's arrays,
// with the values, checks and messages of the record-by-record reading
// (read_record, store_vertex, read_face_indices) in file order: where
// several slices find a bad record, the first one in the file is named.

// A scalar property's place in its record.
struct Field {
  std::size_t offset = 0;
  Type type = Type::f32;
  int target = kNoTarget;
  double scale = 1.0;
  PlyColumn* keep = nullptr;  // the asset's column it is kept in
};

std::vector<Field> scalar_fields(const Element& e, Loaded& loaded) {
  std::vector<Field> fields;
  std::size_t offset = 0;
  for (const Property& p : e.props) {
    if (!p.is_list)
      fields.push_back({offset, p.type, p.target, p.scale, p.keep >= 0 ? &loaded.column(e, p) : nullptr});
    offset += type_size(p.is_list ? p.count_type : p.type);
  }
  return fields;
}

// A value of type T at `at` in the host's byte order (big-endian data
// swapped) into `host`, and as a double.
template <bool Swap, class T>
double load_value(const unsigned char* at, unsigned char* host) {
  T v;
  std::memcpy(&v, at, sizeof v);
  if constexpr (Swap && sizeof(T) > 1) v = byteswap(v);
  std::memcpy(host, &v, sizeof v);
  return double(v);
}

// load_value for a value of type `t` (decode's value).
template <bool Swap>
double field_value(const unsigned char* at, Type t, unsigned char* host) {
  switch (t) {
    case Type::i8: return load_value<Swap, std::int8_t>(at, host);
    case Type::u8: return load_value<Swap, std::uint8_t>(at, host);
    case Type::i16: return load_value<Swap, std::int16_t>(at, host);
    case Type::u16: return load_value<Swap, std::uint16_t>(at, host);
    case Type::i32: return load_value<Swap, std::int32_t>(at, host);
    case Type::u32: return load_value<Swap, std::uint32_t>(at, host);
    case Type::f32: return load_value<Swap, float>(at, host);
    case Type::f64: return load_value<Swap, double>(at, host);
  }
  return 0.0;
}

// Record `rec` of `fields` (starting at `r`): slots fed, kept values into
// their columns (read_record's binary reading).
template <bool Swap>
void read_fields(const unsigned char* r, const std::vector<Field>& fields, std::uint64_t rec, double (&slot)[kSlots]) {
  for (const Field& f : fields) {
    unsigned char host[8];
    const double v = field_value<Swap>(r + f.offset, f.type, host);
    if (f.keep) {
      const std::size_t n = type_size(f.type);
      std::memcpy(f.keep->data.data() + std::size_t(rec) * n, host, n);
    }
    if (f.target >= 0) slot[f.target] = v * f.scale;
  }
}

// The vertex element `e` (fixed size, check_counts has bounded its count by
// the data) from `data` in parallel slices; store_vertex's message for the
// first bad vertex.
template <bool Swap>
Status read_vertices_parallel(const unsigned char* data, const Element& e, Loaded& loaded) {
  const std::vector<Field> fields = scalar_fields(e, loaded);
  const std::size_t size = e.min_binary_size();
  const std::uint64_t n = e.count;
  std::atomic<std::uint64_t> first_bad{n};
  std::atomic<std::size_t> invalid{0};
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::uint64_t>& b) {
    std::size_t slice_invalid = 0;
    for (std::uint64_t rec = b.begin(); rec < b.end() && rec < first_bad.load(std::memory_order_relaxed); ++rec) {
      double slot[kSlots] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
      read_fields<Swap>(data + std::size_t(rec) * size, fields, rec, slot);
      if (!store_vertex(slot, std::size_t(rec), loaded, slice_invalid)) {
        detail::keep_least(first_bad, rec);
        break;
      }
    }
    invalid += slice_invalid;
  });
  loaded.mesh.counts.invalid_normals += invalid.load();
  if (const std::uint64_t rec = first_bad.load(); rec < n) {
    double slot[kSlots] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    read_fields<Swap>(data + std::size_t(rec) * size, fields, rec, slot);
    std::size_t ignored = 0;
    return store_vertex(slot, std::size_t(rec), loaded, ignored);
  }
  return Status::success();
}

// The face element `e`'s index list, where the element is one for the
// parallel reading: scalars and that one list. Null otherwise.
const Property* lone_index_list(const Element& e) {
  const Property* list = nullptr;
  for (const Property& p : e.props) {
    if (!p.is_list) continue;
    if (list || p.target != kIndexList) return nullptr;
    list = &p;
  }
  return list;
}

// Where a face record's values lie when it is a triangle.
struct FaceLayout {
  std::vector<Field> fields;  // its scalars
  const Property* list = nullptr;
  std::size_t list_at = 0;    // where the list's count is
  std::size_t size = 0;       // the record's size
};

// What the slices found first: a record that is not a triangle (the
// records after it may lie elsewhere) or an index out of range.
struct FaceStop {
  std::atomic<std::uint64_t> not_triangle, bad_index;
  explicit FaceStop(std::uint64_t n) : not_triangle(n), bad_index(n) {}
  std::uint64_t first() const {
    return std::min(not_triangle.load(std::memory_order_relaxed), bad_index.load(std::memory_order_relaxed));
  }
};

// Face record `rec` at `r` as a triangle of indices of type I into `tri`,
// kept scalars into their columns: false where its list does not hold 3
// indices.
template <bool Swap, class I>
bool triangle_of(const unsigned char* r, const FaceLayout& f, std::uint64_t rec, std::int64_t (&tri)[3]) {
  if (!f.fields.empty()) {
    double slot[kSlots];
    read_fields<Swap>(r, f.fields, rec, slot);
  }
  unsigned char host[8];
  if (field_value<Swap>(r + f.list_at, f.list->count_type, host) != 3.0) return false;
  const unsigned char* items = r + f.list_at + type_size(f.list->count_type);
  for (int k = 0; k < 3; ++k) {
    I v;
    std::memcpy(&v, items + k * sizeof(I), sizeof(I));
    if constexpr (Swap && sizeof(I) > 1) v = byteswap(v);
    tri[k] = std::int64_t(v);
  }
  return true;
}

// Face records [b, e) into the mesh's arrays from triangle `t0` on, until
// one is not a triangle or has an index out of range (noted in `stop`).
// Returns the faces with a repeated index.
template <bool Swap, class I>
std::size_t triangle_slice(const unsigned char* data, const FaceLayout& f, std::uint64_t b, std::uint64_t e,
                           std::uint64_t nv, std::uint64_t first_record, std::size_t t0, Mesh& m, FaceStop& stop) {
  std::size_t repeated = 0;
  std::uint32_t* out = m.triangles.data() + 3 * t0;
  std::uint32_t* source = m.triangle_source.data() + t0;
  for (std::uint64_t rec = b; rec < e && rec < stop.first(); ++rec) {
    std::int64_t tri[3];
    if (!triangle_of<Swap, I>(data + std::size_t(rec) * f.size, f, rec, tri)) {
      detail::keep_least(stop.not_triangle, rec);
      break;
    }
    bool bad = false;
    for (int k = 0; k < 3; ++k) bad = bad || tri[k] < 0 || std::uint64_t(tri[k]) >= nv;
    if (bad) {
      detail::keep_least(stop.bad_index, rec);
      break;
    }
    std::uint32_t* t = out + 3 * std::size_t(rec);
    for (int k = 0; k < 3; ++k) t[k] = std::uint32_t(tri[k]);
    repeated += t[0] == t[1] || t[0] == t[2] || t[1] == t[2];  // has_repeated_index of a triangle
    source[rec] = std::uint32_t(first_record + rec);
  }
  return repeated;
}

// The face element's `n` records from `data` in parallel slices, as
// triangles of indices of type I; false where a record is not a triangle
// (the mesh then as it was), else true with `status`.
template <bool Swap, class I>
bool triangles_of_type(const unsigned char* data, const FaceLayout& f, std::uint64_t n, Loaded& loaded,
                       Status& status) {
  Mesh& m = loaded.mesh;
  const std::uint64_t nv = loaded.vertex_count, first_record = m.counts.file_faces;
  const std::size_t t0 = m.triangle_source.size();
  detail::reserve_huge(m.triangles, 3 * (t0 + std::size_t(n)));
  detail::reserve_huge(m.triangle_source, t0 + std::size_t(n));
  m.triangles.resize(3 * (t0 + std::size_t(n)));
  m.triangle_source.resize(t0 + std::size_t(n));
  FaceStop stop(n);
  std::atomic<std::size_t> repeated{0};
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::uint64_t>& b) {
    repeated += triangle_slice<Swap, I>(data, f, b.begin(), b.end(), nv, first_record, t0, m, stop);
  });
  if (stop.not_triangle.load() < stop.bad_index.load()) {
    m.triangles.resize(3 * t0);
    m.triangle_source.resize(t0);
    return false;
  }
  if (const std::uint64_t rec = stop.bad_index.load(); rec < n) {
    std::int64_t tri[3];
    triangle_of<Swap, I>(data + std::size_t(rec) * f.size, f, rec, tri);
    const std::int64_t* bad = std::find_if(tri, tri + 3, [&](std::int64_t i) { return i < 0 || std::uint64_t(i) >= nv; });
    status = Status::error(index_error("face", first_record + rec, *bad, nv));
    return true;
  }
  m.counts.file_faces += n;
  m.counts.repeated_index_faces += repeated.load();
  status = Status::success();
  return true;
}

// The face element `e` read in parallel slices into the mesh where every
// record is a triangle (then true, `status` says how it went); false, with
// the mesh as it was, where a record is not (the record-by-record reading
// then reads the element).
template <bool Swap>
bool read_triangles_parallel(const unsigned char* data, std::size_t available, const Element& e, Loaded& loaded,
                             Status& status) {
  FaceLayout f;
  f.list = lone_index_list(e);
  if (!f.list || e.count == 0 || !loaded.adding_directly()) return false;
  f.fields = scalar_fields(e, loaded);
  for (const Property& p : e.props) {
    if (&p == f.list) break;
    f.list_at += type_size(p.type);
  }
  f.size = e.min_binary_size() + 3 * type_size(f.list->type);
  if (e.count > available / f.size) return false;
  switch (f.list->type) {
    case Type::i8: return triangles_of_type<Swap, std::int8_t>(data, f, e.count, loaded, status);
    case Type::u8: return triangles_of_type<Swap, std::uint8_t>(data, f, e.count, loaded, status);
    case Type::i16: return triangles_of_type<Swap, std::int16_t>(data, f, e.count, loaded, status);
    case Type::u16: return triangles_of_type<Swap, std::uint16_t>(data, f, e.count, loaded, status);
    case Type::i32: return triangles_of_type<Swap, std::int32_t>(data, f, e.count, loaded, status);
    case Type::u32: return triangles_of_type<Swap, std::uint32_t>(data, f, e.count, loaded, status);
    default: return false;  // bind_properties: index lists are of integers
  }
}

// A binary vertex or all-triangle face element read in parallel slices
// (then true, `status` says how it went, and the reader is past it); false
// where the element is for the record-by-record reading.
template <class R>
bool read_element_parallel(R& r, const Element& e, Loaded& loaded, Status& status) {
  constexpr bool swap = R::swapped;
  const auto* data = reinterpret_cast<const unsigned char*>(r.position());
  if (e.kind == Kind::vertex && e.fixed_size()) {
    const std::size_t size = e.min_binary_size();
    if (e.count > r.remaining() / size) return false;  // truncated: the record-by-record reading says where
    status = read_vertices_parallel<swap>(data, e, loaded);
    r.advance(std::size_t(e.count) * size);
    return true;
  }
  if (e.kind != Kind::face || !read_triangles_parallel<swap>(data, r.remaining(), e, loaded, status)) return false;
  r.advance(std::size_t(e.count) * (e.min_binary_size() + 3 * type_size(lone_index_list(e)->type)));
  return true;
}

// Every record of element `e`: vertices into the mesh, faces and strips
// through Loaded::add_face, anything else skipped (a binary element of one
// record size in one step).
template <class R>
Status read_element(R& r, const Element& e, Loaded& loaded) {
  if constexpr (R::binary) {
    if (e.kind == Kind::other && e.fixed_size()) {
      const std::size_t size = e.min_binary_size();
      if (size > 0 && e.count > r.remaining() / size)
        return Status::error("truncated binary PLY: " + std::to_string(r.remaining() / size) + " of " +
                             std::to_string(e.count) + " " + e.plural() + " read");
      if (size > 0) r.skip(Type::u8, e.count * size);
      return Status::success();
    }
    if (Status s; read_element_parallel(r, e, loaded, s)) {
      if (s && e.kind == Kind::vertex) loaded.positions_ready = true;
      return s;
    }
  }
  if (e.props.empty()) return Status::success();  // records without values: nothing to read
  Mesh& m = loaded.mesh;
  if (e.kind == Kind::face && loaded.adding_directly()) {
    m.triangles.reserve(m.triangles.size() + 3 * std::size_t(e.count));
    m.triangle_source.reserve(m.triangle_source.size() + std::size_t(e.count));
  }
  for (std::uint64_t rec = 0; rec < e.count; ++rec) {
    double slot[kSlots] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
    if (const Got g = r.begin_record(); g != Got::ok) return read_failure(g, r, e, rec);
    if (Status s = read_record(r, e, rec, loaded, slot); !s) return s;
    if (!r.end_record()) return read_failure(Got::eol, r, e, rec);
    if (e.kind == Kind::vertex) {
      if (Status s = store_vertex(slot, std::size_t(rec), loaded, m.counts.invalid_normals); !s) {
        if constexpr (!R::binary) s.message = "line " + std::to_string(r.record_line()) + ": " + s.message;
        return s;
      }
    }
  }
  if (e.kind == Kind::vertex) loaded.positions_ready = true;
  return Status::success();
}

bool has_slot(const Element& e, int slot) {
  return std::any_of(e.props.begin(), e.props.end(), [&](const Property& p) { return p.target == slot; });
}

// Header checks, before anything is allocated: the vertex element, its x, y
// and z, the limits, and counts that the data after the header can hold.
// Sets `vertex` to the (first) vertex element.
Status check_counts(const Header& h, std::size_t data_size, const LoadLimits& limits, const Element*& vertex) {
  const bool ascii = h.format == Format::ascii;
  vertex = nullptr;
  for (const Element& e : h.elements)
    if (e.kind == Kind::vertex && !vertex) vertex = &e;
  if (!vertex) return Status::error("PLY has no vertex element");
  const std::uint64_t max_vertices = std::min<std::uint64_t>(limits.max_vertices, 0xffffffffu);
  if (vertex->count > max_vertices)
    return Status::error("PLY header claims " + std::to_string(vertex->count) + " vertices, more than the limit of " +
                         std::to_string(max_vertices));
  for (int k = 0; k < 3; ++k)
    if (!has_slot(*vertex, kX + k))
      return Status::error(std::string("PLY vertex element has no '") + "xyz"[k] + "' property");
  std::uint64_t face_records = 0;
  std::size_t consumed = 0;  // binary: least bytes the elements so far take
  bool exact = true;         // ... and whether that is exactly where the next one starts
  for (const Element& e : h.elements) {
    if (e.kind == Kind::face) face_records += e.count;
    if (e.kind == Kind::face && (e.count > limits.max_faces || face_records > limits.max_faces))
      return Status::error("PLY header claims " + std::to_string(face_records) + " faces, more than the limit of " +
                           std::to_string(limits.max_faces));
    if (e.count == 0) continue;
    if (ascii) {
      // At least one character and one separator per value.
      const std::size_t min_size = std::max<std::size_t>(2 * e.props.size(), 1);
      if (e.count > (data_size + 1) / min_size)
        return Status::error("PLY header claims " + std::to_string(e.count) + " " + e.plural() +
                             ", but the ascii data (" + std::to_string(data_size) + " bytes) cannot hold them");
      continue;
    }
    const std::size_t min_size = e.min_binary_size();
    if (min_size == 0) continue;
    const std::size_t left = data_size - consumed;
    if (e.count > left / min_size) {
      if (exact && e.fixed_size())
        return Status::error("truncated binary PLY: " + std::to_string(left / min_size) + " of " +
                             std::to_string(e.count) + " " + e.plural() + " read");
      return Status::error("PLY header claims " + std::to_string(e.count) + " " + e.plural() + ", but only " +
                           std::to_string(data_size) + " bytes of data follow the header");
    }
    consumed += std::size_t(e.count) * min_size;
    exact = exact && e.fixed_size();
  }
  return Status::success();
}

// The mesh's vertex arrays sized for `vertex`'s records, with normals when
// it has nx, ny and nz, colours when it has any of red, green, blue, and
// texture coordinates when it has both of s and t (or u and v, texture_u
// and texture_v).
void prepare_vertices(const Element& vertex, Loaded& loaded) {
  loaded.vertex_count = vertex.count;
  Mesh& m = loaded.mesh;
  const std::size_t nv = std::size_t(vertex.count);
  detail::reserve_huge(m.positions, 3 * nv);
  m.positions.resize(3 * nv);
  loaded.have_normals = has_slot(vertex, kNX) && has_slot(vertex, kNY) && has_slot(vertex, kNZ);
  loaded.have_colors = has_slot(vertex, kR) || has_slot(vertex, kG) || has_slot(vertex, kB);
  loaded.have_texcoords = has_slot(vertex, kS) && has_slot(vertex, kT);
  if (loaded.have_normals) detail::reserve_huge(m.normals, 3 * nv), m.normals.resize(3 * nv);
  if (loaded.have_colors) detail::reserve_huge(m.colors, 4 * nv), m.colors.resize(4 * nv);
  if (loaded.have_texcoords) detail::reserve_huge(m.texcoords, 2 * nv), m.texcoords.resize(2 * nv);
  m.counts.file_vertices = nv;
}

// What read_elements leaves for the warnings.
struct ElementsRead {
  std::size_t skipped_kinds = 0;  // elements litbake does not use, with records
  std::string skipped_names;      // "name (count), ..."
  std::size_t unread = 0;         // bytes after the last element
  std::size_t unread_line = 0;    // ascii: the line they start on
};

// Every element in header order through `reader`. A second "vertex" element
// would overwrite the first, so it is read as data to skip.
template <class R>
Status read_elements(R& reader, const Header& h, Loaded& loaded, ElementsRead& read) {
  bool seen_vertex = false;
  for (const Element& e : h.elements) {
    Element copy;
    const Element* el = &e;
    if (e.kind == Kind::vertex) {
      if (seen_vertex) {
        copy = e;
        copy.kind = Kind::other;
        el = &copy;
      }
      seen_vertex = true;
    }
    if (el->kind == Kind::other && el->count > 0)
      read.skipped_names += (read.skipped_kinds++ ? ", " : "") + el->name + " (" + std::to_string(el->count) + ")";
    if (Status s = read_element(reader, *el, loaded); !s) return s;
  }
  read.unread = reader.unread();
  if constexpr (!R::binary) read.unread_line = reader.line();
  return Status::success();
}

// read_elements with the reader for the header's format.
Status read_data(std::string_view data, const Header& h, Loaded& loaded, ElementsRead& read) {
  const char* begin = data.data() + h.data_offset;
  const char* end = data.data() + data.size();
  if (h.format == Format::ascii) {
    // Data lines are numbered on from the header's.
    AsciiReader r(begin, end, std::size_t(std::count(data.data(), begin, '\n')) + 1);
    return read_elements(r, h, loaded, read);
  }
  if (h.format == Format::binary_le) {
    BinaryReader<std::endian::native == std::endian::big> r(begin, end);
    return read_elements(r, h, loaded, read);
  }
  BinaryReader<std::endian::native == std::endian::little> r(begin, end);
  return read_elements(r, h, loaded, read);
}

// The asset, where it keeps anything, on the mesh it was read with.
void keep_asset(std::shared_ptr<PlyAsset> asset, std::vector<std::string> comments, Mesh& m) {
  asset->comments = std::move(comments);
  if (asset->vertex.empty() && asset->face.empty() && asset->comments.empty()) return;
  asset->vertex_count = m.vertex_count();
  asset->triangle_count = m.triangle_count();
  if (!asset->face.empty()) asset->triangle_face = m.triangle_source;
  m.asset = std::move(asset);
}

Status load(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  FileData file;
  if (Status s = file.open(path); !s) return s;
  const std::string_view data = file.view();
  Header h;
  if (Status s = parse_header(data, h, warnings); !s) return s;
  const Element* vertex = nullptr;
  if (Status s = check_counts(h, data.size() - h.data_offset, limits, vertex); !s) return s;

  auto asset = std::make_shared<PlyAsset>();
  choose_kept(h, *asset);
  Loaded loaded;
  loaded.asset = asset.get();
  prepare_vertices(*vertex, loaded);
  ElementsRead read;
  if (Status s = read_data(data, h, loaded, read); !s) return s;
  if (read.skipped_kinds > 0) warnings.push_back("skipped PLY elements: " + shorten(read.skipped_names));
  // Data the header does not account for: an ascii line of values is a
  // record the header did not declare (an error: it would be lost);
  // binary bytes cannot be told apart from padding, so they are a warning.
  if (read.unread > 0 && read.unread_line > 0)
    return Status::error("line " + std::to_string(read.unread_line) +
                         ": more data than the header declares (its last element has " +
                         std::to_string(h.elements.back().count) + " " + h.elements.back().plural() + ")");
  if (read.unread > 0)
    warnings.push_back(std::to_string(read.unread) + " bytes after the last PLY element were ignored");

  loaded.flush_deferred();
  Mesh& m = loaded.mesh;
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) +
                       " PLY faces with fewer than 3 vertices (points or lines) were skipped");
  if (m.counts.file_faces == 0) warnings.push_back("PLY file has no faces");
  if (Status v = validate_mesh(m); !v) return v;
  m.read_files = {path};
  keep_asset(std::move(asset), std::move(h.comments), m);
  out = std::move(m);
  return Status::success();
}

}  // namespace

Status load_ply(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return detail::guarded_read("PLY", out, [&] { return load(path, out, warnings, limits); });
}

}  // namespace litbake

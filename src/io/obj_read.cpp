// io/obj_read.cpp: the OBJ + MTL reader. The OBJ is litbake's own parser
// (io/obj_parse.h: one pass that reads and checks, in parallel chunks;
// docs/hand-written.md says why); the MTL libraries it names are read by
// tinyobjloader's LoadMtl (its float build, target
// tinyobjloader::tinyobjloader) after litbake's check of their lines.
//
// MTL terms are mapped to OpenGL's material (see mesh.h: Ka, Kd, Ks, Ke, Ns
// clamped to [0, 128], d), map_Kd to the material's diffuse texture.
// Polygons are triangulated by litbake (io/triangulate.h). What the file
// holds beyond the arrays (texture coordinate and normal records, groups,
// material uses, the libraries) is kept in an ObjAsset (io/obj_asset.h) for
// the OBJ writer. docs/robustness.md lists what is checked.
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "base/side_file.h"
#include "io/load_shared.h"
#include "io/obj_asset.h"
#include "io/obj_parse.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <istream>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {
namespace {

using detail::check_no_nul;
using detail::line_prefix;
using detail::next_token;
using detail::ObjLines;
using detail::obj_space;
using detail::quoted;
using detail::read_real;
using detail::Real;
using detail::real_problem;

glm::vec4 rgba(const tinyobj::real_t* c, float alpha) { return glm::vec4(c[0], c[1], c[2], alpha); }

// The bytes are read as ASCII; a UTF-16 file would parse as nothing.
Status check_encoding(std::string_view bytes) {
  if (detail::has_utf16_bom(bytes))
    return Status::error("UTF-16 encoded OBJ is not supported (convert it to UTF-8 or ASCII)");
  return Status::success();
}

// A UTF-8 byte order mark is not part of the first line: read with it,
// "\xEF\xBB\xBFmtllib a.mtl" or "\xEF\xBB\xBFv 1 2 3" would be an unknown
// statement. The parsers get the bytes after it.
std::string_view without_utf8_bom(std::string_view bytes) {
  if (bytes.size() >= 3 && bytes.substr(0, 3) == "\xEF\xBB\xBF") bytes.remove_prefix(3);
  return bytes;
}

// tinyobjloader's warning or error text (LoadMtl's), one entry per non-empty line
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
// tinyobjloader reads exactly and that are finite floats (read_real): it
// reads "nan" or a word as 0 and keeps an overflow as inf, and the colour
// would then depend on the kernel. Colours take 3 values or 1 (MtlGrey);
// Ns, d and Tr take 1; further values are ignored, as tinyobjloader does.
// Counts the `newmtl` lines into `newmtl`.
Status check_mtl(std::string_view data, std::vector<MtlGrey>& greys, std::size_t& newmtl) {
  if (Status s = check_no_nul(data); !s) return s;
  static constexpr std::string_view colours[] = {"Ka", "Kd", "Ks", "Ke"};
  ObjLines lines(data);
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
      float value = 0.0f;  // tinyobjloader reads it; the check is whether it reads it exactly
      const Real r = read_real(tok.data(), tok.data() + tok.size(), value);
      if (r == Real::non_finite || r == Real::beyond_float)
        return Status::error(where + " has a value that is not a finite float (" + quoted(tok) + ")");
      if (r != Real::ok) return Status::error(where + " " + real_problem(r, "value", tok));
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
// name> line N: ...". Each library read is kept (libraries()): its name,
// path and text, and the materials it added.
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
    libraries_.push_back(Library{{id, file, std::string(bytes)}, base, materials->size()});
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

  // A library read, and the materials [first, end) it added.
  struct Library {
    detail::ObjAsset::Library file;
    std::size_t first = 0, end = 0;
  };
  std::vector<Library>& libraries() { return libraries_; }

 private:
  std::string obj_path_, dir_;
  bool outside_ = false;
  Status failure_ = Status::success();
  std::vector<Missing> missing_;
  Warnings warnings_;
  std::vector<Library> libraries_;
};

// ---- Materials ----------------------------------------------------------

// tinyobjloader's SplitString for the text after `mtllib`: names split at
// spaces, '\' escaping the byte after it; empty names between spaces are
// dropped, the last one is kept even when empty.
std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> names;
  std::string name;
  bool escaping = false;
  for (const char ch : s) {
    if (escaping) {
      escaping = false;
    } else if (ch == '\\') {
      escaping = true;
      continue;
    } else if (ch == ' ') {
      if (!name.empty()) names.push_back(name);
      name.clear();
      continue;
    }
    name += ch;
  }
  names.push_back(name);
  return names;
}

// What the material libraries give the faces.
struct MaterialRead {
  std::vector<tinyobj::material_t> materials;
  std::vector<detail::ObjMaterialChange> changes;  // one per usemtl that changes the material
  std::vector<RegularFileMaterialReader::Library> libraries;
  std::vector<RegularFileMaterialReader::Missing> missing;
  std::vector<std::string> unknown;  // usemtl names no library read defines, distinct, in file order
  Warnings mtl_warnings;             // about the MTL files
  std::string errors;                // LoadMtl's error text
};

// Stage 2: the statements in file order, as LoadObj reads them: `mtllib`
// reads the first of its libraries that opens (each library once),
// `usemtl` picks a material of the libraries read so far (-1, the default,
// for a name none of them defines) for the faces after it.
Status read_materials(const std::string& path, bool outside, const std::vector<detail::ObjStatement>& statements,
                      MaterialRead& out) {
  RegularFileMaterialReader reader(path, outside);
  std::map<std::string, int> names;
  std::set<std::string> loaded;
  std::int32_t current = -1;
  for (const detail::ObjStatement& s : statements) {
    if (s.kind == detail::ObjStatement::mtllib) {
      for (const std::string& name : split_names(s.argument)) {
        if (loaded.count(name)) continue;
        std::string warn, err;
        const bool ok = reader(name, &out.materials, &names, &warn, &err);
        if (!reader.failure()) return reader.failure();
        out.errors += err;
        if (ok) {
          loaded.insert(name);
          break;
        }
      }
    } else if (s.kind == detail::ObjStatement::usemtl) {
      const auto it = names.find(s.argument);
      const std::int32_t id = it == names.end() ? -1 : std::int32_t(it->second);
      if (id < 0 && std::find(out.unknown.begin(), out.unknown.end(), s.argument) == out.unknown.end())
        out.unknown.push_back(s.argument);
      if (id != current) out.changes.push_back({s.face, id});
      current = id;
    }
  }
  out.missing = std::move(reader.missing());
  out.libraries = std::move(reader.libraries());
  out.mtl_warnings = std::move(reader.warnings());
  return Status::success();
}

// The warnings of the material libraries: a missing library and the
// `usemtl` names that fall back to the default material because of it are
// one warning ("material library NAME.mtl is not found ...: 'a' and 2 more
// materials use the default material"); a `usemtl` naming what no library
// defines, with the libraries found, is one warning as well. Then the MTL
// files' own warnings.
void add_material_warnings(const MaterialRead& r, Warnings& out) {
  std::string users;
  if (!r.unknown.empty())
    users = detail::shorten("'" + r.unknown.front() + "'", 60) +
            (r.unknown.size() > 1 ? " and " + std::to_string(r.unknown.size() - 1) + " more materials use" : " uses") +
            " the default material";
  if (!r.missing.empty()) {
    std::string m = "material library " + r.missing.front().name + " " + r.missing.front().reason;
    if (r.missing.size() > 1) m += " (and " + std::to_string(r.missing.size() - 1) + " more libraries)";
    out.emplace_back(m + ": " + (users.empty() ? "its materials are not read" : users));
  } else if (!r.unknown.empty()) {
    out.emplace_back("usemtl names materials no material library defines: " + users);
  }
  out.insert(out.end(), r.mtl_warnings.begin(), r.mtl_warnings.end());
  split_warnings(r.errors, out);
}

// map_Kd as the material's diffuse texture: its image, -clamp on as
// CLAMP_TO_EDGE, -o and -s as the texture transform's offset and scale.
std::optional<MaterialTexture> diffuse_texture(const tinyobj::material_t& mt, const std::string& library_path,
                                               bool outside, Warnings& warnings) {
  if (mt.diffuse_texname.empty()) return std::nullopt;
  MaterialTexture t;
  // The image is a side file of its library (base/side_file.h): read only
  // where the rule allows; the library's text, and so an OBJ output's MTL,
  // still names it.
  const std::string name = detail::mtl_texture_image(std::string(), mt.diffuse_texname);
  if (std::string why = detail::side_file_path(library_path, name, outside, t.image); !why.empty()) {
    warnings.push_back("material '" + detail::printable(mt.name) + "': map_Kd " + detail::shorten(name, 60) + " " +
                       why + ": the texture is not read");
    return std::nullopt;
  }
  const tinyobj::texture_option_t& o = mt.diffuse_texopt;
  if (o.clamp) t.wrap_s = t.wrap_t = TextureWrap::clamp_to_edge;
  t.offset = glm::vec2(o.origin_offset[0], o.origin_offset[1]);
  t.scale = glm::vec2(o.scale[0], o.scale[1]);
  return t;
}

// Stage 3: MTL materials in OpenGL terms (mesh.h's NamedMaterial).
std::vector<NamedMaterial> convert_materials(const MaterialRead& r, bool outside, Warnings& warnings) {
  std::vector<NamedMaterial> out;
  std::size_t library = 0;
  for (std::size_t i = 0; i < r.materials.size(); ++i) {
    const tinyobj::material_t& mt = r.materials[i];
    while (library < r.libraries.size() && i >= r.libraries[library].end) ++library;
    NamedMaterial nm;
    nm.name = mt.name;
    const float d = std::clamp(float(mt.dissolve), 0.0f, 1.0f);
    nm.material.ambient = rgba(mt.ambient, d);
    nm.material.diffuse = rgba(mt.diffuse, d);
    nm.material.specular = rgba(mt.specular, d);
    nm.material.emission = rgba(mt.emission, d);
    // MTL's Ns runs 0..1000; OpenGL's GL_SHININESS is limited to [0, 128].
    nm.material.shininess = std::isfinite(mt.shininess) ? std::clamp(float(mt.shininess), 0.0f, 128.0f) : 0.0f;
    if (library < r.libraries.size())
      nm.diffuse_texture = diffuse_texture(mt, r.libraries[library].file.path, outside, warnings);
    out.push_back(std::move(nm));
  }
  return out;
}

// ---- The asset and the load -----------------------------------------------

// What the writer writes back: null where the file has nothing beyond the
// arrays (no vt, vn, g, o, s, usemtl or library).
std::shared_ptr<const detail::ObjAsset> make_asset(const std::string& path, const detail::ObjParse& p, const Mesh& m,
                                                   std::vector<float>& normals, std::vector<float>& texcoords,
                                                   MaterialRead& materials) {
  if (p.statements.empty() && normals.empty() && texcoords.empty()) return nullptr;
  auto a = std::make_shared<detail::ObjAsset>();
  a->path = path;
  a->vertex_count = m.vertex_count();
  a->triangle_count = m.triangle_count();
  a->normals = std::move(normals);
  a->texcoords = std::move(texcoords);
  a->corner_normals = m.corner_normals;
  a->corner_texcoords = m.corner_texcoords;
  for (const detail::ObjStatement& s : p.statements) {
    if (s.kind == detail::ObjStatement::mtllib) continue;
    const auto t = std::lower_bound(m.triangle_source.begin(), m.triangle_source.end(), std::uint32_t(s.face));
    a->statements.push_back({std::size_t(t - m.triangle_source.begin()), s.text});
  }
  for (RegularFileMaterialReader::Library& l : materials.libraries) a->libraries.push_back(std::move(l.file));
  return a;
}

Status load(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  detail::FileData file;
  if (Status s = file.open(path); !s) return s;
  if (Status s = check_encoding(file.view()); !s) return s;
  const std::string_view bytes = without_utf8_bom(file.view());
  detail::ObjParse parse;
  if (Status s = detail::parse_obj_text(bytes, parse, warnings); !s) return s;
  if (parse.vertices > limits.max_vertices)
    return Status::error("too many vertices (" + std::to_string(parse.vertices) + ")");
  if (parse.faces > limits.max_faces) return Status::error("too many faces");
  MaterialRead materials;
  if (Status s = read_materials(path, limits.read_outside_folder, parse.statements, materials); !s) return s;
  add_material_warnings(materials, warnings);
  Mesh m;
  m.materials = convert_materials(materials, limits.read_outside_folder, warnings);
  std::vector<float> normals, texcoords;
  detail::build_obj_mesh(parse, materials.changes, m, normals, texcoords);
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) + " points/lines ignored (they have no area to light)");
  if (Status s = validate_mesh(m); !s) return s;
  m.read_files.push_back(path);
  for (const RegularFileMaterialReader::Library& l : materials.libraries) m.read_files.push_back(l.file.path);
  m.asset = make_asset(path, parse, m, normals, texcoords, materials);
  out = std::move(m);
  return Status::success();
}

}  // namespace

Status load_obj(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  return detail::guarded_read("OBJ", out, [&] { return load(path, out, warnings, limits); });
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
    const std::string_view rest = bytes.substr(after + 1, end == std::string_view::npos ? end : end - after - 1);
    for (const std::string& name : split_names(std::string(rest))) {
      names.push_back(name);  // and without trailing tabs, as the parser's statements hold it
      const std::size_t last = name.find_last_not_of("\t");
      if (last != std::string::npos && last + 1 < name.size()) names.push_back(name.substr(0, last + 1));
    }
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

// io/obj_write.cpp: the OBJ writer for baked meshes, with the `v x y z r g b`
// vertex-colour extension (MeshLab, Blender, CloudCompare read it).
//
// Written by hand (docs/hand-written.md): OpenMesh 9's OBJ writer cannot
// write vertex colours. Positions and normals are formatted with
// std::to_chars (shortest round-trip form), so they read back to the same
// floats; colours as 6 decimals of the 8-bit value.
//
// A bake of an OBJ keeps what the reader kept of it (io/obj_asset.h): its
// `vt` and `vn` records and each face corner's, its g, o, s and usemtl lines
// in their places, and its material libraries, written as one MTL beside the
// output (obj_library_path) with every texture name made to name the same
// image from the output's folder (the images are referenced, not copied).
// A mesh of its own (another format's input, or one edited since its load)
// with materials gets a library of its own there: each material's OpenGL
// terms and its diffuse texture (plain_library), the faces a usemtl per run.
// docs/pipeline.md ("OBJ") says what is written for which input.
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "base/file_data.h"
#include "base/file_identity.h"
#include "io/assets.h"
#include "io/gltf_encode.h"
#include "io/obj_asset.h"
#include "io/obj_parse.h"
#include "io/write_shared.h"

#include <tiny_obj_loader.h>


#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace litbake {

using detail::finite_value;
using detail::Out;

namespace detail {

const ObjAsset* fits_obj_asset(const BakedMesh& m) {
  const auto* a = dynamic_cast<const ObjAsset*>(m.asset.get());
  return a && bakes_mesh_of(m, a->vertex_count, a->triangle_count) ? a : nullptr;
}

std::string ObjAsset::lost_in(std::string_view format_id) const {
  if (format_id == "obj") return "";
  std::size_t g_lines = 0, o_lines = 0, smoothing = 0, uses = 0;
  for (const Statement& s : statements) {
    const std::string_view t(s.text);
    const std::string_view word = t.substr(0, t.find_first_of(" \t"));
    g_lines += word == "g";
    o_lines += word == "o";
    smoothing += word == "s";
    uses += word == "usemtl";
  }
  const auto lines = [](std::size_t n, const char* what, const char* one, const char* many) {
    return std::to_string(n) + " " + what + (n == 1 ? " line (" : " lines (") + (n == 1 ? one : many) + ")";
  };
  // A format that carries materials (glTF: a primitive per material, with
  // its name and diffuse texture) keeps the material uses and that much of
  // the libraries.
  const FormatInfo* f = format_named(format_id);
  const bool materials = f && f->carries.materials;
  // A format with a hierarchy (glTF: a node per object, else per group,
  // gltf_write.cpp's obj_parts) keeps the o lines, and the g lines of a
  // file without any.
  const bool parts = f && f->carries.hierarchy;
  std::vector<std::string> words;
  if (!parts && g_lines + o_lines)
    words.push_back(lines(g_lines + o_lines, "g and o", "a group or object", "groups, objects"));
  else if (parts && o_lines && g_lines)
    words.push_back(lines(g_lines, "g", "a group within an object", "groups within objects"));
  if (smoothing) words.push_back(lines(smoothing, "s", "a smoothing group", "smoothing groups"));
  if (uses && !materials) words.push_back(lines(uses, "usemtl", "a material use", "material uses"));
  if (!libraries.empty())
    words.push_back((libraries.size() == 1 ? "the material library " + libraries[0].name
                                           : std::to_string(libraries.size()) + " material libraries") +
                    (materials ? " beyond each material's name and diffuse texture" : ""));
  if (!texcoords.empty() && !writes_mesh_texcoords(format_id))
    words.push_back(std::to_string(texcoords.size() / 2) + (texcoords.size() == 2 ? " vt record" : " vt records") +
                    " (texture coordinates)");
  return listed(words);
}

std::string obj_library_path(const std::string& output) {
  std::filesystem::path p(output);
  p.replace_extension(".mtl");
  return p.string();
}

namespace {

// Whether the output gets a library of its own: a mesh of its own whose
// triangles use a material.
bool writes_plain_library(const BakedMesh& m) {
  if (fits_obj_asset(m) || m.materials.empty()) return false;
  return std::any_of(m.triangle_material.begin(), m.triangle_material.end(),
                     [&](std::int32_t k) { return k >= 0 && std::size_t(k) < m.materials.size(); });
}

// The extension of an embedded image's copy beside the output (".png",
// ".jpg"), by its signature; "" for another kind.
std::string embedded_extension(const std::vector<std::uint8_t>& bytes) {
  const std::string mime = image_mime(bytes.data(), bytes.size());
  return mime == "image/png" ? ".png" : mime == "image/jpeg" ? ".jpg" : "";
}

// Why a library of its own cannot write material `k`'s diffuse texture as
// the bake samples it (an MTL texture has options -clamp, -o and -s only, and
// one set of texture coordinates); "" where it can.
std::string plain_texture_rule(const BakedMesh& m, std::size_t k) {
  if (k >= m.materials.size() || !m.materials[k].diffuse_texture) return "has no texture for it";
  const MaterialTexture& t = *m.materials[k].diffuse_texture;
  if (t.texcoord != 0) return "keeps textures over the first texture coordinates only";
  if (m.texcoords.empty()) return "keeps textures over texture coordinates only, and the mesh has none";
  if (t.rotation != 0.0f) return "has no texture rotation (MTL's -o and -s only)";
  if (t.wrap_s != t.wrap_t || t.wrap_s == TextureWrap::mirrored_repeat)
    return "has no mirrored or per-axis wrap (MTL's -clamp only)";
  if (t.embedded && embedded_extension(*t.embedded).empty()) return "copies embedded PNG and JPEG images only";
  if (!t.embedded && t.image.empty()) return "has no image for it";
  return "";
}

// The copy beside `output` of material k's embedded image: "out/a.obj" ->
// "out/a-texture-3.png".
std::string embedded_copy_path(const std::string& output, std::size_t k, const std::vector<std::uint8_t>& bytes) {
  std::filesystem::path p(output);
  p.replace_extension();
  return p.string() + "-texture-" + std::to_string(k) + embedded_extension(bytes);
}

// The embedded images a library of its own copies beside `output`, by material.
std::vector<std::pair<std::size_t, std::string>> embedded_copies(const std::string& output, const BakedMesh& m,
                                                                 TextureMode texture) {
  std::vector<std::pair<std::size_t, std::string>> out;
  if (texture != TextureMode::keep || !writes_plain_library(m)) return out;
  std::vector<char> used(m.materials.size(), 0);
  for (std::int32_t k : m.triangle_material)
    if (k >= 0 && std::size_t(k) < used.size()) used[std::size_t(k)] = 1;
  for (std::size_t k = 0; k < m.materials.size(); ++k)
    if (used[k] && plain_texture_rule(m, k).empty() && m.materials[k].diffuse_texture->embedded)
      out.emplace_back(k, embedded_copy_path(output, k, *m.materials[k].diffuse_texture->embedded));
  return out;
}

}  // namespace

std::string obj_texture_rule(const BakedMesh& mesh, std::size_t material) {
  return fits_obj_asset(mesh) ? "" : plain_texture_rule(mesh, material);
}

// Each statement goes before the first piece of the triangle it went
// before (the pieces are in their triangles' order); the corners' records
// are the refined mesh's: its interpolated texture coordinates, and its
// normals (the ones the bake lit with) where the file named any.
std::shared_ptr<const SourceAsset> refined_obj_asset(const SourceAsset& asset, const Refinement& r) {
  const Mesh& refined = r.mesh;
  const std::vector<std::uint32_t>& input_triangle = r.input_triangle;
  const auto* a = dynamic_cast<const ObjAsset*>(&asset);
  if (!a || input_triangle.size() != refined.triangle_count() ||
      !std::is_sorted(input_triangle.begin(), input_triangle.end()))
    return nullptr;
  auto out = std::make_shared<ObjAsset>();
  out->vertex_count = refined.vertex_count();
  out->triangle_count = refined.triangle_count();
  out->statements = a->statements;
  for (ObjAsset::Statement& s : out->statements)
    s.triangle = std::size_t(std::lower_bound(input_triangle.begin(), input_triangle.end(), s.triangle) -
                             input_triangle.begin());
  out->libraries = a->libraries;
  out->path = a->path;
  if (refined.corner_texcoords.size() == refined.triangles.size()) {
    out->texcoords = refined.texcoords;
    out->corner_texcoords = refined.corner_texcoords;
  }
  if (!a->corner_normals.empty() && refined.corner_normals.size() == refined.triangles.size()) {
    out->normals = refined.normals;
    out->corner_normals = refined.corner_normals;
  }
  return out;
}

std::vector<PartStart> obj_parts(const BakedMesh& mesh) {
  const ObjAsset* a = fits_obj_asset(mesh);
  if (!a) return {};
  // The statement's keyword, and its name: the rest, trimmed.
  const auto split = [](const std::string& text, std::string& word) {
    const std::size_t space = text.find_first_of(" \t");
    word = text.substr(0, space);
    if (space == std::string::npos) return std::string();
    const std::size_t b = text.find_first_not_of(" \t", space), e = text.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : text.substr(b, e - b + 1);
  };
  std::string word;
  bool objects = false;
  for (const ObjAsset::Statement& st : a->statements) {
    split(st.text, word);
    objects |= word == "o";
  }
  std::vector<PartStart> starts;
  for (const ObjAsset::Statement& st : a->statements) {
    const std::string name = split(st.text, word);
    if (word == (objects ? "o" : "g")) starts.push_back({st.triangle, name.empty() && !objects ? "default" : name});
  }
  return starts;
}

void written_library(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files) {
  if (!mesh) return;
  const ObjAsset* a = fits_obj_asset(*mesh);
  if ((a && !a->libraries.empty()) || writes_plain_library(*mesh)) files.push_back(obj_library_path(output));
  // The list is what any WriteOptions may write: the copies of --texture keep.
  for (const auto& [k, path] : embedded_copies(output, *mesh, TextureMode::keep)) files.push_back(path);
}

}  // namespace detail

namespace {

using detail::ObjAsset;

// ---- The material library ------------------------------------------------

// Whether `line` (leading blanks removed) is a texture statement: map_*,
// bump, disp, decal, refl or norm, then a separator. `rest` is what follows
// the keyword and its separator.
bool texture_statement(std::string_view line, std::string_view& rest) {
  std::size_t k = 0;
  while (k < line.size() && !detail::obj_space(line[k])) ++k;
  const std::string_view key = line.substr(0, k);
  const bool texture = key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" ||
                       key == "refl" || key == "norm";
  if (!texture || k == line.size()) return false;
  rest = line.substr(k + 1);
  return true;
}

// The name that makes `image` (a path as the reader resolved it) name the
// same file from the folder of `output`.
std::string image_from(const std::string& output, const std::string& image) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::path(output).parent_path();
  const fs::path to = fs::absolute(dir.empty() ? fs::path(".") : dir, ec).lexically_normal();
  const fs::path absolute = fs::absolute(image, ec).lexically_normal();
  if (ec) return image;
  const fs::path relative = absolute.lexically_relative(to);
  return relative.empty() ? absolute.string() : relative.generic_string();
}

// The name that makes `name` (a texture of the library at `library`) name
// the same image (mtl_texture_image) from the folder of `output`: unchanged
// where the folders are the same or the name is absolute, else relative to
// the output's folder (absolute where no relative path leads there).
std::string texture_from(const std::string& library, const std::string& output, const std::string& name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // The folder of a file given without one is ".", which absolute() takes
  // (it refuses the empty path).
  const auto folder = [](const std::string& file) {
    const fs::path dir = fs::path(file).parent_path();
    return dir.empty() ? fs::path(".") : dir;
  };
  const fs::path from = fs::absolute(folder(library), ec).lexically_normal();
  const fs::path to = fs::absolute(folder(output), ec).lexically_normal();
  const bool absolute_name = detail::mtl_texture_image(std::string(), name).rfind('/', 0) == 0;
  if (ec || from == to || name.empty() || absolute_name) return name;
  return image_from(output, detail::mtl_texture_image(library, name));
}

// Whether `line` (leading blanks removed) is a `map_Kd` statement: the
// diffuse texture, which WriteOptions::texture keeps, drops or bakes.
bool diffuse_statement(std::string_view line) {
  return line.rfind("map_Kd", 0) == 0 && line.size() > 6 && detail::obj_space(line[6]);
}

// One line of a library, its texture name (tinyobjloader's
// ParseTextureNameAndOption: the options, then the rest of the line) made
// to name the same image from the output's folder. A `map_Kd` line becomes
// a comment unless the texture is kept: with TextureMode::bake the vertex
// colours hold the texel already, with ignore the output shows no texture.
std::string library_line(std::string_view line, const std::string& library, const std::string& output,
                         TextureMode texture) {
  std::size_t i = 0;
  while (i < line.size() && detail::obj_space(line[i])) ++i;
  while (!line.empty() && detail::obj_space(line.back())) line.remove_suffix(1);  // as LoadMtl trims
  if (texture != TextureMode::keep && i < line.size() && diffuse_statement(line.substr(i)))
    return "# " + std::string(line.substr(i)) +
           (texture == TextureMode::bake ? "  (baked into the vertex colours: --texture bake)"
                                         : "  (not kept: --texture ignore)");
  std::string_view rest;
  if (i >= line.size() || !texture_statement(line.substr(i), rest)) return std::string(line);
  std::string name;
  tinyobj::texture_option_t options;
  const std::string text(rest);
  if (!tinyobj::ParseTextureNameAndOption(&name, &options, text.c_str()) || name.size() > rest.size())
    return std::string(line);
  const std::size_t at = line.size() - name.size();
  return std::string(line.substr(0, at)) + texture_from(library, output, name);
}

// The libraries of `a` as one MTL: each library's lines in order, texture
// names rewritten (library_line).
std::string library_text(const ObjAsset& a, const std::string& output, TextureMode texture) {
  std::string out = "# made by litbake " LITBAKE_VERSION_STRING " from the material libraries of the input\n";
  for (const ObjAsset::Library& l : a.libraries) {
    out += "# " + detail::printable(l.name) + "\n";
    detail::ObjLines lines(l.text);
    std::string_view line;
    while (lines.next(line)) {
      out += library_line(line, l.path, output, texture);
      out += '\n';
    }
  }
  return out;
}

Status write_library(const ObjAsset& a, const std::string& output, const std::string& mtl, TextureMode texture) {
  for (const ObjAsset::Library& l : a.libraries)
    if (detail::same_file(mtl, l.path) || detail::same_file(mtl, a.path))  // base/file_identity.h
      return Status::error("the material library written beside the output, " + mtl +
                           ", would replace a file the bake reads (choose another output name)");
  return write_text_file(mtl, library_text(a, output, texture));
}

// ---- A library of its own -------------------------------------------------

// The material of the triangles without one, in a library of its own.
constexpr const char* kNoMaterialName = "litbake_none";

// A material's name as a newmtl/usemtl name: one word (tinyobjloader reads
// usemtl's name up to a blank, so blanks and control characters become '_'),
// not empty, and not another's (it takes the first of two equal names).
std::vector<std::string> material_names(const BakedMesh& m) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < m.materials.size(); ++k) {
    std::string n = m.materials[k].name;
    for (char& c : n)
      if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) c = '_';
    if (n.empty() || n == kNoMaterialName || std::find(names.begin(), names.end(), n) != names.end())
      n = "material_" + std::to_string(k) + (n.empty() ? "" : "_" + n);
    names.push_back(n);
  }
  return names;
}

// The MTL for a mesh of its own (docs/pipeline.md, "OBJ"): per material
// Ka, Kd, Ks, Ke (rgb), Ns and d (the diffuse alpha), as the OBJ reader
// reads them back; with TextureMode::keep its diffuse texture as map_Kd
// with -clamp on, -o and -s as the texture's wrap and transform, naming the
// image from the output's folder or its copy beside the output.
std::string plain_library(const BakedMesh& m, const std::string& output, TextureMode texture,
                          const std::vector<std::string>& names,
                          const std::vector<std::pair<std::size_t, std::string>>& copies) {
  std::string o = "# made by litbake " LITBAKE_VERSION_STRING ": the materials of the baked mesh\n";
  // "<tag> a b c": the values in their shortest round-trip form.
  const auto values = [&](const char* tag, const float* v, int n) {
    o += tag;
    for (int c = 0; c < n; ++c) {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, finite_value(v[c]));
      o += ' ';
      o.append(buf, r.ptr);
    }
  };
  const Material none;  // OpenGL's default material, for triangles without one
  const bool any_without = std::any_of(m.triangle_material.begin(), m.triangle_material.end(),
                                       [&](std::int32_t k) { return k < 0 || std::size_t(k) >= m.materials.size(); });
  for (std::size_t k = 0; k < m.materials.size() + any_without; ++k) {
    const Material& x = k < m.materials.size() ? m.materials[k].material : none;
    o += "\nnewmtl " + (k < m.materials.size() ? names[k] : std::string(kNoMaterialName)) + "\n";
    values("Ka", &x.ambient[0], 3);
    values("\nKd", &x.diffuse[0], 3);
    values("\nKs", &x.specular[0], 3);
    values("\nKe", &x.emission[0], 3);
    values("\nNs", &x.shininess, 1);
    values("\nd", &x.diffuse[3], 1);
    o += '\n';
    if (k == m.materials.size() || texture != TextureMode::keep || !detail::plain_texture_rule(m, k).empty()) continue;
    const MaterialTexture& t = *m.materials[k].diffuse_texture;
    std::string image = t.embedded ? std::string() : t.image;
    for (const auto& [c, path] : copies)
      if (c == k) image = path;
    if (image.empty()) continue;  // an embedded image no triangle shows is not copied
    o += "map_Kd";
    if (t.wrap_s == TextureWrap::clamp_to_edge) o += " -clamp on";
    // Three values each: tinyobjloader reads -o and -s as u [v [w]] and
    // would take a name starting with a digit for w.
    const float offset[3] = {t.offset.x, t.offset.y, 0.0f}, scale[3] = {t.scale.x, t.scale.y, 1.0f};
    if (t.offset != glm::vec2(0.0f)) values(" -o", offset, 3);
    if (t.scale != glm::vec2(1.0f)) values(" -s", scale, 3);
    o += ' ' + image_from(output, image) + '\n';
  }
  return o;
}

Status write_plain_library(const BakedMesh& m, const std::string& output, const std::string& mtl,
                           TextureMode texture, const std::vector<std::string>& names) {
  const auto copies = detail::embedded_copies(output, m, texture);
  for (const auto& [k, path] : copies) {
    const std::vector<std::uint8_t>& bytes = *m.materials[k].diffuse_texture->embedded;
    if (Status s = detail::write_atomically(path, [&](std::FILE* f) {
          return std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        });
        !s)
      return s;
  }
  return write_text_file(mtl, plain_library(m, output, texture, names, copies));
}

// ---- The OBJ ----------------------------------------------------------------

// What each face corner names besides its vertex, and, for a mesh of its
// own with a library of its own, the usemtl names of its materials.
struct FaceRefs {
  const ObjAsset* asset = nullptr;  // its corners' vt (and vn, without baked normals)
  bool baked_normals = false;       // vn per output vertex
  bool vertex_texcoords = false;    // vt per output vertex (BakedMesh::texcoords, without an asset)
  std::vector<std::string> materials;  // per material; empty: no usemtl
  std::vector<detail::PartStart> parts;  // an `o` line at each (another format's asset: asset_parts)
};

void write_vertices(Out& o, const BakedMesh& m) {
  write_in_order(o, m.vertex_count(), [&](Out& o, std::size_t first, std::size_t last) {
    for (std::size_t v = first; v < last; ++v) {
      o.str("v ");
      for (int c = 0; c < 3; ++c) { o.num(finite_value(m.positions[3 * v + c])); o.ch(' '); }
      for (int c = 0; c < 3; ++c) {
        // The value that re-quantizes to the same byte the PLY writer writes.
        o.fixed6(float(quantize_unorm8(m.colors[4 * v + c])) / 255.0f);
        o.ch(c < 2 ? ' ' : '\n');
      }
      o.maybe_flush();
    }
  });
}

// `count` records of `per` floats as "<tag> a b [c]" lines.
void write_records(Out& o, const char* tag, const float* r, std::size_t count, int per) {
  write_in_order(o, count, [&](Out& o, std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) {
      o.str(tag);
      for (int c = 0; c < per; ++c) { o.ch(' '); o.num(finite_value(r[per * i + std::size_t(c)])); }
      o.ch('\n');
      o.maybe_flush();
    }
  });
}

// Corner c of output triangle t: v, v/vt, v//vn or v/vt/vn (1-based).
void write_corner(Out& o, const BakedMesh& m, const FaceRefs& r, std::size_t t, int c) {
  const unsigned long long v = (unsigned long long)m.triangles[3 * t + std::size_t(c)] + 1;
  unsigned long long vt = r.vertex_texcoords ? v : 0, vn = r.baked_normals ? v : 0;
  if (r.asset) {
    const detail::SourceCorner s = detail::source_corner(m, t, c);
    const std::size_t k = 3 * s.triangle + std::size_t(s.corner);
    const auto& ct = r.asset->corner_texcoords;
    const auto& cn = r.asset->corner_normals;
    if (!ct.empty() && ct[k] != kNoNormal) vt = (unsigned long long)ct[k] + 1;
    // A back copy faces the other way: its corners name no file normal.
    if (!r.baked_normals && !s.back && !cn.empty() && cn[k] != kNoNormal) vn = (unsigned long long)cn[k] + 1;
  }
  o.num(v);
  if (vt == 0 && vn == 0) return;
  o.ch('/');
  if (vt) o.num(vt);
  if (vn) { o.ch('/'); o.num(vn); }
}

void write_face(Out& o, const BakedMesh& m, const FaceRefs& r, std::size_t t) {
  o.str("f ");
  for (int c = 0; c < 3; ++c) {
    write_corner(o, m, r, t, c);
    o.ch(c < 2 ? ' ' : '\n');
  }
  o.maybe_flush();
}

// The faces in output order; with an asset, its statements (in the order
// of the triangles they came before) before the triangles they came
// before, and each back copy (faces_per_side) right after its front, so
// that both are in the front's group and material. Step t of [0, front]
// writes the statements that came before front triangle t, then the
// triangle and its back copy (none at t = front: the statements after the
// last triangle).
void write_faces(Out& o, const BakedMesh& m, const FaceRefs& r) {
  const std::size_t nt = m.triangle_count();
  if (!r.asset) {
    // A usemtl before each run of triangles of one material; a triangle
    // without one after another's takes the library's "litbake_none".
    write_in_order(o, nt, [&](Out& o, std::size_t first, std::size_t last) {
      auto part = std::partition_point(r.parts.begin(), r.parts.end(),
                                       [&](const detail::PartStart& p) { return p.triangle < first; });
      for (std::size_t t = first; t < last; ++t) {
        for (; part != r.parts.end() && part->triangle <= t; ++part) {
          std::string name = part->name;
          for (char& c : name)
            if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';  // one line
          o.str("o " + name + "\n");
        }
        if (!r.materials.empty()) {
          const std::int32_t k = detail::output_triangle_material(m, t);
          if (t == 0 ? k >= 0 : k != detail::output_triangle_material(m, t - 1))
            o.str("usemtl " + (k >= 0 ? r.materials[std::size_t(k)] : std::string(kNoMaterialName)) + "\n");
        }
        write_face(o, m, r, t);
      }
    });
    return;
  }
  const std::size_t front = m.faces_per_side ? nt / 2 : nt;
  const auto& statements = r.asset->statements;
  write_in_order(o, front + 1, [&](Out& o, std::size_t first, std::size_t last) {
    // The first statement that came before triangle `first` or a later one.
    auto s = std::size_t(std::partition_point(statements.begin(), statements.end(),
                                              [&](const auto& st) { return st.triangle < first; }) -
                         statements.begin());
    for (std::size_t t = first; t < last; ++t) {
      for (; s < statements.size() && statements[s].triangle <= t; ++s) {
        o.str(statements[s].text);
        o.ch('\n');
      }
      if (t == front) break;
      write_face(o, m, r, t);
      if (m.faces_per_side) write_face(o, m, r, t + front);
    }
  });
}

}  // namespace

Status write_obj(const std::string& path, const BakedMesh& m, const WriteOptions& opt) {
  if (Status s = detail::check_baked_arrays(m); !s) return s;
  FaceRefs refs;
  refs.asset = detail::fits_obj_asset(m);
  refs.baked_normals = opt.normals && !m.normals.empty();
  refs.vertex_texcoords = !refs.asset && !m.texcoords.empty();
  // Another format's parts (a glTF's nodes) as objects; a back copy
  // (faces_per_side) follows all the fronts here, so they are left out then.
  if (!refs.asset && !m.faces_per_side) refs.parts = detail::asset_parts(m);
  const ObjAsset* a = refs.asset;
  const std::string mtl = detail::obj_library_path(path);
  const bool library = (a && !a->libraries.empty()) || detail::writes_plain_library(m);
  if (a && !a->libraries.empty()) {
    if (Status s = write_library(*a, path, mtl, opt.texture); !s) return s;
  } else if (library) {
    refs.materials = material_names(m);
    if (Status s = write_plain_library(m, path, mtl, opt.texture, refs.materials); !s) return s;
  }
  return detail::write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    o.str("# made by litbake " LITBAKE_VERSION_STRING ": v x y z r g b (vertex colours, display values in [0, 1])\n");
    if (library) o.str("mtllib " + std::filesystem::path(mtl).filename().string() + "\n");
    write_vertices(o, m);
    if (a) write_records(o, "vt", a->texcoords.data(), a->texcoords.size() / 2, 2);
    else if (refs.vertex_texcoords) write_records(o, "vt", m.texcoords.data(), m.vertex_count(), 2);
    if (refs.baked_normals) write_records(o, "vn", m.normals.data(), m.vertex_count(), 3);
    else if (a) write_records(o, "vn", a->normals.data(), a->normals.size() / 3, 3);
    write_faces(o, m, refs);
    return o.flush();
  });
}

}  // namespace litbake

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
// docs/pipeline.md ("OBJ") says what is written for which input.
#include <litbake/export.h>
#include <litbake/version.h>
#include <litbake/lighting.h>

#include "base/atomic_file.h"
#include "base/file_data.h"
#include "base/file_identity.h"
#include "io/obj_asset.h"
#include "io/obj_parse.h"
#include "io/write_shared.h"

#include <tiny_obj_loader.h>


#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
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
  std::size_t groups = 0, smoothing = 0, uses = 0;
  for (const Statement& s : statements) {
    const std::string_view t(s.text);
    const std::string_view word = t.substr(0, t.find_first_of(" \t"));
    groups += word == "g" || word == "o";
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
  std::vector<std::string> words;
  if (groups) words.push_back(lines(groups, "g and o", "a group or object", "groups, objects"));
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

std::string obj_texture_rule(const BakedMesh& mesh, std::size_t) {
  return fits_obj_asset(mesh) ? "" : "keeps the material library of an OBJ input only";
}

// Each statement goes before the first piece of the triangle it went
// before (the pieces are in their triangles' order); the corners' records
// are the refined mesh's: its interpolated texture coordinates, and its
// normals (the ones the bake lit with) where the file named any.
std::shared_ptr<const SourceAsset> refined_obj_asset(const SourceAsset& asset, const Mesh& refined,
                                                     const std::vector<std::uint32_t>& input_triangle) {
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

void written_library(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files) {
  const ObjAsset* a = mesh ? fits_obj_asset(*mesh) : nullptr;
  if (a && !a->libraries.empty()) files.push_back(obj_library_path(output));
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
  const fs::path absolute = fs::absolute(detail::mtl_texture_image(library, name), ec).lexically_normal();
  const fs::path relative = absolute.lexically_relative(to);
  return relative.empty() ? absolute.string() : relative.generic_string();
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

// ---- The OBJ ----------------------------------------------------------------

// What each face corner names besides its vertex.
struct FaceRefs {
  const ObjAsset* asset = nullptr;  // its corners' vt (and vn, without baked normals)
  bool baked_normals = false;       // vn per output vertex
  bool vertex_texcoords = false;    // vt per output vertex (BakedMesh::texcoords, without an asset)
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
    write_in_order(o, nt, [&](Out& o, std::size_t first, std::size_t last) {
      for (std::size_t t = first; t < last; ++t) write_face(o, m, r, t);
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
  const ObjAsset* a = refs.asset;
  const std::string mtl = detail::obj_library_path(path);
  if (a && !a->libraries.empty())
    if (Status s = write_library(*a, path, mtl, opt.texture); !s) return s;
  return detail::write_atomically(path, [&](std::FILE* f) {
    Out o(f);
    o.str("# made by litbake " LITBAKE_VERSION_STRING ": v x y z r g b (vertex colours, display values in [0, 1])\n");
    if (a && !a->libraries.empty()) o.str("mtllib " + std::filesystem::path(mtl).filename().string() + "\n");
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

// io/gltf_write.cpp: the glTF 2.0 writer for baked meshes, through tinygltf
// (linked as a shared library, so no TINYGLTF_IMPLEMENTATION here), and the
// colour-space conversions of gltf.h (the reader, io/gltf_read.cpp, converts
// back with linear_to_srgb).
//
// Layout written for a mesh without a glTF asset that describes it: one
// buffer; a mesh per part (an OBJ's objects, else its groups: named_parts; one
// mesh otherwise), each placed by a node of its name in scene 0, with a
// triangle primitive per material its triangles use (one where it has none),
// every primitive over the same attributes (POSITION float VEC3
// with min/max, NORMAL when asked, COLOR_0 VEC4 linear as normalized
// UNSIGNED_BYTE or FLOAT, _AO float SCALAR with min/max where the mesh has
// AO, TEXCOORD_0 float VEC2 where it has texture coordinates
// (BakedMesh::texcoords, an OBJ's or a PLY's)), each with its indices
// UNSIGNED_INT; per material the triangles use, shared by the parts, a
// material: the mesh material's name (else "litbake_baked_unlit"), white
// base colour (COLOR_0 holds the lit colour, the material's included),
// metallic 0, roughness 1, KHR_materials_unlit, double-sided (the bake lit
// both sides), and with TextureMode::keep the material's diffuse texture as
// its base colour texture where plain_texture keeps it, the image in the
// buffer (a buffer view with its mimeType, in a .gltf as in a .glb), a
// sampler with its wrap and magnification filter, and its transform as
// KHR_texture_transform. The file is built in memory and written through
// detail::write_atomically.
#include <litbake/gltf.h>
#include <litbake/lighting.h>
#include <litbake/version.h>

#include "base/atomic_file.h"
#include "base/file_data.h"
#include "base/memory.h"
#include "io/gltf_asset.h"
#include "io/assets.h"
#include "io/gltf_encode.h"
#include "io/write_shared.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace litbake {

float srgb_to_linear(float c) {
  // IEC 61966-2-1 sRGB EOTF, evaluated in double.
  const double x = std::clamp(double(c), 0.0, 1.0);
  return float(x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4));
}

float linear_to_srgb(float c) {
  const double x = std::clamp(double(c), 0.0, 1.0);
  return float(x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
}

std::uint8_t gltf_unorm8(float display) {
  static const std::array<std::uint8_t, 256> table = [] {
    std::array<std::uint8_t, 256> t{};
    for (int b = 0; b < 256; ++b) t[std::size_t(b)] = quantize_unorm8(srgb_to_linear(float(b) / 255.0f));
    return t;
  }();
  return table[quantize_unorm8(display)];
}

float gltf_float(float display) { return srgb_to_linear(display); }

int gltf_unorm8_roundtrip_error() {
  int worst = 0;
  for (int b = 0; b < 256; ++b) {
    const int back = quantize_unorm8(linear_to_srgb(float(gltf_unorm8(float(b) / 255.0f)) / 255.0f));
    worst = std::max(worst, std::abs(back - b));
  }
  return worst;
}

namespace {

// The image of a texture the plain writer keeps: its bytes and their type.
struct KeptImage {
  std::shared_ptr<const std::vector<std::uint8_t>> bytes;
  std::string mime;
};

// Why the plain writer keeps no base colour texture for mesh material
// `material`, as words after "<format> output " (texture_not_written); ""
// where it keeps its diffuse texture: over texture coordinate set 0 of a
// mesh with texture coordinates, its image PNG or JPEG (glTF 2.0 spec,
// "Images"), embedded in the mesh file or read from its file; then `image`
// (if not null) gets it.
std::string plain_texture(const BakedMesh& mesh, std::size_t material, KeptImage* image) {
  if (material >= mesh.materials.size() || !mesh.materials[material].diffuse_texture) return "has no texture for it";
  const MaterialTexture& t = *mesh.materials[material].diffuse_texture;
  if (t.texcoord != 0) return "keeps textures over the first texture coordinates only";
  if (mesh.texcoords.empty()) return "keeps textures over texture coordinates only, and the mesh has none";
  detail::FileData file;
  if (!t.embedded)
    if (Status s = file.open(t.image); !s)
      return "cannot read its image " + detail::printable(t.image) + " (" + s.message + ")";
  const std::string_view v = t.embedded ? std::string_view(reinterpret_cast<const char*>(t.embedded->data()),
                                                           t.embedded->size())
                                        : file.view();
  const std::string mime = detail::image_mime(reinterpret_cast<const std::uint8_t*>(v.data()), v.size());
  if (mime.empty()) return "keeps PNG and JPEG images only";
  if (image)
    *image = KeptImage{t.embedded ? t.embedded : std::make_shared<const std::vector<std::uint8_t>>(v.begin(), v.end()),
                       mime};
  return "";
}

}  // namespace

namespace detail {

// The asset writer keeps every texture of a mesh its asset describes, the
// plain writer those plain_texture keeps; the check of the asset (a pass
// over the triangles) only where the plain writer would not keep it.
std::string gltf_texture_rule(const BakedMesh& mesh, std::size_t material) {
  std::string why = plain_texture(mesh, material, nullptr);
  return why.empty() || fits_gltf_asset(mesh) ? std::string() : why;
}

}  // namespace detail

namespace {

using detail::encode_ao;
using detail::encode_colors;
using detail::EncodedAo;
using detail::EncodedColors;
using detail::finite_value;

// A new buffer view of `bytes` bytes at the end of the model's one buffer,
// 4-byte aligned; returns its index and sets `room` to its bytes, for the
// caller to fill.
int add_view_room(tinygltf::Model& m, std::size_t bytes, int target, unsigned char*& room) {
  std::vector<unsigned char>& data = m.buffers[0].data;
  while (data.size() % 4) data.push_back(0);  // every accessor 4-byte aligned
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = data.size();
  v.byteLength = bytes;
  v.target = target;
  data.resize(data.size() + bytes);
  room = data.data() + v.byteOffset;
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size() - 1);
}

// The same, filled with the `bytes` bytes at `p`.
int add_view(tinygltf::Model& m, const void* p, std::size_t bytes, int target) {
  unsigned char* room = nullptr;
  const int v = add_view_room(m, bytes, target, room);
  if (bytes) std::memcpy(room, p, bytes);
  return v;
}

// The buffer's bytes for `mesh` at most: every attribute at its widest (float
// colours) and the indices, with 3 bytes of alignment before each view.
std::size_t buffer_bound(const BakedMesh& mesh) {
  const std::size_t nv = mesh.vertex_count();
  return nv * (12 + 12 + 16 + 4 + 8) + 12 * mesh.triangle_count() + 6 * 3;
}

int add_accessor(tinygltf::Model& m, int view, int component, int type, std::size_t count, bool normalized) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

// POSITION: finite floats, with the min/max glTF requires.
void add_positions(tinygltf::Model& m, const BakedMesh& mesh, tinygltf::Primitive& prim) {
  const std::size_t nv = mesh.vertex_count();
  unsigned char* room = nullptr;
  const int v = add_view_room(m, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER, room);
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < 3 * nv; ++i) {
    const float p = finite_value(mesh.positions[i]);
    std::memcpy(room + 4 * i, &p, 4);
    lo[i % 3] = std::min(lo[i % 3], double(p));
    hi[i % 3] = std::max(hi[i % 3], double(p));
  }
  const int a = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, false);
  m.accessors[std::size_t(a)].minValues = lo;
  m.accessors[std::size_t(a)].maxValues = hi;
  prim.attributes["POSITION"] = a;
}

// NORMAL: glTF requires unit normals; one that cannot be normalized is (0, 0, 1).
void add_normals(tinygltf::Model& m, const BakedMesh& mesh, tinygltf::Primitive& prim) {
  const std::size_t nv = mesh.vertex_count();
  unsigned char* room = nullptr;
  const int view = add_view_room(m, 12 * nv, TINYGLTF_TARGET_ARRAY_BUFFER, room);
  for (std::size_t i = 0; i < nv; ++i) {
    glm::vec3 v(finite_value(mesh.normals[3 * i]), finite_value(mesh.normals[3 * i + 1]),
                finite_value(mesh.normals[3 * i + 2]));
    const float l = glm::length(v);
    v = l > 0.0f && std::isfinite(l) ? v / l : glm::vec3(0, 0, 1);
    std::memcpy(room + 12 * i, &v[0], 12);
  }
  prim.attributes["NORMAL"] = add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, false);
}

// COLOR_0 (io/gltf_encode.h).
void add_colors(tinygltf::Model& m, const BakedMesh& mesh, ColorType type, tinygltf::Primitive& prim) {
  const std::size_t nv = mesh.vertex_count();
  const EncodedColors c = encode_colors(mesh, nv, [](std::size_t i) { return i; }, type);
  const int v = add_view(m, c.bytes.data(), c.bytes.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["COLOR_0"] = add_accessor(m, v, c.component, TINYGLTF_TYPE_VEC4, nv, c.normalized);
}

// _AO: the AO factor per vertex, FLOAT SCALAR with min/max (glTF 2.0
// section 3.7.2.1: application-specific attribute names start with "_").
void add_ao(tinygltf::Model& m, const BakedMesh& mesh, tinygltf::Primitive& prim) {
  const EncodedAo ao = encode_ao(mesh, mesh.ao.size(), [](std::size_t i) { return i; });
  const int v = add_view(m, ao.values.data(), 4 * ao.values.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  const int a = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, ao.values.size(), false);
  m.accessors[std::size_t(a)].minValues = {ao.lo};
  m.accessors[std::size_t(a)].maxValues = {ao.hi};
  prim.attributes["_AO"] = a;
}

// TEXCOORD_0: the mesh's texture coordinates in glTF's convention (v = 0 at
// the image's top row, the inverse of gltf_to_texcoord, gltf.h), finite.
void add_texcoords(tinygltf::Model& m, const BakedMesh& mesh, tinygltf::Primitive& prim) {
  const std::size_t nv = mesh.vertex_count();
  unsigned char* room = nullptr;
  const int view = add_view_room(m, 8 * nv, TINYGLTF_TARGET_ARRAY_BUFFER, room);
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::vec2 uv = gltf_to_texcoord(glm::vec2(finite_value(mesh.texcoords[2 * i]), finite_value(mesh.texcoords[2 * i + 1])));
    std::memcpy(room + 8 * i, &uv[0], 8);
  }
  prim.attributes["TEXCOORD_0"] = add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv, false);
}

void add_indices(tinygltf::Model& m, const std::vector<std::uint32_t>& corners, tinygltf::Primitive& prim) {
  const int v = add_view(m, corners.data(), 4 * corners.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  prim.indices = add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, corners.size(), false);
}

// The triangles of one material: its index in BakedMesh::materials (-1:
// none) and their corners (empty: every triangle of the mesh, as it is).
struct MaterialTriangles {
  std::int32_t material = -1;
  std::vector<std::uint32_t> corners;
};

// The output triangles of a part (`triangles`, all of them where empty)
// grouped by the material of the mesh triangle each is
// (BakedMesh::triangle_material, source_corner), in order within a group,
// the groups in the order of their first triangle; one group of every
// triangle (corners empty) where the whole mesh has one material, or none.
std::vector<MaterialTriangles> by_material(const BakedMesh& mesh, const std::vector<std::uint32_t>& triangles) {
  const auto material_of = [&](std::size_t t) { return detail::output_triangle_material(mesh, t); };
  const std::size_t n = triangles.empty() ? mesh.triangle_count() : triangles.size();
  const auto triangle = [&](std::size_t i) { return triangles.empty() ? i : std::size_t(triangles[i]); };
  const std::int32_t first = material_of(triangle(0));
  std::size_t i = 1;
  while (i < n && material_of(triangle(i)) == first) ++i;
  if (i == n && triangles.empty()) return {{first, {}}};
  std::vector<MaterialTriangles> groups;
  std::vector<int> group(mesh.materials.size() + 1, -1);  // per material + 1
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t t = triangle(i);
    const std::int32_t m = material_of(t);
    int& g = group[std::size_t(m + 1)];
    if (g < 0) {
      g = int(groups.size());
      groups.push_back({m, {}});
    }
    groups[std::size_t(g)].corners.insert(groups[std::size_t(g)].corners.end(), &mesh.triangles[3 * t],
                                          &mesh.triangles[3 * t] + 3);
  }
  return groups;
}

// A node of the output: its name and its output triangles (empty: all).
struct Part {
  std::string name;
  std::vector<std::uint32_t> triangles;
};

// The parts of the mesh (asset_parts, io/assets.h: an OBJ's objects or
// groups), each its triangles in order, a back copy (faces_per_side) in its
// front's; triangles before the first part's start are in a part "baked".
// One part "baked" of every triangle where the mesh names no parts, or the
// part's name where it names one.
std::vector<Part> named_parts(const BakedMesh& mesh) {
  const std::vector<detail::PartStart> starts = detail::asset_parts(mesh);
  if (starts.empty()) return {{"baked", {}}};
  std::vector<Part> parts;
  std::map<std::string, std::size_t> index;
  const auto enter = [&](const std::string& name) {
    const auto [it, added] = index.try_emplace(name, parts.size());
    if (added) parts.push_back({name, {}});
    return it->second;
  };
  const std::size_t front = mesh.faces_per_side ? mesh.triangle_count() / 2 : mesh.triangle_count();
  std::size_t current = starts[0].triangle == 0 ? enter(starts[0].name) : enter("baked"), s = 0;
  for (std::size_t t = 0; t < front; ++t) {
    for (; s < starts.size() && starts[s].triangle <= t; ++s) current = enter(starts[s].name);
    parts[current].triangles.push_back(std::uint32_t(t));
    if (mesh.faces_per_side) parts[current].triangles.push_back(std::uint32_t(t + front));
  }
  if (parts.size() == 1) parts[0].triangles.clear();  // every triangle, in order
  return parts;
}

// glTF sampler values (spec, "Samplers").
int gltf_wrap(TextureWrap w) {
  return w == TextureWrap::clamp_to_edge ? TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE
         : w == TextureWrap::mirrored_repeat ? TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT
                                             : TINYGLTF_TEXTURE_WRAP_REPEAT;
}

// Names `extension` in extensionsUsed, once.
void use_extension(tinygltf::Model& m, const char* extension) {
  if (std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), extension) == m.extensionsUsed.end())
    m.extensionsUsed.push_back(extension);
}

// A texture's transform as KHR_texture_transform on its texture info, where
// it has one: MaterialTexture's offset, rotation and scale are that
// extension's, in glTF's texture coordinates (shade/texture.cpp samples them
// so), which TEXCOORD_0 is written in.
void add_transform(tinygltf::Model& m, const MaterialTexture& t, tinygltf::TextureInfo& info) {
  if (t.offset == glm::vec2(0.0f) && t.scale == glm::vec2(1.0f) && t.rotation == 0.0f) return;
  using tinygltf::Value;
  const auto pair = [](glm::vec2 v) { return Value(Value::Array{Value(double(v.x)), Value(double(v.y))}); };
  Value::Object transform;
  transform["offset"] = pair(t.offset);
  transform["rotation"] = Value(double(t.rotation));
  transform["scale"] = pair(t.scale);
  info.extensions["KHR_texture_transform"] = Value(transform);
  use_extension(m, "KHR_texture_transform");
}

// The images written, per image file or embedded image: its glTF image + 1
// (0: not yet written), so that materials sharing one share it.
struct Images {
  std::map<const void*, int> embedded;
  std::map<std::string, int> files;
};

// The base colour texture of mesh material `material` where plain_texture
// keeps it: its image (once per file), a sampler and a texture; -1 else.
int add_texture(tinygltf::Model& m, const BakedMesh& mesh, std::size_t material, Images& written) {
  KeptImage image;
  if (!plain_texture(mesh, material, &image).empty()) return -1;
  const MaterialTexture& t = *mesh.materials[material].diffuse_texture;
  int& source = t.embedded ? written.embedded[t.embedded.get()] : written.files[t.image];
  if (source == 0) {
    tinygltf::Image img;
    img.mimeType = image.mime;
    img.bufferView = add_view(m, image.bytes->data(), image.bytes->size(), 0);
    m.images.push_back(img);
    source = int(m.images.size());
  }
  tinygltf::Sampler sampler;
  sampler.wrapS = gltf_wrap(t.wrap_s);
  sampler.wrapT = gltf_wrap(t.wrap_t);
  sampler.magFilter = t.nearest ? TINYGLTF_TEXTURE_FILTER_NEAREST : TINYGLTF_TEXTURE_FILTER_LINEAR;
  m.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.source = source - 1;
  texture.sampler = int(m.samplers.size() - 1);
  m.textures.push_back(texture);
  return int(m.textures.size() - 1);
}

// The material of the triangles of mesh material `material` (-1: none; one
// primitive each, by_material): white, metallic 0, roughness 1, unlit,
// double-sided unless the mesh has a face per side
// (BakedMesh::faces_per_side), its name and, with TextureMode::keep, its
// base colour texture.
int add_material(tinygltf::Model& m, const BakedMesh& mesh, std::int32_t material, const WriteOptions& opt,
                 Images& written) {
  tinygltf::Material mat;
  mat.name = material < 0 ? "litbake_baked_unlit" : mesh.materials[std::size_t(material)].name;
  mat.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  mat.doubleSided = !mesh.faces_per_side;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  use_extension(m, "KHR_materials_unlit");
  if (material >= 0 && opt.texture == TextureMode::keep)
    if (const int texture = add_texture(m, mesh, std::size_t(material), written); texture >= 0) {
      mat.pbrMetallicRoughness.baseColorTexture.index = texture;
      add_transform(m, *mesh.materials[std::size_t(material)].diffuse_texture, mat.pbrMetallicRoughness.baseColorTexture);
    }
  m.materials.push_back(mat);
  return int(m.materials.size() - 1);
}

// Part k's primitives as mesh k, placed by node k (its name, no transform)
// in scene 0.
void add_part(tinygltf::Model& m, const std::string& name, std::vector<tinygltf::Primitive> prims) {
  tinygltf::Mesh gm;
  gm.name = name;
  gm.primitives = std::move(prims);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.name = name == "baked" ? std::string() : name;
  node.mesh = int(m.meshes.size() - 1);
  m.nodes.push_back(node);
  if (m.scenes.empty()) m.scenes.emplace_back();
  m.scenes[0].nodes.push_back(node.mesh);
  m.defaultScene = 0;
}

}  // namespace

Status write_gltf(const std::string& path, const BakedMesh& mesh, const WriteOptions& opt, bool binary) {
  if (Status s = detail::check_baked_arrays(mesh); !s) return s;
  if (mesh.vertex_count() == 0 || mesh.triangle_count() == 0) return Status::error("glTF needs at least one triangle");
  if (mesh.vertex_count() > std::numeric_limits<std::uint32_t>::max())
    return Status::error("too many vertices for glTF indices");
  if (const detail::GltfAsset* asset = detail::fits_gltf_asset(mesh))
    return detail::write_gltf_asset(path, mesh, *asset, opt, binary);

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "litbake " LITBAKE_VERSION_STRING;
  m.buffers.resize(1);
  detail::reserve_huge(m.buffers[0].data, buffer_bound(mesh));
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  add_positions(m, mesh, prim);
  if (opt.normals && !mesh.normals.empty()) add_normals(m, mesh, prim);
  add_colors(m, mesh, opt.colors, prim);
  if (!mesh.ao.empty()) add_ao(m, mesh, prim);
  if (!mesh.texcoords.empty()) add_texcoords(m, mesh, prim);
  Images written;
  std::map<std::int32_t, int> materials;  // mesh material -> glTF material, shared by the parts
  for (Part& part : named_parts(mesh)) {
    std::vector<tinygltf::Primitive> prims;
    for (MaterialTriangles& g : by_material(mesh, part.triangles)) {
      tinygltf::Primitive p = prim;
      add_indices(m, g.corners.empty() ? mesh.triangles : g.corners, p);
      std::vector<std::uint32_t>().swap(g.corners);
      const auto [it, added] = materials.try_emplace(g.material, -1);
      if (added) it->second = add_material(m, mesh, g.material, opt, written);
      p.material = it->second;
      prims.push_back(p);
    }
    std::vector<std::uint32_t>().swap(part.triangles);
    add_part(m, part.name, std::move(prims));
  }

  std::ostringstream os;
  tinygltf::TinyGLTF writer;
  if (!binary) {
    // To a stream, tinygltf embeds the buffer as a base64 data URI.
    if (!writer.WriteGltfSceneToStream(&m, os, true, false)) return Status::error("tinygltf could not encode the model");
    const std::string text = os.str();
    return detail::write_atomically(path, [&](std::FILE* f) {
      return std::fwrite(text.data(), 1, text.size(), f) == text.size();
    });
  }
  // A GLB: tinygltf writes the JSON of the model without its buffer, and
  // the buffer goes to the file as the BIN chunk by itself (write_glb),
  // where tinygltf's own GLB would copy it three times (into its BIN
  // chunk, the stream, the stream's string). The buffer's entry is what
  // tinygltf writes for a GLB's buffer 0: its byteLength alone; the JSON
  // library sorts an object's keys, so the text is the same.
  std::vector<unsigned char> bin = std::move(m.buffers[0].data);
  m.buffers.clear();
  if (!writer.WriteGltfSceneToStream(&m, os, false, false)) return Status::error("tinygltf could not encode the model");
  nlohmann::json doc = nlohmann::json::parse(os.str());
  doc["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()}}});
  const std::string text = doc.dump(-1);
  if (!detail::glb_fits(text.size(), bin.size())) return Status::error("the GLB would be 4 GiB or larger");
  return detail::write_atomically(path, [&](std::FILE* f) { return detail::write_glb(f, text, bin); });
}

namespace detail {

bool write_glb(std::FILE* f, const std::string& json, const std::vector<unsigned char>& bin) {
  const std::size_t json_pad = (4 - json.size() % 4) % 4, bin_pad = (4 - bin.size() % 4) % 4;
  const std::uint32_t json_chunk = std::uint32_t(json.size() + json_pad), bin_chunk = std::uint32_t(bin.size() + bin_pad);
  // Little-endian fields: magic "glTF", version 2, the file's length; each
  // chunk's length and type ("JSON", "BIN\0").
  const std::uint32_t header[5] = {0x46546C67u, 2u, 12u + 8u + json_chunk + (bin.empty() ? 0u : 8u + bin_chunk),
                                   json_chunk, 0x4E4F534Au};
  const std::uint32_t bin_header[2] = {bin_chunk, 0x004E4942u};
  const char spaces[3] = {' ', ' ', ' '}, zeros[3] = {};
  const auto put = [&](const void* p, std::size_t n) { return n == 0 || std::fwrite(p, 1, n, f) == n; };
  return put(header, sizeof header) && put(json.data(), json.size()) && put(spaces, json_pad) &&
         (bin.empty() || (put(bin_header, sizeof bin_header) && put(bin.data(), bin.size()) && put(zeros, bin_pad)));
}

}  // namespace detail

}  // namespace litbake

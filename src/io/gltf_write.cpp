// io/gltf_write.cpp: the glTF 2.0 writer for baked meshes, through tinygltf
// (linked as a shared library, so no TINYGLTF_IMPLEMENTATION here), and the
// colour-space conversions of gltf.h (the reader, io/gltf_read.cpp, converts
// back with linear_to_srgb).
//
// Layout written: one buffer, one mesh with one triangle primitive
// (POSITION float VEC3 with min/max, NORMAL when asked, COLOR_0 VEC4 linear as
// normalized UNSIGNED_BYTE or FLOAT, _AO float SCALAR with min/max where the
// mesh has AO, TEXCOORD_0 float VEC2 where it has texture coordinates
// (BakedMesh::texcoords, an OBJ's or a PLY's), indices UNSIGNED_INT), one node without
// a transform, one scene, and one material: white base colour, metallic 0,
// roughness 1, KHR_materials_unlit, double-sided (the bake lit both sides).
// The file is built in memory and written through detail::write_atomically.
#include <litbake/gltf.h>
#include <litbake/lighting.h>
#include <litbake/version.h>

#include "base/atomic_file.h"
#include "base/memory.h"
#include "io/gltf_asset.h"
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
#include <sstream>
#include <string>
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

void add_indices(tinygltf::Model& m, const BakedMesh& mesh, tinygltf::Primitive& prim) {
  const int v = add_view(m, mesh.triangles.data(), 4 * mesh.triangles.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  prim.indices =
      add_accessor(m, v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, 3 * mesh.triangle_count(), false);
}

// Material 0: white, metallic 0, roughness 1, unlit, double-sided unless the
// mesh has a face per side (BakedMesh::faces_per_side).
void add_unlit_material(tinygltf::Model& m, bool double_sided) {
  tinygltf::Material mat;
  mat.name = "litbake_baked_unlit";
  mat.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  mat.doubleSided = double_sided;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  m.materials.push_back(mat);
  m.extensionsUsed.push_back("KHR_materials_unlit");
}

// The primitive as mesh 0, placed by node 0 (no transform) in scene 0.
void add_scene(tinygltf::Model& m, const tinygltf::Primitive& prim) {
  tinygltf::Mesh gm;
  gm.name = "baked";
  gm.primitives.push_back(prim);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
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
  add_indices(m, mesh, prim);
  add_unlit_material(m, !mesh.faces_per_side);
  prim.material = 0;
  add_scene(m, prim);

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

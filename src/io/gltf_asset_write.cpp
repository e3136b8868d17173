// io/gltf_asset_write.cpp: a glTF input written back whole with the bake's
// colours (write_gltf_asset, gltf_asset.h; docs/pipeline.md, "glTF").
//
// The output is the input's document with, in order:
//   1. its buffers merged into one (the GLB's BIN chunk, or a .gltf's
//      base64 data URI), every buffer view moved onto it;
//   2. images named by files: embedded as buffer views in a .glb, copied
//      beside a .gltf as "<output stem>_<file name>" (a file the bake reads
//      is never replaced); images in data URIs embedded as buffer views in a
//      .glb and left as they are in a .gltf; buffer-view images as they are;
//   3. each lit primitive (gltf_asset.h) rewritten as TRIANGLES over the
//      output vertices of its triangles: its attributes and morph targets
//      kept (the same accessors where the output vertices are its own
//      vertices in order, else gathered into new accessors, a
//      refinement's midpoints made from their edges' ends: Midpoints),
//      COLOR_0 the lit colour, _AO the AO factor where the bake wrote it, NORMAL the
//      lit normal in the node's space only where it had none and normals
//      are asked for; a mesh placed by several nodes is written once per
//      placement, each node naming its own copy;
//   4. the materials of lit primitives unlit (KHR_materials_unlit) with
//      baseColorFactor 1: COLOR_0 holds the lit colour, the material's
//      colour included, so the viewer's COLOR_0 x baseColorFactor x texture
//      is OpenGL's lit colour x texel (GL_MODULATE; docs/textures.md); the
//      base colour texture kept (TextureMode::keep) or removed; single-sided
//      where every face is written once per side (BakedMesh::faces_per_side).
//   5. what the bake replaced taken out (prune_replaced): the accessors the
//      input's lit primitives named and nothing names any more (their old
//      COLOR_0, indices and gathered attributes), the buffer views only
//      those named or that held the Draco data the reader decoded, and the
//      bytes no buffer view covers (an EXT_meshopt_compression buffer's), so
//      that baking a baked file again writes a file of the same size.
// Everything else (scenes, nodes, cameras, skins, animations, samplers,
// textures, extensions and extras, and what the input itself left unnamed)
// is written as the input holds it.
#include <litbake/gltf.h>
#include <litbake/version.h>

#include "base/atomic_file.h"
#include "base/file_identity.h"
#include "base/memory.h"
#include "io/assets.h"
#include "io/gltf_asset.h"
#include "io/gltf_encode.h"
#include "io/write_shared.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace litbake::detail {
namespace {

using json = nlohmann::json;

struct Failure {
  std::string message;
};

[[noreturn]] void fail(std::string message) { throw Failure{std::move(message)}; }

// The output being built: its document and its one buffer.
struct Output {
  json doc;
  std::vector<unsigned char> bin;
  const GltfAsset& asset;
  const BakedMesh& mesh;
  const WriteOptions& options;
  int default_material = -1;  // the unlit material added for primitives without one
  std::set<std::size_t> lit_materials;  // the materials of lit primitives
};

void align4(std::vector<unsigned char>& bin) {
  while (bin.size() % 4) bin.push_back(0);
}

// A new buffer view over `bytes` appended to the buffer; its index.
std::size_t add_view(Output& out, const void* bytes, std::size_t n, int target) {
  align4(out.bin);
  json view = {{"buffer", 0}, {"byteOffset", out.bin.size()}, {"byteLength", n}};
  if (target) view["target"] = target;
  const auto* c = static_cast<const unsigned char*>(bytes);
  out.bin.insert(out.bin.end(), c, c + n);
  out.doc["bufferViews"].push_back(view);
  return out.doc["bufferViews"].size() - 1;
}

std::size_t add_accessor(Output& out, json accessor) {
  out.doc["accessors"].push_back(std::move(accessor));
  return out.doc["accessors"].size() - 1;
}

// ---- 1. buffers ----

// The buffer's room, reserved once: the input's buffers and, at most in
// common cases, what the baked attributes add (a few float attributes per
// vertex and the indices), so that the appends do not copy it as it grows.
std::size_t room_estimate(const Output& out) {
  std::size_t bytes = 64 * out.mesh.vertex_count() + 12 * out.mesh.triangle_count() + 4096;
  for (const std::vector<unsigned char>& b : out.asset.buffers) bytes += b.size() + 3;
  return bytes;
}

void merge_buffers(Output& out) {
  reserve_huge_estimate(out.bin, room_estimate(out));
  std::vector<std::size_t> base;
  for (const std::vector<unsigned char>& b : out.asset.buffers) {
    align4(out.bin);
    base.push_back(out.bin.size());
    out.bin.insert(out.bin.end(), b.begin(), b.end());
  }
  if (!out.doc.contains("bufferViews")) out.doc["bufferViews"] = json::array();
  for (json& v : out.doc["bufferViews"]) {
    const std::size_t b = v["buffer"].get<std::size_t>();
    v["buffer"] = 0;
    v["byteOffset"] = base[b] + v.value("byteOffset", std::size_t(0));
  }
  if (!out.doc.contains("accessors")) out.doc["accessors"] = json::array();
}

// ---- 2. images ----

// RFC 3986: a relative reference to the file `name` (unreserved characters
// as they are, every other byte percent-encoded).
std::string uri_of(const std::string& name) {
  std::string r;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      r += char(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      r += hex;
    }
  }
  return r;
}

// Copies image `i` beside the .gltf at `path` (copied_images lists the
// copies for written_files); its new URI.
std::string copy_image(const Output& out, const std::string& path, std::size_t i) {
  namespace fs = std::filesystem;
  const GltfImage& image = out.asset.images[i];
  const std::string target = image_copy_path(path, image.file);
  const fs::path target_path(target);
  for (const std::string& read : out.asset.read_files)
    if (detail::same_file(target, read))  // base/file_identity.h
      fail("images[" + std::to_string(i) + "]: its copy '" + target + "' would replace a file the bake reads");
  const std::vector<std::uint8_t>& bytes = *image.bytes;
  if (Status s = write_atomically(target, [&](std::FILE* f) {
        return std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
      });
      !s)
    fail("images[" + std::to_string(i) + "]: cannot write its copy '" + target + "': " + s.message);
  return uri_of(target_path.filename().string());
}

// Whether a .gltf output copies the image beside it: an image read from a
// file of its own (place_images; copied_images lists the copies).
bool copied_beside(const GltfImage& image) { return !image.file.empty() && image.bytes; }

void place_images(Output& out, const std::string& path, bool binary) {
  if (!out.doc.contains("images")) return;
  json& images = out.doc["images"];
  for (std::size_t i = 0; i < images.size() && i < out.asset.images.size(); ++i) {
    const GltfImage& image = out.asset.images[i];
    if (!binary) {  // a data URI or buffer-view image stays as it is
      if (copied_beside(image)) images[i]["uri"] = copy_image(out, path, i);
      continue;
    }
    // A .glb holds its images in its buffer, a data URI's too (the Khronos
    // validator warns of a data URI in a GLB, DATA_URI_GLB); a buffer-view
    // image stays, an unread file stays named.
    if (!image.bytes || (image.file.empty() && !images[i].contains("uri"))) continue;
    const std::string mime = !image.mime.empty() ? image.mime : image_mime(image.bytes->data(), image.bytes->size());
    if (mime.empty()) continue;  // a buffer-view image needs a mimeType: left named by its file
    images[i].erase("uri");
    images[i]["bufferView"] = add_view(out, image.bytes->data(), image.bytes->size(), 0);
    images[i]["mimeType"] = mime;
  }
}

// ---- 3. primitives ----

int component_bytes(int c) { return c == 5120 || c == 5121 ? 1 : c == 5122 || c == 5123 ? 2 : 4; }

int type_components(const std::string& t) {
  if (t == "SCALAR") return 1;
  if (t == "VEC2") return 2;
  if (t == "VEC3") return 3;
  if (t == "VEC4" || t == "MAT2") return 4;
  return t == "MAT3" ? 9 : 16;
}

// The bytes of `n` elements of `size` bytes, `stride` apart, at `offset` in
// buffer view `view` of the input (offsets and lengths as the input has
// them; the reader checked that every view lies in its buffer).
const unsigned char* view_bytes(const Output& out, std::size_t view, std::uint64_t offset, std::uint64_t stride,
                                std::uint64_t n, std::uint64_t size, const std::string& where) {
  const json& v = out.asset.document["bufferViews"][view];
  const std::uint64_t length = v["byteLength"].get<std::uint64_t>();
  if (size > length || offset > length - size || (n > 1 && (n - 1) > (length - size - offset) / stride))
    fail(where + ": its elements do not fit bufferViews[" + std::to_string(view) + "]");
  const std::vector<unsigned char>& buffer = out.asset.buffers[v["buffer"].get<std::size_t>()];
  return buffer.data() + v.value("byteOffset", std::uint64_t(0)) + offset;
}

std::uint32_t read_index(const unsigned char* p, int c) {
  if (c == 5121) return *p;
  if (c == 5123) {
    std::uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Accessor `index`'s elements, tightly packed, sparse values substituted
// (glTF 2.0 spec, "Sparse Accessors"; zeros without a buffer view).
std::vector<unsigned char> dense_elements(const Output& out, std::size_t index, std::size_t& element) {
  const json& a = out.asset.document["accessors"][index];
  const std::string where = "accessors[" + std::to_string(index) + "]";
  const int c = a["componentType"].get<int>();
  element = std::size_t(component_bytes(c) * type_components(a["type"].get<std::string>()));
  const std::size_t count = a["count"].get<std::size_t>();
  std::vector<unsigned char> dense(count * element, 0);
  if (const auto bv = a.find("bufferView"); bv != a.end()) {
    const json& v = out.asset.document["bufferViews"][bv->get<std::size_t>()];
    const std::size_t stride = v.value("byteStride", element);
    const unsigned char* p = view_bytes(out, bv->get<std::size_t>(), a.value("byteOffset", std::uint64_t(0)), stride,
                                        count, element, where);
    for (std::size_t i = 0; i < count; ++i) std::memcpy(&dense[i * element], p + i * stride, element);
  }
  if (const auto sp = a.find("sparse"); sp != a.end()) {
    const std::size_t n = (*sp)["count"].get<std::size_t>();
    const json& si = (*sp)["indices"];
    const json& sv = (*sp)["values"];
    const int ic = si["componentType"].get<int>();
    const unsigned char* ip = view_bytes(out, si["bufferView"].get<std::size_t>(), si.value("byteOffset", 0u),
                                         std::size_t(component_bytes(ic)), n, std::size_t(component_bytes(ic)), where);
    const unsigned char* vp =
        view_bytes(out, sv["bufferView"].get<std::size_t>(), sv.value("byteOffset", 0u), element, n, element, where);
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint32_t e = read_index(ip + j * std::size_t(component_bytes(ic)), ic);
      if (e >= count) fail(where + ".sparse.indices: index " + std::to_string(e) + " is not below its count");
      std::memcpy(&dense[e * element], vp + j * element, element);
    }
  }
  return dense;
}

double component_value(const unsigned char* p, int c) {
  switch (c) {
    case 5120: return double(static_cast<std::int8_t>(*p));
    case 5121: return double(*p);
    case 5122: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case 5123: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 5125: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    default: { float v; std::memcpy(&v, p, 4); return v; }
  }
}

// min and max per component of packed elements (glTF 2.0 spec, "Accessors":
// the values as stored, whatever `normalized` says).
void set_bounds(json& accessor, const std::vector<unsigned char>& bytes, std::size_t element) {
  const int c = accessor["componentType"].get<int>();
  const std::size_t size = std::size_t(component_bytes(c)), comps = element / size;
  std::vector<double> lo(comps, HUGE_VAL), hi(comps, -HUGE_VAL);
  for (std::size_t e = 0; e * element < bytes.size(); ++e)
    for (std::size_t k = 0; k < comps; ++k) {
      const double v = component_value(&bytes[e * element + k * size], c);
      lo[k] = std::min(lo[k], v);
      hi[k] = std::max(hi[k], v);
    }
  json jlo = json::array(), jhi = json::array();
  for (std::size_t k = 0; k < comps; ++k) {
    if (c == 5126) {
      jlo.push_back(lo[k]);
      jhi.push_back(hi[k]);
    } else {
      jlo.push_back(std::int64_t(lo[k]));
      jhi.push_back(std::int64_t(hi[k]));
    }
  }
  accessor["min"] = jlo;
  accessor["max"] = jhi;
}

// Whether mesh vertex `source` is one of the primitive's vertices, or a
// refinement's midpoint of its vertices (GltfAsset::root_vertex).
bool in_primitive(const GltfAsset& asset, const GltfLitPrimitive& lp, std::uint32_t source) {
  const std::uint32_t root = asset.root_vertex(source);
  return root >= lp.first_vertex && root - lp.first_vertex < lp.vertices;
}

// The output vertices of one lit primitive: the triangles over them (in the
// node's space, so a mirroring node's second and third corners swapped back),
// and the primitive vertex each one is.
struct PrimitiveVertices {
  std::vector<std::uint32_t> vertices;   // output vertices, in first use
  // Per local vertex: its element of the primitive's POSITION, or, from
  // `count` on, count + i for a refinement's midpoint i
  // (GltfAsset::midpoint_ends).
  std::vector<std::uint32_t> sources;
  std::vector<std::uint32_t> triangles;  // 3 per triangle, local indices
  std::uint32_t first_vertex = 0, count = 0;  // the primitive's (GltfLitPrimitive)
  bool identity = false;                 // local vertex i is the primitive's vertex i, every one of them
                                         // (number_as_the_primitive)
};

// How an attribute's value at a midpoint is made from its edge's ends.
enum class Blend { mean, unit_vector, tangent };

// Refinement midpoints' elements of one accessor (dense, its elements
// packed): the mean of the edge's ends, per component, in the value the
// component stands for (a normalized integer's [0, 1] or [-1, 1], glTF 2.0
// spec, "Animations"' table of normalization), rounded back to the type;
// NORMAL renormalized; TANGENT's xyz renormalized and its w (the
// handedness) the first end's. An end is a primitive vertex or an earlier
// midpoint.
class Midpoints {
 public:
  Midpoints(const GltfAsset& asset, const PrimitiveVertices& pv, const json& accessor,
            const std::vector<unsigned char>& dense, std::size_t element, Blend blend)
      : asset_(asset), pv_(pv), dense_(dense), element_(element), blend_(blend),
        c_(accessor["componentType"].get<int>()), normalized_(accessor.value("normalized", false)),
        comps_(element / std::size_t(component_bytes(c_))) {}

  // The element of midpoint i (a source past pv.count), written to `to`.
  void element(std::uint32_t i, unsigned char* to) {
    const std::vector<double>& v = value(asset_.input_vertices + i);
    const std::size_t size = std::size_t(component_bytes(c_));
    for (std::size_t k = 0; k < comps_; ++k) encode(v[k], to + k * size);
  }

 private:
  const std::vector<double>& value(std::uint32_t vertex) {
    if (auto it = memo_.find(vertex); it != memo_.end()) return it->second;
    std::vector<double> v(comps_, 0.0);
    if (vertex < asset_.input_vertices) {
      const std::size_t e = std::size_t(vertex - pv_.first_vertex);
      if (vertex < pv_.first_vertex || (e + 1) * element_ > dense_.size())
        fail("internal: a midpoint's end is not an element of its primitive's accessors");
      const unsigned char* p = &dense_[e * element_];
      for (std::size_t k = 0; k < comps_; ++k) v[k] = decode(p + k * std::size_t(component_bytes(c_)));
    } else {
      const std::size_t i = vertex - asset_.input_vertices;
      const std::vector<double> a = value(asset_.midpoint_ends[2 * i]);
      const std::vector<double>& b = value(asset_.midpoint_ends[2 * i + 1]);
      for (std::size_t k = 0; k < comps_; ++k) v[k] = 0.5 * a[k] + 0.5 * b[k];
      if (blend_ != Blend::mean && comps_ >= 3) {
        const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        if (len > 0.0 && std::isfinite(len))
          for (int k = 0; k < 3; ++k) v[std::size_t(k)] /= len;
        if (blend_ == Blend::tangent && comps_ == 4) v[3] = a[3];
      }
    }
    return memo_.emplace(vertex, std::move(v)).first->second;
  }

  double decode(const unsigned char* p) const {
    const double raw = component_value(p, c_);
    if (!normalized_) return raw;
    switch (c_) {
      case 5120: return std::max(raw / 127.0, -1.0);
      case 5121: return raw / 255.0;
      case 5122: return std::max(raw / 32767.0, -1.0);
      case 5123: return raw / 65535.0;
      default: return raw;
    }
  }

  void encode(double v, unsigned char* to) const {
    if (c_ == 5126) {
      const float f = float(v);
      std::memcpy(to, &f, 4);
      return;
    }
    const double scale = !normalized_ ? 1.0 : c_ == 5120 ? 127.0 : c_ == 5121 ? 255.0 : c_ == 5122 ? 32767.0 : 65535.0;
    const double lo = c_ == 5120 ? -128.0 : c_ == 5122 ? -32768.0 : 0.0;
    const double hi = c_ == 5120 ? 127.0 : c_ == 5121 ? 255.0 : c_ == 5122 ? 32767.0 : c_ == 5123 ? 65535.0 : 4294967295.0;
    const double r = std::clamp(std::round(v * scale), lo, hi);
    switch (c_) {
      case 5120: { const std::int8_t x = std::int8_t(r); std::memcpy(to, &x, 1); break; }
      case 5121: { const std::uint8_t x = std::uint8_t(r); std::memcpy(to, &x, 1); break; }
      case 5122: { const std::int16_t x = std::int16_t(r); std::memcpy(to, &x, 2); break; }
      case 5123: { const std::uint16_t x = std::uint16_t(r); std::memcpy(to, &x, 2); break; }
      default: { const std::uint32_t x = std::uint32_t(r); std::memcpy(to, &x, 4); break; }
    }
  }

  const GltfAsset& asset_;
  const PrimitiveVertices& pv_;
  const std::vector<unsigned char>& dense_;
  std::size_t element_;
  Blend blend_;
  int c_;
  bool normalized_;
  std::size_t comps_;
  std::map<std::uint32_t, std::vector<double>> memo_;
};

// Accessor `index`'s elements at the primitive's local vertices (pv.sources:
// its elements, and a refinement's midpoints, Midpoints) as a new accessor:
// the same type, component type, normalization and name, min and max
// recomputed where it had them.
std::size_t gather(Output& out, std::size_t index, const PrimitiveVertices& pv, Blend blend) {
  std::size_t element = 0;
  const std::vector<unsigned char> dense = dense_elements(out, index, element);
  const std::vector<std::uint32_t>& sources = pv.sources;
  std::vector<unsigned char> bytes(sources.size() * element);
  std::optional<Midpoints> midpoints;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    if (sources[i] < pv.count) {
      if (std::size_t(sources[i] + 1) * element > dense.size())
        fail("internal: accessors[" + std::to_string(index) + "] has fewer elements than its primitive's POSITION");
      std::memcpy(&bytes[i * element], &dense[sources[i] * element], element);
      continue;
    }
    if (!midpoints) midpoints.emplace(out.asset, pv, out.asset.document["accessors"][index], dense, element, blend);
    midpoints->element(sources[i] - pv.count, &bytes[i * element]);
  }
  const json& a = out.asset.document["accessors"][index];
  json g = {{"componentType", a["componentType"]}, {"type", a["type"]}, {"count", sources.size()}};
  for (const char* key : {"normalized", "name"})
    if (a.contains(key)) g[key] = a[key];
  g["bufferView"] = add_view(out, bytes.data(), bytes.size(), 34962);
  if (a.contains("min") || a.contains("max")) set_bounds(g, bytes, element);
  return add_accessor(out, std::move(g));
}

// Where the output vertices are the primitive's, each once (no vertex split
// or left out), numbers them as the primitive does, so that its attributes'
// accessors serve as they are and its vertex order is kept (identity); else
// they stay numbered by first use.
void number_as_the_primitive(PrimitiveVertices& pv, std::size_t primitive_vertices) {
  const std::size_t n = pv.sources.size();
  if (n != primitive_vertices) return;
  std::vector<std::uint32_t> vertices(n, ~0u);
  for (std::size_t i = 0; i < n; ++i) {
    if (pv.sources[i] >= n) return;  // a refinement's midpoint
    if (vertices[pv.sources[i]] != ~0u) return;  // two output vertices of one primitive vertex
    vertices[pv.sources[i]] = pv.vertices[i];
  }
  for (std::uint32_t& c : pv.triangles) c = pv.sources[c];
  pv.vertices = std::move(vertices);
  for (std::size_t i = 0; i < n; ++i) pv.sources[i] = std::uint32_t(i);
  pv.identity = true;
}

PrimitiveVertices primitive_vertices(const GltfAsset& asset, const BakedMesh& mesh, const GltfPlacement& pl,
                                     const GltfLitPrimitive& lp, std::vector<std::uint32_t>& local) {
  PrimitiveVertices pv;
  pv.first_vertex = lp.first_vertex;
  pv.count = lp.vertices;
  const std::uint32_t midpoints = asset.midpoint_ends.empty() ? ~0u : asset.input_vertices;
  const std::size_t per_side = mesh.faces_per_side ? mesh.triangle_count() / 2 : mesh.triangle_count();
  auto take = [&](std::size_t t) {
    std::uint32_t c[3];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = mesh.triangles[3 * t + std::size_t(k)];
      if (local[v] == ~0u) {
        const std::uint32_t source = mesh.source.empty() ? v : mesh.source[v];
        if (!in_primitive(asset, lp, source)) fail("internal: an output vertex of a primitive is not one of its vertices");
        local[v] = std::uint32_t(pv.vertices.size());
        pv.vertices.push_back(v);
        pv.sources.push_back(source < midpoints ? source - lp.first_vertex : lp.vertices + (source - midpoints));
      }
      c[k] = local[v];
    }
    if (pl.mirror) std::swap(c[1], c[2]);
    pv.triangles.insert(pv.triangles.end(), c, c + 3);
  };
  for (std::size_t t = lp.first_triangle; t < lp.first_triangle + lp.triangles && t < per_side; ++t) take(t);
  if (mesh.faces_per_side)
    for (std::size_t t = lp.first_triangle; t < lp.first_triangle + lp.triangles; ++t) take(t + per_side);
  for (std::uint32_t v : pv.vertices) local[v] = ~0u;
  number_as_the_primitive(pv, lp.vertices);
  return pv;
}

std::size_t add_indices(Output& out, const std::vector<std::uint32_t>& triangles, std::size_t vertices) {
  json a = {{"type", "SCALAR"}, {"count", triangles.size()}};
  if (vertices < 0xFFFF) {
    std::vector<std::uint16_t> i16(triangles.begin(), triangles.end());
    a["componentType"] = kGltfUnsignedShort;
    a["bufferView"] = add_view(out, i16.data(), 2 * i16.size(), 34963);
  } else {
    a["componentType"] = kGltfUnsignedInt;
    a["bufferView"] = add_view(out, triangles.data(), 4 * triangles.size(), 34963);
  }
  return add_accessor(out, std::move(a));
}

std::size_t add_colors(Output& out, const PrimitiveVertices& pv) {
  const EncodedColors c =
      encode_colors(out.mesh, pv.vertices.size(), [&](std::size_t i) { return pv.vertices[i]; }, out.options.colors);
  json a = {{"componentType", c.component}, {"type", "VEC4"}, {"count", pv.vertices.size()}};
  if (c.normalized) a["normalized"] = true;
  a["bufferView"] = add_view(out, c.bytes.data(), c.bytes.size(), 34962);
  return add_accessor(out, std::move(a));
}

std::size_t add_ao(Output& out, const PrimitiveVertices& pv) {
  const EncodedAo ao = encode_ao(out.mesh, pv.vertices.size(), [&](std::size_t i) { return pv.vertices[i]; });
  json a = {{"componentType", kGltfFloat}, {"type", "SCALAR"}, {"count", pv.vertices.size()}};
  a["bufferView"] = add_view(out, ao.values.data(), 4 * ao.values.size(), 34962);
  a["min"] = {ao.lo};
  a["max"] = {ao.hi};
  return add_accessor(out, std::move(a));
}

// The lit normals in the node's space: a world normal n is M^-T n_local up
// to scale, so n_local is M^T n up to scale (M the world transform's linear
// part), renormalized; (0, 0, 1) where that is not possible.
std::size_t add_local_normals(Output& out, const GltfPlacement& pl, const PrimitiveVertices& pv) {
  std::vector<float> n(3 * pv.vertices.size());
  const glm::dmat3 mt = glm::transpose(pl.linear);
  for (std::size_t i = 0; i < pv.vertices.size(); ++i) {
    const float* w = &out.mesh.normals[3 * std::size_t(pv.vertices[i])];
    glm::dvec3 l = mt * glm::dvec3(finite_value(w[0]), finite_value(w[1]), finite_value(w[2]));
    const double len = glm::length(l);
    l = len > 0.0 && std::isfinite(len) ? l / len : glm::dvec3(0, 0, 1);
    n[3 * i] = float(l.x), n[3 * i + 1] = float(l.y), n[3 * i + 2] = float(l.z);
  }
  json a = {{"componentType", kGltfFloat}, {"type", "VEC3"}, {"count", pv.vertices.size()}};
  a["bufferView"] = add_view(out, n.data(), 4 * n.size(), 34962);
  return add_accessor(out, std::move(a));
}

// Attributes kept: the same accessors for the identity, else gathered;
// COLOR_0 is the bake's. A morph target's attributes are displacements,
// whose mean is the midpoint's (`targets`); a vertex's NORMAL and TANGENT
// are renormalized there.
json kept_attributes(Output& out, const json& attributes, const PrimitiveVertices& pv, bool targets) {
  json kept = json::object();
  for (const auto& [name, accessor] : attributes.items()) {
    if (name == "COLOR_0") continue;
    const Blend blend = targets ? Blend::mean : name == "NORMAL" ? Blend::unit_vector : name == "TANGENT" ? Blend::tangent
                                                                                                          : Blend::mean;
    kept[name] = pv.identity ? accessor : json(gather(out, accessor.get<std::size_t>(), pv, blend));
  }
  return kept;
}

void write_primitive(Output& out, const GltfPlacement& pl, const GltfLitPrimitive& lp, json& prim,
                     std::vector<std::uint32_t>& local) {
  const PrimitiveVertices pv = primitive_vertices(out.asset, out.mesh, pl, lp, local);
  json attributes = kept_attributes(out, prim["attributes"], pv, false);
  attributes["COLOR_0"] = add_colors(out, pv);
  if (!out.mesh.ao.empty()) attributes["_AO"] = add_ao(out, pv);
  if (!attributes.contains("NORMAL") && out.options.normals && !out.mesh.normals.empty())
    attributes["NORMAL"] = add_local_normals(out, pl, pv);
  prim["attributes"] = std::move(attributes);
  if (prim.contains("targets"))
    for (json& target : prim["targets"]) target = kept_attributes(out, target, pv, true);
  prim["indices"] = add_indices(out, pv.triangles, pv.vertices.size());
  prim.erase("mode");  // TRIANGLES
  if (prim.contains("extensions")) {
    json kept = json::object();
    if (prim["extensions"].contains("KHR_materials_variants"))
      kept["KHR_materials_variants"] = prim["extensions"]["KHR_materials_variants"];
    if (kept.empty()) prim.erase("extensions");
    else prim["extensions"] = kept;
  }
  if (!prim.contains("material")) {
    if (out.default_material < 0) {
      out.doc["materials"].push_back({{"name", "litbake_baked_unlit"}});
      out.default_material = int(out.doc["materials"].size() - 1);
    }
    prim["material"] = out.default_material;
  }
  out.lit_materials.insert(prim["material"].get<std::size_t>());
}

// Every placement's lit primitives; a mesh's second and later placements
// write a copy of the input's mesh, which their node then names.
void write_placements(Output& out) {
  if (!out.doc.contains("materials")) out.doc["materials"] = json::array();
  std::vector<char> written(out.doc["meshes"].size(), 0);
  std::vector<std::uint32_t> local(out.mesh.vertex_count(), ~0u);
  for (const GltfPlacement& pl : out.asset.placements) {
    std::size_t mesh = pl.mesh;
    if (written[mesh]) {
      out.doc["meshes"].push_back(out.asset.document["meshes"][pl.mesh]);
      mesh = out.doc["meshes"].size() - 1;
      out.doc["nodes"][pl.node]["mesh"] = mesh;
    }
    written[pl.mesh] = 1;
    for (const GltfLitPrimitive& lp : pl.primitives)
      write_primitive(out, pl, lp, out.doc["meshes"][mesh]["primitives"][lp.primitive], local);
  }
}

// ---- 4. materials ----

void add_used_extension(json& doc, const char* name) {
  json& used = doc["extensionsUsed"];
  if (std::find(used.begin(), used.end(), json(name)) == used.end()) used.push_back(name);
}

// Drops `name` from extensionsUsed and extensionsRequired where no material uses it any more.
void drop_unused_extension(json& doc, const char* name) {
  for (const json& m : doc["materials"])
    if (m.contains("extensions") && m["extensions"].contains(name)) return;
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!doc.contains(key)) continue;
    json& list = doc[key];
    list.erase(std::remove(list.begin(), list.end(), json(name)), list.end());
    if (list.empty()) doc.erase(key);
  }
}

// A lit material: unlit, white factors (the lit colour in COLOR_0 holds the
// material's colours and emission), the base colour texture kept or not.
void unlit_material(json& mat, TextureMode texture, bool double_sided) {
  json& ext = mat["extensions"];
  if (!ext.is_object()) ext = json::object();
  json base_texture;
  if (mat.contains("pbrMetallicRoughness") && mat["pbrMetallicRoughness"].contains("baseColorTexture"))
    base_texture = mat["pbrMetallicRoughness"]["baseColorTexture"];
  if (ext.contains("KHR_materials_pbrSpecularGlossiness")) {
    const json& sg = ext["KHR_materials_pbrSpecularGlossiness"];
    base_texture = sg.contains("diffuseTexture") ? sg["diffuseTexture"] : json();
    ext.erase("KHR_materials_pbrSpecularGlossiness");
  }
  ext.erase("KHR_materials_emissive_strength");
  ext["KHR_materials_unlit"] = json::object();
  json& pbr = mat["pbrMetallicRoughness"];
  pbr["baseColorFactor"] = {1.0, 1.0, 1.0, 1.0};
  if (texture == TextureMode::keep && !base_texture.is_null()) pbr["baseColorTexture"] = base_texture;
  else pbr.erase("baseColorTexture");
  mat.erase("emissiveFactor");
  mat["doubleSided"] = double_sided;
}

void write_materials(Output& out) {
  const std::set<std::size_t>& lit = out.lit_materials;
  for (std::size_t m : lit) unlit_material(out.doc["materials"][m], out.options.texture, !out.mesh.faces_per_side);
  if (!lit.empty()) add_used_extension(out.doc, "KHR_materials_unlit");
  drop_unused_extension(out.doc, "KHR_materials_pbrSpecularGlossiness");
  drop_unused_extension(out.doc, "KHR_materials_emissive_strength");
}

// ---- 5. what the bake replaced ----

// Extensions whose objects name no accessor or buffer view, or name them
// only where accessor_refs and view_refs look: a document that uses another
// (extensionsUsed) is written with nothing taken out, as its objects may name
// accessors or views where litbake does not know to look.
bool names_indices_known(const std::string& e) {
  const auto starts = [&](const char* prefix) { return e.rfind(prefix, 0) == 0; };
  return starts("KHR_materials_") || starts("KHR_texture_") || starts("EXT_texture_") ||
         e == "KHR_lights_punctual" || e == "KHR_mesh_quantization" || e == "KHR_draco_mesh_compression" ||
         e == "EXT_mesh_gpu_instancing" || e == "KHR_xmp_json_ld" || e == "KHR_animation_pointer";
}

// Calls f on every value of `doc` that names an accessor (glTF 2.0 spec:
// a primitive's attributes, indices and morph targets, a skin's
// inverseBindMatrices, an animation sampler's input and output;
// EXT_mesh_gpu_instancing's attributes). `Json` is json or const json.
template <class Json, class F>
void accessor_refs(Json& doc, F&& f) {
  const auto each_value = [&](auto& object) {
    if (object.is_object())
      for (auto& [name, value] : object.items()) f(value);
  };
  const auto key = [&](auto& object, const char* name) {
    if (object.is_object() && object.contains(name)) f(object[name]);
  };
  if (doc.contains("meshes"))
    for (auto& mesh : doc["meshes"])
      if (mesh.contains("primitives"))
        for (auto& prim : mesh["primitives"]) {
          if (prim.contains("attributes")) each_value(prim["attributes"]);
          key(prim, "indices");
          if (prim.contains("targets"))
            for (auto& target : prim["targets"]) each_value(target);
        }
  if (doc.contains("skins"))
    for (auto& skin : doc["skins"]) key(skin, "inverseBindMatrices");
  if (doc.contains("animations"))
    for (auto& animation : doc["animations"])
      if (animation.contains("samplers"))
        for (auto& sampler : animation["samplers"]) key(sampler, "input"), key(sampler, "output");
  if (doc.contains("nodes"))
    for (auto& node : doc["nodes"])
      if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing") &&
          node["extensions"]["EXT_mesh_gpu_instancing"].contains("attributes"))
        each_value(node["extensions"]["EXT_mesh_gpu_instancing"]["attributes"]);
}

// Calls f on every value of `doc` that names a buffer view: an accessor's
// bufferView and its sparse indices' and values', an image's, a
// KHR_draco_mesh_compression primitive's.
template <class Json, class F>
void view_refs(Json& doc, F&& f) {
  const auto key = [&](auto& object, const char* name) {
    if (object.is_object() && object.contains(name)) f(object[name]);
  };
  if (doc.contains("accessors"))
    for (auto& a : doc["accessors"]) {
      key(a, "bufferView");
      if (a.contains("sparse")) {
        if (a["sparse"].contains("indices")) key(a["sparse"]["indices"], "bufferView");
        if (a["sparse"].contains("values")) key(a["sparse"]["values"], "bufferView");
      }
    }
  if (doc.contains("images"))
    for (auto& image : doc["images"]) key(image, "bufferView");
  if (doc.contains("meshes"))
    for (auto& mesh : doc["meshes"])
      if (mesh.contains("primitives"))
        for (auto& prim : mesh["primitives"])
          if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression"))
            key(prim["extensions"]["KHR_draco_mesh_compression"], "bufferView");
}

// The object a reference names, or `count` for none of the `count` (the
// reader checked every reference; one the writer made may be a signed json
// number).
std::size_t referenced(const json& v, std::size_t count) {
  if (!v.is_number_integer() || v.get<std::int64_t>() < 0) return count;
  return std::min(std::size_t(v.get<std::int64_t>()), count);
}

// Which of `count` objects the references name.
template <class Refs>
std::vector<char> named(std::size_t count, Refs&& refs) {
  std::vector<char> used(count + 1, 0);
  refs([&](const json& v) { used[referenced(v, count)] = 1; });
  used.pop_back();
  return used;
}

// Takes out of `array` the objects `drop` marks and renumbers the
// references (`refs` over the output document) to the ones kept.
template <class Refs>
void take_out(json& array, const std::vector<char>& drop, Refs&& refs) {
  std::vector<std::size_t> index(drop.size());
  json kept = json::array();
  for (std::size_t i = 0; i < drop.size(); ++i) {
    index[i] = kept.size();
    if (!drop[i]) kept.push_back(std::move(array[i]));
  }
  array = std::move(kept);
  refs([&](json& v) {
    if (const std::size_t i = referenced(v, index.size()); i < index.size()) v = index[i];
  });
}

// The buffer's bytes that no buffer view covers taken out, the views moved
// down onto what is left, each keeping its offset modulo 4 (an accessor's
// offset is a multiple of its component size, at most 4).
void take_out_uncovered_bytes(Output& out) {
  json& views = out.doc["bufferViews"];
  struct Range {
    std::size_t begin, end, view;
  };
  std::vector<Range> ranges;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const std::size_t begin = views[i].value("byteOffset", std::size_t(0));
    ranges.push_back({begin, begin + views[i]["byteLength"].get<std::size_t>(), i});
  }
  std::sort(ranges.begin(), ranges.end(), [](const Range& a, const Range& b) { return a.begin < b.begin; });
  std::size_t cursor = 0;
  for (std::size_t i = 0; i < ranges.size();) {
    // One run of overlapping views, [begin, end), moved to `to`.
    const std::size_t begin = ranges[i].begin;
    std::size_t end = ranges[i].end, j = i + 1;
    for (; j < ranges.size() && ranges[j].begin < end; ++j) end = std::max(end, ranges[j].end);
    const std::size_t to = cursor + (begin - cursor) % 4;
    if (to != begin) std::memmove(out.bin.data() + to, out.bin.data() + begin, end - begin);
    for (std::size_t k = i; k < j; ++k) views[ranges[k].view]["byteOffset"] = to + (ranges[k].begin - begin);
    cursor = to + (end - begin);
    i = j;
  }
  out.bin.resize(cursor);
}

// Step 5 (the file's header): nothing where the document uses an extension
// names_indices_known does not list.
void prune_replaced(Output& out) {
  if (out.doc.contains("extensionsUsed"))
    for (const json& e : out.doc["extensionsUsed"])
      if (!e.is_string() || !names_indices_known(e.get<std::string>())) return;
  const json& in = out.asset.document;
  const std::size_t accessors = out.doc["accessors"].size();
  const std::vector<char> accessor_in = named(accessors, [&](auto f) { accessor_refs(in, f); });
  const std::vector<char> accessor_out = named(accessors, [&](auto f) { accessor_refs(std::as_const(out.doc), f); });
  std::vector<char> drop(accessors, 0);
  for (std::size_t i = 0; i < accessors; ++i) drop[i] = accessor_in[i] && !accessor_out[i];
  take_out(out.doc["accessors"], drop, [&](auto f) { accessor_refs(out.doc, f); });

  const std::size_t views = out.doc["bufferViews"].size();
  std::vector<char> view_in = named(views, [&](auto f) { view_refs(in, f); });
  for (std::size_t v : out.asset.decoded_views)
    if (v < views) view_in[v] = 1;
  const std::vector<char> view_out = named(views, [&](auto f) { view_refs(std::as_const(out.doc), f); });
  drop.assign(views, 0);
  for (std::size_t i = 0; i < views; ++i) drop[i] = view_in[i] && !view_out[i];
  take_out(out.doc["bufferViews"], drop, [&](auto f) { view_refs(out.doc, f); });
  take_out_uncovered_bytes(out);
}

// ---- the file ----

std::string base64(const std::vector<unsigned char>& b) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  s.reserve((b.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < b.size(); i += 3) {
    const std::uint32_t n = std::uint32_t(b[i]) << 16 | (i + 1 < b.size() ? std::uint32_t(b[i + 1]) << 8 : 0) |
                            (i + 2 < b.size() ? b[i + 2] : 0);
    s += k[n >> 18 & 63];
    s += k[n >> 12 & 63];
    s += i + 1 < b.size() ? k[n >> 6 & 63] : '=';
    s += i + 2 < b.size() ? k[n & 63] : '=';
  }
  return s;
}

// The file's JSON: the document with the generator and its one buffer
// (`out.bin`, 4-byte aligned; embedded as a data URI in a .gltf, the BIN
// chunk of a .glb, write_glb).
std::string file_json(Output& out, bool binary) {
  json& doc = out.doc;
  doc["asset"]["generator"] = "litbake " LITBAKE_VERSION_STRING;
  align4(out.bin);
  json buffer = {{"byteLength", out.bin.size()}};
  if (!binary) buffer["uri"] = "data:application/octet-stream;base64," + base64(out.bin);
  doc["buffers"] = json::array({buffer});
  std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
  if (binary && !glb_fits(text.size(), out.bin.size())) fail("the GLB would be 4 GiB or larger");
  return text;
}

}  // namespace

std::string image_copy_path(const std::string& output, const std::string& image_file) {
  namespace fs = std::filesystem;
  return (fs::path(output).parent_path() /
          (fs::path(output).stem().string() + "_" + fs::path(image_file).filename().string()))
      .string();
}

void copied_images(const std::string& output, const BakedMesh* mesh, std::vector<std::string>& files) {
  const GltfAsset* a = mesh ? fits_gltf_asset(*mesh) : nullptr;
  if (!a || !a->document.contains("images")) return;
  for (std::size_t i = 0; i < a->images.size() && i < a->document["images"].size(); ++i)
    if (copied_beside(a->images[i])) files.push_back(image_copy_path(output, a->images[i].file));
}

// Each lit primitive's triangles are its pieces' (the refined triangles of
// its input triangles, which follow in order); a midpoint belongs to the
// primitive of its edge's ends, and its attributes are made from theirs when
// the asset is written (Midpoints). A primitive's JOINTS_n and WEIGHTS_n
// (skinning, which has no midpoint: the mean of two skinned points is not a
// skinned point of any weights) or an attribute of integers that are not
// normalized (KHR_mesh_quantization's positions) have no mean to give: such
// an asset does not follow.
std::shared_ptr<const SourceAsset> refined_gltf_asset(const SourceAsset& asset, const Refinement& r) {
  const auto* a = dynamic_cast<const GltfAsset*>(&asset);
  const std::size_t n = a ? a->vertex_count : 0, added = r.midpoint_ends.size() / 2;
  if (!a || !a->midpoint_ends.empty() || r.mesh.vertex_count() != n + added ||
      r.input_triangle.size() != r.mesh.triangle_count() || n > std::numeric_limits<std::uint32_t>::max())
    return nullptr;
  const json& doc = a->document;
  std::vector<std::uint32_t> range(n, ~0u);  // per input vertex: its primitives' first vertex
  for (const GltfPlacement& pl : a->placements)
    for (const GltfLitPrimitive& lp : pl.primitives) {
      for (std::uint32_t v = lp.first_vertex; v < lp.first_vertex + lp.vertices && v < n; ++v) range[v] = lp.first_vertex;
      const json& prim = doc["meshes"][pl.mesh]["primitives"][lp.primitive];
      std::vector<const json*> sets = {&prim["attributes"]};
      if (prim.contains("targets"))
        for (const json& t : prim["targets"]) sets.push_back(&t);
      for (const json* set : sets)
        for (const auto& [name, accessor] : set->items()) {
          if (name.rfind("JOINTS_", 0) == 0 || name.rfind("WEIGHTS_", 0) == 0) return nullptr;
          const json& acc = doc["accessors"][accessor.get<std::size_t>()];
          if (acc["componentType"].get<int>() != kGltfFloat && !acc.value("normalized", false)) return nullptr;
        }
    }
  std::vector<std::uint32_t> midpoint_range(added);
  for (std::size_t i = 0; i < added; ++i) {
    const auto range_of = [&](std::uint32_t v) { return v < n ? range[v] : v - n < i ? midpoint_range[v - n] : ~0u; };
    const std::uint32_t ra = range_of(r.midpoint_ends[2 * i]), rb = range_of(r.midpoint_ends[2 * i + 1]);
    if (ra == ~0u || ra != rb) return nullptr;
    midpoint_range[i] = ra;
  }
  auto out = std::make_shared<GltfAsset>(*a);
  out->vertex_count = r.mesh.vertex_count();
  out->triangle_count = r.mesh.triangle_count();
  out->input_vertices = std::uint32_t(n);
  out->midpoint_ends = r.midpoint_ends;
  const auto piece = [&](std::size_t t) {
    return std::size_t(std::lower_bound(r.input_triangle.begin(), r.input_triangle.end(), t) - r.input_triangle.begin());
  };
  for (GltfPlacement& pl : out->placements)
    for (GltfLitPrimitive& lp : pl.primitives) {
      const std::size_t first = piece(lp.first_triangle), end = piece(lp.first_triangle + lp.triangles);
      lp.first_triangle = first;
      lp.triangles = end - first;
    }
  return out;
}

std::vector<PartStart> gltf_parts(const BakedMesh& mesh) {
  const GltfAsset* a = fits_gltf_asset(mesh);
  if (!a) return {};
  std::vector<PartStart> starts;
  const json& nodes = a->document["nodes"];
  for (const GltfPlacement& pl : a->placements) {
    if (pl.primitives.empty()) continue;
    const json& node = nodes[pl.node];
    const std::string name = node.contains("name") && node["name"].is_string() ? node["name"].get<std::string>() : "";
    starts.push_back({pl.primitives.front().first_triangle, name.empty() ? "node " + std::to_string(pl.node) : name});
  }
  return starts;
}

const GltfAsset* fits_gltf_asset(const BakedMesh& mesh) {
  const auto* a = dynamic_cast<const GltfAsset*>(mesh.asset.get());
  if (!a || !bakes_mesh_of(mesh, a->vertex_count, a->triangle_count)) return nullptr;
  const std::size_t per_side = mesh.faces_per_side ? mesh.triangle_count() / 2 : mesh.triangle_count();
  for (const GltfPlacement& pl : a->placements)
    for (const GltfLitPrimitive& lp : pl.primitives)
      for (std::size_t t = lp.first_triangle; t < lp.first_triangle + lp.triangles && t < per_side; ++t)
        for (std::size_t side = 0; side < (mesh.faces_per_side ? 2u : 1u); ++side)
          for (std::size_t k = 0; k < 3; ++k) {
            const std::uint32_t v = mesh.triangles[3 * (t + side * per_side) + k];
            if (v >= mesh.vertex_count() || !in_primitive(*a, lp, mesh.source.empty() ? v : mesh.source[v])) return nullptr;
          }
  return a;
}

Status write_gltf_asset(const std::string& path, const BakedMesh& mesh, const GltfAsset& asset,
                        const WriteOptions& options, bool binary) {
  std::string text;
  std::vector<unsigned char> bin;
  try {
    Output out{asset.document, {}, asset, mesh, options, -1, {}};
    merge_buffers(out);
    place_images(out, path, binary);
    write_placements(out);
    write_materials(out);
    prune_replaced(out);
    text = file_json(out, binary);
    bin = std::move(out.bin);
  } catch (const Failure& f) {
    return Status::error(f.message);
  } catch (const json::exception& e) {
    return Status::error(std::string("internal: the glTF writer met a document it did not expect (") + e.what() + ")");
  }
  return write_atomically(path, [&](std::FILE* f) {
    return binary ? write_glb(f, text, bin) : std::fwrite(text.data(), 1, text.size(), f) == text.size();
  });
}

}  // namespace litbake::detail

// io/gltf_decompress.cpp: KHR_draco_mesh_compression and
// EXT_meshopt_compression decoded for the glTF reader (gltf_decompress.h).
//
// Specifications: Khronos, KHR_draco_mesh_compression (ratified; Draco
// bitstream version 2.2) and EXT_meshopt_compression (ratified; Appendix A
// "Bitstream", Appendix B "Filters"). The decoders are Draco 1.5.5's
// (draco::Decoder) and meshoptimizer 0.18's (meshopt_decodeVertexBuffer,
// meshopt_decodeIndexBuffer, meshopt_decodeIndexSequence and the three
// meshopt_decodeFilter* functions), both linked as Debian's libraries.
//
// Both decoders read counts from the compressed data and allocate by them.
// meshoptimizer is told the count and stride, checked here against the
// extension's rules and the compressed byte count; Draco reads its own face
// and point counts, so the start of each Draco bitstream is read here
// first (draco_header) and its counts checked against the primitive's
// accessors, LoadLimits and the reader's budget before draco::Decoder runs.
#include "io/gltf_decompress.h"

#include "base/file_data.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/varint_decoding.h>
#include <draco/metadata/geometry_metadata.h>
#include <draco/metadata/metadata_decoder.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <utility>

namespace litbake::detail {
namespace {

using json = nlohmann::json;

constexpr const char* kMeshopt = "EXT_meshopt_compression";
constexpr const char* kDraco = "KHR_draco_mesh_compression";

// EXT_meshopt_compression, Appendix A: the densest stream of any mode is an
// attribute stream of all-zero deltas, whose data blocks hold 2 header bits
// per group of 16 one-byte deltas and nothing else: 64 decoded bytes per
// compressed byte (triangles take at least one code byte per 3 indices of
// at most 4 bytes, 12; indices a varint byte per index, 4). A view that
// claims more than this is refused before its memory is allocated, and so
// is a placeholder buffer longer than the whole input could decode to.
constexpr std::uint64_t kMeshoptBytesPerByte = 64;

struct Fail {
  std::string message;
};

[[noreturn]] void fail(std::string message) { throw Fail{std::move(message)}; }

std::string num(std::uint64_t x) { return std::to_string(x); }
std::string item(const std::string& array, std::size_t i) { return array + "[" + num(i) + "]"; }

// ---- JSON (the reader has checked the top-level arrays' shapes) ----

const json& array_of(const json& root, const char* key) {
  static const json empty = json::array();
  const auto it = root.find(key);
  return it == root.end() ? empty : *it;
}

const json* member(const json& o, const char* key) {
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

const json* extension(const json& o, const char* name) {
  const json* e = member(o, "extensions");
  return e && e->is_object() ? member(*e, name) : nullptr;
}

// A JSON integer in [lo, hi] (nlohmann holds integers exactly in 64 bits).
std::uint64_t whole(const json& v, const std::string& where, std::uint64_t lo, std::uint64_t hi) {
  if (!v.is_number_unsigned() || v.get<std::uint64_t>() < lo || v.get<std::uint64_t>() > hi)
    fail(where + ": " + shorten(v.dump(-1, ' ', false, json::error_handler_t::replace)) + " is not a whole number " +
         (hi == UINT64_MAX ? ">= " + num(lo) : "in [" + num(lo) + ", " + num(hi) + "]"));
  return v.get<std::uint64_t>();
}

std::uint64_t required(const json& o, const char* key, const std::string& where, std::uint64_t lo, std::uint64_t hi) {
  const json* v = member(o, key);
  if (!v) fail(where + "." + key + ": missing");
  return whole(*v, where + "." + key, lo, hi);
}

bool uses(const json& root, const char* name) {
  const json& used = array_of(root, "extensionsUsed");
  return std::any_of(used.begin(), used.end(), [&](const json& e) { return e == name; });
}

// ---- EXT_meshopt_compression: the JSON ----

using Mode = MeshoptView::Mode;
using Filter = MeshoptView::Filter;

Mode mode_named(const json* v, const std::string& where) {
  static const std::map<std::string, Mode> modes{
      {"ATTRIBUTES", Mode::attributes}, {"TRIANGLES", Mode::triangles}, {"INDICES", Mode::indices}};
  const auto it = v && v->is_string() ? modes.find(v->get<std::string>()) : modes.end();
  if (it == modes.end()) fail(where + ".mode: must be ATTRIBUTES, TRIANGLES or INDICES");
  return it->second;
}

Filter filter_named(const json* v, const std::string& where) {
  static const std::map<std::string, Filter> filters{{"NONE", Filter::none},
                                                      {"OCTAHEDRAL", Filter::octahedral},
                                                      {"QUATERNION", Filter::quaternion},
                                                      {"EXPONENTIAL", Filter::exponential}};
  if (!v) return Filter::none;
  const auto it = v->is_string() ? filters.find(v->get<std::string>()) : filters.end();
  if (it == filters.end()) fail(where + ".filter: must be NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
  return it->second;
}

// The extension spec's list "For the extension object to be valid".
void check_layout(const MeshoptView& m, const json& view, const std::string& where) {
  const std::uint64_t s = m.stride;
  const bool index_mode = m.mode != Mode::attributes;
  if (m.mode == Mode::attributes && (s % 4 != 0 || s > 256))
    fail(where + ".byteStride: " + num(s) + " (ATTRIBUTES needs a multiple of 4, at most 256)");
  if (index_mode && s != 2 && s != 4) fail(where + ".byteStride: " + num(s) + " (TRIANGLES and INDICES need 2 or 4)");
  if (m.mode == Mode::triangles && m.count % 3 != 0)
    fail(where + ".count: " + num(m.count) + " is not a multiple of 3 (TRIANGLES)");
  if (index_mode && m.filter != Filter::none) fail(where + ".filter: TRIANGLES and INDICES take no filter");
  if (m.filter == Filter::octahedral && s != 4 && s != 8)
    fail(where + ".byteStride: " + num(s) + " (OCTAHEDRAL needs 4 or 8)");
  if (m.filter == Filter::quaternion && s != 8) fail(where + ".byteStride: " + num(s) + " (QUATERNION needs 8)");
  if (const json* vs = member(view, "byteStride"); vs && vs->get<std::uint64_t>() != s)
    fail(where + ".byteStride: " + num(s) + ", the bufferView's is " + num(vs->get<std::uint64_t>()));
  // s <= 256 and count < 2^53, so the product cannot wrap.
  const std::uint64_t length = view["byteLength"].get<std::uint64_t>();
  if (m.count * s != length)
    fail(where + ": count " + num(m.count) + " * byteStride " + num(s) + " is not the bufferView's byteLength " +
         num(length));
  if (length / kMeshoptBytesPerByte > m.length)
    fail(where + ": " + num(length) + " bytes from " + num(m.length) + " compressed bytes, more than the " +
         num(kMeshoptBytesPerByte) + " per byte meshoptimizer's codecs can encode");
}

MeshoptView meshopt_view(const json& root, std::size_t i, const json& ext,
                         const std::vector<Compressed::Placeholder>& placeholders) {
  const std::string where = item("bufferViews", i) + ".extensions." + kMeshopt;
  if (!ext.is_object()) fail(where + ": must be an object");
  const json& buffers = array_of(root, "buffers");
  MeshoptView m;
  m.view = i;
  m.source = std::size_t(required(ext, "buffer", where, 0, buffers.empty() ? 0 : buffers.size() - 1));
  if (buffers.empty()) fail(where + ".buffer: the file has no buffers");
  const json* offset = member(ext, "byteOffset");
  m.offset = offset ? whole(*offset, where + ".byteOffset", 0, UINT64_MAX) : 0;
  m.length = required(ext, "byteLength", where, 1, UINT64_MAX);
  m.stride = required(ext, "byteStride", where, 1, 256);
  m.count = required(ext, "count", where, 1, std::uint64_t(1) << 53);
  m.mode = mode_named(member(ext, "mode"), where);
  m.filter = filter_named(member(ext, "filter"), where);
  // EXT_meshopt_compression, "Fallback buffers": no references to a fallback buffer from the extension.
  if (std::any_of(placeholders.begin(), placeholders.end(),
                  [&](const Compressed::Placeholder& p) { return p.buffer == m.source; }))
    fail(where + ".buffer: buffers[" + num(m.source) + "] is a fallback buffer, which holds no compressed data");
  const std::uint64_t have = buffers[m.source]["byteLength"].get<std::uint64_t>();
  if (m.length > have || m.offset > have - m.length)
    fail(where + ": byteOffset " + num(m.offset) + " + byteLength " + num(m.length) + " runs past buffers[" +
         num(m.source) + "] (" + num(have) + " bytes)");
  check_layout(m, array_of(root, "bufferViews")[i], where);
  return m;
}

// ---- KHR_draco_mesh_compression: the JSON ----

DracoPrimitive draco_primitive(const json& root, std::size_t mesh, std::size_t k, const json& ext) {
  const std::string where = item(item("meshes", mesh) + ".primitives", k);
  const std::string ew = where + ".extensions." + kDraco;
  const json& p = array_of(root, "meshes")[mesh]["primitives"][k];
  if (!ext.is_object()) fail(ew + ": must be an object");
  const std::size_t views = array_of(root, "bufferViews").size();
  if (views == 0) fail(ew + ".bufferView: the file has no bufferViews");
  DracoPrimitive d;
  d.mesh = mesh;
  d.primitive = k;
  d.view = std::size_t(required(ext, "bufferView", ew, 0, views - 1));
  // KHR_draco_mesh_compression, "Restrictions on geometry type": TRIANGLES
  // or TRIANGLE_STRIP. Draco holds triangles; a strip's decoding is not
  // specified further, so only TRIANGLES is read.
  const json* mode = member(p, "mode");
  if (mode && *mode != 4)
    fail(where + ": mode " + shorten(mode->dump()) + " with " + kDraco +
         (*mode == 5 ? " (TRIANGLE_STRIP, which litbake does not read)" : " (the extension allows only triangles)"));
  if (!member(p, "indices")) fail(where + ": a " + std::string(kDraco) + " primitive without indices");
  d.indices = std::size_t(p["indices"].get<std::uint64_t>());
  const json* attributes = member(ext, "attributes");
  if (!attributes || !attributes->is_object()) fail(ew + ".attributes: must be an object");
  for (const auto& [name, id] : attributes->items()) {
    const std::string aw = ew + ".attributes." + shorten(name);
    // "The attributes defined in the extension must be a subset of the attributes of the primitive."
    const auto accessor = p["attributes"].find(name);
    if (accessor == p["attributes"].end()) fail(aw + ": the primitive has no such attribute");
    d.attributes.push_back({name, std::uint32_t(whole(id, aw, 0, UINT32_MAX)),
                            std::size_t(accessor->get<std::uint64_t>())});
  }
  return d;
}

// ---- The stand-in tinygltf parses ----

// tinygltf 2.7.0 fails on a buffer without a uri outside a GLB's BIN chunk,
// and on a primitive's indices accessor without a bufferView. The stand-in
// gives each placeholder buffer a 4-byte data URI (decompress_gltf gives it
// its real length) and each Draco indices accessor the Draco bufferView
// (decompress_gltf points it at the decoded indices).
json stand_in_for(const json& root, const Compressed& c) {
  json s = root;
  for (const Compressed::Placeholder& p : c.placeholders) {
    s["buffers"][p.buffer]["byteLength"] = 4;
    s["buffers"][p.buffer]["uri"] = "data:application/octet-stream;base64,AAAAAA==";
  }
  for (const DracoPrimitive& d : c.draco)
    if (!s["accessors"][d.indices].contains("bufferView")) s["accessors"][d.indices]["bufferView"] = d.view;
  return s;
}

void check_all(const json& root, bool glb, Compressed& out) {
  const json& buffers = array_of(root, "buffers");
  for (std::size_t b = 0; b < buffers.size(); ++b)
    if (meshopt_placeholder(root, b, glb)) out.placeholders.push_back({b, buffers[b]["byteLength"].get<std::uint64_t>()});
  const json& views = array_of(root, "bufferViews");
  for (std::size_t i = 0; i < views.size(); ++i)
    if (const json* ext = extension(views[i], kMeshopt)) out.views.push_back(meshopt_view(root, i, *ext, out.placeholders));
  const json& meshes = array_of(root, "meshes");
  for (std::size_t m = 0; m < meshes.size(); ++m)
    for (std::size_t k = 0; k < meshes[m]["primitives"].size(); ++k)
      if (const json* ext = extension(meshes[m]["primitives"][k], kDraco))
        out.draco.push_back(draco_primitive(root, m, k, *ext));
  if (!out.placeholders.empty() || !out.draco.empty()) out.stand_in = stand_in_for(root, out);
}

// ---- Decoding EXT_meshopt_compression ----

std::string meshopt_error(int code) {
  // meshoptimizer 0.18 (vertexcodec.cpp, indexcodec.cpp): -1 a header
  // byte of another codec or version; -2 and -3 data that runs out, or
  // does not end where the stream's tail says (a stream cut short shows
  // either way).
  return code == -1 ? "is not this mode's stream (wrong header byte)" : "is malformed, cut short or too long";
}

void decode_view(const MeshoptView& m, tinygltf::Model& model) {
  const std::string where = item("bufferViews", m.view) + " (" + kMeshopt + ")";
  const tinygltf::BufferView& v = model.bufferViews[m.view];
  const std::vector<unsigned char>& src = model.buffers[m.source].data;
  const unsigned char* in = src.data() + m.offset;
  std::vector<unsigned char> out(std::size_t(m.count * m.stride));
  const std::size_t n = std::size_t(m.count), s = std::size_t(m.stride), len = std::size_t(m.length);
  const int rc = m.mode == Mode::attributes  ? meshopt_decodeVertexBuffer(out.data(), n, s, in, len)
                 : m.mode == Mode::triangles ? meshopt_decodeIndexBuffer(out.data(), n, s, in, len)
                                             : meshopt_decodeIndexSequence(out.data(), n, s, in, len);
  if (rc != 0) fail(where + ": the compressed data " + meshopt_error(rc));
  if (m.filter == Filter::octahedral) meshopt_decodeFilterOct(out.data(), n, s);
  if (m.filter == Filter::quaternion) meshopt_decodeFilterQuat(out.data(), n, s);
  if (m.filter == Filter::exponential) meshopt_decodeFilterExp(out.data(), n, s);
  // The reader's JSON checks put the view inside its buffer, whose data is
  // complete (parse_model) or a placeholder given its byteLength below.
  std::memcpy(model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset, out.data(), out.size());
}

void decode_meshopt(const Compressed& c, const DecodeBudget& budget, tinygltf::Model& model) {
  for (const Compressed::Placeholder& p : c.placeholders) {
    if (p.bytes / kMeshoptBytesPerByte > budget.input_bytes)
      fail(item("buffers", p.buffer) + ": a " + kMeshopt + " fallback buffer of " + num(p.bytes) +
           " bytes, more than the " + num(kMeshoptBytesPerByte) + " per byte of the file and its buffers (" +
           num(budget.input_bytes) + " bytes) its compressed views can decode to");
    model.buffers[p.buffer].data.assign(std::size_t(p.bytes), 0);
    model.buffers[p.buffer].uri.clear();
  }
  for (const MeshoptView& m : c.views) decode_view(m, model);
}

// ---- Decoding KHR_draco_mesh_compression ----

// What a Draco bitstream says it holds before any of it is decoded.
struct DracoCounts {
  std::uint64_t faces = 0;
  std::uint64_t points = 0;  // sequential encoding: the point count; edgebreaker: the connectivity's vertices
};

// The start of a Draco 2.2 bitstream (Draco bitstream specification,
// "Header", "Metadata", and the connectivity headers of the sequential and
// edgebreaker methods): checked, and its face and point counts read. The
// metadata is skipped with Draco's own MetadataDecoder, which allocates
// only for what the bytes hold.
DracoCounts draco_header(const unsigned char* data, std::size_t size, const std::string& where) {
  draco::DecoderBuffer b;
  b.Init(reinterpret_cast<const char*>(data), size);
  char magic[5];
  std::uint8_t major = 0, minor = 0, type = 0, method = 0;
  std::uint16_t flags = 0;
  if (!b.Decode(magic, 5) || std::memcmp(magic, "DRACO", 5) != 0) fail(where + ": not Draco data (no DRACO header)");
  if (!b.Decode(&major) || !b.Decode(&minor) || !b.Decode(&type) || !b.Decode(&method) || !b.Decode(&flags))
    fail(where + ": the Draco header is cut short");
  if (major != 2 || minor != 2)
    fail(where + ": Draco bitstream version " + num(major) + "." + num(minor) + " (" + kDraco + " uses 2.2)");
  if (type != draco::TRIANGULAR_MESH) fail(where + ": the Draco data is a point cloud, not a triangle mesh");
  b.set_bitstream_version(DRACO_BITSTREAM_VERSION(2, 2));
  if (flags & METADATA_FLAG_MASK) {
    draco::GeometryMetadata metadata;
    if (!draco::MetadataDecoder().DecodeGeometryMetadata(&b, &metadata)) fail(where + ": malformed Draco metadata");
  }
  std::uint32_t faces = 0, points = 0;
  std::uint8_t traversal = 0;
  bool ok = false;
  if (method == draco::MESH_SEQUENTIAL_ENCODING)
    ok = draco::DecodeVarint(&faces, &b) && draco::DecodeVarint(&points, &b);
  else if (method == draco::MESH_EDGEBREAKER_ENCODING)
    ok = b.Decode(&traversal) && draco::DecodeVarint(&points, &b) && draco::DecodeVarint(&faces, &b);
  else
    fail(where + ": Draco encoder method " + num(method) + " (0 sequential or 1 edgebreaker)");
  if (!ok) fail(where + ": the Draco connectivity header is cut short");
  return {faces, points};
}

int components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;  // matrices: not a vertex attribute Draco holds
  }
}

struct ComponentType {
  int gltf;
  draco::DataType draco;
  std::size_t size;
  const char* name;
};

const ComponentType* component_type(int gltf) {
  static const ComponentType types[] = {
      {TINYGLTF_COMPONENT_TYPE_BYTE, draco::DT_INT8, 1, "BYTE"},
      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, draco::DT_UINT8, 1, "UNSIGNED_BYTE"},
      {TINYGLTF_COMPONENT_TYPE_SHORT, draco::DT_INT16, 2, "SHORT"},
      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, draco::DT_UINT16, 2, "UNSIGNED_SHORT"},
      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, draco::DT_UINT32, 4, "UNSIGNED_INT"},
      {TINYGLTF_COMPONENT_TYPE_FLOAT, draco::DT_FLOAT32, 4, "FLOAT"}};
  for (const ComponentType& t : types)
    if (t.gltf == gltf) return &t;
  return nullptr;
}

std::string draco_type_name(draco::DataType d) {
  for (int gltf : {5120, 5121, 5122, 5123, 5125, 5126})
    if (component_type(gltf)->draco == d) return component_type(gltf)->name;
  return "Draco data type " + num(std::uint64_t(d));
}

// The decoded data: one buffer appended to the model, a bufferView per
// accessor, and which Draco data filled each accessor (an accessor two
// primitives decode must come from the same data).
struct DracoOutput {
  std::size_t buffer = 0;
  std::vector<unsigned char> data;
  std::map<std::size_t, std::pair<std::size_t, std::int64_t>> filled;  // accessor -> (Draco bufferView, id or -1)
};

// Appends `bytes` as a new bufferView (4-byte aligned; glTF 2.0 spec,
// "Data Alignment": vertex attribute elements start on 4-byte boundaries,
// hence `stride`, 0 for tightly packed) and points `accessor` at it.
unsigned char* add_view(tinygltf::Model& model, DracoOutput& out, std::size_t accessor, std::size_t bytes,
                        std::size_t stride, int target) {
  out.data.resize((out.data.size() + 3) / 4 * 4);
  tinygltf::BufferView v;
  v.buffer = int(out.buffer);
  v.byteOffset = out.data.size();
  v.byteLength = bytes;
  v.byteStride = stride;
  v.target = target;
  model.bufferViews.push_back(v);
  tinygltf::Accessor& a = model.accessors[accessor];
  a.bufferView = int(model.bufferViews.size() - 1);
  a.byteOffset = 0;
  out.data.resize(out.data.size() + bytes);
  return out.data.data() + v.byteOffset;
}

template <class T>
bool copy_values(const draco::PointAttribute& att, std::size_t points, std::size_t comps, std::size_t stride,
                 unsigned char* dst) {
  T value[4];
  for (std::size_t p = 0; p < points; ++p) {
    if (!att.ConvertValue<T>(att.mapped_index(draco::PointIndex(std::uint32_t(p))), std::uint8_t(comps), value))
      return false;
    std::memcpy(dst + p * stride, value, comps * sizeof(T));
  }
  return true;
}

bool copy_attribute(const draco::PointAttribute& att, const ComponentType& t, std::size_t points, std::size_t comps,
                    std::size_t stride, unsigned char* dst) {
  switch (t.draco) {
    case draco::DT_INT8: return copy_values<std::int8_t>(att, points, comps, stride, dst);
    case draco::DT_UINT8: return copy_values<std::uint8_t>(att, points, comps, stride, dst);
    case draco::DT_INT16: return copy_values<std::int16_t>(att, points, comps, stride, dst);
    case draco::DT_UINT16: return copy_values<std::uint16_t>(att, points, comps, stride, dst);
    case draco::DT_UINT32: return copy_values<std::uint32_t>(att, points, comps, stride, dst);
    default: return copy_values<float>(att, points, comps, stride, dst);
  }
}

// "The accessors ... must match the decompressed data": count, type and
// component type; then the values, in point order.
void take_attribute(const draco::Mesh& mesh, const DracoPrimitive::Attribute& da, const std::string& where,
                    tinygltf::Model& model, DracoOutput& out) {
  const tinygltf::Accessor& a = model.accessors[da.accessor];
  const std::string aw = where + ".attributes." + shorten(da.name) + " (" + item("accessors", da.accessor) + ")";
  const draco::PointAttribute* att = mesh.GetAttributeByUniqueId(da.id);
  if (!att) fail(aw + ": the Draco data has no attribute " + num(da.id));
  const ComponentType* t = component_type(a.componentType);
  const std::size_t comps = std::size_t(components(a.type));
  if (comps == 0) fail(aw + ": a matrix accessor, which Draco attributes are not");
  if (a.count != mesh.num_points())
    fail(aw + ": count " + num(a.count) + ", the Draco data has " + num(mesh.num_points()) + " points");
  if (!t || att->data_type() != t->draco || att->num_components() != comps)
    fail(aw + ": " + (t ? t->name : "?") + " with " + num(comps) + " components, the Draco attribute is " +
         draco_type_name(att->data_type()) + " with " + num(att->num_components()));
  const std::size_t element = comps * t->size, padded = (element + 3) / 4 * 4;
  unsigned char* dst = add_view(model, out, da.accessor, a.count * padded, padded == element ? 0 : padded,
                                TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!copy_attribute(*att, *t, a.count, comps, padded, dst))
    fail(aw + ": a Draco value outside the accessor's component type");
}

void take_indices(const draco::Mesh& mesh, std::size_t accessor, const std::string& where, tinygltf::Model& model,
                  DracoOutput& out) {
  const tinygltf::Accessor& a = model.accessors[accessor];
  const std::string iw = where + ".indices (" + item("accessors", accessor) + ")";
  const ComponentType* t = component_type(a.componentType);
  if (a.type != TINYGLTF_TYPE_SCALAR || !t || t->draco == draco::DT_INT8 || t->draco == draco::DT_INT16 ||
      t->draco == draco::DT_FLOAT32)
    fail(iw + ": indices must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  const std::uint64_t max = t->size == 1 ? 0xffu : t->size == 2 ? 0xffffu : 0xffffffffu;
  unsigned char* dst = add_view(model, out, accessor, a.count * t->size, 0, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  for (std::uint32_t f = 0; f < mesh.num_faces(); ++f)
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint32_t v = mesh.face(draco::FaceIndex(f))[c].value();
      if (v >= mesh.num_points() || v > max)
        fail(iw + ": Draco index " + num(v) + " is beyond the " + num(mesh.num_points()) + " points or " + t->name);
      std::memcpy(dst + (3 * std::size_t(f) + c) * t->size, &v, t->size);  // little-endian
    }
}

// One primitive: its Draco data's counts checked against its accessors, the
// limits and what is left of the budget, then decoded.
void decode_primitive(const DracoPrimitive& d, const DecodeBudget& budget, std::uint64_t& elements,
                      tinygltf::Model& model, DracoOutput& out) {
  const std::string where = item(item("meshes", d.mesh) + ".primitives", d.primitive);
  const std::string dw = where + " (" + kDraco + ", " + item("bufferViews", d.view) + ")";
  const tinygltf::BufferView& v = model.bufferViews[d.view];
  const unsigned char* data = model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset;
  const DracoCounts n = draco_header(data, v.byteLength, dw);
  const std::uint64_t indices = model.accessors[d.indices].count;
  if (n.faces * 3 != indices)
    fail(dw + ": " + num(n.faces) + " triangles, the indices (" + item("accessors", d.indices) + ") count " +
         num(indices));
  std::uint64_t points = n.points;
  for (const DracoPrimitive::Attribute& a : d.attributes) points = std::max<std::uint64_t>(points, model.accessors[a.accessor].count);
  if (n.faces > budget.limits.max_faces) fail(dw + ": too many faces (" + num(n.faces) + ")");
  if (points > budget.limits.max_vertices) fail(dw + ": too many vertices (" + num(points) + ")");
  elements += n.faces + points;
  if (elements > budget.max_elements)
    fail(dw + ": " + num(n.faces) + " triangles and " + num(points) + " points bring the Draco data to " +
         num(elements) + " elements, more than the " + num(budget.max_elements) + " the file's size allows");
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), v.byteLength);
  auto decoded = draco::Decoder().DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) fail(dw + ": Draco cannot decode it (" + shorten(decoded.status().error_msg_string(), 80) + ")");
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (mesh->num_faces() != n.faces)
    fail(dw + ": the Draco data decodes to " + num(mesh->num_faces()) + " triangles, its header says " + num(n.faces));
  auto claim = [&](std::size_t accessor, std::int64_t id) {
    const auto [it, added] = out.filled.emplace(accessor, std::make_pair(d.view, id));
    if (!added && it->second != std::make_pair(d.view, id))
      fail(where + ": " + item("accessors", accessor) + " is also filled from other Draco data");
    return added;
  };
  if (claim(d.indices, -1)) take_indices(*mesh, d.indices, where, model, out);
  for (const DracoPrimitive::Attribute& a : d.attributes)
    if (claim(a.accessor, a.id)) take_attribute(*mesh, a, where, model, out);
}

template <class List>
void erase_name(List& list, const char* name) {
  list.erase(std::remove(list.begin(), list.end(), name), list.end());
}

// The model as an uncompressed file would give it.
void finish(const Compressed& c, tinygltf::Model& model) {
  for (const MeshoptView& m : c.views) model.bufferViews[m.view].extensions.erase(kMeshopt);
  for (tinygltf::Buffer& b : model.buffers) b.extensions.erase(kMeshopt);
  for (const DracoPrimitive& d : c.draco) model.meshes[d.mesh].primitives[d.primitive].extensions.erase(kDraco);
  for (const char* name : {kMeshopt, kDraco}) {
    erase_name(model.extensionsUsed, name);
    erase_name(model.extensionsRequired, name);
  }
}

void decompress(const Compressed& c, const DecodeBudget& budget, tinygltf::Model& model) {
  decode_meshopt(c, budget, model);
  if (!c.draco.empty()) {
    DracoOutput out;
    out.buffer = model.buffers.size();
    std::uint64_t elements = 0;
    for (const DracoPrimitive& d : c.draco) decode_primitive(d, budget, elements, model, out);
    tinygltf::Buffer b;
    b.name = "litbake: decoded Draco data";
    b.data = std::move(out.data);
    model.buffers.push_back(std::move(b));
  }
  finish(c, model);
}

}  // namespace

bool meshopt_placeholder(const json& root, std::size_t buffer, bool glb) {
  const json& buffers = array_of(root, "buffers");
  if (buffer >= buffers.size() || member(buffers[buffer], "uri") || (glb && buffer == 0) || !uses(root, kMeshopt))
    return false;
  const json& views = array_of(root, "bufferViews");
  return std::all_of(views.begin(), views.end(), [&](const json& v) {
    const json* b = member(v, "buffer");
    return !b || *b != buffer || extension(v, kMeshopt);
  });
}

std::string check_compressed(const json& root, bool glb, Compressed& out) {
  out = Compressed{};
  try {
    check_all(root, glb, out);
    return "";
  } catch (const Fail& f) {
    out = Compressed{};
    return f.message;
  }
}

std::string decompress_gltf(const Compressed& c, const DecodeBudget& budget, tinygltf::Model& model) {
  if (c.views.empty() && c.placeholders.empty() && c.draco.empty()) return "";
  try {
    decompress(c, budget, model);
    return "";
  } catch (const Fail& f) {
    return f.message;
  }
}

std::vector<unsigned char> stand_in_file(const json& stand_in, const unsigned char* file, std::size_t size, bool glb,
                                         std::size_t json_size) {
  std::string text = stand_in.dump();
  if (!glb) return std::vector<unsigned char>(text.begin(), text.end());
  // glTF 2.0 spec, "Binary glTF Layout": the JSON chunk padded with spaces to 4 bytes.
  text.append((4 - text.size() % 4) % 4, ' ');
  const std::size_t rest = 20 + json_size;  // the chunks after the file's JSON chunk
  std::vector<unsigned char> out(20);
  out.insert(out.end(), text.begin(), text.end());
  out.insert(out.end(), file + rest, file + size);
  auto put32 = [&](std::size_t at, std::uint64_t x) {
    for (int k = 0; k < 4; ++k) out[at + std::size_t(k)] = static_cast<unsigned char>(x >> (8 * k));
  };
  std::memcpy(out.data(), "glTF", 4);
  put32(4, 2);
  put32(8, out.size());
  put32(12, text.size());
  put32(16, 0x4E4F534Au);  // "JSON"
  return out;
}

}  // namespace litbake::detail

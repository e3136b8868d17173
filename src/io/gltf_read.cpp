// io/gltf_read.cpp: the glTF 2.0 reader through tinygltf (linked as a shared
// library, so no TINYGLTF_IMPLEMENTATION here), behind load_gltf (mesh.h) and
// read_gltf (gltf.h), one path for `bake`, `info` and `render`. The writer is
// io/gltf_write.cpp.
//
// What is read, and the checks, are described where the reader begins
// ("Reading", below) and in docs/pipeline.md and docs/robustness.md.
#include <litbake/gltf.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>

#include "base/file_data.h"
#include "base/memory.h"
#include "base/parallel.h"
#include "base/side_file.h"
#include "io/gltf_asset.h"
#include "io/gltf_decompress.h"
#include "io/load_shared.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace litbake {

// Reading: load_gltf (mesh.h), and read_gltf on top of it.
//
// tinygltf turns the JSON into a Model and decodes the buffers, but on its
// own it reads hostile files wrongly or dangerously (tinygltf 2.7.0, the
// Debian package's): it drops a primitive whose attributes do not parse,
// stores index properties in `int` (4294967296 becomes 0), takes a property
// of the wrong type as absent, turns `extras` into Values recursively (deep
// nesting overflows the stack), opens external files with fopen (a FIFO
// blocks forever) and searches the working directory for them, decodes every
// image, and copies 8 bytes from past the end of a GLB whose BIN chunk
// length counts the chunk's own header. So the reader runs in stages, each a
// function below:
//   1. read_input: the file's bytes (a regular file only, opened without
//      blocking, under 4 GiB, which is all tinygltf takes);
//   2. split_glb: a GLB's container checked against the glTF 2.0 spec;
//   3. parse_json: the JSON parsed by nlohmann (tinygltf's own parser) for
//      litbake's checks, after a SAX pass for the nesting depth and the
//      position of a syntax error (tinygltf parses it once more itself);
//   4. check_json: every property litbake reads checked for its glTF 2.0
//      type and range, and every index for its array, before tinygltf sees
//      the file; unsupported required extensions refused;
//   5. read_buffer_files: external buffers read by litbake (regular files
//      beside the glTF file, at least byteLength bytes), then handed to
//      tinygltf through FsCallbacks that serve only those bytes (images are
//      never opened, and the image loader decodes nothing);
//   6. parse_model: tinygltf, then a check that it kept everything; Draco
//      and meshopt compression checked, parsed and decoded around it
//      (io/gltf_decompress.h);
//   7. check_forest and place_nodes: the node hierarchy must be disjoint
//      trees (glTF 2.0 spec, "Nodes and Hierarchy"); each mesh node's world transform;
//   8. plan: every accessor a placed primitive uses is checked (types, the
//      spec's alignment rules, overflow-proof bounds) and the vertices and
//      triangles counted, all before any data is read or memory reserved;
//   9. emit: the triangles, vertices, normals and colours into the Mesh.
// Failures deep in the checks throw Reject, which load_gltf turns into its
// Status.
namespace {

using detail::GltfAsset;
using detail::GltfImage;
using detail::GltfPlacement;
using detail::gltf_materials;
using detail::warn_unapplied;
using json = nlohmann::json;

// Deeper JSON than this is refused before tinygltf's recursive conversion
// of extras and extensions sees it (a glTF file's own structure is about 6
// levels deep).
constexpr std::size_t kMaxJsonDepth = 128;
// Placed vertices plus triangles per byte of the file and its buffers: node
// instancing and primitives that share accessors may repeat data, but not
// without bound (a plain mesh holds at most about 1 element per byte).
constexpr std::uint64_t kElementsPerByte = 64;
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

struct Reject {
  std::string message;
};

[[noreturn]] void reject(std::string message) { throw Reject{std::move(message)}; }

std::string num(std::uint64_t x) { return std::to_string(x); }
std::string item(const std::string& array, std::size_t i) { return array + "[" + num(i) + "]"; }

// A JSON value as it may appear in a message.
std::string shown(const json& v) { return detail::shorten(v.dump(-1, ' ', false, json::error_handler_t::replace)); }

// ---- Stage 1: the file's bytes ----

struct Fd {
  int fd = -1;
  Fd() = default;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Opens `path` for reading, without blocking (open() on a FIFO waits for a
// writer), and only a regular file: "" or why not.
std::string open_regular(const std::string& path, Fd& f, std::uint64_t& size) {
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (f.fd < 0) return std::strerror(errno);
  struct stat st;
  if (::fstat(f.fd, &st) != 0) return std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (!S_ISREG(st.st_mode)) return "not a regular file";
  size = std::uint64_t(st.st_size);
  return "";
}

// The first `n` bytes of an open regular file: "" or why not.
std::string read_bytes(const Fd& f, std::uint64_t n, std::vector<unsigned char>& out) {
  out.resize(std::size_t(n));
  std::uint64_t done = 0;
  while (done < n) {
    const std::size_t want = std::size_t(std::min<std::uint64_t>(n - done, std::uint64_t(1) << 30));
    const ssize_t r = ::pread(f.fd, out.data() + done, want, off_t(done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return std::strerror(errno);
    if (r == 0) return "the file ended early (it changed while read)";
    done += std::uint64_t(r);
  }
  return "";
}

// The file's bytes: mapped (`mapped`), else read into `owned` (where
// mapping fails, and for the stand-in file of gltf_decompress.h).
struct Input {
  detail::FileData mapped;
  std::vector<unsigned char> owned;
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  const char* json = nullptr;  // the JSON text: the whole .gltf, or a GLB's JSON chunk
  std::size_t json_size = 0;
  bool glb = false;
  bool has_bin = false;  // GLB with a BIN chunk
  std::uint64_t bin_size = 0;
};

// The input's bytes are those it owns.
void own(Input& in) {
  in.data = in.owned.data();
  in.size = in.owned.size();
}

void read_input(const std::string& path, Input& in) {
  Fd f;
  std::uint64_t size = 0;
  if (std::string why = open_regular(path, f, size); !why.empty())
    reject((f.fd < 0 ? "cannot open file: " : "cannot read file: ") + why);
  if (size == 0) reject("empty file");
  if (size > std::numeric_limits<std::uint32_t>::max()) reject("the file is 4 GiB or larger (tinygltf reads less)");
  if (in.mapped.map(f.fd, std::size_t(size))) {
    in.data = reinterpret_cast<const unsigned char*>(in.mapped.view().data());
    in.size = std::size_t(size);
    return;
  }
  if (std::string why = read_bytes(f, size, in.owned); !why.empty()) reject("cannot read file: " + why);
  own(in);
}

// ---- Stage 2: the GLB container ----

std::uint32_t le32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// glTF 2.0 spec, "Binary glTF Layout": a 12-byte header (magic "glTF",
// version 2, the total length), then chunks of (length, type, data) on
// 4-byte boundaries: JSON first, then at most one BIN chunk; chunks of other
// types after them are ignored, as the spec requires.
void split_glb(Input& in) {
  const unsigned char* f = in.data;
  const std::uint64_t n = in.size;
  in.glb = n >= 4 && std::memcmp(f, "glTF", 4) == 0;
  if (!in.glb) {
    in.json = reinterpret_cast<const char*>(f);
    in.json_size = in.size;
    return;
  }
  if (n < 20) reject("truncated GLB: " + num(n) + " bytes, less than the 12-byte header and a chunk header");
  const std::uint32_t version = le32(&f[4]), length = le32(&f[8]);
  if (version != 2) reject("GLB version " + num(version) + " (litbake reads glTF 2.0)");
  if (length != n) reject("the GLB header says " + num(length) + " bytes, the file has " + num(n));
  const std::uint32_t json_length = le32(&f[12]), json_type = le32(&f[16]);
  if (json_type != 0x4E4F534Au) reject("the GLB's first chunk is not JSON");
  if (json_length == 0 || json_length > n - 20)
    reject("the GLB's JSON chunk (" + num(json_length) + " bytes) does not fit the file");
  if (json_length % 4 != 0) reject("the GLB's JSON chunk length " + num(json_length) + " is not a multiple of 4");
  in.json = reinterpret_cast<const char*>(f + 20);
  in.json_size = json_length;
  const std::uint64_t at = 20 + std::uint64_t(json_length);
  if (at == n) return;
  if (n - at < 8) reject("truncated GLB: " + num(n - at) + " bytes after the JSON chunk, less than a chunk header");
  const std::uint32_t bin_length = le32(&f[at]), bin_type = le32(&f[at + 4]);
  if (bin_type != 0x004E4942u) reject("the GLB's second chunk is not BIN");
  if (bin_length > n - at - 8) reject("the GLB's BIN chunk (" + num(bin_length) + " bytes) does not fit the file");
  if (bin_length == 0 || bin_length % 4 != 0)
    reject("the GLB's BIN chunk length " + num(bin_length) + " is not a positive multiple of 4");
  in.has_bin = true;
  in.bin_size = bin_length;
}

// ---- Stage 3: the JSON ----

// Counts the nesting depth and notes where a syntax error is; builds nothing.
class JsonScan final : public json::json_sax_t {
 public:
  bool too_deep = false;
  std::size_t error_at = 0;
  int error_id = 0;

  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(json::number_integer_t) override { return true; }
  bool number_unsigned(json::number_unsigned_t) override { return true; }
  bool number_float(json::number_float_t, const json::string_t&) override { return true; }
  bool string(json::string_t&) override { return true; }
  bool binary(json::binary_t&) override { return true; }
  bool start_object(std::size_t) override { return enter(); }
  bool key(json::string_t&) override { return true; }
  bool end_object() override { return leave(); }
  bool start_array(std::size_t) override { return enter(); }
  bool end_array() override { return leave(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) override {
    error_at = position;
    error_id = e.id;
    return false;
  }

 private:
  std::size_t depth_ = 0;
  bool enter() {
    too_deep = ++depth_ > kMaxJsonDepth;
    return !too_deep;
  }
  bool leave() {
    --depth_;
    return true;
  }
};

json parse_json(const Input& in) {
  const char* b = in.json;
  const char* e = in.json + in.json_size;
  JsonScan scan;
  if (!json::sax_parse(b, e, &scan)) {
    if (scan.too_deep) reject("JSON nested deeper than " + num(kMaxJsonDepth) + " levels");
    // nlohmann's position counts the characters read, the offending one included.
    const std::size_t at = std::min(scan.error_at > 0 ? scan.error_at - 1 : 0, in.json_size);
    const std::size_t line = 1 + std::size_t(std::count(b, b + at, '\n'));
    const char* line_start = b + at;
    while (line_start > b && line_start[-1] != '\n') --line_start;
    const std::size_t column = std::size_t(b + at - line_start) + 1;
    reject("invalid JSON at line " + num(line) + ", column " + num(column) +
           (scan.error_id == 406 ? ": number out of range" : ""));
  }
  return json::parse(b, e);
}

// ---- Stage 4: the properties litbake reads, against glTF 2.0's schema ----

const json* find(const json& o, const char* key) {
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

// The top-level array `key` of objects (empty if absent).
const json& objects(const json& root, const char* key) {
  static const json empty = json::array();
  const json* a = find(root, key);
  if (!a) return empty;
  if (!a->is_array()) reject(std::string(key) + ": must be an array");
  for (std::size_t i = 0; i < a->size(); ++i)
    if (!(*a)[i].is_object()) reject(item(key, i) + ": must be an object");
  return *a;
}

// A whole number in [lo, hi]. Only JSON integers: tinygltf takes 1.0 or
// "1" as an absent property.
std::uint64_t whole(const json& v, const std::string& where, std::uint64_t lo,
                    std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
  if (!v.is_number_unsigned()) reject(where + ": " + shown(v) + " is not a whole number >= " + num(lo));
  const std::uint64_t x = v.get<std::uint64_t>();
  if (x < lo) reject(where + ": " + num(x) + " is less than " + num(lo));
  if (x > hi) reject(where + ": " + num(x) + " is more than " + num(hi));
  return x;
}

std::uint64_t whole_or(const json& o, const char* key, const std::string& where, std::uint64_t fallback,
                       std::uint64_t lo = 0, std::uint64_t hi = std::numeric_limits<std::uint64_t>::max()) {
  const json* v = find(o, key);
  return v ? whole(*v, where + "." + key, lo, hi) : fallback;
}

// An index into the top-level array `array` of `n` entries.
std::size_t index(const json& v, const std::string& where, const char* array, std::size_t n) {
  if (!v.is_number_unsigned() || v.get<std::uint64_t>() >= n)
    reject(where + ": " + shown(v) + " is not an index into " + array + " (" + num(n) + " in the file)");
  return std::size_t(v.get<std::uint64_t>());
}

std::size_t index_or_none(const json& o, const char* key, const std::string& where, const char* array, std::size_t n) {
  const json* v = find(o, key);
  return v ? index(*v, where + "." + key, array, n) : kNone;
}

void index_array(const json& o, const char* key, const std::string& where, const char* array, std::size_t n) {
  const json* v = find(o, key);
  if (!v) return;
  if (!v->is_array()) reject(where + "." + key + ": must be an array");
  for (std::size_t i = 0; i < v->size(); ++i) index((*v)[i], item(where + "." + key, i), array, n);
}

void numbers(const json& o, const char* key, const std::string& where, std::size_t count, double lo = -HUGE_VAL,
             double hi = HUGE_VAL) {
  const json* v = find(o, key);
  if (!v) return;
  if (!v->is_array() || v->size() != count)
    reject(where + "." + key + ": must be an array of " + num(count) + " numbers");
  for (const json& x : *v) {
    if (!x.is_number()) reject(where + "." + key + ": must be an array of " + num(count) + " numbers");
    const double d = x.get<double>();
    if (d < lo || d > hi)
      reject(where + "." + key + ": " + shown(x) + " is outside [" + shown(json(lo)) + ", " + shown(json(hi)) + "]");
  }
}

void optional_string(const json& o, const char* key, const std::string& where) {
  const json* v = find(o, key);
  if (v && !v->is_string()) reject(where + "." + key + ": must be a string");
}

const json* optional_object(const json& o, const char* key, const std::string& where) {
  const json* v = find(o, key);
  if (v && !v->is_object()) reject(where + "." + key + ": must be an object");
  return v;
}

bool has_extension(const json& o, const char* name) {
  const json* e = find(o, "extensions");
  return e && e->is_object() && e->contains(name);
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Required extensions litbake can honour: those about appearance (it lights
// the mesh itself, so material, texture and light extensions change nothing
// it reads), KHR_mesh_quantization (integer positions and normals, read) and
// the two compressions (decoded: io/gltf_decompress.h).
bool readable_extension(const std::string& name) {
  return name == "KHR_mesh_quantization" || name == "KHR_draco_mesh_compression" ||
         name == "EXT_meshopt_compression" || name == "KHR_lights_punctual" || starts_with(name, "KHR_materials_") ||
         starts_with(name, "KHR_texture_") || starts_with(name, "EXT_texture_");
}

// What the checks learn for the later stages.
struct Facts {
  bool quantization = false;                // KHR_mesh_quantization in extensionsUsed
  std::vector<std::uint64_t> buffer_bytes;  // byteLength of each buffer
  std::vector<std::size_t> external;        // buffers read from files
};

bool is_data_uri(const std::string& uri) { return starts_with(uri, "data:"); }

// The two data URI forms of a buffer (glTF 2.0 spec, "URIs"), both of
// which tinygltf decodes.
std::size_t buffer_data_uri_header(const std::string& uri) {
  for (const char* h : {"data:application/octet-stream;base64,", "data:application/gltf-buffer;base64,"})
    if (starts_with(uri, h)) return std::strlen(h);
  return 0;
}

// Checks the base64 text of a data URI (RFC 4648, padding optional, as
// tinygltf's decoder takes it) and returns how many bytes it holds.
std::uint64_t base64_bytes(const std::string& uri, std::size_t from, const std::string& where) {
  std::size_t end = uri.size();
  std::size_t pad = 0;
  while (end > from && uri[end - 1] == '=' && pad < 2) --end, ++pad;
  for (std::size_t i = from; i < end; ++i) {
    const char c = uri[i];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/'))
      reject(where + ": the data URI is not base64 (" +
             (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f
                  ? std::string("byte ") + num(static_cast<unsigned char>(c))
                  : std::string("'") + c + "'") +
             " at character " + num(i) + ")");
  }
  const std::size_t chars = end - from;
  if (chars % 4 == 1 || (pad > 0 && (chars + pad) % 4 != 0))
    reject(where + ": the data URI's base64 text is cut short");
  return std::uint64_t(chars / 4) * 3 + (chars % 4 == 0 ? 0 : chars % 4 - 1);
}

void check_buffers(const json& root, const Input& in, Facts& facts) {
  const json& buffers = objects(root, "buffers");
  for (std::size_t i = 0; i < buffers.size(); ++i) {
    const json& b = buffers[i];
    const std::string where = item("buffers", i);
    const json* length = find(b, "byteLength");
    if (!length) reject(where + ".byteLength: missing");
    const std::uint64_t bytes = whole(*length, where + ".byteLength", 1);
    facts.buffer_bytes.push_back(bytes);
    optional_string(b, "uri", where);
    const json* uri = find(b, "uri");
    if (!uri) {
      if (in.glb && i == 0) {
        if (!in.has_bin) reject(where + ": no uri, and the GLB has no BIN chunk");
        if (bytes > in.bin_size)
          reject(where + ".byteLength: " + num(bytes) + " is more than the GLB's BIN chunk (" + num(in.bin_size) +
                 " bytes)");
        continue;
      }
      if (detail::meshopt_placeholder(root, i, in.glb)) continue;
      if (has_extension(b, "KHR_meshopt_compression")) reject("uses KHR_meshopt_compression, which litbake does not read");
      reject(where + ": no uri" + (in.glb ? " (only buffers[0] may be the GLB's BIN chunk)" : ""));
    }
    const std::string& u = uri->get_ref<const std::string&>();
    if (is_data_uri(u)) {
      const std::size_t header = buffer_data_uri_header(u);
      if (header == 0)
        reject(where +
               ".uri: a data URI litbake does not read (base64 application/octet-stream or "
               "application/gltf-buffer)");
      const std::uint64_t held = base64_bytes(u, header, where + ".uri");
      if (held != bytes) reject(where + ": its data URI holds " + num(held) + " bytes, byteLength is " + num(bytes));
    } else {
      facts.external.push_back(i);
    }
  }
}

void check_buffer_views(const json& root, const Facts& facts) {
  const json& views = objects(root, "bufferViews");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const json& v = views[i];
    const std::string where = item("bufferViews", i);
    const json* buffer = find(v, "buffer");
    if (!buffer) reject(where + ".buffer: missing");
    const std::size_t b = index(*buffer, where + ".buffer", "buffers", facts.buffer_bytes.size());
    const std::uint64_t offset = whole_or(v, "byteOffset", where, 0);
    const json* length = find(v, "byteLength");
    if (!length) reject(where + ".byteLength: missing");
    const std::uint64_t bytes = whole(*length, where + ".byteLength", 1);
    if (const json* stride = find(v, "byteStride")) {
      const std::uint64_t s = whole(*stride, where + ".byteStride", 4, 252);
      if (s % 4 != 0) reject(where + ".byteStride: " + num(s) + " is not a multiple of 4");
    }
    const std::uint64_t have = facts.buffer_bytes[b];
    if (bytes > have || offset > have - bytes)
      reject(where + ": byteOffset " + num(offset) + " + byteLength " + num(bytes) + " runs past buffers[" + num(b) +
             "] (" + num(have) + " bytes)");
  }
}

bool component_type(std::uint64_t t) {
  return t == TINYGLTF_COMPONENT_TYPE_BYTE || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
         t == TINYGLTF_COMPONENT_TYPE_SHORT || t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         t == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || t == TINYGLTF_COMPONENT_TYPE_FLOAT;
}

void check_accessors(const json& root, std::size_t views) {
  static const std::set<std::string> types{"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
  const json& accessors = objects(root, "accessors");
  const std::uint64_t int_max = std::uint64_t(std::numeric_limits<int>::max());
  for (std::size_t i = 0; i < accessors.size(); ++i) {
    const json& a = accessors[i];
    const std::string where = item("accessors", i);
    index_or_none(a, "bufferView", where, "bufferViews", views);
    whole_or(a, "byteOffset", where, 0);
    const json* ct = find(a, "componentType");
    if (!ct) reject(where + ".componentType: missing");
    const std::uint64_t c = whole(*ct, where + ".componentType", 0);
    if (!component_type(c)) reject(where + ".componentType: " + num(c) + " is not a glTF 2.0 component type");
    const json* count = find(a, "count");
    if (!count) reject(where + ".count: missing");
    const std::uint64_t n = whole(*count, where + ".count", 1);
    const json* type = find(a, "type");
    if (!type || !type->is_string() || !types.count(type->get<std::string>()))
      reject(where + ".type: must be one of SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4");
    const json* normalized = find(a, "normalized");
    if (normalized && !normalized->is_boolean()) reject(where + ".normalized: must be true or false");
    if (normalized && normalized->get<bool>() &&
        (c == TINYGLTF_COMPONENT_TYPE_FLOAT || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
      reject(where + ".normalized: must be false for FLOAT and UNSIGNED_INT components");
    const json* sparse = optional_object(a, "sparse", where);
    if (!sparse) continue;
    // tinygltf holds the sparse numbers in int.
    const std::string sw = where + ".sparse";
    const json* sc = find(*sparse, "count");
    if (!sc) reject(sw + ".count: missing");
    whole(*sc, sw + ".count", 1, std::min(n, int_max));
    const json* si = optional_object(*sparse, "indices", sw);
    const json* sv = optional_object(*sparse, "values", sw);
    if (!si || !sv) reject(sw + ": needs indices and values");
    for (const json* part : {si, sv}) {
      const std::string pw = sw + (part == si ? ".indices" : ".values");
      const json* bv = find(*part, "bufferView");
      if (!bv) reject(pw + ".bufferView: missing");
      index(*bv, pw + ".bufferView", "bufferViews", views);
      whole_or(*part, "byteOffset", pw, 0, 0, int_max);
    }
    const json* ict = find(*si, "componentType");
    if (!ict) reject(sw + ".indices.componentType: missing");
    const std::uint64_t t = whole(*ict, sw + ".indices.componentType", 0);
    if (t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        t != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      reject(sw + ".indices.componentType: " + num(t) + " is not UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  }
}

void check_meshes(const json& root, std::size_t accessors, std::size_t materials) {
  const json& meshes = objects(root, "meshes");
  const json& accessor_list = objects(root, "accessors");
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const std::string where = item("meshes", i);
    const json* prims = find(meshes[i], "primitives");
    if (!prims || !prims->is_array() || prims->empty()) reject(where + ".primitives: must be a non-empty array");
    for (std::size_t k = 0; k < prims->size(); ++k) {
      const json& p = (*prims)[k];
      const std::string pw = item(where + ".primitives", k);
      if (!p.is_object()) reject(pw + ": must be an object");
      const json* attributes = find(p, "attributes");
      if (!attributes || !attributes->is_object()) reject(pw + ".attributes: must be an object");
      for (const auto& [name, value] : attributes->items())
        index(value, pw + ".attributes." + detail::shorten(name), "accessors", accessors);
      const std::size_t indices = index_or_none(p, "indices", pw, "accessors", accessors);
      if (indices != kNone && !accessor_list[indices].contains("bufferView") &&
          !has_extension(p, "KHR_draco_mesh_compression"))
        reject(pw + ".indices: accessors[" + num(indices) +
               "] has no bufferView (tinygltf reads no indices without one)");
      index_or_none(p, "material", pw, "materials", materials);
      whole_or(p, "mode", pw, TINYGLTF_MODE_TRIANGLES, 0, 6);
      const json* targets = find(p, "targets");
      if (!targets) continue;
      if (!targets->is_array()) reject(pw + ".targets: must be an array");
      for (std::size_t t = 0; t < targets->size(); ++t) {
        const json& target = (*targets)[t];
        const std::string tw = item(pw + ".targets", t);
        if (!target.is_object()) reject(tw + ": must be an object");
        for (const auto& [name, value] : target.items())
          index(value, tw + "." + detail::shorten(name), "accessors", accessors);
      }
    }
    if (const json* w = find(meshes[i], "weights"); w && w->is_array()) numbers(meshes[i], "weights", where, w->size());
    else if (w) reject(where + ".weights: must be an array of numbers");
  }
}

void check_nodes(const json& root, std::size_t meshes) {
  const json& nodes = objects(root, "nodes");
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const json& n = nodes[i];
    const std::string where = item("nodes", i);
    index_array(n, "children", where, "nodes", nodes.size());
    index_or_none(n, "mesh", where, "meshes", meshes);
    numbers(n, "matrix", where, 16);
    numbers(n, "translation", where, 3);
    numbers(n, "rotation", where, 4);
    numbers(n, "scale", where, 3);
    if (find(n, "matrix") && (find(n, "translation") || find(n, "rotation") || find(n, "scale")))
      reject(where + ": has both a matrix and translation/rotation/scale");
    if (const json* w = find(n, "weights"); w && w->is_array()) numbers(n, "weights", where, w->size());
    else if (w) reject(where + ".weights: must be an array of numbers");
  }
}

// A texture reference (glTF 2.0 spec, "textureInfo"): index into textures,
// texCoord a whole number; with KHR_texture_transform, its offset, rotation,
// scale and texCoord.
void check_texture_info(const json& o, const char* key, const std::string& where, std::size_t textures) {
  const json* info = optional_object(o, key, where);
  if (!info) return;
  const std::string iw = where + "." + key;
  const json* i = find(*info, "index");
  if (!i) reject(iw + ".index: missing");
  index(*i, iw + ".index", "textures", textures);
  whole_or(*info, "texCoord", iw, 0, 0, 255);
  const json* ext = optional_object(*info, "extensions", iw);
  const json* tt = ext ? optional_object(*ext, "KHR_texture_transform", iw + ".extensions") : nullptr;
  if (!tt) return;
  const std::string tw = iw + ".extensions.KHR_texture_transform";
  numbers(*tt, "offset", tw, 2);
  numbers(*tt, "scale", tw, 2);
  if (const json* r = find(*tt, "rotation"); r && !r->is_number()) reject(tw + ".rotation: must be a number");
  whole_or(*tt, "texCoord", tw, 0, 0, 255);
}

// Materials as litbake reads them (convert_materials): the colour factors
// and the base colour texture, the textures' sources and samplers.
void check_materials(const json& root) {
  const json& textures = objects(root, "textures");
  const std::size_t images = objects(root, "images").size(), samplers = objects(root, "samplers").size();
  const json& material_list = objects(root, "materials");
  for (std::size_t i = 0; i < material_list.size(); ++i) {
    const json& mat = material_list[i];
    const std::string where = item("materials", i);
    optional_string(mat, "name", where);
    numbers(mat, "emissiveFactor", where, 3, 0.0, 1.0);
    if (const json* pbr = optional_object(mat, "pbrMetallicRoughness", where)) {
      numbers(*pbr, "baseColorFactor", where + ".pbrMetallicRoughness", 4, 0.0, 1.0);
      check_texture_info(*pbr, "baseColorTexture", where + ".pbrMetallicRoughness", textures.size());
    }
    const json* ext = optional_object(mat, "extensions", where);
    if (!ext) continue;
    if (const json* sg = optional_object(*ext, "KHR_materials_pbrSpecularGlossiness", where + ".extensions")) {
      numbers(*sg, "diffuseFactor", where + ".extensions.KHR_materials_pbrSpecularGlossiness", 4, 0.0, 1.0);
      check_texture_info(*sg, "diffuseTexture", where + ".extensions.KHR_materials_pbrSpecularGlossiness",
                         textures.size());
    }
    if (const json* es = optional_object(*ext, "KHR_materials_emissive_strength", where + ".extensions")) {
      const json* s = find(*es, "emissiveStrength");
      if (s && (!s->is_number() || s->get<double>() < 0.0))
        reject(where + ".extensions.KHR_materials_emissive_strength.emissiveStrength: must be a number >= 0");
    }
  }
  for (std::size_t i = 0; i < textures.size(); ++i) {
    index_or_none(textures[i], "source", item("textures", i), "images", images);
    index_or_none(textures[i], "sampler", item("textures", i), "samplers", samplers);
  }
  const json& sampler_list = objects(root, "samplers");
  for (std::size_t i = 0; i < sampler_list.size(); ++i)
    for (const char* key : {"wrapS", "wrapT", "magFilter", "minFilter"}) whole_or(sampler_list[i], key, item("samplers", i), 0);
}

void check_json(const json& root, const Input& in, Facts& facts) {
  if (!root.is_object()) reject("the JSON is not an object");
  const json* asset = find(root, "asset");
  if (!asset || !asset->is_object()) reject("asset: missing (glTF 2.0 files have asset.version)");
  const json* version = find(*asset, "version");
  if (!version || !version->is_string()) reject("asset.version: missing");
  const std::string& v = version->get_ref<const std::string&>();
  if (!starts_with(v, "2.")) reject("glTF " + detail::shorten(v) + " is not supported (litbake reads glTF 2.0)");
  // glTF 2.0 spec, "Asset": a client that does not support minVersion must not load the asset.
  if (const json* min = find(*asset, "minVersion")) {
    if (!min->is_string()) reject("asset.minVersion: must be a string");
    if (min->get_ref<const std::string&>() != "2.0")
      reject("asset.minVersion " + detail::shorten(min->get_ref<const std::string&>()) +
             ": the file needs a glTF version litbake does not read (it reads 2.0)");
  }

  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    const json* list = find(root, key);
    if (!list) continue;
    if (!list->is_array()) reject(std::string(key) + ": must be an array of strings");
    for (const json& e : *list) {
      if (!e.is_string()) reject(std::string(key) + ": must be an array of strings");
      const std::string& name = e.get_ref<const std::string&>();
      if (name == "KHR_mesh_quantization") facts.quantization = true;
      if (std::strcmp(key, "extensionsRequired") == 0 && !readable_extension(name))
        reject("uses " + detail::shorten(name, 60) + ", which litbake does not read");
    }
  }

  check_buffers(root, in, facts);
  check_buffer_views(root, facts);
  const std::size_t views = objects(root, "bufferViews").size(), accessors = objects(root, "accessors").size();
  const std::size_t meshes = objects(root, "meshes").size(), nodes = objects(root, "nodes").size();
  const std::size_t scenes = objects(root, "scenes").size(), materials = objects(root, "materials").size();
  check_accessors(root, views);
  check_meshes(root, accessors, materials);
  check_nodes(root, meshes);
  const json& scene_list = objects(root, "scenes");
  for (std::size_t i = 0; i < scene_list.size(); ++i)
    index_array(scene_list[i], "nodes", item("scenes", i), "nodes", nodes);
  if (const json* s = find(root, "scene")) index(*s, "scene", "scenes", scenes);

  check_materials(root);
  // tinygltf hands an image's bufferView bytes to the image loader: they must exist.
  const json& images = objects(root, "images");
  for (std::size_t i = 0; i < images.size(); ++i) {
    index_or_none(images[i], "bufferView", item("images", i), "bufferViews", views);
    optional_string(images[i], "uri", item("images", i));
  }
}

// ---- Stage 5: external buffers ----

// The bytes litbake read for each external buffer, under the name tinygltf
// asks its FsCallbacks for.
struct BufferFiles {
  std::map<std::string, std::vector<unsigned char>> bytes;
  std::map<std::string, std::string> uri;  // name -> the uri it came from
  std::map<std::string, int> readers;      // buffers still to read it
  std::vector<std::string> paths;          // the files read (Mesh::read_files)
  std::uint64_t total = 0;
};

// tinygltf 2.7.0 looks an external buffer up under dlib::urldecode(uri)
// joined to the base directory (given as "": the name itself); this is that
// decoding, '+' as a space included, so the callbacks find what litbake read.
std::string tinygltf_name(const std::string& uri) {
  auto hex = [](char c) -> unsigned {
    if (c >= '0' && c <= '9') return unsigned(c - '0');
    if (c >= 'a' && c <= 'f') return unsigned(c - 'a' + 10);
    if (c >= 'A' && c <= 'F') return unsigned(c - 'A' + 10);
    return 0;
  };
  std::string r;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      r += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      r += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      r += uri[i];
    }
  }
  return r;
}

// glTF 2.0 spec, "URIs": relative URIs are relative to the glTF file. The
// side-file rule (base/side_file.h) resolves each one: relative paths only,
// in the glTF file's folder unless LoadLimits::read_outside_folder; the file
// must be regular (no FIFO, device or directory) and hold at least
// byteLength bytes, of which that many are read. `files.paths` gets each
// file read, in buffer order.
void read_buffer_files(const json& root, const std::string& path, const Facts& facts, const LoadLimits& limits,
                       BufferFiles& files) {
  const json& buffers = objects(root, "buffers");
  for (std::size_t i : facts.external) {
    const std::string& uri = buffers[i]["uri"].get_ref<const std::string&>();
    const std::string where = item("buffers", i) + ".uri '" + detail::shorten(uri) + "'";
    if (uri.empty()) reject(item("buffers", i) + ".uri: empty");
    const std::string name = tinygltf_name(uri);
    if (auto it = files.uri.find(name); it != files.uri.end()) {
      if (it->second != uri) reject(where + ": tinygltf cannot tell it from '" + detail::shorten(it->second) + "'");
      ++files.readers[name];
      continue;
    }
    std::string file;
    if (std::string why = detail::side_file_uri(path, uri, limits.read_outside_folder, file); !why.empty())
      reject(where + ": " + why);
    Fd f;
    std::uint64_t size = 0;
    if (std::string why = open_regular(file, f, size); !why.empty()) reject(where + ": " + why);
    const std::uint64_t bytes = facts.buffer_bytes[i];
    if (size < bytes) reject(where + ": the file has " + num(size) + " bytes, byteLength is " + num(bytes));
    std::vector<unsigned char> data;
    if (std::string why = read_bytes(f, bytes, data); !why.empty()) reject(where + ": " + why);
    files.bytes[name] = std::move(data);
    files.uri[name] = uri;
    files.readers[name] = 1;
    files.paths.push_back(file);
    files.total += bytes;
  }
}

// Image files (glTF 2.0 spec, "Images": a URI relative to the glTF file, or
// a data URI, or a buffer view), read by the same rule as buffers (the
// side-file rule, base/side_file.h), for the
// writer to embed or copy them and for --texture bake to sample them; an
// image that cannot be read is named in a warning and left as the file
// names it. Each read file is served to tinygltf by the callbacks below,
// which hand its bytes to keep_image.
void read_image_files(const json& root, const std::string& path, const LoadLimits& limits, BufferFiles& files,
                      std::vector<GltfImage>& images, Warnings& warnings) {
  const json& list = objects(root, "images");
  images.assign(list.size(), GltfImage{});
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (const json* mime = find(list[i], "mimeType"); mime && mime->is_string()) images[i].mime = *mime;
    const json* u = find(list[i], "uri");
    if (!u || is_data_uri(u->get_ref<const std::string&>())) continue;
    const std::string& uri = u->get_ref<const std::string&>();
    const std::string where = item("images", i) + ".uri '" + detail::shorten(uri) + "'";
    std::string file;
    std::string why = uri.empty() ? std::string("empty") : detail::side_file_uri(path, uri, limits.read_outside_folder, file);
    Fd f;
    std::uint64_t size = 0;
    std::vector<unsigned char> data;
    if (why.empty()) why = open_regular(file, f, size);
    if (why.empty() && size > std::numeric_limits<std::uint32_t>::max()) why = "4 GiB or larger";
    if (why.empty()) why = read_bytes(f, size, data);
    if (!why.empty()) {
      warnings.push_back(where + ": " + why + " (the image is not read; the output names it as the input does)");
      continue;
    }
    images[i].file = file;
    files.paths.push_back(file);
    const std::string name = tinygltf_name(uri);
    files.total += data.size();
    files.readers[name] += 1;
    files.uri.emplace(name, uri);
    files.bytes.emplace(name, std::move(data));
  }
}

// The file read, its GLB chunks split, its JSON parsed and checked: what
// both a load and the listing of its side files start with.
void read_document(const std::string& path, Input& in, json& root, Facts& facts) {
  read_input(path, in);
  split_glb(in);
  root = parse_json(in);
  check_json(root, in, facts);
}

// The files read_buffer_files reads, and the image files the glTF names,
// by the same rule (those that exist), without reading any of them.
void list_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files) {
  Input in;
  json root;
  Facts facts;
  read_document(path, in, root, facts);
  std::vector<std::string> uris;
  const json& buffers = objects(root, "buffers");
  for (std::size_t i : facts.external) uris.push_back(buffers[i]["uri"].get<std::string>());
  for (const json& image : objects(root, "images"))
    if (const json* uri = find(image, "uri"); uri && uri->is_string() && !is_data_uri(uri->get_ref<const std::string&>()))
      uris.push_back(uri->get<std::string>());
  for (const std::string& uri : uris) {
    std::string file;
    struct stat st {};
    if (detail::side_file_uri(path, uri, limits.read_outside_folder, file).empty() && ::stat(file.c_str(), &st) == 0 &&
        std::find(files.begin(), files.end(), file) == files.end())
      files.push_back(file);
  }
}

bool fs_exists(const std::string& name, void* user) { return static_cast<BufferFiles*>(user)->bytes.count(name) != 0; }

std::string fs_expand(const std::string& name, void*) { return name; }

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& name, void* user) {
  BufferFiles& files = *static_cast<BufferFiles*>(user);
  const auto it = files.bytes.find(name);
  if (it == files.bytes.end()) {
    if (err) *err += "litbake reads no such file";
    return false;
  }
  // The last buffer to read a file takes its bytes; the others copy them.
  if (--files.readers[name] <= 0) {
    *out = std::move(it->second);
  } else {
    *out = it->second;
  }
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "litbake writes no files while reading";
  return false;
}

// tinygltf's image loader: keeps the image's encoded bytes (never decoded
// here) in the images read_image_files set up.
bool keep_image(tinygltf::Image*, const int index, std::string*, std::string*, int, int, const unsigned char* bytes,
                int size, void* user) {
  auto& images = *static_cast<std::vector<GltfImage>*>(user);
  if (index < 0 || std::size_t(index) >= images.size() || !bytes || size <= 0) return true;
  images[std::size_t(index)].bytes = std::make_shared<const std::vector<std::uint8_t>>(bytes, bytes + size);
  return true;
}

// ---- Stage 6: tinygltf ----

// The name under which a GLB's BIN chunk is served to tinygltf as a file.
constexpr const char* kBinChunkName = "litbake GLB BIN chunk";

// tinygltf copies a GLB's BIN chunk into buffers[0] (resized, so zeroed
// first, then written again); a buffer with a uri it takes from the
// callbacks' file instead, moved in (fs_read). So for a GLB whose
// buffers[0] has no uri and fits its BIN chunk, `stand_in` becomes the GLB
// with a uri for buffers[0] (naming kBinChunkName) and no BIN chunk, and
// `files` the chunk's bytes under that name, copied once into huge pages
// (base/memory.h). False, with nothing changed, for any other file.
bool serve_bin_chunk(const Input& in, const json& root, BufferFiles& files, std::vector<unsigned char>& stand_in) {
  const json& buffers = objects(root, "buffers");
  if (!in.glb || !in.has_bin || buffers.empty() || buffers[0].contains("uri") || files.bytes.count(kBinChunkName))
    return false;
  const std::uint64_t bytes = buffers[0]["byteLength"].get<std::uint64_t>();
  if (bytes == 0 || bytes > in.bin_size) return false;  // tinygltf's own message says why
  const unsigned char* bin = in.data + 20 + in.json_size + 8;
  std::vector<unsigned char> data;
  detail::reserve_huge(data, std::size_t(bytes));
  data.assign(bin, bin + bytes);
  json served = root;
  served["buffers"][0]["uri"] = kBinChunkName;
  stand_in = detail::stand_in_file(served, in.data, 20 + in.json_size, true, in.json_size);
  files.bytes[kBinChunkName] = std::move(data);
  files.uri[kBinChunkName] = kBinChunkName;
  files.readers[kBinChunkName] = 1;
  return true;
}

void parse_model(const Input& in, const json& root, BufferFiles& files, std::vector<GltfImage>& images,
                 tinygltf::Model& model) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &files});
  loader.SetImageLoader(&keep_image, &images);
  std::string err, warn;  // tinygltf's warnings concern only images, which litbake does not read
  std::vector<unsigned char> served;
  const bool serve = serve_bin_chunk(in, root, files, served);
  const unsigned char* glb = serve ? served.data() : in.data;
  const std::size_t glb_size = serve ? served.size() : in.size;
  const bool ok =
      in.glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, glb, static_cast<unsigned int>(glb_size), "")
             : loader.LoadASCIIFromString(&model, &err, &warn, in.json, static_cast<unsigned int>(in.json_size), "");
  // check_json covers what litbake reads; tinygltf also parses the rest.
  if (!ok) {
    const std::string first = err.substr(0, err.find('\n'));
    reject(first.empty() ? "tinygltf could not read the file (no reason given: a part litbake does not check, such "
                           "as a skin, camera or animation, is malformed)"
                         : "tinygltf could not read the file: " + detail::shorten(first, 100));
  }
  // A safety net under the checks above: tinygltf skips what it cannot parse.
  auto same = [&](const char* key, std::size_t got) {
    if (got != objects(root, key).size())
      reject(std::string("tinygltf read ") + num(got) + " " + key + " of the file's " + num(objects(root, key).size()));
  };
  same("buffers", model.buffers.size());
  same("bufferViews", model.bufferViews.size());
  same("accessors", model.accessors.size());
  same("meshes", model.meshes.size());
  same("nodes", model.nodes.size());
  same("scenes", model.scenes.size());
  same("materials", model.materials.size());
  const json& meshes = objects(root, "meshes");
  for (std::size_t i = 0; i < model.meshes.size(); ++i)
    if (model.meshes[i].primitives.size() != meshes[i]["primitives"].size())
      reject("tinygltf skipped a primitive of " + item("meshes", i));
  const json& buffers = objects(root, "buffers");
  for (std::size_t i = 0; i < model.buffers.size(); ++i)
    if (model.buffers[i].data.size() != buffers[i]["byteLength"].get<std::uint64_t>())
      reject("tinygltf read " + num(model.buffers[i].data.size()) + " bytes for " + item("buffers", i));
}

// ---- Stage 7: the node hierarchy ----

// glTF 2.0 spec, "Nodes and Hierarchy": "the node hierarchy MUST be a set of disjoint strict
// trees": a node has at most one parent and is not its own ancestor. Returns
// each node's parent (kNone for roots). O(nodes + children).
std::vector<std::size_t> check_forest(const tinygltf::Model& m) {
  const std::size_t n = m.nodes.size();
  std::vector<std::size_t> parent(n, kNone);
  for (std::size_t p = 0; p < n; ++p)
    for (int ci : m.nodes[p].children) {
      const std::size_t c = std::size_t(ci);
      if (c == p) reject(item("nodes", p) + ".children: lists the node itself");
      if (parent[c] == p) reject(item("nodes", p) + ".children: lists node " + num(c) + " twice");
      if (parent[c] != kNone)
        reject("node " + num(c) + " is a child of both nodes[" + num(parent[c]) + "] and nodes[" + num(p) +
               "] (glTF 2.0 nodes form disjoint trees)");
      parent[c] = p;
    }
  // With one parent each, a cycle is a walk up the parents that comes back.
  std::vector<char> state(n, 0);  // 0 not seen, 1 on the walk, 2 leads to a root
  for (std::size_t s = 0; s < n; ++s) {
    std::size_t x = s;
    while (x != kNone && state[x] == 0) {
      state[x] = 1;
      x = parent[x];
    }
    if (x != kNone && state[x] == 1) reject(item("nodes", x) + " is its own ancestor (its children form a cycle)");
    for (x = s; x != kNone && state[x] == 1; x = parent[x]) state[x] = 2;
  }
  return parent;
}

// The roots whose trees are read: the default scene's; without `scene`, every
// scene's (each node once); without scenes, every node that has no parent.
std::vector<std::size_t> roots(const tinygltf::Model& m, const std::vector<std::size_t>& parent) {
  std::vector<std::size_t> out;
  std::vector<char> taken(m.nodes.size(), 0);
  auto take_scene = [&](std::size_t s, bool across_scenes) {
    std::vector<char> in_scene(m.nodes.size(), 0);
    for (int ni : m.scenes[s].nodes) {
      const std::size_t r = std::size_t(ni);
      if (parent[r] != kNone)
        reject(item("scenes", s) + ".nodes: node " + num(r) + " is a child of nodes[" + num(parent[r]) +
               "], not a root");
      if (in_scene[r]) reject(item("scenes", s) + ".nodes: lists node " + num(r) + " twice");
      in_scene[r] = 1;
      if (taken[r] && across_scenes) continue;
      taken[r] = 1;
      out.push_back(r);
    }
  };
  if (m.defaultScene >= 0) {
    take_scene(std::size_t(m.defaultScene), false);
  } else if (!m.scenes.empty()) {
    for (std::size_t s = 0; s < m.scenes.size(); ++s) take_scene(s, true);
  } else {
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
      if (parent[i] == kNone) out.push_back(i);
  }
  return out;
}

// A node's local transform: its matrix (column-major, as glm stores it), or
// translation * rotation * scale (glTF 2.0 spec, "Transformations"). The rotation is
// normalized; a matrix must be affine (last row 0 0 0 1).
glm::dmat4 local_transform(const tinygltf::Node& n, std::size_t index) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = n.matrix[std::size_t(i)];
    if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
      reject(item("nodes", index) + ".matrix: not affine (its last row is not 0 0 0 1)");
    return m;
  }
  glm::dmat4 m(1.0);
  if (n.translation.size() == 3)
    m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4) {
    const glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF stores x y z w
    const double len = glm::length(q);
    if (!(len > 0.0) || !std::isfinite(len)) reject(item("nodes", index) + ".rotation: not a rotation (length 0)");
    m *= glm::mat4_cast(q / len);
  }
  if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

struct Placement {
  std::size_t node = 0, mesh = 0;
  glm::dmat4 world{1.0};
};

// Every node with a mesh under `roots`, depth first with children in order,
// and its world transform (parent * local). A skinned mesh is read in its
// bind pose: the glTF 2.0 spec ("Skins") says the transform of a skinned mesh's
// node is ignored, and litbake does not pose joints.
std::vector<Placement> place_nodes(const tinygltf::Model& m, const std::vector<std::size_t>& roots) {
  std::vector<Placement> out;
  std::vector<std::pair<std::size_t, glm::dmat4>> stack;
  for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.emplace_back(*r, glm::dmat4(1.0));
  while (!stack.empty()) {
    const auto [ni, parent] = stack.back();
    stack.pop_back();
    const tinygltf::Node& n = m.nodes[ni];
    const glm::dmat4 world = parent * local_transform(n, ni);
    if (n.mesh >= 0) {
      if (n.extensions.count("EXT_mesh_gpu_instancing"))
        reject(item("nodes", ni) + " uses EXT_mesh_gpu_instancing, which litbake does not read");
      out.push_back({ni, std::size_t(n.mesh), n.skin >= 0 ? glm::dmat4(1.0) : world});
    }
    for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.emplace_back(std::size_t(*c), world);
  }
  return out;
}

// ---- Stage 8: accessors and counts ----

int components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;  // matrices: no attribute litbake reads is one
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    default:
      return "MAT4";
  }
}

const char* component_name(int c) {
  switch (c) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT";
    default:
      return "FLOAT";
  }
}

std::size_t component_size(int c) {
  switch (c) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    default:
      return 4;
  }
}

// Checks that `count` elements of `element` bytes, `stride` apart, starting
// `offset` bytes into bufferViews[view], fit it (glTF 2.0 spec, accessors' "Data Alignment":
// offset + stride * (count - 1) + element <= byteLength), by division, so no
// product can wrap. Returns the first element's address.
const unsigned char* fit(const tinygltf::Model& m, std::size_t view, std::uint64_t offset, std::uint64_t stride,
                         std::uint64_t count, std::uint64_t element, const std::string& where) {
  const tinygltf::BufferView& v = m.bufferViews[view];
  const std::uint64_t length = v.byteLength;
  if (stride == 0 || element == 0) reject(where + ": elements of no size");  // not reached: roles exclude matrices
  const bool fits = element <= length && offset <= length - element &&
                    (count <= 1 || (count - 1) <= (length - element - offset) / stride);
  if (!fits)
    reject(where + ": " + num(count) + " elements of " + num(element) + " bytes, " + num(stride) + " apart from byte " +
           num(offset) + ", do not fit bufferViews[" + num(view) + "] (" + num(length) + " bytes)");
  // check_buffer_views: the view lies inside its buffer, whose data tinygltf
  // read in full (parse_model).
  return m.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + offset;
}

// An accessor's elements as they lie in memory, checked.
struct Layout {
  std::size_t accessor = 0;
  const unsigned char* data = nullptr;                     // nullptr: no bufferView (every element zero)
  std::size_t stride = 0, count = 0, comps = 0, size = 0;  // size: of a component
  int type = 0;                                            // component type
  bool normalized = false;
  // Sparse substitution (glTF 2.0 spec, "Sparse Accessors"): `sparse` indices, strictly
  // increasing, and their values, both tightly packed.
  std::size_t sparse = 0;
  const unsigned char* sparse_indices = nullptr;
  int sparse_index_type = 0;
  const unsigned char* sparse_values = nullptr;
};

Layout layout(const tinygltf::Model& m, std::size_t ai) {
  const tinygltf::Accessor& a = m.accessors[ai];
  const std::string where = item("accessors", ai);
  Layout l;
  l.accessor = ai;
  l.count = a.count;
  l.comps = std::size_t(components(a.type));
  l.type = a.componentType;
  l.size = component_size(a.componentType);
  l.normalized = a.normalized;
  const std::uint64_t element = std::uint64_t(l.size) * l.comps;
  if (a.bufferView >= 0) {
    const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
    l.stride = v.byteStride ? v.byteStride : std::size_t(element);
    if (v.byteStride && v.byteStride < element)
      reject(where + ": bufferViews[" + num(std::size_t(a.bufferView)) + "].byteStride " + num(v.byteStride) +
             " is less than its " + num(element) + "-byte elements");
    // glTF 2.0 spec, accessors' "Data Alignment": offsets and strides are multiples of the component size.
    if (a.byteOffset % l.size != 0 || (v.byteOffset + a.byteOffset) % l.size != 0 || l.stride % l.size != 0)
      reject(where + ": not aligned to its " + num(l.size) + "-byte components (byteOffset " + num(a.byteOffset) +
             ", bufferView byteOffset " + num(v.byteOffset) + ", stride " + num(l.stride) + ")");
    l.data = fit(m, std::size_t(a.bufferView), a.byteOffset, l.stride, a.count, element, where);
  }
  if (a.sparse.isSparse) {
    l.sparse = std::size_t(a.sparse.count);
    l.sparse_index_type = a.sparse.indices.componentType;
    l.sparse_indices = fit(m, std::size_t(a.sparse.indices.bufferView), std::uint64_t(a.sparse.indices.byteOffset),
                           component_size(l.sparse_index_type), l.sparse, component_size(l.sparse_index_type),
                           where + ".sparse.indices");
    l.sparse_values = fit(m, std::size_t(a.sparse.values.bufferView), std::uint64_t(a.sparse.values.byteOffset),
                          element, l.sparse, element, where + ".sparse.values");
  }
  return l;
}

std::uint32_t raw_uint(const unsigned char* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// One component as a number; normalized integers as the glTF 2.0 spec
// decodes them (its normalization equations): signed n-bit c to
// max(c / (2^(n-1) - 1), -1), unsigned c / (2^n - 1).
double component_value(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return raw_uint(p, type);
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Calls put(element, pointer to its first component) for each sparse value,
// after checking its index (strictly increasing, below count).
template <class Put>
void each_sparse(const Layout& l, Put&& put) {
  const std::size_t isize = component_size(l.sparse_index_type), esize = l.size * l.comps;
  std::uint64_t previous = 0;
  for (std::size_t j = 0; j < l.sparse; ++j) {
    const std::uint32_t e = raw_uint(l.sparse_indices + isize * j, l.sparse_index_type);
    if (e >= l.count || (j > 0 && e <= previous))
      reject(item("accessors", l.accessor) + ".sparse.indices: index " + num(e) + " at " + num(j) +
             (e >= l.count ? " is not below count " + num(l.count) : " does not increase"));
    previous = e;
    put(std::size_t(e), l.sparse_values + esize * j);
  }
}

// The accessor's elements as `comps` floats each (fewer components than
// `comps`: the rest from `fill`).
std::vector<float> read_floats(const Layout& l, std::size_t comps, float fill) {
  std::vector<float> out(l.count * comps, fill);
  const std::size_t k_max = std::min(comps, l.comps);
  for (std::size_t i = 0; i < l.count; ++i)
    for (std::size_t k = 0; k < k_max; ++k)
      out[comps * i + k] =
          l.data ? float(component_value(l.data + l.stride * i + l.size * k, l.type, l.normalized)) : 0.0f;
  if (l.sparse)
    each_sparse(l, [&](std::size_t e, const unsigned char* p) {
      for (std::size_t k = 0; k < k_max; ++k)
        out[comps * e + k] = float(component_value(p + l.size * k, l.type, l.normalized));
    });
  return out;
}

std::vector<std::uint32_t> read_uints(const Layout& l) {
  std::vector<std::uint32_t> out(l.count, 0);
  if (l.data)
    for (std::size_t i = 0; i < l.count; ++i) out[i] = raw_uint(l.data + l.stride * i, l.type);
  if (l.sparse) each_sparse(l, [&](std::size_t e, const unsigned char* p) { out[e] = raw_uint(p, l.type); });
  return out;
}

enum class Role { position, normal, color, indices, texcoord, displacement };

// glTF 2.0 spec, "Meshes": the types of POSITION, NORMAL, COLOR_0,
// TEXCOORD_n, indices and morph targets' POSITION and NORMAL; with
// KHR_mesh_quantization, also its integer types of them.
void check_role(const tinygltf::Accessor& a, Role role, bool quantization, const std::string& where) {
  const int c = a.componentType;
  const bool f = c == TINYGLTF_COMPONENT_TYPE_FLOAT, n = a.normalized;
  const bool b = c == TINYGLTF_COMPONENT_TYPE_BYTE, ub = c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  const bool s = c == TINYGLTF_COMPONENT_TYPE_SHORT, us = c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  bool type_ok = false, comp_ok = false;
  const char* want = "";
  switch (role) {
    case Role::position:
      type_ok = a.type == TINYGLTF_TYPE_VEC3;
      comp_ok = f || (quantization && (b || ub || s || us));
      want = quantization ? "VEC3 of FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT" : "VEC3 of FLOAT";
      break;
    case Role::normal:
      type_ok = a.type == TINYGLTF_TYPE_VEC3;
      comp_ok = f || (quantization && n && (b || s));
      want = quantization ? "VEC3 of FLOAT or normalized BYTE or SHORT" : "VEC3 of FLOAT";
      break;
    case Role::color:
      type_ok = a.type == TINYGLTF_TYPE_VEC3 || a.type == TINYGLTF_TYPE_VEC4;
      comp_ok = f || (n && (ub || us));
      want = "VEC3 or VEC4 of FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
      break;
    case Role::indices:
      type_ok = a.type == TINYGLTF_TYPE_SCALAR;
      comp_ok = !n && (ub || us || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
      want = "SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized";
      break;
    case Role::texcoord:
      type_ok = a.type == TINYGLTF_TYPE_VEC2;
      comp_ok = f || (n && (ub || us)) || (quantization && (b || ub || s || us));
      want = quantization ? "VEC2 of FLOAT, BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT"
                          : "VEC2 of FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT";
      break;
    case Role::displacement:
      type_ok = a.type == TINYGLTF_TYPE_VEC3;
      comp_ok = f || (quantization && (b || s));
      want = quantization ? "VEC3 of FLOAT, BYTE or SHORT" : "VEC3 of FLOAT";
      break;
  }
  if (!type_ok || !comp_ok)
    reject(where + " is " + type_name(a.type) + " of " + (n ? "normalized " : "") + component_name(c) + ", not " +
           want);
}

struct PrimitivePlan {
  std::size_t position = kNone, normal = kNone, color = kNone, indices = kNone;  // accessors
  std::size_t texcoord = kNone;  // TEXCOORD_n of its material's base colour texture
  // Morph targets' POSITION and NORMAL accessors (kNone where a target has none).
  std::vector<std::size_t> target_position, target_normal;
  int mode = TINYGLTF_MODE_TRIANGLES;
  std::size_t vertices = 0, elements = 0;  // POSITION count; indices (or vertices) the mode reads
  std::size_t triangles = 0, skipped = 0;  // triangles made; points or lines skipped
  std::size_t vertex_set = 0;              // which of the mesh's distinct attribute sets
  std::int32_t material = -1;
};

struct MeshPlan {
  bool planned = false;
  std::vector<PrimitivePlan> primitives;
  std::size_t vertex_sets = 0;
  std::uint64_t vertices = 0, triangles = 0, skipped = 0;
  bool colors = false, normals = false, texcoords = false;
};

std::string primitive_name(std::size_t mesh, std::size_t k) { return item(item("meshes", mesh) + ".primitives", k); }

// The accessor of attribute `name` of primitive `p` (kNone if absent),
// checked for `role`.
std::size_t attribute_of(const tinygltf::Model& m, const std::map<std::string, int>& attributes, const std::string& name,
                         Role role, bool quantization, const std::string& where) {
  const auto it = attributes.find(name);
  if (it == attributes.end()) return kNone;
  const std::size_t ai = std::size_t(it->second);
  check_role(m.accessors[ai], role, quantization, where + "." + name + " (" + item("accessors", ai) + ")");
  return ai;
}

// The accessors a primitive's vertices and triangles are read from, checked:
// POSITION, NORMAL, COLOR_0, the TEXCOORD_n its material's base colour
// texture reads (`texcoord_set`, -1 for none), the morph targets' POSITION
// and NORMAL, the indices; every one of them fits its buffer view.
void plan_accessors(const tinygltf::Model& m, const tinygltf::Primitive& p, int texcoord_set, bool quantization,
                    const std::string& where, PrimitivePlan& pp) {
  const std::string aw = where + ".attributes";
  pp.position = attribute_of(m, p.attributes, "POSITION", Role::position, quantization, aw);
  if (pp.position == kNone) reject(where + ": no POSITION");
  pp.normal = attribute_of(m, p.attributes, "NORMAL", Role::normal, quantization, aw);
  pp.color = attribute_of(m, p.attributes, "COLOR_0", Role::color, quantization, aw);
  if (texcoord_set >= 0)
    pp.texcoord = attribute_of(m, p.attributes, "TEXCOORD_" + std::to_string(texcoord_set), Role::texcoord,
                               quantization, aw);
  for (std::size_t t = 0; t < p.targets.size(); ++t) {
    const std::string tw = item(where + ".targets", t);
    pp.target_position.push_back(attribute_of(m, p.targets[t], "POSITION", Role::displacement, quantization, tw));
    pp.target_normal.push_back(attribute_of(m, p.targets[t], "NORMAL", Role::displacement, quantization, tw));
  }
  if (p.indices >= 0) {
    pp.indices = std::size_t(p.indices);
    check_role(m.accessors[pp.indices], Role::indices, false,
               where + ".indices (" + item("accessors", pp.indices) + ")");
  }
  // Every attribute, for the writer that copies them (gltf_asset_write.cpp).
  std::vector<std::size_t> used{pp.indices};
  for (const auto& [name, ai] : p.attributes) used.push_back(std::size_t(ai));
  for (const auto& target : p.targets)
    for (const auto& [name, ai] : target) used.push_back(std::size_t(ai));
  for (std::size_t ai : used) {
    if (ai == kNone) continue;
    const tinygltf::Accessor& a = m.accessors[ai];
    layout(m, ai);  // rejects what does not fit
    if (ai != pp.indices && a.count != m.accessors[pp.position].count)
      reject(where + ": " + item("accessors", ai) + " has " + num(a.count) + " elements, POSITION has " +
             num(m.accessors[pp.position].count));
  }
}

// A primitive's accessors checked and its counts (glTF 2.0 spec, "Meshes",
// topology types: p_i for each mode).
PrimitivePlan plan_primitive(const tinygltf::Model& m, std::size_t mesh, std::size_t k, bool quantization,
                             const std::vector<NamedMaterial>& materials) {
  const tinygltf::Primitive& p = m.meshes[mesh].primitives[k];
  const std::string where = primitive_name(mesh, k);
  PrimitivePlan pp;
  pp.mode = p.mode;
  pp.material = p.material;
  const bool textured = p.material >= 0 && materials[std::size_t(p.material)].diffuse_texture;
  plan_accessors(m, p, textured ? materials[std::size_t(p.material)].diffuse_texture->texcoord : -1, quantization,
                 where, pp);
  const std::size_t targets = p.targets.size(), weights = m.meshes[mesh].weights.size();
  if (weights != 0 && weights != targets)
    reject(item("meshes", mesh) + ".weights: " + num(weights) + " weights, " + where + " has " + num(targets) +
           " morph targets");
  pp.vertices = m.accessors[pp.position].count;
  const std::size_t n = pp.elements = pp.indices == kNone ? pp.vertices : m.accessors[pp.indices].count;
  const char* mode_names[] = {"POINTS",    "LINES",          "LINE_LOOP",   "LINE_STRIP",
                              "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
  auto at_least = [&](std::size_t min) {
    if (n < min)
      reject(where + ": " + mode_names[pp.mode] + " with " + num(n) + " vertices (at least " + num(min) + ")");
  };
  switch (pp.mode) {
    case TINYGLTF_MODE_POINTS:
      pp.skipped = n;
      break;
    case TINYGLTF_MODE_LINE:
      if (n % 2 != 0) reject(where + ": LINES with " + num(n) + " vertices, not a multiple of 2");
      pp.skipped = n / 2;
      break;
    case TINYGLTF_MODE_LINE_LOOP:
      at_least(2);
      pp.skipped = n;
      break;
    case TINYGLTF_MODE_LINE_STRIP:
      at_least(2);
      pp.skipped = n - 1;
      break;
    case TINYGLTF_MODE_TRIANGLES:
      if (n % 3 != 0) reject(where + ": TRIANGLES with " + num(n) + " vertices, not a multiple of 3");
      pp.triangles = n / 3;
      break;
    default:
      at_least(3);
      pp.triangles = n - 2;
      break;  // TRIANGLE_STRIP, TRIANGLE_FAN
  }
  return pp;
}

std::uint64_t add_sat(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  return __builtin_add_overflow(a, b, &r) ? std::numeric_limits<std::uint64_t>::max() : r;
}

// Plans each placed mesh once; primitives of a mesh that share POSITION,
// NORMAL, COLOR_0 and the TEXCOORD_n they read, without morph targets,
// share their vertices.
void plan_mesh(const tinygltf::Model& m, std::size_t mesh, bool quantization, const std::vector<NamedMaterial>& materials,
               MeshPlan& mp) {
  std::map<std::array<std::size_t, 5>, std::size_t> sets;
  for (std::size_t k = 0; k < m.meshes[mesh].primitives.size(); ++k) {
    PrimitivePlan pp = plan_primitive(m, mesh, k, quantization, materials);
    const std::size_t own = pp.target_position.empty() ? kNone : k;
    const auto [it, added] =
        sets.emplace(std::array<std::size_t, 5>{pp.position, pp.normal, pp.color, pp.texcoord, own}, sets.size());
    pp.vertex_set = it->second;
    if (added) mp.vertices = add_sat(mp.vertices, pp.vertices);
    mp.triangles = add_sat(mp.triangles, pp.triangles);
    mp.skipped = add_sat(mp.skipped, pp.skipped);
    mp.colors |= pp.color != kNone;
    mp.normals |= pp.normal != kNone;
    mp.texcoords |= pp.texcoord != kNone;
    mp.primitives.push_back(pp);
  }
  mp.vertex_sets = sets.size();
  mp.planned = true;
}

// ---- Stage 9: into the Mesh ----

struct Emit {
  bool colors = false, normals = false, materials = false, texcoords = false;
  std::vector<std::uint32_t> vertex_normal;  // normal record of each vertex, or kNoNormal
  std::uint32_t record = 0;                  // the next face record (triangle) number
};

// glTF 2.0 spec, "Meshes", topology types: triangle i of a strip is
// (v_i, v_{i+1+i%2}, v_{i+2-i%2}), of a fan (v_{i+1}, v_{i+2}, v_0).
std::array<std::uint32_t, 3> corners(int mode, const std::vector<std::uint32_t>& v, std::size_t i) {
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) return {v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]};
  if (mode == TINYGLTF_MODE_TRIANGLE_FAN) return {v[i + 1], v[i + 2], v[0]};
  return {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
}

// An attribute's elements with the morph targets' displacements added at
// `weights` (glTF 2.0 spec, "Morph Targets": the base plus the weighted sum
// of the targets; a target without the attribute displaces nothing), in
// double: 3 per vertex.
std::vector<double> morphed(const tinygltf::Model& m, std::size_t base, const std::vector<std::size_t>& targets,
                            const std::vector<double>& weights, const std::string& where) {
  const std::vector<float> b = read_floats(layout(m, base), 3, 0.0f);
  std::vector<double> out(b.begin(), b.end());
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!std::isfinite(out[i]))
      reject(where + " (" + item("accessors", base) + "): element " + num(i / 3) + " is not finite");
  for (std::size_t t = 0; t < targets.size() && t < weights.size(); ++t) {
    if (targets[t] == kNone || weights[t] == 0.0) continue;
    const std::vector<float> d = read_floats(layout(m, targets[t]), 3, 0.0f);
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(d[i]))
        reject(item("accessors", targets[t]) + " (a morph target of " + where + "): element " + num(i / 3) +
               " is not finite");
      out[i] += weights[t] * double(d[i]);
    }
  }
  return out;
}

// Dense: every element in its buffer view (no sparse substitution), read
// straight into the Mesh in parallel slices by the fast paths below, which
// give the values and messages of the element-by-element reading.
bool dense(const Layout& l) { return l.data && !l.sparse; }

// Element i's first `k_max` components as read_floats reads them.
void element_floats(const Layout& l, std::size_t i, std::size_t k_max, float* out) {
  for (std::size_t k = 0; k < k_max; ++k)
    out[k] = float(component_value(l.data + l.stride * i + l.size * k, l.type, l.normalized));
}

// emit_positions of a dense POSITION without morph targets: the checks of
// morphed (every element finite) first, then the transform's.
void emit_positions_dense(const Layout& l, const PrimitivePlan& pp, const glm::dmat4& world, Mesh& out,
                          const std::string& where) {
  const std::size_t at = out.positions.size(), n = pp.vertices;
  out.positions.resize(at + 3 * n);
  std::atomic<std::size_t> not_finite{n}, out_of_range{n};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      float p[3];
      element_floats(l, i, 3, p);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        detail::keep_least(not_finite, i);
        return;
      }
      const glm::dvec4 q = world * glm::dvec4(double(p[0]), double(p[1]), double(p[2]), 1.0);
      float* o = &out.positions[at + 3 * i];
      o[0] = float(q.x), o[1] = float(q.y), o[2] = float(q.z);
      if (!std::isfinite(o[0]) || !std::isfinite(o[1]) || !std::isfinite(o[2])) detail::keep_least(out_of_range, i);
    }
  });
  if (const std::size_t i = not_finite.load(); i < n)
    reject(where + ".attributes.POSITION (" + item("accessors", pp.position) + "): element " + num(i) +
           " is not finite");
  if (const std::size_t i = out_of_range.load(); i < n)
    reject(where + ": its node transform puts vertex " + num(i) + " outside float range");
}

// Positions placed by `world`, the morph targets applied first.
void emit_positions(const tinygltf::Model& m, const PrimitivePlan& pp, const glm::dmat4& world,
                    const std::vector<double>& weights, Mesh& out, const std::string& where) {
  if (const Layout l = layout(m, pp.position); pp.target_position.empty() && dense(l))
    return emit_positions_dense(l, pp, world, out, where);
  const std::vector<double> pos = morphed(m, pp.position, pp.target_position, weights, where + ".attributes.POSITION");
  for (std::size_t i = 0; i < pp.vertices; ++i) {
    const glm::dvec4 q = world * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
    const float x = float(q.x), y = float(q.y), z = float(q.z);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      reject(where + (pp.target_position.empty() ? ": its node transform puts vertex "
                                                 : ": its node transform and morph targets put vertex ") +
             num(i) + " outside float range");
    out.positions.insert(out.positions.end(), {x, y, z});
  }
}

// Normals, morphed, placed by the inverse transpose of `world` (as det *
// inverse transpose, the cofactor matrix, times the sign of det, which is
// defined for singular transforms too) and renormalized.
void emit_normals(const tinygltf::Model& m, const PrimitivePlan& pp, const glm::dmat4& world,
                  const std::vector<double>& weights, Emit& st, Mesh& out, const std::string& where) {
  if (pp.normal == kNone) {
    st.vertex_normal.insert(st.vertex_normal.end(), pp.vertices, kNoNormal);
    return;
  }
  const glm::dmat3 a(world);
  const double sign = glm::determinant(a) < 0.0 ? -1.0 : 1.0;
  const glm::dmat3 cof(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
  const std::vector<double> nrm = morphed(m, pp.normal, pp.target_normal, weights, where + ".attributes.NORMAL");
  for (std::size_t i = 0; i < pp.vertices; ++i) {
    glm::dvec3 n = sign * (cof * glm::dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]));
    const double len = glm::length(n);
    if (len > 0.0 && std::isfinite(len)) n /= len;  // otherwise kept: an unusable normal, counted
    st.vertex_normal.push_back(std::uint32_t(out.normals.size() / 3));
    out.normals.insert(out.normals.end(), {float(n.x), float(n.y), float(n.z)});
  }
}

// emit_colors of a dense COLOR_0: linear_to_srgb of each of 256 values
// looked up for unsigned bytes, computed for the other types.
void emit_colors_dense(const Layout& l, const PrimitivePlan& pp, Mesh& out, const std::string& where) {
  std::array<float, 256> byte_srgb{};
  const bool bytes = l.type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && l.normalized;
  if (bytes)
    for (unsigned b = 0; b < 256; ++b) {
      const unsigned char c[4] = {static_cast<unsigned char>(b), 0, 0, 0};
      byte_srgb[b] = linear_to_srgb(float(component_value(c, l.type, true)));
    }
  const std::size_t at = out.colors.size(), n = pp.vertices, k_max = std::min<std::size_t>(4, l.comps);
  out.colors.resize(at + 4 * n);
  const std::size_t bad = detail::first_failing(n, 1 << 14, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      float c[4] = {1.0f, 1.0f, 1.0f, 1.0f};  // read_floats' fill: VEC3 colours are opaque
      element_floats(l, i, k_max, c);
      if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]) || !std::isfinite(c[3])) return i;
      float* o = &out.colors[at + 4 * i];
      for (std::size_t k = 0; k < 3; ++k)
        o[k] = bytes ? byte_srgb[l.data[l.stride * i + k]] : linear_to_srgb(c[k]);
      o[3] = std::clamp(c[3], 0.0f, 1.0f);
    }
    return e;
  });
  if (bad < n)
    reject(where + ".attributes.COLOR_0 (" + item("accessors", pp.color) + "): element " + num(bad) + " is not finite");
}

// COLOR_0 from linear to display values; white where the primitive has none.
void emit_colors(const tinygltf::Model& m, const PrimitivePlan& pp, Mesh& out, const std::string& where) {
  if (pp.color == kNone) {
    out.colors.insert(out.colors.end(), 4 * pp.vertices, 1.0f);  // glTF: no COLOR_0 is white
    return;
  }
  if (const Layout l = layout(m, pp.color); dense(l)) return emit_colors_dense(l, pp, out, where);
  const std::vector<float> c = read_floats(layout(m, pp.color), 4, 1.0f);
  for (std::size_t i = 0; i < 4 * pp.vertices; ++i)
    if (!std::isfinite(c[i]))
      reject(where + ".attributes.COLOR_0 (" + item("accessors", pp.color) + "): element " + num(i / 4) +
             " is not finite");
  for (std::size_t i = 0; i < pp.vertices; ++i)
    out.colors.insert(out.colors.end(), {linear_to_srgb(c[4 * i]), linear_to_srgb(c[4 * i + 1]),
                                         linear_to_srgb(c[4 * i + 2]), std::clamp(c[4 * i + 3], 0.0f, 1.0f)});
}

// The TEXCOORD_n the primitive's base colour texture reads, as Mesh::texcoords
// holds them (gltf_to_texcoord); (0, 0) where it has none.
void emit_texcoords(const tinygltf::Model& m, const PrimitivePlan& pp, Mesh& out, const std::string& where) {
  if (pp.texcoord == kNone) {
    out.texcoords.insert(out.texcoords.end(), 2 * pp.vertices, 0.0f);
    return;
  }
  const std::vector<float> uv = read_floats(layout(m, pp.texcoord), 2, 0.0f);
  for (std::size_t i = 0; i < pp.vertices; ++i) {
    if (!std::isfinite(uv[2 * i]) || !std::isfinite(uv[2 * i + 1]))
      reject(where + ": texture coordinates (" + item("accessors", pp.texcoord) + ") element " + num(i) +
             " are not finite");
    const glm::vec2 t = gltf_to_texcoord(glm::vec2(uv[2 * i], uv[2 * i + 1]));
    out.texcoords.insert(out.texcoords.end(), {t.x, t.y});
  }
}

// One vertex set's vertices at a node's `world` transform and morph `weights`.
void emit_vertices(const tinygltf::Model& m, const PrimitivePlan& pp, const glm::dmat4& world,
                   const std::vector<double>& weights, Emit& st, Mesh& out, const std::string& where) {
  emit_positions(m, pp, world, weights, out, where);
  if (st.normals) emit_normals(m, pp, world, weights, st, out, where);
  if (st.colors) emit_colors(m, pp, out, where);
  if (st.texcoords) emit_texcoords(m, pp, out, where);
}

// The largest value of the index type `type`, which glTF 2.0 does not allow
// ("Meshes": the primitive restart value of graphics APIs).
std::uint32_t restart_value(int type) {
  return type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 0xffu
         : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 0xffffu
                                                          : 0xffffffffu;
}

// Why index element `i` (value `v`) of the primitive cannot be read, or "".
std::string index_problem(const PrimitivePlan& pp, int type, std::size_t i, std::uint32_t v, const std::string& where) {
  if (v == restart_value(type))
    return where + ".indices (" + item("accessors", pp.indices) + "): element " + num(i) + " is " + num(v) +
           ", the primitive restart value, which glTF 2.0 does not allow";
  if (v >= pp.vertices)
    return where + ".indices (" + item("accessors", pp.indices) + "): element " + num(i) + " is " + num(v) +
           ", but POSITION has " + num(pp.vertices) + " vertices";
  return "";
}

// emit_triangles of TRIANGLES with dense indices: each index checked, in
// element order, and the triangles written in parallel slices.
void emit_triangles_dense(const Layout& il, const PrimitivePlan& pp, std::size_t base, bool mirror, Emit& st,
                          Mesh& out, const std::string& where) {
  const std::size_t n = pp.triangles, t0 = out.triangle_count();
  const std::uint32_t restart = restart_value(il.type);
  out.triangles.resize(3 * (t0 + n));
  out.triangle_source.resize(t0 + n);
  if (st.materials) out.triangle_material.resize(t0 + n, pp.material);
  std::atomic<std::size_t> repeated{0};
  const std::size_t bad = detail::first_failing(3 * n, 3 << 14, [&](std::size_t b, std::size_t e) {
    std::size_t slice_repeated = 0;
    for (std::size_t t = b / 3; t < e / 3; ++t) {
      std::uint32_t c[3];
      for (std::size_t k = 0; k < 3; ++k) {
        c[k] = raw_uint(il.data + il.stride * (3 * t + k), il.type);
        if (c[k] == restart || c[k] >= pp.vertices) return 3 * t + k;
        c[k] = std::uint32_t(base + c[k]);
      }
      if (mirror) std::swap(c[1], c[2]);
      std::copy(c, c + 3, &out.triangles[3 * (t0 + t)]);
      slice_repeated += detail::has_repeated_index(c, 3);
      out.triangle_source[t0 + t] = std::uint32_t(st.record + t);
    }
    repeated += slice_repeated;
    return e;
  });
  if (bad < 3 * n) reject(index_problem(pp, il.type, bad, raw_uint(il.data + il.stride * bad, il.type), where));
  out.counts.file_faces += n;
  out.counts.repeated_index_faces += repeated.load();
  st.record += std::uint32_t(n);
}

// A primitive's triangles over its vertices at `base`; a mirroring transform
// (det < 0) reverses each triangle so front faces stay front.
void emit_triangles(const tinygltf::Model& m, const PrimitivePlan& pp, std::size_t base, bool mirror, Emit& st,
                    Mesh& out, const std::string& where) {
  out.counts.skipped_elements += pp.skipped;
  if (pp.triangles == 0) return;  // points and lines: counted, their indices not read
  if (pp.indices != kNone && pp.mode == TINYGLTF_MODE_TRIANGLES)
    if (const Layout il = layout(m, pp.indices); dense(il)) return emit_triangles_dense(il, pp, base, mirror, st, out, where);
  std::vector<std::uint32_t> v;
  if (pp.indices == kNone) {
    v.resize(pp.vertices);
    for (std::size_t i = 0; i < pp.vertices; ++i) v[i] = std::uint32_t(i);
  } else {
    const Layout il = layout(m, pp.indices);
    v = read_uints(il);
    // glTF 2.0 spec, "Meshes": indices never hold the largest value of their
    // type (the primitive restart value of graphics APIs).
    for (std::size_t i = 0; i < v.size(); ++i)
      if (std::string why = index_problem(pp, il.type, i, v[i], where); !why.empty()) reject(why);
  }
  for (std::size_t t = 0; t < pp.triangles; ++t) {
    std::array<std::uint32_t, 3> c = corners(pp.mode, v, t);
    if (mirror) std::swap(c[1], c[2]);
    for (std::uint32_t& x : c) x = std::uint32_t(base + x);
    ++out.counts.file_faces;
    detail::count_face(c.data(), 3, out.counts);
    out.triangles.insert(out.triangles.end(), c.begin(), c.end());
    out.triangle_source.push_back(st.record++);
    if (st.materials) out.triangle_material.push_back(pp.material);
  }
}

// The file's JSON, buffers and images, checked and parsed (stages 1 to 6).
struct Parsed {
  Input in;
  json root;
  Facts facts;
  BufferFiles files;
  std::vector<GltfImage> images;
  tinygltf::Model model;
  std::vector<std::size_t> decoded_views;  // GltfAsset::decoded_views
};

// Removes extension `name` from `object`'s extensions (and the extensions
// object where it is left empty).
void erase_extension(json& object, const char* name) {
  const auto it = object.find("extensions");
  if (it == object.end() || !it->is_object()) return;
  it->erase(name);
  if (it->empty()) object.erase(it);
}

// A decoded float accessor's min and max set to the values it holds: a
// codec's quantization (meshopt's EXPONENTIAL filter, Draco's position
// quantization) can move them past the bounds the file declares, and an
// output must declare the values it holds (glTF 2.0 spec, "Accessors
// Bounds"). Integer accessors keep theirs.
void decoded_bounds(const tinygltf::Model& model, std::size_t ai, json& accessor) {
  if (!accessor.contains("min") && !accessor.contains("max")) return;
  const Layout l = layout(model, ai);
  if (l.type != TINYGLTF_COMPONENT_TYPE_FLOAT || !l.data || l.sparse || l.count == 0) return;
  std::vector<float> lo(l.comps, std::numeric_limits<float>::infinity()), hi(l.comps, -lo[0]);
  for (std::size_t e = 0; e < l.count; ++e)
    for (std::size_t k = 0; k < l.comps; ++k) {
      float v;
      std::memcpy(&v, l.data + e * l.stride + 4 * k, 4);
      lo[k] = std::min(lo[k], v);
      hi[k] = std::max(hi[k], v);
    }
  if (accessor.contains("min")) accessor["min"] = std::vector<double>(lo.begin(), lo.end());
  if (accessor.contains("max")) accessor["max"] = std::vector<double>(hi.begin(), hi.end());
}

// The document brought in line with the model decompress_gltf decoded, so
// that the writer, which copies the document and the model's buffers, writes
// the decoded data uncompressed: the extensions taken off the buffer views,
// buffers and primitives and out of extensionsUsed / extensionsRequired; the
// buffers and buffer views the Draco data was decoded into appended, and the
// accessors it filled pointed at them.
void match_decoded(const detail::Compressed& c, const tinygltf::Model& model, json& root) {
  const char* names[] = {"EXT_meshopt_compression", "KHR_draco_mesh_compression"};
  for (const detail::MeshoptView& v : c.views) erase_extension(root["bufferViews"][v.view], names[0]);
  if (root.contains("buffers"))
    for (json& b : root["buffers"]) erase_extension(b, names[0]);
  for (const detail::DracoPrimitive& d : c.draco) erase_extension(root["meshes"][d.mesh]["primitives"][d.primitive], names[1]);
  for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
    if (!root.contains(key)) continue;
    json kept = json::array();
    for (const json& n : root[key])
      if (n != names[0] && n != names[1]) kept.push_back(n);
    if (kept.empty()) root.erase(key); else root[key] = std::move(kept);
  }
  const std::size_t views = root.contains("bufferViews") ? root["bufferViews"].size() : 0;
  for (std::size_t b = root.contains("buffers") ? root["buffers"].size() : 0; b < model.buffers.size(); ++b)
    root["buffers"].push_back({{"byteLength", model.buffers[b].data.size()}});
  for (std::size_t i = views; i < model.bufferViews.size(); ++i) {
    const tinygltf::BufferView& v = model.bufferViews[i];
    json view = {{"buffer", v.buffer}, {"byteOffset", v.byteOffset}, {"byteLength", v.byteLength}};
    if (v.byteStride) view["byteStride"] = v.byteStride;
    if (v.target) view["target"] = v.target;
    root["bufferViews"].push_back(std::move(view));
  }
  std::set<int> decoded;
  for (const detail::MeshoptView& v : c.views) decoded.insert(int(v.view));
  for (std::size_t a = 0; a < model.accessors.size(); ++a) {
    const int view = model.accessors[a].bufferView;
    if (view >= 0 && std::size_t(view) >= views) {
      root["accessors"][a]["bufferView"] = view;
      root["accessors"][a].erase("byteOffset");
    }
    if (view >= 0 && (std::size_t(view) >= views || decoded.count(view))) decoded_bounds(model, a, root["accessors"][a]);
  }
}

void parse_file(const std::string& path, Parsed& p, Warnings& warnings, const LoadLimits& limits) {
  read_document(path, p.in, p.root, p.facts);
  detail::Compressed compressed;
  if (std::string why = detail::check_compressed(p.root, p.in.glb, compressed); !why.empty()) reject(why);
  read_buffer_files(p.root, path, p.facts, limits, p.files);
  read_image_files(p.root, path, limits, p.files, p.images, warnings);
  if (compressed.stand_in.is_null()) {
    parse_model(p.in, p.root, p.files, p.images, p.model);
  } else {
    Input stand_in;
    stand_in.owned = detail::stand_in_file(compressed.stand_in, p.in.data, p.in.size, p.in.glb, p.in.json_size);
    own(stand_in);
    split_glb(stand_in);
    parse_model(stand_in, compressed.stand_in, p.files, p.images, p.model);
  }
  const std::uint64_t input_bytes = p.in.size + p.files.total;
  if (std::string why =
          detail::decompress_gltf(compressed, {input_bytes, kElementsPerByte * input_bytes, limits}, p.model);
      !why.empty())
    reject(why);
  match_decoded(compressed, p.model, p.root);
  for (const detail::DracoPrimitive& d : compressed.draco) p.decoded_views.push_back(d.view);
}

// Plans the placed meshes and refuses more than the limits allow; sets
// which arrays the Mesh has. Returns {vertices, triangles}.
std::array<std::uint64_t, 2> plan_placements(const Parsed& p, const std::vector<Placement>& placed,
                                             const std::vector<NamedMaterial>& materials, const LoadLimits& limits,
                                             std::vector<MeshPlan>& plans, Emit& st, Warnings& warnings) {
  std::uint64_t vertices = 0, triangles = 0;
  for (const Placement& pl : placed) {
    MeshPlan& mp = plans[pl.mesh];
    if (!mp.planned) plan_mesh(p.model, pl.mesh, p.facts.quantization, materials, mp);
    if (!p.model.nodes[pl.node].weights.empty() &&
        p.model.nodes[pl.node].weights.size() != mp.primitives[0].target_position.size())
      reject(item("nodes", pl.node) + ".weights: " + num(p.model.nodes[pl.node].weights.size()) + " weights, " +
             item("meshes", pl.mesh) + " has " + num(mp.primitives[0].target_position.size()) + " morph targets");
    vertices = add_sat(vertices, mp.vertices);
    triangles = add_sat(triangles, mp.triangles);
    st.colors |= mp.colors;
    st.normals |= mp.normals;
    st.texcoords |= mp.texcoords;
  }
  if (vertices > limits.max_vertices || vertices > std::numeric_limits<std::uint32_t>::max())
    reject("too many vertices (" + num(vertices) + ")");
  if (triangles > limits.max_faces) reject("too many faces (" + num(triangles) + ")");
  const std::uint64_t input = p.in.size + p.files.total;
  if (add_sat(vertices, triangles) / kElementsPerByte > input)
    reject("the nodes place " + num(vertices) + " vertices and " + num(triangles) + " triangles, more than " +
           num(kElementsPerByte) + " per byte of the file and its buffers (" + num(input) + " bytes)");
  std::map<std::size_t, std::vector<std::size_t>> nodes_of;
  for (const Placement& pl : placed) nodes_of[pl.mesh].push_back(pl.node);
  std::string shared;
  std::size_t copies = 0;
  for (const auto& [mesh, nodes] : nodes_of) {
    if (nodes.size() < 2) continue;
    shared += (shared.empty() ? "" : ", ") + item("meshes", mesh) + " by " + num(nodes.size());
    copies += nodes.size() - 1;
  }
  if (!shared.empty())
    warnings.push_back("meshes placed by several nodes (" + shared +
                       "): each placement is lit where it stands, and a glTF output writes " + num(copies) +
                       " more meshes, one per node");
  return {vertices, triangles};
}

// Stage 9 for every placement, in order, each lit primitive noted in `asset`
// (gltf_asset.h: where its vertices and triangles lie).
void emit_placements(const tinygltf::Model& model, const std::vector<Placement>& placed,
                     const std::vector<MeshPlan>& plans, Emit& st, Mesh& m, GltfAsset& asset) {
  for (const Placement& pl : placed) {
    const MeshPlan& mp = plans[pl.mesh];
    GltfPlacement gp;
    gp.node = pl.node;
    gp.mesh = pl.mesh;
    gp.linear = glm::dmat3(pl.world);
    gp.mirror = glm::determinant(gp.linear) < 0.0;
    const std::vector<double>& node_weights = model.nodes[pl.node].weights;
    const std::vector<double>& weights = node_weights.empty() ? model.meshes[pl.mesh].weights : node_weights;
    std::vector<std::size_t> base(mp.vertex_sets, kNone);
    for (std::size_t k = 0; k < mp.primitives.size(); ++k) {
      const PrimitivePlan& pp = mp.primitives[k];
      const std::string where = primitive_name(pl.mesh, k);
      if (base[pp.vertex_set] == kNone) {
        base[pp.vertex_set] = m.vertex_count();
        emit_vertices(model, pp, pl.world, weights, st, m, where);
      }
      const std::size_t first = m.triangle_count();
      emit_triangles(model, pp, base[pp.vertex_set], gp.mirror, st, m, where);
      if (pp.triangles > 0)
        gp.primitives.push_back(
            {k, std::uint32_t(base[pp.vertex_set]), std::uint32_t(pp.vertices), first, m.triangle_count() - first});
    }
    asset.placements.push_back(std::move(gp));
  }
}

// The Mesh's normals as the bake takes them (per vertex when every vertex
// has one, else per corner), the counts and the load's warnings.
void finish_mesh(const Emit& st, Mesh& m, Warnings& warnings) {
  m.counts.file_vertices = m.vertex_count();
  if (st.normals && m.normals.size() != m.positions.size()) {
    m.corner_normals.resize(m.triangles.size());
    for (std::size_t c = 0; c < m.triangles.size(); ++c) m.corner_normals[c] = st.vertex_normal[m.triangles[c]];
  }
  for (std::size_t i = 0; i < m.normals.size() / 3; ++i)
    if (!usable_normal(&m.normals[3 * i])) ++m.counts.invalid_normals;
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) +
                       " points/lines ignored (they have no area to light)");
}

void read_mesh(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  Parsed p;
  parse_file(path, p, warnings, limits);
  const tinygltf::Model& model = p.model;
  const std::vector<std::size_t> parent = check_forest(model);
  const std::vector<Placement> placed = place_nodes(model, roots(model, parent));

  Mesh m;
  m.materials = gltf_materials(p.root, p.images);
  std::vector<MeshPlan> plans(model.meshes.size());
  Emit st;
  const auto [vertices, triangles] = plan_placements(p, placed, m.materials, limits, plans, st, warnings);
  st.materials = !m.materials.empty();
  using detail::reserve_huge;
  reserve_huge(m.positions, std::size_t(3 * vertices));
  if (st.colors) reserve_huge(m.colors, std::size_t(4 * vertices));
  if (st.normals) reserve_huge(m.normals, std::size_t(3 * vertices)), st.vertex_normal.reserve(std::size_t(vertices));
  if (st.texcoords) reserve_huge(m.texcoords, std::size_t(2 * vertices));
  reserve_huge(m.triangles, std::size_t(3 * triangles));
  reserve_huge(m.triangle_source, std::size_t(triangles));
  if (st.materials) reserve_huge(m.triangle_material, std::size_t(triangles));
  auto asset = std::make_shared<GltfAsset>();
  emit_placements(model, placed, plans, st, m, *asset);
  finish_mesh(st, m, warnings);
  if (Status s = validate_mesh(m); !s) reject(s.message);
  warn_unapplied(p.root, asset->placements, warnings);

  m.read_files.push_back(path);
  m.read_files.insert(m.read_files.end(), p.files.paths.begin(), p.files.paths.end());
  asset->read_files = m.read_files;
  asset->buffers.resize(model.buffers.size());
  for (std::size_t i = 0; i < model.buffers.size(); ++i) asset->buffers[i] = std::move(p.model.buffers[i].data);
  asset->images = std::move(p.images);
  asset->vertex_count = m.vertex_count();
  asset->triangle_count = m.triangle_count();
  asset->document = std::move(p.root);
  asset->decoded_views = std::move(p.decoded_views);
  m.asset = std::move(asset);
  out = std::move(m);
}

}  // namespace

Status load_gltf(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = Mesh{};
  try {
    read_mesh(path, out, warnings, limits);
    return Status::success();
  } catch (const Reject& r) {
    out = Mesh{};
    return Status::error(r.message);
  } catch (const std::bad_alloc&) {
    out = Mesh{};
    return Status::error("out of memory while reading glTF");
  } catch (const std::exception&) {
    // nlohmann or tinygltf threw after the checks passed: their text is not
    // a message for the user.
    out = Mesh{};
    return Status::error("cannot read glTF: the JSON parser or tinygltf failed on it");
  }
}

namespace detail {

Status gltf_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files) {
  try {
    list_side_files(path, limits, files);
    return Status::success();
  } catch (const Reject& r) {
    return Status::error(r.message);
  } catch (const std::exception&) {
    return Status::error("cannot read glTF");
  }
}

}  // namespace detail

Status read_gltf(const std::string& path, BakedMesh& out, Warnings& warnings, const LoadLimits& limits) {
  out = BakedMesh{};
  Mesh m;
  if (Status s = load_gltf(path, m, warnings, limits); !s) return s;
  if (m.triangles.empty()) return Status::error("no triangles in the file");
  out.positions = std::move(m.positions);
  out.triangles = std::move(m.triangles);
  if (m.has_colors()) {
    out.colors = std::move(m.colors);
  } else {
    out.colors.assign(4 * out.vertex_count(), 0.8f);  // light grey, as load_for_render draws other formats
    for (std::size_t i = 0; i < out.vertex_count(); ++i) out.colors[4 * i + 3] = 1.0f;
  }
  return Status::success();
}

}  // namespace litbake

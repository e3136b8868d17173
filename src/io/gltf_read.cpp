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
#include "base/side_file.h"
#include "io/gltf_decompress.h"
#include "io/load_shared.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <array>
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

struct Input {
  std::vector<unsigned char> file;
  const char* json = nullptr;  // the JSON text: the whole .gltf, or a GLB's JSON chunk
  std::size_t json_size = 0;
  bool glb = false;
  bool has_bin = false;  // GLB with a BIN chunk
  std::uint64_t bin_size = 0;
};

void read_input(const std::string& path, Input& in) {
  Fd f;
  std::uint64_t size = 0;
  if (std::string why = open_regular(path, f, size); !why.empty())
    reject((f.fd < 0 ? "cannot open file: " : "cannot read file: ") + why);
  if (size == 0) reject("empty file");
  if (size > std::numeric_limits<std::uint32_t>::max()) reject("the file is 4 GiB or larger (tinygltf reads less)");
  if (std::string why = read_bytes(f, size, in.file); !why.empty()) reject("cannot read file: " + why);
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
  const std::vector<unsigned char>& f = in.file;
  const std::uint64_t n = f.size();
  in.glb = n >= 4 && std::memcmp(f.data(), "glTF", 4) == 0;
  if (!in.glb) {
    in.json = reinterpret_cast<const char*>(f.data());
    in.json_size = f.size();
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
  in.json = reinterpret_cast<const char*>(f.data() + 20);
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
    }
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
  }
}

void check_json(const json& root, const Input& in, Facts& facts) {
  if (!root.is_object()) reject("the JSON is not an object");
  const json* asset = find(root, "asset");
  if (!asset || !asset->is_object()) reject("asset: missing (glTF 2.0 files have asset.version)");
  const json* version = find(*asset, "version");
  if (!version || !version->is_string()) reject("asset.version: missing");
  const std::string& v = version->get_ref<const std::string&>();
  if (!starts_with(v, "2.")) reject("glTF " + detail::shorten(v) + " is not supported (litbake reads glTF 2.0)");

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

  const json& material_list = objects(root, "materials");
  for (std::size_t i = 0; i < material_list.size(); ++i) {
    const std::string where = item("materials", i);
    optional_string(material_list[i], "name", where);
    numbers(material_list[i], "emissiveFactor", where, 3, 0.0, 1.0);
    if (const json* pbr = optional_object(material_list[i], "pbrMetallicRoughness", where))
      numbers(*pbr, "baseColorFactor", where + ".pbrMetallicRoughness", 4, 0.0, 1.0);
  }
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

// The files read_buffer_files reads, and the image files the glTF names,
// by the same rule (those that exist), without reading any of them.
void list_side_files(const std::string& path, const LoadLimits& limits, std::vector<std::string>& files) {
  Input in;
  read_input(path, in);
  split_glb(in);
  const json root = parse_json(in);
  Facts facts;
  check_json(root, in, facts);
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

// litbake ignores textures: images are neither decoded nor kept.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

// ---- Stage 6: tinygltf ----

void parse_model(const Input& in, const json& root, BufferFiles& files, tinygltf::Model& model) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &files});
  loader.SetImageLoader(&skip_image, nullptr);
  std::string err, warn;  // tinygltf's warnings concern only images, which litbake does not read
  const bool ok =
      in.glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, in.file.data(),
                                           static_cast<unsigned int>(in.file.size()), "")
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

enum class Role { position, normal, color, indices };

// glTF 2.0 spec, "Meshes": the types of POSITION, NORMAL, COLOR_0 and indices; with
// KHR_mesh_quantization, also its integer POSITION and NORMAL types.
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
  }
  if (!type_ok || !comp_ok)
    reject(where + " is " + type_name(a.type) + " of " + (n ? "normalized " : "") + component_name(c) + ", not " +
           want);
}

struct PrimitivePlan {
  std::size_t position = kNone, normal = kNone, color = kNone, indices = kNone;  // accessors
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
  bool colors = false, normals = false;
};

std::string primitive_name(std::size_t mesh, std::size_t k) { return item(item("meshes", mesh) + ".primitives", k); }

// A primitive's accessors checked and its counts (glTF 2.0 spec, "Meshes",
// topology types: p_i for each mode).
PrimitivePlan plan_primitive(const tinygltf::Model& m, std::size_t mesh, std::size_t k, bool quantization) {
  const tinygltf::Primitive& p = m.meshes[mesh].primitives[k];
  const std::string where = primitive_name(mesh, k);
  PrimitivePlan pp;
  pp.mode = p.mode;
  pp.material = p.material;
  auto attribute = [&](const char* name, Role role) {
    const auto it = p.attributes.find(name);
    if (it == p.attributes.end()) return kNone;
    const std::size_t ai = std::size_t(it->second);
    check_role(m.accessors[ai], role, quantization, where + ".attributes." + name + " (" + item("accessors", ai) + ")");
    return ai;
  };
  pp.position = attribute("POSITION", Role::position);
  if (pp.position == kNone) reject(where + ": no POSITION");
  pp.normal = attribute("NORMAL", Role::normal);
  pp.color = attribute("COLOR_0", Role::color);
  if (p.indices >= 0) {
    pp.indices = std::size_t(p.indices);
    check_role(m.accessors[pp.indices], Role::indices, false,
               where + ".indices (" + item("accessors", pp.indices) + ")");
  }
  for (std::size_t ai : {pp.position, pp.normal, pp.color, pp.indices})
    if (ai != kNone) layout(m, ai);  // rejects what does not fit
  pp.vertices = m.accessors[pp.position].count;
  for (std::size_t ai : {pp.normal, pp.color})
    if (ai != kNone && m.accessors[ai].count != pp.vertices)
      reject(where + ": " + item("accessors", ai) + " has " + num(m.accessors[ai].count) + " elements, POSITION has " +
             num(pp.vertices));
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
// NORMAL and COLOR_0 share their vertices.
void plan_mesh(const tinygltf::Model& m, std::size_t mesh, bool quantization, MeshPlan& mp) {
  std::map<std::array<std::size_t, 3>, std::size_t> sets;
  for (std::size_t k = 0; k < m.meshes[mesh].primitives.size(); ++k) {
    PrimitivePlan pp = plan_primitive(m, mesh, k, quantization);
    const auto [it, added] = sets.emplace(std::array<std::size_t, 3>{pp.position, pp.normal, pp.color}, sets.size());
    pp.vertex_set = it->second;
    if (added) mp.vertices = add_sat(mp.vertices, pp.vertices);
    mp.triangles = add_sat(mp.triangles, pp.triangles);
    mp.skipped = add_sat(mp.skipped, pp.skipped);
    mp.colors |= pp.color != kNone;
    mp.normals |= pp.normal != kNone;
    mp.primitives.push_back(pp);
  }
  mp.vertex_sets = sets.size();
  mp.planned = true;
}

// ---- Stage 9: into the Mesh ----

struct Emit {
  bool colors = false, normals = false, materials = false;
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

// One vertex set's vertices: positions placed by `world`, normals by its
// inverse transpose (as det * inverse transpose, the cofactor matrix, times
// the sign of det, which is defined for singular transforms too) and
// renormalized, COLOR_0 from linear to display values.
void emit_vertices(const tinygltf::Model& m, const PrimitivePlan& pp, const glm::dmat4& world, Emit& st, Mesh& out,
                   const std::string& where) {
  const Layout pl = layout(m, pp.position);
  const std::vector<float> pos = read_floats(pl, 3, 0.0f);
  for (std::size_t i = 0; i < pp.vertices; ++i) {
    const glm::dvec3 p(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      reject(where + ".attributes.POSITION (" + item("accessors", pp.position) + "): element " + num(i) +
             " is not finite");
    const glm::dvec4 q = world * glm::dvec4(p, 1.0);
    const float x = float(q.x), y = float(q.y), z = float(q.z);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      reject(where + ": its node transform puts vertex " + num(i) + " outside float range");
    out.positions.insert(out.positions.end(), {x, y, z});
  }
  if (st.normals) {
    if (pp.normal == kNone) {
      st.vertex_normal.insert(st.vertex_normal.end(), pp.vertices, kNoNormal);
    } else {
      const glm::dmat3 a(world);
      const double sign = glm::determinant(a) < 0.0 ? -1.0 : 1.0;
      const glm::dmat3 cof(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
      const std::vector<float> nrm = read_floats(layout(m, pp.normal), 3, 0.0f);
      for (std::size_t i = 0; i < pp.vertices; ++i) {
        glm::dvec3 n = sign * (cof * glm::dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]));
        const double len = glm::length(n);
        if (len > 0.0 && std::isfinite(len)) n /= len;  // otherwise kept: an unusable normal, counted
        st.vertex_normal.push_back(std::uint32_t(out.normals.size() / 3));
        out.normals.insert(out.normals.end(), {float(n.x), float(n.y), float(n.z)});
      }
    }
  }
  if (st.colors) {
    if (pp.color == kNone) {
      out.colors.insert(out.colors.end(), 4 * pp.vertices, 1.0f);  // glTF: no COLOR_0 is white
    } else {
      const std::vector<float> c = read_floats(layout(m, pp.color), 4, 1.0f);
      for (std::size_t i = 0; i < 4 * pp.vertices; ++i)
        if (!std::isfinite(c[i]))
          reject(where + ".attributes.COLOR_0 (" + item("accessors", pp.color) + "): element " + num(i / 4) +
                 " is not finite");
      for (std::size_t i = 0; i < pp.vertices; ++i)
        out.colors.insert(out.colors.end(), {linear_to_srgb(c[4 * i]), linear_to_srgb(c[4 * i + 1]),
                                             linear_to_srgb(c[4 * i + 2]), std::clamp(c[4 * i + 3], 0.0f, 1.0f)});
    }
  }
}

// A primitive's triangles over its vertices at `base`; a mirroring transform
// (det < 0) reverses each triangle so front faces stay front.
void emit_triangles(const tinygltf::Model& m, const PrimitivePlan& pp, std::size_t base, bool mirror, Emit& st,
                    Mesh& out, const std::string& where) {
  out.counts.skipped_elements += pp.skipped;
  if (pp.triangles == 0) return;  // points and lines: counted, their indices not read
  std::vector<std::uint32_t> v;
  if (pp.indices == kNone) {
    v.resize(pp.vertices);
    for (std::size_t i = 0; i < pp.vertices; ++i) v[i] = std::uint32_t(i);
  } else {
    const Layout il = layout(m, pp.indices);
    v = read_uints(il);
    // glTF 2.0 spec, "Meshes": indices never hold the largest value of their
    // type (the primitive restart value of graphics APIs).
    const std::uint32_t restart = il.type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 0xffu
                                  : il.type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 0xffffu
                                                                                      : 0xffffffffu;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i] == restart)
        reject(where + ".indices (" + item("accessors", pp.indices) + "): element " + num(i) + " is " + num(v[i]) +
               ", the primitive restart value, which glTF 2.0 does not allow");
      if (v[i] >= pp.vertices)
        reject(where + ".indices (" + item("accessors", pp.indices) + "): element " + num(i) + " is " + num(v[i]) +
               ", but POSITION has " + num(pp.vertices) + " vertices");
    }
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

// glTF materials in OpenGL terms: baseColorFactor (linear) as the diffuse
// and ambient colour in display values, its alpha as every term's alpha,
// emissiveFactor as the emission, no specular (metallic-roughness has no
// OpenGL counterpart; KHR_materials_unlit and textures are ignored).
std::vector<NamedMaterial> convert_materials(const tinygltf::Model& m) {
  std::vector<NamedMaterial> out;
  for (const tinygltf::Material& gm : m.materials) {
    NamedMaterial nm;
    nm.name = gm.name;
    const std::vector<double>& b = gm.pbrMetallicRoughness.baseColorFactor;  // tinygltf: [1, 1, 1, 1] when absent
    const float alpha = b.size() == 4 ? float(b[3]) : 1.0f;
    const glm::vec4 base = b.size() == 4 ? glm::vec4(linear_to_srgb(float(b[0])), linear_to_srgb(float(b[1])),
                                                     linear_to_srgb(float(b[2])), alpha)
                                         : glm::vec4(1.0f);
    nm.material.diffuse = nm.material.ambient = base;
    nm.material.specular = glm::vec4(0.0f, 0.0f, 0.0f, alpha);
    const std::vector<double>& e = gm.emissiveFactor;  // tinygltf: [0, 0, 0] when absent
    nm.material.emission = e.size() == 3 ? glm::vec4(linear_to_srgb(float(e[0])), linear_to_srgb(float(e[1])),
                                                     linear_to_srgb(float(e[2])), alpha)
                                         : glm::vec4(0.0f, 0.0f, 0.0f, alpha);
    nm.material.shininess = 0.0f;
    out.push_back(nm);
  }
  return out;
}

void read_mesh(const std::string& path, Mesh& out, Warnings& warnings, const LoadLimits& limits) {
  Input in;
  read_input(path, in);
  split_glb(in);
  const json root = parse_json(in);
  Facts facts;
  check_json(root, in, facts);
  detail::Compressed compressed;
  if (std::string why = detail::check_compressed(root, in.glb, compressed); !why.empty()) reject(why);
  BufferFiles files;
  read_buffer_files(root, path, facts, limits, files);
  tinygltf::Model model;
  if (compressed.stand_in.is_null()) {
    parse_model(in, root, files, model);
  } else {
    Input stand_in;
    stand_in.file = detail::stand_in_file(compressed.stand_in, in.file, in.glb, in.json_size);
    split_glb(stand_in);
    parse_model(stand_in, compressed.stand_in, files, model);
  }
  const std::uint64_t input_bytes = in.file.size() + files.total;
  if (std::string why = detail::decompress_gltf(compressed, {input_bytes, kElementsPerByte * input_bytes, limits}, model);
      !why.empty())
    reject(why);

  const std::vector<std::size_t> parent = check_forest(model);
  const std::vector<Placement> placed = place_nodes(model, roots(model, parent));

  std::vector<MeshPlan> plans(model.meshes.size());
  std::uint64_t vertices = 0, triangles = 0;
  Emit st;
  for (const Placement& pl : placed) {
    MeshPlan& mp = plans[pl.mesh];
    if (!mp.planned) plan_mesh(model, pl.mesh, facts.quantization, mp);
    vertices = add_sat(vertices, mp.vertices);
    triangles = add_sat(triangles, mp.triangles);
    st.colors |= mp.colors;
    st.normals |= mp.normals;
  }
  if (vertices > limits.max_vertices || vertices > std::numeric_limits<std::uint32_t>::max())
    reject("too many vertices (" + num(vertices) + ")");
  if (triangles > limits.max_faces) reject("too many faces (" + num(triangles) + ")");
  const std::uint64_t input = in.file.size() + files.total;
  if (add_sat(vertices, triangles) / kElementsPerByte > input)
    reject("the nodes place " + num(vertices) + " vertices and " + num(triangles) + " triangles, more than " +
           num(kElementsPerByte) + " per byte of the file and its buffers (" + num(input) + " bytes)");

  Mesh m;
  m.materials = convert_materials(model);
  st.materials = !m.materials.empty();
  m.positions.reserve(std::size_t(3 * vertices));
  if (st.colors) m.colors.reserve(std::size_t(4 * vertices));
  if (st.normals) m.normals.reserve(std::size_t(3 * vertices)), st.vertex_normal.reserve(std::size_t(vertices));
  m.triangles.reserve(std::size_t(3 * triangles));
  m.triangle_source.reserve(std::size_t(triangles));
  if (st.materials) m.triangle_material.reserve(std::size_t(triangles));
  for (const Placement& pl : placed) {
    const MeshPlan& mp = plans[pl.mesh];
    const bool mirror = glm::determinant(glm::dmat3(pl.world)) < 0.0;
    std::vector<std::size_t> base(mp.vertex_sets, kNone);
    for (std::size_t k = 0; k < mp.primitives.size(); ++k) {
      const PrimitivePlan& pp = mp.primitives[k];
      const std::string where = primitive_name(pl.mesh, k);
      if (base[pp.vertex_set] == kNone) {
        base[pp.vertex_set] = m.vertex_count();
        emit_vertices(model, pp, pl.world, st, m, where);
      }
      emit_triangles(model, pp, base[pp.vertex_set], mirror, st, m, where);
    }
  }
  m.counts.file_vertices = m.vertex_count();
  // File normals per vertex when every vertex has one, else per corner.
  if (st.normals && m.normals.size() != m.positions.size()) {
    m.corner_normals.resize(m.triangles.size());
    for (std::size_t c = 0; c < m.triangles.size(); ++c) m.corner_normals[c] = st.vertex_normal[m.triangles[c]];
  }
  for (std::size_t i = 0; i < m.normals.size() / 3; ++i)
    if (!usable_normal(&m.normals[3 * i])) ++m.counts.invalid_normals;
  if (m.counts.skipped_elements > 0)
    warnings.push_back(std::to_string(m.counts.skipped_elements) +
                       " points/lines ignored (they have no area to light)");
  if (Status s = validate_mesh(m); !s) reject(s.message);
  m.read_files = {path};
  m.read_files.insert(m.read_files.end(), files.paths.begin(), files.paths.end());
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

// libFuzzer target: compressed glTF input (src/io/gltf_decompress.cpp), the
// Draco and meshopt decoders behind litbake's checks, then the rest of the
// glTF reader, through load_mesh.
//
// Input: a header, then the compressed bytes, wrapped here into a GLB whose
// JSON stays valid, so that every run reaches the decoders with the counts
// the header gives:
//   byte 0      0: a KHR_draco_mesh_compression primitive (POSITION FLOAT
//               VEC3, the input after the header its bitstream); otherwise
//               EXT_meshopt_compression views
//   bytes 1-4   the vertex and the triangle count (16 bits each,
//               little-endian; 0 taken as 1)
//   byte 5      flags: 1 indices INDICES mode (else TRIANGLES; for Draco:
//               UNSIGNED_INT indices), 2 positions UNSIGNED_SHORT stride 8
//               with KHR_mesh_quantization (else FLOAT stride 12), 4 the
//               EXPONENTIAL filter on FLOAT positions, 8 BYTE normals
//               (stride 4), 16 the OCTAHEDRAL filter on them, 32 indices
//               UNSIGNED_INT (else UNSIGNED_SHORT)
//   bytes 6-9   meshopt: the lengths of the position and the index streams
//               (16 bits each); the normals' stream is the rest
// scripts/fuzz.sh makes the seeds from tests/io/compressed/*.glb.
//
// Checked: what fuzz::check_loaded checks (a one-line message on failure;
// a valid mesh with finite positions on success).
#include "fuzz_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>

namespace {

using json = nlohmann::json;

struct Input {
  bool draco = false;
  unsigned flags = 0;
  std::uint64_t vertices = 1, triangles = 1;
  std::string payload;
  std::size_t positions = 0, indices = 0;  // meshopt: the first two streams' lengths
};

unsigned u16(const std::uint8_t* p) { return p[0] | unsigned(p[1]) << 8; }

Input parse(const std::uint8_t* data, std::size_t size) {
  Input in;
  if (size < 10) return in;
  in.draco = data[0] == 0;
  in.vertices = std::max(1u, u16(data + 1));
  in.triangles = std::max(1u, u16(data + 3));
  in.flags = data[5];
  const std::size_t header = in.draco ? 6 : 10;
  in.payload.assign(reinterpret_cast<const char*>(data + header), size - header);
  in.positions = std::min<std::size_t>(u16(data + 6), in.payload.size());
  in.indices = std::min<std::size_t>(u16(data + 8), in.payload.size() - in.positions);
  return in;
}

// The GLB: JSON chunk, then the BIN chunk (buffers[0], the compressed bytes).
std::string glb(const json& j, std::string bin) {
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin += '\0';
  std::string out = "glTF";
  auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(std::uint32_t(28 + text.size() + bin.size()));
  u32(std::uint32_t(text.size()));
  u32(0x4E4F534Au);
  out += text;
  u32(std::uint32_t(bin.size()));
  u32(0x004E4942u);
  return out + bin;
}

json base(const char* extension) {
  json j;
  j["asset"]["version"] = "2.0";
  j["extensionsUsed"] = j["extensionsRequired"] = {extension};
  j["nodes"] = json::array({json{{"mesh", 0}}});
  j["scenes"] = json::array({json{{"nodes", {0}}}});
  j["scene"] = 0;
  return j;
}

std::string draco_file(const Input& in) {
  json j = base("KHR_draco_mesh_compression");
  const int index_type = in.flags & 1 ? 5125 : 5123;
  j["buffers"] = json::array({json{{"byteLength", std::max<std::size_t>(4, (in.payload.size() + 3) / 4 * 4)}}});
  j["bufferViews"] = json::array({json{{"buffer", 0}, {"byteLength", std::max<std::size_t>(1, in.payload.size())}}});
  j["accessors"] = json::array({json{{"componentType", 5126}, {"count", in.vertices}, {"type", "VEC3"}},
                                json{{"componentType", index_type}, {"count", 3 * in.triangles}, {"type", "SCALAR"}}});
  j["meshes"] = json::array({json{{"primitives",
                                   {json{{"attributes", {{"POSITION", 0}}},
                                         {"indices", 1},
                                         {"extensions",
                                          {{"KHR_draco_mesh_compression",
                                            {{"bufferView", 0}, {"attributes", {{"POSITION", 0}}}}}}}}}}}});
  return glb(j, in.payload.empty() ? std::string(4, '\0') : in.payload);
}

// A meshopt view over [from, to) of the compressed bytes, decoding to
// `count` elements of `stride` bytes at `at` in the fallback buffer.
json meshopt_view(std::size_t from, std::size_t to, std::uint64_t at, std::uint64_t count, std::uint64_t stride,
                  const char* mode, const char* filter) {
  json ext{{"buffer", 0}, {"byteOffset", from}, {"byteLength", std::max<std::size_t>(1, to - from)},
           {"byteStride", stride}, {"count", count}, {"mode", mode}};
  if (filter) ext["filter"] = filter;
  json v{{"buffer", 1}, {"byteOffset", at}, {"byteLength", count * stride}, {"extensions", {{"EXT_meshopt_compression", ext}}}};
  if (std::string(mode) == "ATTRIBUTES") v["byteStride"] = stride;
  return v;
}

std::string meshopt_file(const Input& in) {
  const bool quantized = in.flags & 2, normals = in.flags & 8, wide = in.flags & 32;
  json j = base("EXT_meshopt_compression");
  if (quantized) j["extensionsUsed"].push_back("KHR_mesh_quantization"), j["extensionsRequired"] = j["extensionsUsed"];
  const std::size_t n = in.payload.size(), a = in.positions, b = a + in.indices;
  const std::uint64_t ps = quantized ? 8 : 12, is = wide ? 4 : 2;
  const std::uint64_t pos = ps * in.vertices, idx = (is * 3 * in.triangles + 3) / 4 * 4;
  j["bufferViews"] = json::array(
      {meshopt_view(0, a, 0, in.vertices, ps, "ATTRIBUTES", !quantized && (in.flags & 4) ? "EXPONENTIAL" : nullptr),
       meshopt_view(a, b, pos, 3 * in.triangles, is, in.flags & 1 ? "INDICES" : "TRIANGLES", nullptr)});
  j["accessors"] = json::array(
      {json{{"bufferView", 0}, {"componentType", quantized ? 5123 : 5126}, {"count", in.vertices}, {"type", "VEC3"}},
       json{{"bufferView", 1}, {"componentType", wide ? 5125 : 5123}, {"count", 3 * in.triangles}, {"type", "SCALAR"}}});
  json attributes{{"POSITION", 0}};
  std::uint64_t end = pos + idx;
  if (normals) {
    j["bufferViews"].push_back(
        meshopt_view(b, n, end, in.vertices, 4, "ATTRIBUTES", in.flags & 16 ? "OCTAHEDRAL" : nullptr));
    j["accessors"].push_back(
        json{{"bufferView", 2}, {"componentType", 5120}, {"normalized", true}, {"count", in.vertices}, {"type", "VEC3"}});
    attributes["NORMAL"] = 2;
    end += 4 * in.vertices;
  }
  j["buffers"] = json::array({json{{"byteLength", std::max<std::size_t>(4, (n + 3) / 4 * 4)}},
                              json{{"byteLength", end}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}});
  j["meshes"] = json::array({json{{"primitives", {json{{"attributes", attributes}, {"indices", 1}}}}}});
  return glb(j, in.payload.empty() ? std::string(4, '\0') : in.payload);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  const Input in = parse(data, size);
  const std::string file = in.draco ? draco_file(in) : meshopt_file(in);
  const std::string path = fuzz::TempDir::write("in.glb", file.data(), file.size());
  Mesh m;
  Warnings w;
  fuzz::check_loaded(load_mesh(path, m, w), m);
  return 0;
}

// Small glTF 2.0 files for the glTF reader's tests (test_gltf_hostile.cpp,
// test_gltf_input.cpp), built here with nlohmann::json and written as .gltf
// (buffer 0 as a base64 data URI) or .glb (buffer 0 as the BIN chunk), so
// each test states the bytes it reads. Independent of litbake's writer.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace litbake::test::gltf {

// A 1 x 1 PNG, RGBA (255, 128, 64, 255): signature, IHDR, IDAT (zlib of
// the filter byte 0 and the texel, from Python's zlib), IEND.
inline const std::string& one_texel_png() {
  static const unsigned char png[] = {
      0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00, 0x00, 0x1F, 0x15, 0xC4, 0x89, 0x00, 0x00, 0x00,
      0x0D, 0x49, 0x44, 0x41, 0x54, 0x78, 0xDA, 0x63, 0xF8, 0xDF, 0xE0, 0xF0, 0x1F, 0x00, 0x07, 0x00, 0x02, 0xBF,
      0xF4, 0x89, 0xD5, 0xF2, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
  static const std::string bytes(reinterpret_cast<const char*>(png), sizeof png);
  return bytes;
}

using json = nlohmann::json;

// glTF 2.0 component types (spec, "Accessor Data Types").
constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kUnsignedInt = 5125,
              kFloat = 5126;

// RFC 4648 base64 with padding.
inline std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = unsigned(static_cast<unsigned char>(in[i])) << 16 |
                       unsigned(static_cast<unsigned char>(in[i + 1])) << 8 | static_cast<unsigned char>(in[i + 2]);
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = unsigned(static_cast<unsigned char>(in[i])) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v =
        unsigned(static_cast<unsigned char>(in[i])) << 16 | unsigned(static_cast<unsigned char>(in[i + 1])) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

inline void write_file(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

// A glTF document and buffer 0's bytes.
struct Builder {
  json j;
  std::string bin;

  Builder() { j["asset"]["version"] = "2.0"; }

  // Appends raw bytes, 4-byte aligned; returns their offset.
  std::size_t bytes(const void* p, std::size_t n) {
    while (bin.size() % 4) bin.push_back('\0');
    const std::size_t at = bin.size();
    bin.append(static_cast<const char*>(p), n);
    return at;
  }
  template <class T>
  std::size_t bytes(const std::vector<T>& v) {
    return bytes(v.data(), v.size() * sizeof(T));
  }

  std::size_t view(std::size_t offset, std::size_t length, std::size_t stride = 0) {
    json v{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (stride) v["byteStride"] = stride;
    j["bufferViews"].push_back(v);
    return j["bufferViews"].size() - 1;
  }

  std::size_t accessor(std::size_t view_index, int component, std::size_t count, const char* type,
                       bool normalized = false, std::size_t offset = 0) {
    json a{{"bufferView", view_index}, {"componentType", component}, {"count", count}, {"type", type}};
    if (offset) a["byteOffset"] = offset;
    if (normalized) a["normalized"] = true;
    j["accessors"].push_back(a);
    return j["accessors"].size() - 1;
  }

  // Data and an accessor over it in one view of its own.
  template <class T>
  std::size_t data(const std::vector<T>& v, int component, const char* type, std::size_t comps,
                   bool normalized = false) {
    const std::size_t at = bytes(v);
    return accessor(view(at, v.size() * sizeof(T)), component, v.size() / comps, type, normalized);
  }
  std::size_t positions(const std::vector<float>& p) { return data(p, kFloat, "VEC3", 3); }
  std::size_t indices16(const std::vector<std::uint16_t>& i) { return data(i, kUnsignedShort, "SCALAR", 1); }
  std::size_t indices32(const std::vector<std::uint32_t>& i) { return data(i, kUnsignedInt, "SCALAR", 1); }

  // A mesh of one primitive; returns the mesh index.
  std::size_t mesh(json primitive) {
    j["meshes"].push_back(json{{"primitives", json::array({std::move(primitive)})}});
    return j["meshes"].size() - 1;
  }
  std::size_t node(json n) {
    j["nodes"].push_back(std::move(n));
    return j["nodes"].size() - 1;
  }
  void scene(std::vector<std::size_t> roots) {
    j["scenes"].push_back(json{{"nodes", roots}});
    j["scene"] = 0;
  }

  // buffers[0] from `bin` (byteLength padded to 4, as the GLB BIN chunk is).
  void buffer_entry(bool data_uri) {
    while (bin.size() % 4) bin.push_back('\0');
    json b{{"byteLength", bin.size()}};
    if (data_uri) b["uri"] = "data:application/octet-stream;base64," + base64(bin);
    if (j["buffers"].is_array() && !j["buffers"].empty())
      j["buffers"][0] = b;
    else
      j["buffers"] = json::array({b});
  }

  // buffers[0] is made from `bin` unless the test set "buffers" itself.
  std::string gltf_text() {
    if (!bin.empty() && !j.contains("buffers")) buffer_entry(true);
    return j.dump();
  }
  std::string glb_bytes() {
    if (!j.contains("buffers")) buffer_entry(false);
    while (bin.size() % 4) bin.push_back('\0');
    std::string js = j.dump();
    while (js.size() % 4) js += ' ';
    std::string out;
    auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(std::uint32_t(12 + 8 + js.size() + 8 + bin.size()));
    u32(std::uint32_t(js.size()));
    u32(0x4E4F534A);
    out += js;
    u32(std::uint32_t(bin.size()));
    u32(0x004E4942);
    out += bin;
    return out;
  }
};

// One triangle (0,0,0) (1,0,0) (0,1,0), indices 0 1 2 as UNSIGNED_SHORT, in
// mesh 0 of node 0 of scene 0. Accessor 0 POSITION (bufferView 0, bytes
// 0-35), accessor 1 indices (bufferView 1, bytes 36-41); buffer 0 is 44
// bytes.
inline Builder triangle() {
  Builder b;
  const std::size_t pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::size_t idx = b.indices16({0, 1, 2});
  b.mesh(json{{"attributes", {{"POSITION", pos}}}, {"indices", idx}});
  b.node(json{{"mesh", 0}});
  b.scene({0});
  return b;
}

// A scratch folder per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "-" + info->name();
    for (char& c : name)
      if (c == '/') c = '_';  // parameterized tests
    path_ = std::filesystem::temp_directory_path() / ("litbake-gltf-" + std::to_string(::getpid()) + "-" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace litbake::test::gltf

// io/gltf_encode.h: what both glTF writers (io/gltf_write.cpp for a baked
// mesh of its own, io/gltf_asset_write.cpp for a glTF asset written back)
// encode the same way: the linear COLOR_0 values (gltf.h) and the _AO
// factor of the output vertices they write. Internal.
#pragma once

#include <litbake/export.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>

#include "io/write_shared.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace litbake::detail {

// glTF 2.0 spec, "Binary glTF Layout": a GLB of the JSON text `json` (its
// chunk padded with spaces) and the BIN chunk `bin` (padded with zeros),
// written to `f` as it goes, with no copy of either. False where a write
// fails. glb_fits: whether such a file's length fits its 32-bit field.
bool write_glb(std::FILE* f, const std::string& json, const std::vector<unsigned char>& bin);
inline bool glb_fits(std::size_t json_bytes, std::size_t bin_bytes) {
  return 12 + 8 + std::uint64_t(json_bytes) + 3 + 8 + std::uint64_t(bin_bytes) + 3 <= 0xFFFFFFFFu;
}

// The type of an image's bytes among glTF 2.0's image formats (spec,
// "Images"): "image/png" or "image/jpeg" by their signatures, else "".
inline std::string image_mime(const std::uint8_t* b, std::size_t n) {
  if (n >= 8 && std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0) return "image/png";
  if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return "image/jpeg";
  return "";
}

// glTF 2.0 component types (spec, "Accessors").
inline constexpr int kGltfUnsignedByte = 5121, kGltfUnsignedShort = 5123, kGltfUnsignedInt = 5125, kGltfFloat = 5126;

// COLOR_0 as written: VEC4, linear (gltf.h): normalized unsigned bytes
// (gltf_unorm8) or floats (gltf_float), alpha passed through.
struct EncodedColors {
  std::vector<unsigned char> bytes;
  int component = kGltfUnsignedByte;
  bool normalized = true;
};

// The colours of output vertices vertex(0) .. vertex(count - 1) of `mesh`.
template <class Vertex>
EncodedColors encode_colors(const BakedMesh& mesh, std::size_t count, Vertex vertex, ColorType type) {
  EncodedColors out;
  if (type == ColorType::float32) {
    out.component = kGltfFloat;
    out.normalized = false;
    std::vector<float> c(4 * count);
    for (std::size_t i = 0; i < count; ++i) {
      const float* in = &mesh.colors[4 * std::size_t(vertex(i))];
      for (int k = 0; k < 3; ++k) c[4 * i + std::size_t(k)] = gltf_float(in[k]);
      c[4 * i + 3] = std::clamp(finite_value(in[3]), 0.0f, 1.0f);
    }
    out.bytes.resize(4 * c.size());
    std::memcpy(out.bytes.data(), c.data(), out.bytes.size());
    return out;
  }
  out.bytes.resize(4 * count);
  for (std::size_t i = 0; i < count; ++i) {
    const float* in = &mesh.colors[4 * std::size_t(vertex(i))];
    for (int k = 0; k < 3; ++k) out.bytes[4 * i + std::size_t(k)] = gltf_unorm8(in[k]);
    out.bytes[4 * i + 3] = quantize_unorm8(in[3]);
  }
  return out;
}

// _AO: the AO factor of each vertex, finite, with its min and max (glTF
// requires neither, litbake writes both).
struct EncodedAo {
  std::vector<float> values;
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
};

template <class Vertex>
EncodedAo encode_ao(const BakedMesh& mesh, std::size_t count, Vertex vertex) {
  EncodedAo out;
  out.values.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    out.values[i] = finite_value(mesh.ao[std::size_t(vertex(i))]);
    out.lo = std::min(out.lo, double(out.values[i]));
    out.hi = std::max(out.hi, double(out.values[i]));
  }
  return out;
}

}  // namespace litbake::detail

// io/gltf_decompress.h: compressed glTF in, for the glTF reader
// (io/gltf_read.cpp): KHR_draco_mesh_compression primitives (Draco, the
// extension's bitstream version 2.2) and EXT_meshopt_compression buffer
// views (meshoptimizer's codecs and filters) turned into plain buffers,
// buffer views and accessors, so that the rest of the reader sees an
// ordinary model. docs/pipeline.md ("glTF", compressed input) and
// docs/robustness.md ("Compressed glTF") describe the rules.
//
// The reader calls three things, in its order:
//   1. check_compressed, after its own JSON checks: every property of both
//      extensions checked against the specs (types, ranges, the rules the
//      extension specs list), the counts against the byte ranges they come
//      from; what tinygltf 2.7.0 cannot parse is given a stand-in;
//   2. tinygltf parses stand_in_file (the file with the stand-in JSON) where
//      there is a stand-in, else the file itself;
//   3. decompress_gltf: the data decoded, the counts in the compressed data
//      checked against the declared accessors, LoadLimits and the reader's
//      elements-per-byte budget before anything is allocated, and the
//      extensions removed from the model.
// Each returns "" or a one-line message naming the primitive or buffer view.
#pragma once

#include <litbake/mesh.h>

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace litbake::detail {

// An EXT_meshopt_compression bufferView, its extension object checked.
struct MeshoptView {
  enum class Mode { attributes, triangles, indices };
  enum class Filter { none, octahedral, quaternion, exponential };
  std::size_t view = 0;    // the bufferView the decoded data fills
  std::size_t source = 0;  // the buffer the compressed bytes are in
  std::uint64_t offset = 0, length = 0, stride = 0, count = 0;
  Mode mode = Mode::attributes;
  Filter filter = Filter::none;
};

// A KHR_draco_mesh_compression primitive, its extension object checked.
struct DracoPrimitive {
  std::size_t mesh = 0, primitive = 0;
  std::size_t view = 0;  // the bufferView holding the Draco bitstream
  struct Attribute {
    std::string name;       // the primitive's attribute, e.g. "POSITION"
    std::uint32_t id = 0;   // its unique id in the Draco data
    std::size_t accessor = 0;
  };
  std::vector<Attribute> attributes;
  std::size_t indices = 0;  // the indices accessor
};

// What a file compresses (check_compressed), and the JSON tinygltf parses
// in its place: null where tinygltf parses the file as it is.
struct Compressed {
  std::vector<MeshoptView> views;
  struct Placeholder {  // a buffer without data of its own (meshopt_placeholder)
    std::size_t buffer = 0;
    std::uint64_t bytes = 0;  // its byteLength
  };
  std::vector<Placeholder> placeholders;
  std::vector<DracoPrimitive> draco;
  nlohmann::json stand_in;
};

// EXT_meshopt_compression, "Fallback buffers": a buffer without a uri (and
// not a GLB's BIN chunk, buffers[0] of a GLB) is a placeholder for decoded
// data where the file uses the extension and every bufferView on the buffer
// carries it. The reader's buffer check accepts exactly these.
bool meshopt_placeholder(const nlohmann::json& root, std::size_t buffer, bool glb);

// Stage 1. `root` has passed the reader's JSON checks.
std::string check_compressed(const nlohmann::json& root, bool glb, Compressed& out);

// Stage 2: the bytes tinygltf parses for `stand_in`: its JSON text, or for
// a GLB (`file`, `size` bytes, whose JSON chunk is `json_size` bytes) the
// same container with the stand-in as its JSON chunk and the file's other
// chunks after it.
std::vector<unsigned char> stand_in_file(const nlohmann::json& stand_in, const unsigned char* file, std::size_t size,
                                         bool glb, std::size_t json_size);

// What decompress_gltf may decode: `input_bytes`, the file and its external
// buffers; Draco faces plus points at most `max_elements` over all
// primitives (the reader's elements-per-byte budget) and each count within
// `limits`.
struct DecodeBudget {
  std::uint64_t input_bytes = 0;
  std::uint64_t max_elements = 0;
  LoadLimits limits;
};

// Stage 3, on the model tinygltf parsed: meshopt views decoded into their
// bufferViews (placeholder buffers given their byteLength of zeros first),
// then Draco primitives decoded into a new buffer with a bufferView per
// accessor; stand-ins undone, the extensions taken off the primitives,
// bufferViews and buffers and out of extensionsUsed / extensionsRequired.
std::string decompress_gltf(const Compressed& c, const DecodeBudget& budget, tinygltf::Model& model);

}  // namespace litbake::detail

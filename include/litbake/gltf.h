// litbake/gltf.h: glTF 2.0 details: colour spaces, and what the reader reads.
//
// Colour spaces. litbake's colours are what OpenGL's fixed-function pipeline
// puts on screen: display values, sRGB-encoded as far as a viewer is
// concerned. PLY and OBJ carry them unchanged (those formats have no colour
// space; MeshLab, Blender, three.js's PLYLoader/OBJLoader take them as sRGB).
// glTF 2.0 defines COLOR_0 as linear (glTF 2.0 spec, 3.7.2.1 "COLOR_n ...
// linear"), so write_gltf stores srgb_to_linear(display value) and viewers
// encode it back to sRGB on screen; with KHR_materials_unlit the pixel shows
// the baked colour itself. The conversion is the sRGB EOTF of IEC 61966-2-1:
//   linear = c / 12.92                       for c <= 0.04045
//   linear = ((c + 0.055) / 1.055) ^ 2.4     otherwise.
// Alpha is linear in every format and passed through.
//
// 8-bit glTF colours are round(255 * linear) of the 8-bit display value (the
// byte PLY holds, / 255), so readers see exactly the bytes litbake wrote; the
// darkest display values share linear bytes (display bytes 0..6 all map to
// linear byte 0 or 1, see gltf_unorm8_roundtrip_error), so --colors float is
// the lossless choice for glTF.
#pragma once

#include <litbake/export.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// The sRGB EOTF (display value -> linear) and its inverse, on [0, 1]; values
// outside are clamped.
float srgb_to_linear(float c);
float linear_to_srgb(float c);

// What write_gltf stores for a display colour channel.
std::uint8_t gltf_unorm8(float display);   // round(255 * srgb_to_linear(quantize_unorm8(display) / 255))
float gltf_float(float display);           // srgb_to_linear(display), display clamped to [0, 1]

// The largest difference, in 8-bit display steps, between a display byte and
// the byte a viewer shows for its 8-bit linear glTF value (round(255 *
// linear_to_srgb(gltf_unorm8(b/255) / 255))), over all bytes b.
int gltf_unorm8_roundtrip_error();

// Texture coordinates: glTF's (u, v) have v = 0 at the image's top row
// (glTF 2.0 spec, "Images": the UV origin is the upper left corner), OpenGL's
// and Mesh::texcoords' v = 0 at the bottom row: the glTF reader stores
// (u, 1 - v). The writer writes the file's own TEXCOORD_n back.
inline glm::vec2 gltf_to_texcoord(glm::vec2 uv) { return glm::vec2(uv.x, 1.0f - uv.y); }

// Reading glTF 2.0 (.gltf or .glb, told apart by content): load_gltf
// (mesh.h) for bake and info, read_gltf for render; both read through the
// same code (src/io/gltf_read.cpp, docs/pipeline.md "glTF"):
// - every triangle primitive (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN;
//   indexed or not) of every mesh that the nodes of the default scene place
//   (without `scene`: the nodes of every scene, each once; without scenes:
//   every node without a parent), each triangle a face record of its own;
//   POINTS and LINES* are counted as skipped elements;
// - positions placed by the node hierarchy (matrix or translation * rotation
//   * scale, composed root to leaf, in double); NORMAL by the inverse
//   transpose, renormalized; a mirroring transform reverses the triangles'
//   winding, so front faces stay front; a skinned mesh in its bind pose;
// - COLOR_0 (VEC3/VEC4; float, normalized unsigned byte or short) converted
//   from linear to display values (linear_to_srgb); primitives without it
//   are white where others have it; none anywhere: no colours (read_gltf:
//   light grey);
// - morph targets at their default weights (the node's, else the mesh's)
//   added to POSITION and NORMAL before the transform;
// - each material: diffuse = ambient = baseColorFactor in display values,
//   emission = emissiveFactor, no specular (metallic-roughness and
//   KHR_materials_unlit ignored), the base colour texture as
//   NamedMaterial::diffuse_texture with the TEXCOORD_n it reads in
//   Mesh::texcoords (gltf_to_texcoord); a primitive without one gets the
//   scene's;
// - the whole document, its buffers and images kept in Mesh::asset, so that
//   a glTF output writes the asset back with the lit colours added
//   (docs/pipeline.md, "glTF"); asset.minVersion above 2.0 refused;
// - compressed data decoded first: KHR_draco_mesh_compression primitives
//   (Draco bitstream 2.2, TRIANGLES with indices) and EXT_meshopt_compression
//   buffer views (every mode and filter, fallback buffers without data),
//   checked as docs/robustness.md ("Compressed glTF") says.
// Files that break glTF 2.0's rules, or need what litbake does not read
// (KHR_meshopt_compression, GPU instancing), fail with a message naming the
// property, e.g. "accessors[2]: 4611686018427387904 elements of 12 bytes, 12
// apart from byte 0, do not fit bufferViews[0] (36 bytes)" or "uses
// EXT_mesh_gpu_instancing, which litbake does not read".
Status read_gltf(const std::string& path, BakedMesh& out, Warnings& warnings, const LoadLimits& limits = {});

#pragma GCC visibility pop
}  // namespace litbake

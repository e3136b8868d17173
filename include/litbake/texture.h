// litbake/texture.h: diffuse textures sampled at the vertices (--texture
// bake), for formats and viewers without textures (docs/textures.md).
//
// What a vertex gets is what OpenGL's texture unit gives the lit colour under
// GL_MODULATE (OpenGL 2.1 section 3.8.13, table 3.22: C = Cf Ct, A = Af At):
// sample_textures returns Ct and At per output vertex, the caller multiplies.
// The rules, each with its source:
// - Images: PNG (libpng) and JPEG (libjpeg-turbo), told apart by their first
//   bytes, from a file or from bytes embedded in the mesh file
//   (MaterialTexture, mesh.h). Any colour-space information in the file (PNG
//   gAMA, sRGB, iCCP chunks, JPEG ICC profiles) is ignored, as glTF 2.0
//   section 3.8.2 requires, and so is EXIF orientation (a GPU ignores it too).
// - Coordinates: Mesh::texcoords and BakedMesh::texcoords are OpenGL's
//   (v = 0 at the image's bottom row); glTF's origin is the image's top-left
//   corner, so the glTF reader hands over gltf_to_texcoord(uv) (gltf.h).
// - Sampling: glTF 2.0 section 3.8.4 (samplers), which follows OpenGL: wrap
//   REPEAT, CLAMP_TO_EDGE or MIRRORED_REPEAT per axis; magFilter LINEAR
//   (bilinear over the four nearest texel centres, the centre of texel i at
//   (i + 0.5) / width) or NEAREST. A vertex is a point with no footprint, so
//   no mipmap level is chosen: the magnification filter is always used.
// - KHR_texture_transform (MaterialTexture::offset, rotation, scale) acts on
//   glTF's coordinates, uv' = T(offset) R(rotation) S(scale) uv, the rotation
//   turning the UVs counter-clockwise (the image clockwise) as the
//   extension's README and the Khronos TextureTransformTest asset's markers
//   define it: u' = cos(r) su u + sin(r) sv v + ou, v' = -sin(r) su u +
//   cos(r) sv v + ov. (The README's GLSL, read column-major, has the other
//   sign of sin(r); the asset's "Correct" marker is where this one points.)
// - Colour: the texels are sRGB-encoded (display values: glTF 2.0 section
//   3.9.2 says so for base colour textures, and an MTL's map_Kd is a picture
//   too); LINEAR filtering decodes them to linear first (srgb_to_linear,
//   gltf.h), interpolates, and encodes the result back (linear_to_srgb), as
//   glTF 2.0 section 3.9.2 recommends and OpenGL 2.1 section 3.8.15 does
//   for sRGB textures; NEAREST returns the texel itself. Ct is a display
//   value, as litbake's lit colours are: the multiply Cf Ct happens on display
//   values, as in an OpenGL program without an sRGB framebuffer. Alpha is
//   linear and interpolated as it is.
#pragma once

#include <litbake/export.h>
#include <litbake/mesh.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// A decoded image: RGBA texels, the file's top row first (rows from the
// top, as PNG and JPEG store them), 8 or 16 bits a channel (16 for 16-bit
// PNGs), without any colour conversion. Grey, grey + alpha, palette and RGB
// images are expanded to RGBA (alpha 1 where the file has none; a PNG tRNS
// chunk becomes alpha).
struct TextureImage {
  int width = 0, height = 0;
  int bits = 8;                        // 8: `texels8` holds the texels; 16: `texels16`
  std::vector<std::uint8_t> texels8;   // 4 per texel, 0..255
  std::vector<std::uint16_t> texels16; // 4 per texel, 0..65535

  // Channel c (0..3: R, G, B, A) of texel (x, y), y counted from the top row, in [0, 1].
  float channel(int x, int y, int c) const {
    const std::size_t i = 4 * (std::size_t(y) * std::size_t(width) + std::size_t(x)) + std::size_t(c);
    return bits == 16 ? float(texels16[i]) * (1.0f / 65535.0f) : float(texels8[i]) * (1.0f / 255.0f);
  }
};

// Bounds checked from an image's header before any texel is decoded (a
// hostile header can claim 2^31 x 2^31 texels in a few bytes).
struct TextureLimits {
  std::uint32_t max_side = 32768;                 // width and height (GL_MAX_TEXTURE_SIZE of today's GPUs)
  std::size_t max_bytes = std::size_t(1) << 30;   // the decoded texels (4 channels of 1 or 2 bytes each)
  int max_jpeg_scans = 500;                       // a progressive JPEG's scans (each one a pass over the image)
};

// Decodes PNG or JPEG bytes (the kind told by the first bytes, whatever a
// mime type says) into `out`. Fails with one line, e.g. "not a PNG or JPEG
// image (it starts with 47 49 46 38)", "PNG: 40000 x 40000 texels exceed
// the limit of 32768 a side", "JPEG: Premature end of JPEG file"
// (truncated: libjpeg's warnings about damaged data fail the decode too).
Status decode_image(std::span<const std::uint8_t> bytes, TextureImage& out, const TextureLimits& limits = {});

// Decodes `texture`'s image: the embedded bytes, else the file `image`. The
// message names the image: "texture wood.png: PNG: CRC error" or "embedded
// texture (image/png, 1234 bytes): ...".
Status decode_texture(const MaterialTexture& texture, TextureImage& out, const TextureLimits& limits = {});

// The RGBA `texture`'s sampler reads from `image` at `uv` (OpenGL's
// convention, Mesh::texcoords'): RGB display values and alpha, each in
// [0, 1], by the rules above. Coordinates that are not finite (before or
// after the transform) read as 0.
glm::vec4 sample_texture(const TextureImage& image, const MaterialTexture& texture, glm::vec2 uv);

// Per output vertex of `mesh`, the RGBA its diffuse texture gives at its
// texture coordinates (mesh.texcoords), 4 floats a vertex in `rgba_scale`,
// (1, 1, 1, 1) where it has none: the lit colour times it is GL_MODULATE's.
// A vertex's material is its first triangle's (`triangle_material`: one per
// output triangle, or, with mesh.faces_per_side, one per input triangle,
// which output triangles t and t + n/2 share; the engine splits output
// vertices where materials meet). Each image is decoded once per call however many
// materials use it. Fails where an image cannot be decoded (the message
// names it) or `triangle_material` does not fit the triangles. Into
// `warnings` (where given): textures that read a texture coordinate set
// other than 0 (Mesh::texcoords is set 0) and textured vertices without
// texture coordinates, both left at 1, and the vertices whose triangles'
// materials have different textures (sampled with the first triangle's).
Status sample_textures(const std::vector<NamedMaterial>& materials, const std::vector<std::int32_t>& triangle_material,
                       const BakedMesh& mesh, std::vector<float>& rgba_scale, Warnings* warnings = nullptr);

#pragma GCC visibility pop
}  // namespace litbake

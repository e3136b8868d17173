// shade/texture.cpp: sample_textures (texture.h), the minimal sampler
// --texture bake needs: PNG images (libpng's simplified API), 8-bit RGBA
// texels taken as display values (OpenGL 2.1 without sRGB textures
// multiplies the stored values), glTF 2.0's sampler rules (spec, "Samplers":
// REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT; magFilter NEAREST or LINEAR,
// texel centres at (i + 0.5) / size) and KHR_texture_transform, applied in
// glTF's texture space (v = 0 at the top row), into which Mesh::texcoords
// (v = 0 at the bottom row, gltf_to_texcoord in gltf.h) turn back.
#include <litbake/texture.h>

#include <png.h>

#include <glm/glm.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <string>

namespace litbake {
namespace {

struct Image {
  png_uint_32 width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

Status decode_png(const MaterialTexture& t, Image& out) {
  const std::string name = t.image.empty() ? "an embedded image" : "'" + t.image + "'";
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  const bool begun = t.embedded ? png_image_begin_read_from_memory(&image, t.embedded->data(), t.embedded->size())
                                : png_image_begin_read_from_file(&image, t.image.c_str());
  if (!begun) return Status::error("texture " + name + ": not a PNG image litbake can read (" + image.message + ")");
  image.format = PNG_FORMAT_RGBA;
  if (std::uint64_t(image.width) * image.height > (std::uint64_t(1) << 28)) {
    png_image_free(&image);
    return Status::error("texture " + name + ": " + std::to_string(image.width) + " x " +
                         std::to_string(image.height) + " texels, more than litbake samples");
  }
  out.width = image.width;
  out.height = image.height;
  out.rgba.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgba.data(), 0, nullptr))
    return Status::error("texture " + name + ": " + image.message);
  return Status::success();
}

// A texel index wrapped into [0, n) (glTF 2.0 spec, "Samplers").
long wrapped(long i, long n, TextureWrap wrap) {
  if (wrap == TextureWrap::clamp_to_edge) return i < 0 ? 0 : i >= n ? n - 1 : i;
  if (wrap == TextureWrap::repeat) return ((i % n) + n) % n;
  const long k = ((i % (2 * n)) + 2 * n) % (2 * n);
  return k < n ? k : 2 * n - 1 - k;
}

glm::vec4 texel(const Image& im, const MaterialTexture& t, long x, long y) {
  const long w = long(im.width), h = long(im.height);
  const std::size_t at = 4 * (std::size_t(wrapped(y, h, t.wrap_t)) * std::size_t(w) + std::size_t(wrapped(x, w, t.wrap_s)));
  return glm::vec4(im.rgba[at], im.rgba[at + 1], im.rgba[at + 2], im.rgba[at + 3]) / 255.0f;
}

// The texture at `uv` (Mesh::texcoords' convention).
glm::vec4 sample(const Image& im, const MaterialTexture& t, glm::vec2 uv) {
  glm::dvec2 g(uv.x, 1.0 - double(uv.y));  // glTF's texture space
  const double c = std::cos(double(t.rotation)), s = std::sin(double(t.rotation));
  g *= glm::dvec2(t.scale);  // KHR_texture_transform: T * R * S
  g = glm::dvec2(c * g.x + s * g.y, -s * g.x + c * g.y) + glm::dvec2(t.offset);
  const double x = g.x * double(im.width), y = g.y * double(im.height);
  if (t.nearest) return texel(im, t, long(std::floor(x)), long(std::floor(y)));
  const double fx = x - 0.5, fy = y - 0.5;
  const long x0 = long(std::floor(fx)), y0 = long(std::floor(fy));
  const float ax = float(fx - double(x0)), ay = float(fy - double(y0));
  const glm::vec4 top = glm::mix(texel(im, t, x0, y0), texel(im, t, x0 + 1, y0), ax);
  const glm::vec4 bottom = glm::mix(texel(im, t, x0, y0 + 1), texel(im, t, x0 + 1, y0 + 1), ax);
  return glm::mix(top, bottom, ay);
}

}  // namespace

Status sample_textures(const std::vector<NamedMaterial>& materials, const std::vector<std::int32_t>& triangle_material,
                       const BakedMesh& mesh, std::vector<float>& rgba_scale) {
  const std::size_t nv = mesh.vertex_count();
  rgba_scale.assign(4 * nv, 1.0f);
  if (mesh.texcoords.size() != 2 * nv || triangle_material.size() != mesh.triangle_count()) return Status::success();
  std::vector<std::int32_t> vertex_material(nv, -1);
  for (std::size_t t = mesh.triangle_count(); t-- > 0;)
    for (int k = 0; k < 3; ++k) vertex_material[mesh.triangles[3 * t + std::size_t(k)]] = triangle_material[t];
  std::map<std::int32_t, std::unique_ptr<Image>> images;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::int32_t m = vertex_material[v];
    if (m < 0 || std::size_t(m) >= materials.size() || !materials[std::size_t(m)].diffuse_texture) continue;
    const MaterialTexture& t = *materials[std::size_t(m)].diffuse_texture;
    std::unique_ptr<Image>& im = images[m];
    if (!im) {
      im = std::make_unique<Image>();
      if (Status s = decode_png(t, *im); !s) return s;
    }
    const glm::vec4 c = sample(*im, t, glm::vec2(mesh.texcoords[2 * v], mesh.texcoords[2 * v + 1]));
    for (int k = 0; k < 4; ++k) rgba_scale[4 * v + std::size_t(k)] = c[k];
  }
  return Status::success();
}

}  // namespace litbake

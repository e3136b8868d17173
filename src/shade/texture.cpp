// shade/texture.cpp: sampling diffuse textures at the vertices (texture.h):
// the texture unit of OpenGL's pipeline, which follows lighting, with glTF's
// sampler rules; the images come from io/texture_read.cpp. Here rather than
// in bake/ because, like the lighting kernels beside it, it is per-vertex
// arithmetic on arrays that knows nothing of the pipeline's stages: the
// engine, or a writer, calls it on a finished BakedMesh.
#include <litbake/gltf.h>
#include <litbake/texture.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace litbake {

namespace {

// ---------------------------------------------------------------------------
// One texture's sampling.

// The linear value (srgb_to_linear, gltf.h) of every encoded channel value
// of `bits` bits, built once.
const std::vector<float>& linear_table(int bits) {
  const auto build = [](int max) {
    std::vector<float> t(std::size_t(max) + 1);
    for (int c = 0; c <= max; ++c) t[std::size_t(c)] = srgb_to_linear(float(double(c) / double(max)));
    return t;
  };
  if (bits == 16) {
    static const std::vector<float> t16 = build(65535);
    return t16;
  }
  static const std::vector<float> t8 = build(255);
  return t8;
}

// A coordinate (texture units: 1 = the image's width or height) brought into
// a range where the texel arithmetic below is exact and cannot overflow,
// without changing what it reads: REPEAT has period 1, MIRRORED_REPEAT
// period 2, and CLAMP_TO_EDGE reads the edge texels anywhere beyond [0, 1].
// Not finite: 0.
double reduce(double s, TextureWrap wrap) {
  if (!std::isfinite(s)) return 0.0;
  switch (wrap) {
    case TextureWrap::repeat: return s - std::floor(s);                       // [0, 1)
    case TextureWrap::mirrored_repeat: return s - 2.0 * std::floor(0.5 * s);  // [0, 2)
    case TextureWrap::clamp_to_edge: break;
  }
  return std::clamp(s, -1.0, 2.0);
}

// Texel index i of a row or column of n texels under `wrap` (OpenGL 4.6
// section 8.14.2, table 8.20; glTF 2.0 section 3.8.4 defers to it): REPEAT
// i mod n, CLAMP_TO_EDGE clamp(i, 0, n - 1), MIRRORED_REPEAT the texels
// mirrored at every edge, (n - 1) - mirror((i mod 2n) - n).
int wrap_index(std::int64_t i, int n, TextureWrap wrap) {
  switch (wrap) {
    case TextureWrap::repeat: {
      const std::int64_t m = i % n;
      return int(m < 0 ? m + n : m);
    }
    case TextureWrap::mirrored_repeat: {
      std::int64_t m = i % (2 * std::int64_t(n));
      if (m < 0) m += 2 * std::int64_t(n);
      return int(m < n ? m : 2 * std::int64_t(n) - 1 - m);
    }
    case TextureWrap::clamp_to_edge: break;
  }
  return int(std::clamp<std::int64_t>(i, 0, n - 1));
}

// Channel c of texel (x, j) as stored (0..255 or 0..65535), j counted
// from the bottom row as OpenGL counts (the rows are stored from the top).
std::uint32_t stored(const TextureImage& im, int x, int j, int c) {
  const std::size_t y = std::size_t(im.height - 1 - j);
  const std::size_t i = 4 * (y * std::size_t(im.width) + std::size_t(x)) + std::size_t(c);
  return im.bits == 16 ? im.texels16[i] : im.texels8[i];
}

// stored() in [0, 1].
float unit(const TextureImage& im, int x, int j, int c) {
  return float(stored(im, x, j, c)) * (im.bits == 16 ? 1.0f / 65535.0f : 1.0f / 255.0f);
}

// One texture's sampling: the image, the sampler and the transform's
// rotation worked out once.
struct Sampler {
  const TextureImage* image = nullptr;
  const MaterialTexture* texture = nullptr;
  bool transformed = false;
  double cos_r = 1.0, sin_r = 0.0;

  Sampler(const TextureImage& im, const MaterialTexture& t) : image(&im), texture(&t) {
    transformed = t.offset != glm::vec2(0.0f) || t.scale != glm::vec2(1.0f) || t.rotation != 0.0f;
    cos_r = std::cos(double(t.rotation));
    sin_r = std::sin(double(t.rotation));
  }

  glm::vec4 operator()(glm::vec2 uv) const;
  glm::vec4 nearest(double s, double t) const;
  glm::vec4 bilinear(double s, double t) const;
};

// uv in OpenGL's convention (v up from the bottom row), sampled there;
// KHR_texture_transform acts in glTF's (v down from the top row): v is
// flipped, transformed and flipped back (1 - (1 - v) is exact in double).
glm::vec4 Sampler::operator()(glm::vec2 uv) const {
  double s = uv.x, t = uv.y;
  if (transformed) {
    const MaterialTexture& x = *texture;
    const double su = double(x.scale.x) * s, sv = double(x.scale.y) * (1.0 - t);
    s = cos_r * su + sin_r * sv + double(x.offset.x);
    t = 1.0 - (-sin_r * su + cos_r * sv + double(x.offset.y));
  }
  return texture->nearest ? nearest(s, t) : bilinear(s, t);
}

// NEAREST: the texel whose square holds the point, i = floor(s * width),
// j = floor(t * height) from the bottom row (OpenGL 2.1 section 3.8.8).
glm::vec4 Sampler::nearest(double s, double t) const {
  const TextureImage& im = *image;
  const int x = wrap_index(std::int64_t(std::floor(reduce(s, texture->wrap_s) * im.width)), im.width, texture->wrap_s);
  const int j = wrap_index(std::int64_t(std::floor(reduce(t, texture->wrap_t) * im.height)), im.height, texture->wrap_t);
  return {unit(im, x, j, 0), unit(im, x, j, 1), unit(im, x, j, 2), unit(im, x, j, 3)};
}

// LINEAR: the four texels whose centres surround the point, weighted by
// the point's fractions between them (OpenGL 2.1 section 3.8.8): RGB
// decoded to linear, interpolated and encoded back; alpha interpolated.
glm::vec4 Sampler::bilinear(double s, double t) const {
  const TextureImage& im = *image;
  const double x = reduce(s, texture->wrap_s) * im.width - 0.5, y = reduce(t, texture->wrap_t) * im.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double a = x - fx, b = y - fy;
  const int xs[2] = {wrap_index(std::int64_t(fx), im.width, texture->wrap_s),
                     wrap_index(std::int64_t(fx) + 1, im.width, texture->wrap_s)};
  const int ys[2] = {wrap_index(std::int64_t(fy), im.height, texture->wrap_t),
                     wrap_index(std::int64_t(fy) + 1, im.height, texture->wrap_t)};
  const double w[2][2] = {{(1.0 - a) * (1.0 - b), a * (1.0 - b)}, {(1.0 - a) * b, a * b}};
  const std::vector<float>& linear = linear_table(im.bits);
  double sum[4] = {0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      if (w[j][i] == 0.0) continue;
      for (int c = 0; c < 3; ++c) sum[c] += w[j][i] * double(linear[stored(im, xs[i], ys[j], c)]);
      sum[3] += w[j][i] * double(unit(im, xs[i], ys[j], 3));
    }
  return {linear_to_srgb(float(sum[0])), linear_to_srgb(float(sum[1])), linear_to_srgb(float(sum[2])),
          std::clamp(float(sum[3]), 0.0f, 1.0f)};
}

}  // namespace

// ---------------------------------------------------------------------------
// A mesh's vertices.

namespace {

constexpr std::int32_t kNoMaterial = -1;

// True if materials a and b (indices, -1 for none) give the same texture:
// the same image (file or embedded bytes) under the same sampler.
bool same_texture(const std::vector<NamedMaterial>& materials, std::int32_t a, std::int32_t b) {
  if (a == b) return true;
  const auto texture = [&](std::int32_t m) -> const MaterialTexture* {
    return m < 0 ? nullptr : materials[std::size_t(m)].diffuse_texture ? &*materials[std::size_t(m)].diffuse_texture
                                                                          : nullptr;
  };
  const MaterialTexture *x = texture(a), *y = texture(b);
  if (!x || !y) return x == y;
  return x->image == y->image && x->embedded == y->embedded && x->wrap_s == y->wrap_s && x->wrap_t == y->wrap_t &&
         x->nearest == y->nearest && x->texcoord == y->texcoord && x->offset == y->offset && x->scale == y->scale &&
         x->rotation == y->rotation;
}

// Each output vertex's material: its first triangle's (kNoMaterial for a
// vertex no triangle uses); `mixed` counts the vertices whose triangles'
// materials give different textures.
Status vertex_materials(const std::vector<NamedMaterial>& materials, const std::vector<std::int32_t>& triangle_material,
                        const BakedMesh& mesh, std::vector<std::int32_t>& out, std::size_t& mixed) {
  const std::size_t nt = mesh.triangle_count();
  // One per output triangle, or (with faces_per_side) one per input triangle for both copies.
  const bool per_input = mesh.faces_per_side && nt % 2 == 0 && triangle_material.size() == nt / 2;
  const std::size_t inputs = per_input ? nt / 2 : nt;
  if (triangle_material.size() != inputs)
    return Status::error("textures: " + std::to_string(triangle_material.size()) + " triangle materials for " +
                         std::to_string(nt) + " triangles");
  constexpr std::int32_t kUnseen = -2;
  out.assign(mesh.vertex_count(), kUnseen);
  std::vector<char> conflict(out.size(), 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::int32_t m = triangle_material[t < inputs ? t : t - inputs];
    if (m < kNoMaterial || (m >= 0 && std::size_t(m) >= materials.size()))
      return Status::error("textures: triangle " + std::to_string(t) + " has material " + std::to_string(m) + " of " +
                           std::to_string(materials.size()));
    for (std::size_t c = 3 * t; c < 3 * t + 3; ++c) {
      std::int32_t& v = out[mesh.triangles[c]];
      if (v == kUnseen) v = m;
      else if (!same_texture(materials, v, m)) conflict[mesh.triangles[c]] = 1;
    }
  }
  std::replace(out.begin(), out.end(), kUnseen, kNoMaterial);
  mixed = std::size_t(std::count(conflict.begin(), conflict.end(), char(1)));
  return Status::success();
}

// The decoded image of every material whose texture is sampled (null for
// the others), each image decoded once; a texture reading another
// coordinate set than 0 is left out with a warning.
Status decode_used(const std::vector<NamedMaterial>& materials, std::vector<TextureImage>& images,
                   std::vector<const TextureImage*>& of_material, Warnings& warnings) {
  std::map<std::pair<const void*, std::string>, std::size_t> decoded;  // (embedded bytes, file) -> images[i]
  std::vector<std::size_t> index(materials.size(), SIZE_MAX);
  for (std::size_t m = 0; m < materials.size(); ++m) {
    const std::optional<MaterialTexture>& t = materials[m].diffuse_texture;
    if (!t) continue;
    if (t->texcoord != 0) {
      warnings.emplace_back("material '" + materials[m].name + "': its diffuse texture reads texture coordinate set " +
                            std::to_string(t->texcoord) + ", and only set 0 is carried: the texture is not sampled");
      continue;
    }
    const auto key = std::make_pair(static_cast<const void*>(t->embedded.get()), t->embedded ? std::string() : t->image);
    auto [at, added] = decoded.try_emplace(key, images.size());
    if (added) {
      images.emplace_back();
      if (Status s = decode_texture(*t, images.back()); !s) return s;
    }
    index[m] = at->second;
  }
  of_material.assign(materials.size(), nullptr);
  for (std::size_t m = 0; m < materials.size(); ++m)
    if (index[m] != SIZE_MAX) of_material[m] = &images[index[m]];
  return Status::success();
}

}  // namespace

glm::vec4 sample_texture(const TextureImage& image, const MaterialTexture& texture, glm::vec2 uv) {
  if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
  return Sampler(image, texture)(uv);
}

Status sample_textures(const std::vector<NamedMaterial>& materials, const std::vector<std::int32_t>& triangle_material,
                       const BakedMesh& mesh, std::vector<float>& rgba_scale, Warnings* warnings) {
  const std::size_t nv = mesh.vertex_count();
  rgba_scale.assign(4 * nv, 1.0f);
  if (std::none_of(materials.begin(), materials.end(), [](const NamedMaterial& m) { return m.diffuse_texture; }))
    return Status::success();
  Warnings local;
  Warnings& warn = warnings ? *warnings : local;
  std::vector<std::int32_t> material;
  std::size_t mixed = 0;
  if (Status s = vertex_materials(materials, triangle_material, mesh, material, mixed); !s) return s;
  std::vector<TextureImage> images;
  std::vector<const TextureImage*> image_of;
  if (Status s = decode_used(materials, images, image_of, warn); !s) return s;
  std::vector<Sampler> samplers;
  std::vector<std::int32_t> sampler_of(materials.size(), -1);
  for (std::size_t m = 0; m < materials.size(); ++m)
    if (image_of[m]) {
      sampler_of[m] = std::int32_t(samplers.size());
      samplers.emplace_back(*image_of[m], *materials[m].diffuse_texture);
    }
  const bool have_uv = mesh.texcoords.size() == 2 * nv;
  std::size_t without_uv = 0;
  for (std::size_t v = 0; v < nv && !have_uv; ++v) without_uv += material[v] >= 0 && sampler_of[std::size_t(material[v])] >= 0;
  if (without_uv)
    warn.emplace_back(std::to_string(without_uv) + " vertices have a textured material but no texture coordinates: "
                      "they are not textured");
  if (mixed)
    warn.emplace_back(std::to_string(mixed) + " vertices are shared by triangles whose materials have different "
                      "textures: each is sampled with its first triangle's");
  if (!have_uv || samplers.empty()) return Status::success();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      if (material[v] < 0 || sampler_of[std::size_t(material[v])] < 0) continue;
      const glm::vec4 c = samplers[std::size_t(sampler_of[std::size_t(material[v])])](
          glm::vec2(mesh.texcoords[2 * v], mesh.texcoords[2 * v + 1]));
      for (int k = 0; k < 4; ++k) rgba_scale[4 * v + std::size_t(k)] = c[k];
    }
  });
  return Status::success();
}

}  // namespace litbake

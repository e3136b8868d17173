// io/gltf_materials.cpp: glTF materials in OpenGL terms, for the glTF reader
// (io/gltf_read.cpp), from the document its checks passed (check_materials
// there: every property read here has its glTF 2.0 type and range).
//
// A glTF material becomes the OpenGL material the bake lights with, the way
// MTL's Kd and Ka do: diffuse = ambient = the base colour factor (linear, so
// in display values through linear_to_srgb), its alpha the alpha of every
// term, emission = emissiveFactor times KHR_materials_emissive_strength's
// emissiveStrength (clamped to 1 as a display value), no specular and
// shininess 0 (metallic-roughness has no OpenGL counterpart). The base
// colour texture becomes NamedMaterial::diffuse_texture: the texel a viewer
// multiplies the lit colour by, as OpenGL's GL_MODULATE does
// (docs/textures.md). KHR_materials_pbrSpecularGlossiness's diffuseFactor
// and diffuseTexture are its base colour and base colour texture.
#include <litbake/gltf.h>

#include "io/gltf_asset.h"

#include <algorithm>
#include <string>
#include <vector>

namespace litbake::detail {
namespace {

using json = nlohmann::json;

const json* member(const json& o, const char* key) {
  if (!o.is_object()) return nullptr;
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}

const json* extension(const json& o, const char* name) {
  const json* e = member(o, "extensions");
  return e ? member(*e, name) : nullptr;
}

double number_or(const json& o, const char* key, double fallback) {
  const json* v = member(o, key);
  return v && v->is_number() ? v->get<double>() : fallback;
}

// glTF 2.0 spec, "Samplers": wrapS / wrapT (REPEAT when absent).
TextureWrap wrap_of(const json* sampler, const char* key) {
  const double w = sampler ? number_or(*sampler, key, 10497) : 10497;
  if (w == 33071) return TextureWrap::clamp_to_edge;
  if (w == 33648) return TextureWrap::mirrored_repeat;
  return TextureWrap::repeat;
}

// The image a texture samples: `source`, else the source of an extension
// that names an image of another format (KHR_texture_basisu, EXT_texture_webp,
// EXT_texture_avif, MSFT_texture_dds).
const json* texture_source(const json& texture) {
  if (const json* s = member(texture, "source")) return s;
  for (const char* name : {"KHR_texture_basisu", "EXT_texture_webp", "EXT_texture_avif", "MSFT_texture_dds"})
    if (const json* e = extension(texture, name))
      if (const json* s = member(*e, "source")) return s;
  return nullptr;
}

// The texture a textureInfo names, with its sampler, texture coordinate set
// and KHR_texture_transform; empty where its image is not known.
std::optional<MaterialTexture> texture_of(const json& root, const json& info, const std::vector<GltfImage>& images) {
  const json& textures = root["textures"];
  const json& texture = textures[info["index"].get<std::size_t>()];
  const json* source = texture_source(texture);
  if (!source || !source->is_number_unsigned() || source->get<std::size_t>() >= images.size()) return std::nullopt;
  const GltfImage& image = images[source->get<std::size_t>()];
  MaterialTexture t;
  if (!image.file.empty()) t.image = image.file;
  else if (image.bytes) t.embedded = image.bytes;
  else return std::nullopt;
  t.mime = image.mime;
  const json* sampler = nullptr;
  if (const json* s = member(texture, "sampler")) sampler = &root["samplers"][s->get<std::size_t>()];
  t.wrap_s = wrap_of(sampler, "wrapS");
  t.wrap_t = wrap_of(sampler, "wrapT");
  t.nearest = sampler && number_or(*sampler, "magFilter", 9729) == 9728;
  t.texcoord = int(number_or(info, "texCoord", 0));
  if (const json* tt = extension(info, "KHR_texture_transform")) {
    if (const json* o = member(*tt, "offset")) t.offset = glm::vec2(float((*o)[0]), float((*o)[1]));
    if (const json* s = member(*tt, "scale")) t.scale = glm::vec2(float((*s)[0]), float((*s)[1]));
    t.rotation = float(number_or(*tt, "rotation", 0.0));
    t.texcoord = int(number_or(*tt, "texCoord", t.texcoord));
  }
  return t;
}

glm::vec4 display_color(const json* factor, glm::vec4 fallback_linear, double scale = 1.0) {
  glm::vec4 c = fallback_linear;
  if (factor)
    for (std::size_t k = 0; k < factor->size(); ++k) c[int(k)] = float((*factor)[k].get<double>());
  for (int k = 0; k < 3; ++k) c[k] = linear_to_srgb(float(std::min(1.0, double(c[k]) * scale)));
  return c;
}

NamedMaterial convert(const json& root, const json& gm, const std::vector<GltfImage>& images) {
  NamedMaterial nm;
  if (const json* name = member(gm, "name")) nm.name = name->get<std::string>();
  const json* factor = nullptr;
  const json* texture = nullptr;
  if (const json* pbr = member(gm, "pbrMetallicRoughness")) {
    factor = member(*pbr, "baseColorFactor");
    texture = member(*pbr, "baseColorTexture");
  }
  if (const json* sg = extension(gm, "KHR_materials_pbrSpecularGlossiness")) {
    factor = member(*sg, "diffuseFactor");
    texture = member(*sg, "diffuseTexture");
  }
  const glm::vec4 base = display_color(factor, glm::vec4(1.0f));
  const float alpha = base.a;
  nm.material.diffuse = nm.material.ambient = base;
  nm.material.specular = glm::vec4(0.0f, 0.0f, 0.0f, alpha);
  double strength = 1.0;
  if (const json* es = extension(gm, "KHR_materials_emissive_strength")) strength = number_or(*es, "emissiveStrength", 1.0);
  glm::vec4 emission = display_color(member(gm, "emissiveFactor"), glm::vec4(0.0f), strength);
  emission.a = alpha;
  nm.material.emission = emission;
  nm.material.shininess = 0.0f;
  if (texture) nm.diffuse_texture = texture_of(root, *texture, images);
  return nm;
}

}  // namespace

std::vector<NamedMaterial> gltf_materials(const nlohmann::json& root, const std::vector<GltfImage>& images) {
  std::vector<NamedMaterial> out;
  if (const json* list = member(root, "materials"))
    for (const json& gm : *list) out.push_back(convert(root, gm, images));
  return out;
}

}  // namespace litbake::detail

// io/gltf_features.cpp: which glTF features that change what a viewer shows
// the bake applies, and what an output of another format loses of a glTF
// asset. The whole list, feature by feature, is docs/pipeline.md's "glTF
// features" table; the reader (io/gltf_read.cpp) refuses what it cannot read
// (asset.minVersion above 2.0, required extensions it does not know,
// EXT_mesh_gpu_instancing, compressed data) and applies the rest: node
// transforms, morph targets at their default weights, sparse accessors,
// KHR_mesh_quantization, the base colour factor and texture with
// KHR_texture_transform, KHR_materials_emissive_strength and
// KHR_materials_pbrSpecularGlossiness's diffuse colour.
#include <litbake/formats.h>

#include "io/gltf_asset.h"
#include "io/write_shared.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

namespace litbake::detail {
namespace {

using json = nlohmann::json;

std::size_t count_of(const json& root, const char* key) {
  const auto it = root.find(key);
  return it != root.end() && it->is_array() ? it->size() : 0;
}

// Extensions whose meaning the bake applies (or that change nothing a
// viewer shows of the lit colours).
bool applied_extension(const std::string& name) {
  static const std::set<std::string> applied{
      "KHR_mesh_quantization",           "KHR_texture_transform",
      "KHR_materials_emissive_strength", "KHR_materials_pbrSpecularGlossiness",
      "KHR_draco_mesh_compression",      "EXT_meshopt_compression",
      "KHR_meshopt_compression",         "KHR_xmp_json_ld",
      "KHR_texture_basisu",              "EXT_texture_webp",
      "EXT_texture_avif",                "MSFT_texture_dds"};
  return applied.count(name) != 0;
}

// Why an extension that changes what a viewer shows is not applied.
std::string unapplied(const std::string& name) {
  if (name == "KHR_lights_punctual") return name + " (the scene's lights are used)";
  if (name == "KHR_materials_unlit") return name + " (lit all the same: lighting is the bake's purpose)";
  if (name == "KHR_materials_variants") return name + " (each primitive's default material is lit)";
  if (name.rfind("KHR_materials_", 0) == 0) return name + " (no OpenGL 2.1 counterpart)";
  return name;
}

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

void warn_unapplied(const json& root, const std::vector<GltfPlacement>& placements, Warnings& warnings) {
  std::vector<std::string> words;
  if (const std::size_t n = count_of(root, "animations")) words.push_back(counted(n, "animation", "animations") +
                                                                          " (the rest pose is lit)");
  if (const std::size_t n = count_of(root, "skins")) words.push_back(counted(n, "skin", "skins") +
                                                                     " (the bind pose is lit)");
  const std::size_t scenes = count_of(root, "scenes");
  if (scenes > 1 && root.contains("scene"))
    words.push_back("scenes other than scenes[" + std::to_string(root["scene"].get<std::size_t>()) + "] (not lit)");
  if (const auto it = root.find("extensionsUsed"); it != root.end())
    for (const json& e : *it)
      if (!applied_extension(e.get<std::string>())) words.push_back(unapplied(e.get<std::string>()));
  std::set<std::size_t> lit;
  for (const GltfPlacement& p : placements) lit.insert(p.mesh);
  if (const std::size_t unlit = count_of(root, "meshes") - std::min(lit.size(), count_of(root, "meshes")))
    words.push_back(counted(unlit, "mesh", "meshes") + " no node of the lit scene places (not lit)");
  if (!words.empty())
    warnings.push_back("glTF features the bake does not apply (a glTF output keeps them): " + listed(words));
}

// Another format's writer writes the mesh of its own: its materials where
// the format carries them (an OBJ's library of its own, with their colours
// and base colour textures), its first texture coordinates where it carries
// them (FormatCarries); "" (a mesh of its own, the format not known) as a
// format that carries neither.
std::string GltfAsset::lost_in(std::string_view format_id) const {
  if (format_id == "gltf" || format_id == "glb") return "";
  const FormatInfo* f = format_named(format_id);
  const bool materials = f && f->carries.materials, texcoords = f && f->carries.texcoords;
  std::vector<std::string> words;
  const std::size_t nodes = count_of(document, "nodes");
  // An OBJ output names each placed node's triangles with an `o` line
  // (asset_parts, io/assets.h; obj_write.cpp).
  words.push_back("the node hierarchy (" + counted(nodes, "node", "nodes") + "; the mesh is written in world space" +
                  (format_id == "obj" ? ", an object per placed node)" : ")"));
  std::set<long long> base_textures;
  if (materials)
    if (const auto it = document.find("materials"); it != document.end() && it->is_array())
      for (const json& m : *it) {
        const json* t = m.is_object() && m.contains("pbrMetallicRoughness") ? &m["pbrMetallicRoughness"] : nullptr;
        if (t && t->is_object() && t->contains("baseColorTexture") && (*t)["baseColorTexture"].is_object() &&
            (*t)["baseColorTexture"].contains("index") && (*t)["baseColorTexture"]["index"].is_number_integer())
          base_textures.insert((*t)["baseColorTexture"]["index"].get<long long>());
      }
  if (const std::size_t n = count_of(document, "materials"))
    words.push_back(materials ? "what the " + counted(n, "material", "materials") +
                                    " hold beyond their colours and base colour textures"
                              : counted(n, "material", "materials"));
  const std::size_t textures = count_of(document, "textures");
  if (const std::size_t n = textures - std::min(textures, base_textures.size()))
    words.push_back(materials ? counted(n, "other texture", "other textures") : counted(n, "texture", "textures"));
  for (const char* key : {"animations", "skins", "cameras"})
    if (const std::size_t n = count_of(document, key)) words.push_back(std::to_string(n) + " " + key);
  words.push_back(texcoords ? "every attribute but the lit colours, positions and first texture coordinates (tangents, "
                              "morph targets, other texture coordinate sets)"
                            : "every attribute but the lit colours and positions (texture coordinates, tangents, morph "
                              "targets)");
  return listed(words);
}

}  // namespace litbake::detail

// bake/ao_options.h: the checks of BakeOptions' AO that bake_mesh
// (bake/bake.cpp) and bake_polygons (openmesh/bake_polygons.cpp) share:
// the outputs it needs, and the warning when it cannot be seen. Internal.
#pragma once

#include <litbake/bake.h>

namespace litbake::detail {

// AO written as alpha needs an AO factor to write.
inline Status check_ao_options(const BakeOptions& opt) {
  if (opt.ao_to_alpha && opt.rays.ao_samples <= 0)
    return Status::error("AO to alpha needs ambient occlusion (ao_samples > 0)");
  return Status::success();
}

// True if material `m`'s ambient term is not black on some channel under
// the scene's ambient light: a_cm times the light model's a_cs plus every
// light's a_cli (OpenGL 2.1 equation 2.1). With GL_COLOR_MATERIAL on the
// ambient, a_cm is the tracked colour, taken as visible.
inline bool ambient_shows(const Scene& scene, const Material& m) {
  glm::vec3 light(scene.light_model.ambient);
  for (const Light& l : scene.lights) light += glm::vec3(l.ambient);
  if (light == glm::vec3(0.0f)) return false;
  const ColorMaterial cm = scene.color_material;
  if (cm == ColorMaterial::ambient || cm == ColorMaterial::ambient_and_diffuse) return true;
  return glm::vec3(m.ambient) * light != glm::vec3(0.0f);
}

// The scene's own materials: the front one, and the back one when two-sided.
inline bool scene_ambient_shows(const Scene& scene) {
  return ambient_shows(scene, scene.material) || (scene.light_model.two_side && ambient_shows(scene, scene.back()));
}

// AoMode::ambient scales only the ambient terms: where none shows
// (`ambient_visible()` false: ambient_shows false for every material the
// bake uses), AO changes nothing, and the report says so. `ambient_visible`
// is asked only when AO is on in ambient mode (it may scan the triangles).
template <class AmbientVisible>
void warn_if_ao_unseen(const BakeOptions& opt, AmbientVisible&& ambient_visible, Warnings& warnings) {
  if (opt.rays.ao_samples > 0 && opt.ao_mode == AoMode::ambient && !ambient_visible())
    warnings.emplace_back(
        "ambient occlusion has no visible effect: it scales only the ambient terms, and every one is black "
        "(the light model's and the lights' ambient times the materials' ambient, MTL Ka); "
        "AO mode full (--ao-mode full) scales the whole colour");
}

}  // namespace litbake::detail

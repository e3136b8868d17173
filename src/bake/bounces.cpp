// bake/bounces.cpp: the bounce stage (bake/bounces.h).
#include "bake/bounces.h"

#include "rays/bounce.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace litbake::detail {
namespace {

// The scene whose lighting is the light leaving a surface for the next
// bounce, L_0: emission plus the diffuse terms of the lights (with their
// shadows). The ambient terms (the light model's and the lights') and the
// specular terms are zero: ambient light stays OpenGL's term in the viewed
// colour, and specular reflection stays direct.
Scene leaving_scene(const Scene& s) {
  Scene out = s;
  out.light_model.ambient = glm::vec4(0.0f, 0.0f, 0.0f, out.light_model.ambient.w);
  for (Light& l : out.lights) {
    l.ambient = glm::vec4(0.0f, 0.0f, 0.0f, l.ambient.w);
    l.specular = glm::vec4(0.0f, 0.0f, 0.0f, l.specular.w);
  }
  return out;
}

// The scene whose lighting is the light a surface emits: no lights and no
// ambient light, so the kernel returns e_cm (OpenGL 2.1 equation 2.1), with
// GL_COLOR_MATERIAL's emission as the file sets it.
Scene emission_scene(const Scene& s) {
  Scene out = s;
  out.lights.clear();
  out.light_model.ambient = glm::vec4(0.0f, 0.0f, 0.0f, out.light_model.ambient.w);
  return out;
}

// A material whose ambient is its diffuse and whose emission is black:
// under ambient light (1, 1, 1) and no lights the kernel returns its
// diffuse reflectance d_cm (OpenGL 2.1 equation 2.1: e_cm + a_cm * a_cs).
Material reflectance_material(Material m) {
  m.ambient = m.diffuse;
  m.emission = glm::vec4(0.0f, 0.0f, 0.0f, m.emission.w);
  return m;
}

// The scene whose lighting is each vertex's diffuse reflectance, through the
// kernel's own choice of material, side and GL_COLOR_MATERIAL: a colour that
// tracks the diffuse tracks the ambient too, a tracked ambient, emission or
// specular alone is not tracked (the material's diffuse is the reflectance).
Scene reflectance_scene(const Scene& s) {
  Scene out = s;
  out.lights.clear();
  out.light_model.ambient = glm::vec4(1.0f);
  out.material = reflectance_material(s.material);
  if (s.back_material) out.back_material = reflectance_material(*s.back_material);
  const ColorMaterial cm = s.color_material;
  out.color_material = cm == ColorMaterial::diffuse || cm == ColorMaterial::ambient_and_diffuse
                           ? ColorMaterial::ambient_and_diffuse
                           : ColorMaterial::none;
  return out;
}

// RGB per vertex of `scene` lit at `vertices` (unclamped), as doubles.
Status lit_rgb(const Scene& scene, const VertexArrays& vertices, VertexMaterials by, ShadeOptions options,
               std::span<const Material> materials, std::vector<double>& out) {
  PreparedLighting lighting;
  if (Status st = prepare_lighting(scene, lighting); !st) return st;
  options.clamp = false;
  options.ao_mode = AoMode::ambient;
  by.materials = materials;
  std::vector<float> rgba(4 * vertices.count);
  shade_by_material(lighting, vertices, by, options, rgba.data());
  out.resize(3 * vertices.count);
  for (std::size_t i = 0; i < vertices.count; ++i)
    for (int c = 0; c < 3; ++c) out[3 * i + c] = rgba[4 * i + c];
  return Status::success();
}

float finite_value(double v) { return float(std::clamp(v, -double(FLT_MAX), double(FLT_MAX))); }

// Which output vertices light each side of each geometry triangle.
BounceSides bounce_sides(const BounceInput& in) {
  const std::size_t n = in.geometry_triangles;
  const std::vector<std::uint32_t>& tris = *in.triangles;
  BounceSides s;
  s.front.assign(3 * n, BounceSides::kNoSide);
  s.back.assign(3 * n, BounceSides::kNoSide);
  for (std::size_t t = 0; t < n; ++t) {
    if (in.faces_per_side) {
      // The back copy t + n has the reversed winding (c0, c2, c1).
      static constexpr int kBackCorner[3] = {0, 2, 1};
      for (int k = 0; k < 3; ++k) {
        s.front[3 * t + k] = tris[3 * t + k];
        s.back[3 * t + k] = tris[3 * (t + n) + kBackCorner[k]];
      }
      continue;
    }
    const bool shows_back = in.back && !in.back->empty() && (*in.back)[tris[3 * t]] != 0;
    std::uint32_t* side = shows_back ? s.back.data() : s.front.data();
    for (int k = 0; k < 3; ++k) side[3 * t + k] = tris[3 * t + k];
  }
  return s;
}

}  // namespace

Status diffuse_reflectance(const Scene& scene, VertexArrays vertices, const VertexMaterials& by,
                           const ShadeOptions& shade, std::vector<double>& rho) {
  std::vector<Material> reflectance(by.materials.begin(), by.materials.end());
  for (Material& m : reflectance) m = reflectance_material(m);
  vertices.light_visibility = nullptr;  // no lights
  vertices.ambient_occlusion = nullptr;
  if (Status st = lit_rgb(reflectance_scene(scene), vertices, by, shade, reflectance, rho); !st) return st;
  for (double& a : rho) a = std::clamp(a, 0.0, 1.0);  // a reflectance above 1 would make light
  return Status::success();
}

Status bounce_emitters(const BounceInput& in, BounceStart& out) {
  VertexArrays vertices = in.vertices;
  vertices.light_visibility = nullptr;  // no lights
  vertices.ambient_occlusion = nullptr;
  out.sides = bounce_sides(in);
  if (Status st = lit_rgb(emission_scene(*in.scene), vertices, in.by, in.shade, in.by.materials, out.emission); !st)
    return st;
  for (double& e : out.emission) e = std::isfinite(e) ? e : 0.0;
  out.emits = std::any_of(out.emission.begin(), out.emission.end(), [](double e) { return e != 0.0; });
  return Status::success();
}

Status bounce_start(const BounceInput& in, BounceStart& out) {
  if (out.sides.front.empty() && in.geometry_triangles > 0)
    if (Status st = bounce_emitters(in, out); !st) return st;
  VertexArrays vertices = in.vertices;
  vertices.ambient_occlusion = nullptr;
  // L_0, with the file's materials as they are.
  if (Status st = lit_rgb(leaving_scene(*in.scene), vertices, in.by, in.shade, in.by.materials, out.direct); !st)
    return st;
  if (out.emission.size() != out.direct.size()) out.emission.assign(out.direct.size(), 0.0);
  out.lit = true;
  return diffuse_reflectance(*in.scene, vertices, in.by, in.shade, out.albedo);
}

std::optional<GatherEmission> gather_emission(const BounceSides& sides, const std::vector<double>& emission, bool emits) {
  if (!emits) return std::nullopt;
  return GatherEmission{sides.front.data(), sides.back.data(), emission.data(), emission.size() / 3};
}

void add_finite_rgb(const std::vector<double>& light, std::size_t count, float* rgba) {
  for (std::size_t i = 0; i < count; ++i)
    for (int c = 0; c < 3; ++c) rgba[4 * i + c] = finite_value(double(rgba[4 * i + c]) + light[3 * i + c]);
}

void add_bounce_light(const BounceInput& in, const BounceStart& start, bool clamp, std::vector<float>& rgba) {
  if (in.bounces <= 0 || !in.hits || in.hits->samples == 0) return;
  add_finite_rgb(bounce_light(*in.hits, start.sides, start.direct, start.albedo, start.emission,
                              in.scene->environment, in.bounces),
                 in.vertices.count, rgba.data());
  if (clamp)
    for (float& v : rgba) v = std::clamp(v, 0.0f, 1.0f);
}

}  // namespace litbake::detail

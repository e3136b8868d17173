// shade/lighting.cpp: prepare_lighting() (the eye-space lights) and
// shade_vertices(): the scalar kernel, the plans that the SIMD kernels
// (shade/lighting_simd.cpp) execute, and the parallel loop over the vertices.
// All of it evaluates OpenGL 2.1 section 2.14.1, equation 2.1, on vertex
// arrays:
//
//   c = e_cm + a_cm * a_cs
//     + sum_i att_i * spot_i * (a_cm * a_cli + (n (.) VP_i) d_cm * d_cli
//                               + f_i (n (.) h_i)^s_rm * s_cm * s_cli)
//
// Everything that depends on the scene alone is decided in prepare_lighting():
// eye-space light vectors, whether a light is directional, spotted or
// attenuated. Everything that depends on the scene and the call's options is
// decided in the plan (build_plan); the per-vertex loops then only do the work
// those flags ask for.
//
// The spot factor (OpenGL 2.1 section 2.14.1; spot_factor() here, SpotFactor
// in shade/lighting_simd.cpp): spot = 0 outside the cone (s < cos cutoff),
// else max(s, 0)^spot_exponent, with
// s = unit(V - P_light) . unit(spot_direction).
#include <litbake/lighting.h>

#include "base/float_env.h"
#include "shade/lighting_plan.h"
#include "shade/preparations.h"
#include "shade/simd_targets.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

namespace litbake {
namespace {

using detail::FlushDenormals;

// GL_COLOR_MATERIAL: the current colour replaces the tracked term(s).
void apply_color_material(Material& m, ColorMaterial cm, const glm::vec4& c) {
  switch (cm) {
    case ColorMaterial::emission: m.emission = c; break;
    case ColorMaterial::ambient: m.ambient = c; break;
    case ColorMaterial::diffuse: m.diffuse = c; break;
    case ColorMaterial::specular: m.specular = c; break;
    case ColorMaterial::ambient_and_diffuse: m.ambient = c; m.diffuse = c; break;
    case ColorMaterial::none: break;
  }
}

bool finite_mat3(const glm::mat3& m) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// A matrix whose upper 3x3 cannot be inverted has no normal matrix (OpenGL
// leaves the result undefined); its determinant relative to its scale tells.
bool singular(const glm::mat4& m) {
  const glm::mat3 a(m);
  if (!finite_mat3(a)) return true;
  const double det = glm::determinant(glm::dmat3(a));
  double scale = 0.0;
  for (int c = 0; c < 3; ++c) scale = std::max(scale, double(glm::length(a[c])));
  return !(std::fabs(det) > 1e-30 * scale * scale * scale) || scale == 0.0;
}

glm::vec3 safe_normalize(const glm::vec3& v) {
  const float l2 = glm::dot(v, v);
  if (!(l2 > 0.0f) || !std::isfinite(l2)) {
    // Too small or too large to square in float: normalize in double.
    const glm::dvec3 d(v);
    const double l = glm::length(d);
    return l > 0.0 && std::isfinite(l) ? glm::vec3(d / l) : glm::vec3(0.0f);
  }
  return v / std::sqrt(l2);
}

// cos(spot_cutoff), the cone's edge; the cutoff is in degrees.
double spot_cos_cutoff(float cutoff_degrees) {
  return std::cos(double(cutoff_degrees) * std::numbers::pi / 180.0);
}

// The spot factor for s = unit(V - P_light) . unit(spot direction): 0 outside
// the cone (s < cos cutoff), else max(s, 0)^exponent; exponent 0 gives 1
// (0^0 = 1, docs/lighting-model.md). One rule for the scalar kernel (float)
// and the directional spotlights' constant factor (double).
template <typename T>
T spot_factor(T s, T cos_cutoff, T exponent) {
  if (s < cos_cutoff) return T(0);
  return exponent == T(0) ? T(1) : std::pow(std::max(s, T(0)), exponent);
}

inline float sanitize(float c, bool clamp) {
  if (c != c) return 0.0f;  // NaN
  if (clamp) return c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;
  const float mx = std::numeric_limits<float>::max();
  return c > mx ? mx : (c < -mx ? -mx : c);
}

// Equation 2.1 for one eye-space vertex, in float.
struct Kernel {
  const PreparedLighting& lighting;
  Material front, back;
  bool two_side, local_viewer, separate;
  ColorMaterial cm;

  void vertex(const glm::vec3& pos, glm::vec3 n, const float* color, const float* visibility, float ao,
              bool back_side, glm::vec4& primary, glm::vec4& secondary) const {
    Material m = back_side ? back : front;
    if (back_side) n = -n;
    if (cm != ColorMaterial::none) {
      const glm::vec4 c = color ? glm::vec4(color[0], color[1], color[2], color[3]) : glm::vec4(1.0f);
      apply_color_material(m, cm, c);
    }
    const bool mat_spec = rgb_nonzero(m.specular);
    glm::vec3 c = glm::vec3(m.emission) + ao * glm::vec3(m.ambient) * glm::vec3(lighting.scene->light_model.ambient);
    glm::vec3 s(0.0f);
    const glm::vec3 eye_dir = local_viewer ? safe_normalize(-pos) : glm::vec3(0, 0, 1);

    for (std::size_t li = 0; li < lighting.lights.size(); ++li) {
      const EyeLight& l = lighting.lights[li];
      const float vis = visibility ? visibility[li] : 1.0f;
      glm::vec3 VP;
      float factor = 1.0f;  // att * spot
      if (l.directional) {
        VP = l.direction;
        if (l.spot) factor = l.constant_spot;
      } else {
        const glm::vec3 d = glm::vec3(l.position) - pos;
        const float d2 = glm::dot(d, d);
        float dist;
        if (d2 > 0.0f && std::isfinite(d2)) {
          dist = std::sqrt(d2);
          VP = d / dist;
        } else {
          dist = float(glm::length(glm::dvec3(d)));
          VP = safe_normalize(d);
        }
        if (l.attenuated) {
          const float denom = l.k0 + dist * (l.k1 + l.k2 * dist);
          // denom is 0 only for k0 = 0 at d = 0: OpenGL leaves it undefined;
          // litbake takes the largest finite attenuation.
          factor = denom > 0.0f ? std::min(1.0f / denom, std::numeric_limits<float>::max())
                                : std::numeric_limits<float>::max();
        }
        // s = unit(V - P) . unit(s_dl); outside the cone the factor is 0 and
        // the light contributes nothing at all.
        if (l.spot) factor *= spot_factor(-glm::dot(VP, l.spot_direction), l.spot_cos_cutoff, l.spot_exponent);
      }
      if (factor == 0.0f) continue;
      const float ndotvp = glm::dot(n, VP);
      glm::vec3 term = ao * glm::vec3(m.ambient) * glm::vec3(l.ambient);
      if (ndotvp > 0.0f && vis > 0.0f) {
        term += vis * ndotvp * glm::vec3(m.diffuse) * glm::vec3(l.diffuse);
        if (mat_spec && rgb_nonzero(l.specular)) {
          const glm::vec3 h = safe_normalize(VP + eye_dir);
          const float ndoth = std::max(glm::dot(n, h), 0.0f);
          // pow(x, 0) is 1 for every x, 0 included (0^0 = 1, docs/lighting-model.md).
          const float sf = m.shininess == 0.0f ? 1.0f : std::pow(ndoth, m.shininess);
          const glm::vec3 spec = vis * sf * glm::vec3(m.specular) * glm::vec3(l.specular);
          if (separate) s += factor * spec;
          else term += spec;
        }
      }
      c += factor * term;
    }
    primary = glm::vec4(c, m.diffuse.w);
    secondary = glm::vec4(s, 0.0f);
  }
};

// Light `l` in eye space (modelview `mv`): its vectors computed in double and
// rounded to float.
EyeLight eye_light(const Light& l, const glm::mat4& mv) {
  EyeLight e;
  const glm::dvec4 pos = glm::dmat4(mv) * glm::dvec4(l.position);
  e.directional = pos.w == 0.0;
  if (e.directional) {
    e.position = glm::vec4(glm::vec3(pos), 0.0f);
    e.direction = glm::vec3(glm::length(glm::dvec3(pos)) > 0.0 ? glm::normalize(glm::dvec3(pos)) : glm::dvec3(0.0));
  } else {
    e.position = glm::vec4(glm::vec3(glm::dvec3(pos) / pos.w), 1.0f);
  }
  const glm::dvec3 sd = glm::dmat3(glm::mat3(mv)) * glm::dvec3(l.spot_direction);
  e.spot_direction = glm::vec3(glm::length(sd) > 0.0 ? glm::normalize(sd) : glm::dvec3(0.0));
  e.spot = l.spot_cutoff != 180.0f;
  e.spot_cos_cutoff = float(spot_cos_cutoff(l.spot_cutoff));
  e.spot_exponent = l.spot_exponent;
  e.k0 = l.constant_attenuation;
  e.k1 = l.linear_attenuation;
  e.k2 = l.quadratic_attenuation;
  e.attenuated = !e.directional && !(e.k0 == 1.0f && e.k1 == 0.0f && e.k2 == 0.0f);
  e.ambient = l.ambient;
  e.diffuse = l.diffuse;
  e.specular = l.specular;
  if (e.directional && e.spot) {
    // A directional spotlight: the vector from the light to every vertex is
    // -VP (the specification's unit vector between a point at infinity and
    // a finite one), so the spot factor is one number for the whole scene.
    e.directional_spot_constant = true;
    const double s = glm::dot(-glm::dvec3(e.direction), glm::dvec3(e.spot_direction));
    e.constant_spot = float(spot_factor(s, double(e.spot_cos_cutoff), double(l.spot_exponent)));
  }
  return e;
}

// prepare_lighting's calls (shade/preparations.h).
std::atomic<std::uint64_t> preparations{0};

}  // namespace

std::uint64_t detail::lighting_preparations() { return preparations.load(std::memory_order_relaxed); }

Status prepare_lighting(const Scene& scene, PreparedLighting& out) {
  preparations.fetch_add(1, std::memory_order_relaxed);
  PreparedLighting p;
  p.scene = &scene;
  p.modelview = scene.modelview;
  if (singular(scene.modelview))
    return Status::error("modelview: the upper 3x3 is singular or not finite, so normals cannot be transformed");
  p.normal_matrix = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(glm::mat3(scene.modelview)))));
  p.modelview_identity = scene.modelview == glm::mat4(1.0f);
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const glm::mat4 mv = l.modelview ? *l.modelview : scene.modelview;
    if (l.modelview && !std::isfinite(glm::determinant(glm::dmat4(mv))))
      return Status::error("lights[" + std::to_string(i) + "].modelview: not finite");
    p.lights.push_back(eye_light(l, mv));
  }
  out = std::move(p);
  return Status::success();
}

namespace {

// The scalar kernel, one vertex at a time: the scalar_float variant, and the
// fallback for the vertices the SIMD kernels hand back (zero or non-finite
// lengths to normalize, non-finite input).
struct ScalarShader {
  const PreparedLighting& lighting;
  const VertexArrays& in;
  const ShadeOptions& opt;
  Kernel k;
  float* out_rgba;
  float* out_secondary;

  ScalarShader(const PreparedLighting& lighting_, const Material& front, const Material& back,
               const VertexArrays& in_, const ShadeOptions& opt_, float* o, float* o2)
      : lighting(lighting_), in(in_), opt(opt_),
        k{lighting_, front, back, lighting_.scene->light_model.two_side, lighting_.scene->light_model.local_viewer,
          lighting_.scene->light_model.color_control == ColorControl::separate_specular_color,
          lighting_.scene->color_material},
        out_rgba(o), out_secondary(o2) {}

  void operator()(std::size_t i) const {
    glm::vec3 pos(in.positions[3 * i], in.positions[3 * i + 1], in.positions[3 * i + 2]);
    glm::vec3 normal(in.normals[3 * i], in.normals[3 * i + 1], in.normals[3 * i + 2]);
    if (!lighting.modelview_identity) {
      const glm::vec4 pe = lighting.modelview * glm::vec4(pos, 1.0f);
      pos = pe.w == 1.0f ? glm::vec3(pe) : glm::vec3(pe) / pe.w;
      normal = lighting.normal_matrix * normal;
    }
    if (lighting.scene->normalize) normal = safe_normalize(normal);
    bool back_side = false;
    if (opt.side == Side::back) {
      back_side = true;
    } else if (opt.side == Side::facing && k.two_side) {
      const glm::vec3 view = k.local_viewer ? -pos : glm::vec3(0, 0, 1);
      back_side = glm::dot(normal, view) < 0.0f;
    }
    glm::vec4 prim, sec;
    const float ao = in.ambient_occlusion ? in.ambient_occlusion[i] : 1.0f;
    const bool ao_full = opt.ao_mode == AoMode::full;
    k.vertex(pos, normal, in.colors ? in.colors + 4 * i : nullptr,
             in.light_visibility ? in.light_visibility + i * lighting.lights.size() : nullptr, ao_full ? 1.0f : ao,
             back_side, prim, sec);
    if (ao_full) {  // AoMode::full: the whole RGB, before any clamping (lighting.h)
      prim = glm::vec4(glm::vec3(prim) * ao, prim.a);
      sec = glm::vec4(glm::vec3(sec) * ao, sec.a);
    }
    float* o = out_rgba + 4 * i;
    if (k.separate && !out_secondary) {
      for (int c = 0; c < 4; ++c) {
        const float a = sanitize(prim[c], opt.clamp), b = sanitize(sec[c], opt.clamp);
        o[c] = sanitize(a + b, opt.clamp);
      }
    } else {
      for (int c = 0; c < 4; ++c) o[c] = sanitize(prim[c], opt.clamp);
      if (out_secondary)
        for (int c = 0; c < 4; ++c) out_secondary[4 * i + c] = sanitize(sec[c], opt.clamp);
    }
  }
};

// One light's eye-space data in double, recomputed from the scene (for the
// double-precision variant; prepare_lighting rounds it to float).
struct EyeLightD {
  glm::dvec3 position{0.0}, direction{0.0, 0.0, 1.0}, spot_direction{0.0, 0.0, -1.0};
  double spot_cos_cutoff = -1.0, constant_spot = 1.0;
};

EyeLightD eye_light_double(const Scene& scene, const Light& l) {
  EyeLightD e;
  const glm::dmat4 mv(l.modelview ? *l.modelview : scene.modelview);
  const glm::dvec4 pos = mv * glm::dvec4(l.position);
  if (pos.w == 0.0) {
    const double len = glm::length(glm::dvec3(pos));
    e.direction = len > 0.0 ? glm::dvec3(pos) / len : glm::dvec3(0.0);
  } else {
    e.position = glm::dvec3(pos) / pos.w;
  }
  const glm::dvec3 sd = glm::dmat3(mv) * glm::dvec3(l.spot_direction);
  const double sl = glm::length(sd);
  e.spot_direction = sl > 0.0 ? sd / sl : glm::dvec3(0.0);
  e.spot_cos_cutoff = spot_cos_cutoff(l.spot_cutoff);
  if (pos.w == 0.0 && l.spot_cutoff != 180.0f)
    e.constant_spot = spot_factor(glm::dot(-e.direction, e.spot_direction), e.spot_cos_cutoff, double(l.spot_exponent));
  return e;
}

// An exponent that is an integer in [1, 128] (PowInt in
// shade/lighting_simd.cpp), else 0.
unsigned small_int_exponent(float e) { return e >= 1.0f && e <= 128.0f && e == std::floor(e) ? unsigned(e) : 0u; }

// --- the plan (shade/lighting_plan.h), in stages ---------------------------

template <typename T>
void plan_arrays(detail::Plan<T>& p, const VertexArrays& in, std::size_t nlights, float* out, float* out2) {
  p.count = in.count;
  p.positions = in.positions;
  p.normals = in.normals;
  p.visibility = in.light_visibility;
  p.ao = in.ambient_occlusion;
  p.vis_stride = nlights;
  p.out = out;
  p.out_secondary = out2;
}

// The matrices (recomputed in double from the scene for T = double),
// GL_NORMALIZE, the viewer and the side rule.
template <typename T>
void plan_geometry(detail::Plan<T>& p, const PreparedLighting& lighting, const ShadeOptions& opt) {
  const Scene& sc = *lighting.scene;
  p.transform = !lighting.modelview_identity;
  const glm::mat4& mvf = lighting.modelview;
  p.projective = mvf[0][3] != 0.0f || mvf[1][3] != 0.0f || mvf[2][3] != 0.0f || mvf[3][3] != 1.0f;
  if constexpr (sizeof(T) == 8) {
    const glm::dmat4 mv(sc.modelview);
    const glm::dmat3 nm = glm::transpose(glm::inverse(glm::dmat3(mv)));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) p.mv[4 * c + r] = T(mv[c][r]);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) p.nm[3 * c + r] = T(nm[c][r]);
  } else {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) p.mv[4 * c + r] = T(mvf[c][r]);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) p.nm[3 * c + r] = T(lighting.normal_matrix[c][r]);
  }
  p.normalize = sc.normalize;
  p.local_viewer = sc.light_model.local_viewer;
  p.side = opt.side == Side::back                              ? detail::SideMode::back
           : (opt.side == Side::facing && sc.light_model.two_side) ? detail::SideMode::facing
                                                                   : detail::SideMode::front;
}

// The material a side shows when no colour array varies it per vertex:
// GL_COLOR_MATERIAL then tracks the current colour, (1, 1, 1, 1).
Material shown_material(Material m, ColorMaterial cm, bool per_vertex_colors) {
  if (cm != ColorMaterial::none && !per_vertex_colors) apply_color_material(m, cm, glm::vec4(1.0f));
  return m;
}

template <typename T>
detail::SidePlan<T> side_plan(const Material& m) {
  detail::SidePlan<T> s;
  for (int c = 0; c < 3; ++c) {
    s.emission[c] = T(m.emission[c]);
    s.ambient[c] = T(m.ambient[c]);
    s.specular[c] = T(m.specular[c]);
  }
  for (int c = 0; c < 4; ++c) s.diffuse[c] = T(m.diffuse[c]);
  s.shininess = T(m.shininess);
  return s;
}

template <typename T>
bool same_side(const detail::SidePlan<T>& a, const detail::SidePlan<T>& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Which material terms can be non-zero on some vertex: on a side that is
// shown, or per vertex through colour material.
struct MaterialTerms {
  bool ambient = false, diffuse = false, specular = false;
};

// The two sides' materials (a side that is never shown copies the other),
// colour material, the light model's colour control and ambient, clamping.
template <typename T>
MaterialTerms plan_materials(detail::Plan<T>& p, const Scene& sc, const Material& front, const Material& back,
                             const VertexArrays& in, const ShadeOptions& opt, const float* out2) {
  const bool colors = sc.color_material != ColorMaterial::none && in.colors != nullptr;
  p.colors = colors ? in.colors : nullptr;
  p.color_material = colors ? sc.color_material : ColorMaterial::none;
  Material shown[2] = {shown_material(front, sc.color_material, colors),
                       shown_material(back, sc.color_material, colors)};
  if (p.side == detail::SideMode::front) shown[1] = shown[0];
  if (p.side == detail::SideMode::back) shown[0] = shown[1];
  p.mat[0] = side_plan<T>(shown[0]);
  p.mat[1] = side_plan<T>(shown[1]);
  p.two_materials = p.side == detail::SideMode::facing && !same_side(p.mat[0], p.mat[1]);
  p.separate = sc.light_model.color_control == ColorControl::separate_specular_color;
  p.split = p.separate && out2 != nullptr;
  p.clamp = opt.clamp;
  p.ao_full = opt.ao_mode == AoMode::full;
  p.shininess_zero = p.mat[0].shininess == T(0) && p.mat[1].shininess == T(0);
  if (p.mat[0].shininess == p.mat[1].shininess) p.shininess_int = small_int_exponent(float(p.mat[0].shininess));
  for (int c = 0; c < 3; ++c) p.global_ambient[c] = T(sc.light_model.ambient[c]);

  const ColorMaterial cm = p.color_material;
  MaterialTerms t;
  t.diffuse = rgb_nonzero(shown[0].diffuse) || rgb_nonzero(shown[1].diffuse) || cm == ColorMaterial::diffuse ||
              cm == ColorMaterial::ambient_and_diffuse;
  t.specular = rgb_nonzero(shown[0].specular) || rgb_nonzero(shown[1].specular) || cm == ColorMaterial::specular;
  t.ambient = rgb_nonzero(shown[0].ambient) || rgb_nonzero(shown[1].ambient) || cm == ColorMaterial::ambient ||
              cm == ColorMaterial::ambient_and_diffuse;
  return t;
}

// Stores eye-space light vectors (float or double) in the plan's T.
template <typename T, typename Vec, typename Real>
void store_light_vectors(detail::LightPlan<T>& lp, const Vec& position, const Vec& direction,
                         const Vec& spot_direction, Real spot_cos_cutoff) {
  for (int c = 0; c < 3; ++c) {
    lp.pos[c] = T(position[c]);
    lp.vp[c] = T(direction[c]);
    lp.spot_dir[c] = T(spot_direction[c]);
  }
  lp.spot_cos_cutoff = T(spot_cos_cutoff);
}

// Light i's eye-space vectors in T: rounded from the PreparedLighting for
// float, recomputed from the scene for double; for a directional light also
// the infinite viewer's half vector, unit(VP + (0, 0, 1)). Returns the
// light's constant spot factor (a directional spotlight's; 1 for every other
// light).
template <typename T>
double plan_light_vectors(detail::LightPlan<T>& lp, const Scene& sc, std::size_t i, const EyeLight& e) {
  const bool directional_spot = e.directional && e.spot;
  if constexpr (sizeof(T) == 8) {
    const EyeLightD ed = eye_light_double(sc, sc.lights[i]);
    store_light_vectors(lp, ed.position, ed.direction, ed.spot_direction, ed.spot_cos_cutoff);
    if (e.directional) {
      glm::dvec3 h = ed.direction + glm::dvec3(0, 0, 1);
      const double hl = glm::length(h);
      h = hl > 0.0 ? h / hl : glm::dvec3(0.0);
      for (int c = 0; c < 3; ++c) lp.h[c] = T(h[c]);
    }
    return directional_spot ? ed.constant_spot : 1.0;
  } else {
    store_light_vectors(lp, glm::vec3(e.position), e.direction, e.spot_direction, e.spot_cos_cutoff);
    if (e.directional) {
      const glm::vec3 h = safe_normalize(e.direction + glm::vec3(0, 0, 1));
      for (int c = 0; c < 3; ++c) lp.h[c] = T(h[c]);
    }
    return directional_spot ? double(e.constant_spot) : 1.0;
  }
}

// The plan of light i. False when it contributes nothing: a directional
// spotlight pointing away, or no term that the materials can show.
template <typename T>
bool plan_light(detail::LightPlan<T>& lp, const Scene& sc, std::size_t i, const EyeLight& e,
                const MaterialTerms& mat) {
  lp.index = std::uint32_t(i);
  lp.directional = e.directional;
  lp.attenuated = e.attenuated;
  lp.spot = e.spot && !e.directional;
  lp.spot_pow = lp.spot && e.spot_exponent != 0.0f;
  const double constant_spot = plan_light_vectors(lp, sc, i, e);
  if (constant_spot == 0.0) return false;
  lp.spot_exponent = T(e.spot_exponent);
  lp.spot_int = lp.spot_pow ? small_int_exponent(e.spot_exponent) : 0u;
  lp.k0 = T(e.k0);
  lp.k1 = T(e.k1);
  lp.k2 = T(e.k2);
  for (int c = 0; c < 3; ++c) {
    lp.amb[c] = T(double(e.ambient[c]) * constant_spot);
    lp.dif[c] = T(double(e.diffuse[c]) * constant_spot);
    lp.spe[c] = T(double(e.specular[c]) * constant_spot);
  }
  lp.has_amb = mat.ambient && rgb_nonzero(e.ambient);
  lp.has_dif = mat.diffuse && rgb_nonzero(e.diffuse);
  lp.has_spec = mat.specular && rgb_nonzero(e.specular);
  return lp.has_amb || lp.has_dif || lp.has_spec;
}

// A light with only an ambient term and a constant att * spot adds the same
// colour to every vertex, so it becomes part of the global ambient.
// (Visibility does not scale the ambient term, so this holds with it.)
template <typename T>
bool constant_ambient_only(const detail::LightPlan<T>& lp) {
  return !lp.has_dif && !lp.has_spec && (lp.directional || (!lp.attenuated && !lp.spot));
}

template <typename T>
void build_plan(detail::Plan<T>& p, const PreparedLighting& lighting, const Material& front, const Material& back,
                const VertexArrays& in, const ShadeOptions& opt, float* out, float* out2) {
  const Scene& sc = *lighting.scene;
  plan_arrays(p, in, lighting.lights.size(), out, out2);
  plan_geometry(p, lighting, opt);
  const MaterialTerms terms = plan_materials(p, sc, front, back, in, opt, out2);
  for (std::size_t i = 0; i < lighting.lights.size(); ++i) {
    detail::LightPlan<T> lp;
    if (!plan_light(lp, sc, i, lighting.lights[i], terms)) continue;
    if (constant_ambient_only(lp)) {
      for (int c = 0; c < 3; ++c) p.global_ambient[c] += lp.amb[c];
      continue;
    }
    p.lights.push_back(lp);
  }
  p.needs_normals = !p.lights.empty() || p.two_materials;
}

template <typename T>
using SimdFn = void (*)(const detail::Plan<T>&, std::size_t, std::size_t, std::vector<std::size_t>&);

template <typename T>
void run_plan(const detail::Plan<T>& p, SimdFn<T> fn, const ScalarShader& scalar) {
  const std::size_t n = p.count;
  if (n == 0) return;
  // Only emission and ambient (and constant lights folded into it), the same
  // on every vertex: one colour, written n times.
  const bool constant = p.lights.empty() && !p.colors && !p.ao && !p.two_materials;
  if (constant) {
    detail::Plan<T> one = p;
    one.count = 1;
    alignas(16) float c[4], c2[4];
    one.out = c;
    one.out_secondary = p.out_secondary ? c2 : nullptr;
    std::vector<std::size_t> fb;
    {
      FlushDenormals ftz;
      fn(one, 0, 1, fb);
    }
    const std::size_t grain = 1 << 16;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& r) {
      float* o = p.out + 4 * r.begin();
      for (std::size_t i = r.begin(); i != r.end(); ++i, o += 4) std::memcpy(o, c, sizeof c);
      if (p.out_secondary) {
        float* o2 = p.out_secondary + 4 * r.begin();
        for (std::size_t i = r.begin(); i != r.end(); ++i, o2 += 4) std::memcpy(o2, c2, sizeof c2);
      }
    });
    return;
  }
  auto body = [&](std::size_t b, std::size_t e) {
    FlushDenormals ftz;
    std::vector<std::size_t> fb;
    fn(p, b, e, fb);
    for (std::size_t i : fb) scalar(i);
  };
  const std::size_t grain = 2048;
  if (n <= grain) {
    body(0, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace

const char* kernel_variant_name(KernelVariant v) {
  switch (v) {
    case KernelVariant::exact_float: return "exact";
    case KernelVariant::double_precision: return "double";
    case KernelVariant::fast_float: return "fast";
    case KernelVariant::scalar_float: return "scalar";
  }
  return "exact";
}

bool parse_kernel_variant(const std::string& name, KernelVariant& out) {
  for (KernelVariant v : {KernelVariant::exact_float, KernelVariant::double_precision, KernelVariant::fast_float,
                          KernelVariant::scalar_float}) {
    if (name == kernel_variant_name(v)) {
      out = v;
      return true;
    }
  }
  return false;
}

const char* lighting_simd_target() { return detail::simd_target_name(); }
std::vector<std::string> lighting_simd_targets() { return detail::simd_targets(); }
bool set_lighting_simd_target(const std::string& name) { return detail::set_simd_target(name); }

void shade_vertices(const PreparedLighting& lighting, const Material& front, const Material& back,
                    const VertexArrays& in, const ShadeOptions& opt, float* out_rgba, float* out_secondary) {
  const ScalarShader scalar(lighting, front, back, in, opt, out_rgba, out_secondary);
  switch (opt.variant) {
    case KernelVariant::scalar_float:
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.count, 1024),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          FlushDenormals ftz;
                          for (std::size_t i = r.begin(); i != r.end(); ++i) scalar(i);
                        });
      return;
    case KernelVariant::double_precision: {
      detail::Plan<double> p;
      build_plan(p, lighting, front, back, in, opt, out_rgba, out_secondary);
      run_plan<double>(p, &detail::simd_shade_double, scalar);
      return;
    }
    case KernelVariant::fast_float:
    case KernelVariant::exact_float: {
      detail::Plan<float> p;
      build_plan(p, lighting, front, back, in, opt, out_rgba, out_secondary);
      run_plan<float>(p, opt.variant == KernelVariant::fast_float ? &detail::simd_shade_fast : &detail::simd_shade_exact,
                      scalar);
      return;
    }
  }
}

}  // namespace litbake

// The production lighting kernel: OpenGL 2.1 section 2.14.1, equation 2.1,
// in single precision on vertex arrays.
//
//   c = e_cm + a_cm * a_cs
//     + sum_i att_i * spot_i * (a_cm * a_cli + (n (.) VP_i) d_cm * d_cli
//                               + f_i (n (.) h_i)^s_rm * s_cm * s_cli)
//
// Everything that depends on the scene alone is decided in prepare_lighting():
// eye-space light vectors, whether a light is directional, spotted or
// attenuated, whether any specular term can be non-zero. The per-vertex loop
// then only does the work those flags ask for.
//
// Spotlights follow OpenGL, not the seed lab sheet's pseudo-code (which used
// an unnormalized P - L, swapped the inside/outside branches and dropped the
// spot exponent): spot = 0 outside the cone (s < cos cutoff), else
// max(s, 0)^spot_exponent, with s = unit(V - P_light) . unit(spot_direction).
#include <litbake/lighting.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace litbake {
namespace {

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

// Material terms for one side, with colour material applied per vertex.
struct SideMaterial {
  glm::vec4 emission_plus_global;  // e_cm + a_cm * a_cs (when no colour material touches them)
  Material m;
};

inline float sanitize(float c, bool clamp) {
  if (c != c) return 0.0f;  // NaN
  if (clamp) return c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;
  const float mx = std::numeric_limits<float>::max();
  return c > mx ? mx : (c < -mx ? -mx : c);
}

struct Kernel {
  const PreparedLighting& L;
  const ShadeOptions& opt;
  Material front, back;
  bool two_side, local_viewer, separate, any_spec_front, any_spec_back;
  ColorMaterial cm;

  void vertex(const glm::vec3& V, glm::vec3 n, const float* color, const float* visibility, float ao,
              bool back_side, glm::vec4& primary, glm::vec4& secondary) const {
    Material m = back_side ? back : front;
    if (back_side) n = -n;
    if (cm != ColorMaterial::none) {
      const glm::vec4 c = color ? glm::vec4(color[0], color[1], color[2], color[3]) : glm::vec4(1.0f);
      switch (cm) {
        case ColorMaterial::emission: m.emission = c; break;
        case ColorMaterial::ambient: m.ambient = c; break;
        case ColorMaterial::diffuse: m.diffuse = c; break;
        case ColorMaterial::specular: m.specular = c; break;
        case ColorMaterial::ambient_and_diffuse: m.ambient = c; m.diffuse = c; break;
        case ColorMaterial::none: break;
      }
    }
    const bool mat_spec = m.specular.x != 0.0f || m.specular.y != 0.0f || m.specular.z != 0.0f;
    glm::vec3 c = glm::vec3(m.emission) + ao * glm::vec3(m.ambient) * glm::vec3(L.scene.light_model.ambient);
    glm::vec3 s(0.0f);
    const glm::vec3 eye_dir = local_viewer ? safe_normalize(-V) : glm::vec3(0, 0, 1);

    for (std::size_t li = 0; li < L.lights.size(); ++li) {
      const EyeLight& l = L.lights[li];
      const float vis = visibility ? visibility[li] : 1.0f;
      glm::vec3 VP;
      float factor = 1.0f;  // att * spot
      if (l.directional) {
        VP = l.direction;
        if (l.spot) factor = l.constant_spot;
      } else {
        const glm::vec3 d = glm::vec3(l.position) - V;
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
          factor = denom > 0.0f ? 1.0f / denom : std::numeric_limits<float>::max();
        }
        if (l.spot) {
          const float sd = -glm::dot(VP, l.spot_direction);  // unit(V - P) . unit(s_dl)
          if (sd < l.spot_cos_cutoff) continue;             // outside the cone: no contribution at all
          factor *= l.spot_exponent == 0.0f ? 1.0f : std::pow(std::max(sd, 0.0f), l.spot_exponent);
        }
      }
      if (factor == 0.0f) continue;
      const float ndotvp = glm::dot(n, VP);
      glm::vec3 term = ao * glm::vec3(m.ambient) * glm::vec3(l.ambient);
      if (ndotvp > 0.0f && vis > 0.0f) {
        term += vis * ndotvp * glm::vec3(m.diffuse) * glm::vec3(l.diffuse);
        if (mat_spec && (l.specular.x != 0.0f || l.specular.y != 0.0f || l.specular.z != 0.0f)) {
          const glm::vec3 h = safe_normalize(VP + eye_dir);
          const float ndoth = std::max(glm::dot(n, h), 0.0f);
          // pow(x, 0) is 1 for every x, 0 included (0^0 = 1, lighting-model.md).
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

}  // namespace

Status prepare_lighting(const Scene& scene, PreparedLighting& out) {
  PreparedLighting p;
  p.scene = scene;
  p.modelview = scene.modelview;
  if (singular(scene.modelview))
    return Status::error("modelview: the upper 3x3 is singular or not finite, so normals cannot be transformed");
  p.normal_matrix = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(glm::mat3(scene.modelview)))));
  p.modelview_identity = scene.modelview == glm::mat4(1.0f);

  const auto has_spec = [](const glm::vec4& v) { return v.x != 0.0f || v.y != 0.0f || v.z != 0.0f; };
  const bool spec_material = has_spec(scene.material.specular) || has_spec(scene.back().specular) ||
                             scene.color_material == ColorMaterial::specular;
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const glm::mat4 mv = l.modelview ? *l.modelview : scene.modelview;
    if (l.modelview && !std::isfinite(glm::determinant(glm::dmat4(mv))))
      return Status::error("lights[" + std::to_string(i) + "].modelview: not finite");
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
    e.spot_cos_cutoff = float(std::cos(double(l.spot_cutoff) * 3.14159265358979323846 / 180.0));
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
      e.constant_spot = s < double(e.spot_cos_cutoff) ? 0.0f
                                                      : float(std::pow(std::max(s, 0.0), double(l.spot_exponent)));
    }
    if (spec_material && has_spec(l.specular)) p.any_specular = true;
    p.lights.push_back(e);
  }
  out = std::move(p);
  return Status::success();
}

void shade_vertices(const PreparedLighting& L, const Material& front, const Material& back,
                    const VertexArrays& in, const ShadeOptions& opt, float* out_rgba, float* out_secondary) {
  const Scene& sc = L.scene;
  Kernel k{L, opt, front, back, sc.light_model.two_side, sc.light_model.local_viewer,
           sc.light_model.color_control == ColorControl::separate_specular_color, true, true, sc.color_material};
  const bool identity = L.modelview_identity;
  const glm::mat4& mv = L.modelview;
  const glm::mat3& nm = L.normal_matrix;
  const bool normalize = sc.normalize;

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.count, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      glm::vec3 P(in.positions[3 * i], in.positions[3 * i + 1], in.positions[3 * i + 2]);
      glm::vec3 N(in.normals[3 * i], in.normals[3 * i + 1], in.normals[3 * i + 2]);
      if (!identity) {
        const glm::vec4 pe = mv * glm::vec4(P, 1.0f);
        P = pe.w == 1.0f ? glm::vec3(pe) : glm::vec3(pe) / pe.w;
        N = nm * N;
      }
      if (normalize) N = safe_normalize(N);
      bool back_side = false;
      if (opt.side == Side::back) {
        back_side = true;
      } else if (opt.side == Side::facing && k.two_side) {
        const glm::vec3 view = k.local_viewer ? -P : glm::vec3(0, 0, 1);
        back_side = glm::dot(N, view) < 0.0f;
      }
      glm::vec4 prim, sec;
      k.vertex(P, N, in.colors ? in.colors + 4 * i : nullptr,
               in.light_visibility ? in.light_visibility + i * L.lights.size() : nullptr,
               in.ambient_occlusion ? in.ambient_occlusion[i] : 1.0f, back_side, prim, sec);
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
  });
}

}  // namespace litbake

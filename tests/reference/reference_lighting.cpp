// Double-precision transcription of OpenGL 2.1 section 2.14.1 ("Lighting"),
// equation 2.1 and the definitions that follow it. Each quantity is named as in
// the specification. Deliberately naive: no precomputation, no shortcuts.
#include "reference/reference_lighting.h"

#include <cmath>

namespace litbake::ref {
namespace {

using glm::dmat3;
using glm::dmat4;
using glm::dvec3;
using glm::dvec4;

// The specification's "unit vector from P1 to P2" for homogeneous points
// (section 2.14.1): if only P2 has w = 0 it is the direction of P2; if only
// P1 has w = 0 it is the negated direction of P1.
dvec3 unit_between(const dvec4& p1, const dvec4& p2) {
  dvec3 v;
  if (p2.w == 0.0 && p1.w != 0.0) {
    v = dvec3(p2);
  } else if (p1.w == 0.0 && p2.w != 0.0) {
    v = -dvec3(p1);
  } else {
    v = dvec3(p2) / p2.w - dvec3(p1) / p1.w;
  }
  const double len = glm::length(v);
  return len > 0.0 ? v / len : dvec3(0.0);
}

// The specification's (.) : dot product clamped at zero.
double dotc(const dvec3& a, const dvec3& b) { return std::max(glm::dot(a, b), 0.0); }

dvec4 d4(const glm::vec4& v) { return dvec4(v); }

struct MaterialD {
  dvec4 e, a, d, s;
  double srm;
};

MaterialD material_for(const Scene& scene, bool back, const dvec4* current_color) {
  const Material& m = back ? scene.back() : scene.material;
  MaterialD out{d4(m.emission), d4(m.ambient), d4(m.diffuse), d4(m.specular), double(m.shininess)};
  const dvec4 c = current_color ? *current_color : dvec4(1.0);
  switch (scene.color_material) {
    case ColorMaterial::none: break;
    case ColorMaterial::emission: out.e = c; break;
    case ColorMaterial::ambient: out.a = c; break;
    case ColorMaterial::diffuse: out.d = c; break;
    case ColorMaterial::specular: out.s = c; break;
    case ColorMaterial::ambient_and_diffuse: out.a = c; out.d = c; break;
  }
  return out;
}

dvec3 eye_normal(const Scene& scene, const dvec3& normal) {
  // Normals transform by the inverse transpose of the modelview's upper 3x3
  // (section 2.11.3); GL_NORMALIZE renormalizes the result.
  const dmat3 m = dmat3(dmat4(scene.modelview));
  dvec3 n = glm::transpose(glm::inverse(m)) * normal;
  if (scene.normalize) {
    const double len = glm::length(n);
    n = len > 0.0 ? n / len : dvec3(0.0);
  }
  return n;
}

}  // namespace

bool shows_back(const Scene& scene, const dvec3& position, const dvec3& normal) {
  if (!scene.light_model.two_side) return false;
  const dvec4 v = dmat4(scene.modelview) * dvec4(position, 1.0);
  const dvec3 n = eye_normal(scene, normal);
  const dvec3 view = scene.light_model.local_viewer ? -dvec3(v) / v.w : dvec3(0, 0, 1);
  return glm::dot(n, view) < 0.0;
}

Color light_vertex(const Scene& scene, const dvec3& position, const dvec3& normal,
                   const dvec4* vertex_color, bool back) {
  const dmat4 mv = dmat4(scene.modelview);
  const dvec4 V = mv * dvec4(position, 1.0);
  dvec3 n = eye_normal(scene, normal);
  if (back) n = -n;
  const MaterialD m = material_for(scene, back, vertex_color);
  const dvec4 eye(0, 0, 0, 1);

  // e_cm + a_cm * a_cs
  dvec4 c = m.e + m.a * d4(scene.light_model.ambient);
  dvec4 spec_sum(0.0);
  dvec4 mag = glm::abs(m.e) + glm::abs(m.a * d4(scene.light_model.ambient));

  for (const Light& L : scene.lights) {
    const dmat4 lmv = L.modelview ? dmat4(*L.modelview) : mv;
    const dvec4 Ppli = lmv * d4(L.position);
    // Spot direction: transformed by the upper 3x3 of the modelview (2.14.1).
    const dvec3 sdli = dmat3(lmv) * dvec3(L.spot_direction);

    const dvec3 VPpli = unit_between(V, Ppli);

    // Attenuation: 1 / (k0 + k1 ||VPpli|| + k2 ||VPpli||^2) if Ppli.w != 0, else 1.
    double att = 1.0;
    if (Ppli.w != 0.0) {
      const double d = glm::length(dvec3(Ppli) / Ppli.w - dvec3(V) / V.w);
      att = 1.0 / (double(L.constant_attenuation) + double(L.linear_attenuation) * d +
                   double(L.quadratic_attenuation) * d * d);
    }

    // Spotlight: with s = P_pli V . unit(s_dli),
    // 1 if c_rli = 180; 0 if s < cos(c_rli); else max(s, 0)^s_rli.
    // (Not the seed sheet's pseudo-code, which used an unnormalized V, swapped
    // the branches and dropped the exponent; see docs/lighting-model.md.)
    double spot = 1.0;
    if (L.spot_cutoff != 180.0f) {
      const double sl = glm::length(sdli);
      const dvec3 sd = sl > 0.0 ? sdli / sl : dvec3(0.0);
      const double s = glm::dot(unit_between(Ppli, V), sd);
      const double cos_c = std::cos(double(L.spot_cutoff) * M_PI / 180.0);
      spot = s < cos_c ? 0.0 : std::pow(std::max(s, 0.0), double(L.spot_exponent));
    }

    // Half vector h_i = unit(VP_pli + VP_e), VP_e = unit(V -> eye) with a local
    // viewer, else (0, 0, 1).
    const dvec3 VPe = scene.light_model.local_viewer ? unit_between(V, eye) : dvec3(0, 0, 1);
    dvec3 h = VPpli + VPe;
    const double hl = glm::length(h);
    h = hl > 0.0 ? h / hl : dvec3(0.0);

    const double ndotvp = dotc(n, VPpli);
    const double f = ndotvp != 0.0 ? 1.0 : 0.0;

    const dvec4 ambient = m.a * d4(L.ambient);
    const dvec4 diffuse = ndotvp * m.d * d4(L.diffuse);
    const dvec4 specular = f * std::pow(dotc(n, h), m.srm) * m.s * d4(L.specular);

    mag += std::fabs(att * spot) * (glm::abs(ambient) + glm::abs(diffuse) + glm::abs(specular));
    c += att * spot * (ambient + diffuse);
    if (scene.light_model.color_control == ColorControl::separate_specular_color) {
      spec_sum += att * spot * specular;
    } else {
      c += att * spot * specular;
    }
  }

  // Alpha of the primary colour is the material's diffuse alpha; the
  // secondary colour's alpha is 0 (section 2.14.1, "the A value ... ").
  c.a = m.d.a;
  spec_sum.a = 0.0;
  return Color{c, spec_sum, mag};
}

// Used by the tests to count vertices apart that lie within 1e-4 of a step
// of the equation, where float and double may land on different sides.
bool near_discontinuity(const Scene& s, const glm::dvec3& P, const glm::dvec3& N, bool back) {
  const glm::dmat4 mv(s.modelview);
  const glm::dvec4 V4 = mv * glm::dvec4(P, 1.0);
  const glm::dvec3 V = glm::dvec3(V4) / V4.w;
  glm::dvec3 n = glm::transpose(glm::inverse(glm::dmat3(mv))) * N;
  if (s.normalize) n = glm::normalize(n);
  if (back) n = -n;
  const double eps = 1e-4;
  // Facing decision itself.
  if (s.light_model.two_side) {
    const glm::dvec3 view = s.light_model.local_viewer ? -V : glm::dvec3(0, 0, 1);
    if (std::fabs(glm::dot(glm::normalize(n), glm::normalize(view))) < eps) return true;
  }
  const Material& m = back ? s.back() : s.material;
  for (const Light& l : s.lights) {
    const glm::dmat4 lmv = l.modelview ? glm::dmat4(*l.modelview) : mv;
    const glm::dvec4 Lp = lmv * glm::dvec4(l.position);
    const glm::dvec3 VP = Lp.w == 0 ? glm::normalize(glm::dvec3(Lp)) : glm::normalize(glm::dvec3(Lp) / Lp.w - V);
    if (std::fabs(glm::dot(n, VP)) < eps) return true;
    if (l.spot_cutoff != 180.0f) {
      const glm::dvec3 sd = glm::normalize(glm::dmat3(lmv) * glm::dvec3(l.spot_direction));
      const double sv = glm::dot(-VP, sd);
      if (std::fabs(sv - std::cos(double(l.spot_cutoff) * M_PI / 180.0)) < eps) return true;
    }
    const glm::dvec3 e = s.light_model.local_viewer ? glm::normalize(-V) : glm::dvec3(0, 0, 1);
    const glm::dvec3 h = glm::normalize(VP + e);
    if (m.shininess < 1.0f && std::fabs(glm::dot(n, h)) < 1e-3) return true;
  }
  return false;
}

glm::dvec4 final_color(const Scene& scene, const Color& c, bool clamp) {
  auto cl = [](dvec4 v) { return glm::clamp(v, dvec4(0.0), dvec4(1.0)); };
  if (scene.light_model.color_control == ColorControl::separate_specular_color) {
    return clamp ? cl(cl(c.primary) + cl(c.secondary)) : c.primary + c.secondary;
  }
  return clamp ? cl(c.primary) : c.primary;
}

}  // namespace litbake::ref

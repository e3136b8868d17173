// rays/rays.cpp: ray-traced visibility with Embree 3 (rays.h): shadow rays
// toward the lights and ambient-occlusion rays, from every receiver. The
// Embree device and scene are rays/embree_scene.h's.
//
// Sampling: every receiver uses a Hammersley point set (k + 1/2) / N,
// radical_inverse_2(k) (Hammersley 1960; Pharr, Jakob & Humphreys, PBRT 3rd
// ed., section 7.4.1), toroidally shifted by a per-receiver hash (Cranley &
// Patterson 1976), so the set is stratified in both dimensions and the noise
// of neighbouring vertices is uncorrelated; the adaptive AO draws from
// Sobol's (0, 2)-sequence, Owen-scrambled per receiver, instead
// (rays/sampling.h), so that every dyadic prefix is stratified. Maps from the unit square:
// cosine-weighted hemisphere by Malley's method (PBRT 13.6.3), uniform cone
// (PBRT 13.6.4) for sphere lights (the solid angle they subtend, Shirley,
// Wang & Zimmerman 1996) and for directional lights with an angular size,
// uniform disk and parallelogram by area. Orthonormal frames: Duff et al.
// 2017, "Building an Orthonormal Basis, Revisited".
#include <litbake/rays.h>
#include <litbake/scene.h>

#include "base/weld.h"
#include "rays/embree_scene.h"
#include "base/progress.h"
#include "rays/ray_generation.h"
#include "rays/sampling.h"
#include "base/float_env.h"
#include "base/timing.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cassert>
#include <array>
#include <bit>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <numeric>
#include <optional>
#include <utility>
#include <vector>

namespace litbake {
namespace {

using detail::Clock;
using detail::seconds_since;
constexpr float kInf = std::numeric_limits<float>::infinity();
// Rays per rtcOccluded1M call. Embree sorts an incoherent stream by octant
// and traces up to 64 rays of one octant at a time, so a longer stream (AO:
// several receivers' hemispheres) fills more of those groups.
constexpr unsigned kOcclusionBatch = 2048;
constexpr unsigned kGatherBatch = 256;  // rays per rtcIntersect1M call

// ---------------------------------------------------------------------------
// Sampling

using detail::hash3;
using detail::mix32;
using detail::owen_scramble;
using detail::reverse_bits;
using detail::net_pairs;
using detail::NetPairs;
using detail::Pattern;
using detail::Progressive;

// Duff et al. 2017: b1, b2 with (b1, b2, n) right-handed orthonormal.
void onb(const glm::vec3& n, glm::vec3& b1, glm::vec3& b2) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  b1 = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  b2 = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

// (cos, sin) of 2 pi v.
void cos_sin_2pi(float v, float& c, float& s) { ::sincosf(2.0f * std::numbers::pi_v<float> * v, &s, &c); }

// An orthonormal frame (b1, b2, w).
struct Frame {
  glm::vec3 b1, b2, w;
  explicit Frame(const glm::vec3& unit_w) : w(unit_w) { onb(w, b1, b2); }
  glm::vec3 operator()(float x, float y, float z) const { return b1 * x + b2 * y + w * z; }
};

// Direction in the cone around f.w with 1 - cos(half-angle) = one_minus_cos.
glm::vec3 cone_direction(const Frame& f, float one_minus_cos, float u, float v, float* cos_theta_out = nullptr) {
  const float omc = u * one_minus_cos;  // 1 - cos(theta), exact for tiny cones
  const float cos_t = 1.0f - omc;
  const float sin_t = std::sqrt(std::max(0.0f, omc * (2.0f - omc)));
  float c, s;
  cos_sin_2pi(v, c, s);
  if (cos_theta_out) *cos_theta_out = cos_t;
  return f(sin_t * c, sin_t * s, cos_t);
}

// ---------------------------------------------------------------------------
// Lights in mesh space

struct ShadowLight {
  int index = 0;                 // into the scene's lights
  bool directional = true;
  glm::vec3 pos{0.0f};           // positional: centre
  glm::vec3 dir{0, 0, 1};        // directional: unit, toward the light
  LightShape shape = LightShape::point;
  float radius = 0.0f;           // sphere
  float cone_omc = 0.0f;         // directional with an angle: 1 - cos(angle)
  glm::vec3 a1{0.0f}, a2{0.0f};  // disk: semi-axes; rectangle: full edges
  float end_offset = 0.0f;       // rays stop this short of the light
  int samples = 1;
  // Which vertices the light can reach (the kernel's terms are zero elsewhere).
  bool spot = false;
  glm::vec3 eye_pos{0.0f}, eye_spot{0.0f};
  float spot_cos = -1.0f;
};

glm::dmat4 mesh_from_light(const Scene& s, const Light& l) {
  if (!l.modelview) return glm::dmat4(1.0);
  return glm::inverse(glm::dmat4(s.modelview)) * glm::dmat4(*l.modelview);
}

float max_abs(const glm::vec3& p) { return std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}); }

// Occlusion filter: a hit on a face that touches the ray's vertex (by
// position) is a rounding artefact (rays.h), so it does not occlude.
void ignore_incident_faces(const RTCFilterFunctionNArguments* a) {
  const auto* corner_id = static_cast<const std::uint32_t*>(a->geometryUserPtr);
  for (unsigned i = 0; i < a->N; ++i) {
    if (a->valid[i] != -1) continue;
    const std::uint32_t prim = RTCHitN_primID(a->hit, a->N, i);
    const std::uint32_t id = RTCRayN_id(a->ray, a->N, i);
    const std::uint32_t* corners = corner_id + 3 * std::size_t(prim);
    if (corners[0] == id || corners[1] == id || corners[2] == id) a->valid[i] = 0;
  }
}

// ---------------------------------------------------------------------------
// Everything the passes share, prepared once.

struct Context {
  const RayGeometry& geo;
  const RayReceivers& rec;
  const PreparedLighting& lighting;
  const RayOptions& opt;
  std::vector<std::uint32_t> weld;       // geometry vertex -> position id
  std::vector<std::uint32_t> corner_id;  // 3 per triangle: position ids
  std::vector<glm::vec3> gnormal;        // per position id (a vertex index): unit angle-weighted geometric normal (or 0)
  // Per position id: a ray whose direction d has d . gnormal > clear_above
  // is above the planes of all faces touching the position, so it cannot hit
  // them and needs no filter (2: every ray is filtered).
  std::vector<float> clear_above;
  std::vector<std::uint32_t> order;      // receivers in tracing order
  std::vector<ShadowLight> lights;       // the lights that cast shadows
  std::vector<float>* ao_error = nullptr; // adaptive AO: each receiver's standard error (steps)
  // Adaptive soft shadows: the standard error (steps) of each receiver's
  // visibility of each shadowing light with a size, at r * lights.size() + li
  // (-1 where no adaptive ray was traced).
  std::vector<float>* shadow_error = nullptr;
  const NoiseWeights* weights = nullptr;  // adaptive AO and shadows: the colour per unit fraction
  float diag = 0.0f;
  float ao_distance = 0.0f;
  bool two_side = false;
  bool modelview_identity = true;
  glm::mat4 modelview{1.0f};

  Context(const RayGeometry& g, const RayReceivers& r, const PreparedLighting& l, const RayOptions& o)
      : geo(g), rec(r), lighting(l), opt(o) {}

  glm::vec3 position(std::uint32_t v) const {
    return glm::vec3(geo.positions[3 * std::size_t(v)], geo.positions[3 * std::size_t(v) + 1],
                     geo.positions[3 * std::size_t(v) + 2]);
  }
  // Where receiver r's rays start from (before the offset).
  glm::vec3 receiver_position(std::size_t r) const {
    if (rec.positions) return glm::vec3(rec.positions[3 * r], rec.positions[3 * r + 1], rec.positions[3 * r + 2]);
    return position(rec.source[r]);
  }
  // The shading normal of receiver r.
  glm::vec3 receiver_normal(std::size_t r) const {
    return glm::vec3(rec.normals[3 * r], rec.normals[3 * r + 1], rec.normals[3 * r + 2]);
  }
  // The origin offset: float spacing at the vertex plus the mesh's own precision.
  float offset(const glm::vec3& p) const { return 0x1p-19f * max_abs(p) + 0x1p-21f * diag; }
};

// The position ids: each vertex's id is the smallest vertex index at its
// position (base/weld.h), independent of where the mesh lies, so a moved mesh
// gets the same sample patterns. corner_id holds them per triangle corner.
void weld_positions(Context& c) {
  c.weld = detail::weld_to_first(c.geo.positions, c.geo.vertex_count);
  const std::size_t nt = c.geo.triangle_count;
  c.corner_id.resize(3 * nt);
  for (std::size_t i = 0; i < 3 * nt; ++i) c.corner_id[i] = c.weld[c.geo.triangles[i]];
}

// Angle-weighted geometric normals (Thurmer & Wuthrich 1998) per position
// id, over every face touching the position: unit, or 0 where no face with an
// area does.
void geometric_normals(Context& c) {
  const std::size_t nv = c.geo.vertex_count, nt = c.geo.triangle_count;
  std::vector<glm::dvec3> acc(nv, glm::dvec3(0.0));
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = c.geo.triangles + 3 * t;
    const glm::dvec3 p[3] = {glm::dvec3(c.position(tri[0])), glm::dvec3(c.position(tri[1])),
                             glm::dvec3(c.position(tri[2]))};
    const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
      // The angle by acos of the normalized dot product. corner_angle
      // (normals/normals_internal.h, atan2) is more accurate near 0 and pi,
      // but differs from it in the last bits of some of these normals (270 of
      // the conference room's 189,033 positions), and these normals place
      // every ray origin: with it, 3 of the 194,399 vertices of the
      // conference room baked with --shadows --ao 16 change colour.
      const double l1 = glm::length(e1), l2 = glm::length(e2);
      if (!(l1 > 0.0 && l2 > 0.0)) continue;
      const double angle = std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0, 1.0));
      acc[c.corner_id[3 * t + k]] += n * (angle / len);
    }
  }
  c.gnormal.resize(acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const double l = glm::length(acc[i]);
    c.gnormal[i] = l > 1e-12 ? glm::vec3(acc[i] / l) : glm::vec3(0.0f);
  }
}

// clear_above per position id. The faces' planes lean at most
// acos(min_f g . n_f) from the plane normal to g: a direction higher than
// that (d . g > sqrt(1 - m^2)) clears them all.
void filter_thresholds(Context& c) {
  const std::size_t nv = c.geo.vertex_count, nt = c.geo.triangle_count;
  std::vector<double> lowest(nv, 1.0);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = c.geo.triangles + 3 * t;
    const glm::dvec3 n = glm::cross(glm::dvec3(c.position(tri[1])) - glm::dvec3(c.position(tri[0])),
                                    glm::dvec3(c.position(tri[2])) - glm::dvec3(c.position(tri[0])));
    const double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t id = c.corner_id[3 * t + k];
      lowest[id] = std::min(lowest[id], glm::dot(glm::dvec3(c.gnormal[id]), n / len));
    }
  }
  c.clear_above.resize(nv);
  for (std::size_t i = 0; i < nv; ++i)
    c.clear_above[i] = lowest[i] > 0.0 ? float(std::sqrt(1.0 - lowest[i] * lowest[i])) + 1e-3f : 2.0f;
}

// Morton order of the receivers' positions (ties by index, so deterministic).
void order_receivers(Context& c, const glm::vec3& lo, const glm::vec3& hi) {
  const std::size_t n = c.rec.count;
  c.order.resize(n);
  std::iota(c.order.begin(), c.order.end(), 0u);
  if (!c.opt.coherent_order || n < 2) return;
  const glm::vec3 ext = glm::max(hi - lo, glm::vec3(1e-30f));
  auto spread = [](std::uint64_t x) {  // 21 bits -> every third bit of 63
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    const glm::vec3 q = glm::clamp((c.receiver_position(i) - lo) / ext, 0.0f, 1.0f) * 2097151.0f;
    keys[i] = {spread(std::uint64_t(q.x)) | spread(std::uint64_t(q.y)) << 1 | spread(std::uint64_t(q.z)) << 2,
               std::uint32_t(i)};
  });
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < n; ++i) c.order[i] = keys[i].second;
}

// Light i in mesh space, or nothing when it casts no shadow the kernel could
// show (it casts none, its diffuse and specular are black, its spot factor is
// 0 everywhere, or it is a directional light with direction (0, 0, 0)).
std::optional<ShadowLight> shadow_light(const Context& c, std::size_t i) {
  const Scene& s = *c.lighting.scene;
  const Light& l = s.lights[i];
  const EyeLight& e = c.lighting.lights[i];
  if (!l.cast_shadows) return std::nullopt;
  if (!rgb_nonzero(l.diffuse) && !rgb_nonzero(l.specular)) return std::nullopt;  // nothing to shadow
  if (e.directional_spot_constant && e.constant_spot == 0.0f) return std::nullopt;  // never reaches a vertex
  ShadowLight light;
  light.index = int(i);
  const glm::dmat4 to_mesh = mesh_from_light(s, l);
  const glm::dvec4 pos = to_mesh * glm::dvec4(l.position);
  const glm::dmat3 linear(to_mesh);
  light.directional = pos.w == 0.0;
  light.shape = l.area.shape;
  if (light.directional) {
    const glm::dvec3 d(pos);
    if (!(glm::length(d) > 0.0)) return std::nullopt;  // direction (0, 0, 0): the kernel's VP is 0, no light
    light.dir = glm::vec3(glm::normalize(d));
    if (light.shape != LightShape::point) {
      const double a = double(l.area.angle) * std::numbers::pi / 180.0;
      light.cone_omc = float(2.0 * std::sin(a / 2) * std::sin(a / 2));  // 1 - cos(a)
    }
  } else {
    light.pos = glm::vec3(glm::dvec3(pos) / pos.w);
    light.end_offset = c.offset(light.pos);
    if (light.shape == LightShape::sphere) {
      light.radius = float(l.area.radius * std::cbrt(std::fabs(glm::determinant(linear))));
    } else if (light.shape == LightShape::disk) {
      glm::vec3 t1, t2;
      onb(glm::normalize(l.area.normal), t1, t2);
      light.a1 = glm::vec3(linear * glm::dvec3(t1 * l.area.radius));
      light.a2 = glm::vec3(linear * glm::dvec3(t2 * l.area.radius));
    } else if (light.shape == LightShape::rectangle) {
      light.a1 = glm::vec3(linear * glm::dvec3(l.area.u));
      light.a2 = glm::vec3(linear * glm::dvec3(l.area.v));
    }
    if (e.spot) {
      light.spot = true;
      light.eye_pos = glm::vec3(e.position);
      light.eye_spot = e.spot_direction;
      light.spot_cos = e.spot_cos_cutoff;
    }
  }
  light.samples = shadow_samples_for(l, c.opt);
  return light;
}

void prepare_lights(Context& c) {
  if (!c.opt.shadows) return;
  for (std::size_t i = 0; i < c.lighting.scene->lights.size() && i < c.lighting.lights.size(); ++i)
    if (std::optional<ShadowLight> light = shadow_light(c, i)) c.lights.push_back(*light);
}

// Direction from p toward the light's centre (not normalised for positional lights).
glm::vec3 toward(const ShadowLight& light, const glm::vec3& p) { return light.directional ? light.dir : light.pos - p; }

// False where the light contributes nothing at the receiver (its rays are skipped).
bool light_applies(const Context& c, const ShadowLight& light, const glm::vec3& p, const glm::vec3& n) {
  const float d = glm::dot(n, toward(light, p));  // sign of n . VP, the same in eye space
  if (c.two_side ? d == 0.0f : !(d > 0.0f)) return false;
  if (light.spot) {
    const glm::vec3 pe = c.modelview_identity ? p : glm::vec3(c.modelview * glm::vec4(p, 1.0f));
    const glm::vec3 vp = light.eye_pos - pe;
    const float len = glm::length(vp);
    if (len > 0.0f && glm::dot(-vp / len, light.eye_spot) < light.spot_cos) return false;
  }
  return true;
}

void init_ray(RTCRay& ray, const glm::vec3& o, const glm::vec3& d, float tfar, std::uint32_t id) {
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.tnear = 0.0f;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.time = 0.0f;
  ray.tfar = tfar;
  ray.mask = 0xffffffffu;
  ray.id = id;
  ray.flags = 0;
}

// What the samples of one light at one receiver share.
struct LightAtReceiver {
  glm::vec3 o;                 // ray origin
  Frame frame;                 // cone frame (directional with an angle, sphere)
  float centre_dist = 0.0f;    // sphere: distance to the centre
  float omc = 0.0f;            // sphere: 1 - cos of the half-angle it subtends
  bool inside = false;         // sphere: the receiver is inside the light
  LightAtReceiver(const ShadowLight& light, const glm::vec3& origin)
      : o(origin), frame(light.directional ? light.dir : glm::vec3(0, 0, 1)) {
    if (!light.directional && light.shape == LightShape::sphere) {
      const glm::vec3 w = light.pos - o;
      centre_dist = glm::length(w);
      inside = !(centre_dist > light.radius);
      if (inside) return;
      frame = Frame(w / centre_dist);
      const float s = light.radius / centre_dist;
      omc = s * s / (1.0f + std::sqrt(std::max(0.0f, 1.0f - s * s)));
    }
  }
};

// The shadow ray of sample (u, v) of `light` from the receiver `at` describes.
// False: no ray is needed, the sample reaches the light (the receiver is
// inside a sphere light, or the sample point is closer than the offsets).
bool shadow_ray(const ShadowLight& light, const LightAtReceiver& at, float u, float v, std::uint32_t id, RTCRay& ray) {
  const glm::vec3& o = at.o;
  if (light.directional) {
    const glm::vec3 d = light.shape == LightShape::point ? light.dir : cone_direction(at.frame, light.cone_omc, u, v);
    init_ray(ray, o, d, kInf, id);
    return true;
  }
  glm::vec3 target = light.pos;
  if (light.shape == LightShape::sphere) {
    if (at.inside) return false;
    const float D = at.centre_dist;
    float cos_t;
    const glm::vec3 d = cone_direction(at.frame, at.omc, u, v, &cos_t);
    // Distance to the near side of the sphere along d.
    const float sin2 = std::max(0.0f, 1.0f - cos_t * cos_t);
    const float t = D * cos_t - std::sqrt(std::max(0.0f, light.radius * light.radius - D * D * sin2));
    const float tfar = t - light.end_offset;
    if (!(tfar > 0.0f)) return false;
    init_ray(ray, o, d, tfar, id);
    return true;
  }
  if (light.shape == LightShape::disk) {
    const float r = std::sqrt(u);
    float cs, sn;
    cos_sin_2pi(v, cs, sn);
    target = light.pos + light.a1 * (r * cs) + light.a2 * (r * sn);
  } else if (light.shape == LightShape::rectangle) {
    target = light.pos + light.a1 * (u - 0.5f) + light.a2 * (v - 0.5f);
  }
  const glm::vec3 w = target - o;
  const float dist = glm::length(w);
  const float tfar = dist - light.end_offset;
  if (!(tfar > 0.0f)) return false;
  init_ray(ray, o, w / dist, tfar, id);
  return true;
}

// ---------------------------------------------------------------------------
// Tracing

// Whether a ray from position id `id` whose direction d makes g . d =
// g_dot_d with the position's geometric normal g could meet a face touching
// the position.
bool needs_filter(const Context& c, std::uint32_t id, float g_dot_d) {
  if (id >= c.gnormal.size()) return false;  // a receiver inside a face (RayReceivers::positions)
  return !(std::fabs(g_dot_d) > c.clear_above[id]);
}
bool needs_filter(const Context& c, std::uint32_t id, const glm::vec3& d) {
  return id < c.gnormal.size() && needs_filter(c, id, glm::dot(c.gnormal[id], d));
}

// Per-receiver counters of one chunk of receivers: the samples taken and the
// samples that reach the light (or leave the AO radius), at slot
// (receiver in chunk) * per + (light index, or 0 for AO).
// With `outcomes` (the adaptive passes), which of each slot's first
// kOutcomeRays rays were open, a bit each, for their paired-strata error
// (visibility_standard_error); a ray's tag (tag()) then carries its slot and
// its index in the slot's sequence.
struct Counters {
  static constexpr unsigned kRayBits = 13;
  static constexpr std::uint32_t kOutcomeRays = 4096, kWords = kOutcomeRays / 64;
  std::vector<std::uint32_t> visible, total;
  std::vector<std::uint64_t> open;  // kWords per slot, with outcomes
  bool outcomes = false;
  explicit Counters(std::size_t slots, bool with_outcomes = false)
      : visible(slots), total(slots), open(with_outcomes ? slots * kWords : 0), outcomes(with_outcomes) {
    assert(!with_outcomes || slots <= (std::size_t(1) << (32 - kRayBits)));  // a tag holds its slot
  }
  void clear() {
    if (outcomes)  // only the words a slot's rays reached: most slots take a few rounds of the 4,096
      for (std::size_t slot = 0; slot < total.size(); ++slot)
        std::fill_n(&open[slot * kWords], (std::min(total[slot], kOutcomeRays) + 63) / 64, std::uint64_t(0));
    std::fill(visible.begin(), visible.end(), 0u);
    std::fill(total.begin(), total.end(), 0u);
  }
  // The tag of ray k of `slot`.
  std::uint32_t tag(std::size_t slot, std::uint32_t k) const {
    return outcomes ? std::uint32_t(slot << kRayBits) | std::min(k, kOutcomeRays) : std::uint32_t(slot);
  }
  // The ray tagged `tag` is open.
  void count_open(std::uint32_t tag) {
    if (!outcomes) {
      ++visible[tag];
      return;
    }
    const std::size_t slot = tag >> kRayBits;
    const std::uint32_t k = tag & ((1u << kRayBits) - 1);
    ++visible[slot];
    if (k < kOutcomeRays) open[slot * kWords + k / 64] |= std::uint64_t(1) << (k % 64);
  }
  bool was_open(std::size_t slot, std::uint32_t k) const { return (open[slot * kWords + k / 64] >> (k % 64)) & 1u; }
};

// Rays in two batches of Capacity, traced when full or flushed: [0] the
// rays that cannot meet the faces around their receiver, [1] those that
// need a filter. Each ray carries a tag (what its result goes to); Derived's
// trace_batch(f, rays, tags, n) traces batch f and uses the results.
template <class RayT, class Tag, class Derived, unsigned Capacity>
class SplitBatches {
 public:
  explicit SplitBatches(const Context& c) : c_(c) {
    for (Batch& b : batches_) {
      b.rays.resize(Capacity);
      b.tag.resize(Capacity);
    }
  }

  // The ray the next commit adds, to be filled in place (a ray built
  // elsewhere and copied in would be read back from stores still in flight).
  RayT& next() {
    Batch& b = batches_[0];
    return b.rays[b.n];
  }
  // Adds the ray next() gave to batch 0, or to batch 1 where it needs the
  // filter, and traces the batch when it is full.
  void commit(bool filtered, Tag tag) {
    Batch& b = batches_[0];
    if (filtered) {
      Batch& f = batches_[1];
      f.rays[f.n] = b.rays[b.n];
      add(1, tag);
    } else {
      add(0, tag);
    }
  }
  // The same for the ray next() gave, from position id `id`: needs_filter
  // picks the batch.
  void commit_from(std::uint32_t id, Tag tag) {
    const RTCRay& r = geometry_of(next());
    commit(needs_filter(c_, id, glm::vec3(r.dir_x, r.dir_y, r.dir_z)), tag);
  }
  // A copy of `ray` committed as commit_from does.
  void push(const RayT& ray, Tag tag, std::uint32_t id) {
    next() = ray;
    commit_from(id, tag);
  }
  void flush() {
    flush_one(0);
    flush_one(1);
  }
  std::uint64_t traced() const { return traced_; }

 protected:
  const Context& c_;

 private:
  struct Batch {
    std::vector<RayT> rays;
    std::vector<Tag> tag;
    unsigned n = 0;
  };

  static const RTCRay& geometry_of(const RTCRay& r) { return r; }
  static const RTCRay& geometry_of(const RTCRayHit& r) { return r.ray; }

  void add(int f, Tag tag) {
    Batch& b = batches_[f];
    b.tag[b.n] = tag;
    if (++b.n == Capacity) flush_one(f);
  }

  void flush_one(int f) {
    Batch& b = batches_[f];
    if (b.n == 0) return;
    static_cast<Derived*>(this)->trace_batch(f, b.rays.data(), b.tag.data(), b.n);
    traced_ += b.n;
    b.n = 0;
  }

  Batch batches_[2];
  std::uint64_t traced_ = 0;
};

// Occlusion rays tagged with their counter slot: `trace(rays, n, filtered)`
// marks occluded rays with tfar = -inf; the rays that are not add one to
// their slot's visible count.
template <class Trace>
class Batches : public SplitBatches<RTCRay, std::uint32_t, Batches<Trace>, kOcclusionBatch> {
 public:
  Batches(const Context& c, Trace& trace, Counters& counters)
      : SplitBatches<RTCRay, std::uint32_t, Batches<Trace>, kOcclusionBatch>(c), trace_(trace), counters_(counters) {}

  void trace_batch(int f, RTCRay* rays, const std::uint32_t* slot, unsigned n) {
    trace_(rays, n, f == 1);
    for (unsigned i = 0; i < n; ++i)
      if (rays[i].tfar != -kInf) counters_.count_open(slot[i]);
  }

 private:
  Trace& trace_;
  Counters& counters_;
};

// One receiver as its rays see it.
struct Receiver {
  std::uint32_t id;    // its position id
  std::uint32_t seed;  // what its patterns are seeded with (receiver_at)
  glm::vec3 p;       // position
  glm::vec3 n;       // shading normal (not unit)
  glm::vec3 g;       // geometric normal of its position (unit, or 0)
  float delta;       // origin offset along g
};

// The seed of a receiver inside a face: a hash of its position's bits, so a
// point's rays depend on the point alone, not on which block or index it is
// lit with (refinement reuses a triangle's samples' truth from one pass to
// the next: surface/truth_cache.h).
std::uint32_t point_seed(const glm::vec3& p) {
  return hash3(std::bit_cast<std::uint32_t>(p.x), std::bit_cast<std::uint32_t>(p.y), std::bit_cast<std::uint32_t>(p.z));
}

// Receiver r. A vertex's position id seeds its patterns (a moved mesh gets
// the same ones).
Receiver receiver_at(const Context& c, std::uint32_t r) {
  if (c.rec.positions) {
    // A point inside a face: the face's unit normal places the origin, its
    // position seeds the patterns, and its id (past every position id)
    // filters nothing.
    const std::uint32_t* tri = c.geo.triangles + 3 * std::size_t(c.rec.faces[r]);
    const glm::dvec3 p0(c.position(tri[0]));
    const glm::dvec3 n = glm::cross(glm::dvec3(c.position(tri[1])) - p0, glm::dvec3(c.position(tri[2])) - p0);
    const double len = glm::length(n);
    const glm::vec3 g = len > 0.0 && std::isfinite(len) ? glm::vec3(n / len) : glm::vec3(0.0f);
    const glm::vec3 p = c.receiver_position(r);
    return Receiver{std::uint32_t(c.geo.vertex_count + r), point_seed(p), p, c.receiver_normal(r), g, c.offset(p)};
  }
  const std::uint32_t src = c.rec.source[r];
  const std::uint32_t id = c.weld[src];
  const glm::vec3 p = c.position(src);
  return Receiver{id, id, p, c.receiver_normal(r), c.gnormal[id], c.offset(p)};
}

// Where a receiver's shadow rays toward `light` start: off its surface, on
// the side they leave by.
glm::vec3 shadow_origin(const Receiver& rv, const ShadowLight& light) {
  return rv.p + rv.g * (glm::dot(rv.g, toward(light, rv.p)) >= 0.0f ? rv.delta : -rv.delta);
}

// The shadow rays of one receiver toward every light that applies; the
// counters of light li are at slot base + li. Samples that reach the light
// without a ray count as visible at once.
template <class Trace>
void shadow_rays_of(const Context& c, const Receiver& rv, std::size_t base, Counters& counters, Batches<Trace>& batches,
                    std::uint64_t& samples_done) {
  for (std::size_t li = 0; li < c.lights.size(); ++li) {
    const ShadowLight& light = c.lights[li];
    if (!light_applies(c, light, rv.p, rv.n)) continue;
    const std::uint32_t slot = std::uint32_t(base + li);
    counters.total[slot] = std::uint32_t(light.samples);
    samples_done += std::uint64_t(light.samples);
    const Pattern pat(light.samples, hash3(c.opt.seed, rv.seed, std::uint32_t(light.index)));
    const LightAtReceiver at(light, shadow_origin(rv, light));
    for (int k = 0; k < light.samples; ++k) {
      float u, v;
      pat.at(k, u, v);
      if (shadow_ray(light, at, u, v, rv.id, batches.next())) batches.commit_from(rv.id, slot);
      else ++counters.visible[slot];
    }
  }
}

// The frame of a receiver's hemisphere: its shading normal, or its
// geometric normal where the shading normal is unusable.
Frame hemisphere_frame(const Receiver& rv) {
  const float nl2 = glm::dot(rv.n, rv.n);
  glm::vec3 w = nl2 > 0.0f && std::isfinite(nl2) ? rv.n / std::sqrt(nl2) : rv.g;
  if (glm::dot(w, w) == 0.0f) w = glm::vec3(0, 0, 1);
  return Frame(w);
}

// Malley's method: the point of the unit disk at radius sqrt(u) and angle
// (cs, sn) = (cos, sin) of 2 pi v lifted to the hemisphere of `frame` (unit
// up to rounding: the frame is orthonormal).
[[gnu::always_inline]] inline glm::vec3 lifted_disk_point(const Frame& frame, float u, float cs, float sn) {
  const float rad = std::sqrt(u);
  return frame(rad * cs, rad * sn, std::sqrt(std::max(0.0f, 1.0f - u)));
}

// Malley's method for a uniform point (u, v) of the unit square.
glm::vec3 cosine_direction(const Frame& frame, float u, float v) {
  float cs, sn;
  cos_sin_2pi(v, cs, sn);
  return lifted_disk_point(frame, u, cs, sn);
}

// A ray along d from the receiver starts off its surface on the side d
// leaves by: g_dot_d = g . d.
[[gnu::always_inline]] inline glm::vec3 hemisphere_origin(const Receiver& rv, float g_dot_d) {
  return rv.p + rv.g * (g_dot_d >= 0.0f ? rv.delta : -rv.delta);
}
glm::vec3 hemisphere_origin(const Receiver& rv, const glm::vec3& d) { return hemisphere_origin(rv, glm::dot(rv.g, d)); }

// `count` cosine-weighted directions d over the receiver's hemisphere, from
// N shifted Hammersley points seeded with `hash`: ray(k, origin, d, g . d)
// for each, g the receiver's geometric normal. In blocks: the angles' sines
// and cosines (a libm call) first, then the directions and origins in a loop
// the compiler vectorizes, then the calls.
template <class Ray>
void hemisphere_rays(const Receiver& rv, int count, std::uint32_t hash, Ray&& ray) {
  constexpr int kBlock = 64;
  const Frame frame = hemisphere_frame(rv);
  const Pattern pat(count, hash);
  struct Block {
    float u[kBlock], cs[kBlock], sn[kBlock], gd[kBlock];
    float dx[kBlock], dy[kBlock], dz[kBlock], ox[kBlock], oy[kBlock], oz[kBlock];
  } b;
  for (int k0 = 0; k0 < count; k0 += kBlock) {
    const int m = std::min(kBlock, count - k0);
    for (int i = 0; i < m; ++i) {
      float v;
      pat.at(k0 + i, b.u[i], v);
      cos_sin_2pi(v, b.cs[i], b.sn[i]);
    }
    for (int i = 0; i < m; ++i) {
      const glm::vec3 d = lifted_disk_point(frame, b.u[i], b.cs[i], b.sn[i]);
      b.gd[i] = glm::dot(rv.g, d);
      const glm::vec3 o = hemisphere_origin(rv, b.gd[i]);
      b.dx[i] = d.x, b.dy[i] = d.y, b.dz[i] = d.z;
      b.ox[i] = o.x, b.oy[i] = o.y, b.oz[i] = o.z;
    }
    for (int i = 0; i < m; ++i)
      ray(k0 + i, glm::vec3(b.ox[i], b.oy[i], b.oz[i]), glm::vec3(b.dx[i], b.dy[i], b.dz[i]), b.gd[i]);
  }
}

// The AO rays of one receiver: a cosine-weighted hemisphere around its
// normal (the geometric normal where the shading normal is unusable).
template <class Trace>
void ao_rays_of(const Context& c, const Receiver& rv, std::size_t slot, Counters& counters, Batches<Trace>& batches,
                std::uint64_t& samples_done) {
  const int count = c.opt.ao_samples;
  counters.total[slot] = std::uint32_t(count);
  samples_done += std::uint64_t(count);
  // rv.g is c.gnormal[rv.id] (or a face's normal past every position id),
  // so g_dot_d is what needs_filter tests.
  hemisphere_rays(rv, count, hash3(c.opt.seed, rv.seed, 0xA0A0A0A0u),
                  [&](int, const glm::vec3& o, const glm::vec3& d, float g_dot_d) {
    init_ray(batches.next(), o, d, c.ao_distance, rv.id);
    batches.commit(needs_filter(c, rv.id, g_dot_d), std::uint32_t(slot));
  });
}

// The visible fractions of receivers [c0, c1) of c.order from their counters.
void write_results(const Context& c, RayPass pass, std::size_t c0, std::size_t c1, const Counters& counters,
                   float* vis_out, float* ao_out) {
  const std::size_t nl = c.lights.size(), nlights = c.lighting.lights.size();
  const std::size_t per = pass == RayPass::shadows ? nl : 1;
  for (std::size_t j = c0; j < c1; ++j) {
    const std::size_t r = c.order[j], base = (j - c0) * per;
    if (pass == RayPass::shadows) {
      for (std::size_t li = 0; li < nl; ++li) {
        const std::uint32_t t = counters.total[base + li];
        vis_out[r * nlights + std::size_t(c.lights[li].index)] =
            t ? float(counters.visible[base + li]) / float(t) : 1.0f;
      }
    } else {
      ao_out[r] = float(counters.visible[base]) / float(counters.total[base]);
    }
  }
}

// The paired-strata variance of the mean of n = 2^m values drawn at the
// first n points of a receiver's (0, 2)-sequence, value(k, ch) for channel
// ch of ray k, in the value's units squared: the largest over the Channels.
// Those points form a (0, m, 2)-net, so every elementary interval of area
// 2 / n, here the near-square boxes of 2^a x 2^b cells with a + b = m - 1,
// holds exactly two of them (their pairs: net_partners, rays/sampling.h,
// the same under every scramble): the mean is that of a stratified sample
// with two values in each of H = n / 2 strata, whose variance
// (1 / H^2) sum_h sigma_h^2 / 2 is estimated without bias by
// (1 / n^2) sum_h (y_h1 - y_h2)^2 (Cochran, "Sampling Techniques", 3rd ed.,
// section 5A.12, two units per stratum); for odd m - 1 the mean of the two
// box shapes' estimates. The net is stratified more finely than these
// boxes, so this is still an upper estimate of its error, but far closer
// than the variance of independent rays. Used from kMinPaired values on (a
// variance from a few pairs is too often low, and a receiver would stop on
// it); false where n is not a power of two of at least that. The pairs of
// up to 2^NetPairs::kMaxM values come from net_pairs(); more are found in
// `scratch`.
constexpr std::uint32_t kMinPaired = 64;  // 32 pairs: fewer give too noisy an estimate to stop on

struct PairScratch {
  std::vector<std::uint32_t> partner;
  std::vector<std::int32_t> first;
};

template <int Channels, class Value>
bool paired_variance(std::uint32_t n, PairScratch& scratch, Value&& value, double& variance) {
  if (n < kMinPaired || (n & (n - 1)) != 0) return false;
  const int m = std::countr_zero(n), shapes = detail::net_shapes(m);
  double pairs[Channels] = {};
  for (int shape = 0; shape < shapes; ++shape) {
    const std::uint32_t* partner = nullptr;
    if (m <= NetPairs::kMaxM) {
      partner = net_pairs().partner[m][shape].data();
    } else {
      detail::net_partners(m, shape, scratch.partner, scratch.first);
      partner = scratch.partner.data();
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      if (partner[k] > k) continue;  // each pair once, at its second point
      for (int ch = 0; ch < Channels; ++ch) {
        const double diff = double(value(k, ch)) - double(value(partner[k], ch));
        pairs[ch] += diff * diff;
      }
    }
  }
  variance = 0.0;
  for (int ch = 0; ch < Channels; ++ch) variance = std::max(variance, pairs[ch] / shapes / (double(n) * n));
  return true;
}

// The paired-strata variance (paired_variance) of the mean of n values drawn
// at the first n points of the sequence, for n a multiple of kMinPaired:
// n splits into aligned blocks of its binary digits, largest first (n = 192:
// values [0, 128) and [128, 192)); each is a (0, j, 2)-net that pairs as the
// sequence's first 2^j points do (an aligned block's points differ from those
// by an XOR of high digits, which moves each box onto another whole box), so
// each block's mean gets its paired_variance, and the mean's variance is
// their sum weighted by (block / n)^2, the blocks taken as independent (with
// several channels, the sum of each block's largest, at least the largest
// channel's sum). False where n is not such a count.
template <int Channels, class Value>
bool blocked_paired_variance(std::uint32_t n, PairScratch& scratch, Value&& value, double& variance) {
  if (n < kMinPaired || n % kMinPaired != 0) return false;
  variance = 0.0;
  for (std::uint32_t o = 0, rest = n; rest > 0;) {
    const std::uint32_t size = std::bit_floor(rest);
    double v = 0.0;
    if (!paired_variance<Channels>(size, scratch, [&](std::uint32_t k, int ch) { return value(o + k, ch); }, v))
      return false;
    const double w = double(size) / double(n);
    variance += w * w * v;
    o += size;
    rest -= size;
  }
  return true;
}

// The standard error of a fraction (an AO factor, a light's visibility)
// estimated as k open rays of n, in 8-bit steps: the binomial
// sqrt(p (1 - p) / n), with p = (k + 1/2) / (n + 1)
// so that a receiver whose rays all agree is not taken as noiseless. The
// stratified sequence's true error is smaller: this bound is conservative.
float binomial_standard_error(std::uint32_t k, std::uint32_t n) {
  const double p = (double(k) + 0.5) / (double(n) + 1.0);
  return float(255.0 * std::sqrt(p * (1.0 - p) / double(n)));
}

// The standard error, in 8-bit steps, of the visible fraction of a slot of
// an adaptive pass, whose rays were drawn at the first points of its
// sequence: where its rays disagree and their count is a multiple of
// kMinPaired (up to Counters::kOutcomeRays, the outcomes kept), the
// paired-strata estimate of its outcomes (blocked_paired_variance). Else
// the binomial bound, also where all rays agree (the paired estimate would
// be 0 there, and a small occluder that none of them met would go unseen),
// and where every pair agrees though the rays do not: an occluder whose
// edges run along the boxes' own (one low over the horizon fills a band of
// the sample square) gives a paired estimate of 0 where the error is not.
float visibility_standard_error(const Counters& counters, std::size_t slot, PairScratch& scratch) {
  const std::uint32_t n = counters.total[slot], open = counters.visible[slot];
  if (counters.outcomes && n <= Counters::kOutcomeRays && open > 0 && open < n) {
    const auto outcome = [&](std::uint32_t k, int) { return counters.was_open(slot, k) ? 1.0 : 0.0; };
    double variance = 0.0;
    if (blocked_paired_variance<1>(n, scratch, outcome, variance) && variance > 0.0)
      return float(255.0 * std::sqrt(variance));
  }
  return binomial_standard_error(open, n);
}

// The colour per unit of receiver r's AO factor and of its visibility of a
// light (NoiseWeights; 1 without weights), which scales the fraction's
// standard error into the colour's.
float ao_weight(const Context& c, std::size_t r) { return c.weights && c.weights->ao ? c.weights->ao[r] : 1.0f; }
float light_weight(const Context& c, std::size_t r, const ShadowLight& light) {
  return c.weights && c.weights->light ? c.weights->light[r * c.lighting.lights.size() + std::size_t(light.index)] : 1.0f;
}

// Rounds of adaptive sampling (RayOptions::noise) over slots [0, slots) of
// one chunk's counters (with outcomes): while a slot is active,
// draw(slot, k0, k1) adds the rays of its samples [k0, k1) (round_end) from
// limits(slot) = {batch, cap}, tagged Counters::tag(slot, k), and counts the
// samples that need no ray as open; the rays are traced together, and a
// slot stays active while it is under its cap and error(slot), the standard
// error of its fraction (visibility_standard_error), is above the bound. A
// slot's rays and its stop depend only on its own samples, never on threads
// or its chunk. samples_done gets each slot's first round.
struct RoundLimits {
  std::uint32_t batch, cap;
};

// Where a round that starts at ray k0 ends: `batch` rays, the first round
// whole, the later ones never past the next multiple of kMinPaired (where
// the paired-strata error applies), and never past the cap.
std::uint32_t round_end(std::uint32_t k0, const RoundLimits& l) {
  std::uint64_t k1 = std::uint64_t(k0) + l.batch;
  if (k0 > 0) k1 = std::min<std::uint64_t>(k1, (std::uint64_t(k0) / kMinPaired + 1) * kMinPaired);
  return std::uint32_t(std::min<std::uint64_t>(k1, l.cap));
}

template <class Trace, class Limits, class Draw, class Error>
void adaptive_rounds(const Context& c, std::size_t slots, std::uint8_t* active, Counters& counters,
                     Batches<Trace>& batches, std::uint64_t& samples_done, Limits&& limits, Draw&& draw,
                     Error&& error) {
  const auto bound = float(c.opt.noise);
  for (bool any = true; any;) {
    for (std::size_t slot = 0; slot < slots; ++slot) {
      if (!active[slot]) continue;
      const RoundLimits l = limits(slot);
      const std::uint32_t k0 = counters.total[slot], k1 = round_end(k0, l);
      draw(slot, k0, k1);
      if (k0 == 0) samples_done += k1;
      counters.total[slot] = k1;
    }
    batches.flush();
    any = false;
    for (std::size_t slot = 0; slot < slots; ++slot) {
      if (!active[slot]) continue;
      active[slot] = counters.total[slot] < limits(slot).cap && error(slot) > bound;
      any |= active[slot] != 0;
    }
  }
}

// Adaptive AO for receivers [j0, j1) of c.order, in chunks of kChunk
// receivers: rounds of ao_samples rays (adaptive_rounds).
template <class Trace>
std::uint64_t adaptive_ao_range(const Context& c, std::size_t j0, std::size_t j1, Trace& trace, float* ao_out,
                                std::uint64_t& samples_done) {
  constexpr std::size_t kChunk = 64;
  const RoundLimits limits{std::uint32_t(c.opt.ao_samples), std::uint32_t(std::max(c.opt.ao_samples, c.opt.max_samples))};
  Counters counters(kChunk, true);
  Batches<Trace> batches(c, trace, counters);
  std::array<Receiver, kChunk> rv;
  std::array<std::uint8_t, kChunk> active;
  PairScratch scratch;
  std::array<float, kChunk> weight;
  const auto error = [&](std::size_t i) { return visibility_standard_error(counters, i, scratch) * weight[i]; };
  for (std::size_t c0 = j0; c0 < j1; c0 += kChunk) {
    const std::size_t m = std::min(j1, c0 + kChunk) - c0;
    counters.clear();
    for (std::size_t i = 0; i < m; ++i) {
      rv[i] = receiver_at(c, c.order[c0 + i]);
      weight[i] = ao_weight(c, c.order[c0 + i]);
      active[i] = 1;
    }
    adaptive_rounds(c, m, active.data(), counters, batches, samples_done, [&](std::size_t) { return limits; },
                    [&](std::size_t i, std::uint32_t k0, std::uint32_t k1) {
                      const Frame frame = hemisphere_frame(rv[i]);
                      const Progressive seq(hash3(c.opt.seed, rv[i].seed, 0xA0A0A0A0u));
                      for (std::uint32_t k = k0; k < k1; ++k) {
                        float u, v;
                        seq.at(k, u, v);
                        const glm::vec3 d = cosine_direction(frame, u, v);
                        init_ray(batches.next(), hemisphere_origin(rv[i], d), d, c.ao_distance, rv[i].id);
                        batches.commit_from(rv[i].id, counters.tag(i, k));
                      }
                    },
                    error);
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t r = c.order[c0 + i];
      ao_out[r] = float(counters.visible[i]) / float(counters.total[i]);
      (*c.ao_error)[r] = error(i);
    }
  }
  return batches.traced();
}

// Adaptive soft shadows for receivers [j0, j1) of c.order: rounds of each
// applying light's `samples` rays (adaptive_rounds), a slot per receiver
// and light. A light without a size takes its one ray: its visibility is
// exact.
template <class Trace>
std::uint64_t adaptive_shadow_range(const Context& c, std::size_t j0, std::size_t j1, Trace& trace, float* vis_out,
                                    std::uint64_t& samples_done) {
  constexpr std::size_t kChunk = 64;
  const std::size_t nl = c.lights.size(), nlights = c.lighting.lights.size();
  Counters counters(kChunk * nl, true);
  Batches<Trace> batches(c, trace, counters);
  std::array<Receiver, kChunk> rv;
  std::vector<std::uint8_t> active(kChunk * nl);
  std::vector<float> weight(kChunk * nl);
  PairScratch scratch;
  const auto error = [&](std::size_t slot) { return visibility_standard_error(counters, slot, scratch) * weight[slot]; };
  const auto limits = [&](std::size_t slot) {
    const ShadowLight& l = c.lights[slot % nl];
    return RoundLimits{std::uint32_t(l.samples), std::uint32_t(l.samples > 1 ? std::max(l.samples, c.opt.max_samples) : 1)};
  };
  for (std::size_t c0 = j0; c0 < j1; c0 += kChunk) {
    const std::size_t m = std::min(j1, c0 + kChunk) - c0;
    counters.clear();
    for (std::size_t i = 0; i < m; ++i) {
      rv[i] = receiver_at(c, c.order[c0 + i]);
      for (std::size_t li = 0; li < nl; ++li) {
        active[i * nl + li] = light_applies(c, c.lights[li], rv[i].p, rv[i].n);
        weight[i * nl + li] = light_weight(c, c.order[c0 + i], c.lights[li]);
      }
    }
    adaptive_rounds(c, m * nl, active.data(), counters, batches, samples_done, limits,
                    [&](std::size_t slot, std::uint32_t k0, std::uint32_t k1) {
                      const Receiver& r = rv[slot / nl];
                      const ShadowLight& light = c.lights[slot % nl];
                      const Progressive seq(hash3(c.opt.seed, r.seed, std::uint32_t(light.index)));
                      const LightAtReceiver at(light, shadow_origin(r, light));
                      for (std::uint32_t k = k0; k < k1; ++k) {
                        float u, v;
                        seq.at(k, u, v);
                        if (shadow_ray(light, at, u, v, r.id, batches.next()))
                          batches.commit_from(r.id, counters.tag(slot, k));
                        else
                          counters.count_open(counters.tag(slot, k));
                      }
                    },
                    error);
    for (std::size_t slot = 0; slot < m * nl; ++slot) {
      const std::size_t r = c.order[c0 + slot / nl];
      const ShadowLight& light = c.lights[slot % nl];
      const std::uint32_t t = counters.total[slot];
      vis_out[r * nlights + std::size_t(light.index)] = t ? float(counters.visible[slot]) / float(t) : 1.0f;
      if (t && light.samples > 1) (*c.shadow_error)[r * nl + slot % nl] = error(slot);
    }
  }
  return batches.traced();
}

// Traces receivers [j0, j1) of c.order for one pass and writes their
// results, in chunks of kChunk receivers whose counters are live at once.
// Returns the number of rays traced; samples_done gets the samples taken.
template <class Trace>
std::uint64_t run_range(const Context& c, RayPass pass, std::size_t j0, std::size_t j1, Trace& trace,
                        float* vis_out, float* ao_out, std::uint64_t& samples_done) {
  if (pass == RayPass::ao && c.ao_error) return adaptive_ao_range(c, j0, j1, trace, ao_out, samples_done);
  if (pass == RayPass::shadows && c.shadow_error) return adaptive_shadow_range(c, j0, j1, trace, vis_out, samples_done);
  constexpr std::size_t kChunk = 64;
  const std::size_t per = pass == RayPass::shadows ? c.lights.size() : 1;
  Counters counters(kChunk * per);
  Batches<Trace> batches(c, trace, counters);
  for (std::size_t c0 = j0; c0 < j1; c0 += kChunk) {
    const std::size_t c1 = std::min(j1, c0 + kChunk);
    counters.clear();
    for (std::size_t j = c0; j < c1; ++j) {
      const Receiver rv = receiver_at(c, c.order[j]);
      const std::size_t base = (j - c0) * per;
      if (pass == RayPass::shadows) shadow_rays_of(c, rv, base, counters, batches, samples_done);
      else ao_rays_of(c, rv, base, counters, batches, samples_done);
    }
    batches.flush();
    write_results(c, pass, c0, c1, counters, vis_out, ao_out);
  }
  return batches.traced();
}

// ---------------------------------------------------------------------------
// Bounce gathering (GatherHits): closest hits instead of occlusion.

// The intersect context of the filtered gather rays: Embree hands the
// filter the context it was given, so the filter reads the geometric
// normals through it.
struct GatherContext : RTCIntersectContext {
  const glm::vec3* gnormal = nullptr;  // per position id
};

// A gather ray's hit on a face touching its receiver's position is real
// where the ray crosses that face's plane from the side its origin lies on:
// the origin sits off the position along +-g (the side d leaves by), so it
// lies on the side sign(g . Ng) * sign(g . d) of the plane, and the ray
// crosses toward the other side where d . Ng has the opposite sign. Such a
// direction runs into the surface at the receiver itself (the inside of a
// closed convex mesh, a concave corner), and what it sees is that face
// there. Any other hit on such a face is a rounding artefact (as for the
// shadow and AO rays, whose filter ignores every such hit).
void ignore_incident_artefacts(const RTCFilterFunctionNArguments* a) {
  const auto* corner_id = static_cast<const std::uint32_t*>(a->geometryUserPtr);
  const auto* context = static_cast<const GatherContext*>(a->context);
  for (unsigned i = 0; i < a->N; ++i) {
    if (a->valid[i] != -1) continue;
    const std::uint32_t prim = RTCHitN_primID(a->hit, a->N, i);
    const std::uint32_t id = RTCRayN_id(a->ray, a->N, i);
    const std::uint32_t* corners = corner_id + 3 * std::size_t(prim);
    if (corners[0] != id && corners[1] != id && corners[2] != id) continue;
    const glm::vec3 d(RTCRayN_dir_x(a->ray, a->N, i), RTCRayN_dir_y(a->ray, a->N, i), RTCRayN_dir_z(a->ray, a->N, i));
    const glm::vec3 ng(RTCHitN_Ng_x(a->hit, a->N, i), RTCHitN_Ng_y(a->hit, a->N, i), RTCHitN_Ng_z(a->hit, a->N, i));
    const glm::vec3& g = context->gnormal[id];
    if (!(glm::dot(d, ng) * glm::dot(g, ng) * glm::dot(g, d) < 0.0f)) a->valid[i] = 0;
  }
}

// Gather rays tagged with their entry in the GatherHits, traced to their
// closest hit.
class GatherBatches : public SplitBatches<RTCRayHit, std::size_t, GatherBatches, kGatherBatch> {
 public:
  GatherBatches(const Context& c, RTCScene scene, GatherContext* contexts, GatherHits& out)
      : SplitBatches(c), scene_(scene), contexts_(contexts), out_(out) {}

  void trace_batch(int f, RTCRayHit* rays, const std::size_t* entry, unsigned n) {
    rtcIntersect1M(scene_, &contexts_[f], rays, n, sizeof(RTCRayHit));
    for (unsigned i = 0; i < n; ++i) record(rays[i], entry[i]);
  }
  // A hit known without tracing: triangle t, seen from its back or front,
  // at barycentrics (u, v) of its corners 1 and 2.
  void record_at(std::size_t e, std::uint32_t t, bool back, float u, float v) {
    out_.triangle[e] = t | (back ? GatherHits::back : 0u);
    out_.uv[2 * e] = u;
    out_.uv[2 * e + 1] = v;
  }

 private:
  // The triangle hit and the side the ray sees: the back where the ray runs
  // along the triangle's counter-clockwise normal.
  void record(const RTCRayHit& rh, std::size_t e) {
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;  // the entry stays a miss
    const std::uint32_t t = rh.hit.primID;
    const std::uint32_t* tri = c_.geo.triangles + 3 * std::size_t(t);
    const glm::vec3 p0 = c_.position(tri[0]);
    const glm::vec3 n = glm::cross(c_.position(tri[1]) - p0, c_.position(tri[2]) - p0);
    const bool back = glm::dot(glm::vec3(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z), n) > 0.0f;
    out_.triangle[e] = t | (back ? GatherHits::back : 0u);
    out_.uv[2 * e] = rh.hit.u;
    out_.uv[2 * e + 1] = rh.hit.v;
  }

  RTCScene scene_;
  GatherContext* contexts_;  // [0] unfiltered, [1] with ignore_incident_artefacts
  GatherHits& out_;
};

// The barycentric weights of corners 1 and 2 of triangle t at p (in its plane).
void barycentrics(const Context& c, std::uint32_t t, const glm::vec3& p, float& u, float& v) {
  const std::uint32_t* tri = c.geo.triangles + 3 * std::size_t(t);
  const glm::dvec3 a(c.position(tri[0])), e1 = glm::dvec3(c.position(tri[1])) - a,
      e2 = glm::dvec3(c.position(tri[2])) - a, q = glm::dvec3(p) - a;
  const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
  const double q1 = glm::dot(q, e1), q2 = glm::dot(q, e2), det = d11 * d22 - d12 * d12;
  u = det > 0.0 ? float(std::clamp((d22 * q1 - d12 * q2) / det, 0.0, 1.0)) : 0.0f;
  v = det > 0.0 ? float(std::clamp((d11 * q2 - d12 * q1) / det, 0.0, 1.0 - double(u))) : 0.0f;
}

// Where a receiver's gather rays start and what a ray into its own face
// sees: `shown`, the sign of n . g (the side its shading normal shows), and
// for a receiver inside a face, its barycentrics there.
struct GatherOrigin {
  Receiver rv;
  float shown = 0.0f, at_u = 0.0f, at_v = 0.0f;
};

GatherOrigin gather_origin(const Context& c, std::uint32_t r) {
  GatherOrigin g{receiver_at(c, r)};
  g.shown = glm::dot(g.rv.n, g.rv.g);
  if (c.rec.positions) barycentrics(c, c.rec.faces[r], g.rv.p, g.at_u, g.at_v);
  return g;
}

// Receiver r's gather ray from o along d (g_dot_d = g . d), its hit to go to
// entry `entry`: traced to its closest hit at any distance. A receiver
// inside a face (RayReceivers::positions) whose ray points through the
// face's plane, to the side its shading normal does not show, sees that face
// right there, from the shown side: the counterpart of the incident faces a
// vertex's rays run into (ignore_incident_artefacts).
void gather_ray(const Context& c, const GatherOrigin& g, std::uint32_t r, const glm::vec3& o, const glm::vec3& d,
                float g_dot_d, std::size_t entry, GatherBatches& batches) {
  if (c.rec.positions && g_dot_d * g.shown < 0.0f) {
    batches.record_at(entry, c.rec.faces[r], g.shown < 0.0f, g.at_u, g.at_v);
    return;
  }
  RTCRayHit& rh = batches.next();
  init_ray(rh.ray, o, d, kInf, g.rv.id);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  batches.commit(needs_filter(c, g.rv.id, g_dot_d), entry);
}

// The gather rays of receiver r: cosine-weighted over its hemisphere, as
// its AO rays but with patterns of their own.
void gather_rays_of(const Context& c, std::uint32_t r, GatherBatches& batches) {
  const GatherOrigin g = gather_origin(c, r);
  const int count = c.opt.bounce_samples;
  hemisphere_rays(g.rv, count, hash3(c.opt.seed, g.rv.seed, 0xB0B0B0B0u),
                  [&](int k, const glm::vec3& o, const glm::vec3& d, float g_dot_d) {
                    gather_ray(c, g, r, o, d, g_dot_d, std::size_t(r) * std::size_t(count) + std::size_t(k), batches);
                  });
}

// A task's two gather contexts: [0] unfiltered, [1] with
// ignore_incident_artefacts, both reading the geometric normals.
void init_gather_contexts(const Context& c, GatherContext (&ctx)[2]) {
  for (GatherContext& x : ctx) {
    rtcInitIntersectContext(&x);
    x.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    x.gnormal = c.gnormal.data();
  }
  ctx[1].filter = ignore_incident_artefacts;
}

// Traces every receiver's gather rays in parallel into `out` (sized, every
// entry a miss); returns the rays traced.
std::uint64_t trace_gather(const Context& c, RTCScene scene, detail::ThrottledProgress& progress, GatherHits& out) {
  const std::size_t n = c.rec.count, per = std::size_t(c.opt.bounce_samples);
  const std::size_t grain = std::max<std::size_t>(16, 8192 / per), step = std::max<std::size_t>(64, 32768 / per);
  std::atomic<std::uint64_t> traced{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& range) {
    detail::FlushDenormals ftz;
    GatherContext ctx[2];
    init_gather_contexts(c, ctx);
    GatherBatches batches(c, scene, ctx, out);
    for (std::size_t j = range.begin(); j < range.end(); j += step) {
      const std::size_t end = std::min(range.end(), j + step);
      for (std::size_t i = j; i < end; ++i) gather_rays_of(c, c.order[i], batches);
      batches.flush();
      progress.add(std::uint64_t(end - j) * per);
      progress.report(false);
    }
    traced += batches.traced();
  });
  return traced;
}

// ---------------------------------------------------------------------------
// Emitting triangles sampled directly (GatherEmission): next event
// estimation combined with the gather rays by multiple importance sampling
// (Veach & Guibas 1995; PBRT 3rd ed., section 14.3.1). A receiver's n_b
// gather rays are drawn with the density p_b(w) = cos / pi over its
// hemisphere; its n_l = n_b / 2 emitter samples (rounded up) pick triangle t
// with probability P(t) (its area times its brightest corner) and a point
// uniformly over its area, with the density toward the receiver p_l(w) =
// P(t) / A_t * r^2 / cos_e. The weights are the balance heuristic's for
// that ratio c = 1/2, w_b = p_b / (p_b + c p_l) and w_l = c p_l / (p_b +
// c p_l), which sum to 1 whatever the counts, so the estimate of the
// emitted part of G (the cosine-weighted mean of the emission seen),
//   (1 / n_b) sum over the gather rays of w_b f / p_b
//   + (1 / n_l) sum over the emitter samples of w_l f / p_l,  f = E cos / pi,
// is unbiased for any scene and any counts. Both terms are E v with v =
// p_b / (p_b + c p_l) at the sample's direction, weighed 1 / n_b and
// c / n_l (the same for an even n_b). The gather rays bring back the rest of
// the light leaving what they hit.

// Emitters cover at most this share of the geometry's area to be sampled
// directly.
constexpr double kDirectEmitterShare = 0.25;

// A receiver draws one emitter sample per kRaysPerEmitterSample gather
// rays (at least one): c = 1 / kRaysPerEmitterSample. Measured on the
// Cornell box refined with least squares (docs/surface-error.md): one per
// ray, RMS 0.917 in 31.1 s; one per two, 0.923 in 27.3 s; one per four,
// 1.038 in 23.7 s.
constexpr std::uint32_t kRaysPerEmitterSample = 2;
constexpr double kEmitterRatio = 1.0 / kRaysPerEmitterSample;

std::uint32_t emitter_samples_for(std::uint64_t rays) {
  return std::uint32_t((rays + kRaysPerEmitterSample - 1) / kRaysPerEmitterSample);
}

// One emitting geometry triangle, as its samples read it.
struct Emitter {
  std::uint32_t triangle = 0;
  glm::dvec3 p0{0.0}, e1{0.0}, e2{0.0};  // corner 0 and the edges to corners 1 and 2
  glm::dvec3 normal{0.0};                // unit, counter-clockwise
  double density = 0.0;                  // P(t) / A_t: the density by area of a point drawn there
};

struct Emitters {
  const GatherEmission* emission = nullptr;
  std::vector<Emitter> list;
  std::vector<double> cdf;       // list.size() + 1 entries, 0 to 1
  std::vector<std::int32_t> of;  // per geometry triangle: its entry in list, or -1
  bool empty() const { return list.empty(); }
};

// The RGB that `side` (GatherEmission::front or back) of triangle t emits at
// barycentrics (u, v) of its corners 1 and 2; 0 where no vertex lights it.
glm::dvec3 emitted_at(const GatherEmission& em, const std::uint32_t* side, std::size_t t, double u, double v) {
  const std::uint32_t* corner = side + 3 * t;
  if (corner[0] == GatherEmission::kNoSide) return glm::dvec3(0.0);
  const double w[3] = {1.0 - u - v, u, v};
  glm::dvec3 e(0.0);
  for (int k = 0; k < 3; ++k) {
    const double* x = em.emission + 3 * std::size_t(corner[k]);
    e += w[k] * glm::dvec3(x[0], x[1], x[2]);
  }
  return e;
}

// The emitters of `em` where they qualify (kDirectEmitterShare), else none.
Emitters emitters_of(const Context& c, const GatherEmission& em) {
  Emitters out;
  out.emission = &em;
  const std::size_t nt = c.geo.triangle_count;
  std::vector<double> power(nt, 0.0), area(nt, 0.0);
  double total_area = 0.0, emitting_area = 0.0, total_power = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* tri = c.geo.triangles + 3 * t;
    const glm::dvec3 p0(c.position(tri[0]));
    const double a = 0.5 * glm::length(glm::cross(glm::dvec3(c.position(tri[1])) - p0, glm::dvec3(c.position(tri[2])) - p0));
    if (!(a > 0.0) || !std::isfinite(a)) continue;
    area[t] = a;
    total_area += a;
    double brightest = 0.0;
    for (const std::uint32_t* side : {em.front, em.back})
      for (int k = 0; k < 3; ++k)
        if (side[3 * t + k] != GatherEmission::kNoSide)
          for (int ch = 0; ch < 3; ++ch)
            brightest = std::max(brightest, std::fabs(em.emission[3 * std::size_t(side[3 * t + k]) + ch]));
    if (!(brightest > 0.0) || !std::isfinite(brightest)) continue;
    power[t] = a * brightest;
    emitting_area += a;
    total_power += power[t];
  }
  if (!(emitting_area > 0.0) || emitting_area > kDirectEmitterShare * total_area || !std::isfinite(total_power))
    return out;
  out.of.assign(nt, -1);
  out.cdf.push_back(0.0);
  double sum = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (power[t] == 0.0) continue;
    const std::uint32_t* tri = c.geo.triangles + 3 * t;
    Emitter e;
    e.triangle = std::uint32_t(t);
    e.p0 = glm::dvec3(c.position(tri[0]));
    e.e1 = glm::dvec3(c.position(tri[1])) - e.p0;
    e.e2 = glm::dvec3(c.position(tri[2])) - e.p0;
    e.normal = glm::normalize(glm::cross(e.e1, e.e2));  // the area is above 0
    e.density = power[t] / total_power / area[t];
    out.of[t] = std::int32_t(out.list.size());
    out.list.push_back(e);
    sum += power[t];
    out.cdf.push_back(sum / total_power);
  }
  out.cdf.back() = 1.0;
  return out;
}

// v = p_b / (p_b + c p_l) (above) for a sample along unit w from a receiver
// whose hemisphere is about unit n, reaching emitter e at distance r.
double emitter_weight(const Emitter& e, const glm::dvec3& n, const glm::dvec3& w, double r) {
  const double p_b = std::max(0.0, glm::dot(n, w)) / std::numbers::pi;
  const double cos_e = std::fabs(glm::dot(e.normal, w));
  if (!(cos_e > 0.0)) return 0.0;  // the point is edge-on: p_l is infinite
  const double p_l = e.density * r * r / cos_e;
  const double den = p_b + kEmitterRatio * p_l;
  return den > 0.0 ? p_b / den : 1.0;
}

// A receiver as its emitter samples see it.
struct EmitterReceiver {
  std::uint32_t r = 0;  // its index
  Receiver rv;
  glm::dvec3 p{0.0}, n{0.0};  // position, unit hemisphere axis
  Progressive seq;
  EmitterReceiver(const Context& c, std::uint32_t index)
      : r(index), rv(receiver_at(c, index)), p(rv.p), n(hemisphere_frame(rv).w),
        seq(hash3(c.opt.seed, rv.seed, 0xE317E317u)) {}
};

// Whether triangle t touches receiver x: its own face, or a face around its position.
bool touches(const Context& c, const EmitterReceiver& x, std::size_t t) {
  if (c.rec.positions) return t == c.rec.faces[x.r];
  const std::uint32_t* id = &c.corner_id[3 * t];
  return id[0] == x.rv.id || id[1] == x.rv.id || id[2] == x.rv.id;
}

// E v of a gather ray of x that hit `hit` (GatherHits' entry) at (u, v):
// 0 where that side emits nothing or the emitters are not sampled there.
glm::dvec3 gather_hit_emitted(const Context& c, const Emitters& em, const EmitterReceiver& x, std::uint32_t hit,
                              double u, double v) {
  if (hit == GatherHits::miss) return glm::dvec3(0.0);
  const std::size_t t = hit & ~GatherHits::back;
  if (em.of[t] < 0) return glm::dvec3(0.0);
  const GatherEmission& emission = *em.emission;
  const glm::dvec3 e_hit = emitted_at(emission, (hit & GatherHits::back) ? emission.back : emission.front, t, u, v);
  if (e_hit == glm::dvec3(0.0)) return e_hit;
  const Emitter& emitter = em.list[std::size_t(em.of[t])];
  const glm::dvec3 d = emitter.p0 + u * emitter.e1 + v * emitter.e2 - x.p;
  const double dist = glm::length(d);
  // A hit on a face touching the receiver is that face at the receiver
  // itself (gather_ray, ignore_incident_artefacts), where no emitter sample
  // reaches (they would meet it edge-on): w_b = 1.
  if (touches(c, x, t) || !(dist > 0.0)) return e_hit;
  return e_hit * emitter_weight(emitter, x.n, d / dist, dist);
}

// Emitter samples' shadow rays, tagged with their entry in `open`, which
// gets 0 where the ray is occluded.
class EmitterBatches : public SplitBatches<RTCRay, std::uint32_t, EmitterBatches, kOcclusionBatch> {
 public:
  EmitterBatches(const Context& c, RTCScene scene, RTCIntersectContext* contexts, std::vector<std::uint8_t>& open)
      : SplitBatches(c), scene_(scene), contexts_(contexts), open_(open) {}
  void trace_batch(int f, RTCRay* rays, const std::uint32_t* entry, unsigned n) {
    rtcOccluded1M(scene_, &contexts_[f], rays, n, sizeof(RTCRay));
    for (unsigned i = 0; i < n; ++i)
      if (rays[i].tfar == -kInf) open_[entry[i]] = 0;
  }

 private:
  RTCScene scene_;
  RTCIntersectContext* contexts_;  // [0] unfiltered, [1] ignoring the faces around the receiver
  std::vector<std::uint8_t>& open_;
};

// Emitter sample k of receiver x, drawn from its own progressive sequence
// (Sobol's first two dimensions, Owen-scrambled per receiver): E v appended
// to `light` and 1 to `open` where the sample can reach the receiver, its
// shadow ray committed to `batches` (which clears `open` where it is
// occluded); nothing where it cannot.
void emitter_sample(const Context& c, const Emitters& em, const EmitterReceiver& x, std::uint32_t k,
                    std::vector<glm::dvec3>& light, std::vector<std::uint8_t>& open, EmitterBatches& batches) {
  // The sequence's first dimension (all 32 bits) picks the triangle and,
  // stretched over the triangle's share, places the point with the second
  // (PBRT 3rd ed., 13.6.5): a third dimension scrambled from the same
  // radical inverse would be a function of the first.
  float fu, fv;
  x.seq.at(k, fu, fv);
  const double s = double(owen_scramble(reverse_bits(k), x.seq.su)) * 0x1p-32;
  const std::size_t at = std::size_t(std::upper_bound(em.cdf.begin() + 1, em.cdf.end() - 1, s) - em.cdf.begin()) - 1;
  const Emitter& emitter = em.list[at];
  if (touches(c, x, emitter.triangle)) return;  // edge-on from the receiver: it sends nothing here
  const double stretched = std::clamp((s - em.cdf[at]) / (em.cdf[at + 1] - em.cdf[at]), 0.0, 0x1.fffffffffffffp-1);
  const double root = std::sqrt(stretched), b1 = root * (1.0 - double(fv)), b2 = root * double(fv);
  const glm::dvec3 y = emitter.p0 + b1 * emitter.e1 + b2 * emitter.e2;
  const glm::dvec3 d = y - x.p;
  const double dist = glm::length(d);
  if (!(dist > 0.0) || !std::isfinite(dist)) return;
  const glm::dvec3 w = d / dist;
  if (!(glm::dot(x.n, w) > 0.0)) return;                // below the receiver's hemisphere
  const bool back = glm::dot(w, emitter.normal) > 0.0;  // the ray runs along the normal: it meets the back
  const GatherEmission& emission = *em.emission;
  const glm::dvec3 e_y = emitted_at(emission, back ? emission.back : emission.front, emitter.triangle, b1, b2);
  if (e_y == glm::dvec3(0.0)) return;
  const double weight = emitter_weight(emitter, x.n, w, dist);
  if (weight == 0.0) return;
  // The shadow ray runs from the offset origin to the point itself (along w
  // it would meet the emitter's plane short of the point where it arrives at
  // a grazing angle) and stops short of it by the offsets and a relative
  // margin for the rounding of a grazing hit's distance.
  const glm::vec3 yf(y);
  const float g_dot_d = glm::dot(x.rv.g, glm::vec3(w));
  const glm::vec3 o = hemisphere_origin(x.rv, g_dot_d);
  const float reach = glm::length(yf - o);
  const float tfar = reach * (1.0f - 0x1p-16f) - c.offset(yf);
  light.push_back(e_y * weight);
  open.push_back(1);
  if (!(tfar > 0.0f)) return;  // closer than the offsets: it sees the point
  init_ray(batches.next(), o, (yf - o) / reach, tfar, x.rv.id);
  batches.commit(needs_filter(c, x.rv.id, g_dot_d), std::uint32_t(light.size() - 1));
}

// A task's two occlusion contexts, for shadow, AO and emitter-sample rays:
// [0] unfiltered, [1] ignoring the faces around the receiver; `coherent`
// asks Embree for its packet traversal of the streams.
void init_occlusion_contexts(RTCIntersectContext (&ctx)[2], bool coherent) {
  for (RTCIntersectContext& x : ctx) {
    rtcInitIntersectContext(&x);
    x.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  }
  ctx[1].filter = ignore_incident_faces;
}

// The emitted part of G from the sums of E v over n_b gather rays and n_l
// emitter samples (the section's estimate).
glm::dvec3 emitted_estimate(const glm::dvec3& gathered, std::uint64_t n_b, const glm::dvec3& sampled, std::uint32_t n_l) {
  glm::dvec3 e(0.0);
  if (n_b) e += gathered / double(n_b);
  if (n_l) e += sampled * (kEmitterRatio / double(n_l));
  return e;
}

// The standard error, in 8-bit steps, of the mean of the n values `rgb`
// (3 per ray) of a receiver's rays drawn at the first n points of its
// (0, 2)-sequence, the largest of R, G and B: the paired-strata estimate
// (blocked_paired_variance) where it applies and is not 0, else the sample
// variance of independent rays (0 where every ray brings back the same
// light; a paired estimate of 0 where they do not is the band along the
// boxes' edges of visibility_standard_error). Infinite below 2 values.
float mean_standard_error(const float* rgb, std::uint32_t n, PairScratch& scratch) {
  if (n < 2) return std::numeric_limits<float>::infinity();
  double worst = 0.0;
  if (blocked_paired_variance<3>(n, scratch, [&](std::uint32_t k, int ch) { return rgb[3 * std::size_t(k) + ch]; },
                                 worst) &&
      worst > 0.0)
    return float(255.0 * std::sqrt(worst));
  worst = 0.0;
  for (int ch = 0; ch < 3; ++ch) {
    double sum = 0.0, squares = 0.0;
    for (std::uint32_t k = 0; k < n; ++k) {
      sum += rgb[3 * k + ch];
      squares += double(rgb[3 * k + ch]) * rgb[3 * k + ch];
    }
    const double variance = std::max(0.0, (squares - sum * sum / n) / (n - 1.0));
    worst = std::max(worst, variance / n);
  }
  return float(255.0 * std::sqrt(worst));
}

// The emitter samples of one task's blocks of adaptive gathering (with the
// emitters sampled): per receiver of the block, the samples drawn, its sums
// of E v over its rays and its samples, and one round's samples (their light
// where open, and the entry of each, -1 where it cannot reach).
class RoundEmitters {
 public:
  static constexpr std::size_t kBlock = 64;  // receivers in a block
  RoundEmitters(const Context& c, RTCScene scene, const Emitters& em)
      : c_(c), em_(em), batches_(c, scene, ctx_, open_) {
    init_occlusion_contexts(ctx_, false);
  }

  // A new block: receiver_.size() is its next receiver's i.
  void begin_block() { receiver_.clear(); }
  // Receiver i (the next) of the block is r, with nothing drawn.
  void start(std::size_t i, std::uint32_t r) {
    receiver_.emplace_back(c_, r);
    drawn_[i] = 0;
    gathered_[i] = sampled_[i] = glm::dvec3(0.0);
  }
  // Draws receiver i's samples for a count of `until` rays; trace() traces
  // every receiver's of the round.
  void draw(std::size_t i, std::uint32_t until) {
    entry_[i].clear();
    for (std::uint32_t k = drawn_[i]; k < emitter_samples_for(until); ++k) {
      const std::size_t before = light_.size();
      emitter_sample(c_, em_, receiver_[i], k, light_, open_, batches_);
      entry_[i].push_back(light_.size() > before ? std::int32_t(before) : -1);
    }
  }
  void trace() {
    batches_.flush();
  }
  // The emitted share ray j of receiver i carries (hit `hit` at (u, v)): its
  // own E v and, for even j, emitter sample j / 2's (which lies in this
  // round's samples), so that the mean over the rays is the estimate of the
  // emitted part (for an even count exactly); added to the receiver's sums.
  glm::dvec3 ray_share(std::size_t i, std::uint32_t j, std::uint32_t hit, float u, float v) {
    const glm::dvec3 own = gather_hit_emitted(c_, em_, receiver_[i], hit, u, v);
    glm::dvec3 sample(0.0);
    if (j % kRaysPerEmitterSample == 0) {
      const std::int32_t at = entry_[i][j / kRaysPerEmitterSample - drawn_[i]];
      if (at >= 0 && open_[std::size_t(at)]) sample = light_[std::size_t(at)];
    }
    gathered_[i] += own;
    sampled_[i] += sample;
    return own + sample;
  }
  // Receiver i now has `rays` rays (its round's shares taken).
  void drew(std::size_t i, std::uint32_t rays) { drawn_[i] = emitter_samples_for(rays); }
  // Ends the round: its samples are spent.
  void next_round() {
    open_.clear();
    light_.clear();
  }
  // Receiver i's emitted part of G over its `rays` rays.
  glm::dvec3 emitted(std::size_t i, std::uint32_t rays) const {
    return emitted_estimate(gathered_[i], rays, sampled_[i], drawn_[i]);
  }
  std::uint64_t traced() const { return batches_.traced(); }

 private:
  const Context& c_;
  const Emitters& em_;
  RTCIntersectContext ctx_[2];
  std::vector<std::uint8_t> open_;
  std::vector<glm::dvec3> light_;
  EmitterBatches batches_;
  std::vector<EmitterReceiver> receiver_;
  std::array<std::uint32_t, kBlock> drawn_{};
  std::array<glm::dvec3, kBlock> gathered_, sampled_;
  std::array<std::vector<std::int32_t>, kBlock> entry_;
};

// Lays the blocks' rays (`kept`, receiver after receiver in the order of
// c.order, `count` rays each) out receiver-major in `out` with offsets.
template <class BlockHits>
void lay_out_gather(const Context& c, std::size_t block, const std::vector<BlockHits>& kept,
                    const std::vector<std::uint32_t>& count, GatherHits& out) {
  const std::size_t n = c.rec.count;
  out.offsets.assign(n + 1, 0);
  for (std::size_t r = 0; r < n; ++r) out.offsets[r + 1] = out.offsets[r] + count[r];
  out.triangle.resize(out.offsets[n]);
  out.uv.resize(2 * out.offsets[n]);
  tbb::parallel_for(std::size_t(0), kept.size(), [&](std::size_t b) {
    std::size_t from = 0;
    for (std::size_t j = b * block; j < std::min(n, (b + 1) * block); ++j) {
      const std::uint32_t r = c.order[j];
      std::copy_n(kept[b].triangle.begin() + from, count[r], out.triangle.begin() + out.offsets[r]);
      std::copy_n(kept[b].uv.begin() + 2 * from, 2 * count[r], out.uv.begin() + 2 * out.offsets[r]);
      from += count[r];
    }
  });
}

// Where a receiver's round of gather rays that starts at ray k0 ends: the
// first round at `batch`; then its count doubles up to kMinPaired, and grows
// by kMinPaired from there, so that each count past it splits into whole
// nets (blocked_paired_variance) and a receiver stops within kMinPaired rays
// of the count it needs rather than up to twice it.
std::uint32_t gather_round_end(std::uint32_t k0, std::uint32_t batch) {
  if (k0 == 0) return batch;
  const std::uint64_t next = k0 < kMinPaired ? std::min<std::uint64_t>(2 * std::uint64_t(k0), kMinPaired)
                                             : (std::uint64_t(k0) / kMinPaired + 1) * kMinPaired;
  return std::uint32_t(std::min<std::uint64_t>(next, 0xffffffffu));
}

// Adaptive gathering (RayOptions::noise with a GatherEstimate): every
// receiver draws bounce_samples gather rays from the progressive sequence
// (rays/sampling.h), then more in rounds (gather_round_end), until the
// standard error of the
// light they bring back at the first bounce (estimate.value) is at most the
// bound or it has max_samples rays. Receivers in blocks of kBlock, in the
// order of c.order; each block's rays are kept per receiver, then laid out
// receiver-major with GatherHits::offsets. A receiver's rays and its stop
// depend only on its own samples. `error` gets each receiver's standard
// error; returns the rays traced.
std::uint64_t trace_gather_adaptive(const Context& c, RTCScene scene, const GatherEstimate& estimate, const Emitters* em,
                                    detail::ThrottledProgress& progress, GatherHits& out, std::vector<float>& error,
                                    std::uint64_t& emitter_rays) {
  constexpr std::size_t kBlock = RoundEmitters::kBlock;
  const std::size_t n = c.rec.count, blocks = (n + kBlock - 1) / kBlock;
  const std::uint32_t batch = std::uint32_t(c.opt.bounce_samples);
  const std::uint32_t cap = std::uint32_t(std::max(c.opt.bounce_samples, c.opt.max_samples));
  const auto bound = float(c.opt.noise);
  struct BlockHits {
    std::vector<std::uint32_t> triangle;  // the block's receivers' rays, receiver after receiver
    std::vector<float> uv;
  };
  std::vector<BlockHits> kept(blocks);
  std::vector<std::uint32_t> count(n, 0);
  error.assign(n, 0.0f);
  if (em) out.emitted.assign(3 * n, 0.0);
  std::atomic<std::uint64_t> traced{0}, traced_emitters{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const tbb::blocked_range<std::size_t>& range) {
    detail::FlushDenormals ftz;
    GatherContext ctx[2];
    init_gather_contexts(c, ctx);
    GatherHits round;  // one round's rays of the block's active receivers
    GatherBatches batches(c, scene, ctx, round);
    std::array<GatherOrigin, kBlock> origin;
    std::array<std::vector<std::uint32_t>, kBlock> triangle;
    std::array<std::vector<float>, kBlock> uv, value;  // per ray: the hit's (u, v), the light it brings back
    PairScratch scratch;
    std::optional<RoundEmitters> emitters;
    if (em) emitters.emplace(c, scene, *em);
    for (std::size_t b = range.begin(); b < range.end(); ++b) {
      const std::size_t j0 = b * kBlock, m = std::min(n, j0 + kBlock) - j0;
      // A round draws rays [drawn, until) of each active receiver, at entries
      // from `start` of `round` (gather_round_end).
      std::array<std::uint32_t, kBlock> start{}, drawn{}, until{};
      std::array<std::uint8_t, kBlock> active{};
      if (emitters) emitters->begin_block();
      for (std::size_t i = 0; i < m; ++i) {
        origin[i] = gather_origin(c, c.order[j0 + i]);
        triangle[i].clear();
        uv[i].clear();
        value[i].clear();
        active[i] = 1;
        if (emitters) emitters->start(i, c.order[j0 + i]);
      }
      for (bool any = true; any;) {
        // The round's gather rays.
        std::size_t total = 0;
        for (std::size_t i = 0; i < m; ++i) {
          if (!active[i]) continue;
          until[i] = std::min(cap, gather_round_end(drawn[i], batch));
          start[i] = std::uint32_t(total);
          total += until[i] - drawn[i];
        }
        round.triangle.assign(total, GatherHits::miss);
        round.uv.assign(2 * total, 0.0f);
        for (std::size_t i = 0; i < m; ++i) {
          if (!active[i]) continue;
          const Frame frame = hemisphere_frame(origin[i].rv);
          const Progressive seq(hash3(c.opt.seed, origin[i].rv.seed, 0xB0B0B0B0u));
          for (std::uint32_t k = drawn[i]; k < until[i]; ++k) {
            float u, v;
            seq.at(k, u, v);
            const glm::vec3 d = cosine_direction(frame, u, v);
            const float g_dot_d = glm::dot(origin[i].rv.g, d);
            gather_ray(c, origin[i], c.order[j0 + i], hemisphere_origin(origin[i].rv, g_dot_d), d, g_dot_d,
                       start[i] + (k - drawn[i]), batches);
          }
        }
        batches.flush();
        // Its emitter samples: those of the rays' count past the ones drawn.
        if (emitters) {
          for (std::size_t i = 0; i < m; ++i)
            if (active[i]) emitters->draw(i, until[i]);
          emitters->trace();
        }
        // What each ray brings back, and whether its receiver goes on.
        any = false;
        for (std::size_t i = 0; i < m; ++i) {
          if (!active[i]) continue;
          const std::uint32_t r = c.order[j0 + i];
          for (std::size_t e = start[i]; e < start[i] + (until[i] - drawn[i]); ++e) {
            const std::uint32_t hit = round.triangle[e];
            const float u = round.uv[2 * e], v = round.uv[2 * e + 1];
            float rgb[3];
            if (emitters) {
              const glm::dvec3 share = emitters->ray_share(i, drawn[i] + std::uint32_t(e - start[i]), hit, u, v);
              const double emitted[3] = {share.x, share.y, share.z};
              estimate.value(r, hit, u, v, emitted, rgb);
            } else {
              estimate.value(r, hit, u, v, nullptr, rgb);
            }
            value[i].insert(value[i].end(), rgb, rgb + 3);
            triangle[i].push_back(hit);
            uv[i].push_back(u);
            uv[i].push_back(v);
          }
          drawn[i] = until[i];
          if (emitters) emitters->drew(i, drawn[i]);
          error[r] = mean_standard_error(value[i].data(), drawn[i], scratch);
          active[i] = drawn[i] < cap && error[r] > bound;
          any |= active[i] != 0;
        }
        if (emitters) emitters->next_round();
      }
      // The block's receivers done: their rays kept, their emitted parts.
      BlockHits& keep = kept[b];
      for (std::size_t i = 0; i < m; ++i) {
        const std::uint32_t r = c.order[j0 + i];
        count[r] = drawn[i];
        if (!std::isfinite(error[r])) error[r] = 255.0f;  // one ray: no estimate of its error
        if (emitters) {
          const glm::dvec3 e = emitters->emitted(i, drawn[i]);
          for (int ch = 0; ch < 3; ++ch) out.emitted[3 * std::size_t(r) + ch] = e[ch];
        }
        keep.triangle.insert(keep.triangle.end(), triangle[i].begin(), triangle[i].end());
        keep.uv.insert(keep.uv.end(), uv[i].begin(), uv[i].end());
      }
      progress.add(std::uint64_t(m) * batch);
      progress.report(false);
    }
    traced += batches.traced();
    if (emitters) traced_emitters += emitters->traced();
  });
  emitter_rays = traced_emitters;
  lay_out_gather(c, kBlock, kept, count, out);
  return traced;
}

// The emitted light each receiver's gather arrives at (GatherHits::emitted),
// over its gather rays in `hits` and its emitter samples. Returns the shadow
// rays traced.
std::uint64_t trace_emitters(const Context& c, RTCScene scene, const Emitters& em, detail::ThrottledProgress& progress,
                             GatherHits& hits) {
  const std::size_t n = c.rec.count;
  hits.emitted.assign(3 * n, 0.0);
  std::atomic<std::uint64_t> traced{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& range) {
    detail::FlushDenormals ftz;
    RTCIntersectContext ctx[2];
    init_occlusion_contexts(ctx, false);
    std::vector<std::uint8_t> open;
    std::vector<glm::dvec3> light;  // per sample: what it brings where open
    EmitterBatches batches(c, scene, ctx, open);
    constexpr std::size_t kChunk = 16;  // receivers traced, then summed, together
    std::array<std::uint32_t, kChunk + 1> first;
    std::array<glm::dvec3, kChunk> gathered;
    for (std::size_t j0 = range.begin(); j0 < range.end(); j0 += kChunk) {
      const std::size_t m = std::min(range.end(), j0 + kChunk) - j0;
      open.clear();
      light.clear();
      std::uint64_t samples = 0;
      for (std::size_t i = 0; i < m; ++i) {
        const EmitterReceiver x(c, c.order[j0 + i]);
        const std::uint64_t e0 = hits.begin(x.r), e1 = hits.end(x.r);
        samples += e1 - e0;
        gathered[i] = glm::dvec3(0.0);
        for (std::uint64_t e = e0; e < e1; ++e)
          gathered[i] += gather_hit_emitted(c, em, x, hits.triangle[e], hits.uv[2 * e], hits.uv[2 * e + 1]);
        first[i] = std::uint32_t(light.size());
        for (std::uint32_t k = 0; k < emitter_samples_for(e1 - e0); ++k) emitter_sample(c, em, x, k, light, open, batches);
        first[i + 1] = std::uint32_t(light.size());
      }
      batches.flush();
      // Each receiver's open samples added in their order, so the sums do
      // not depend on how the rays were batched.
      for (std::size_t i = 0; i < m; ++i) {
        const std::uint32_t r = c.order[j0 + i];
        glm::dvec3 sampled(0.0);
        for (std::uint32_t s = first[i]; s < first[i + 1]; ++s)
          if (open[s]) sampled += light[s];
        const std::uint64_t rays = hits.end(r) - hits.begin(r);
        const glm::dvec3 e = emitted_estimate(gathered[i], rays, sampled, emitter_samples_for(rays));
        for (int ch = 0; ch < 3; ++ch) hits.emitted[3 * std::size_t(r) + ch] = e[ch];
      }
      progress.add(samples);
      progress.report(false);
    }
    traced += batches.traced();
  });
  return traced;
}

// ---------------------------------------------------------------------------
// Preparation

Status check_inputs(const Context& c) {
  const RayGeometry& g = c.geo;
  if (c.rec.count > 0 && ((!c.rec.source && !c.rec.positions) || !c.rec.normals)) return Status::error("rays: receivers without arrays");
  if (g.triangle_count > 0 && (!g.triangles || !g.positions)) return Status::error("rays: geometry without arrays");
  if (g.vertex_count >= 0xffffffffull || g.triangle_count >= 0x55555555ull)
    return Status::error("rays: the mesh is too large for 32-bit indices");
  if (c.rec.positions) {
    if (c.rec.count > 0 && !c.rec.faces) return Status::error("rays: receivers with positions but no faces");
    if (g.vertex_count + c.rec.count >= 0xffffffffull) return Status::error("rays: too many receivers for 32-bit ids");
    for (std::size_t i = 0; i < c.rec.count; ++i)
      if (c.rec.faces[i] >= g.triangle_count) return Status::error("rays: receiver face index out of range");
  } else {
    for (std::size_t i = 0; i < c.rec.count; ++i)
      if (c.rec.source[i] >= g.vertex_count) return Status::error("rays: receiver source index out of range");
  }
  for (std::size_t i = 0; i < 3 * g.triangle_count; ++i)
    if (g.triangles[i] >= g.vertex_count) return Status::error("rays: triangle index out of range");
  if (c.opt.shadow_samples < 1) return Status::error("rays: shadow_samples must be >= 1");
  if (c.opt.ao_samples < 0) return Status::error("rays: ao_samples must be >= 0");
  if (c.opt.bounces < 0) return Status::error("rays: bounces must be >= 0");
  if (!(c.opt.noise >= 0.0) || !std::isfinite(c.opt.noise)) return Status::error("rays: noise must be a finite number >= 0");
  if (c.opt.noise > 0.0 && c.opt.max_samples < 1) return Status::error("rays: max_samples must be >= 1");
  if (c.opt.bounces > 0 && c.opt.bounce_samples < 1) return Status::error("rays: bounce_samples must be >= 1");
  if (std::isnan(c.opt.ao_distance)) return Status::error("rays: ao_distance is NaN");
  if (c.weights) {
    const auto valid = [](const float* w, std::size_t count) {
      for (std::size_t i = 0; i < count; ++i)
        if (!(w[i] >= 0.0f) || !std::isfinite(w[i])) return false;
      return true;
    };
    if ((c.weights->ao && !valid(c.weights->ao, c.rec.count)) ||
        (c.weights->light && !valid(c.weights->light, c.rec.count * c.lighting.lights.size())))
      return Status::error("rays: a noise weight is negative or not finite");
  }
  return Status::success();
}

Status prepare_context(Context& c) {
  if (Status s = check_inputs(c); !s) return s;
  const RayGeometry& g = c.geo;
  glm::vec3 lo(kInf), hi(-kInf);
  for (std::size_t v = 0; v < g.vertex_count; ++v) {
    lo = glm::min(lo, c.position(std::uint32_t(v)));
    hi = glm::max(hi, c.position(std::uint32_t(v)));
  }
  c.diag = g.vertex_count ? glm::length(hi - lo) : 0.0f;
  c.ao_distance = c.opt.ao_distance > 0.0 ? float(c.opt.ao_distance) : 0.1f * c.diag;
  c.two_side = c.lighting.scene->light_model.two_side;
  c.modelview_identity = c.lighting.modelview_identity;
  c.modelview = c.lighting.modelview;
  weld_positions(c);
  geometric_normals(c);
  filter_thresholds(c);
  prepare_lights(c);
  if (g.vertex_count) order_receivers(c, lo, hi);
  else {
    c.order.resize(c.rec.count);
    std::iota(c.order.begin(), c.order.end(), 0u);
  }
  return Status::success();
}

// Samples each pass will take (every sample is one ray, or a sample that
// reaches the light without one).
std::uint64_t count_samples(const Context& c, RayPass pass) {
  if (pass == RayPass::ao) return std::uint64_t(c.opt.ao_samples) * c.rec.count;
  if (c.lights.empty()) return 0;
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, c.rec.count, 4096), std::uint64_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::uint64_t acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const glm::vec3 p = c.receiver_position(i);
          const glm::vec3 n = c.receiver_normal(i);
          for (const ShadowLight& light : c.lights)
            if (light_applies(c, light, p, n)) acc += std::uint64_t(light.samples);
        }
        return acc;
      },
      [](std::uint64_t a, std::uint64_t b) { return a + b; });
}

// The occluders' BVH. The filter is given per call (context filter), only to
// the rays that may meet the faces around their vertex; it reads the corner
// ids through the geometry's user pointer.
Status build_scene(const Context& c, detail::EmbreeScene& es) {
  detail::EmbreeMesh mesh;
  mesh.positions = c.geo.positions;
  mesh.vertex_count = c.geo.vertex_count;
  mesh.triangles = c.geo.triangles;
  mesh.triangle_count = c.geo.triangle_count;
  mesh.user_data = const_cast<std::uint32_t*>(c.corner_id.data());
  detail::EmbreeBuild how;
  how.flags = RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
  return es.build(mesh, how);
}

// ---------------------------------------------------------------------------
// The passes

// Progress for RayOptions::progress (base/progress.h).
detail::ThrottledProgress ray_progress(const RayOptions& opt, Clock::time_point start, std::uint64_t total) {
  detail::ThrottledProgress::Report report;
  if (opt.progress)
    report = [&opt](std::uint64_t done, std::uint64_t all, double elapsed_s) {
      opt.progress(RayProgress{done, all, elapsed_s});
    };
  return detail::ThrottledProgress(std::move(report), start, total);
}

// Traces one pass over every receiver in parallel; returns the rays traced.
// `samples_per_receiver` (about) sizes the tasks.
std::uint64_t trace_pass(const Context& c, RTCScene scene, RayPass pass, std::size_t samples_per_receiver,
                         detail::ThrottledProgress& progress, float* vis_out, float* ao_out) {
  const std::size_t n = c.rec.count;
  const std::size_t grain = std::max<std::size_t>(16, 8192 / std::max<std::size_t>(1, samples_per_receiver));
  // Shadow rays of neighbouring vertices toward one light are coherent and
  // Embree's packet traversal of streams pays for them (measured: about
  // 1.5x on the conference room); AO directions are not, so AO rays go
  // through the incoherent stream path (groups of up to 64 rays of one
  // octant), which traces them faster than single rays or packets
  // (docs/speed.md, AO on the Armadillo).
  const bool coherent = pass == RayPass::shadows && c.opt.coherent_order;
  std::atomic<std::uint64_t> traced{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain), [&](const tbb::blocked_range<std::size_t>& r) {
    detail::FlushDenormals ftz;  // Embree's advice while tracing
    RTCIntersectContext ctx[2];
    init_occlusion_contexts(ctx, coherent);
    auto trace = [&](RTCRay* rays, unsigned m, bool filtered) {
      rtcOccluded1M(scene, &ctx[filtered ? 1 : 0], rays, m, sizeof(RTCRay));
    };
    // Sub-ranges of about 2^15 samples so that progress moves smoothly.
    const std::size_t step = std::max<std::size_t>(64, 32768 / std::max<std::size_t>(1, samples_per_receiver));
    for (std::size_t j = r.begin(); j < r.end(); j += step) {
      std::uint64_t samples = 0;
      traced += run_range(c, pass, j, std::min(r.end(), j + step), trace, vis_out, ao_out, samples);
      progress.add(samples);
      progress.report(false);
    }
  });
  return traced;
}

// The quantiles of the adaptive AO's standard errors (nearest rank).
NoiseStats noise_stats(std::vector<float> errors) {
  NoiseStats s;
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  const auto at = [&](double q) { return errors[std::min(errors.size() - 1, std::size_t(q * double(errors.size())))]; };
  s.p50 = at(0.5);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  s.max = errors.back();
  return s;
}

}  // namespace

Status compute_visibility(const RayGeometry& geometry, const RayReceivers& receivers, const PreparedLighting& lighting,
                          const RayOptions& options, std::vector<float>& light_visibility, std::vector<float>& ao,
                          RayStats* stats, GatherHits* gather, const GatherEstimate* estimate,
                          const GatherEmission* emission, const NoiseWeights* weights) {
  light_visibility.clear();
  ao.clear();
  if (gather) *gather = GatherHits{};
  RayStats st;
  const auto t_start = Clock::now();
  Context c(geometry, receivers, lighting, options);
  c.weights = weights;
  if (Status s = prepare_context(c); !s) return s;
  const std::size_t n = receivers.count, nl = lighting.lights.size();
  if (!c.lights.empty()) light_visibility.assign(n * nl, 1.0f);
  if (options.ao_samples > 0) ao.assign(n, 1.0f);
  std::vector<float> ao_error;
  if (options.ao_samples > 0 && options.noise > 0.0) {
    ao_error.assign(n, 0.0f);
    c.ao_error = &ao_error;
  }
  std::vector<float> shadow_error;
  if (options.noise > 0.0 && !c.lights.empty()) {
    shadow_error.assign(n * c.lights.size(), -1.0f);
    c.shadow_error = &shadow_error;
  }
  const bool gathers = gather && options.bounces > 0;
  const bool adaptive_gather =
      gathers && options.noise > 0.0 && estimate && estimate->value && geometry.triangle_count > 0;
  if (gathers) {
    gather->samples = options.bounce_samples;
    if (adaptive_gather) {
      gather->offsets.assign(n + 1, 0);  // every receiver without rays until traced
    } else {
      gather->triangle.assign(n * std::size_t(options.bounce_samples), GatherHits::miss);
      gather->uv.assign(2 * gather->triangle.size(), 0.0f);
    }
  }

  const std::uint64_t shadow_samples = count_samples(c, RayPass::shadows);
  const std::uint64_t ao_samples = count_samples(c, RayPass::ao);
  const std::uint64_t gather_samples = gathers ? std::uint64_t(options.bounce_samples) * n : 0;
  if (gathers && emission && (!emission->front || !emission->back || !emission->emission))
    return Status::error("rays: emission without arrays");
  if (gathers && emission)
    for (const std::uint32_t* side : {emission->front, emission->back})
      for (std::size_t i = 0; i < 3 * geometry.triangle_count; ++i)
        if (side[i] != GatherEmission::kNoSide && side[i] >= emission->vertex_count)
          return Status::error("rays: emission vertex index out of range");
  const Emitters emitters = gathers && emission ? emitters_of(c, *emission) : Emitters{};
  const std::uint64_t emitter_samples = emitters.empty() ? 0 : gather_samples;
  const std::uint64_t total = shadow_samples + ao_samples + gather_samples + emitter_samples;
  if (total == 0 || geometry.triangle_count == 0) {  // nothing can occlude, or nothing to trace
    if (stats) *stats = st;
    return Status::success();
  }

  auto t0 = Clock::now();
  detail::EmbreeScene es;
  if (Status s = build_scene(c, es); !s) return s;
  st.bvh_built = true;
  st.build_s = seconds_since(t0);

  detail::ThrottledProgress progress = ray_progress(options, t_start, total);
  for (RayPass pass : {RayPass::shadows, RayPass::ao}) {
    if ((pass == RayPass::shadows ? shadow_samples : ao_samples) == 0) continue;
    t0 = Clock::now();
    const std::size_t per_receiver = pass == RayPass::ao ? std::size_t(options.ao_samples)
                                                         : std::max<std::size_t>(1, shadow_samples / std::max<std::size_t>(1, n));
    const std::uint64_t traced =
        trace_pass(c, es.scene(), pass, per_receiver, progress, light_visibility.data(), ao.data());
    (pass == RayPass::shadows ? st.shadow_rays : st.ao_rays) = traced;
    (pass == RayPass::shadows ? st.shadow_s : st.ao_s) = seconds_since(t0);
    if (Status s = es.status("tracing rays"); !s) return s;
  }
  if (c.ao_error && st.ao_rays) st.ao_noise = noise_stats(ao_error);
  if (c.shadow_error) {
    std::vector<float> reached;
    for (float e : shadow_error)
      if (e >= 0.0f) reached.push_back(e);
    if (!reached.empty()) st.shadow_noise = noise_stats(std::move(reached));
  }
  if (gather_samples) {
    t0 = Clock::now();
    if (adaptive_gather) {
      if (estimate->prepare)
        if (Status s = estimate->prepare(); !s) return s;
      std::vector<float> gather_error;
      st.gather_rays = trace_gather_adaptive(c, es.scene(), *estimate, emitters.empty() ? nullptr : &emitters, progress,
                                             *gather, gather_error, st.emitter_rays);
      st.gather_noise = noise_stats(std::move(gather_error));
    } else {
      st.gather_rays = trace_gather(c, es.scene(), progress, *gather);
      if (!emitters.empty()) st.emitter_rays = trace_emitters(c, es.scene(), emitters, progress, *gather);
    }
    st.gather_s = seconds_since(t0);
    if (Status s = es.status("tracing rays"); !s) return s;
  }
  progress.report(true);
  if (stats) *stats = st;
  return Status::success();
}

Status generate_rays(const RayGeometry& geometry, const RayReceivers& receivers, const PreparedLighting& lighting,
                     const RayOptions& options, RayPass pass, std::vector<Ray>& out) {
  out.clear();
  Context c(geometry, receivers, lighting, options);
  if (Status s = prepare_context(c); !s) return s;
  std::vector<float> vis(receivers.count * lighting.lights.size()), ao(receivers.count);
  auto collect = [&](RTCRay* rays, unsigned m, bool) {
    for (unsigned i = 0; i < m; ++i) {
      const RTCRay& r = rays[i];
      out.push_back(Ray{{r.org_x, r.org_y, r.org_z}, r.tnear, {r.dir_x, r.dir_y, r.dir_z}, r.tfar, r.id});
    }
  };
  if (pass == RayPass::ao && options.ao_samples == 0) return Status::success();
  std::uint64_t samples = 0;
  run_range(c, pass, 0, receivers.count, collect, vis.data(), ao.data(), samples);
  return Status::success();
}

}  // namespace litbake

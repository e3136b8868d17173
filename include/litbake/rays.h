// litbake/rays.h: ray-traced visibility for the bake (Embree 3): hard and soft
// shadows and ambient occlusion, as the factors the lighting kernel takes
// (VertexArrays::light_visibility and ::ambient_occlusion in lighting.h).
//
// Spaces and units: everything here is in the mesh's own space (the space of
// Mesh::positions). Lights are mapped from their own space to mesh space with
// inverse(scene.modelview) * light modelview; visibility is a property of
// lines and segments, which an invertible affine modelview preserves, so
// tracing in mesh space gives the same answer as tracing in eye space.
//
// What is computed, per receiver (an output vertex: a mesh vertex, or a face
// corner in flat shading):
//   * light_visibility[i * lights + l] in [0, 1], for the scene's lights in
//     order. A light that does not cast shadows (Light::cast_shadows false)
//     gets 1. A point (or directional) light casts one ray: toward its
//     position, stopping at the light, or along its direction for a
//     directional light. A light with a size (Light::area) casts
//     `shadow_samples` stratified rays toward points of its shape (a sphere is
//     sampled uniformly over the solid angle it subtends, a disk and a
//     rectangle uniformly over their area, a directional light's disk
//     uniformly over its cone of directions); the visibility is the fraction
//     of rays that reach it. Rays are skipped (visibility 1) where the light
//     cannot contribute: n . L <= 0 at the receiver (one-sided lighting; with
//     two-sided lighting only n . L == 0), lights with black diffuse and
//     specular, receivers inside a sphere light.
//     The kernel scales the light's diffuse and specular by it and keeps the
//     ambient term: OpenGL's ambient is not directional, so a shadowed light
//     still lights the vertex with its ambient (and nothing else).
//   * ao[i] in [0, 1]: the cosine-weighted fraction of the hemisphere around
//     the receiver's (front) normal that is open up to `ao_distance`
//     (`ao_samples` stratified rays). The kernel multiplies the ambient terms
//     (the global one and each light's) by it.
//
// Robustness: every ray starts at the vertex moved along the vertex's
// geometric normal (the angle-weighted normal of all faces that touch its
// position, so unwelded seams count too), to the side the ray leaves by, by
// 2^-19 * (max |coordinate| of the vertex) + 2^-21 * (mesh bounding-box
// diagonal): a multiple of the float spacing at the vertex plus a multiple of
// the precision of the mesh's own intersection arithmetic, never a fixed
// epsilon. Hits on the faces touching the vertex's position are ignored
// (an Embree occlusion filter, given only to the rays whose direction is not
// above all those faces' planes): a ray from a vertex can meet a plane through
// that vertex only at the vertex, so such hits are always rounding artefacts;
// this is what keeps vertices at the shadow terminator of coarse smooth meshes
// lit and thin one-sided sheets from shadowing their own back side.
//
// Determinism: the sample pattern of a receiver depends only on the seed, its
// vertex and the light, never on threads or scheduling; the result is the
// same for any thread count and run.
#pragma once

#include <litbake/lighting.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// The occluders: a triangle mesh (any triangles, degenerate ones included).
struct RayGeometry {
  const float* positions = nullptr;          // 3 * vertex_count
  std::size_t vertex_count = 0;
  const std::uint32_t* triangles = nullptr;  // 3 * triangle_count, indices < vertex_count
  std::size_t triangle_count = 0;
};

// The points rays start from: `count` receivers, each a vertex of the geometry
// with its shading normal (the normal the kernel lights it with).
struct RayReceivers {
  const std::uint32_t* source = nullptr;  // count: the geometry vertex of each receiver
  const float* normals = nullptr;         // 3 * count, mesh space (need not be unit)
  std::size_t count = 0;
  // Receivers inside triangles instead of at vertices (the surface-error
  // samples, surface_error.h): with `positions` set, receiver i is the point
  // positions[3i..3i+2] inside geometry triangle faces[i], and `source` is
  // unused. Its rays start off that face's plane (along its unit normal, by
  // the same offset as a vertex's) and no hit is filtered: a ray from a point
  // strictly inside a face meets the face's plane only at that point. Its
  // sample patterns are seeded with vertex_count + i.
  const float* positions = nullptr;       // 3 * count or null
  const std::uint32_t* faces = nullptr;   // count, with positions
};

struct RayProgress {
  std::uint64_t rays_done = 0;
  std::uint64_t rays_total = 0;
  double elapsed_s = 0.0;  // since the start of the tracing (BVH build included)
};

struct RayOptions {
  bool shadows = false;         // trace shadow rays for the lights that cast shadows
  int shadow_samples = 16;      // rays per receiver for a light with a size (>= 1)
  int ao_samples = 0;           // ambient occlusion rays per receiver; 0 = no AO
  double ao_distance = 0.0;     // AO ray length (mesh units); <= 0: 10% of the bounding-box diagonal; may be +inf
  std::uint32_t seed = 0;       // fixes every sample pattern
  bool coherent_order = true;   // trace receivers in Morton order of their positions (faster; same result)
  // Diffuse inter-reflection (docs/lighting-model.md, "Bounces"): the bake
  // gathers `bounces` bounces of diffuse light from `bounce_samples`
  // cosine-weighted rays per receiver, traced once (compute_visibility's
  // `gather`) and reused by every bounce. 0: no bounce light, no gather rays.
  int bounces = 0;
  int bounce_samples = 64;
  // Adaptive sampling to a noise bound (docs/shadows-and-ao.md, "Adaptive
  // sampling"): with noise > 0, each receiver draws its AO rays ao_samples at
  // a time, and its shadow rays toward each light with a size that light's
  // samples at a time, from a progressive low-discrepancy sequence (Sobol's
  // first two dimensions, Owen-scrambled per receiver and light) and stops
  // once the standard error of the fraction they estimate (the AO factor,
  // the light's visibility), in 8-bit steps of colour (255 times the
  // fraction's times its NoiseWeights weight; 255 times the fraction's
  // without weights), is at most `noise`, or at max_samples rays (AO and
  // each light apart). With
  // bounces and a GatherEstimate (compute_visibility), each receiver's
  // gather rays too, bounce_samples at a time, until the standard error of
  // the first bounce's light they gather is at most `noise` in 8-bit steps
  // of each of R, G and B, or max_samples rays. 0: fixed counts.
  double noise = 0.0;
  int max_samples = 1024;
  // Called from a worker thread, never concurrently, about 10 times a second
  // and once at the end (rays_done == rays_total). Not called when no ray is traced.
  std::function<void(const RayProgress&)> progress;
};

// The standard errors adaptive sampling reached (RayOptions::noise), over
// the receivers (for shadows, the receivers and lights with a size), in
// 8-bit steps.
struct NoiseStats {
  float p50 = 0.0f, p90 = 0.0f, p99 = 0.0f, max = 0.0f;
  bool operator==(const NoiseStats&) const = default;
};

struct RayStats {
  std::uint64_t shadow_rays = 0, ao_rays = 0, gather_rays = 0;
  std::uint64_t emitter_rays = 0;  // the shadow rays of the emitter samples (GatherEmission)
  std::optional<NoiseStats> ao_noise;      // with RayOptions::noise and AO
  std::optional<NoiseStats> shadow_noise;  // with RayOptions::noise and shadows of lights with a size
  std::optional<NoiseStats> gather_noise;  // with RayOptions::noise and adaptive gathering
  bool bvh_built = false;
  double build_s = 0.0, shadow_s = 0.0, ao_s = 0.0, gather_s = 0.0;  // wall seconds
};

// Where the bounce-gather rays land: `samples` rays per receiver, drawn
// cosine-weighted over the hemisphere of its shading normal (the AO rays'
// distribution, with patterns of their own) and traced to their closest hit
// at any distance, hits on the faces touching the receiver's position
// ignored as for every ray here. Receiver-major: ray k of receiver r is
// entry r * samples + k; with adaptive gathering (offsets not empty) the
// receivers' counts differ and its rays are entries offsets[r] to
// offsets[r + 1] - 1.
struct GatherHits {
  static constexpr std::uint32_t miss = 0xffffffffu;  // the ray hit nothing
  static constexpr std::uint32_t back = 0x80000000u;  // set: it hit the triangle's back (clockwise as it sees it)
  int samples = 0;                       // rays per receiver; adaptive: the first round's
  std::vector<std::uint64_t> offsets;    // adaptive: receivers + 1 entries, from 0
  std::size_t receivers() const { return !offsets.empty() ? offsets.size() - 1 : samples > 0 ? triangle.size() / std::size_t(samples) : 0; }
  std::uint64_t begin(std::size_t r) const { return !offsets.empty() ? offsets[r] : std::uint64_t(r) * std::uint64_t(samples); }
  std::uint64_t end(std::size_t r) const { return !offsets.empty() ? offsets[r + 1] : std::uint64_t(r + 1) * std::uint64_t(samples); }
  std::vector<std::uint32_t> triangle;  // the geometry triangle hit, with `back`; or miss
  // 2 per ray: the hit's barycentric weights of the triangle's corners 1
  // and 2 (corner 0's is 1 - u - v); 0 for a miss.
  std::vector<float> uv;
  // Where the emitting triangles are sampled directly (GatherEmission): 3
  // per receiver, the emitted light its gather arrives at, its gather rays'
  // and its emitter samples' shares by the balance heuristic; its rays then
  // bring back only the light the hit side does not emit. Empty: the rays
  // bring back all of it.
  std::vector<double> emitted;
};

// What the surfaces emit, for sampling the emitting triangles directly in
// the bounce gathering (next event estimation with multiple importance
// sampling; docs/lighting-model.md, "Bounces"): for every two gather rays a
// receiver draws a point on an emitting triangle, with a probability in
// proportion to the triangle's area times its brightest corner, and traces a
// shadow ray toward it. Only where the emitting triangles cover at most a quarter
// of the geometry's area: where they cover more, the gather rays find them
// often (inside a closed emitting sphere, every ray does, exactly).
struct GatherEmission {
  static constexpr std::uint32_t kNoSide = 0xffffffffu;
  // 3 per geometry triangle: the vertices whose light leaves corner k of
  // its front (counter-clockwise) and back side, or kNoSide where no vertex
  // lights that side.
  const std::uint32_t* front = nullptr;
  const std::uint32_t* back = nullptr;
  const double* emission = nullptr;  // 3 per vertex of front and back: the RGB it emits
  std::size_t vertex_count = 0;
};

// What adaptive gathering (RayOptions::noise with bounces) measures its
// noise on: the light one gather ray brings back to its receiver at the
// first bounce, the receiver's diffuse reflectance times the light leaving
// the point hit (or the environment), RGB in [0, 1] units.
struct GatherEstimate {
  // Called once, after the shadow and AO passes have written their results
  // (light_visibility and ao) and before the first gather ray; an error
  // stops compute_visibility with it.
  std::function<Status()> prepare;
  // The RGB a ray of `receiver` brings back that hit `triangle` (with
  // GatherHits::back; or GatherHits::miss) at barycentrics (u, v). With
  // `emitted` (the emitters sampled, GatherEmission), the ray's share of the
  // emitted light (RGB, light leaving a surface): the value is then the
  // reflectance times the light leaving the hit less what it emits, plus
  // `emitted`. Called from several threads at once.
  std::function<void(std::uint32_t receiver, std::uint32_t triangle, float u, float v, const double* emitted,
                     float rgb[3])>
      value;
};

// The shadow rays a receiver draws toward light `l` (per round, with a
// noise bound): one for a point light, whose one ray is exact, else
// options.shadow_samples (at least 1). Adaptive sampling draws more than one
// round only where this is above 1.
inline int shadow_samples_for(const Light& l, const RayOptions& options) {
  return l.area.shape == LightShape::point ? 1 : (options.shadow_samples > 1 ? options.shadow_samples : 1);
}

// What a unit of each fraction the rays estimate moves a receiver's colour
// by (compute_visibility's `weights`), in colour units (1: the whole range of
// a channel), at least 0: the largest over R, G and B of the terms the AO
// factor or a light's visibility scales (docs/shadows-and-ao.md, "Adaptive
// sampling"). With RayOptions::noise, adaptive sampling bounds the
// fraction's standard error times this weight, the colour's; a receiver
// whose colour a fraction does not change stops after its first round.
// `ao`: one per receiver; `light`: receivers * lighting.lights.size(), at
// r * lights + l. Null: weight 1, the fraction's own standard error.
struct NoiseWeights {
  const float* ao = nullptr;
  const float* light = nullptr;
};

// Computes the visibility factors above. `light_visibility` is left empty when
// shadows are off or no light casts them, `ao` when ao_samples is 0; otherwise
// they hold count * lighting.lights.size() and count floats. With `gather`
// and options.bounces > 0 it also gets the bounce-gather hits
// (bounce_samples per receiver; every ray a miss where the geometry has no
// triangle), else it is left empty; with options.noise > 0 and `estimate`
// too, the gathering is adaptive (RayOptions::noise; GatherHits::offsets);
// with `emission` where its emitters qualify, the emitting triangles are
// sampled too (GatherHits::emitted). With `weights`, adaptive AO and soft
// shadows bound the colour's standard error (NoiseWeights); a weight that is
// negative or not finite is an error.
// The BVH is built only if at least one ray has to be traced. Embree errors
// (device, build, memory) are returned as errors.
Status compute_visibility(const RayGeometry& geometry, const RayReceivers& receivers,
                          const PreparedLighting& lighting, const RayOptions& options,
                          std::vector<float>& light_visibility, std::vector<float>& ao,
                          RayStats* stats = nullptr, GatherHits* gather = nullptr,
                          const GatherEstimate* estimate = nullptr, const GatherEmission* emission = nullptr,
                          const NoiseWeights* weights = nullptr);

#pragma GCC visibility pop
}  // namespace litbake

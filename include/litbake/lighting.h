// litbake/lighting.h: OpenGL 2.1 fixed-function lighting (section 2.14.1) on
// vertex arrays.
//
// The kernel knows neither meshes nor rays: positions and normals (mesh space)
// and optional per-vertex colours come in as contiguous arrays, one colour per
// vertex comes out. prepare_lighting() does everything that depends only on
// the scene (eye-space lights, the normal matrix, which terms can be skipped)
// once; shade_vertices() then runs over the arrays.
//
// Which side a vertex shows with two-sided lighting (Side::facing): the side
// whose normal faces the viewer. With an infinite viewer the view direction is
// +z in eye space (OpenGL's orthographic convention, and the direction the
// infinite-viewer half vector uses); with GL_LIGHT_MODEL_LOCAL_VIEWER it is
// the vector from the vertex to the eye at the origin. A vertex whose
// eye-space normal points away from the viewer (n . view < 0) gets the back
// material and the negated normal, as OpenGL does for a back-facing polygon.
#pragma once

#include <litbake/scene.h>
#include <litbake/status.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// One light in eye space, with the per-scene decisions about which parts of the
// equation it needs.
struct EyeLight {
  glm::vec4 position{0, 0, 1, 0};   // eye space; w is 0 or 1 (divided through)
  glm::vec3 direction{0, 0, 1};     // unit VP for directional lights
  glm::vec3 spot_direction{0, 0, -1};  // unit, eye space
  float spot_cos_cutoff = -1.0f;    // cos(spot_cutoff)
  float spot_exponent = 0.0f;
  float k0 = 1.0f, k1 = 0.0f, k2 = 0.0f;
  glm::vec4 ambient{0, 0, 0, 1}, diffuse{0, 0, 0, 1}, specular{0, 0, 0, 1};
  bool directional = true;   // w == 0
  bool spot = false;         // spot_cutoff != 180
  bool attenuated = false;   // positional and (k0, k1, k2) != (1, 0, 0)
  bool directional_spot_constant = false;  // directional spotlight: spot factor is one number
  float constant_spot = 1.0f;              // that number
};

struct PreparedLighting {
  // The scene it was prepared from, not a copy: the kernels and the rays read
  // its materials' defaults, light model and lights through it, so that scene
  // must outlive this object (and stay unchanged while it is used).
  const Scene* scene = nullptr;
  glm::mat4 modelview{1.0f};
  glm::mat3 normal_matrix{1.0f};     // inverse transpose of the modelview's upper 3x3
  bool modelview_identity = true;
  std::vector<EyeLight> lights;
};

// Builds the eye-space lighting state for `scene`, which `out` refers to
// (PreparedLighting::scene): the scene must outlive `out`. Fails with a
// message for a modelview (scene or per light) whose upper 3x3 is singular or
// non-finite. A temporary scene would not outlive it, so it is refused at
// compile time.
Status prepare_lighting(const Scene& scene, PreparedLighting& out);
Status prepare_lighting(const Scene&& scene, PreparedLighting& out) = delete;

enum class Side { front, back, facing };

// How shade_vertices evaluates the equation (run time against error; the
// figures are in docs/speed.md and bench/bench_kernel.cpp --variants).
//   exact_float:      SIMD single precision (Highway, runtime dispatch to the
//                     widest vector unit) with IEEE sqrt and division and an
//                     accurate exp(log) pow; within 3e-5 of the double
//                     reference, as the scalar kernel. The default.
//   double_precision: the same SIMD kernel in double, with eye-space lights and
//                     matrices recomputed in double from the scene; matches the
//                     double reference to ~1e-12 before the final float store.
//   fast_float:       single precision with the hardware's approximate
//                     reciprocal square root and reciprocal (12-14 bits) and a
//                     short polynomial pow: fastest, errors ~1e-3 (see docs/speed.md).
//   scalar_float:     single precision one vertex at a time, without SIMD: the
//                     baseline the SIMD variants are measured against, and the
//                     kernel that shades the vertices they hand back (zero or
//                     non-finite lengths to normalize, non-finite input).
enum class KernelVariant { exact_float, double_precision, fast_float, scalar_float };

// "exact", "double", "fast", "scalar".
const char* kernel_variant_name(KernelVariant v);
bool parse_kernel_variant(const std::string& name, KernelVariant& out);

// What VertexArrays::ambient_occlusion scales. `ambient`: the ambient terms
// (the light model's and each light's), as an OpenGL program multiplying its
// ambient by an occlusion factor would. `full`: the whole lit colour, every
// RGB channel of the primary and the secondary colour before any clamping
// (ao * c, emission included); alpha is never scaled. `automatic`: a bake's
// default (BakeOptions::ao_mode), which the bake turns into one of the two
// (ao_mode_for, options.h) before it shades; the kernels read it as ambient.
enum class AoMode { automatic, ambient, full };

struct ShadeOptions {
  Side side = Side::facing;  // without two-sided lighting every vertex shows the front
  bool clamp = true;         // OpenGL's clamp to [0, 1]; false keeps HDR values
  KernelVariant variant = KernelVariant::exact_float;
  AoMode ao_mode = AoMode::ambient;
};

// Vertex arrays in mesh space. `colors` (RGBA, 4 per vertex) feeds
// GL_COLOR_MATERIAL; without it the current colour is OpenGL's default
// (1, 1, 1, 1). `count` vertices are read from each array.
struct VertexArrays {
  const float* positions = nullptr;  // 3 * count
  const float* normals = nullptr;    // 3 * count
  const float* colors = nullptr;     // 4 * count or null
  std::size_t count = 0;
  // Ray-traced visibility (litbake extensions, see rays.h); null = fully visible.
  // light_visibility[i * lights + l] in [0, 1] scales light l's diffuse and
  // specular terms at vertex i (a shadowed light keeps its ambient term, as
  // OpenGL's ambient is not directional). ambient_occlusion[i] in [0, 1]
  // scales the ambient terms (global and per light), or the whole colour
  // with AoMode::full (ShadeOptions::ao_mode).
  const float* light_visibility = nullptr;  // count * lights or null
  const float* ambient_occlusion = nullptr; // count or null
};

// Lights `in.count` vertices with `front` / `back` materials and writes RGBA
// (4 floats per vertex) to `out_rgba`.
// With GL_SEPARATE_SPECULAR_COLOR: if `out_secondary` is null, the written
// colour is the colour sum OpenGL forms after texturing,
// clamp(clamp(primary) + clamp(secondary)); if it is not null, the primary
// colour goes to out_rgba and the secondary (alpha 0) to out_secondary.
// Output is always finite (NaN becomes 0; +-Inf clamps).
void shade_vertices(const PreparedLighting& lighting, const Material& front, const Material& back,
                    const VertexArrays& in, const ShadeOptions& options, float* out_rgba,
                    float* out_secondary = nullptr);

// Quantization used by every 8-bit writer: round(255 * clamp(c, 0, 1)).
inline std::uint8_t quantize_unorm8(float c) {
  c = c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f;  // also maps NaN to 0
  return static_cast<std::uint8_t>(c * 255.0f + 0.5f);
}

#pragma GCC visibility pop
}  // namespace litbake

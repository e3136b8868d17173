// litbake/scene.h: the lighting state, mirroring OpenGL 2.1's fixed-function state.
//
// Every member is initialised to OpenGL's default (OpenGL 2.1 tables 6.10-6.12,
// summarised in docs/lighting-model.md), so a default-constructed Scene *is*
// OpenGL's initial lighting state with no light enabled; default_scene() adds
// light 0 as OpenGL defines it (white diffuse and specular).
//
// Coordinate spaces: light positions, spot directions, mesh positions and
// normals are given in the mesh's own space. `modelview` maps them to eye space,
// exactly like an OpenGL program that loads the view matrix before calling
// glLightfv(GL_POSITION) and draws the mesh with it. A light may carry its own
// `modelview` (the matrix current when its GL_POSITION / GL_SPOT_DIRECTION were
// set); without one it uses the scene's.
#pragma once

#include <litbake/status.h>

#include <glm/glm.hpp>

#include <optional>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// True if a colour's red, green or blue is not zero: a term with an all-zero
// RGB contributes nothing to the lit colour (alpha is not lit). The one
// definition the lighting plan, the ray tracer and the kernels use to skip work.
inline bool rgb_nonzero(const glm::vec4& c) { return c.x != 0.0f || c.y != 0.0f || c.z != 0.0f; }

// glMaterial: one side's material (GL_FRONT or GL_BACK).
struct Material {
  glm::vec4 ambient{0.2f, 0.2f, 0.2f, 1.0f};
  glm::vec4 diffuse{0.8f, 0.8f, 0.8f, 1.0f};
  glm::vec4 specular{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 emission{0.0f, 0.0f, 0.0f, 1.0f};
  float shininess = 0.0f;  // GL_SHININESS, [0, 128]
};

// A light's size for soft shadows (litbake extension, see rays.h). `point`
// (the default) casts hard shadows. Sizes are in the light's own space, the
// space its position is given in, and the shape is centred on that position.
// Only the shadows use the size: OpenGL's lighting terms still come from the
// light's position, scaled by the fraction of the shape a vertex sees.
enum class LightShape { point, sphere, disk, rectangle };
struct LightArea {
  LightShape shape = LightShape::point;
  float radius = 0.0f;          // sphere, disk (> 0)
  glm::vec3 normal{0, 0, -1};   // disk: the direction it faces (default: the light's spot_direction)
  glm::vec3 u{0.0f}, v{0.0f};   // rectangle: its two full edge vectors (non-zero, not parallel)
  float angle = 0.0f;           // directional light (sphere or disk): angular radius, degrees in (0, 90)
};

// glLight: defaults are those of lights 1..7 (black diffuse and specular);
// Light::light0() gives GL_LIGHT0's white diffuse and specular.
struct Light {
  glm::vec4 position{0.0f, 0.0f, 1.0f, 0.0f};  // w == 0: directional
  glm::vec4 ambient{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 diffuse{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec4 specular{0.0f, 0.0f, 0.0f, 1.0f};
  glm::vec3 spot_direction{0.0f, 0.0f, -1.0f};
  float spot_exponent = 0.0f;    // [0, 128]
  float spot_cutoff = 180.0f;    // [0, 90] or 180 (no spot)
  float constant_attenuation = 1.0f;
  float linear_attenuation = 0.0f;
  float quadratic_attenuation = 0.0f;
  // litbake extensions (not OpenGL state):
  std::optional<glm::mat4> modelview;  // modelview current at glLightfv time
  bool cast_shadows = true;            // used only when shadows are enabled
  LightArea area;                      // soft shadows; JSON "area": {"shape": ...}

  static Light light0() {
    Light l;
    l.diffuse = glm::vec4(1.0f);
    l.specular = glm::vec4(1.0f);
    return l;
  }
  // OpenGL's default for light `index` (0 is white, others black).
  static Light gl_default(int index) { return index == 0 ? light0() : Light{}; }
};

enum class ColorControl { single_color, separate_specular_color };

struct LightModel {
  glm::vec4 ambient{0.2f, 0.2f, 0.2f, 1.0f};  // GL_LIGHT_MODEL_AMBIENT
  bool local_viewer = false;                  // GL_LIGHT_MODEL_LOCAL_VIEWER
  bool two_side = false;                      // GL_LIGHT_MODEL_TWO_SIDE
  ColorControl color_control = ColorControl::single_color;
};

// glColorMaterial(GL_FRONT_AND_BACK, mode) with GL_COLOR_MATERIAL enabled;
// `none` means GL_COLOR_MATERIAL disabled (OpenGL's default).
enum class ColorMaterial { none, emission, ambient, diffuse, specular, ambient_and_diffuse };

// How the viewer projects eye space to the screen. Used only to decide which
// side a polygon shows with two-sided lighting (OpenGL 2.1 sections 2.14.1 and
// 3.5.1: the side follows the polygon's winding in window coordinates).
//   perspective:  the eye at the origin of eye space; a polygon is front facing
//                 when its counter-clockwise normal points toward the eye.
//   orthographic: looking down -z; front facing when that normal has z > 0.
enum class ViewProjection { perspective, orthographic };

// litbake extension: an automatic key / fill / rim light rig (rig.h). The
// lights depend on the mesh and the camera, so the scene only records the
// request; apply_light_rig (rig.h) turns it into lights once the mesh is known.
struct LightRig {
  glm::vec3 up{0.0f, 1.0f, 0.0f};  // the mesh's up axis (a unit axis: +-x, +-y, +-z)
  float key = 0.8f, fill = 0.4f, rim = 0.5f;  // white diffuse and specular of each light
  // True when the scene gave "camera" or "modelview": the rig is placed from
  // that view; else from the default framing camera (rig_camera in rig.h).
  bool scene_camera = false;
};

struct Scene {
  LightModel light_model;
  Material material;                     // GL_FRONT (and GL_BACK unless back_material)
  std::optional<Material> back_material; // GL_BACK when set
  ColorMaterial color_material = ColorMaterial::none;
  std::vector<Light> lights;             // the enabled lights, any number
  bool normalize = false;                // GL_NORMALIZE
  glm::mat4 modelview{1.0f};             // column-major, as glLoadMatrixf
  // litbake extensions (not OpenGL state): whether the scene places a viewer
  // (JSON "modelview" or "camera" given), and its projection. With two-sided
  // lighting and a viewer, each face shows the side its screen winding selects;
  // without one, the bake writes every face twice, once per side (bake.h).
  bool viewer = false;
  ViewProjection projection = ViewProjection::perspective;
  std::optional<LightRig> rig;           // JSON "rig": lights added once the mesh is known
  // JSON "environment": the RGB radiance a bounce ray that hits nothing sees
  // (RayOptions::bounces, rays.h; docs/lighting-model.md, "Bounces"). Black
  // by default; it lights nothing without bounces.
  glm::vec3 environment{0.0f};

  const Material& back() const { return back_material ? *back_material : material; }
};

// OpenGL's default state with GL_LIGHT0 enabled: the scene litbake bakes when
// no --scene is given.
Scene default_scene();

// Parses a scene from JSON text (the format in docs/scene-format.md). Every field is
// optional; unknown keys, wrong types, NaN/Inf and out-of-range values are
// rejected with a message naming the key path, e.g.
// "lights[2].spot_cutoff: must be in [0, 90] or 180, got 95".
Status parse_scene(const std::string& json_text, Scene& out);

// Reads and parses a scene file; the message does not repeat the path.
Status load_scene(const std::string& path, Scene& out);

// Serialises a scene to JSON (all fields written, modelview as 16 floats
// where the scene has a viewer or a modelview other than the identity).
std::string scene_to_json(const Scene& scene);

// gluLookAt's matrix (column-major), used for the "camera" form of the scene.
// The unit vectors are formed in double where float cannot square the
// vectors (an eye as far as 1e30 or as near as 1e-30 from its target).
glm::mat4 look_at(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up);

// A viewer placed as gluLookAt places it: the scene format's "camera", a
// bake's BakeOptions::camera.
struct Camera {
  glm::vec3 eye{0.0f, 0.0f, 0.0f};
  glm::vec3 target{0.0f, 0.0f, -1.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
};
inline glm::mat4 look_at(const Camera& c) { return look_at(c.eye, c.target, c.up); }

#pragma GCC visibility pop
}  // namespace litbake

// litbake/rig.h: an automatic three-point light rig that frames a mesh, so a
// mesh looks lit without writing a scene (`--lights auto`, the scene's "rig").
//
// The camera: given, or the default framing camera rig_camera(). The three
// lights are directional (w = 0, white, ambient 0), given in mesh space from
// the camera's right R, up U and backward B (towards the viewer) axes:
//   key:  45 deg right of the view direction and 45 deg up:
//         0.5 R + 0.7071 U + 0.5 B, intensity LightRig::key (default 0.8)
//   fill: 60 deg left and 15 deg up, on the other side of the key:
//         -0.8365 R + 0.2588 U + 0.4830 B, intensity LightRig::fill (default 0.4)
//   rim:  from behind the mesh and 45 deg up, lighting its silhouette:
//         0.7071 U - 0.7071 B, intensity LightRig::rim (default 0.5)
// Intensity is the light's diffuse and specular colour (i, i, i, 1). The scene's
// material and light model (global ambient) are kept.
#pragma once

#include <litbake/scene.h>
#include <litbake/status.h>

#include <glm/glm.hpp>

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// "x", "y", "z", "+x", ..., "-z" -> a unit axis; false for anything else.
bool parse_up_axis(const std::string& name, glm::vec3& up);

// The default camera for a mesh (`positions`: 3 floats per vertex): it looks
// at the bounding box's centre c along -z of the up-axis frame, from
// eye = c + d * back, where d = r / sin(20 deg) and r is half the box's
// diagonal, so the bounding sphere fills a 40 degree field of view. The frame's
// back axis is +z for up = +-x or +-y, -y for up = +z and +y for up = -z (up
// +y gives OpenGL's view down -z; up +z gives a front view looking along +y).
// Works for every finite mesh whose camera fits float (the unit vectors are
// formed in double where float cannot: look_at, scene.h); fails on no
// vertices, non-finite positions, or a camera that would stand beyond
// float's range (a bounding box reaching about 6e37 from the origin).
Status rig_camera(std::span<const float> positions, const glm::vec3& up, glm::mat4& view);

// The rig's three lights for the camera `view` (mesh space -> eye space).
std::vector<Light> rig_lights(const LightRig& rig, const glm::mat4& view);

// If scene.rig is set: the view is `camera` if given, else the scene's
// modelview if the scene gave one (LightRig::scene_camera), else rig_camera();
// the rig's lights are appended to scene.lights and scene.modelview becomes
// that view; scene.rig is then cleared. Without scene.rig, does nothing.
Status apply_light_rig(std::span<const float> positions, const std::optional<glm::mat4>& camera, Scene& scene);

#pragma GCC visibility pop
}  // namespace litbake

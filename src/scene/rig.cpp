// scene/rig.cpp: the automatic key / fill / rim light rig (rig.h).
#include <litbake/rig.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace litbake {
namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", v);
  return buf;
}

}  // namespace

bool parse_up_axis(const std::string& name, glm::vec3& up) {
  std::string s = name;
  float sign = 1.0f;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    sign = s[0] == '-' ? -1.0f : 1.0f;
    s = s.substr(1);
  }
  if (s == "x" || s == "X") up = glm::vec3(sign, 0, 0);
  else if (s == "y" || s == "Y") up = glm::vec3(0, sign, 0);
  else if (s == "z" || s == "Z") up = glm::vec3(0, 0, sign);
  else return false;
  return true;
}

Status rig_camera(std::span<const float> positions, const glm::vec3& up, glm::mat4& view) {
  const std::size_t nv = positions.size() / 3;
  if (nv == 0) return Status::error("light rig: the mesh has no vertices");
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::dvec3 p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return Status::error("light rig: non-finite vertex position");
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  // The up-axis frame's back axis (towards the viewer), see rig.h.
  const glm::dvec3 back = up.z > 0.5f ? glm::dvec3(0, -1, 0) : up.z < -0.5f ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  const glm::dvec3 c = 0.5 * (lo + hi);
  double r = 0.5 * glm::length(hi - lo);
  if (!(r > 0.0)) r = 1.0;  // a single point: any distance frames it
  const double d = r / std::sin(20.0 * 3.14159265358979323846 / 180.0);
  const glm::dvec3 eye = c + d * back;
  const double far = std::max({std::fabs(eye.x), std::fabs(eye.y), std::fabs(eye.z)});
  if (!(far <= double(FLT_MAX)))
    return Status::error("light rig: the camera that frames this mesh would stand at " + short_number(far) +
                         " from the origin, beyond float's range (3.4e+38): the mesh is too large to frame "
                         "(give a camera)");
  view = look_at(glm::vec3(eye), glm::vec3(c), up);
  return Status::success();
}

std::vector<Light> rig_lights(const LightRig& rig, const glm::mat4& view) {
  // look_at's rows are the camera's right, up and backward axes in mesh space.
  const glm::vec3 R(view[0][0], view[1][0], view[2][0]);
  const glm::vec3 U(view[0][1], view[1][1], view[2][1]);
  const glm::vec3 B(view[0][2], view[1][2], view[2][2]);
  const auto light = [](const glm::vec3& dir, float intensity) {
    Light l;
    l.position = glm::vec4(glm::normalize(dir), 0.0f);
    l.diffuse = l.specular = glm::vec4(intensity, intensity, intensity, 1.0f);
    // No modelview of its own: the scene's (the rig's view, apply_light_rig)
    // takes the mesh-space direction to eye space, as it does the normals.
    return l;
  };
  const float d2r = 3.14159265f / 180.0f;
  // Azimuth a (positive: right), elevation e: cos(e) (sin(a) R + cos(a) B) + sin(e) U.
  const auto dir = [&](float az, float el) {
    return std::cos(el * d2r) * (std::sin(az * d2r) * R + std::cos(az * d2r) * B) + std::sin(el * d2r) * U;
  };
  return {light(dir(45.0f, 45.0f), rig.key), light(dir(-60.0f, 15.0f), rig.fill), light(dir(180.0f, 45.0f), rig.rim)};
}

Status apply_light_rig(std::span<const float> positions, const std::optional<glm::mat4>& camera, Scene& scene) {
  if (!scene.rig) return Status::success();
  glm::mat4 view = scene.modelview;
  if (camera) view = *camera;
  else if (!scene.rig->scene_camera) {
    if (Status s = rig_camera(positions, scene.rig->up, view); !s) return s;
  }
  for (const Light& l : rig_lights(*scene.rig, view)) scene.lights.push_back(l);
  scene.modelview = view;
  scene.rig.reset();  // applied: the scene is now plain OpenGL state
  return Status::success();
}

}  // namespace litbake

// Camera and picture options shared by `render` and `compare`.
#pragma once

#include <litbake/render.h>
#include <litbake/scene.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace litbake::cli {

struct ViewArgs {
  std::string camera;      // "ex,ey,ez,tx,ty,tz,ux,uy,uz"
  std::string size;        // "WxH"
  std::string background;  // "r,g,b[,a]" in [0, 1]
  std::string projection = "auto";
  int samples = 4;
};

inline bool parse_floats(const std::string& s, std::vector<double>& out) {
  out.clear();
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t k = 0;
      out.push_back(std::stod(item, &k));
      if (k != item.size()) return false;
    } catch (...) {
      return false;
    }
  }
  return true;
}

inline void add_view_options(CLI::App* app, ViewArgs& v, const std::string& default_size) {
  v.size = default_size;
  app->add_option("--camera", v.camera, "eye,target,up as 9 numbers (mesh space; default: the scene's modelview)")
      ->group("Picture");
  app->add_option("--size", v.size, "Picture size WxH (default " + default_size + ")")->group("Picture");
  app->add_option("--projection", v.projection,
                  "auto (perspective when the whole mesh is in front of the camera), ortho or perspective")
      ->check(CLI::IsMember({"auto", "ortho", "perspective"}))
      ->group("Picture");
  app->add_option("--samples", v.samples, "N x N antialiasing rays per pixel (default 4)")
      ->check(CLI::Range(1, 16))
      ->group("Picture");
  app->add_option("--background", v.background, "r,g,b[,a] in [0, 1] (default 1,1,1,1: opaque white)")
      ->group("Picture");
}

// Fills `ro` and `camera`; returns an error message or "".
inline std::string apply_view_args(const ViewArgs& v, RenderOptions& ro, std::optional<glm::mat4>& camera) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(v.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 1 || h < 1 ||
      w > 16384 || h > 16384)
    return "--size: expected WxH, e.g. 800x600, got '" + v.size + "'";
  ro.width = w;
  ro.height = h;
  ro.samples = v.samples;
  ro.projection = v.projection == "ortho"         ? Projection::orthographic
                  : v.projection == "perspective" ? Projection::perspective
                                                  : Projection::automatic;
  std::vector<double> f;
  if (!v.background.empty()) {
    if (!parse_floats(v.background, f) || (f.size() != 3 && f.size() != 4))
      return "--background: expected r,g,b or r,g,b,a";
    for (double c : f)
      if (!(c >= 0.0 && c <= 1.0)) return "--background: values must be in [0, 1]";
    ro.background = glm::vec4(float(f[0]), float(f[1]), float(f[2]), f.size() == 4 ? float(f[3]) : 1.0f);
  }
  if (!v.camera.empty()) {
    if (!parse_floats(v.camera, f) || f.size() != 9) return "--camera: expected 9 numbers eye,target,up";
    const glm::vec3 eye(f[0], f[1], f[2]), target(f[3], f[4], f[5]), up(f[6], f[7], f[8]);
    if (glm::length(target - eye) == 0.0f || glm::length(glm::cross(target - eye, up)) == 0.0f)
      return "--camera: eye and target must differ and up must not be parallel to the view direction";
    camera = look_at(eye, target, up);
  }
  return "";
}

}  // namespace litbake::cli

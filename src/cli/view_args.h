// cli/view_args.h: the camera (`bake`, `render`, `compare`) and the picture
// options (`render`, `compare`).
#pragma once

#include <litbake/options.h>
#include <litbake/render.h>
#include <litbake/scene.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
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

// Comma-separated finite numbers ("1,2.5,-3"); false for anything else
// (empty items, words, NaN, infinities, numbers beyond double's range).
inline bool parse_floats(const std::string& s, std::vector<double>& out) {
  out.clear();
  std::size_t begin = 0;
  while (begin <= s.size()) {
    const std::size_t end = std::min(s.find(',', begin), s.size());
    double v = 0.0;
    const char* first = s.data() + begin;
    const char* last = s.data() + end;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (first == last || ec != std::errc() || ptr != last || !std::isfinite(v)) return false;
    out.push_back(v);
    begin = end + 1;
  }
  return true;
}

// "WxH" with 1 <= W, H <= 16384.
inline bool parse_size(const std::string& s, int& w, int& h) {
  const std::size_t x = s.find_first_of("xX");
  if (x == std::string::npos) return false;
  const auto parse = [](const char* first, const char* last, int& v) {
    const auto [ptr, ec] = std::from_chars(first, last, v);
    return first != last && ec == std::errc() && ptr == last && v >= 1 && v <= 16384;
  };
  return parse(s.data(), s.data() + x, w) && parse(s.data() + x + 1, s.data() + s.size(), h);
}

// What a view that fit_view refuses (its messages start "the view") is
// about: --camera when given, else the --scene file whose modelview it is;
// any other refusal, or a view placed from the mesh, is the input's.
inline std::string view_error_subject(const std::string& message, bool camera, const std::string& scene,
                                      const std::string& input) {
  if (message.rfind("the view", 0) != 0) return input;
  if (camera) return "--camera";
  return scene.empty() ? input : scene;
}

inline CLI::Option* add_camera_option(CLI::App* app, std::string& camera, const std::string& help,
                                      const std::string& group) {
  return app->add_option("--camera", camera, help)->type_name("ex,ey,ez,tx,ty,tz,ux,uy,uz")->group(group);
}

// The picture options and --camera (its help: `camera_help`).
inline void add_view_options(CLI::App* app, ViewArgs& v, const std::string& default_size,
                             const std::string& camera_help) {
  v.size = default_size;
  add_camera_option(app, v.camera, camera_help, "Picture");
  app->add_option("--size", v.size, "Picture size WxH (default " + default_size + ")")->group("Picture");
  app->add_option("--projection", v.projection,
                  "auto (perspective when the whole mesh is in front of the camera), ortho or perspective")
      ->check(CLI::IsMember(option_names<Projection>()))
      ->group("Picture");
  app->add_option("--samples", v.samples, "N x N antialiasing rays per pixel (default 4)")
      ->check(CLI::Range(1, 16))
      ->group("Picture");
  app->add_option("--background", v.background, "r,g,b[,a] in [0, 1] (default 1,1,1,1: opaque white)")
      ->group("Picture");
}

// --camera "ex,ey,ez,tx,ty,tz,ux,uy,uz": 9 finite numbers within float's
// range, and a camera gluLookAt can use (check_camera).
inline OptionError parse_camera(const std::string& text, Camera& camera) {
  std::vector<double> f;
  if (!parse_floats(text, f) || f.size() != 9)
    return {"camera", "expected 9 finite numbers eye,target,up, got '" + text + "'"};
  for (double c : f)
    if (!(std::fabs(c) <= double(std::numeric_limits<float>::max())))
      return {"camera", std::to_string(c) + " is beyond float range"};
  camera = Camera{glm::vec3(f[0], f[1], f[2]), glm::vec3(f[3], f[4], f[5]), glm::vec3(f[6], f[7], f[8])};
  return check_camera(camera);
}

// The picture options into `ro`; an error message or "".
inline std::string apply_view_args(const ViewArgs& v, RenderOptions& ro) {
  int w = 0, h = 0;
  if (!parse_size(v.size, w, h))
    return "--size: expected WxH with W and H from 1 to 16384, e.g. 800x600, got '" + v.size + "'";
  ro.width = w;
  ro.height = h;
  ro.samples = v.samples;
  parse_option(v.projection, ro.projection);  // checked by add_view_options
  std::vector<double> f;
  if (!v.background.empty()) {
    if (!parse_floats(v.background, f) || (f.size() != 3 && f.size() != 4))
      return "--background: expected r,g,b or r,g,b,a (finite numbers)";
    for (double c : f)
      if (!(c >= 0.0 && c <= 1.0)) return "--background: values must be in [0, 1]";
    ro.background = glm::vec4(float(f[0]), float(f[1]), float(f[2]), f.size() == 4 ? float(f[3]) : 1.0f);
  }
  return "";
}

}  // namespace litbake::cli

// scene/scene.cpp: scene files, JSON that mirrors OpenGL's lighting state
// (docs/scene-format.md), read and written. Every field is optional and
// defaults to OpenGL's initial value; anything else -- unknown keys, wrong
// types, NaN, out-of-range values -- is rejected with a message that names
// the key path.
#include <litbake/rig.h>
#include <litbake/scene.h>

#include <nlohmann/json.hpp>

#include "base/file_data.h"
#include "base/unit_vector.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace litbake {

Scene default_scene() {
  Scene s;
  s.lights.push_back(Light::light0());
  return s;
}

glm::mat4 look_at(const glm::vec3& eye, const glm::vec3& target, const glm::vec3& up) {
  // gluLookAt: f = unit(target - eye), s = unit(f x up), u = s x f; M = [s; u; -f] * T(-eye).
  // unit_vector forms them in double where float cannot (an eye 1e30 or 1e-30 from its target).
  const glm::vec3 f = detail::unit_vector(target - eye);
  const glm::vec3 s = detail::unit_vector(glm::cross(f, up));
  const glm::vec3 u = glm::cross(s, f);
  glm::mat4 m(1.0f);
  m[0][0] = s.x; m[1][0] = s.y; m[2][0] = s.z;
  m[0][1] = u.x; m[1][1] = u.y; m[2][1] = u.z;
  m[0][2] = -f.x; m[1][2] = -f.y; m[2][2] = -f.z;
  m[3][0] = -glm::dot(s, eye);
  m[3][1] = -glm::dot(u, eye);
  m[3][2] = glm::dot(f, eye);
  return m;
}

namespace {

using nlohmann::json;

// Thrown inside the parser only; parse_scene turns it into a Status.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw SceneError(path + ": " + what);
}

std::string type_name(const json& j) {
  return std::string(j.type_name());
}

void check_keys(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
  if (!obj.is_object()) fail(path.empty() ? "scene" : path, "must be an object, got " + type_name(obj));
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string allowed_list;
      for (const char* a : allowed) allowed_list += std::string(allowed_list.empty() ? "" : ", ") + a;
      fail(path.empty() ? it.key() : path + "." + it.key(), "unknown key (allowed: " + allowed_list + ")");
    }
  }
}

std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

float number(const json& j, const std::string& path) {
  if (!j.is_number()) fail(path, "must be a number, got " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be finite");
  // In float range: every double that rounds to a finite float, FLT_MAX
  // (3.4028234663852886e38) and its shortest spelling 3.4028235e38 included.
  // The limit is the midpoint 2^128 - 2^103 between FLT_MAX and 2^128, which
  // rounds (to even) up to infinity.
  if (std::fabs(v) >= 0x1.ffffffp127) fail(path, "out of float range");
  return static_cast<float>(v);
}

bool boolean(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "must be true or false, got " + type_name(j));
  return j.get<bool>();
}

template <int N>
glm::vec<N, float> vec(const json& j, const std::string& path) {
  if (!j.is_array()) fail(path, "must be an array of " + std::to_string(N) + " numbers, got " + type_name(j));
  if (j.size() != N) fail(path, "must have " + std::to_string(N) + " numbers, got " + std::to_string(j.size()));
  glm::vec<N, float> v;
  for (int i = 0; i < N; ++i) v[i] = number(j[i], path + "[" + std::to_string(i) + "]");
  return v;
}

glm::mat4 matrix(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 16) {
    fail(path, "must be an array of 16 numbers (column-major)" +
                   std::string(j.is_array() ? ", got " + std::to_string(j.size()) : ", got " + type_name(j)));
  }
  glm::mat4 m;
  for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = number(j[i], path + "[" + std::to_string(i) + "]");
  return m;
}

float in_range(const json& j, const std::string& path, float lo, float hi) {
  const float v = number(j, path);
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "must be in [" << lo << ", " << hi << "], got " << j.dump();
    fail(path, os.str());
  }
  return v;
}

Material parse_material(const json& j, const std::string& path, Material m) {
  check_keys(j, path, {"emission", "ambient", "diffuse", "specular", "shininess"});
  if (j.contains("emission")) m.emission = vec<4>(j["emission"], join(path, "emission"));
  if (j.contains("ambient")) m.ambient = vec<4>(j["ambient"], join(path, "ambient"));
  if (j.contains("diffuse")) m.diffuse = vec<4>(j["diffuse"], join(path, "diffuse"));
  if (j.contains("specular")) m.specular = vec<4>(j["specular"], join(path, "specular"));
  if (j.contains("shininess")) m.shininess = in_range(j["shininess"], join(path, "shininess"), 0.0f, 128.0f);
  return m;
}

// "area": {"shape": "sphere", "radius": r} | {"shape": "disk", "radius": r, "normal": [x, y, z]} |
// {"shape": "rectangle", "u": [...], "v": [...]} for positional lights;
// {"shape": "sphere" | "disk", "angle": degrees} (angular radius) for directional ones.
LightArea parse_area(const json& j, const std::string& path, bool directional, const glm::vec3& spot_direction) {
  if (!j.is_object()) fail(path, "must be an object, got " + type_name(j));
  if (!j.contains("shape")) fail(join(path, "shape"), "missing (\"sphere\", \"disk\" or \"rectangle\")");
  const json& sh = j["shape"];
  const std::string sp = join(path, "shape");
  if (!sh.is_string()) fail(sp, "must be a string, got " + type_name(sh));
  const std::string shape = sh.get<std::string>();
  LightArea a;
  if (shape == "sphere") a.shape = LightShape::sphere;
  else if (shape == "disk") a.shape = LightShape::disk;
  else if (shape == "rectangle") a.shape = LightShape::rectangle;
  else fail(sp, "must be \"sphere\", \"disk\" or \"rectangle\", got \"" + shape + "\"");
  const auto positive = [&](const char* key) {
    const std::string p = join(path, key);
    if (!j.contains(key)) fail(p, "missing (the " + shape + "'s size)");
    const float v = number(j[key], p);
    if (!(v > 0.0f))
      fail(p, "must be > 0, got " + j[key].dump() +
                  (j[key].get<double>() > 0.0 ? ", which is 0 as a float (the smallest positive float is 1.4e-45)" : ""));
    return v;
  };
  if (directional) {
    if (a.shape == LightShape::rectangle)
      fail(sp, "a directional light's size is an angle: use \"sphere\" or \"disk\" with \"angle\"");
    if (j.contains("radius"))
      fail(join(path, "radius"), "a directional light's size is its angular radius: use \"angle\" (degrees)");
    check_keys(j, path, {"shape", "angle"});
    a.angle = positive("angle");
    if (!(a.angle < 90.0f)) fail(join(path, "angle"), "must be in (0, 90), got " + j["angle"].dump());
    return a;
  }
  if (j.contains("angle"))
    fail(join(path, "angle"), "only directional lights (position w = 0) have an angular size; use \"radius\"");
  if (a.shape == LightShape::sphere) {
    check_keys(j, path, {"shape", "radius"});
    a.radius = positive("radius");
  } else if (a.shape == LightShape::disk) {
    check_keys(j, path, {"shape", "radius", "normal"});
    a.radius = positive("radius");
    a.normal = j.contains("normal") ? vec<3>(j["normal"], join(path, "normal")) : spot_direction;
    if (a.normal == glm::vec3(0.0f))
      fail(join(path, "normal"), j.contains("normal") ? "must not be zero" : "missing (spot_direction is zero)");
    a.normal = detail::unit_vector(a.normal);
  } else {
    check_keys(j, path, {"shape", "u", "v"});
    if (!j.contains("u")) fail(join(path, "u"), "missing (the rectangle's first edge vector)");
    if (!j.contains("v")) fail(join(path, "v"), "missing (the rectangle's second edge vector)");
    a.u = vec<3>(j["u"], join(path, "u"));
    a.v = vec<3>(j["v"], join(path, "v"));
    if (a.u == glm::vec3(0.0f)) fail(join(path, "u"), "must not be zero");
    if (a.v == glm::vec3(0.0f)) fail(join(path, "v"), "must not be zero");
    // In double: float squares edges beyond 1e19 to infinity and below 1e-19 to 0.
    const glm::dvec3 u(a.u), v(a.v);
    if (glm::length(glm::cross(u, v)) <= 1e-6 * glm::length(u) * glm::length(v))
      fail(join(path, "v"), "must not be parallel to u");
  }
  return a;
}

Light parse_light(const json& j, const std::string& path, int index) {
  check_keys(j, path,
             {"position", "ambient", "diffuse", "specular", "spot_direction", "spot_exponent", "spot_cutoff",
              "constant_attenuation", "linear_attenuation", "quadratic_attenuation", "modelview",
              "cast_shadows", "area"});
  Light l = Light::gl_default(index);
  if (j.contains("position")) l.position = vec<4>(j["position"], join(path, "position"));
  if (j.contains("ambient")) l.ambient = vec<4>(j["ambient"], join(path, "ambient"));
  if (j.contains("diffuse")) l.diffuse = vec<4>(j["diffuse"], join(path, "diffuse"));
  if (j.contains("specular")) l.specular = vec<4>(j["specular"], join(path, "specular"));
  if (j.contains("spot_direction")) l.spot_direction = vec<3>(j["spot_direction"], join(path, "spot_direction"));
  if (j.contains("spot_exponent"))
    l.spot_exponent = in_range(j["spot_exponent"], join(path, "spot_exponent"), 0.0f, 128.0f);
  if (j.contains("spot_cutoff")) {
    const std::string p = join(path, "spot_cutoff");
    const float c = number(j["spot_cutoff"], p);
    if (!((c >= 0.0f && c <= 90.0f) || c == 180.0f)) fail(p, "must be in [0, 90] or 180, got " + j["spot_cutoff"].dump());
    l.spot_cutoff = c;
  }
  auto nonneg = [&](const char* key, float& dst) {
    if (!j.contains(key)) return;
    const std::string p = join(path, key);
    dst = number(j[key], p);
    if (dst < 0.0f) fail(p, "must be >= 0, got " + j[key].dump());
  };
  nonneg("constant_attenuation", l.constant_attenuation);
  nonneg("linear_attenuation", l.linear_attenuation);
  nonneg("quadratic_attenuation", l.quadratic_attenuation);
  if (l.constant_attenuation == 0.0f && l.linear_attenuation == 0.0f && l.quadratic_attenuation == 0.0f)
    fail(path, "constant, linear and quadratic attenuation are all 0 (the attenuation would be 1/0)");
  if (j.contains("modelview")) l.modelview = matrix(j["modelview"], join(path, "modelview"));
  if (j.contains("cast_shadows")) l.cast_shadows = boolean(j["cast_shadows"], join(path, "cast_shadows"));
  if (j.contains("area")) l.area = parse_area(j["area"], join(path, "area"), l.position.w == 0.0f, l.spot_direction);
  return l;
}

ColorMaterial parse_color_material(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "must be a string, got " + type_name(j));
  const std::string s = j.get<std::string>();
  if (s == "none") return ColorMaterial::none;
  if (s == "emission") return ColorMaterial::emission;
  if (s == "ambient") return ColorMaterial::ambient;
  if (s == "diffuse") return ColorMaterial::diffuse;
  if (s == "specular") return ColorMaterial::specular;
  if (s == "ambient_and_diffuse") return ColorMaterial::ambient_and_diffuse;
  fail(path, "must be one of none, emission, ambient, diffuse, specular, ambient_and_diffuse, got \"" + s + "\"");
}

// "projection": how the viewer projects (scene.h), for the side two-sided lighting shows.
ViewProjection parse_projection(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "must be a string, got " + type_name(j));
  const std::string s = j.get<std::string>();
  if (s == "perspective") return ViewProjection::perspective;
  if (s == "orthographic") return ViewProjection::orthographic;
  fail(path, "must be one of perspective, orthographic, got \"" + s + "\"");
}

// "rig": "auto" (the defaults) or {"up": "z", "key": 0.8, "fill": 0.4, "rim": 0.5}.
LightRig parse_rig(const json& j, const std::string& path) {
  LightRig rig;
  if (j.is_string()) {
    if (j.get<std::string>() != "auto") fail(path, "must be \"auto\" or an object, got \"" + j.get<std::string>() + "\"");
    return rig;
  }
  if (!j.is_object()) fail(path, "must be \"auto\" or an object, got " + type_name(j));
  check_keys(j, path, {"up", "key", "fill", "rim"});
  if (j.contains("up")) {
    const json& u = j["up"];
    if (!u.is_string() || !parse_up_axis(u.get<std::string>(), rig.up))
      fail(join(path, "up"), "must be one of \"x\", \"y\", \"z\", \"-x\", \"-y\", \"-z\"");
  }
  if (j.contains("key")) rig.key = in_range(j["key"], join(path, "key"), 0.0f, 1e6f);
  if (j.contains("fill")) rig.fill = in_range(j["fill"], join(path, "fill"), 0.0f, 1e6f);
  if (j.contains("rim")) rig.rim = in_range(j["rim"], join(path, "rim"), 0.0f, 1e6f);
  return rig;
}

void parse_into(const json& root, Scene& s) {
  check_keys(root, "", {"light_model", "material", "back_material", "color_material", "lights", "normalize",
                        "modelview", "camera", "projection", "rig", "environment"});
  if (root.contains("light_model")) {
    const json& lm = root["light_model"];
    check_keys(lm, "light_model", {"ambient", "local_viewer", "two_side", "color_control"});
    if (lm.contains("ambient")) s.light_model.ambient = vec<4>(lm["ambient"], "light_model.ambient");
    if (lm.contains("local_viewer")) s.light_model.local_viewer = boolean(lm["local_viewer"], "light_model.local_viewer");
    if (lm.contains("two_side")) s.light_model.two_side = boolean(lm["two_side"], "light_model.two_side");
    if (lm.contains("color_control")) {
      const json& cc = lm["color_control"];
      if (!cc.is_string()) fail("light_model.color_control", "must be a string, got " + type_name(cc));
      const std::string v = cc.get<std::string>();
      if (v == "single_color") s.light_model.color_control = ColorControl::single_color;
      else if (v == "separate_specular_color") s.light_model.color_control = ColorControl::separate_specular_color;
      else fail("light_model.color_control", "must be \"single_color\" or \"separate_specular_color\", got \"" + v + "\"");
    }
  }
  if (root.contains("material")) s.material = parse_material(root["material"], "material", Material{});
  // The back material starts from the front one: keys it leaves out keep the
  // front's values, so "back_material": {"diffuse": ...} changes only that.
  if (root.contains("back_material")) s.back_material = parse_material(root["back_material"], "back_material", s.material);
  if (root.contains("color_material")) s.color_material = parse_color_material(root["color_material"], "color_material");
  if (root.contains("lights")) {
    const json& ls = root["lights"];
    if (!ls.is_array()) fail("lights", "must be an array, got " + type_name(ls));
    if (ls.size() > 100000) fail("lights", "too many lights (" + std::to_string(ls.size()) + ", at most 100000)");
    s.lights.clear();
    for (std::size_t i = 0; i < ls.size(); ++i)
      s.lights.push_back(parse_light(ls[i], "lights[" + std::to_string(i) + "]", int(i)));
  }
  if (root.contains("normalize")) s.normalize = boolean(root["normalize"], "normalize");
  if (root.contains("environment")) s.environment = vec<3>(root["environment"], "environment");
  if (root.contains("rig")) {
    s.rig = parse_rig(root["rig"], "rig");
    // The rig's lights replace OpenGL's default light 0; "lights" given
    // beside the rig are kept and the rig's are added to them.
    if (!root.contains("lights")) s.lights.clear();
    s.rig->scene_camera = root.contains("modelview") || root.contains("camera");
  }
  if (root.contains("modelview") && root.contains("camera"))
    fail("camera", "give either \"modelview\" or \"camera\", not both");
  s.viewer = root.contains("modelview") || root.contains("camera");
  if (root.contains("projection")) s.projection = parse_projection(root["projection"], "projection");
  if (root.contains("modelview")) s.modelview = matrix(root["modelview"], "modelview");
  if (root.contains("camera")) {
    const json& c = root["camera"];
    check_keys(c, "camera", {"eye", "target", "up"});
    const glm::vec3 eye = c.contains("eye") ? vec<3>(c["eye"], "camera.eye") : glm::vec3(0, 0, 0);
    const glm::vec3 target = c.contains("target") ? vec<3>(c["target"], "camera.target") : glm::vec3(0, 0, -1);
    const glm::vec3 up = c.contains("up") ? vec<3>(c["up"], "camera.up") : glm::vec3(0, 1, 0);
    const glm::vec3 f = target - eye;
    if (glm::length(f) == 0.0f) fail("camera.target", "must differ from camera.eye");
    if (glm::length(glm::cross(f, up)) <= 1e-6f * glm::length(f) * glm::length(up))
      fail("camera.up", "must not be zero or parallel to the viewing direction");
    s.modelview = look_at(eye, target, up);
    // eye, target and up far apart near float's limit overflow in look_at.
    for (int i = 0; i < 16; ++i)
      if (!std::isfinite(s.modelview[i / 4][i % 4]))
        fail("camera", "eye, target and up give a view matrix that is not finite (too large for float)");
  }
}

}  // namespace

Status parse_scene(const std::string& json_text, Scene& out) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    // nlohmann's message carries the byte position ("at line 3, column 5").
    std::string what = e.what();
    const auto p = what.find("parse error");
    return Status::error("invalid JSON: " + (p == std::string::npos ? what : what.substr(p)));
  } catch (const json::exception& e) {
    // E.g. out_of_range 406, "number overflow parsing '1e400'" (a number
    // beyond double; tests/regressions/fuzz_scene-number-overflow-2ef8e3cb.json):
    // say where the number is.
    std::string what = e.what();
    std::string where;
    const auto q1 = what.find('\''), q2 = what.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const std::string token = what.substr(q1 + 1, q2 - q1 - 1);
      const auto at = json_text.find(token);
      if (at != std::string::npos) {
        const std::size_t line = 1 + std::size_t(std::count(json_text.begin(), json_text.begin() + long(at), '\n'));
        const auto nl = json_text.rfind('\n', at);
        const std::size_t col = at - (nl == std::string::npos ? 0 : nl + 1) + 1;
        where = " at line " + std::to_string(line) + ", column " + std::to_string(col);
      }
      what = what.substr(0, q1) + "'" + (token.size() > 40 ? token.substr(0, 37) + "..." : token) + "'";
    }
    const auto p = what.find(']');
    return Status::error("invalid JSON: " + (p == std::string::npos ? what : what.substr(p + 2)) + where);
  }
  Scene s = default_scene();
  try {
    parse_into(root, s);
  } catch (const SceneError& e) {
    return Status::error(e.what());
  } catch (const json::exception& e) {
    return Status::error(std::string("invalid scene: ") + e.what());
  }
  out = std::move(s);
  return Status::success();
}

// Only regular files are read, as for meshes (base/file_data.h): a directory,
// FIFO, pipe or device gets its reason, and at most st_size bytes are read.
Status load_scene(const std::string& path, Scene& out) {
  detail::FileData file;
  if (Status s = file.open(path); !s) return s;
  return parse_scene(std::string(file.view()), out);
}

std::string scene_to_json(const Scene& s) {
  auto v4 = [](const glm::vec4& v) { return json::array({v.x, v.y, v.z, v.w}); };
  auto mat = [](const Material& m) {
    return json{{"emission", json::array({m.emission.x, m.emission.y, m.emission.z, m.emission.w})},
                {"ambient", json::array({m.ambient.x, m.ambient.y, m.ambient.z, m.ambient.w})},
                {"diffuse", json::array({m.diffuse.x, m.diffuse.y, m.diffuse.z, m.diffuse.w})},
                {"specular", json::array({m.specular.x, m.specular.y, m.specular.z, m.specular.w})},
                {"shininess", m.shininess}};
  };
  auto m16 = [](const glm::mat4& m) {
    json a = json::array();
    for (int i = 0; i < 16; ++i) a.push_back(m[i / 4][i % 4]);
    return a;
  };
  static const char* cm[] = {"none", "emission", "ambient", "diffuse", "specular", "ambient_and_diffuse"};
  json j;
  j["light_model"] = {{"ambient", v4(s.light_model.ambient)},
                      {"local_viewer", s.light_model.local_viewer},
                      {"two_side", s.light_model.two_side},
                      {"color_control", s.light_model.color_control == ColorControl::single_color
                                            ? "single_color" : "separate_specular_color"}};
  j["material"] = mat(s.material);
  if (s.back_material) j["back_material"] = mat(*s.back_material);
  j["color_material"] = cm[int(s.color_material)];
  j["lights"] = json::array();
  for (const Light& l : s.lights) {
    json light{{"position", v4(l.position)},
               {"ambient", v4(l.ambient)},
               {"diffuse", v4(l.diffuse)},
               {"specular", v4(l.specular)},
               {"spot_direction", json::array({l.spot_direction.x, l.spot_direction.y, l.spot_direction.z})},
               {"spot_exponent", l.spot_exponent},
               {"spot_cutoff", l.spot_cutoff},
               {"constant_attenuation", l.constant_attenuation},
               {"linear_attenuation", l.linear_attenuation},
               {"quadratic_attenuation", l.quadratic_attenuation},
               {"cast_shadows", l.cast_shadows}};
    if (l.modelview) light["modelview"] = m16(*l.modelview);
    const LightArea& a = l.area;
    auto v3 = [](const glm::vec3& v) { return json::array({v.x, v.y, v.z}); };
    if (a.shape == LightShape::rectangle) light["area"] = {{"shape", "rectangle"}, {"u", v3(a.u)}, {"v", v3(a.v)}};
    else if (a.shape != LightShape::point) {
      json area{{"shape", a.shape == LightShape::sphere ? "sphere" : "disk"}};
      if (l.position.w == 0.0f) area["angle"] = a.angle;
      else area["radius"] = a.radius;
      if (a.shape == LightShape::disk && l.position.w != 0.0f) area["normal"] = v3(a.normal);
      light["area"] = area;
    }
    j["lights"].push_back(light);
  }
  j["normalize"] = s.normalize;
  j["environment"] = json::array({s.environment.x, s.environment.y, s.environment.z});
  if (s.viewer || s.modelview != glm::mat4(1.0f)) j["modelview"] = m16(s.modelview);
  j["projection"] = s.projection == ViewProjection::perspective ? "perspective" : "orthographic";
  if (s.rig) {
    const glm::vec3& u = s.rig->up;
    const char* axis = u.x > 0.5f ? "x" : u.x < -0.5f ? "-x" : u.y > 0.5f ? "y" : u.y < -0.5f ? "-y" : u.z > 0.5f ? "z" : "-z";
    j["rig"] = {{"up", axis}, {"key", s.rig->key}, {"fill", s.rig->fill}, {"rim", s.rig->rim}};
  }
  return j.dump(2);
}

}  // namespace litbake

// python/bake_keywords.cpp: litbake.bake's keywords (bake_keywords.h).
#include "bake_keywords.h"

#include <litbake/lighting.h>
#include <litbake/options.h>
#include <litbake/scene.h>

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <string_view>

namespace litbake_python {
namespace {

using litbake::BakeOptions;

bool flag(const std::string& k, const py::handle& v) {
  if (!py::isinstance<py::bool_>(v)) fail(k + ": expected True or False, got " + type_name(v));
  return v.cast<bool>();
}

// A real number: a Python or numpy int or float (not a bool or a str). An
// int too large for a double is +-inf, which every range refuses.
double number(const std::string& k, const py::handle& v) {
  if (py::isinstance<py::bool_>(v) || py::isinstance<py::str>(v) || py::isinstance<py::bytes>(v))
    fail(k + ": expected a number, got " + type_name(v));
  const double d = PyFloat_AsDouble(v.ptr());
  if (d == -1.0 && PyErr_Occurred()) {
    const bool overflow = PyErr_ExceptionMatches(PyExc_OverflowError);
    PyErr_Clear();
    if (!overflow) fail(k + ": expected a number, got " + type_name(v));
    const bool negative = py::reinterpret_borrow<py::object>(v) < py::int_(0);
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  return d;
}

// A whole number: an int (a Python int, a numpy integer), not a float.
double count(const std::string& k, const py::handle& v) {
  if (py::isinstance<py::bool_>(v) || !PyIndex_Check(v.ptr())) fail(k + ": expected an integer, got " + type_name(v));
  return number(k, v);
}

// `value` checked by its option's rule (check_number) before it is narrowed into `field`.
template <class T>
void store(const char* option, double value, T& field) {
  if (litbake::OptionError e = litbake::check_number(option, value))
    fail(litbake::option_text(e, litbake::OptionStyle::keyword));
  field = T(value);
}

template <class E>
E choice(const std::string& k, const py::handle& v) {
  E value{};
  const std::string text = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
  if (!py::isinstance<py::str>(v) || !litbake::parse_option(text, value))
    fail(k + ": expected " + litbake::quoted_choices(litbake::option_names<E>()) + ", got " +
         (py::isinstance<py::str>(v) ? "'" + text + "'" : type_name(v)));
  return value;
}

glm::vec3 vec3_of(const std::string& k, const py::handle& v) {
  std::vector<double> f;
  try {
    f = v.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
  }
  if (f.size() != 3) fail(k + ": expected 3 numbers");
  return glm::vec3(float(f[0]), float(f[1]), float(f[2]));
}

// 9 numbers eye, target, up; a dict {"eye", "target", "up"} (keys left out
// keep the scene format's defaults); None. Its checks are validate()'s.
std::optional<litbake::Camera> camera_of(const py::handle& v) {
  if (v.is_none()) return std::nullopt;
  litbake::Camera c;
  if (py::isinstance<py::dict>(v)) {
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(v)) {
      const std::string name = py::str(key).cast<std::string>();
      glm::vec3* field = name == "eye" ? &c.eye : name == "target" ? &c.target : name == "up" ? &c.up : nullptr;
      if (!field) fail("camera: unknown key '" + name + "' (expected 'eye', 'target' and 'up')");
      *field = vec3_of("camera." + name, value);
    }
    return c;
  }
  std::vector<double> f;
  try {
    f = v.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
  }
  if (f.size() != 9) fail("camera: expected 9 numbers (eye, target, up), a dict {'eye', 'target', 'up'} or None");
  c = litbake::Camera{glm::vec3(float(f[0]), float(f[1]), float(f[2])), glm::vec3(float(f[3]), float(f[4]), float(f[5])),
                      glm::vec3(float(f[6]), float(f[7]), float(f[8]))};
  return c;
}

std::optional<glm::vec3> up_of(const std::string& k, const py::handle& v) {
  if (v.is_none()) return std::nullopt;
  if (!py::isinstance<py::str>(v)) fail(k + ": expected 'x', 'y', 'z', '-x', '-y' or '-z', got " + type_name(v));
  return litbake::up_option(v.cast<std::string>());  // an unknown axis is validate()'s to refuse
}

using K = const std::string&;
using V = const py::handle&;
using O = BakeOptions&;

// One keyword: the option it is (its CLI name), the keyword where it is not
// option_keyword(option), how its value is stored, and whether only
// bake_file takes it (how a file is read and written).
struct Keyword {
  const char* option;
  const char* keyword;
  void (*set)(K keyword, V value, O options);
  bool files_only = false;
};

// The keywords, in the order of the CLI's help. Two are named apart from
// their options, whose names are arrays of bake: `normals` is normals_from
// (the third argument is the normals array), `colors` is color_type (the
// fourth is the colour array; litbake.write's keyword is color_type too).
constexpr Keyword kKeywords[] = {
    {"shading", nullptr, [](K k, V v, O o) { o.shading = choice<litbake::Shading>(k, v); }},
    {"crease-angle", nullptr, [](K k, V v, O o) { store("crease-angle", number(k, v), o.crease_angle); }},
    {"normals", "normals_from",
     [](K k, V v, O o) {
       const std::string text = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
       if (!py::isinstance<py::str>(v) || !litbake::parse_normals(text, o.normals, o.weighting))
         fail(k + ": expected " + litbake::quoted_choices(litbake::normals_names()) + ", got " +
              (py::isinstance<py::str>(v) ? "'" + text + "'" : type_name(v)));
     }},
    {"fit", nullptr, [](K k, V v, O o) { o.fit = choice<litbake::ColorFit>(k, v); }},
    {"fit-smoothing", nullptr,
     [](K k, V v, O o) { store("fit-smoothing", number(k, v), o.fit_smoothing); }},
    {"hdr", nullptr, [](K k, V v, O o) { o.clamp = !flag(k, v); }},
    {"camera", nullptr, [](K, V v, O o) { o.camera = camera_of(v); }},
    {"lights", nullptr, [](K k, V v, O o) { o.lights = choice<litbake::LightSource>(k, v); }},
    {"up", nullptr, [](K k, V v, O o) { o.up = up_of(k, v); }},
    {"shadows", nullptr, [](K k, V v, O o) { o.rays.shadows = flag(k, v); }},
    {"shadow-samples", nullptr,
     [](K k, V v, O o) { store("shadow-samples", count(k, v), o.rays.shadow_samples); }},
    {"ao", nullptr, [](K k, V v, O o) { store("ao", count(k, v), o.rays.ao_samples); }},
    // None is the default length; a number given is checked (0 too).
    {"ao-distance", nullptr,
     [](K k, V v, O o) {
       if (!v.is_none()) store("ao-distance", number(k, v), o.rays.ao_distance);
     }},
    {"ao-mode", nullptr, [](K k, V v, O o) { o.ao_mode = choice<litbake::AoMode>(k, v); }},
    {"noise", nullptr, [](K k, V v, O o) { store("noise", number(k, v), o.rays.noise); }},
    {"max-samples", nullptr, [](K k, V v, O o) { store("max-samples", count(k, v), o.rays.max_samples); }},
    {"bounces", nullptr, [](K k, V v, O o) { store("bounces", count(k, v), o.rays.bounces); }},
    {"bounce-samples", nullptr,
     [](K k, V v, O o) { store("bounce-samples", count(k, v), o.rays.bounce_samples); }},
    {"write-ao", nullptr, [](K k, V v, O o) { o.write_ao = flag(k, v); }},
    {"ao-to-alpha", nullptr, [](K k, V v, O o) { o.ao_to_alpha = flag(k, v); }},
    {"measure-error", nullptr, [](K k, V v, O o) { o.measure_error = flag(k, v); }},
    {"error-density", nullptr,
     [](K k, V v, O o) { store("error-density", number(k, v), o.error_density); }},
    {"max-error", nullptr, [](K k, V v, O o) { store("max-error", number(k, v), o.max_error); }},
    {"max-vertices", nullptr,
     [](K k, V v, O o) { store("max-vertices", count(k, v), o.max_vertices); }},
    {"colors", "color_type", [](K k, V v, O o) { o.write.colors = choice<litbake::ColorType>(k, v); }},
    {"threads", nullptr, [](K k, V v, O o) { store("threads", count(k, v), o.threads); }},
    {"kernel", nullptr, [](K k, V v, O o) { o.kernel = choice<litbake::KernelVariant>(k, v); }},
    {"seed", nullptr, [](K k, V v, O o) { store("seed", count(k, v), o.rays.seed); }},
    {"materials", nullptr,
     [](K k, V v, O o) {
       const std::string text = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
       if (text != "file" && text != "scene")
         fail(k + ": expected 'file' or 'scene', got " + (py::isinstance<py::str>(v) ? "'" + text + "'" : type_name(v)));
       o.file_materials = text == "file";
     },
     true},
    {"texture", nullptr, [](K k, V v, O o) { o.write.texture = choice<litbake::TextureMode>(k, v); }, true},
    {"ascii", nullptr, [](K k, V v, O o) { o.write.ascii = flag(k, v); }, true},
    {"write-normals", nullptr, [](K k, V v, O o) { o.write.normals = flag(k, v); }, true},
    {"force", nullptr, [](K k, V v, O o) { o.force = flag(k, v); }, true},
    {"read-outside-folder", nullptr, [](K k, V v, O o) { o.load.read_outside_folder = flag(k, v); }, true},
};

std::string keyword_of(const Keyword& w) { return w.keyword ? w.keyword : litbake::option_keyword(w.option); }

}  // namespace

BakeKeywords bake_keywords(const py::kwargs& kwargs, KeywordsFor call) {
  const bool files = call == KeywordsFor::bake_file;
  BakeKeywords out;
  out.progress = py::none();
  bool write_ao_given = false;
  for (const auto& [key, value] : kwargs) {
    const std::string k = py::str(key).cast<std::string>();
    if (k == "progress") {
      if (!value.is_none() && !PyCallable_Check(value.ptr()))
        fail("progress: expected a callable(stage, pass, done, total, elapsed) or None, got " + type_name(value));
      out.progress = py::reinterpret_borrow<py::object>(value);
      continue;
    }
    const Keyword* w = nullptr;
    for (const Keyword& candidate : kKeywords)
      if (keyword_of(candidate) == k && (files || !candidate.files_only)) w = &candidate;
    if (!w)
      throw py::type_error(std::string(files ? "bake_file" : "bake") + "() got an unexpected keyword argument '" + k +
                           "'");
    w->set(k, value, out.options);
    if (!value.is_none()) out.given.emplace_back(w->option);
    write_ao_given |= std::string_view(w->option) == "write-ao";
  }
  if (!write_ao_given && !files) out.options.write_ao = out.options.rays.ao_samples > 0;
  if (litbake::OptionError e = litbake::validate(out.options))
    fail(litbake::option_text(e, litbake::OptionStyle::keyword));
  return out;
}

std::vector<std::string> bake_keyword_list(KeywordsFor call) {
  std::vector<std::string> names;
  for (const Keyword& w : kKeywords)
    if (call == KeywordsFor::bake_file || !w.files_only) names.push_back(keyword_of(w));
  names.emplace_back("progress");
  return names;
}

std::string bake_keyword_names(KeywordsFor call) {
  std::string names;
  for (const std::string& k : bake_keyword_list(call)) names += (names.empty() ? "" : ", ") + k;
  return names;
}

void ProgressRelay::attach(BakeOptions& options) {
  if (!callback_.is_none()) options.progress = [this](const litbake::BakeProgress& p) { call(p); };
}

void ProgressRelay::call(const litbake::BakeProgress& p) {
  py::gil_scoped_acquire gil;
  if (error_) return;
  try {
    callback_(litbake::stage_info(p.stage).name, p.pass, p.done, p.total, p.elapsed_s);
  } catch (py::error_already_set& e) {
    error_ = std::make_unique<py::error_already_set>(std::move(e));
  }
}

void ProgressRelay::rethrow() {
  if (error_) throw py::error_already_set(*error_);
}

}  // namespace litbake_python

// bake/options.cpp: the option vocabulary (options.h): each option enum's
// names, the `normals` option, validate() with every range and dependency
// of BakeOptions, idle_options(), the list of stages (bake.h) and the scene
// a bake lights (scene_for_bake).
#include <litbake/options.h>

#include <litbake/formats.h>
#include <litbake/rig.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>

namespace litbake {

template <>
std::span<const OptionValue<Shading>> option_values<Shading>() {
  static constexpr OptionValue<Shading> v[] = {
      {Shading::smooth, "smooth"}, {Shading::flat, "flat"}, {Shading::crease, "crease"}};
  return v;
}

template <>
std::span<const OptionValue<NormalWeighting>> option_values<NormalWeighting>() {
  static constexpr OptionValue<NormalWeighting> v[] = {{NormalWeighting::uniform, "uniform"},
                                                       {NormalWeighting::area, "area"},
                                                       {NormalWeighting::angle, "angle"},
                                                       {NormalWeighting::max, "max"}};
  return v;
}

template <>
std::span<const OptionValue<ColorFit>> option_values<ColorFit>() {
  static constexpr OptionValue<ColorFit> v[] = {{ColorFit::point, "point"},
                                                {ColorFit::least_squares, "least-squares"}};
  return v;
}

template <>
std::span<const OptionValue<KernelVariant>> option_values<KernelVariant>() {
  static constexpr OptionValue<KernelVariant> v[] = {{KernelVariant::exact_float, "exact"},
                                                     {KernelVariant::double_precision, "double"},
                                                     {KernelVariant::fast_float, "fast"},
                                                     {KernelVariant::scalar_float, "scalar"}};
  return v;
}

template <>
std::span<const OptionValue<AoMode>> option_values<AoMode>() {
  static constexpr OptionValue<AoMode> v[] = {
      {AoMode::automatic, "auto"}, {AoMode::ambient, "ambient"}, {AoMode::full, "full"}};
  return v;
}

template <>
std::span<const OptionValue<ColorType>> option_values<ColorType>() {
  static constexpr OptionValue<ColorType> v[] = {{ColorType::uchar, "uchar"}, {ColorType::float32, "float"}};
  return v;
}

template <>
std::span<const OptionValue<TextureMode>> option_values<TextureMode>() {
  static constexpr OptionValue<TextureMode> v[] = {
      {TextureMode::keep, "keep"}, {TextureMode::ignore, "ignore"}, {TextureMode::bake, "bake"}};
  return v;
}

template <>
std::span<const OptionValue<LightSource>> option_values<LightSource>() {
  static constexpr OptionValue<LightSource> v[] = {{LightSource::scene, "scene"}, {LightSource::automatic, "auto"}};
  return v;
}

std::string quoted_choices(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s += i + 1 == names.size() ? " or " : ", ";
    s += "'" + names[i] + "'";
  }
  return s;
}

bool parse_normals(std::string_view name, NormalSource& source, NormalWeighting& weighting) {
  if (name == "auto" || name == "file") {
    source = name == "auto" ? NormalSource::automatic : NormalSource::file;
    weighting = NormalWeighting::angle;
    return true;
  }
  if (!parse_option(name, weighting)) return false;
  source = NormalSource::computed;
  return true;
}

std::string normals_name(NormalSource source, NormalWeighting weighting) {
  switch (source) {
    case NormalSource::automatic: return "auto";
    case NormalSource::file: return "file";
    case NormalSource::computed: break;
  }
  return option_name(weighting);
}

std::vector<std::string> normals_names() {
  std::vector<std::string> names = {"auto", "file"};
  for (const std::string& w : option_names<NormalWeighting>()) names.push_back(w);
  return names;
}

glm::vec3 up_option(const std::string& name) {
  glm::vec3 up(0.0f);
  if (!parse_up_axis(name, up)) up = glm::vec3(0.0f);
  return up;
}

std::string option_keyword(std::string_view option) {
  std::string k(option);
  for (char& c : k)
    if (c == '-') c = '_';
  return k;
}

namespace {

// A number as messages show it, to its last digit: the shortest text that
// reads back as the same double ("0.5", "180.0000001", "1e-300", "nan",
// "inf"), a whole number below 2^53 in full ("4294967297") and a larger one
// in scientific form ("1.8446744073709552e+19"), since its digits past the
// 17th are not the ones given.
std::string number_text(double v) {
  char buf[64];
  if (std::fabs(v) < 0x1p53 && v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  const auto [end, ec] = std::fabs(v) >= 0x1p53 && std::isfinite(v)
                             ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific)
                             : std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

OptionError problem(const char* option, const std::string& message) { return OptionError{option, message}; }

// The rule of one number option: [lo, hi] (NaN is never in it), whole
// numbers only for a count, and the message's words before ", got ...".
struct NumberRule {
  const char* option;
  double lo, hi;
  bool whole;
  const char* must;
};

constexpr double kMaxRays = double(1 << 20);

// Every number option's rule, in the order of BakeOptions' fields.
constexpr NumberRule kNumberRules[] = {
    {"crease-angle", 0.0, 180.0, false, "must be a number of degrees from 0 to 180"},
    {"threads", 0.0, 1024.0, true, "must be from 0 (all cores) to 1024"},
    {"shadow-samples", 1.0, kMaxRays, true, "must be from 1 to 1048576 rays"},
    {"ao", 0.0, kMaxRays, true, "must be from 0 (off) to 1048576 rays"},
    // A length is a float, so a positive double that rounds to 0 in float
    // would silently mean the default.
    {"ao-distance", double(FLT_MIN), std::numeric_limits<double>::infinity(), false,
     "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf"},
    {"seed", 0.0, 4294967295.0, true, "must be from 0 to 4294967295"},
    {"bounces", 0.0, 100.0, true, "must be from 0 (off) to 100 bounces"},
    {"bounce-samples", 1.0, kMaxRays, true, "must be from 1 to 1048576 rays"},
    {"noise", 0.0, 255.0, false, "must be 0 (off) or a positive number of 8-bit steps up to 255"},
    {"max-samples", 1.0, kMaxRays, true, "must be from 1 to 1048576 rays"},
    {"error-density", std::numeric_limits<double>::denorm_min(), 1e6, false,
     "must be a positive number up to 1e6 (sub-triangles per triangle)"},
    {"fit-smoothing", 0.0, 1e6, false, "must be a number from 0 to 1e6"},
    {"max-error", 0.0, 255.0, false, "must be 0 (off) or a positive number of 8-bit steps up to 255"},
    {"max-vertices", 1.0, double(std::size_t(1) << 31), true, "must be from 1 to 2147483648"},
};

OptionError check_rule(const NumberRule& r, double v) {
  if (v >= r.lo && v <= r.hi && (!r.whole || v == std::floor(v))) return {};
  return problem(r.option, std::string(r.must) + ", got " + number_text(v));
}

OptionError check_numbers(const BakeOptions& o) {
  const double values[] = {o.crease_angle,       double(o.threads),    double(o.rays.shadow_samples),
                           double(o.rays.ao_samples), o.rays.ao_distance, double(o.rays.seed),
                           double(o.rays.bounces), double(o.rays.bounce_samples),
                           o.rays.noise, double(o.rays.max_samples),
                           o.error_density,      o.fit_smoothing,      o.max_error,
                           double(o.max_vertices)};
  static_assert(std::size(values) == std::size(kNumberRules));
  for (std::size_t i = 0; i < std::size(values); ++i) {
    // An AO distance of 0 is the default length (rays.h).
    if (values[i] == 0.0 && kNumberRules[i].option == std::string_view("ao-distance")) continue;
    if (OptionError e = check_rule(kNumberRules[i], values[i])) return e;
  }
  return {};
}

OptionError check_dependencies(const BakeOptions& o) {
  if (o.write_ao && o.rays.ao_samples == 0) return problem("write-ao", "needs --ao > 0");
  if (o.ao_to_alpha && o.rays.ao_samples == 0) return problem("ao-to-alpha", "needs --ao > 0");
  if (o.rays.noise > 0.0 && o.rays.ao_samples == 0 && !o.rays.shadows && o.rays.bounces == 0)
    return problem("noise", "needs --ao N, --shadows or --bounces N (the bound applies to ambient occlusion, soft "
                            "shadows and bounce gathering)");
  return {};
}

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

OptionError check_view(const BakeOptions& o) {
  if (o.camera)
    if (OptionError e = check_camera(*o.camera)) return e;
  if (o.up) {
    const glm::vec3 u = *o.up;
    const int axes = (u.x != 0.0f) + (u.y != 0.0f) + (u.z != 0.0f);
    if (axes != 1 || std::fabs(u.x + u.y + u.z) != 1.0f) return problem("up", "must be x, y, z, -x, -y or -z");
  }
  return {};
}

bool has_area_light(const Scene& scene) {
  for (const Light& l : scene.lights)
    if (l.area.shape != LightShape::point) return true;
  return false;
}

// The name of the output's format ("OBJ") where that format does not carry
// `what` (FormatCarries::ao, FormatCarries::alpha), and the formats litbake
// writes that do ("PLY, glTF and GLB"); "" where the output's format carries
// it or is none litbake writes.
std::string_view plain_format(const std::string& output, bool FormatCarries::*what, std::string& carriers) {
  const FormatInfo* f = format_for_path(output);
  if (!f || !f->write || f->carries.*what) return {};
  carriers = format_list([what](const FormatInfo& g) { return g.write && g.carries.*what; }, FormatWord::name, "and");
  return f->name;
}

}  // namespace

OptionError check_number(std::string_view option, double value) {
  for (const NumberRule& r : kNumberRules)
    if (option == r.option) return check_rule(r, value);
  return OptionError{std::string(option), "not a number option"};
}

OptionError check_camera(const Camera& c, const char* option) {
  if (!finite3(c.eye) || !finite3(c.target) || !finite3(c.up))
    return problem(option, "eye, target and up must be finite numbers");
  const glm::vec3 dir = c.target - c.eye, side = glm::cross(dir, c.up);
  if (!(glm::length(dir) > 0.0f) || !(glm::length(side) > 0.0f) || !std::isfinite(glm::length(dir)) ||
      !std::isfinite(glm::length(side)))
    return problem(option, "eye and target must differ and up must not be parallel to the view direction");
  return {};
}

OptionError validate(const BakeOptions& options, const std::string& output) {
  for (OptionError (*check)(const BakeOptions&) : {check_numbers, check_dependencies, check_view})
    if (OptionError e = check(options)) return e;
  if (!output.empty() && !options.clamp && options.write.colors != ColorType::float32)
    return problem("hdr", "keeps values outside [0, 1], which needs --colors float");
  return {};
}

namespace {

// `m` with every "--name" turned into its keyword ("needs --ao > 0" ->
// "needs ao > 0").
std::string keyword_message(const std::string& m) {
  std::string text;
  for (std::size_t i = 0; i < m.size();) {
    if (m.compare(i, 2, "--") == 0 && i + 2 < m.size() && std::islower(static_cast<unsigned char>(m[i + 2]))) {
      std::size_t end = i + 2;
      while (end < m.size() && (std::islower(static_cast<unsigned char>(m[end])) || m[end] == '-')) ++end;
      text += option_keyword(std::string_view(m).substr(i + 2, end - i - 2));
      i = end;
    } else {
      text += m[i++];
    }
  }
  return text;
}

// The option as the style spells it, then `separator`, then the message.
std::string styled(const OptionError& e, OptionStyle style, const char* separator) {
  if (style == OptionStyle::cli) return "--" + e.option + separator + e.message;
  return option_keyword(e.option) + separator + keyword_message(e.message);
}

}  // namespace

std::string option_text(const OptionError& error, OptionStyle style) { return styled(error, style, ": "); }

std::string idle_text(const OptionError& idle, OptionStyle style) { return styled(idle, style, " "); }

std::vector<OptionError> idle_options(const BakeOptions& o, const std::vector<std::string>& given, const Scene& scene,
                                      const std::string& output) {
  const auto was_given = [&](const char* name) {
    for (const std::string& g : given)
      if (g == name) return true;
    return false;
  };
  std::vector<OptionError> idle;
  const auto add = [&](const char* option, std::string message) { idle.push_back({option, std::move(message)}); };
  if (was_given("crease-angle") && o.shading != Shading::crease)
    add("crease-angle", "has no effect without --shading crease");
  if (was_given("shadow-samples")) {
    if (!o.rays.shadows) add("shadow-samples", "has no effect without --shadows");
    else if (!has_area_light(scene))
      add("shadow-samples", "has no effect: no light of the scene has an \"area\" (a point light casts one ray)");
  }
  if (o.ao_mode != AoMode::automatic && o.rays.ao_samples == 0)
    add("ao-mode", std::string(option_name(o.ao_mode)) + " has no effect without --ao N");
  if (o.fit_smoothing > 0.0 && o.fit != ColorFit::least_squares)
    add("fit-smoothing", "has no effect without --fit least-squares");
  if (was_given("bounce-samples") && o.rays.bounces == 0) add("bounce-samples", "has no effect without --bounces N");
  if (was_given("max-samples") && o.rays.noise == 0.0) add("max-samples", "has no effect without --noise E");
  if (was_given("max-vertices") && o.max_error == 0.0) add("max-vertices", "has no effect without --max-error");
  if (was_given("error-density") && !o.measure_error && o.fit != ColorFit::least_squares && o.max_error == 0.0)
    add("error-density", "has no effect without --measure-error, --fit least-squares or --max-error");
  if (was_given("up") && o.lights != LightSource::automatic && !scene.rig)
    add("up", "has no effect without --lights auto");
  std::string carriers;
  if (const std::string_view plain = plain_format(output, &FormatCarries::ao, carriers); o.write_ao && !plain.empty())
    add("write-ao", "has no effect on " + std::string(plain) + " output, which has no place for the AO factor (" +
                        carriers + " carry it)");
  if (const std::string_view plain = plain_format(output, &FormatCarries::alpha, carriers);
      o.ao_to_alpha && !plain.empty())
    add("ao-to-alpha", "has no effect on " + std::string(plain) + " output, whose colours have no alpha (" + carriers +
                           " carry it)");
  return idle;
}

std::span<const StageInfo> bake_stages() {
  static constexpr StageInfo stages[] = {
      {Stage::load, "load", "load", &BakeStages::load},
      {Stage::normals, "normals", "normals", &BakeStages::normals},
      {Stage::rays, "rays", "rays", &BakeStages::rays},
      {Stage::shade, "shade", "shade", &BakeStages::shade},
      {Stage::fit, "fit", "fit", &BakeStages::fit},
      {Stage::fit_solve, "fit_solve", "fit solve", &BakeStages::fit_solve},
      {Stage::error, "error", "error", &BakeStages::error},
      {Stage::refine, "refine", "refine", &BakeStages::refine},
      {Stage::write, "write", "write", &BakeStages::write},
  };
  return stages;
}

const StageInfo& stage_info(Stage stage) {
  for (const StageInfo& s : bake_stages())
    if (s.stage == stage) return s;
  return bake_stages().front();
}

AoMode ao_mode_for(const BakeOptions& options, const Scene& scene) {
  if (options.ao_mode != AoMode::automatic) return options.ao_mode;
  return options.lights == LightSource::automatic || scene.rig ? AoMode::full : AoMode::ambient;
}

Status scene_for_bake(const Scene& scene, const BakeOptions& options, std::span<const float> positions, Scene& out) {
  out = scene;
  if (options.camera) {
    out.modelview = look_at(*options.camera);
    out.viewer = true;
  }
  if (options.lights == LightSource::automatic) {
    out.lights.clear();
    if (!out.rig) {
      out.rig = LightRig{};
      out.rig->scene_camera = out.modelview != glm::mat4(1.0f);
    }
  }
  if (out.rig && options.up) out.rig->up = *options.up;
  std::optional<glm::mat4> camera;
  if (options.camera) camera = out.modelview;
  return apply_light_rig(positions, camera, out);
}

}  // namespace litbake

// litbake/options.h: the option vocabulary, the one place where every
// choice of a bake has its names, its parse and its ranges.
//
// Each option enum has one table of (value, name): option_name() and
// parse_option() read it, and the CLI's accepted values, its help, Python's
// keyword values and the docs are these names ("smooth", "least-squares",
// "auto"). validate() holds every range of BakeOptions and every dependency
// between its fields, with one message each; bake_mesh and every other driver
// call it, and so do the CLI (a usage error, exit 2) and Python (litbake.Error)
// before any work. idle_options() says which options given by a front end
// cannot change the result (the CLI prints them as warnings, Python returns
// them in the report).
//
// An option's name is the CLI's long option without the dashes
// ("max-error"); Python's keyword is the same name with '_' for '-'
// ("max_error"). option_keyword() converts.
#pragma once

#include <litbake/bake.h>
#include <litbake/lighting.h>
#include <litbake/normals.h>
#include <litbake/status.h>

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace litbake {
#pragma GCC visibility push(default)  // exported by a shared litbake (docs/library.md)

// One value of an option enum and its name.
template <class E>
struct OptionValue {
  E value;
  const char* name;
};

// The values of an option enum with their names, in the order help texts
// list them. Defined for Shading, NormalWeighting, ColorFit, KernelVariant,
// AoMode, ColorType, TextureMode and LightSource (the extras add Projection,
// render.h).
template <class E>
std::span<const OptionValue<E>> option_values();

// The name of `value` ("" for a value outside the table).
template <class E>
const char* option_name(E value) {
  for (const OptionValue<E>& v : option_values<E>())
    if (v.value == value) return v.name;
  return "";
}

// The value named `name`; false (and `out` unchanged) for any other text.
template <class E>
bool parse_option(std::string_view name, E& out) {
  for (const OptionValue<E>& v : option_values<E>())
    if (name == v.name) {
      out = v.value;
      return true;
    }
  return false;
}

// The names in table order, for a CLI's accepted values.
template <class E>
std::vector<std::string> option_names() {
  std::vector<std::string> names;
  for (const OptionValue<E>& v : option_values<E>()) names.emplace_back(v.name);
  return names;
}

// "'smooth', 'flat' or 'crease'": the names quoted, for messages.
std::string quoted_choices(const std::vector<std::string>& names);

// The `normals` option combines BakeOptions::normals and ::weighting:
// "auto" and "file" (their weighting: the default, angle), or the name of a
// weighting ("uniform", "area", "angle", "max"), which computes the normals
// with it (NormalSource::computed).
bool parse_normals(std::string_view name, NormalSource& source, NormalWeighting& weighting);
std::string normals_name(NormalSource source, NormalWeighting weighting);
std::vector<std::string> normals_names();  // "auto", "file", then the weightings

// The `up` option's value from its name: the axis parse_up_axis (rig.h)
// names ("z", "-y"), or the zero vector for any other text, which
// validate() refuses with the option's one message.
glm::vec3 up_option(const std::string& name);

// "max-error" -> "max_error" (Python's keyword for an option).
std::string option_keyword(std::string_view option);

// A problem with one option: `option` is its name ("max-error"), `message`
// the reason in one line, with the value given ("must be a positive number
// of 8-bit steps, got nan"). No message when there is no problem (a problem
// always has one, even about a name that is no option). A message names other
// options as the CLI spells them ("needs --ao > 0"); option_text() words
// the whole for a front end.
struct OptionError {
  std::string option;
  std::string message;
  explicit operator bool() const { return !message.empty(); }
};

// OptionStyle (bake.h) picks the words: "--ao-to-alpha: needs --ao > 0" or
// "ao_to_alpha: needs ao > 0".
std::string option_text(const OptionError& error, OptionStyle style);

// One number a front end was given for the option named `option` (its
// name, "max-error"), checked by that option's rule before the front end
// stores it: the same ranges validate() applies to the fields, for a value
// that a field could not hold as it is (4294967297 for --threads, an int,
// 1e-300 for --ao-distance, 0 given for --ao-distance, whose field takes 0
// as the default length). A count must be a whole number. The numbers:
// crease-angle, threads, shadow-samples, ao, ao-distance, bounces (0 to
// 100), bounce-samples, noise (0 to 255), max-samples, error-density,
// fit-smoothing, max-error,
// max-vertices and seed (0 to 2^32 - 1); any other
// name is refused ("not a number option").
OptionError check_number(std::string_view option, double value);

// A camera's eye, target and up: finite, the eye apart from the target and
// up not along the view (what gluLookAt needs). `option` names it in the
// message ("camera").
OptionError check_camera(const Camera& camera, const char* option = "camera");

// Every range and every dependency of BakeOptions (the first problem found,
// in the order of the fields). A value that is not a finite number where one
// is needed, a count out of range (threads 0 to 1024, shadow-samples and ao
// up to 2^20, max-vertices 1 to 2^31), an error bound or density that is not
// positive, a dependency unmet (write-ao and ao-to-alpha need ao, a camera
// whose eye equals its target), are each refused here and nowhere else.
// With an `output` file name, also what writing it needs (hdr needs float
// colours); "" checks a bake kept in memory.
OptionError validate(const BakeOptions& options, const std::string& output = "");

// The options among `given` (names, as a front end saw them on its command
// line or keyword list) that cannot change what a bake of `scene` written to
// `output` gives (its format from the name; "" for a bake kept in memory),
// one each: {"up", "has no effect without --lights auto"}. The rules:
// crease-angle without crease shading; shadow-samples without shadows or
// without a light with an area; ao-mode ambient or full without AO; fit-smoothing
// without the least-squares fit; max-vertices without max-error;
// error-density with neither measure-error, the least-squares fit nor
// max-error; bounce-samples without bounces; max-samples without noise; up
// with neither automatic
// lights nor a scene "rig"; write-ao
// and ao-to-alpha to a format without an AO attribute or alpha (OBJ, .om).
// idle_text() words one for a front end.
std::vector<OptionError> idle_options(const BakeOptions& options, const std::vector<std::string>& given,
                                      const Scene& scene, const std::string& output);

// The AO mode a bake of `scene` (as given, before scene_for_bake) with
// `options` shades with: AoMode::automatic is full where the lights are a
// light rig's (LightSource::automatic, or the scene's "rig"), whose three
// lights have no ambient term for AO to scale, and ambient elsewhere (as
// OpenGL's ambient times an occlusion factor); any other mode as it is.
AoMode ao_mode_for(const BakeOptions& options, const Scene& scene);

// OptionStyle::cli: "--up has no effect without --lights auto";
// OptionStyle::keyword: "up has no effect without lights auto".
std::string idle_text(const OptionError& idle, OptionStyle style);

#pragma GCC visibility pop
}  // namespace litbake

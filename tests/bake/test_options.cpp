// tests/bake/test_options.cpp: the option vocabulary (litbake/options.h)
// called directly: each enum's table of names, the `normals` and `up`
// options, the keyword and message wording, check_number and check_camera,
// every rule of validate() at and beyond its bounds (NaN and infinities
// too), and every rule of idle_options(). The expected names, bounds and
// messages are the ones options.h and docs/cli.md state, written out here by
// hand.
#include <litbake/options.h>
#include <litbake/render.h>
#include <litbake/scene.h>

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace litbake;

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::nan("");

// The (value, name) pairs an enum's table must hold, in order.
template <class E>
void expect_table(const std::vector<std::pair<E, std::string>>& expected) {
  const std::span<const OptionValue<E>> table = option_values<E>();
  ASSERT_EQ(table.size(), expected.size());
  std::vector<std::string> names;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(table[i].value, expected[i].first) << i;
    EXPECT_EQ(std::string(table[i].name), expected[i].second) << i;
    EXPECT_EQ(std::string(option_name(expected[i].first)), expected[i].second);
    E parsed = expected[(i + 1) % expected.size()].first;
    EXPECT_TRUE(parse_option(expected[i].second, parsed)) << expected[i].second;
    EXPECT_EQ(parsed, expected[i].first) << expected[i].second;
    names.push_back(expected[i].second);
  }
  EXPECT_EQ(option_names<E>(), names);
}

void expect_problem(const OptionError& e, const std::string& option, const std::string& message) {
  EXPECT_TRUE(bool(e)) << option << ": accepted, expected \"" << message << "\"";
  EXPECT_EQ(e.option, option);
  EXPECT_EQ(e.message, message);
}

void expect_fine(const OptionError& e, const std::string& what) {
  EXPECT_FALSE(bool(e)) << what << ": refused: " << e.option << ": " << e.message;
}

}  // namespace

TEST(OptionVocabulary, EveryEnumsTableInHelpOrder) {
  expect_table<Shading>({{Shading::smooth, "smooth"}, {Shading::flat, "flat"}, {Shading::crease, "crease"}});
  expect_table<NormalWeighting>({{NormalWeighting::uniform, "uniform"},
                                 {NormalWeighting::area, "area"},
                                 {NormalWeighting::angle, "angle"},
                                 {NormalWeighting::max, "max"}});
  expect_table<ColorFit>({{ColorFit::point, "point"}, {ColorFit::least_squares, "least-squares"}});
  expect_table<KernelVariant>({{KernelVariant::exact_float, "exact"},
                               {KernelVariant::double_precision, "double"},
                               {KernelVariant::fast_float, "fast"},
                               {KernelVariant::scalar_float, "scalar"}});
  expect_table<AoMode>({{AoMode::ambient, "ambient"}, {AoMode::full, "full"}});
  expect_table<ColorType>({{ColorType::uchar, "uchar"}, {ColorType::float32, "float"}});
  expect_table<LightSource>({{LightSource::scene, "scene"}, {LightSource::automatic, "auto"}});
  expect_table<Projection>(
      {{Projection::automatic, "auto"}, {Projection::orthographic, "ortho"}, {Projection::perspective, "perspective"}});
}

TEST(OptionVocabulary, ValueOutsideTheTableHasNoName) {
  EXPECT_STREQ(option_name(static_cast<Shading>(3)), "");
  EXPECT_STREQ(option_name(static_cast<ColorFit>(-1)), "");
  EXPECT_STREQ(option_name(static_cast<LightSource>(100)), "");
}

TEST(OptionVocabulary, ParseRefusesAnyOtherTextAndLeavesTheValue) {
  // Names are exact: no other case, no blanks, no prefix, no '_' for '-'.
  for (const char* text : {"", "Smooth", "SMOOTH", " smooth", "smooth ", "smoot", "smoothx", "least_squares"}) {
    Shading s = Shading::crease;
    EXPECT_FALSE(parse_option(text, s)) << "'" << text << "'";
    EXPECT_EQ(s, Shading::crease) << "'" << text << "'";
  }
  ColorFit f = ColorFit::point;
  EXPECT_FALSE(parse_option("least_squares", f));
  EXPECT_EQ(f, ColorFit::point);
  EXPECT_TRUE(parse_option("least-squares", f));
  EXPECT_EQ(f, ColorFit::least_squares);
  // A name with an embedded NUL is not the name before it.
  Shading s = Shading::smooth;
  EXPECT_FALSE(parse_option(std::string_view("flat\0x", 6), s));
  EXPECT_EQ(s, Shading::smooth);
}

TEST(OptionVocabulary, QuotedChoices) {
  EXPECT_EQ(quoted_choices({}), "");
  EXPECT_EQ(quoted_choices({"a"}), "'a'");
  EXPECT_EQ(quoted_choices({"a", "b"}), "'a' or 'b'");
  EXPECT_EQ(quoted_choices({"smooth", "flat", "crease"}), "'smooth', 'flat' or 'crease'");
  EXPECT_EQ(quoted_choices(option_names<KernelVariant>()), "'exact', 'double', 'fast' or 'scalar'");
}

TEST(OptionVocabulary, NormalsCombineTheSourceAndTheWeighting) {
  EXPECT_EQ(normals_names(), (std::vector<std::string>{"auto", "file", "uniform", "area", "angle", "max"}));
  // "auto" and "file" set the weighting to its default, angle, whatever it was.
  NormalSource source = NormalSource::computed;
  NormalWeighting weighting = NormalWeighting::max;
  ASSERT_TRUE(parse_normals("auto", source, weighting));
  EXPECT_EQ(source, NormalSource::automatic);
  EXPECT_EQ(weighting, NormalWeighting::angle);
  weighting = NormalWeighting::uniform;
  ASSERT_TRUE(parse_normals("file", source, weighting));
  EXPECT_EQ(source, NormalSource::file);
  EXPECT_EQ(weighting, NormalWeighting::angle);
  // A weighting's name computes the normals with it.
  const std::pair<const char*, NormalWeighting> weightings[] = {{"uniform", NormalWeighting::uniform},
                                                                {"area", NormalWeighting::area},
                                                                {"angle", NormalWeighting::angle},
                                                                {"max", NormalWeighting::max}};
  for (const auto& [name, w] : weightings) {
    source = NormalSource::file;
    weighting = NormalWeighting::uniform == w ? NormalWeighting::max : NormalWeighting::uniform;
    ASSERT_TRUE(parse_normals(name, source, weighting)) << name;
    EXPECT_EQ(source, NormalSource::computed) << name;
    EXPECT_EQ(weighting, w) << name;
  }
  // Anything else is refused and changes neither.
  for (const char* text : {"", "computed", "automatic", "Auto", "angle ", "smooth"}) {
    source = NormalSource::file;
    weighting = NormalWeighting::area;
    EXPECT_FALSE(parse_normals(text, source, weighting)) << "'" << text << "'";
    EXPECT_EQ(source, NormalSource::file);
    EXPECT_EQ(weighting, NormalWeighting::area);
  }
  // The name of a pair: the source's, where it is not computed (the
  // weighting then does not show), else the weighting's.
  EXPECT_EQ(normals_name(NormalSource::automatic, NormalWeighting::uniform), "auto");
  EXPECT_EQ(normals_name(NormalSource::file, NormalWeighting::max), "file");
  EXPECT_EQ(normals_name(NormalSource::computed, NormalWeighting::uniform), "uniform");
  EXPECT_EQ(normals_name(NormalSource::computed, NormalWeighting::area), "area");
  EXPECT_EQ(normals_name(NormalSource::computed, NormalWeighting::angle), "angle");
  EXPECT_EQ(normals_name(NormalSource::computed, NormalWeighting::max), "max");
  // Every name parses to a pair whose name it is.
  for (const std::string& name : normals_names()) {
    ASSERT_TRUE(parse_normals(name, source, weighting)) << name;
    EXPECT_EQ(normals_name(source, weighting), name);
  }
}

TEST(OptionVocabulary, UpOptionIsAUnitAxisOrZero) {
  const std::pair<const char*, glm::vec3> axes[] = {
      {"x", {1, 0, 0}},  {"y", {0, 1, 0}},  {"z", {0, 0, 1}},  {"+x", {1, 0, 0}}, {"+y", {0, 1, 0}},
      {"+z", {0, 0, 1}}, {"-x", {-1, 0, 0}}, {"-y", {0, -1, 0}}, {"-z", {0, 0, -1}}, {"Z", {0, 0, 1}},
      {"-Y", {0, -1, 0}}};
  for (const auto& [name, axis] : axes) {
    EXPECT_EQ(up_option(name), axis) << name;
    BakeOptions o;
    o.up = up_option(name);
    expect_fine(validate(o), name);
  }
  // Any other text is the zero vector, which validate() refuses with the
  // option's one message.
  for (const char* text : {"", "w", "xy", "--x", "+", "-", " x", "x ", "1", "up"}) {
    EXPECT_EQ(up_option(text), glm::vec3(0.0f)) << "'" << text << "'";
    BakeOptions o;
    o.up = up_option(text);
    expect_problem(validate(o), "up", "must be x, y, z, -x, -y or -z");
  }
}

TEST(OptionVocabulary, KeywordIsTheNameWithUnderscores) {
  EXPECT_EQ(option_keyword("max-error"), "max_error");
  EXPECT_EQ(option_keyword("ao-to-alpha"), "ao_to_alpha");
  EXPECT_EQ(option_keyword("threads"), "threads");
  EXPECT_EQ(option_keyword(""), "");
  EXPECT_EQ(option_keyword("-"), "_");
  EXPECT_EQ(option_keyword("a--b-"), "a__b_");
}

TEST(OptionVocabulary, OptionTextInEachStyle) {
  const OptionError e{"ao-to-alpha", "needs --ao > 0"};
  EXPECT_EQ(option_text(e, OptionStyle::cli), "--ao-to-alpha: needs --ao > 0");
  EXPECT_EQ(option_text(e, OptionStyle::keyword), "ao_to_alpha: needs ao > 0");
  // Every "--name" in the message becomes its keyword; "--" before anything
  // but a lower-case letter stays as it is, and so does the rest.
  const OptionError many{"error-density",
                         "has no effect without --measure-error, --fit least-squares or --max-error"};
  EXPECT_EQ(option_text(many, OptionStyle::cli),
            "--error-density: has no effect without --measure-error, --fit least-squares or --max-error");
  EXPECT_EQ(option_text(many, OptionStyle::keyword),
            "error_density: has no effect without measure_error, fit least-squares or max_error");
  const OptionError dashes{"x", "a -- b --X --1 --"};
  EXPECT_EQ(option_text(dashes, OptionStyle::keyword), "x: a -- b --X --1 --");
  EXPECT_EQ(option_text(dashes, OptionStyle::cli), "--x: a -- b --X --1 --");
  // validate()'s own messages, as the library's Status and Python word them.
  BakeOptions o;
  o.write_ao = true;
  EXPECT_EQ(option_text(validate(o), OptionStyle::keyword), "write_ao: needs ao > 0");
  EXPECT_EQ(option_text(validate(o), OptionStyle::cli), "--write-ao: needs --ao > 0");
}

TEST(OptionVocabulary, IdleTextInEachStyle) {
  const OptionError up{"up", "has no effect without --lights auto"};
  EXPECT_EQ(idle_text(up, OptionStyle::cli), "--up has no effect without --lights auto");
  EXPECT_EQ(idle_text(up, OptionStyle::keyword), "up has no effect without lights auto");
  const OptionError fit{"fit-smoothing", "has no effect without --fit least-squares"};
  EXPECT_EQ(idle_text(fit, OptionStyle::cli), "--fit-smoothing has no effect without --fit least-squares");
  EXPECT_EQ(idle_text(fit, OptionStyle::keyword), "fit_smoothing has no effect without fit least-squares");
}

// ---------------------------------------------------------------------------
// check_number: each number option's rule at its bounds, just beyond them,
// NaN and the infinities. The bounds are options.h's (threads 0 to 1024,
// rays up to 2^20, max-vertices 1 to 2^31, seed 0 to 2^32 - 1, ...).

namespace {

struct Rule {
  const char* option;
  double lo, hi;
  bool whole;
  const char* must;  // the message before ", got ..."
};

const Rule kRules[] = {
    {"crease-angle", 0.0, 180.0, false, "must be a number of degrees from 0 to 180"},
    {"threads", 0.0, 1024.0, true, "must be from 0 (all cores) to 1024"},
    {"shadow-samples", 1.0, 1048576.0, true, "must be from 1 to 1048576 rays"},
    {"ao", 0.0, 1048576.0, true, "must be from 0 (off) to 1048576 rays"},
    {"ao-distance", double(FLT_MIN), kInf, false, "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf"},
    {"seed", 0.0, 4294967295.0, true, "must be from 0 to 4294967295"},
    {"error-density", std::numeric_limits<double>::denorm_min(), 1e6, false,
     "must be a positive number up to 1e6 (sub-triangles per triangle)"},
    {"fit-smoothing", 0.0, 1e6, false, "must be a number from 0 to 1e6"},
    {"max-error", 0.0, 255.0, false, "must be 0 (off) or a positive number of 8-bit steps up to 255"},
    {"max-vertices", 1.0, 2147483648.0, true, "must be from 1 to 2147483648"},
};

}  // namespace

TEST(CheckNumber, EveryRuleAtAndBeyondItsBounds) {
  for (const Rule& r : kRules) {
    SCOPED_TRACE(r.option);
    expect_fine(check_number(r.option, r.lo), "lo");
    expect_fine(check_number(r.option, r.hi), "hi");
    const double below = std::nextafter(r.lo, -kInf);
    const OptionError low = check_number(r.option, below);
    EXPECT_TRUE(bool(low)) << "just below " << r.lo;
    EXPECT_EQ(low.option, r.option);
    EXPECT_EQ(low.message.rfind(std::string(r.must) + ", got ", 0), 0u) << low.message;
    if (r.hi != kInf) {
      const OptionError high = check_number(r.option, std::nextafter(r.hi, kInf));
      EXPECT_TRUE(bool(high)) << "just above " << r.hi;
      EXPECT_EQ(high.option, r.option);
      EXPECT_EQ(high.message.rfind(std::string(r.must) + ", got ", 0), 0u) << high.message;
      expect_problem(check_number(r.option, kInf), r.option, std::string(r.must) + ", got inf");
    } else {
      expect_fine(check_number(r.option, kInf), "inf");
    }
    expect_problem(check_number(r.option, kNaN), r.option, std::string(r.must) + ", got nan");
    expect_problem(check_number(r.option, -kInf), r.option, std::string(r.must) + ", got -inf");
    // A value within the range that is not whole: refused for a count only
    // (every count's range starts at 0 or 1).
    if (r.whole) {
      ASSERT_TRUE(r.lo == 0.0 || r.lo == 1.0);
      expect_problem(check_number(r.option, r.lo + 0.5), r.option,
                     std::string(r.must) + (r.lo == 0.0 ? ", got 0.5" : ", got 1.5"));
    } else {
      expect_fine(check_number(r.option, std::floor((r.lo + std::min(r.hi, 1e6)) / 2) + 0.5), "a fraction");
    }
  }
}

TEST(CheckNumber, MessagesShowTheValueGiven) {
  // Whole numbers in full, others as %g.
  expect_problem(check_number("threads", 4294967297.0), "threads",
                 "must be from 0 (all cores) to 1024, got 4294967297");
  expect_problem(check_number("threads", -1), "threads", "must be from 0 (all cores) to 1024, got -1");
  expect_problem(check_number("threads", 1025), "threads", "must be from 0 (all cores) to 1024, got 1025");
  expect_problem(check_number("seed", 4294967296.0), "seed", "must be from 0 to 4294967295, got 4294967296");
  expect_problem(check_number("max-vertices", 0), "max-vertices", "must be from 1 to 2147483648, got 0");
  expect_problem(check_number("max-vertices", 2147483649.0), "max-vertices",
                 "must be from 1 to 2147483648, got 2147483649");
  expect_problem(check_number("shadow-samples", 0), "shadow-samples", "must be from 1 to 1048576 rays, got 0");
  expect_problem(check_number("ao", 1048577), "ao", "must be from 0 (off) to 1048576 rays, got 1048577");
  expect_problem(check_number("crease-angle", 180.5), "crease-angle",
                 "must be a number of degrees from 0 to 180, got 180.5");
  expect_problem(check_number("max-error", 255.5), "max-error",
                 "must be 0 (off) or a positive number of 8-bit steps up to 255, got 255.5");
  expect_problem(check_number("fit-smoothing", -0.25), "fit-smoothing", "must be a number from 0 to 1e6, got -0.25");
  expect_problem(check_number("error-density", 0), "error-density",
                 "must be a positive number up to 1e6 (sub-triangles per triangle), got 0");
  // --ao-distance: 0 is refused here (the field takes 0 as the default
  // length, so a front end must not store a given 0), and so is a positive
  // double that rounds to 0 in float.
  expect_problem(check_number("ao-distance", 0), "ao-distance",
                 "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf, got 0");
  expect_problem(check_number("ao-distance", 1e-300), "ao-distance",
                 "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf, got 1e-300");
  expect_fine(check_number("ao-distance", 1e300), "1e300");
  // -0 is 0.
  expect_fine(check_number("crease-angle", -0.0), "-0");
  expect_fine(check_number("threads", -0.0), "-0");
}

TEST(CheckNumber, OtherNamesAreNotNumberOptions) {
  for (const char* name : {"shading", "normals", "max_error", "Threads", "up", "camera", "ao-mode"})
    expect_problem(check_number(name, 1.0), name, "not a number option");
}

// ---------------------------------------------------------------------------
// check_camera: what gluLookAt needs.

TEST(CheckCamera, FiniteApartAndUpNotAlongTheView) {
  expect_fine(check_camera(Camera{}), "OpenGL's default view");
  expect_fine(check_camera(Camera{{0, 0, 5}, {0, 0, 0}, {0, 1, 0}}), "looking down -z");
  expect_fine(check_camera(Camera{{1, 2, 3}, {-4, 5, 6}, {0, 0, 1}}), "oblique");
  // up need not be perpendicular to the view, only not parallel to it.
  expect_fine(check_camera(Camera{{0, 0, 5}, {0, 0, 0}, {0, 1, -1}}), "up leaning");
  const std::string apart = "eye and target must differ and up must not be parallel to the view direction";
  expect_problem(check_camera(Camera{{1, 1, 1}, {1, 1, 1}, {0, 1, 0}}), "camera", apart);
  expect_problem(check_camera(Camera{{0, 0, 0}, {0, 0, -1}, {0, 0, 1}}), "camera", apart);
  expect_problem(check_camera(Camera{{0, 0, 0}, {0, 0, -1}, {0, 0, -3}}), "camera", apart);
  expect_problem(check_camera(Camera{{0, 0, 0}, {0, 0, -1}, {0, 0, 0}}), "camera", apart);
  // A view whose length overflows float (gluLookAt normalizes it) or
  // underflows to 0.
  expect_problem(check_camera(Camera{{-3e38f, 0, 0}, {3e38f, 0, 0}, {0, 1, 0}}), "camera", apart);
  expect_problem(check_camera(Camera{{0, 0, 0}, {1e-45f, 0, 0}, {0, 1, 0}}), "camera", apart);
  expect_fine(check_camera(Camera{{0, 0, 0}, {1e-10f, 0, 0}, {0, 1, 0}}), "a short view");
  const std::string finite = "eye, target and up must be finite numbers";
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  expect_problem(check_camera(Camera{{nan, 0, 0}, {0, 0, -1}, {0, 1, 0}}), "camera", finite);
  expect_problem(check_camera(Camera{{0, 0, 0}, {0, inf, -1}, {0, 1, 0}}), "camera", finite);
  expect_problem(check_camera(Camera{{0, 0, 0}, {0, 0, -1}, {0, 1, -inf}}), "camera", finite);
  // The option the message names.
  expect_problem(check_camera(Camera{{1, 1, 1}, {1, 1, 1}, {0, 1, 0}}, "render-camera"), "render-camera", apart);
}

// ---------------------------------------------------------------------------
// validate: every range and dependency of BakeOptions, on its field.

namespace {

// One field of BakeOptions set to a value given as a double.
using Setter = void (*)(BakeOptions&, double);

struct FieldRule {
  const char* option;
  Setter set;
};

const FieldRule kFields[] = {
    {"crease-angle", [](BakeOptions& o, double v) { o.crease_angle = v; }},
    {"error-density", [](BakeOptions& o, double v) { o.error_density = v; }},
    {"fit-smoothing", [](BakeOptions& o, double v) { o.fit_smoothing = v; }},
    {"max-error", [](BakeOptions& o, double v) { o.max_error = v; }},
};

}  // namespace

TEST(Validate, DefaultsAreValid) {
  expect_fine(validate(BakeOptions{}), "defaults");
  expect_fine(validate(BakeOptions{}, "out.ply"), "defaults to a file");
}

TEST(Validate, DoubleFieldsAtAndBeyondTheirBounds) {
  for (const FieldRule& f : kFields) {
    SCOPED_TRACE(f.option);
    const Rule* rule = nullptr;
    for (const Rule& r : kRules)
      if (std::string(r.option) == f.option) rule = &r;
    ASSERT_NE(rule, nullptr);
    for (double ok : {rule->lo, rule->hi}) {
      BakeOptions o;
      f.set(o, ok);
      expect_fine(validate(o), std::to_string(ok));
    }
    for (double bad : {std::nextafter(rule->lo, -kInf), std::nextafter(rule->hi, kInf), kNaN, kInf, -kInf}) {
      BakeOptions o;
      f.set(o, bad);
      const OptionError e = validate(o);
      EXPECT_TRUE(bool(e)) << bad;
      EXPECT_EQ(e.option, f.option) << bad;
      EXPECT_EQ(e.message.rfind(std::string(rule->must) + ", got ", 0), 0u) << e.message;
    }
  }
}

TEST(Validate, CountFieldsAtAndBeyondTheirBounds) {
  const auto check = [](const char* option, auto set, std::vector<double> ok, std::vector<double> bad) {
    SCOPED_TRACE(option);
    for (double v : ok) {
      BakeOptions o;
      set(o, v);
      expect_fine(validate(o), std::to_string(v));
    }
    for (double v : bad) {
      BakeOptions o;
      set(o, v);
      EXPECT_EQ(validate(o).option, option) << v;
    }
  };
  check("threads", [](BakeOptions& o, double v) { o.threads = int(v); }, {0, 1, 1024}, {-1, 1025, 2147483647.0});
  check("shadow-samples", [](BakeOptions& o, double v) { o.rays.shadow_samples = int(v); }, {1, 1048576},
        {0, -1, 1048577});
  check("ao", [](BakeOptions& o, double v) { o.rays.ao_samples = int(v); }, {0, 1, 1048576}, {-1, 1048577});
  check("max-vertices", [](BakeOptions& o, double v) { o.max_vertices = std::size_t(v); }, {1, 2147483648.0},
        {0, 2147483649.0});
  // The seed's field holds every value of its range and no other.
  for (std::uint32_t seed : {0u, 1u, 4294967295u}) {
    BakeOptions o;
    o.rays.seed = seed;
    expect_fine(validate(o), std::to_string(seed));
  }
  BakeOptions o;
  o.max_vertices = std::numeric_limits<std::size_t>::max();
  expect_problem(validate(o), "max-vertices", "must be from 1 to 2147483648, got 1.8446744073709552e+19");
  o = {};
  o.threads = -5;
  expect_problem(validate(o), "threads", "must be from 0 (all cores) to 1024, got -5");
}

TEST(Validate, AoDistanceZeroIsTheDefaultLength) {
  // The field's 0 (and the default) is the default length; any other value
  // must be at least FLT_MIN, or +inf.
  for (double ok : {0.0, double(FLT_MIN), 1.0, 1e300, kInf}) {
    BakeOptions o;
    o.rays.ao_distance = ok;
    expect_fine(validate(o), std::to_string(ok));
  }
  const std::string must = "must be a positive number of at least 1.2e-38 (FLT_MIN), or inf, got ";
  const std::pair<double, const char*> bad[] = {{1e-300, "1e-300"},
                                                {std::nextafter(double(FLT_MIN), 0.0), "1.1754943508222874e-38"},
                                                {-1.0, "-1"},
                                                {-kInf, "-inf"},
                                                {kNaN, "nan"},
                                                {-std::numeric_limits<double>::denorm_min(), "-5e-324"}};
  for (const auto& [v, text] : bad) {
    BakeOptions o;
    o.rays.ao_distance = v;
    expect_problem(validate(o), "ao-distance", must + text);
  }
}

TEST(Validate, FirstProblemInTheOrderOfTheFields) {
  BakeOptions o;
  o.max_error = -1;
  o.threads = -1;
  o.crease_angle = 200;
  EXPECT_EQ(validate(o).option, "crease-angle");
  o.crease_angle = 30;
  EXPECT_EQ(validate(o).option, "threads");
  o.threads = 0;
  EXPECT_EQ(validate(o).option, "max-error");
  // Ranges come before dependencies, dependencies before the view.
  o = {};
  o.write_ao = true;
  o.up = glm::vec3(0.0f);
  o.fit_smoothing = kNaN;
  EXPECT_EQ(validate(o).option, "fit-smoothing");
  o.fit_smoothing = 0;
  EXPECT_EQ(validate(o).option, "write-ao");
  o.write_ao = false;
  EXPECT_EQ(validate(o).option, "up");
}

TEST(Validate, WriteAoAndAoToAlphaNeedAo) {
  BakeOptions o;
  o.write_ao = true;
  expect_problem(validate(o), "write-ao", "needs --ao > 0");
  o.rays.ao_samples = 1;
  expect_fine(validate(o), "write-ao with ao 1");
  o = {};
  o.ao_to_alpha = true;
  expect_problem(validate(o), "ao-to-alpha", "needs --ao > 0");
  o.rays.ao_samples = 16;
  expect_fine(validate(o), "ao-to-alpha with ao 16");
}

TEST(Validate, CameraAndUp) {
  BakeOptions o;
  o.camera = Camera{{0, 0, 3}, {0, 0, 3}, {0, 1, 0}};
  expect_problem(validate(o), "camera",
                 "eye and target must differ and up must not be parallel to the view direction");
  o.camera = Camera{{0, 0, 3}, {0, 0, 0}, {0, 1, 0}};
  expect_fine(validate(o), "camera");
  o.camera->eye.x = std::nanf("");
  expect_problem(validate(o), "camera", "eye, target and up must be finite numbers");
  // up: exactly one of the six unit axes.
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  for (const glm::vec3 bad : {glm::vec3(0, 0, 0), glm::vec3(0, 0, 2), glm::vec3(0, 0.5f, 0), glm::vec3(1, 1, 0),
                              glm::vec3(0.6f, 0.8f, 0), glm::vec3(nan, 0, 0), glm::vec3(0, inf, 0),
                              glm::vec3(0, std::nextafter(1.0f, 2.0f), 0), glm::vec3(1, 0, -1)}) {
    o = {};
    o.up = bad;
    expect_problem(validate(o), "up", "must be x, y, z, -x, -y or -z");
  }
  for (const glm::vec3 good : {glm::vec3(1, 0, 0), glm::vec3(0, -1, 0), glm::vec3(0, 0, 1), glm::vec3(-0.0f, 0, -1)}) {
    o = {};
    o.up = good;
    expect_fine(validate(o), "unit axis");
  }
}

TEST(Validate, HdrNeedsFloatColoursWhenWritten) {
  BakeOptions o;
  o.clamp = false;
  expect_fine(validate(o), "hdr in memory");
  expect_problem(validate(o, "out.ply"), "hdr", "keeps values outside [0, 1], which needs --colors float");
  expect_problem(validate(o, "out.glb"), "hdr", "keeps values outside [0, 1], which needs --colors float");
  o.write.colors = ColorType::float32;
  expect_fine(validate(o, "out.ply"), "hdr with float colours");
  o = {};
  o.write.colors = ColorType::float32;
  expect_fine(validate(o, "out.ply"), "clamped float colours");
}

// ---------------------------------------------------------------------------
// idle_options: each rule where it applies and where it does not.

namespace {

Scene point_light_scene() { return default_scene(); }

Scene sphere_light_scene() {
  Scene s = default_scene();
  s.lights[0].area.shape = LightShape::sphere;
  s.lights[0].area.radius = 0.1f;
  s.lights[0].area.angle = 5.0f;
  return s;
}

// The idle options as "name: message".
std::vector<std::string> idle(const BakeOptions& o, const std::vector<std::string>& given,
                              const Scene& scene = point_light_scene(), const std::string& output = "out.ply") {
  std::vector<std::string> out;
  for (const OptionError& e : idle_options(o, given, scene, output)) out.push_back(e.option + ": " + e.message);
  return out;
}

using Lines = std::vector<std::string>;

}  // namespace

TEST(IdleOptions, NothingGivenNothingIdle) {
  EXPECT_EQ(idle(BakeOptions{}, {}), Lines{});
  EXPECT_EQ(idle(BakeOptions{}, {"shading", "normals", "threads", "lights"}), Lines{});
}

TEST(IdleOptions, CreaseAngleWithoutCreaseShading) {
  BakeOptions o;
  EXPECT_EQ(idle(o, {"crease-angle"}), Lines{"crease-angle: has no effect without --shading crease"});
  o.shading = Shading::flat;
  EXPECT_EQ(idle(o, {"crease-angle"}), Lines{"crease-angle: has no effect without --shading crease"});
  o.shading = Shading::crease;
  EXPECT_EQ(idle(o, {"crease-angle"}), Lines{});
  o.shading = Shading::smooth;
  EXPECT_EQ(idle(o, {}), Lines{});  // the default angle, not given
}

TEST(IdleOptions, ShadowSamplesNeedShadowsAndALightWithAnArea) {
  BakeOptions o;
  EXPECT_EQ(idle(o, {"shadow-samples"}), Lines{"shadow-samples: has no effect without --shadows"});
  o.rays.shadows = true;
  EXPECT_EQ(idle(o, {"shadow-samples"}),
            Lines{"shadow-samples: has no effect: no light of the scene has an \"area\" (a point light casts one ray)"});
  EXPECT_EQ(idle(o, {"shadow-samples"}, sphere_light_scene()), Lines{});
  Scene disk = default_scene();
  disk.lights.push_back(Light::light0());
  disk.lights[1].area.shape = LightShape::disk;
  disk.lights[1].area.radius = 0.5f;
  EXPECT_EQ(idle(o, {"shadow-samples"}, disk), Lines{});
  Scene none = default_scene();
  none.lights.clear();
  EXPECT_EQ(idle(o, {"shadow-samples"}, none).size(), 1u);
  EXPECT_EQ(idle(o, {}), Lines{});
}

TEST(IdleOptions, FullAoModeWithoutAo) {
  BakeOptions o;
  o.ao_mode = AoMode::full;
  // Whether or not a front end names it: the mode is not the default.
  EXPECT_EQ(idle(o, {}), Lines{"ao-mode: full has no effect without --ao N"});
  EXPECT_EQ(idle(o, {"ao-mode"}), Lines{"ao-mode: full has no effect without --ao N"});
  o.rays.ao_samples = 4;
  EXPECT_EQ(idle(o, {"ao-mode"}), Lines{});
  o = {};
  EXPECT_EQ(idle(o, {"ao-mode"}), Lines{});  // ambient, the default
}

TEST(IdleOptions, FitSmoothingWithoutTheFit) {
  BakeOptions o;
  o.fit_smoothing = 0.5;
  EXPECT_EQ(idle(o, {}), Lines{"fit-smoothing: has no effect without --fit least-squares"});
  o.fit = ColorFit::least_squares;
  EXPECT_EQ(idle(o, {"fit-smoothing"}), Lines{});
  o = {};
  o.fit_smoothing = 0.0;
  EXPECT_EQ(idle(o, {"fit-smoothing"}), Lines{});  // 0: no smoothing asked for
}

TEST(IdleOptions, MaxVerticesWithoutMaxError) {
  BakeOptions o;
  EXPECT_EQ(idle(o, {"max-vertices"}), Lines{"max-vertices: has no effect without --max-error"});
  o.max_error = 1.0;
  EXPECT_EQ(idle(o, {"max-vertices"}), Lines{});
}

TEST(IdleOptions, ErrorDensityWithoutAMeasureOrAFit) {
  const std::string line = "error-density: has no effect without --measure-error, --fit least-squares or --max-error";
  BakeOptions o;
  EXPECT_EQ(idle(o, {"error-density"}), Lines{line});
  o.measure_error = true;
  EXPECT_EQ(idle(o, {"error-density"}), Lines{});
  o = {};
  o.fit = ColorFit::least_squares;
  EXPECT_EQ(idle(o, {"error-density"}), Lines{});
  o = {};
  o.max_error = 2.0;
  EXPECT_EQ(idle(o, {"error-density"}), Lines{});
}

TEST(IdleOptions, UpWithoutTheRig) {
  BakeOptions o;
  EXPECT_EQ(idle(o, {"up"}), Lines{"up: has no effect without --lights auto"});
  o.lights = LightSource::automatic;
  EXPECT_EQ(idle(o, {"up"}), Lines{});
  o = {};
  Scene rigged = default_scene();
  rigged.rig = LightRig{};
  EXPECT_EQ(idle(o, {"up"}, rigged), Lines{});
}

TEST(IdleOptions, AoAttributeAndAlphaNeedAFormatThatCarriesThem) {
  BakeOptions o;
  o.rays.ao_samples = 8;
  o.write_ao = true;
  EXPECT_EQ(idle(o, {"write-ao"}, point_light_scene(), "m.obj"),
            Lines{"write-ao: has no effect on OBJ output, which has no place for the AO factor (PLY, glTF and GLB "
                  "carry it)"});
  EXPECT_EQ(idle(o, {}, point_light_scene(), "dir/M.OM"),
            Lines{"write-ao: has no effect on .om output, which has no place for the AO factor (PLY, glTF and GLB "
                  "carry it)"});
  for (const char* carrier : {"m.ply", "m.gltf", "m.glb", "", "m.xyz", "m.stl"})
    EXPECT_EQ(idle(o, {"write-ao"}, point_light_scene(), carrier), Lines{}) << carrier;
  o.write_ao = false;
  o.ao_to_alpha = true;
  EXPECT_EQ(idle(o, {"ao-to-alpha"}, point_light_scene(), "m.obj"),
            Lines{"ao-to-alpha: has no effect on OBJ output, whose colours have no alpha (PLY, glTF and GLB carry "
                  "it)"});
  EXPECT_EQ(idle(o, {}, point_light_scene(), "m.om").size(), 1u);
  for (const char* carrier : {"m.ply", "m.gltf", "m.glb", ""})
    EXPECT_EQ(idle(o, {"ao-to-alpha"}, point_light_scene(), carrier), Lines{}) << carrier;
}

TEST(IdleOptions, EveryRuleAtOnceInTheirOrder) {
  BakeOptions o;
  o.ao_mode = AoMode::full;
  o.fit_smoothing = 1.0;
  o.write_ao = true;     // without AO: validate() refuses it, idle_options still words it
  o.ao_to_alpha = true;
  const Lines all = idle(o, {"crease-angle", "shadow-samples", "max-vertices", "error-density", "up"},
                         point_light_scene(), "out.obj");
  ASSERT_EQ(all.size(), 9u);
  const char* order[] = {"crease-angle", "shadow-samples", "ao-mode", "fit-smoothing", "max-vertices",
                         "error-density", "up",            "write-ao", "ao-to-alpha"};
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].rfind(std::string(order[i]) + ": ", 0), 0u) << all[i];
}

// ---------------------------------------------------------------------------
// Two promises of options.h that the code does not keep (failing tests for
// the lead): a message shows "the value given", and check_number refuses
// "any other name".

namespace {

// The number after ", got " in a message, read back; false where there is none.
bool shown_value(const std::string& message, double& value) {
  const std::size_t at = message.rfind(", got ");
  if (at == std::string::npos) return false;
  const std::string text = message.substr(at + 6);
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0';
}

}  // namespace

TEST(CheckNumber, MessagesShowTheValueGivenToItsLastDigit) {
  // "--crease-angle 180.0000001" is refused with "..., got 180", a value
  // the same rule accepts; "--max-vertices 18446744073709551615" with
  // "got 1.84467e+19". The number shown should read back as the number
  // refused.
  const std::pair<const char*, double> refused[] = {
      {"crease-angle", 180.0000001},
      {"crease-angle", std::nextafter(180.0, kInf)},
      {"max-error", 255.000001},
      {"fit-smoothing", 1000000.5},
      {"ao-distance", std::nextafter(double(FLT_MIN), 0.0)},
      {"max-vertices", 18446744073709551615.0},
      {"threads", 1024.25},
      {"error-density", 1e6 * (1 + 1e-12)},
  };
  for (const auto& [option, v] : refused) {
    const OptionError e = check_number(option, v);
    ASSERT_TRUE(bool(e)) << option << " " << v;
    double shown = 0.0;
    ASSERT_TRUE(shown_value(e.message, shown)) << e.message;
    EXPECT_EQ(shown, v) << option << " " << std::setprecision(17) << v << ": \"" << e.message << "\"";
  }
}

TEST(CheckNumber, AnEmptyNameIsRefusedToo) {
  // OptionError's bool is "option not empty", so the refusal of the name ""
  // reads as no problem.
  const OptionError e = check_number("", 1.0);
  EXPECT_TRUE(bool(e)) << "check_number(\"\", 1) accepted, message \"" << e.message << "\"";
  EXPECT_EQ(e.message, "not a number option");
}

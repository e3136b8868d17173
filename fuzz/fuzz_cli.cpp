// libFuzzer target: the litbake program's argument parsing (CLI11 and the
// subcommands' own checks, src/cli/), and the commands it then runs on a tiny
// mesh and scene.
//
// Input: the arguments after the program name, separated by NUL bytes. Each
// run happens in a private temporary directory, emptied and refilled first
// with mesh.obj (a tetrahedron, with mesh.mtl) and scene.json; the command
// works there (the process changes directory for the call and back after)
// with its stdout and stderr going nowhere (LITBAKE_FUZZ_VERBOSE=1 in the
// environment keeps them, and prints the arguments and the exit status: for
// replaying one input). Checked: it returns 0, 1 or 2 and nothing crashes.
//
// What the fuzzer may ask for is limited so that the command stays in that
// directory and finishes fast:
//  - no argument containing '/' or "..": every file named is in the
//    directory (no symlinks are ever made there);
//  - no decimal number of 3 or more digits, no hexadecimal (0x), binary (0b)
//    or exponent (1e5) numbers, no WxH picture or gen: mesh over 1024
//    pixels or vertices, no gen:icosphere above level 4;
//  - the work the arguments ask for, in rays (see work()), at most
//    kWorkLimit: a 1024-vertex mesh with --error-density 99 alone takes 17 s
//    under the fuzz build's sanitizers and coverage;
//  - `render` and `compare` get "--size=4x3" unless a --size is given
//    (their defaults are 800x600 and 480x360), and `bake --max-error`
//    gets "--max-vertices=64" unless a budget is given (the default,
//    1,000,000 vertices, takes minutes from the tetrahedron), both right
//    after the subcommand's word.
// Because of the directory change, run it with absolute corpus and
// -artifact_prefix paths (scripts/fuzz.sh does).
#include "fuzz_support.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <streambuf>
#include <string_view>
#include <vector>

int litbake_cli_main(int argc, char** argv);  // fuzz/cli_main.cpp

namespace {

constexpr char kMesh[] =
    "mtllib mesh.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "vn 0 0 -1\n"
    "usemtl red\n"
    "f 1//1 3//1 2//1\nf 1 2 4\n"
    "usemtl blue\n"
    "f 1 4 3\nf 2 3 4\n";
constexpr char kMtl[] =
    "newmtl red\nKa 0.2 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\n"
    "newmtl blue\nKd 0.1 0.1 0.8\nd 0.5\n";
constexpr char kScene[] =
    "{\"light_model\": {\"ambient\": [0.1, 0.1, 0.1, 1], \"two_side\": true},\n"
    " \"lights\": [{\"position\": [2, 3, 4, 1], \"area\": {\"shape\": \"sphere\", \"radius\": 0.5}},\n"
    "            {\"position\": [0, 0, 3, 1], \"spot_direction\": [0, 0, -1], \"spot_cutoff\": 45,\n"
    "             \"cast_shadows\": false}]}\n";

struct NullBuf : std::streambuf {
  int overflow(int c) override { return c == traits_type::eof() ? 0 : c; }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

// Calls f(w, h) for every "<digits>x<digits>" (or X) in `a`: picture sizes
// and generated meshes.
template <class F>
void for_each_product(std::string_view a, F&& f) {
  const auto digit = [&](std::size_t i) { return std::isdigit(static_cast<unsigned char>(a[i])) != 0; };
  for (std::size_t x = a.find_first_of("xX"); x != std::string_view::npos; x = a.find_first_of("xX", x + 1)) {
    std::size_t b = x, e = x + 1;
    while (b > 0 && digit(b - 1)) --b;
    while (e < a.size() && digit(e)) ++e;
    if (b < x && e > x + 1)
      f(std::strtod(std::string(a.substr(b, x - b)).c_str(), nullptr),
        std::strtod(std::string(a.substr(x + 1, e - x - 1)).c_str(), nullptr));
  }
}

// The level of a "gen:icosphere:LEVEL" in `a`, or -1.
int icosphere_level(std::string_view a) {
  int level = -1;
  if (const auto p = a.find("gen:icosphere:"); p != std::string_view::npos)
    if (std::sscanf(std::string(a.substr(p + 14)).c_str(), "%d", &level) != 1) level = -1;
  return level;
}

// Numbers the CLI would take as large: 3 or more digits, hexadecimal or
// binary (0x, 0b), exponents; a product over 1024 or an icosphere above
// level 4.
bool too_big(std::string_view a) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(a[i]);
    if (!std::isdigit(c)) continue;
    if (i > 0 && std::isdigit(static_cast<unsigned char>(a[i - 1]))) continue;  // start of a run only
    std::size_t j = i;
    while (j < a.size() && std::isdigit(static_cast<unsigned char>(a[j]))) ++j;
    if (j - i >= 3) return true;
    if (j < a.size()) {
      const char n = a[j];
      if (a[i] == '0' && j == i + 1 && (n == 'x' || n == 'X' || n == 'b' || n == 'B')) return true;  // 0x.. 0b..
      if (n == 'e' || n == 'E') return true;  // 1e5
    }
  }
  bool big = false;
  for_each_product(a, [&](double w, double h) { big = big || w * h > 1024; });
  return big || icosphere_level(a) > 4;
}

// The work the arguments ask for, in rays (a vertex lit once counts as one):
// every input's vertices (the tetrahedron 4, a gen: mesh its count) times
// the rays per vertex of the terms that are on, each at its given count or
// its default (AO, the two scene lights' shadow rays, the bounce gather;
// --noise lets a term draw up to --max-samples), times the error tools'
// samples per vertex (3 x --error-density; 8 times that for the least-squares
// fit, whose bounded solve runs a few rounds of sparse iterations) and the
// refinement's growth to its vertex budget; plus each picture's rays
// (W x H x --samples^2). compare bakes and draws about 8 variants. The 10 ms
// that the limit's work takes in a release build is about a second under the
// fuzz build's sanitizers and coverage.
constexpr double kWorkLimit = 100000;

double work(const std::vector<std::string>& args) {
  auto given = [&](std::string_view name) -> const char* {
    const char* value = nullptr;  // the last occurrence wins, as in CLI11
    for (std::size_t i = 1; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == name) value = i + 1 < args.size() ? args[i + 1].c_str() : "";
      if (a.size() > name.size() && a.compare(0, name.size(), name) == 0 && a[name.size()] == '=')
        value = a.c_str() + name.size() + 1;
    }
    return value;
  };
  auto count = [&](std::string_view name, double fallback) {
    const char* value = given(name);
    if (!value) return fallback;
    const double v = std::strtod(value, nullptr);
    return v >= 1 && v < 1e6 ? std::ceil(v) : v > 0 && v < 1 ? 1.0 : fallback;  // else the CLI refuses it
  };
  double vertices = 0, pixels = 0;
  bool compare = false, render = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    compare = compare || a == "compare";
    render = render || a == "render";
    if (a == "mesh.obj") vertices += 4;
    if (const int level = icosphere_level(a); level > 0) vertices += std::ldexp(10.0, 2 * level) + 2;
    for_each_product(a, [&](double w, double h) { (a.rfind("gen:", 0) == 0 ? vertices : pixels) += w * h; });
  }
  const bool noisy = given("--noise") != nullptr;
  const double cap = noisy ? count("--max-samples", 1024) : 0;
  const double ao = given("--ao") ? std::max(count("--ao", 0), cap) : 0;
  const double shadows = given("--shadows") ? 2 * std::max(count("--shadow-samples", 16), cap) : 0;
  const double bounces = given("--bounces") ? count("--bounces", 0) : 0;
  const double gather = bounces > 0 ? count("--bounce-samples", 64) + bounces : 0;
  const bool fit = given("--fit") && std::string_view(given("--fit")) != "point";
  const bool error = given("--measure-error") || fit || given("--max-error");
  if (given("--max-error")) vertices = 2 * std::max(vertices, count("--max-vertices", 1e6));
  const double samples = error ? 3 * count("--error-density", 4) * (fit ? 8 : 1) : 1;
  const double per_vertex = (1 + ao + shadows + gather) * samples;
  const double per_pixel = render || compare ? count("--samples", 4) * count("--samples", 4) : 0;
  return (vertices * per_vertex + pixels * per_pixel) * (compare ? 8 : 1);
}

void refill(const std::string& dir) {
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) std::filesystem::remove_all(e.path(), ec);
  litbake::fuzz::TempDir::write("mesh.obj", kMesh, sizeof kMesh - 1);
  litbake::fuzz::TempDir::write("mesh.mtl", kMtl, sizeof kMtl - 1);
  litbake::fuzz::TempDir::write("scene.json", kScene, sizeof kScene - 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  std::vector<std::string> args{"litbake"};
  {
    std::string cur;
    for (std::size_t i = 0; i < size; ++i) {
      if (data[i] == 0) {
        args.push_back(cur);
        cur.clear();
      } else {
        cur.push_back(char(data[i]));
      }
    }
    if (size > 0) args.push_back(cur);
  }
  if (args.size() > 40) return 0;
  bool picture = false, sized = false, refined = false, budget = false;
  std::size_t command = 0;  // the first subcommand's word
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.find('/') != std::string::npos || a.find("..") != std::string::npos || too_big(a)) return 0;
    picture = picture || a == "render" || a == "compare";
    if (!command && (a == "bake" || a == "render" || a == "compare" || a == "info")) command = i;
    sized = sized || a.rfind("--size", 0) == 0;
    refined = refined || a.rfind("--max-error", 0) == 0;
    budget = budget || a.rfind("--max-vertices", 0) == 0;
  }
  // Right after the subcommand's word, where no option before them can take
  // them for its value (`compare mesh.obj -o` would name its output
  // "--size=4x3" and draw at the default size).
  const auto add = [&](const char* option) {
    args.insert(command ? args.begin() + std::ptrdiff_t(command) + 1 : args.end(), option);
  };
  if (picture && !sized) add("--size=4x3");
  if (refined && !budget) add("--max-vertices=64");
  if (work(args) > kWorkLimit) return 0;

  const std::string& dir = litbake::fuzz::TempDir::path();
  refill(dir);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // stdout and stderr to nowhere: C stdio through a /dev/null FILE, C++
  // streams through a null buffer. File descriptors 1 and 2 stay as they are,
  // so libFuzzer's and the sanitizers' reports still reach the terminal.
  static const bool verbose = std::getenv("LITBAKE_FUZZ_VERBOSE") != nullptr;
  static std::FILE* devnull = std::fopen("/dev/null", "w");
  static NullBuf nullbuf;
  if (!devnull) std::abort();
  if (verbose) {
    for (const std::string& a : args) std::fprintf(stderr, "'%s' ", a.c_str());
    std::fprintf(stderr, "(work %.0f)\n", work(args));
  }
  const int here = ::open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (here < 0 || ::chdir(dir.c_str()) != 0) std::abort();
  std::FILE* const out = stdout;
  std::FILE* const err = stderr;
  std::streambuf* const cout_buf = verbose ? std::cout.rdbuf() : std::cout.rdbuf(&nullbuf);
  std::streambuf* const cerr_buf = verbose ? std::cerr.rdbuf() : std::cerr.rdbuf(&nullbuf);
  if (!verbose) {
    stdout = devnull;
    stderr = devnull;
  }

  const int rc = litbake_cli_main(int(args.size()), argv.data());

  stdout = out;
  stderr = err;
  std::cout.rdbuf(cout_buf);
  std::cerr.rdbuf(cerr_buf);
  std::fflush(devnull);
  if (::fchdir(here) != 0) std::abort();
  ::close(here);
  if (verbose) std::fprintf(stderr, "litbake fuzz: exit status %d\n", rc);
  if (rc != 0 && rc != 1 && rc != 2) {
    std::fprintf(stderr, "litbake fuzz: the CLI returned %d\n", rc);
    std::abort();
  }
  return 0;
}

// python/litbake_module.cpp: the `litbake` Python module (pybind11). It maps
// numpy arrays to the library's meshes and back: load, bake, write, render,
// and Scene, the lighting state. docs/python.md describes the API, which
// arrays are copied and which are not, the errors and the threading.
//
// Arrays in: any real dtype, layout and byte order, of the documented shape
// (arrays.h: converted by numpy where they are not C-contiguous native
// float32 / uint32). The library's Mesh and BakedMesh own std::vector
// arrays, so an input array is copied once into them; outputs are the
// library's vectors themselves, handed to numpy without a copy (a capsule
// owns each vector). bake's keywords are the CLI's bake options
// (bake_keywords.h).
#include "arrays.h"
#include "bake_keywords.h"
#include "base/memory.h"
#include "base/parallel.h"

#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/image.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/normals.h>
#include <litbake/options.h>
#include <litbake/render.h>
#include <litbake/scene.h>
#include <litbake/version.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

using litbake_python::ArrayView;
using litbake_python::Error;
using litbake_python::fail;
using litbake_python::optional_view;
using litbake_python::type_name;
using litbake_python::view_of;

// A library failure as litbake.Error: "<path>: <message>" when it is about a
// file (the CLI's "litbake: error: <path>: <message>" without the prefix).
void check(const litbake::Status& s, const std::string& path = "") {
  if (!s) fail(path.empty() ? s.message : path + ": " + s.message);
}

// The report as a dict, through the library's own JSON.
py::object report_dict(const litbake::BakeReport& report) {
  return py::module_::import("json").attr("loads")(report.to_json());
}

// str or os.PathLike -> a file name.
std::string path_of(const py::handle& obj, const char* name) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::hasattr(obj, "__fspath__")) {
    py::object p = py::module_::import("os").attr("fspath")(obj);
    if (py::isinstance<py::str>(p)) return p.cast<std::string>();
  }
  fail(std::string(name) + ": expected a path (str or os.PathLike), got " +
       type_name(obj));
}

// The module's one copy of an input array. A large copy is a fresh buffer
// touched once, where first-touch page faults cost more than the copy itself
// (4 KiB pages: ~9,000 faults for a 1M-vertex mesh's positions and
// triangles), so it is backed in huge pages before it is written, as the
// readers' arrays are (base/memory.h).
template <class T>
void copy_into(std::vector<T>& dst, const ArrayView<T>& v) {
  litbake::detail::assign_huge(dst, v.data, v.data + v.size());
}

// Hands a vector to numpy without copying: a capsule owns it and frees it
// with the array. cols == 0 gives a 1-D array.
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, py::ssize_t cols) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  if (cols == 0) return py::array_t<T>({py::ssize_t(owned->size())}, owned->data(), owner);
  return py::array_t<T>({py::ssize_t(owned->size()) / cols, cols}, owned->data(), owner);
}

// The checks of a bake's input arrays: what validate_mesh checks (finite
// positions, indices in range) and the counts a loader gathers for the
// report (faces with a repeated index, unusable normals), read from the
// caller's arrays. Each function checks elements [first, last) of an array;
// the loops are branch-free on the floats' bits (a float is finite when its
// exponent bits are not all ones), and they vectorize, compiled twice
// (target_clones: AVX2 where the CPU has it, else the baseline; AVX-512
// measured slower). mesh_of runs them chunk by chunk as it copies
// (copy_checked), so that each chunk is read from memory once.
struct InputChecks {
  std::size_t non_finite = 0, unusable_normals = 0, repeated_index_faces = 0;
  bool out_of_range = false;
};

inline std::uint32_t bits_of(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}
inline std::uint32_t non_finite_bits(std::uint32_t b) { return (b & 0x7f800000u) == 0x7f800000u; }

#define LITBAKE_CHECK_CLONES __attribute__((target_clones("avx2", "default")))

LITBAKE_CHECK_CLONES void check_positions(const float* p, std::size_t first, std::size_t last, InputChecks& c) {
  std::uint32_t bad = 0;
  for (std::size_t i = first; i < last; ++i) bad += non_finite_bits(bits_of(p[i]));
  c.non_finite += bad;
}

// litbake::usable_normal, on the bits.
LITBAKE_CHECK_CLONES void check_normals(const float* n, std::size_t first, std::size_t last, InputChecks& c) {
  std::uint32_t unusable = 0;
  for (std::size_t i = first; i < last; i += 3) {
    const std::uint32_t x = bits_of(n[i]), y = bits_of(n[i + 1]), z = bits_of(n[i + 2]);
    const std::uint32_t finite = !non_finite_bits(x) & !non_finite_bits(y) & !non_finite_bits(z);
    const std::uint32_t nonzero = ((x | y | z) & 0x7fffffffu) != 0;
    unusable += !(finite & nonzero);
  }
  c.unusable_normals += unusable;
}

LITBAKE_CHECK_CLONES void check_triangles(const std::uint32_t* t, std::size_t first, std::size_t last,
                                          std::size_t vertices, InputChecks& c) {
  const std::uint32_t nv = std::uint32_t(std::min<std::size_t>(vertices, 0xffffffffu));
  std::uint32_t out = 0, repeated = 0;
  for (std::size_t i = first; i < last; ++i) out |= t[i] >= nv;
  for (std::size_t i = first; i < last; i += 3)
    repeated += std::uint32_t(t[i] == t[i + 1]) | std::uint32_t(t[i + 1] == t[i + 2]) | std::uint32_t(t[i] == t[i + 2]);
  c.out_of_range |= out != 0;
  c.repeated_index_faces += repeated;
}

// The triangles index `vertices` vertices; the message is validate_mesh's.
void check_indices(const ArrayView<std::uint32_t>& tris, std::size_t vertices) {
  InputChecks c;
  check_triangles(tris.data, 0, tris.size(), vertices, c);
  if (!c.out_of_range) return;
  for (std::size_t i = 0; i < tris.size(); ++i)
    if (tris.data[i] >= vertices)
      fail("face " + std::to_string(i / 3) + " uses vertex index " + std::to_string(tris.data[i]) + ", but there are " +
           std::to_string(vertices) + " vertices");
}

// copy_into with check(first, last) run on each chunk of the caller's array
// just before the chunk is copied: the copy then reads what the check
// brought into the cache, and the array is read from memory once instead of
// twice. Chunks of 3 x 4096 values (48 KiB of floats) keep whole triangles
// and normals (check_triangles and check_normals step by 3).
template <class T, class Check>
void copy_checked(std::vector<T>& dst, const ArrayView<T>& v, Check&& check) {
  constexpr std::size_t kChunk = 3 * 4096;
  const std::size_t n = v.size();
  dst.clear();
  litbake::detail::reserve_huge(dst, n);
  for (std::size_t first = 0; first < n; first += kChunk) {
    const std::size_t last = std::min(n, first + kChunk);
    check(first, last);
    dst.insert(dst.end(), v.data + first, v.data + last);
  }
}

// --- Scene -------------------------------------------------------------------

// A scene from JSON text, a dict, a path or a Scene; None is default_scene(),
// the scene the CLI bakes without --scene. A str whose first non-blank
// character is '{' is JSON text; any other str, and an os.PathLike, is a path.
litbake::Scene scene_from(const py::handle& obj) {
  litbake::Scene scene = litbake::default_scene();
  if (obj.is_none()) return scene;
  if (py::isinstance<litbake::Scene>(obj)) return obj.cast<litbake::Scene>();
  if (py::isinstance<py::dict>(obj)) {
    const std::string text = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
    check(litbake::parse_scene(text, scene));
    return scene;
  }
  if (py::isinstance<py::str>(obj)) {
    const std::string s = obj.cast<std::string>();
    const auto first = s.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && s[first] == '{') {
      check(litbake::parse_scene(s, scene));
      return scene;
    }
  }
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    const std::string path = path_of(obj, "scene");
    check(litbake::load_scene(path, scene), path);
    return scene;
  }
  fail("scene: expected a litbake.Scene, a dict, JSON text or a path, got " +
       type_name(obj));
}

py::object scene_dict(const litbake::Scene& s) {
  return py::module_::import("json").attr("loads")(litbake::scene_to_json(s));
}

// --- load --------------------------------------------------------------------

// Per-vertex normals of a loaded mesh: the file's when it has one per vertex
// (PLY, OFF), or when its per-corner normals (OBJ) agree at every vertex.
// Returns false (and leaves `out` empty) when some vertex's corners differ.
bool per_vertex_normals(litbake::Mesh& m, std::vector<float>& out, std::size_t& disagreeing) {
  disagreeing = 0;
  if (m.normals.empty()) return false;
  if (m.corner_normals.empty()) {
    out = std::move(m.normals);
    return true;
  }
  const std::size_t nv = m.vertex_count();
  std::vector<std::uint32_t> record(nv, litbake::kNoNormal);  // the normal of the vertex's first corner
  std::vector<char> seen(nv, 0), differs(nv, 0);
  for (std::size_t c = 0; c < m.triangles.size(); ++c) {
    const std::uint32_t v = m.triangles[c], n = m.corner_normals[c];
    if (!seen[v]) {
      seen[v] = 1;
      record[v] = n;
    } else if (record[v] != n) {
      differs[v] = 1;
    }
  }
  for (char d : differs) disagreeing += std::size_t(d);
  if (disagreeing) return false;
  out.assign(3 * nv, 0.0f);
  for (std::size_t v = 0; v < nv; ++v) {
    // An unused vertex, or one whose corners have no normal, gets (0, 0, 0),
    // which a bake replaces by the computed normal (as for a file's).
    if (record[v] == litbake::kNoNormal) continue;
    std::memcpy(&out[3 * v], &m.normals[3 * std::size_t(record[v])], 3 * sizeof(float));
  }
  return true;
}

py::dict load_file(const py::object& path_obj, bool read_outside_folder) {
  const std::string path = path_of(path_obj, "path");
  litbake::LoadLimits limits;
  limits.read_outside_folder = read_outside_folder;
  litbake::Mesh mesh;
  litbake::Warnings warnings;
  std::vector<float> normals;
  bool have_normals = false;
  std::size_t disagreeing = 0;
  {
    py::gil_scoped_release release;
    check(litbake::load_mesh(path, mesh, warnings, limits), path);
    have_normals = per_vertex_normals(mesh, normals, disagreeing);
  }
  if (disagreeing)
    warnings.push_back("the file's per-corner normals differ at " + std::to_string(disagreeing) +
                       " vertices: normals are not returned (a bake of these arrays computes them)");
  if (!mesh.materials.empty())
    warnings.push_back("the file's materials are not returned (a bake of these arrays uses the scene's material)");
  py::dict d;
  const std::size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
  d["positions"] = to_numpy(std::move(mesh.positions), 3);
  d["triangles"] = to_numpy(std::move(mesh.triangles), 3);
  d["normals"] = have_normals ? py::object(to_numpy(std::move(normals), 3)) : py::none();
  d["colors"] = mesh.colors.empty() ? py::object(py::none()) : py::object(to_numpy(std::move(mesh.colors), 4));
  d["vertex_count"] = nv;
  d["triangle_count"] = nt;
  py::list texts;  // as the bake report's JSON gives them (warning_text)
  for (const litbake::Warning& w : warnings) texts.append(litbake::warning_text(w));
  d["warnings"] = texts;
  return d;
}

// --- bake --------------------------------------------------------------------

// The mesh bake_mesh reads: the one copy of the input arrays (a Mesh owns
// std::vectors), checked as they are copied (InputChecks, copy_checked)
// with the counts a loader gathers for the report: the positions and
// normals in one task, the triangles in another. Normals are copied only where the bake reads them
// (smooth shading from the given normals), colours only where the scene's
// color_material does. Runs without the GIL.
litbake::Status mesh_of(const ArrayView<float>& P, const ArrayView<std::uint32_t>& T,
                        const std::optional<ArrayView<float>>& N, const std::optional<ArrayView<float>>& C,
                        const litbake::Scene& scene, const litbake::BakeOptions& opt, litbake::Mesh& mesh) {
  const bool reads_normals = opt.shading == litbake::Shading::smooth &&
                             (opt.normals == litbake::NormalSource::automatic ||
                              opt.normals == litbake::NormalSource::file);
  InputChecks vertex_checks, face_checks;
  tbb::parallel_invoke(
      [&] {
        copy_checked(mesh.positions, P, [&](std::size_t a, std::size_t b) { check_positions(P.data, a, b, vertex_checks); });
        if (!N) return;
        const auto normals = [&](std::size_t a, std::size_t b) { check_normals(N->data, a, b, vertex_checks); };
        if (reads_normals) copy_checked(mesh.normals, *N, normals);
        else normals(0, N->size());
      },
      [&] {
        copy_checked(mesh.triangles, T,
                     [&](std::size_t a, std::size_t b) { check_triangles(T.data, a, b, P.rows, face_checks); });
      });
  if (C && scene.color_material != litbake::ColorMaterial::none) copy_into(mesh.colors, *C);
  const InputChecks checks{vertex_checks.non_finite, vertex_checks.unusable_normals, face_checks.repeated_index_faces,
                           face_checks.out_of_range};
  // Where a check fails, validate_mesh itself gives the message.
  if (checks.non_finite || checks.out_of_range)
    if (litbake::Status s = litbake::validate_mesh(mesh); !s) return s;
  mesh.counts.file_vertices = P.rows;
  mesh.counts.file_faces = T.rows;
  mesh.counts.repeated_index_faces = checks.repeated_index_faces;
  mesh.counts.invalid_normals = checks.unusable_normals;
  return litbake::Status::success();
}

// d["report"], the report as a dict, and d["warnings"]: the options that
// changed nothing (idle_options), then the bake's own.
void add_report(py::dict& d, const litbake::BakeReport& report, const std::vector<litbake::OptionError>& idle) {
  d["report"] = report_dict(report);
  py::list warnings;
  for (const litbake::OptionError& i : idle) warnings.append(litbake::idle_text(i, litbake::OptionStyle::keyword));
  for (const litbake::Warning& w : report.warnings) warnings.append(litbake::warning_text(w));
  d["warnings"] = warnings;
}

// The bake's arrays, report and warnings as a dict (add_report).
py::dict result_dict(litbake::BakeResult& result, const std::vector<litbake::OptionError>& idle) {
  litbake::BakedMesh& out = result.mesh;
  py::dict d;
  d["positions"] = to_numpy(std::move(out.positions), 3);
  d["triangles"] = to_numpy(std::move(out.triangles), 3);
  d["colors"] = to_numpy(std::move(out.colors), 4);
  d["normals"] = to_numpy(std::move(out.normals), 3);
  if (!out.ao.empty()) d["ao"] = to_numpy(std::move(out.ao), 0);
  add_report(d, result.report, idle);
  return d;
}

py::dict bake_arrays(const py::object& positions_obj, const py::object& triangles_obj,
                     const py::object& normals_obj, const py::object& colors_obj, const py::object& scene_obj,
                     const py::kwargs& kwargs) {
  const auto P = view_of<float>(positions_obj, "positions", 3);
  const auto T = view_of<std::uint32_t>(triangles_obj, "triangles", 3);
  if (P.rows >= std::size_t(litbake::kNoNormal)) fail("positions: more vertices than 32-bit indices can address");
  const auto N = optional_view<float>(normals_obj, "normals", 3, py::ssize_t(P.rows));
  const auto C = optional_view<float>(colors_obj, "colors", 4, py::ssize_t(P.rows));
  litbake_python::BakeKeywords kw = litbake_python::bake_keywords(kwargs);
  const litbake::Scene scene = scene_from(scene_obj);
  const std::vector<litbake::OptionError> idle = litbake::idle_options(kw.options, kw.given, scene, "");
  litbake_python::ProgressRelay relay(kw.progress);
  relay.attach(kw.options);

  litbake::BakeResult result;
  litbake::Status baked;
  {
    py::gil_scoped_release release;
    // The rvalue bake_mesh moves the copy into the result where the output
    // can use it as it is (smooth shading), so there is no second copy.
    // `threads` limits the copy as well as the bake.
    const auto threads = litbake::detail::limit_threads(kw.options.threads);
    litbake::Mesh mesh;
    baked = mesh_of(P, T, N, C, scene, kw.options, mesh);
    if (baked) baked = litbake::bake_mesh(std::move(mesh), scene, kw.options, result);
  }
  relay.rethrow();
  check(baked);
  return result_dict(result, idle);
}

// --- bake_file -----------------------------------------------------------------

py::dict bake_file_paths(const py::object& input_obj, const py::object& output_obj, const py::object& scene_obj,
                         const py::kwargs& kwargs) {
  const std::string input = path_of(input_obj, "input"), output = path_of(output_obj, "output");
  litbake_python::BakeKeywords kw = litbake_python::bake_keywords(kwargs, litbake_python::KeywordsFor::bake_file);
  const litbake::Scene scene = scene_from(scene_obj);
  const std::vector<litbake::OptionError> idle = litbake::idle_options(kw.options, kw.given, scene, output);
  litbake_python::ProgressRelay relay(kw.progress);
  relay.attach(kw.options);
  litbake::BakeReport report;
  std::string failed;
  litbake::Status baked;
  {
    py::gil_scoped_release release;
    baked = litbake::bake_file(input, output, scene, kw.options, report, failed);
  }
  relay.rethrow();
  check(baked, failed);
  py::dict d;
  add_report(d, report, idle);
  return d;
}

// The vocabulary's value named `text` for the argument `name`.
template <class E>
E choice_of(const char* name, const std::string& text) {
  E value{};
  if (!litbake::parse_option(text, value))
    fail(std::string(name) + ": expected " + litbake::quoted_choices(litbake::option_names<E>()) + ", got '" + text +
         "'");
  return value;
}

// --- write -------------------------------------------------------------------

void write_arrays(const py::object& path_obj, const py::object& positions_obj, const py::object& triangles_obj,
                  const py::object& colors_obj, const py::object& normals_obj, const py::object& ao_obj, bool ascii,
                  const std::string& color_type) {
  const std::string path = path_of(path_obj, "path");
  const auto P = view_of<float>(positions_obj, "positions", 3);
  const auto T = view_of<std::uint32_t>(triangles_obj, "triangles", 3);
  const auto C = view_of<float>(colors_obj, "colors", 4, py::ssize_t(P.rows));
  const auto N = optional_view<float>(normals_obj, "normals", 3, py::ssize_t(P.rows));
  const auto A = optional_view<float>(ao_obj, "ao", 0, py::ssize_t(P.rows));
  litbake::WriteOptions wo;
  wo.ascii = ascii;
  wo.colors = choice_of<litbake::ColorType>("color_type", color_type);
  wo.normals = N.has_value();
  py::gil_scoped_release release;
  check_indices(T, P.rows);
  // write_mesh reads a BakedMesh of std::vectors: one copy of each array.
  litbake::BakedMesh mesh;
  copy_into(mesh.positions, P);
  copy_into(mesh.triangles, T);
  copy_into(mesh.colors, C);
  if (N) copy_into(mesh.normals, *N);
  if (A) copy_into(mesh.ao, *A);
  check(litbake::write_mesh(path, mesh, wo), path);
}

// --- render ------------------------------------------------------------------

// The camera's view matrix (mesh space -> eye space): None is the identity
// (the CLI's default without --scene); a Scene gives its modelview; a dict
// {"eye", "target", "up"} is the scene format's "camera" (checked by the
// scene parser); a 4x4 array is the matrix itself, in the usual row-major
// mathematical layout (view @ [x, y, z, 1]).
glm::mat4 camera_of(const py::handle& obj) {
  if (obj.is_none()) return glm::mat4(1.0f);
  if (py::isinstance<litbake::Scene>(obj)) return obj.cast<litbake::Scene>().modelview;
  if (py::isinstance<py::dict>(obj)) {
    py::dict wrapped;
    wrapped["camera"] = obj;
    return scene_from(wrapped).modelview;
  }
  const py::array a = py::array::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    fail("camera: expected None, a litbake.Scene, a dict {'eye', 'target', 'up'} or a 4x4 matrix");
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!m) fail("camera: the 4x4 matrix must hold numbers");
  glm::mat4 v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double x = m.at(r, c);
      if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()))
        fail("camera: the matrix must hold finite float values");
      v[c][r] = float(x);
    }
  return v;
}

py::array_t<std::uint8_t> render_arrays(const py::object& positions_obj, const py::object& triangles_obj,
                                        const py::object& colors_obj, const py::object& path_obj,
                                        const py::object& size, const py::object& camera, int samples,
                                        const py::object& background, const std::string& projection,
                                        double margin, std::int64_t threads) {
  const auto P = view_of<float>(positions_obj, "positions", 3);
  const auto T = view_of<std::uint32_t>(triangles_obj, "triangles", 3);
  const auto C = optional_view<float>(colors_obj, "colors", 4, py::ssize_t(P.rows));
  std::optional<std::string> path;
  if (!path_obj.is_none()) path = path_of(path_obj, "path");
  litbake::RenderOptions ro;
  std::pair<int, int> wh;
  try {
    wh = size.cast<std::pair<int, int>>();
  } catch (const py::cast_error&) {
    fail("size: expected (width, height), two ints");
  }
  if (wh.first < 1 || wh.second < 1 || wh.first > 16384 || wh.second > 16384)
    fail("size: expected (width, height) with both from 1 to 16384, got (" + std::to_string(wh.first) + ", " +
         std::to_string(wh.second) + ")");
  ro.width = wh.first;
  ro.height = wh.second;
  if (samples < 1 || samples > 16) fail("samples: must be in [1, 16], got " + std::to_string(samples));
  ro.samples = samples;
  std::vector<double> bg;
  try {
    bg = background.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    fail("background: expected (r, g, b) or (r, g, b, a)");
  }
  if (bg.size() != 3 && bg.size() != 4) fail("background: expected (r, g, b) or (r, g, b, a)");
  for (double c : bg)
    if (!(c >= 0.0 && c <= 1.0)) fail("background: values must be in [0, 1]");
  ro.background = glm::vec4(float(bg[0]), float(bg[1]), float(bg[2]), bg.size() == 4 ? float(bg[3]) : 1.0f);
  ro.projection = choice_of<litbake::Projection>("projection", projection);
  if (!(margin >= 0.0 && margin < 0.5)) fail("margin: must be in [0, 0.5), got " + std::to_string(margin));
  ro.margin = float(margin);
  if (litbake::OptionError e = litbake::check_number("threads", double(threads)))
    fail(litbake::option_text(e, litbake::OptionStyle::keyword));
  ro.threads = int(threads);
  const glm::mat4 view = camera_of(camera);

  litbake::Image image;
  {
    py::gil_scoped_release release;
    check_indices(T, P.rows);
    // render_mesh reads a BakedMesh of std::vectors: one copy of each array.
    litbake::BakedMesh mesh;
    copy_into(mesh.positions, P);
    copy_into(mesh.triangles, T);
    if (C) copy_into(mesh.colors, *C);
    else mesh.colors.assign(4 * P.rows, 0.8f);  // light grey, as `litbake render` draws a mesh without colours
    litbake::View v;
    check(litbake::fit_view(mesh.positions, view, ro, v));
    check(litbake::render_mesh(mesh, v, ro, image));
    if (path) check(litbake::write_png(*path, image), *path);
  }
  const py::ssize_t w = image.width, h = image.height;
  auto* owned = new std::vector<std::uint8_t>(std::move(image.rgba));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
  return py::array_t<std::uint8_t>({h, w, py::ssize_t(4)}, owned->data(), owner);
}

// litbake.Scene: the lighting state, from the sources scene_from takes.
void bind_scene(py::module_& m) {
  py::class_<litbake::Scene>(m, "Scene",
                             "The lighting state (OpenGL 2.1 fixed-function lighting), as in a scene JSON file\n"
                             "(docs/scene-format.md). Validated by the library's scene parser, with the CLI's\n"
                             "messages.")
      .def(py::init([](const py::object& source) { return scene_from(source); }), "source"_a = py::none(),
           "Scene(source=None)\n\n"
           "source: None (OpenGL's default state with light 0, what the CLI bakes without --scene), a dict in\n"
           "the scene format, JSON text (a str starting with '{'), a path (str or os.PathLike) to a scene file,\n"
           "or another Scene (copied). Keys left out keep OpenGL's defaults. Raises litbake.Error with the\n"
           "parser's message, e.g. 'lights[0].spot_cutoff: must be in [0, 90] or 180, got 95'; for a file,\n"
           "prefixed by its path.")
      .def("to_dict", &scene_dict,
           "The scene as a dict in the scene format, every field written (modelview as 16 numbers,\n"
           "column-major). Scene(scene.to_dict()) is the same scene.")
      .def("to_json", [](const litbake::Scene& s) { return litbake::scene_to_json(s); },
           "The scene as JSON text (the library's scene_to_json).")
      .def(
          "__eq__",
          [](const litbake::Scene& a, const litbake::Scene& b) {
            return litbake::scene_to_json(a) == litbake::scene_to_json(b);
          },
          py::is_operator())
      .def("__repr__", [](const litbake::Scene& s) {
        return "litbake.Scene(" + std::to_string(s.lights.size()) + (s.lights.size() == 1 ? " light)" : " lights)");
      })
      .def_property_readonly("light_count", [](const litbake::Scene& s) { return s.lights.size(); },
                             "The number of enabled lights.");
}

}  // namespace

PYBIND11_MODULE(litbake, m) {
  m.doc() =
      "litbake: bakes OpenGL 2.1 fixed-function lighting into mesh vertex colours.\n\n"
      "Arrays are numpy: positions (n, 3), triangles (m, 3), normals (n, 3), colors (n, 4) RGBA, of any\n"
      "real dtype (triangles: any integer dtype), layout and byte order; C-contiguous float32 (triangles\n"
      "uint32) is read in place, anything else converted. Failures raise litbake.Error with the library's\n"
      "message. See docs/python.md.";
  m.attr("__version__") = LITBAKE_VERSION_STRING;
  py::register_exception<Error>(m, "Error", PyExc_Exception);
  m.attr("Error").attr("__doc__") =
      "A litbake failure: a bad argument or array, a scene that does not validate, a file that cannot be\n"
      "read or written. str(e) is the library's message (prefixed by the file name for file errors).";

  bind_scene(m);

  m.def("load", &load_file, "path"_a, py::kw_only(), "read_outside_folder"_a = false,
        "load(path, *, read_outside_folder=False) -> dict\n\n"
        "Reads a mesh file (.obj, .ply, .off, .stl) with the library's loaders: polygons triangulated, the\n"
        "file's own space and units. Side files (MTL libraries, glTF buffers) are read from the mesh's\n"
        "folder and below only; read_outside_folder=True allows relative paths and links outside it\n"
        "(never absolute paths or URLs), as the CLI's --read-outside-folder. Returns a dict:\n"
        "  positions (n, 3) float32, triangles (m, 3) uint32,\n"
        "  normals (n, 3) float32 or None (per-vertex file normals; OBJ per-corner normals only when each\n"
        "    vertex's corners agree, else None and a warning),\n"
        "  colors (n, 4) float32 RGBA in [0, 1] or None,\n"
        "  vertex_count, triangle_count (ints), warnings (list of str).\n"
        "The arrays are the loader's own buffers (no copy). Raises litbake.Error ('<path>: <message>').");

  m.def("bake", &bake_arrays, "positions"_a, "triangles"_a, "normals"_a = py::none(), "colors"_a = py::none(),
        "scene"_a = py::none(),
        ("bake(positions, triangles, normals=None, colors=None, scene=None, **options) -> dict\n\n"
         "Lights the mesh as `litbake bake` does (the library's bake_mesh).\n"
         "  positions (n, 3) floats, triangles (m, 3) integers (counter-clockwise = front), normals (n, 3)\n"
         "    or None, colors (n, 4) or None (used with the scene's color_material);\n"
         "  scene: a Scene, a dict, JSON text, a path, or None (OpenGL's default with light 0).\n"
         "Options: the CLI's bake options in snake_case, with its defaults and its checks (the library's\n"
         "validate; docs/python.md has the table): " +
         litbake_python::bake_keyword_names() +
         ".\n"
         "  normals_from is the CLI's --normals ('auto', 'file' or a weighting; `normals` is the array);\n"
         "  hdr=True keeps values outside [0, 1]; colors ('uchar', 'float') is what the error measurement\n"
         "  quantizes to; camera: 9 numbers eye, target, up, a dict {'eye', 'target', 'up'} or None;\n"
         "  up: 'x', 'y', 'z', '-x', '-y', '-z'; write_ao defaults to ao > 0; seed fixes the sample\n"
         "  patterns; progress: a callable(stage, pass, done, total, elapsed), called with the GIL held.\n"
         "Returns a dict: positions, triangles, colors (k, 4) float32, normals (k, 3) float32 (the normals\n"
         "lit), ao (k,) float32 with write_ao, report (dict: the library's report JSON: counts, stages in\n"
         "seconds, warnings, error, refine), and warnings (list of str: the options that changed nothing,\n"
         "then the bake's warnings). The inputs are copied once; the outputs are the library's own buffers.\n"
         "The GIL is released while baking. Raises litbake.Error for bad arrays or options, non-finite\n"
         "positions, out-of-range indices; TypeError for an unknown keyword.")
            .c_str());

  m.attr("bake_keywords") = py::tuple(py::cast(litbake_python::bake_keyword_list()));

  const litbake_python::KeywordsFor files = litbake_python::KeywordsFor::bake_file;
  m.def("bake_file", &bake_file_paths, "input"_a, "output"_a, "scene"_a = py::none(),
        ("bake_file(input, output, scene=None, **options) -> dict\n\n"
         "Bakes a mesh file into an output file as `litbake bake INPUT -o OUTPUT` does (the library's\n"
         "bake_file): the input's asset kept where the output's format can keep it (a glTF's hierarchy,\n"
         "materials, textures and other attributes; an OBJ's groups, materials and library; a PLY's other\n"
         "properties and comments; an OBJ's materials and PNG or JPEG textures in glTF), a warning naming\n"
         "what it cannot keep; written atomically, never over the input or a file the input reads unless\n"
         "force=True. scene: as bake's. Options: bake's, with the CLI's defaults (write_ao off unless\n"
         "given), and the CLI's options of how the file is read and written: " +
         litbake_python::bake_keyword_names(files) +
         ".\n"
         "  materials: 'file' (the file's materials where present) or 'scene'; texture: 'keep', 'ignore'\n"
         "  or 'bake'; ascii, write_normals, force, read_outside_folder: as --ascii, --write-normals,\n"
         "  --force, --read-outside-folder.\n"
         "Returns a dict: report (the library's report JSON) and warnings (list of str: the options that\n"
         "changed nothing, then the bake's warnings). The GIL is released while baking. Raises\n"
         "litbake.Error ('<path>: <message>' naming the file it is about); TypeError for an unknown keyword.")
            .c_str());
  m.attr("bake_file_keywords") = py::tuple(py::cast(litbake_python::bake_keyword_list(files)));

  m.def("write", &write_arrays, "path"_a, "positions"_a, "triangles"_a, "colors"_a, "normals"_a = py::none(),
        "ao"_a = py::none(), py::kw_only(), "ascii"_a = false, "color_type"_a = "uchar",
        "write(path, positions, triangles, colors, normals=None, ao=None, *, ascii=False, color_type='uchar')\n\n"
        "Writes a baked mesh with the library's writers, chosen by extension: .ply, .obj, .gltf, .glb;\n"
        "atomically (a temporary file renamed into place). The same arrays give the same bytes as\n"
        "`litbake bake` with the matching options (--write-normals for normals, --write-ao for ao,\n"
        "--ascii, --colors float). colors (n, 4); normals (n, 3); ao (n,) (any real dtype).\n"
        "The arrays are copied once (the writers take the library's BakedMesh). The GIL is released.\n"
        "Raises litbake.Error ('<path>: <message>' for I/O errors).");

  m.def("render", &render_arrays, "positions"_a, "triangles"_a, "colors"_a, "path"_a = py::none(),
        "size"_a = std::make_pair(800, 600), "camera"_a = py::none(), py::kw_only(), "samples"_a = 4,
        "background"_a = std::vector<double>{1.0, 1.0, 1.0, 1.0}, "projection"_a = "auto", "margin"_a = 0.05,
        "threads"_a = 0,
        "render(positions, triangles, colors, path=None, size=(800, 600), camera=None, *, samples=4,\n"
        "       background=(1, 1, 1, 1), projection='auto', margin=0.05, threads=0) -> numpy.ndarray\n\n"
        "Draws the mesh's vertex colours, unlit, with Embree rays (as `litbake render`), framed to fit.\n"
        "colors (n, 4), or None for light grey. path: a .png file to write, or None.\n"
        "camera: None (identity view: looking down -z), a Scene (its modelview), a dict\n"
        "{'eye', 'target', 'up'} (the scene format's camera) or a 4x4 view matrix (row-major, as maths\n"
        "writes it). projection: 'auto' (perspective when the whole mesh is in front of the camera),\n"
        "'ortho' or 'perspective'. samples: samples x samples rays per pixel. Returns the picture as a\n"
        "(height, width, 4) uint8 RGBA array, top row first. The arrays are copied once (render_mesh\n"
        "takes the library's BakedMesh). The GIL is released while rendering. Raises litbake.Error.");
}

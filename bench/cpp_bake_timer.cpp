// bench/cpp_bake_timer.cpp: `litbake_bench_api`, a Python module for
// bench/bench_python.py that times litbake::bake_mesh through the C++ API in
// the benchmark's own process, so that C++ and Python bakes can alternate run
// by run under the same load and the same malloc state. Not part of the
// `litbake` module; built with it when the benchmarks are (python/CMakeLists.txt).
//
//   api = litbake_bench_api.Mesh(path)        # load_mesh, kept in C++
//   seconds, vertices, faults = litbake_bench_api.bake(api, shading="smooth", normals="auto",
//                                                      threads=0, keep=True)
//   seconds = litbake_bench_api.copy(api)     # copying its arrays into a fresh Mesh
//   seconds = litbake_bench_api.validate(api) # litbake::validate_mesh
// keep=True bakes with bake_mesh(const Mesh&) (the caller keeps its mesh, as a
// Python caller keeps its arrays); keep=False with bake_mesh(Mesh&&) on a copy
// made before the clock starts (the caller gives its mesh up: no copy at all).
// `faults` is the minor page faults of the bake.
#include <litbake/bake.h>
#include <litbake/options.h>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sys/resource.h>

#include <chrono>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

namespace py = pybind11;
using namespace pybind11::literals;

namespace {

using Clock = std::chrono::steady_clock;

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

litbake::Mesh load(const std::string& path) {
  litbake::Mesh mesh;
  litbake::Warnings warnings;
  if (litbake::Status s = litbake::load_mesh(path, mesh, warnings); !s) throw std::runtime_error(path + ": " + s.message);
  return mesh;
}

std::tuple<double, std::size_t, long> bake(const litbake::Mesh& mesh, const std::string& shading,
                                           const std::string& normals, int threads, bool keep) {
  litbake::BakeOptions opt;
  if (!litbake::parse_option(shading, opt.shading)) throw std::runtime_error("unknown shading " + shading);
  if (!litbake::parse_normals(normals, opt.normals, opt.weighting)) throw std::runtime_error("unknown normals " + normals);
  opt.threads = threads;
  const litbake::Scene scene = litbake::default_scene();
  py::gil_scoped_release release;
  litbake::Mesh copy;
  if (!keep) copy = mesh;
  litbake::BakeResult result;
  const long f0 = minor_faults();
  const auto t0 = Clock::now();
  const litbake::Status s = keep ? litbake::bake_mesh(mesh, scene, opt, result)
                                 : litbake::bake_mesh(std::move(copy), scene, opt, result);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  const long faults = minor_faults() - f0;
  if (!s) throw std::runtime_error(s.message);
  return {seconds, result.mesh.vertex_count(), faults};
}

double copy_seconds(const litbake::Mesh& mesh) {
  py::gil_scoped_release release;
  const auto t0 = Clock::now();
  litbake::Mesh copy;
  copy.positions = mesh.positions;
  copy.triangles = mesh.triangles;
  copy.normals = mesh.normals;
  copy.colors = mesh.colors;
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (copy.positions.size() != mesh.positions.size()) throw std::runtime_error("copy failed");
  return seconds;
}

double validate_seconds(const litbake::Mesh& mesh) {
  py::gil_scoped_release release;
  const auto t0 = Clock::now();
  const litbake::Status s = litbake::validate_mesh(mesh);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!s) throw std::runtime_error(s.message);
  return seconds;
}

}  // namespace

PYBIND11_MODULE(litbake_bench_api, m) {
  m.doc() = "Times litbake::bake_mesh through the C++ API, for bench/bench_python.py.";
  py::class_<litbake::Mesh>(m, "Mesh", "A mesh loaded with litbake::load_mesh, kept in C++.", py::module_local())
      .def(py::init(&load), "path"_a)
      .def_property_readonly("vertex_count", &litbake::Mesh::vertex_count);
  m.def("bake", &bake, "mesh"_a, "shading"_a = "smooth", "normals"_a = "auto", "threads"_a = 0, "keep"_a = true,
        "bake(mesh, shading='smooth', normals='auto', threads=0, keep=True) -> (seconds, output vertices, "
        "minor page faults): one bake_mesh of the default scene; keep=False bakes a copy made untimed, by move.");
  m.def("copy", &copy_seconds, "mesh"_a, "copy(mesh) -> seconds: copying the mesh's arrays into a fresh Mesh.");
  m.def("validate", &validate_seconds, "mesh"_a, "validate(mesh) -> seconds: litbake::validate_mesh.");
}

// bench_load: how fast litbake's readers load a mesh, against the floor of
// reading the file's bytes. A generated torus (default 1000 x 1000: 1M
// vertices, 2M triangles) is baked once and written as litbake writes it:
// OBJ (`v x y z r g b`, `f a b c`), binary PLY, GLB, and binary STL (written
// here: litbake does not write STL). Each file is then loaded with
// load_mesh (map, parse, check, build the Mesh), and tinyobjloader parses
// the OBJ (its parse only, as the reference litbake's OBJ reader replaced).
// The floor maps the file and reads every byte of it (one thread: a sum of
// its 64-bit words), fresh mapping each run. Files are read from the page
// cache (one untimed load first). Prints the best, median and worst wall
// time of the runs, the least CPU time of a run (user + system over every
// thread: on a shared machine, steadier than wall time), MB/s (10^6 bytes)
// by the best wall time and per CPU second (by the least CPU time), and the
// best's ratio to the floor's best. The loads run twice: in this process,
// one after the other (its allocator's freed memory at hand), and each in a
// fresh process of this program (`--load-one FILE`, timed inside it), as a
// program that loads one file meets it: every array in memory the process
// has never touched (glibc's malloc; the CLI links jemalloc instead).
//
//   litbake_bench_load [--runs 7] [--dir DIR] [--keep] [--nu 1000 --nv 1000] [--only obj,ply,stl,glb]
//                      [--no-tinyobj]
// (--no-tinyobj leaves tinyobjloader out, for profiling litbake alone.)
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>

#include "bench_floor.h"
#include "bench_process.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Timing {
  double best = 0, median = 0, worst = 0;
  double cpu = 0;  // the least CPU time (user + system, every thread) of a run
};

double cpu_seconds() {
  struct rusage u {};
  ::getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// One call of f: its wall and CPU seconds; `ok` what it returned.
struct Sample {
  double wall = 0, cpu = 0;
};
Sample timed(const std::function<bool()>& f, bool& ok) {
  const double c0 = cpu_seconds();
  const auto t0 = Clock::now();
  ok = f();
  return {std::chrono::duration<double>(Clock::now() - t0).count(), cpu_seconds() - c0};
}

// The best, median and worst wall time of the samples, and their least CPU
// time.
Timing summary(const std::vector<Sample>& samples) {
  if (samples.empty()) return {};
  std::vector<double> t;
  double cpu = samples.front().cpu;
  for (const Sample& s : samples) t.push_back(s.wall), cpu = std::min(cpu, s.cpu);
  std::sort(t.begin(), t.end());
  return {t.front(), t[t.size() / 2], t.back(), cpu};
}

Timing time_runs(int runs, const std::function<bool()>& f) {
  if (!f()) std::fprintf(stderr, "bench_load: a run failed\n");  // warm the page cache
  std::vector<Sample> samples;
  for (int r = 0; r < runs; ++r) {
    bool ok = false;
    samples.push_back(timed(f, ok));
    if (!ok) std::fprintf(stderr, "bench_load: a run failed\n");
  }
  return summary(samples);
}

bool load(const std::string& path) {
  litbake::Mesh m;
  litbake::Warnings w;
  const litbake::Status s = litbake::load_mesh(path, m, w);
  if (!s.ok) std::fprintf(stderr, "bench_load: %s: %s\n", path.c_str(), s.message.c_str());
  return s.ok && m.triangle_count() > 0;
}

// `--load-one FILE`: one load_mesh, its wall and CPU seconds on stdout.
int load_one(const std::string& path) {
  bool ok = false;
  const Sample s = timed([&] { return load(path); }, ok);
  std::printf("%.9f %.9f\n", s.wall, s.cpu);
  return ok ? 0 : 1;
}

// The loads of `path` each in a fresh process of this program (load_one),
// one untimed first; the times are those the process measured.
Timing time_fresh(int runs, const std::string& path) {
  std::vector<Sample> samples;
  for (int r = 0; r <= runs; ++r) {
    std::string text;
    Sample s;
    if (!bench::run_captured({bench::self_path(), "--load-one", path}, text) ||
        std::sscanf(text.c_str(), "%lf %lf", &s.wall, &s.cpu) != 2) {
      std::fprintf(stderr, "bench_load: a fresh load of %s failed\n", path.c_str());
      continue;
    }
    if (r > 0) samples.push_back(s);  // the first is untimed
  }
  return summary(samples);
}

bool tinyobj_parse(const std::string& path) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = true;
  tinyobj::ObjReader reader;
  return reader.ParseFromFile(path, config);
}

bool write_stl(const std::string& path, const litbake::BakedMesh& m) {
  std::string s(80, '\0');
  const auto put = [&s](const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); };
  const std::uint32_t n = std::uint32_t(m.triangle_count());
  put(&n, 4);
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const float zero[3] = {0, 0, 0};
    put(zero, 12);
    for (int c = 0; c < 3; ++c) put(&m.positions[3 * m.triangles[3 * t + c]], 12);
    const std::uint16_t attr = 0;
    put(&attr, 2);
  }
  std::ofstream f(path, std::ios::binary);
  f.write(s.data(), std::streamsize(s.size()));
  return bool(f);
}

void row(const char* what, double bytes, const Timing& t, double floor_best) {
  const double mbs = bytes / 1e6 / t.best, per_cpu = bytes / 1e6 / t.cpu;
  std::printf("  %-22s best %7.3f s  median %7.3f s  worst %7.3f s  cpu %7.3f s  %6.0f MB/s  %6.0f MB/cpu-s  %5.2f of the floor\n",
              what, t.best, t.median, t.worst, t.cpu, mbs, per_cpu, floor_best / t.best);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--load-one") return load_one(argv[2]);
  int runs = 7, nu = 1000, nv = 1000;
  std::string dir, only = "obj,ply,stl,glb";
  bool keep = false, tinyobj = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--runs") runs = std::max(1, std::stoi(next()));
    else if (a == "--dir") dir = next();
    else if (a == "--keep") keep = true;
    else if (a == "--nu") nu = std::stoi(next());
    else if (a == "--nv") nv = std::stoi(next());
    else if (a == "--only") only = next();
    else if (a == "--no-tinyobj") tinyobj = false;
    else {
      std::fprintf(stderr, "usage: %s [--runs N] [--dir DIR] [--keep] [--nu N --nv N] [--only obj,ply,stl,glb] [--no-tinyobj]\n", argv[0]);
      return 2;
    }
  }
  if (dir.empty()) dir = (fs::temp_directory_path() / ("litbake-bench-load-" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  litbake::BakeResult baked;
  if (!litbake::bake_mesh(litbake::make_torus(nu, nv), litbake::default_scene(), litbake::BakeOptions{}, baked).ok) {
    std::fprintf(stderr, "bench_load: the bake failed\n");
    return 1;
  }
  std::printf("torus %dx%d: %zu vertices, %zu triangles; %d runs after one untimed; files in %s\n", nu, nv,
              baked.mesh.vertex_count(), baked.mesh.triangle_count(), runs, dir.c_str());
  for (const std::string ext : {"obj", "ply", "stl", "glb"}) {
    if (only.find(ext) == std::string::npos) continue;
    const std::string path = dir + "/torus." + ext;
    const bool written = ext == "stl" ? write_stl(path, baked.mesh)
                                      : litbake::write_mesh(path, baked.mesh, litbake::WriteOptions{}).ok;
    if (!written) {
      std::fprintf(stderr, "bench_load: cannot write %s\n", path.c_str());
      return 1;
    }
    const double bytes = double(fs::file_size(path));
    std::printf("%s: %.1f MB\n", ext.c_str(), bytes / 1e6);
    const Timing floor = time_runs(runs, [&] { return bench::read_mapped(path); });
    row("floor (map + read)", bytes, floor, floor.best);
    row("litbake load_mesh", bytes, time_runs(runs, [&] { return load(path); }), floor.best);
    row("  in a fresh process", bytes, time_fresh(runs, path), floor.best);
    if (ext == "obj" && tinyobj) row("tinyobjloader parse", bytes, time_runs(runs, [&] { return tinyobj_parse(path); }), floor.best);
    if (!keep) fs::remove(path);
  }
  if (!keep) fs::remove_all(dir);
  return 0;
}

// bench_bake: the whole `litbake bake` (the CLI, as a user runs it) of a
// ~1M-triangle mesh as OBJ and as binary PLY, with one directional light,
// against the floor the libraries alone set:
//   OBJ: tinyobjloader's parse + OpenMesh's binary PLY write of the same mesh;
//   PLY: litbake's PLY read + OpenMesh's binary PLY write.
// (OpenMesh's PLY reader is not used by litbake: it mis-reads Stanford files.)
// Building the OpenMesh TriMesh from arrays is not timed. Also measures what
// the fsync in src/base/atomic_file.cpp costs for a file of the output's size,
// and the floor of the bytes alone: reading every byte of the input (mapped,
// from the page cache, one thread) plus writing the bake's output bytes to a
// new file, fsync'd and renamed into place as litbake writes it.
//
//   litbake_bench_bake [--runs 5] [--dir DIR] [--keep] [--json FILE] [--nu 1000 --nv 500]
//   litbake_bench_bake --writes [--base CLI] [--runs 5] [--nu 1000 --nv 500]
// --writes times the write stage of a PLY bake to binary PLY, ASCII PLY, OBJ
// and GLB against the floor of each output's bytes written atomically, and
// against another build's CLI (--base) alternated run by run.
// --keep leaves the generated torus.obj / torus.ply in DIR (for profiling).
#include <litbake/generate.h>
#include <litbake/mesh.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <nlohmann/json.hpp>
#include <tiny_obj_loader.h>

#include "bench_floor.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class F>
double time_median(int runs, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return median(t);
}

void put(std::string& s, float v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}
void put(std::string& s, std::uint32_t v) {
  char buf[16];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, r.ptr);
}

void write_obj(const std::string& path, const litbake::Mesh& m) {
  std::string s;
  s.reserve(m.vertex_count() * 80 + m.triangle_count() * 40);
  s += "# litbake bench_bake torus\n";
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    s += "v ";
    put(s, m.positions[3 * v]); s += ' ';
    put(s, m.positions[3 * v + 1]); s += ' ';
    put(s, m.positions[3 * v + 2]); s += '\n';
  }
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    s += "vn ";
    put(s, m.normals[3 * v]); s += ' ';
    put(s, m.normals[3 * v + 1]); s += ' ';
    put(s, m.normals[3 * v + 2]); s += '\n';
  }
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    s += 'f';
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = m.triangles[3 * t + c] + 1;
      s += ' ';
      put(s, i);
      s += "//";
      put(s, i);
    }
    s += '\n';
  }
  std::ofstream(path, std::ios::binary).write(s.data(), std::streamsize(s.size()));
}

void write_ply(const std::string& path, const litbake::Mesh& m) {
  std::ofstream f(path, std::ios::binary);
  f << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.vertex_count()
    << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
       "element face " << m.triangle_count() << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> buf;
  buf.reserve(m.vertex_count() * 24 + m.triangle_count() * 13);
  auto add = [&](const void* p, std::size_t n) { buf.insert(buf.end(), (const char*)p, (const char*)p + n); };
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    add(&m.positions[3 * v], 12);
    add(&m.normals[3 * v], 12);
  }
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const unsigned char three = 3;
    add(&three, 1);
    for (int c = 0; c < 3; ++c) {
      const std::int32_t i = std::int32_t(m.triangles[3 * t + c]);
      add(&i, 4);
    }
  }
  f.write(buf.data(), std::streamsize(buf.size()));
}

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// The output the bake writes: positions and 8-bit colours per vertex, the triangles.
void build_trimesh(TriMesh& tm, const litbake::Mesh& m) {
  tm.request_vertex_colors();
  std::vector<TriMesh::VertexHandle> vh(m.vertex_count());
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    vh[v] = tm.add_vertex(TriMesh::Point(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]));
    tm.set_color(vh[v], TriMesh::Color(200, 150, 100));
  }
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    tm.add_face(vh[m.triangles[3 * t]], vh[m.triangles[3 * t + 1]], vh[m.triangles[3 * t + 2]]);
}

int run_cmd(const std::string& cmd) { return std::system(cmd.c_str()); }

}  // namespace

// An output of --writes: its name, extension and extra options.
struct WriteRow {
  std::string name, ext, extra;
};

// --writes: the write stage for each output format, the CLI against a base
// CLI (--base) where one is given, alternated run by run, and against the
// floor of the output's bytes written atomically (bench_floor.h).
int run_writes(const std::string& dir, const litbake::Mesh& mesh, int runs, const std::string& base) {
  const std::string ply = dir + "/torus.ply", stats = dir + "/stats.json";
  write_ply(ply, mesh);
  const std::vector<WriteRow> rows = {
      {"binary PLY", "ply", ""}, {"ASCII PLY", "ply", " --ascii"}, {"OBJ", "obj", ""}, {"GLB", "glb", ""}};
  std::vector<std::string> clis = {LITBAKE_CLI};
  if (!base.empty()) clis.insert(clis.begin(), base);
  std::printf("input %s (%.1f MB); write stage, median of %d runs%s\n\n", ply.c_str(), double(fs::file_size(ply)) / 1e6,
              runs, base.empty() ? "" : ", the base CLI and this one alternated");
  std::printf("%-11s %9s %12s %12s %12s %8s\n", "output", "MB", base.empty() ? "" : "base s", "write s", "floor s",
              "ratio");
  for (const WriteRow& row : rows) {
    const std::string out = dir + "/out." + row.ext;
    std::vector<std::vector<double>> t(clis.size());
    for (int r = 0; r < runs + 1; ++r)
      for (std::size_t c = 0; c < clis.size(); ++c) {
        const std::string cmd = "'" + clis[c] + "' bake '" + ply + "' -o '" + out + "' -q" + row.extra + " --stats '" +
                                stats + "'";
        if (run_cmd(cmd) != 0) {
          std::fprintf(stderr, "bench_bake: %s failed\n", cmd.c_str());
          return 1;
        }
        std::ifstream f(stats);
        if (r > 0) t[c].push_back(nlohmann::json::parse(f)["stages"]["write"].get<double>());  // run 0 warms
      }
    const std::uintmax_t bytes = fs::file_size(out);
    const std::vector<char> data(bytes, 'x');
    const double floor = time_median(runs, [&] { bench::write_atomically(dir, data); });
    const double mine = median(t.back());
    char base_s[32] = "";
    if (!base.empty()) std::snprintf(base_s, sizeof base_s, "%.4f", median(t.front()));
    std::printf("%-11s %9.1f %12s %12.4f %12.4f %8.2f\n", row.name.c_str(), double(bytes) / 1e6, base_s, mine, floor,
                mine / floor);
  }
  return 0;
}

int main(int argc, char** argv) {
  int runs = 5, nu = 1000, nv = 500;
  std::string dir, json, base;
  bool keep = false, writes = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--runs") runs = std::max(1, std::stoi(next()));
    else if (a == "--dir") dir = next();
    else if (a == "--json") json = next();
    else if (a == "--keep") keep = true;
    else if (a == "--nu") nu = std::stoi(next());
    else if (a == "--nv") nv = std::stoi(next());
    else if (a == "--writes") writes = true;
    else if (a == "--base") base = next();
    else {
      std::fprintf(stderr,
                   "usage: %s [--runs N] [--dir DIR] [--keep] [--json FILE] [--nu N --nv N]\n"
                   "       %s --writes [--base CLI] [--runs N] [--dir DIR] [--nu N --nv N]\n",
                   argv[0], argv[0]);
      return 2;
    }
  }
  if (dir.empty()) dir = (fs::temp_directory_path() / ("litbake-bench-bake-" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  const litbake::Mesh mesh = litbake::make_torus(nu, nv);
  if (writes) {
    const int rc = run_writes(dir, mesh, runs, base);
    if (!keep) fs::remove_all(dir);
    return rc;
  }
  const std::string obj = dir + "/torus.obj", ply = dir + "/torus.ply", out = dir + "/out.ply",
                    floor_out = dir + "/floor.ply", stats = dir + "/stats.json";
  write_obj(obj, mesh);
  write_ply(ply, mesh);
  std::printf("mesh: torus %dx%d, %zu vertices, %zu triangles; OBJ %.1f MB, PLY %.1f MB, in %s\n", nu, nv,
              mesh.vertex_count(), mesh.triangle_count(), double(fs::file_size(obj)) / 1e6,
              double(fs::file_size(ply)) / 1e6, dir.c_str());
  std::printf("median of %d runs\n\n", runs);

  // Floor, write side: OpenMesh's binary PLY write of the same mesh.
  TriMesh tm;
  build_trimesh(tm, mesh);
  OpenMesh::IO::Options wopt = OpenMesh::IO::Options::Binary | OpenMesh::IO::Options::VertexColor;
  const double t_om_write = time_median(runs, [&] {
    if (!OpenMesh::IO::write_mesh(tm, floor_out, wopt)) std::fprintf(stderr, "OpenMesh write failed\n");
  });
  // Floor, read side.
  const double t_tinyobj = time_median(runs, [&] {
    tinyobj::ObjReaderConfig config;
    config.triangulate = false;
    config.vertex_color = true;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(obj, config)) std::fprintf(stderr, "tinyobjloader failed\n");
  });
  const double t_plyread = time_median(runs, [&] {
    litbake::Mesh m;
    litbake::Warnings w;
    if (!litbake::load_mesh(ply, m, w).ok) std::fprintf(stderr, "litbake PLY read failed\n");
  });

  // fsync of a file of the output's size (what src/base/atomic_file.cpp adds).
  const std::uintmax_t out_bytes = fs::file_size(floor_out);
  std::vector<double> fsync_t, write_t;
  {
    const std::vector<char> junk(out_bytes, 'x');
    for (int r = 0; r < runs; ++r) {
      const bench::WriteSeconds w = bench::write_atomically(dir, junk);
      write_t.push_back(w.write);
      fsync_t.push_back(w.fsync);
    }
  }
  const double t_fsync = median(fsync_t), t_pagecache_write = median(write_t);

  nlohmann::json J;
  J["mesh"] = {{"vertices", mesh.vertex_count()}, {"triangles", mesh.triangle_count()}};
  J["floor"] = {{"tinyobjloader_parse_s", t_tinyobj}, {"litbake_ply_read_s", t_plyread},
                {"openmesh_binary_ply_write_s", t_om_write}};
  J["fsync"] = {{"bytes", out_bytes}, {"write_to_page_cache_s", t_pagecache_write}, {"fsync_s", t_fsync}};
  std::printf("floor: tinyobjloader parse %.3f s, litbake PLY read %.3f s, OpenMesh binary PLY write %.3f s\n",
              t_tinyobj, t_plyread, t_om_write);
  std::printf("fsync of a %.1f MB file: %.4f s (writing it to the page cache: %.4f s)\n\n", double(out_bytes) / 1e6,
              t_fsync, t_pagecache_write);

  // The bytes' floor: read the input, write the output's bytes atomically.
  const auto read_bytes = [&](const std::string& path) { return time_median(runs, [&] { bench::read_mapped(path); }); };
  const auto write_bytes = [&](std::uintmax_t bytes) {
    const std::vector<char> data(bytes, 'x');
    return time_median(runs, [&] { bench::write_atomically(dir, data); });
  };

  std::printf("%-6s %10s %10s %8s   %s\n", "input", "bake s", "floor s", "ratio", "stages (median run): load normals shade write");
  for (const auto& [name, input, floor_read] :
       std::vector<std::tuple<std::string, std::string, double>>{{"OBJ", obj, t_tinyobj}, {"PLY", ply, t_plyread}}) {
    const std::string cmd = std::string("'") + LITBAKE_CLI + "' bake '" + input + "' -o '" + out + "' -q --threads 0 --stats '" + stats + "'";
    std::vector<double> t;
    std::vector<nlohmann::json> st;
    run_cmd(cmd);  // warm the page cache
    for (int r = 0; r < runs; ++r) {
      const auto t0 = Clock::now();
      if (run_cmd(cmd) != 0) {
        std::fprintf(stderr, "bench_bake: %s failed\n", cmd.c_str());
        return 1;
      }
      t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      std::ifstream f(stats);
      st.push_back(nlohmann::json::parse(f));
    }
    const double tb = median(t);
    const std::size_t mid = std::size_t(std::min_element(t.begin(), t.end(), [&](double a, double b) {
                              return std::fabs(a - tb) < std::fabs(b - tb);
                            }) - t.begin());
    const double floor = floor_read + t_om_write;
    const nlohmann::json& s = st[mid]["stages"];
    auto stage = [&](const char* k) { return s.contains(k) ? s[k].get<double>() : 0.0; };
    std::printf("%-6s %10.3f %10.3f %8.2f   %.3f %.3f %.3f %.3f\n", name.c_str(), tb, floor, tb / floor, stage("load"),
                stage("normals"), stage("shade"), stage("write"));
    const double t_in = read_bytes(input), t_out = write_bytes(fs::file_size(out));
    std::printf("%-6s %10s %10.3f %8.2f   the bytes' floor: read %.1f MB %.3f s + write %.1f MB %.3f s\n", "", "",
                t_in + t_out, tb / (t_in + t_out), double(fs::file_size(input)) / 1e6, t_in,
                double(fs::file_size(out)) / 1e6, t_out);
    J["bake"][name] = {{"bake_s", tb}, {"floor_s", floor}, {"ratio", tb / floor}, {"stages", s},
                       {"bytes_floor_s", t_in + t_out}, {"bytes_ratio", tb / (t_in + t_out)}};
  }
  if (!json.empty()) {
    std::ofstream(json) << J.dump(2) << "\n";
    std::printf("wrote %s\n", json.c_str());
  }
  if (keep) {
    for (const std::string& f : {out, floor_out, stats}) fs::remove(f);
  } else {
    fs::remove_all(dir);
  }
  return 0;
}

// extras/generate.cpp: procedural meshes with analytic normals (generate.h).
#include <litbake/generate.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <numbers>
#include <string_view>
#include <system_error>
#include <utility>

namespace litbake {
namespace {

void push3(std::vector<float>& v, double x, double y, double z) {
  v.push_back(float(x));
  v.push_back(float(y));
  v.push_back(float(z));
}

void finish(Mesh& m) {
  const std::size_t nt = m.triangles.size() / 3;
  m.triangle_source.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) m.triangle_source[t] = std::uint32_t(t);
  m.counts.file_vertices = m.vertex_count();
  m.counts.file_faces = nt;
}

void tri(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  m.triangles.push_back(a);
  m.triangles.push_back(b);
  m.triangles.push_back(c);
}

}  // namespace

Mesh make_uv_sphere(int rings, int segments, float radius) {
  Mesh m;
  push3(m.positions, 0, 0, radius);  // north pole
  push3(m.normals, 0, 0, 1);
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      const double x = std::sin(theta) * std::cos(phi), y = std::sin(theta) * std::sin(phi), z = std::cos(theta);
      push3(m.positions, radius * x, radius * y, radius * z);
      push3(m.normals, x, y, z);
    }
  }
  push3(m.positions, 0, 0, -radius);  // south pole
  push3(m.normals, 0, 0, -1);
  const std::uint32_t south = std::uint32_t((rings - 1) * segments + 1);
  auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) tri(m, 0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i < rings - 1; ++i)
    for (int j = 0; j < segments; ++j) {
      tri(m, ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      tri(m, ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  for (int j = 0; j < segments; ++j) tri(m, ring(rings - 1, j), south, ring(rings - 1, j + 1));
  finish(m);
  return m;
}

Mesh make_icosphere(int level, float radius) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<glm::dvec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p = glm::normalize(p);
  std::vector<std::uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4,
                                  11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8,
                                  3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      const std::uint32_t id = std::uint32_t(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::uint32_t> g;
    for (std::size_t k = 0; k < f.size(); k += 3) {
      const std::uint32_t a = f[k], b = f[k + 1], c = f[k + 2];
      const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f = std::move(g);
  }
  Mesh m;
  for (const auto& p : v) {
    push3(m.positions, radius * p.x, radius * p.y, radius * p.z);
    push3(m.normals, p.x, p.y, p.z);
  }
  m.triangles = f;
  finish(m);
  return m;
}

Mesh make_torus(int nu, int nv, float R, float r) {
  Mesh m;
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * std::numbers::pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double w = 2 * std::numbers::pi * j / nv;
      const double nx = std::cos(w) * std::cos(u), ny = std::cos(w) * std::sin(u), nz = std::sin(w);
      push3(m.positions, (R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u), r * std::sin(w));
      push3(m.normals, nx, ny, nz);
    }
  }
  auto id = [&](int i, int j) { return std::uint32_t((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      tri(m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      tri(m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  finish(m);
  return m;
}

Mesh make_plane(int n, float size) {
  Mesh m;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      push3(m.positions, size * (double(j) / n - 0.5), size * (double(i) / n - 0.5), 0.0);
      push3(m.normals, 0, 0, 1);
    }
  auto id = [&](int i, int j) { return std::uint32_t(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      tri(m, id(i, j), id(i, j + 1), id(i + 1, j + 1));
      tri(m, id(i, j), id(i + 1, j + 1), id(i + 1, j));
    }
  finish(m);
  return m;
}

bool is_generated_spec(const std::string& spec) { return spec.rfind("gen:", 0) == 0; }

namespace {

// The sizes after a generator's name: "RxS" (two) or "L" (one), each a
// decimal number from lo to hi, read without narrowing (std::from_chars
// refuses a number an int cannot hold, so 4294967298 is not 2). False for
// anything else: a sign, a missing or extra part, trailing text.
bool parse_sizes(std::string_view text, int count, int lo, int hi, int (&sizes)[2]) {
  for (int i = 0; i < count; ++i) {
    const char* first = text.data();
    const char* last = text.data() + text.size();
    if (first == last || *first < '0' || *first > '9') return false;
    const auto [ptr, ec] = std::from_chars(first, last, sizes[i]);
    if (ec != std::errc() || sizes[i] < lo || sizes[i] > hi) return false;
    text.remove_prefix(std::size_t(ptr - first));
    if (i + 1 < count) {
      if (text.empty() || text.front() != 'x') return false;
      text.remove_prefix(1);
    }
  }
  return text.empty();
}

}  // namespace

Status make_generated(const std::string& spec, Mesh& out) {
  const std::string_view s = spec;
  int n[2] = {0, 0};
  const auto sizes = [&](std::string_view prefix, int count, int lo, int hi) {
    return s.substr(0, prefix.size()) == prefix && parse_sizes(s.substr(prefix.size()), count, lo, hi, n);
  };
  // gen:uvsphere's rings from 2 and segments from 3; the other bounds alike.
  if (sizes("gen:uvsphere:", 2, 2, 4096) && n[1] >= 3) {
    out = make_uv_sphere(n[0], n[1]);
    return Status::success();
  }
  if (sizes("gen:icosphere:", 1, 0, 8)) {
    out = make_icosphere(n[0]);
    return Status::success();
  }
  if (sizes("gen:torus:", 2, 3, 4096)) {
    out = make_torus(n[0], n[1]);
    return Status::success();
  }
  return Status::error(
      "unknown generated mesh (expected gen:uvsphere:RxS with R from 2 and S from 3 to 4096, gen:icosphere:LEVEL "
      "with LEVEL from 0 to 8, or gen:torus:NUxNV with NU and NV from 3 to 4096)");
}

}  // namespace litbake

// The binary readers' parallel slices (binary STL's weld, binary PLY's
// vertex and face elements) against readings written here, record by record
// in file order: files large enough for several slices and, for the STL
// weld, several ranges (base/weld.h: a range per thread, at least 2^16
// positions each), read with 1, 3 and 4 threads. The expected meshes are
// built by this file's own rules (the weld rule: bit-identical floats, -0 ==
// +0, vertices numbered by their first corner; PLY records in order), and
// where several records are bad the message names the first in the file.
#include "support/hostile_input.h"

#include <litbake/mesh.h>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

using namespace litbake;
using test::HostileDir;

namespace {

template <class T>
void put(std::string& s, T v, bool big_endian = false) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// Loads `path` with `load` inside an arena of `threads` threads.
template <class Load>
Status load_with_threads(int threads, const Load& load) {
  tbb::global_control allow(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  tbb::task_arena arena(threads);
  Status s;
  arena.execute([&] { s = load(); });
  return s;
}

// Corner c of facet f: a point of a 60 x 60 x 2 grid picked by a fixed
// scramble, so that equal positions lie far apart in the file (in different
// ranges) as well as close; the grid's 0 coordinates are written as -0 at
// odd corners (the weld rule counts -0 and +0 as one position).
std::array<float, 3> corner(std::size_t f, int c) {
  const std::uint64_t h = (f * 3 + std::uint64_t(c)) * 0x9E3779B97F4A7C15ull;
  const int x = int((h >> 20) % 60), y = int((h >> 30) % 60), z = int((h >> 40) % 2);
  const float zero = (c % 2) ? -0.0f : 0.0f;
  return {x == 0 ? zero : float(x) * 0.25f, y == 0 ? zero : float(y) - 7.5f, z == 0 ? zero : 3.0f};
}

std::string binary_stl(std::size_t facets, const std::vector<std::size_t>& non_finite = {}) {
  std::string s(80, ' ');
  put(s, std::uint32_t(facets));
  for (std::size_t f = 0; f < facets; ++f) {
    for (int k = 0; k < 3; ++k) put(s, 0.0f);
    for (int c = 0; c < 3; ++c) {
      std::array<float, 3> p = corner(f, c);
      for (std::size_t bad : non_finite)
        if (bad == f && c == 1) p[2] = std::numeric_limits<float>::quiet_NaN();
      for (float v : p) put(s, v);
    }
    put(s, std::uint16_t(0));
  }
  return s;
}

// The weld, as this test reads the rule: a map from the coordinates' bits
// (with -0 as +0) to the vertex numbered at the position's first corner.
void expected_weld(std::size_t facets, std::vector<float>& positions, std::vector<std::uint32_t>& triangles) {
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, std::uint32_t> ids;
  for (std::size_t f = 0; f < facets; ++f)
    for (int c = 0; c < 3; ++c) {
      const std::array<float, 3> p = corner(f, c);
      std::uint32_t b[3];
      for (int k = 0; k < 3; ++k) {
        const float v = p[std::size_t(k)] == 0.0f ? 0.0f : p[std::size_t(k)];
        std::memcpy(&b[k], &v, 4);
      }
      const auto [it, added] = ids.try_emplace({b[0], b[1], b[2]}, std::uint32_t(positions.size() / 3));
      if (added) positions.insert(positions.end(), p.begin(), p.end());
      triangles.push_back(it->second);
    }
}

std::vector<std::uint32_t> bits(const std::vector<float>& v) {
  std::vector<std::uint32_t> b(v.size());
  std::memcpy(b.data(), v.data(), 4 * v.size());
  return b;
}

}  // namespace

TEST(ParallelRead, BinaryStlWeldMatchesTheRuleInFileOrder) {
  HostileDir dir("parallel-stl");
  constexpr std::size_t kFacets = 150000;  // 450,000 corners: up to 6 ranges of 2^16
  const std::string path = dir.write("grid.stl", binary_stl(kFacets));
  std::vector<float> positions;
  std::vector<std::uint32_t> triangles;
  expected_weld(kFacets, positions, triangles);
  ASSERT_EQ(positions.size(), 3u * 60 * 60 * 2);  // every grid point is used
  for (int threads : {1, 3, 4}) {
    SCOPED_TRACE(threads);
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load_with_threads(threads, [&] { return load_stl(path, m, w); }));
    EXPECT_EQ(bits(m.positions), bits(positions));  // -0 kept where the first corner has it
    EXPECT_EQ(m.triangles, triangles);
    ASSERT_EQ(m.triangle_source.size(), kFacets);
    EXPECT_EQ(m.triangle_source[123456], 123456u);
    EXPECT_EQ(m.counts.file_faces, kFacets);
    EXPECT_EQ(m.counts.file_vertices, 3 * kFacets);
  }
}

TEST(ParallelRead, BinaryStlNamesTheFirstNonFiniteFacet) {
  HostileDir dir("parallel-stl-nan");
  const std::string path = dir.write("nan.stl", binary_stl(150000, {140000, 70001, 9}));
  for (int threads : {1, 3, 4}) {
    Mesh m;
    Warnings w;
    const Status s = load_with_threads(threads, [&] { return load_stl(path, m, w); });
    EXPECT_FALSE(s);
    EXPECT_EQ(s.message, "facet 9 has a non-finite vertex coordinate") << threads;
  }
  const std::string late = dir.write("late.stl", binary_stl(150000, {140000, 70001}));
  Mesh m;
  Warnings w;
  EXPECT_EQ(load_with_threads(4, [&] { return load_stl(late, m, w); }).message,
            "facet 70001 has a non-finite vertex coordinate");
}

namespace {

// A binary PLY: `nv` vertices (float x y z, uchar red green blue), `nf`
// faces (uchar count, int indices), by the callbacks' values.
struct PlySpec {
  std::size_t nv = 100000, nf = 200000;
  bool big_endian = false;
  std::map<std::size_t, std::vector<std::int32_t>> faces;  // faces other than the default triangle
  std::map<std::size_t, float> x;                          // vertices other than the default x
};

std::array<std::int32_t, 3> default_face(const PlySpec& p, std::size_t f) {
  return {std::int32_t(f % p.nv), std::int32_t((f * 7 + 1) % p.nv), std::int32_t((f * 13 + 2) % p.nv)};
}

std::string binary_ply(const PlySpec& p) {
  std::string s = std::string("ply\nformat ") + (p.big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex " + std::to_string(p.nv) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar "
                  "green\nproperty uchar blue\nelement face " +
                  std::to_string(p.nf) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t v = 0; v < p.nv; ++v) {
    const auto it = p.x.find(v);
    put(s, it != p.x.end() ? it->second : float(v) * 0.5f, p.big_endian);
    put(s, float(v % 1000), p.big_endian);
    put(s, -float(v % 7), p.big_endian);
    for (int k = 0; k < 3; ++k) s.push_back(char((v * 3 + std::size_t(k)) % 256));
  }
  for (std::size_t f = 0; f < p.nf; ++f) {
    const auto it = p.faces.find(f);
    const std::array<std::int32_t, 3> d = default_face(p, f);
    const std::vector<std::int32_t> face = it != p.faces.end() ? it->second : std::vector<std::int32_t>(d.begin(), d.end());
    s.push_back(char(face.size()));
    for (std::int32_t i : face) put(s, i, p.big_endian);
  }
  return s;
}

}  // namespace

TEST(ParallelRead, BinaryPlyRecordsInFileOrder) {
  HostileDir dir("parallel-ply");
  for (bool big : {false, true}) {
    PlySpec p;
    p.big_endian = big;
    p.faces[150001] = {5, 6};  // a line: skipped, and every face then read record by record
    p.faces[7] = {3, 3, 4};    // a repeated index
    const std::string path = dir.write(big ? "be.ply" : "le.ply", binary_ply(p));
    for (int threads : {1, 3}) {
      SCOPED_TRACE(std::to_string(threads) + (big ? " big-endian" : " little-endian"));
      Mesh m;
      Warnings w;
      ASSERT_TRUE(load_with_threads(threads, [&] { return load_ply(path, m, w); }));
      ASSERT_EQ(m.vertex_count(), p.nv);
      EXPECT_EQ(m.positions[3 * 77777], 77777 * 0.5f);
      EXPECT_EQ(m.positions[3 * 77777 + 1], 777.0f);
      EXPECT_EQ(m.positions[3 * 77777 + 2], -float(77777 % 7));
      EXPECT_EQ(m.colors[4 * 99999], unorm8_to_float((99999 * 3) % 256));
      EXPECT_EQ(m.colors[4 * 99999 + 3], 1.0f);  // no alpha property: opaque
      ASSERT_EQ(m.triangle_count(), p.nf - 1);
      EXPECT_EQ(m.counts.skipped_elements, 1u);
      EXPECT_EQ(m.counts.repeated_index_faces, 1u);
      const std::array<std::int32_t, 3> d = default_face(p, 199999);
      EXPECT_EQ(m.triangles[3 * (p.nf - 2)], std::uint32_t(d[0]));
      EXPECT_EQ(m.triangles[3 * (p.nf - 2) + 2], std::uint32_t(d[2]));
      EXPECT_EQ(m.triangle_source[150000], 150000u);
      EXPECT_EQ(m.triangle_source[150001], 150002u);  // the line's record has no triangle
    }
  }
}

TEST(ParallelRead, BinaryPlyNamesTheFirstBadRecord) {
  HostileDir dir("parallel-ply-bad");
  PlySpec faces;
  faces.faces[180000] = {1, 2, 100000};
  faces.faces[60000] = {1, -4, 2};
  PlySpec vertices;
  vertices.x[90000] = std::numeric_limits<float>::infinity();
  vertices.x[30000] = std::numeric_limits<float>::quiet_NaN();
  const std::string f = dir.write("faces.ply", binary_ply(faces)), v = dir.write("vertices.ply", binary_ply(vertices));
  for (int threads : {1, 4}) {
    Mesh m;
    Warnings w;
    EXPECT_EQ(load_with_threads(threads, [&] { return load_ply(f, m, w); }).message,
              "face 60000 uses vertex index -4, but the file has 100000 vertices");
    EXPECT_EQ(load_with_threads(threads, [&] { return load_ply(v, m, w); }).message,
              "vertex 30000 has a non-finite coordinate (NaN)");
  }
}

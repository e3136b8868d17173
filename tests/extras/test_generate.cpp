// tests/extras/test_generate.cpp: the generated meshes (litbake/generate.h)
// and their names on the command line (is_generated_spec, make_generated):
// the exact vertex and triangle counts, positions on the sphere or torus
// within float rounding, outward counter-clockwise faces, closed surfaces,
// the analytic normals, and the bounds of every size in a name.
#include <litbake/generate.h>
#include <litbake/info.h>
#include <litbake/mesh.h>

#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace litbake;

// Rounding a double to float moves it by at most 2^-24 of its magnitude, so
// a rounded point lies within 2^-24 |p| of the exact one; 1e-15 covers the
// double arithmetic of sin, cos and normalize before it.
constexpr double kHalfUlp = 1.0 / (1 << 24);

glm::dvec3 point(const std::vector<float>& p, std::size_t v) {
  return glm::dvec3(p[3 * v], p[3 * v + 1], p[3 * v + 2]);
}

// A closed surface (every edge between two triangles), without degenerate
// faces, repeated positions or unused vertices, each face's counter-clockwise
// normal on the side its corners' analytic normals point to (outward).
void expect_closed_and_outward(const Mesh& m) {
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* f = &m.triangles[3 * t];
    const glm::dvec3 a = point(m.positions, f[0]), b = point(m.positions, f[1]), c = point(m.positions, f[2]);
    const glm::dvec3 out = point(m.normals, f[0]) + point(m.normals, f[1]) + point(m.normals, f[2]);
    ASSERT_GT(glm::dot(glm::cross(b - a, c - a), out), 0.0) << "triangle " << t << " faces inward";
  }
  const MeshInfo info = analyze_mesh(m);
  EXPECT_EQ(info.boundary_edges + info.nonmanifold_edges, 0u);
  EXPECT_EQ(info.degenerate_faces, 0u);
  EXPECT_EQ(info.duplicate_positions + info.unused_vertices, 0u);
}

// Every vertex within float rounding of the unit sphere, its normal the
// position itself (radius 1); closed and outward.
void expect_unit_sphere(const Mesh& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  EXPECT_TRUE(m.corner_normals.empty());
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::dvec3 p = point(m.positions, v);
    ASSERT_LE(std::fabs(glm::length(p) - 1.0), kHalfUlp * glm::length(p) + 1e-15) << v;
    ASSERT_EQ(point(m.normals, v), p) << v;
  }
  expect_closed_and_outward(m);
}

}  // namespace

TEST(Generate, UvSphereCountsAndSurface) {
  // (rings - 1) rings of `segments` vertices and two poles; a fan of
  // `segments` triangles at each pole and 2 per quad between the rings.
  const std::pair<int, int> sizes[] = {{2, 3}, {3, 4}, {7, 5}, {24, 48}};
  for (const auto& [rings, segments] : sizes) {
    SCOPED_TRACE(std::to_string(rings) + "x" + std::to_string(segments));
    const Mesh m = make_uv_sphere(rings, segments);
    EXPECT_EQ(m.vertex_count(), std::size_t((rings - 1) * segments + 2));
    EXPECT_EQ(m.triangle_count(), std::size_t(2 * segments * (rings - 1)));
    EXPECT_EQ(m.counts.file_faces, m.triangle_count());
    EXPECT_EQ(m.counts.file_vertices, m.vertex_count());
    // The poles: the first and the last vertex.
    EXPECT_EQ(point(m.positions, 0), glm::dvec3(0, 0, 1));
    EXPECT_EQ(point(m.positions, m.vertex_count() - 1), glm::dvec3(0, 0, -1));
    expect_unit_sphere(m);
  }
}

TEST(Generate, IcosphereCountsAndSurface) {
  // 20 * 4^level triangles; Euler (V - E + F = 2, E = 3F/2): 10 * 4^level + 2 vertices.
  for (int level : {0, 1, 2, 4}) {
    SCOPED_TRACE(level);
    const Mesh m = make_icosphere(level);
    const std::size_t f = std::size_t(20) << (2 * level);
    EXPECT_EQ(m.triangle_count(), f);
    EXPECT_EQ(m.vertex_count(), f / 2 + 2);
    expect_unit_sphere(m);
  }
}

TEST(Generate, RadiusScalesTheSphere) {
  const Mesh m = make_uv_sphere(6, 8, 2.5f);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    const glm::dvec3 p = point(m.positions, v);
    EXPECT_LE(std::fabs(glm::length(p) - 2.5), kHalfUlp * glm::length(p) + 1e-15) << v;
    EXPECT_NEAR(glm::length(point(m.normals, v)), 1.0, kHalfUlp + 1e-15) << v;
  }
  const Mesh ico = make_icosphere(2, 0.5f);
  for (std::size_t v = 0; v < ico.vertex_count(); ++v)
    EXPECT_LE(std::fabs(glm::length(point(ico.positions, v)) - 0.5), kHalfUlp * 0.5 + 1e-15) << v;
}

TEST(Generate, TorusCountsAndSurface) {
  // nu x nv vertices, 2 triangles per quad; every vertex at distance r from
  // the circle of radius R in z = 0 (distance to a circle moves by at most
  // as much as the point does), its normal the unit direction from that
  // circle; closed and outward.
  const double R = 1.0, r = double(0.35f);
  const std::pair<int, int> sizes[] = {{3, 3}, {4, 7}, {64, 32}};
  for (const auto& [nu, nv] : sizes) {
    SCOPED_TRACE(std::to_string(nu) + "x" + std::to_string(nv));
    const Mesh m = make_torus(nu, nv);
    ASSERT_EQ(m.vertex_count(), std::size_t(nu * nv));
    ASSERT_EQ(m.triangle_count(), std::size_t(2 * nu * nv));
    const auto core = [&](const glm::dvec3& p) {  // the nearest point of the circle
      const double rho = std::hypot(p.x, p.y);
      return glm::dvec3(R * p.x / rho, R * p.y / rho, 0.0);
    };
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
      const glm::dvec3 p = point(m.positions, v);
      const double d = glm::length(p - core(p));
      ASSERT_LE(std::fabs(d - r), kHalfUlp * glm::length(p) + 1e-15) << v;
      const glm::dvec3 n = point(m.normals, v);
      ASSERT_NEAR(glm::length(n), 1.0, kHalfUlp + 1e-15) << v;
      ASSERT_GT(glm::dot(n, glm::normalize(p - core(p))), 1.0 - 1e-6) << v;
    }
    expect_closed_and_outward(m);
  }
}

TEST(Generate, PlaneIsAnOpenGridFacingUp) {
  const Mesh m = make_plane(4, 3.0f);
  ASSERT_EQ(m.vertex_count(), 25u);
  ASSERT_EQ(m.triangle_count(), 32u);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    EXPECT_EQ(point(m.normals, v), glm::dvec3(0, 0, 1));
    EXPECT_EQ(m.positions[3 * v + 2], 0.0f);
  }
  // Corners at +-size/2, each cell 3/4 wide.
  EXPECT_EQ(point(m.positions, 0), glm::dvec3(-1.5, -1.5, 0));
  EXPECT_EQ(point(m.positions, 24), glm::dvec3(1.5, 1.5, 0));
  EXPECT_EQ(point(m.positions, 1), glm::dvec3(-0.75, -1.5, 0));
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const glm::dvec3 a = point(m.positions, m.triangles[3 * t]), b = point(m.positions, m.triangles[3 * t + 1]),
                     c = point(m.positions, m.triangles[3 * t + 2]);
    EXPECT_DOUBLE_EQ(glm::cross(b - a, c - a).z, 0.75 * 0.75) << t;  // counter-clockwise from +z, half a cell
  }
}

TEST(Generate, SpecIsANameStartingWithGen) {
  for (const char* yes : {"gen:", "gen:uvsphere:24x48", "gen:icosphere:3", "gen:cube", "gen:uvsphere:2x3.ply"})
    EXPECT_TRUE(is_generated_spec(yes)) << yes;
  for (const char* no : {"", "gen", "gen-uvsphere", "Gen:uvsphere:2x3", "GEN:torus:3x3", " gen:torus:3x3",
                         "meshes/gen:torus:3x3", "torus.ply"})
    EXPECT_FALSE(is_generated_spec(no)) << no;
}

TEST(Generate, SpecsMakeTheirMeshAtEveryBound) {
  const auto counts = [](const std::string& spec, std::size_t vertices, std::size_t triangles) {
    Mesh m;
    const Status s = make_generated(spec, m);
    ASSERT_TRUE(s.ok) << spec << ": " << s.message;
    EXPECT_EQ(m.vertex_count(), vertices) << spec;
    EXPECT_EQ(m.triangle_count(), triangles) << spec;
  };
  counts("gen:uvsphere:2x3", 5, 6);
  counts("gen:uvsphere:24x48", 23 * 48 + 2, 2 * 48 * 23);
  counts("gen:uvsphere:4096x3", 4095 * 3 + 2, 2 * 3 * 4095);
  counts("gen:uvsphere:2x4096", 4096 + 2, 2 * 4096);
  counts("gen:icosphere:0", 12, 20);
  counts("gen:icosphere:3", 642, 1280);
  counts("gen:torus:3x3", 9, 18);
  counts("gen:torus:4096x3", 4096 * 3, 2 * 4096 * 3);
  counts("gen:torus:3x4096", 3 * 4096, 2 * 3 * 4096);
  // A name gives the generator's mesh with the other sizes at their defaults.
  Mesh m;
  ASSERT_TRUE(make_generated("gen:torus:5x4", m).ok);
  const Mesh t = make_torus(5, 4);
  EXPECT_EQ(m.positions, t.positions);
  EXPECT_EQ(m.triangles, t.triangles);
  EXPECT_EQ(m.normals, t.normals);
  ASSERT_TRUE(make_generated("gen:uvsphere:3x5", m).ok);
  EXPECT_EQ(m.positions, make_uv_sphere(3, 5).positions);
  ASSERT_TRUE(make_generated("gen:icosphere:1", m).ok);
  EXPECT_EQ(m.positions, make_icosphere(1).positions);
}

TEST(Generate, IcosphereLevelEight) {
  // The largest level a name may ask for: 20 * 4^8 triangles.
  Mesh m;
  ASSERT_TRUE(make_generated("gen:icosphere:8", m).ok);
  EXPECT_EQ(m.triangle_count(), 1310720u);
  EXPECT_EQ(m.vertex_count(), 655362u);
}

TEST(Generate, SpecsOutsideTheirBoundsAreRefused) {
  const std::string message =
      "unknown generated mesh (expected gen:uvsphere:RxS with R from 2 and S from 3 to 4096, gen:icosphere:LEVEL "
      "with LEVEL from 0 to 8, or gen:torus:NUxNV with NU and NV from 3 to 4096)";
  for (const char* bad : {
           "gen:", "gen:uvsphere", "gen:uvsphere:", "gen:cube:3", "uvsphere:2x3",
           // uvsphere: rings 2..4096, segments 3..4096
           "gen:uvsphere:1x3", "gen:uvsphere:2x2", "gen:uvsphere:4097x3", "gen:uvsphere:2x4097", "gen:uvsphere:0x0",
           // the form: two decimal numbers joined by a lower-case x, nothing else
           "gen:uvsphere:2x", "gen:uvsphere:x3", "gen:uvsphere:2X3", "gen:uvsphere:2*3", "gen:uvsphere:2x3x4",
           "gen:uvsphere:+2x3", "gen:uvsphere:-2x3", "gen:uvsphere:2x-3", "gen:uvsphere: 2x3", "gen:uvsphere:2x3 ",
           "gen:uvsphere:2.0x3", "gen:uvsphere:24", "gen:uvsphere:4294967298x3",
           // icosphere: one level 0..8
           "gen:icosphere:", "gen:icosphere:9", "gen:icosphere:-1", "gen:icosphere:1x1", "gen:icosphere:1.5",
           "gen:icosphere:4294967296",
           // torus: 3..4096 each
           "gen:torus:2x3", "gen:torus:3x2", "gen:torus:4097x3", "gen:torus:3x4097", "gen:torus:3",
           "gen:torus:3x3x3", "gen:Torus:3x3"}) {
    Mesh m;
    const Status s = make_generated(bad, m);
    EXPECT_FALSE(s.ok) << bad;
    EXPECT_EQ(s.message, message) << bad;
  }
}

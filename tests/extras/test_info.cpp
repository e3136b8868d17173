// tests/extras/test_info.cpp: analyze_mesh (litbake/info.h), what `litbake
// info` prints, on meshes whose counts are known by hand: one built with
// duplicates, degenerates, non-manifold and boundary edges and unused
// vertices, a closed tetrahedron, an open grid and the empty mesh.
#include <litbake/generate.h>
#include <litbake/info.h>
#include <litbake/mesh.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <ostream>

namespace {

using namespace litbake;

// The counts analyze_mesh works out itself (the loader's are passed on).
struct Found {
  std::size_t vertices, triangles, degenerate, duplicate_faces, boundary, nonmanifold, duplicate_positions, unused;
  bool operator==(const Found&) const = default;
};

Found found(const MeshInfo& i) {
  return {i.vertices,          i.triangles,           i.degenerate_faces, i.duplicate_faces,
          i.boundary_edges,    i.nonmanifold_edges,   i.duplicate_positions, i.unused_vertices};
}

std::ostream& operator<<(std::ostream& os, const Found& f) {
  return os << f.vertices << " vertices, " << f.triangles << " triangles, degenerate " << f.degenerate << ", duplicate faces " << f.duplicate_faces << ", boundary "
            << f.boundary << ", non-manifold " << f.nonmanifold << ", duplicate positions "
            << f.duplicate_positions << ", unused " << f.unused;
}

}  // namespace

TEST(AnalyzeMesh, HandMadeMeshWithEveryOddity) {
  Mesh m;
  m.positions = {
      0, 0, 0,                             // 0
      1, 0, 0,                             // 1
      0, 1, 0,                             // 2
      1, 1, 0,                             // 3
      1, 0, 0,                             // 4: the position of 1
      5, 5, 5,                             // 5: unused
      0, 0, 0,                             // 6: the position of 0
      2, 2, 0,                             // 7: on the line through 0 and 3
      -0.0f, 1, -0.0f,                     // 8: the position of 2 (-0 is 0)
      std::nextafter(1.0f, 2.0f), 0, 0,    // 9: unused, one float step from 1: not its position
  };
  m.triangles = {
      0, 1, 2,  // t0
      1, 3, 2,  // t1
      2, 1, 0,  // t2: t0's vertices, the other way round
      0, 0, 1,  // t3: a repeated index (zero area)
      0, 3, 7,  // t4: collinear (zero area)
      4, 6, 8,  // t5: t0's positions through other vertices
  };
  // The loader's counts are passed on as they are.
  m.counts.file_faces = 5;
  m.counts.repeated_index_faces = 1;
  m.counts.polygons_triangulated = 1;
  m.counts.skipped_elements = 4;
  const MeshInfo info = analyze_mesh(m);
  EXPECT_EQ(info.file_faces, 5u);
  EXPECT_EQ(info.repeated_index_faces, 1u);
  EXPECT_EQ(info.polygons_triangulated, 1u);
  EXPECT_EQ(info.skipped_elements, 4u);
  EXPECT_EQ(info.bounds_min, glm::vec3(0, 0, 0));
  EXPECT_EQ(info.bounds_max, glm::vec3(5, 5, 5));
  // Degenerate: t3, t4. Duplicate face: t2. Edges by vertex index: 0-1
  // (t0, t2, t3 twice) and 1-2 (t0, t1, t2) are non-manifold; 0-2 (t0, t2)
  // is interior; 1-3, 2-3, 0-3, 3-7, 0-7 and t5's three edges are used once.
  // Duplicate positions: 4, 6, 8. Unused: 5, 9.
  EXPECT_EQ(found(info), (Found{10, 6, 2, 1, 8, 2, 3, 2}));
}

TEST(AnalyzeMesh, ClosedTetrahedron) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  const MeshInfo info = analyze_mesh(m);
  EXPECT_EQ(info.bounds_min, glm::vec3(0, 0, 0));
  EXPECT_EQ(info.bounds_max, glm::vec3(1, 1, 1));
  EXPECT_EQ(found(info), (Found{4, 4, 0, 0, 0, 0, 0, 0}));
}

TEST(AnalyzeMesh, OpenGridAndNegativeBounds) {
  // make_plane(n): (n + 1)^2 vertices on [-1, 1]^2, 2 n^2 triangles, 4 n
  // edges on the border.
  for (int n : {1, 3, 10}) {
    const MeshInfo info = analyze_mesh(make_plane(n));
    const std::size_t vertices = std::size_t((n + 1) * (n + 1)), triangles = std::size_t(2 * n * n);
    EXPECT_EQ(info.file_faces, triangles) << n;  // make_plane's own count
    EXPECT_EQ(found(info), (Found{vertices, triangles, 0, 0, std::size_t(4 * n), 0, 0, 0})) << n;
    EXPECT_EQ(info.bounds_min, glm::vec3(-1, -1, 0)) << n;
    EXPECT_EQ(info.bounds_max, glm::vec3(1, 1, 0)) << n;
  }
}

TEST(AnalyzeMesh, EmptyMesh) {
  const MeshInfo info = analyze_mesh(Mesh{});
  EXPECT_EQ(info.bounds_min, glm::vec3(0.0f));
  EXPECT_EQ(info.bounds_max, glm::vec3(0.0f));
  EXPECT_EQ(found(info), (Found{0, 0, 0, 0, 0, 0, 0, 0}));
}

TEST(AnalyzeMesh, ManyTrianglesCountedInParallel) {
  // 30001 separate triangles (beyond the parallel count's blocks), every
  // seventh flattened onto a line: ceil(30001 / 7) = 4286 degenerate, and
  // each triangle's 3 edges on the border.
  Mesh m;
  const std::size_t n = 30001;
  for (std::size_t t = 0; t < n; ++t) {
    const float x = float(t);
    const float top = t % 7 == 0 ? 0.0f : 1.0f;
    m.positions.insert(m.positions.end(), {x, 0, 0, x + 1, 0, 0, x, top, 0});
    const std::uint32_t v = std::uint32_t(3 * t);
    m.triangles.insert(m.triangles.end(), {v, v + 1, v + 2});
  }
  const MeshInfo info = analyze_mesh(m);
  // Every triangle's first vertex after the first is at the previous one's
  // second, and a flattened triangle's third at its own first.
  EXPECT_EQ(found(info), (Found{3 * n, n, 4286, 0, 3 * n, 0, (n - 1) + 4286, 0}));
}

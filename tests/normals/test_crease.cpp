// Crease-angle shading (Shading::crease, compute_crease_normals).
#include "support/test_support.h"

#include <litbake/bake.h>
#include <litbake/generate.h>

namespace {

litbake::BakeResult bake(const litbake::Mesh& m, litbake::Shading s, double crease = 30.0) {
  litbake::BakeOptions o;
  o.shading = s;
  o.normals = litbake::NormalSource::computed;
  o.weighting = litbake::NormalWeighting::angle;
  o.crease_angle = crease;
  litbake::BakeResult r;
  EXPECT_TRUE(litbake::bake_mesh(m, litbake::default_scene(), o, r));
  return r;
}

litbake::Mesh cube() {
  litbake::Mesh m;
  litbake::Warnings w;
  EXPECT_TRUE(litbake::load_mesh(litbake::test::project_path("meshes/cube.obj"), m, w));
  return m;
}

// Colour at every triangle corner, for layouts that differ.
std::vector<float> corner_colors(const litbake::BakedMesh& m) {
  std::vector<float> c;
  for (std::uint32_t v : m.triangles) c.insert(c.end(), &m.colors[4 * v], &m.colors[4 * v] + 4);
  return c;
}

TEST(Crease, CubeAt30DegreesIs24VerticesWithExactlyFlatColours) {
  const litbake::Mesh m = cube();
  ASSERT_EQ(m.vertex_count(), 8u);
  ASSERT_EQ(m.triangle_count(), 12u);
  const auto crease = bake(m, litbake::Shading::crease, 30.0);
  const auto flat = bake(m, litbake::Shading::flat);
  EXPECT_EQ(crease.mesh.vertex_count(), 24u);  // 8 corners x 3 faces
  EXPECT_EQ(crease.mesh.triangle_count(), 12u);
  EXPECT_EQ(flat.mesh.vertex_count(), 36u);
  EXPECT_EQ(corner_colors(crease.mesh), corner_colors(flat.mesh));
}

TEST(Crease, CubeAbove90DegreesIsTheSmoothBake) {
  const litbake::Mesh m = cube();
  const auto crease = bake(m, litbake::Shading::crease, 100.0);
  const auto smooth = bake(m, litbake::Shading::smooth);
  EXPECT_EQ(crease.mesh.vertex_count(), 8u);
  EXPECT_EQ(corner_colors(crease.mesh), corner_colors(smooth.mesh));
}

TEST(Crease, UvSphereAt30DegreesHasAsManyVerticesAsTheSmoothBake) {
  const litbake::Mesh m = litbake::make_uv_sphere(16, 32);
  const auto crease = bake(m, litbake::Shading::crease, 30.0);
  const auto smooth = bake(m, litbake::Shading::smooth);
  EXPECT_EQ(smooth.mesh.vertex_count(), 15u * 32u + 2u);
  EXPECT_EQ(crease.mesh.vertex_count(), smooth.mesh.vertex_count());
  EXPECT_EQ(corner_colors(crease.mesh), corner_colors(smooth.mesh));  // same sums in the same order
  // At 5 degrees the ring and segment edges (about 11 degrees) are sharp but
  // the diagonals inside each nearly planar quad are not: between smooth and flat.
  const auto sharp = bake(m, litbake::Shading::crease, 5.0);
  EXPECT_GT(sharp.mesh.vertex_count(), smooth.mesh.vertex_count());
  EXPECT_LT(sharp.mesh.vertex_count(), 3 * m.triangle_count());
}

TEST(Crease, BoundaryEdgesAreSharpButDoNotSplitAFan) {
  // An open plane: its boundary edges are sharp, but each vertex's faces stay
  // connected through interior edges, so no vertex splits.
  const litbake::Mesh m = litbake::make_plane(4);
  const auto crease = bake(m, litbake::Shading::crease, 30.0);
  EXPECT_EQ(crease.mesh.vertex_count(), m.vertex_count());
}

TEST(Crease, NonManifoldAndDegenerateFacesSplitAndKeepNormalsDefined) {
  // Three triangles on one edge (0, 1): non-manifold, so sharp; plus a
  // degenerate triangle, whose corners get the vertex's smooth normal.
  litbake::Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0.5f, 1, 0, 0.5f, -1, 0, 0.5f, 0, 1, 2, 0, 0};
  m.triangles = {0, 1, 2, 1, 0, 3, 0, 1, 4, 1, 5, 5};
  litbake::NormalStats st;
  const litbake::CornerNormals cn = litbake::compute_crease_normals(m.positions, m.triangles,
                                                                    litbake::NormalWeighting::angle, 179.0, st);
  ASSERT_EQ(cn.corner.size(), 12u);
  // Every edge is sharp (non-manifold, boundary, or on the degenerate face),
  // so every corner has a normal of its own.
  EXPECT_EQ(cn.normals.size() / 3, 3u + 3u + 3u + 3u);
  for (float x : cn.normals) EXPECT_TRUE(std::isfinite(x));
  EXPECT_EQ(st.degenerate_faces, 1u);
}

}  // namespace

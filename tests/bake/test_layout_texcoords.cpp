// The engine's layouts with texture coordinates (bake/layout.cpp): a vertex
// whose corners name different texture coordinate records is split, as one
// whose corners disagree on normal or material; BakedMesh::texcoords holds
// each output vertex's. Counts and coordinates by hand.
#include <litbake/bake.h>
#include <litbake/mesh.h>

#include <gtest/gtest.h>

#include <vector>

using namespace litbake;

namespace {

// Two triangles over a unit square, (0 1 2) and (1 3 2); vertex 1's corners
// name texture records 1 and 4, vertex 2's both name record 2.
Mesh square(bool texcoords) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  m.triangles = {0, 1, 2, 1, 3, 2};
  m.triangle_source = {0, 1};
  if (texcoords) {
    m.texcoords = {0, 0, 1, 0, 0, 1, 1, 1, 0.5f, 0.25f};
    m.corner_texcoords = {0, 1, 2, 4, 3, 2};
  }
  return m;
}

BakedMesh bake(const Mesh& m, Shading shading = Shading::smooth) {
  BakeOptions opt;
  opt.shading = shading;
  BakeResult r;
  EXPECT_TRUE(bake_mesh(m, default_scene(), opt, r).ok);
  return r.mesh;
}

}  // namespace

TEST(LayoutTexcoords, CornersNamingDifferentRecordsSplitTheirVertex) {
  const BakedMesh b = bake(square(true));
  // Vertices 0, 1 (record 1), 2, then 1 again (record 4) and 3.
  ASSERT_EQ(b.vertex_count(), 5u);
  EXPECT_EQ(b.source, (std::vector<std::uint32_t>{0, 1, 2, 1, 3}));
  EXPECT_EQ(b.triangles, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 2}));
  EXPECT_EQ(b.texcoords, (std::vector<float>{0, 0, 1, 0, 0, 1, 0.5f, 0.25f, 1, 1}));
}

TEST(LayoutTexcoords, WithoutTextureCoordinatesNothingSplits) {
  const BakedMesh b = bake(square(false));
  EXPECT_EQ(b.vertex_count(), 4u);
  EXPECT_TRUE(b.source.empty());
  EXPECT_TRUE(b.texcoords.empty());
}

TEST(LayoutTexcoords, FlatShadingGivesEachCornerItsRecord) {
  const BakedMesh b = bake(square(true), Shading::flat);
  ASSERT_EQ(b.vertex_count(), 6u);
  EXPECT_EQ(b.texcoords, (std::vector<float>{0, 0, 1, 0, 0, 1, 0.5f, 0.25f, 1, 1, 0, 1}));
}

// Per-vertex records (PLY's s t): each output vertex its source vertex's.
TEST(LayoutTexcoords, PerVertexRecordsFollowTheSourceVertex) {
  Mesh m = square(false);
  m.texcoords = {0, 0, 1, 0, 0, 1, 1, 1};
  const BakedMesh b = bake(m, Shading::flat);
  ASSERT_EQ(b.vertex_count(), 6u);
  EXPECT_EQ(b.texcoords, (std::vector<float>{0, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0, 1}));
}

// Two-sided lighting without a viewer: the back copies keep their fronts'.
TEST(LayoutTexcoords, BackCopiesKeepTheirTextureCoordinates) {
  Scene scene = default_scene();
  scene.light_model.two_side = true;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(square(true), scene, BakeOptions{}, r).ok);
  ASSERT_TRUE(r.mesh.faces_per_side);
  ASSERT_EQ(r.mesh.vertex_count(), 10u);
  for (std::size_t v = 0; v < 5; ++v) {
    EXPECT_EQ(r.mesh.texcoords[2 * (v + 5)], r.mesh.texcoords[2 * v]);
    EXPECT_EQ(r.mesh.texcoords[2 * (v + 5) + 1], r.mesh.texcoords[2 * v + 1]);
  }
}

// tests/bake/test_bake_asset.cpp: the asset a bake hands on (mesh.h's
// SourceAsset, export.h's BakedMesh::asset and ::source): a format's own
// SourceAsset reaches the baked mesh as the same object, and every output
// triangle's corners name the mesh vertices of the same mesh triangle.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace {

using namespace litbake;

// What a format's reader would keep for its writer.
struct KeptComments : SourceAsset {
  KeptComments() : SourceAsset("ply") {}
  std::string comments = "comment made by hand";
};

// Output vertex v's mesh vertex (BakedMesh::source; empty: v itself).
std::uint32_t source_of(const BakedMesh& b, std::uint32_t v) { return b.source.empty() ? v : b.source[v]; }

void expect_corners_from_the_mesh(const Mesh& mesh, const BakedMesh& baked) {
  const std::size_t n = mesh.triangle_count();
  ASSERT_EQ(baked.triangle_count(), baked.faces_per_side ? 2 * n : n);
  if (!baked.source.empty()) {
    ASSERT_EQ(baked.source.size(), baked.vertex_count());
  }
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(source_of(baked, baked.triangles[3 * t + k]), mesh.triangles[3 * t + k]) << t << "," << k;
}

}  // namespace

TEST(SourceAssetContract, TheFormatIdItIsMadeWith) {
  const SourceAsset plain("gltf");
  EXPECT_EQ(plain.format, "gltf");
  const KeptComments kept;
  EXPECT_EQ(kept.format, "ply");
  EXPECT_EQ(kept.comments, "comment made by hand");
}

// The asset of the mesh its reader made (SourceAsset's counts) reaches the
// output as it is; with other counts it describes another mesh, and the
// output has none, with one warning.
TEST(SourceAssetContract, BakeHandsTheSameAssetOn) {
  Mesh mesh = make_icosphere(1);
  auto made = std::make_shared<KeptComments>();
  made->vertex_count = mesh.vertex_count();
  made->triangle_count = mesh.triangle_count();
  const std::shared_ptr<const KeptComments> asset = made;
  mesh.asset = asset;
  for (Shading shading : {Shading::smooth, Shading::flat}) {
    BakeOptions o;
    o.shading = shading;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, default_scene(), o, r).ok);
    EXPECT_EQ(r.mesh.asset.get(), asset.get());
    const auto* kept = dynamic_cast<const KeptComments*>(r.mesh.asset.get());
    ASSERT_NE(kept, nullptr);
    EXPECT_EQ(kept->comments, "comment made by hand");
    expect_corners_from_the_mesh(mesh, r.mesh);
  }
  EXPECT_EQ(asset.use_count(), 3);  // the mesh's and this test's two: no bake kept one
  made->triangle_count = mesh.triangle_count() + 1;
  for (Shading shading : {Shading::smooth, Shading::flat}) {
    BakeOptions o;
    o.shading = shading;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(mesh, default_scene(), o, r).ok);
    EXPECT_EQ(r.mesh.asset, nullptr);
    ASSERT_EQ(r.report.warnings.size(), 1u);
    EXPECT_EQ(r.report.warnings[0].message,
              "the mesh has 42 vertices and 80 triangles, not the 42 vertices and 81 triangles it was read with, so "
              "the output is a mesh of its own: it does not keep what the input's PLY file holds beyond the mesh");
  }
  // Without an asset, none.
  mesh.asset.reset();
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, default_scene(), BakeOptions{}, r).ok);
  EXPECT_EQ(r.mesh.asset, nullptr);
}

TEST(SourceAssetContract, SmoothSharedVerticesAreTheMeshsOwn) {
  // Smooth shading of a one-material mesh: output vertex v is mesh vertex v.
  const Mesh mesh = make_torus(8, 6);
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, default_scene(), BakeOptions{}, r).ok);
  EXPECT_TRUE(r.mesh.source.empty());
  EXPECT_EQ(r.mesh.vertex_count(), mesh.vertex_count());
  expect_corners_from_the_mesh(mesh, r.mesh);
  // Flat shading: a vertex per corner, each naming its mesh vertex.
  BakeOptions flat;
  flat.shading = Shading::flat;
  ASSERT_TRUE(bake_mesh(mesh, default_scene(), flat, r).ok);
  EXPECT_EQ(r.mesh.vertex_count(), 3 * mesh.triangle_count());
  EXPECT_EQ(r.mesh.source.size(), 3 * mesh.triangle_count());
  expect_corners_from_the_mesh(mesh, r.mesh);
}

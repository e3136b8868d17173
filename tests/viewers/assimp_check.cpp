// assimp (an independent reader) loads litbake's PLY, OBJ, glb and gltf
// outputs (from make_viewer_files) and must see the faces, positions and
// colours litbake wrote, corner by corner.
//   litbake_assimp_check FILES_DIR
//
// assimp hands colours over as the numbers in the file, in [0, 1]: display
// values for PLY (uchar / 255) and OBJ, linear values for glTF (normalized
// bytes / 255, or floats). So PLY and OBJ must match litbake's display
// bytes, glTF its linear values, and glTF converted back to display bytes
// must match PLY's (within the 8-bit linear rounding for .glb).
#include <litbake/gltf.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

std::string g_dir;

nlohmann::json expected() {
  std::ifstream f(std::filesystem::path(g_dir) / "expected.json");
  return nlohmann::json::parse(f);
}

void check_file(const nlohmann::json& mesh, const nlohmann::json& file) {
  const std::string name = file["name"], colors = file["colors"];
  SCOPED_TRACE(name);
  Assimp::Importer imp;
  // No post-processing that could merge, split or reorder vertices.
  const aiScene* sc = imp.ReadFile((std::filesystem::path(g_dir) / name).string(), 0);
  ASSERT_NE(sc, nullptr) << imp.GetErrorString();
  ASSERT_EQ(sc->mNumMeshes, 1u);
  const aiMesh* m = sc->mMeshes[0];
  const auto tris = mesh["triangles"].get<std::vector<std::uint32_t>>();
  const auto pos = mesh["positions"].get<std::vector<float>>();
  const auto disp = mesh["display_unorm8"].get<std::vector<int>>();
  const auto lin8 = mesh["linear_unorm8"].get<std::vector<int>>();
  const auto linf = mesh["linear_float"].get<std::vector<float>>();
  const std::size_t faces = mesh["faces"], vertices = mesh["vertices"];
  ASSERT_EQ(m->mNumFaces, faces);
  ASSERT_TRUE(m->HasVertexColors(0)) << "assimp found no vertex colours";
  // Indexed formats keep litbake's vertices; assimp's OBJ importer gives every corner its own.
  EXPECT_TRUE(m->mNumVertices == vertices || m->mNumVertices == 3 * faces) << m->mNumVertices;
  double pos_err = 0, col_err = 0;
  int back_err = 0;
  for (std::size_t f = 0; f < faces; ++f) {
    ASSERT_EQ(m->mFaces[f].mNumIndices, 3u);
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t i = m->mFaces[f].mIndices[c], v = tris[3 * f + std::size_t(c)];
      ASSERT_LT(i, m->mNumVertices);
      const aiVector3D& p = m->mVertices[i];
      for (int k = 0; k < 3; ++k) pos_err = std::max(pos_err, std::fabs(double(p[k]) - pos[3 * v + std::size_t(k)]));
      const aiColor4D& col = m->mColors[0][i];
      const float got[3] = {col.r, col.g, col.b};
      for (int k = 0; k < 3; ++k) {
        const std::size_t j = 3 * v + std::size_t(k);
        double want = 0;
        float display = 0;
        if (colors == "display_unorm8") {
          want = disp[j] / 255.0;
          display = got[k];
        } else {
          want = colors == "linear_unorm8" ? lin8[j] / 255.0 : double(linf[j]);
          display = litbake::linear_to_srgb(got[k]);
        }
        col_err = std::max(col_err, std::fabs(double(got[k]) - want));
        back_err = std::max(back_err, std::abs(int(std::lround(255.0 * display)) - disp[j]));
      }
    }
  }
  EXPECT_LE(pos_err, 1e-6);
  EXPECT_LE(col_err, 1e-6) << "colours differ from what litbake wrote";
  const int tol = colors == "linear_unorm8" ? litbake::gltf_unorm8_roundtrip_error() : colors == "linear_float" ? 1 : 0;
  EXPECT_LE(back_err, tol) << "display bytes differ";
  std::printf("assimp %s: %u faces, %u vertices, max position error %.2e, max colour error %.2e, display bytes within %d\n",
              name.c_str(), m->mNumFaces, m->mNumVertices, pos_err, col_err, back_err);
}

TEST(Assimp, ReadsEveryLitbakeOutput) {
  const nlohmann::json e = expected();
  ASSERT_FALSE(e["meshes"].empty());
  for (const auto& mesh : e["meshes"])
    for (const auto& file : mesh["files"]) check_file(mesh, file);
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc != 2) {
    std::fprintf(stderr, "usage: litbake_assimp_check FILES_DIR\n");
    return 2;
  }
  g_dir = argv[1];
  return RUN_ALL_TESTS();
}

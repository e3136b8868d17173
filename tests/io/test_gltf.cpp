// glTF export: colour-space conversion against the closed-form sRGB EOTF, and
// write-then-read round trips through tinygltf directly and through read_gltf.
#include "support/test_support.h"

#include <litbake/bake.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>

namespace {

// IEC 61966-2-1, written out here independently of the library.
double eotf(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

TEST(Gltf, SrgbToLinearIsTheClosedFormEotf) {
  for (int b = 0; b <= 255; ++b) {
    const double c = b / 255.0;
    EXPECT_NEAR(litbake::srgb_to_linear(float(c)), eotf(c), 1e-7 + 1e-6 * eotf(c)) << b;
    EXPECT_EQ(litbake::gltf_unorm8(float(c)), int(std::lround(255.0 * eotf(b / 255.0)))) << b;
    EXPECT_NEAR(litbake::linear_to_srgb(litbake::srgb_to_linear(float(c))), c, 2e-6) << b;
  }
  // Hand-checked points: the linear segment, its end, mid grey, white.
  EXPECT_NEAR(litbake::srgb_to_linear(0.02f), 0.02 / 12.92, 1e-9);
  EXPECT_NEAR(litbake::srgb_to_linear(0.04045f), 0.04045 / 12.92, 1e-8);
  EXPECT_NEAR(litbake::srgb_to_linear(0.5f), 0.21404114, 1e-7);
  EXPECT_EQ(litbake::srgb_to_linear(1.0f), 1.0f);
  EXPECT_EQ(litbake::srgb_to_linear(0.0f), 0.0f);
  EXPECT_EQ(litbake::srgb_to_linear(2.0f), 1.0f);  // clamped
  // Both pieces meet at the threshold (continuity of the EOTF).
  EXPECT_NEAR(0.04045 / 12.92, std::pow((0.04045 + 0.055) / 1.055, 2.4), 1e-7);
  // The 8-bit linear loss: display bytes 0..6 all become linear byte 0.
  EXPECT_EQ(litbake::gltf_unorm8(6.0f / 255.0f), 0);
  EXPECT_EQ(litbake::gltf_unorm8(7.0f / 255.0f), 1);
  EXPECT_EQ(litbake::gltf_unorm8_roundtrip_error(), 6);
}

litbake::BakedMesh baked_torus() {
  litbake::Scene scene;
  EXPECT_TRUE(litbake::load_scene(litbake::test::project_path("scenes/shiny.json"), scene));
  litbake::Mesh mesh;
  litbake::Warnings w;
  EXPECT_TRUE(litbake::load_mesh(litbake::test::project_path("meshes/torus.ply"), mesh, w));
  litbake::BakeResult r;
  EXPECT_TRUE(litbake::bake_mesh(mesh, scene, {}, r));
  return r.mesh;
}

template <class T>
std::vector<T> accessor_data(const tinygltf::Model& m, int index, std::size_t comps) {
  const tinygltf::Accessor& a = m.accessors.at(std::size_t(index));
  const tinygltf::BufferView& v = m.bufferViews.at(std::size_t(a.bufferView));
  const auto& buf = m.buffers.at(std::size_t(v.buffer)).data;
  std::vector<T> out(a.count * comps);
  EXPECT_LE(v.byteOffset + a.byteOffset + out.size() * sizeof(T), buf.size());
  std::memcpy(out.data(), buf.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(T));
  return out;
}

class GltfRoundTrip : public ::testing::TestWithParam<std::tuple<bool, litbake::ColorType>> {};

TEST_P(GltfRoundTrip, TinygltfReadsWhatLitbakeWrote) {
  const auto [binary, ctype] = GetParam();
  const litbake::BakedMesh m = baked_torus();
  const litbake::test::TestDir scratch("gltf");
  const std::filesystem::path& dir = scratch.path;
  const std::string path = (dir / (std::string("torus") + (ctype == litbake::ColorType::float32 ? "-f" : "-u") +
                                   (binary ? ".glb" : ".gltf"))).string();
  litbake::WriteOptions wo;
  wo.colors = ctype;
  wo.normals = true;
  ASSERT_TRUE(litbake::write_mesh(path, m, wo));

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                     : loader.LoadASCIIFromFile(&model, &err, &warn, path)) << err;
  EXPECT_EQ(model.asset.version, "2.0");
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& p = model.meshes[0].primitives[0];
  EXPECT_EQ(p.mode, TINYGLTF_MODE_TRIANGLES);
  // Unlit material, declared as used.
  ASSERT_EQ(model.materials.size(), 1u);
  EXPECT_TRUE(model.materials[0].extensions.count("KHR_materials_unlit"));
  EXPECT_NE(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_materials_unlit"),
            model.extensionsUsed.end());
  EXPECT_EQ(model.materials[0].pbrMetallicRoughness.baseColorFactor, (std::vector<double>{1, 1, 1, 1}));

  const std::size_t nv = m.vertex_count();
  const tinygltf::Accessor& pa = model.accessors.at(std::size_t(p.attributes.at("POSITION")));
  EXPECT_EQ(pa.count, nv);
  EXPECT_EQ(pa.minValues.size(), 3u);
  EXPECT_EQ(accessor_data<float>(model, p.attributes.at("POSITION"), 3), m.positions);
  EXPECT_EQ(accessor_data<std::uint32_t>(model, p.indices, 1), m.triangles);
  EXPECT_EQ(model.accessors.at(std::size_t(p.attributes.at("NORMAL"))).count, nv);

  const int ci = p.attributes.at("COLOR_0");
  const tinygltf::Accessor& ca = model.accessors.at(std::size_t(ci));
  EXPECT_EQ(ca.type, TINYGLTF_TYPE_VEC4);
  EXPECT_EQ(ca.count, nv);
  if (ctype == litbake::ColorType::uchar) {
    EXPECT_EQ(ca.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
    EXPECT_TRUE(ca.normalized);
    const auto c = accessor_data<std::uint8_t>(model, ci, 4);
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k) {
        const float display = float(litbake::quantize_unorm8(m.colors[4 * i + std::size_t(k)])) / 255.0f;
        ASSERT_EQ(c[4 * i + std::size_t(k)], std::lround(255.0 * eotf(display))) << i;
      }
  } else {
    EXPECT_EQ(ca.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    const auto c = accessor_data<float>(model, ci, 4);
    for (std::size_t i = 0; i < nv; ++i)
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(c[4 * i + std::size_t(k)], eotf(std::clamp(m.colors[4 * i + std::size_t(k)], 0.0f, 1.0f)), 1e-6);
  }

  // read_gltf (used by render) gives back display values.
  litbake::BakedMesh back;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::read_gltf(path, back, w));
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(back.triangles, m.triangles);
  const int tol = ctype == litbake::ColorType::uchar ? litbake::gltf_unorm8_roundtrip_error() : 1;
  for (std::size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k)
      ASSERT_LE(std::abs(int(litbake::quantize_unorm8(back.colors[4 * i + std::size_t(k)])) -
                         int(litbake::quantize_unorm8(m.colors[4 * i + std::size_t(k)]))),
                tol);
}

INSTANTIATE_TEST_SUITE_P(Formats, GltfRoundTrip,
                         ::testing::Combine(::testing::Bool(),
                                            ::testing::Values(litbake::ColorType::uchar, litbake::ColorType::float32)));

// A mesh's own texture coordinates (an OBJ's or a PLY's) are written as
// TEXCOORD_0 in glTF's convention, (u, 1 - v); a mesh without them has none.
TEST(Gltf, TextureCoordinatesAreWrittenAsTexcoord0) {
  litbake::BakedMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.colors = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
  m.triangles = {0, 1, 2};
  m.texcoords = {0.0f, 0.0f, 1.0f, 0.25f, 0.5f, 1.0f};
  const litbake::test::TestDir scratch("gltf-uv");
  const std::string path = (scratch.path / "uv.glb").string();
  ASSERT_TRUE(litbake::write_mesh(path, m, {}));
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  const tinygltf::Primitive& p = model.meshes.at(0).primitives.at(0);
  ASSERT_TRUE(p.attributes.count("TEXCOORD_0"));
  const tinygltf::Accessor& a = model.accessors.at(std::size_t(p.attributes.at("TEXCOORD_0")));
  EXPECT_EQ(a.type, TINYGLTF_TYPE_VEC2);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_EQ(accessor_data<float>(model, p.attributes.at("TEXCOORD_0"), 2),
            (std::vector<float>{0.0f, 1.0f, 1.0f, 0.75f, 0.5f, 0.0f}));

  m.texcoords.clear();
  ASSERT_TRUE(litbake::write_mesh(path, m, {}));
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path)) << err;
  EXPECT_FALSE(model.meshes.at(0).primitives.at(0).attributes.count("TEXCOORD_0"));
}

TEST(Gltf, FailedWriteLeavesNothing) {
  const litbake::test::TestDir scratch("gltf-fail");
  const std::filesystem::path dir = scratch.path / "absent";
  litbake::BakedMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.colors = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
  m.triangles = {0, 1, 2};
  EXPECT_FALSE(litbake::write_mesh((dir / "x.glb").string(), m, {}));
  EXPECT_FALSE(std::filesystem::exists(dir));
  const litbake::FormatInfo* f = litbake::format_for_path("a/B.GLB");
  ASSERT_TRUE(f && f->write);
  EXPECT_EQ(f->id, "glb");
  f = litbake::format_for_path("b.gltf");
  ASSERT_TRUE(f && f->write);
  EXPECT_EQ(f->id, "gltf");
}

}  // namespace

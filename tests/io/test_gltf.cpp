// glTF export: colour-space conversion against the closed-form sRGB EOTF, and
// write-then-read round trips through tinygltf directly and through read_gltf.
#include "io/gltf_files.h"
#include "support/test_support.h"

#include <litbake/bake.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>

#include <tiny_gltf.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>
#include <vector>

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

// An OBJ baked to glTF: a primitive per material its triangles use, in the
// order of first use (triangles before any usemtl: the default material),
// all over one set of attributes; each material unlit with its MTL name,
// and the one whose map_Kd is a PNG with it as its base colour texture (the
// PNG's bytes in a buffer view, a repeating, bilinear sampler); a TGA is not
// a glTF image and is named in a warning, as are the library's other
// statements. --texture ignore writes no texture.
TEST(Gltf, AnObjsMaterialsArePrimitivesWithTheirNamesAndTextures) {
  const litbake::test::TestDir d("gltf-materials");
  const std::string& png_bytes = litbake::test::gltf::one_texel_png();
  std::ofstream(d.path / "t.png", std::ios::binary) << png_bytes;
  std::ofstream(d.path / "t.tga", std::ios::binary) << std::string("\0\0\2\0\0\0\0\0", 8);
  std::ofstream(d.path / "m.mtl") << "newmtl red\nKd 1 0 0\nKs 1 1 1\nnewmtl tex\nKd 1 1 1\nmap_Kd t.png\n"
                                     "newmtl tga\nKd 1 1 1\nmap_Kd t.tga\n";
  // Five triangles, each over vertices of its own: triangle k at x = k.
  std::ostringstream obj;
  obj << "mtllib m.mtl\nvt 0 0\nvt 1 0\nvt 0 1\n";
  for (int k = 0; k < 5; ++k) obj << "v " << k << " 0 0\nv " << k + 1 << " 0 0\nv " << k << " 1 0\n";
  const char* uses[] = {nullptr, "red", "tex", "red", "tga"};
  for (int k = 0; k < 5; ++k) {
    if (uses[k]) obj << "usemtl " << uses[k] << "\n";
    obj << "f " << 3 * k + 1 << "/1 " << 3 * k + 2 << "/2 " << 3 * k + 3 << "/3\n";
  }
  std::ofstream(d.path / "in.obj") << obj.str();
  for (const char* name : {"out.glb", "out.gltf"}) {
    SCOPED_TRACE(name);
    const std::string out = (d.path / name).string();
    litbake::BakeReport report;
    std::string failed;
    ASSERT_TRUE(litbake::bake_file((d.path / "in.obj").string(), out, litbake::default_scene(), {}, report, failed).ok);
    const std::string format = std::string(name) == "out.glb" ? "GLB" : "glTF";
    std::vector<std::string> warnings;
    for (const litbake::Warning& w : report.warnings) warnings.push_back(w.message);
    EXPECT_EQ(warnings, (std::vector<std::string>{
                            format + " output does not keep from the input: the material library m.mtl beyond each "
                                     "material's name and diffuse texture",
                            "the diffuse textures of 'tga' are neither kept (" + format +
                                " output keeps PNG and JPEG images only) nor baked (--texture bake multiplies them "
                                "into the vertex colours)"}));
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(format == "GLB" ? loader.LoadBinaryFromFile(&model, &err, &warn, out)
                                : loader.LoadASCIIFromFile(&model, &err, &warn, out))
        << err;
    ASSERT_EQ(model.meshes.size(), 1u);
    const std::vector<tinygltf::Primitive>& prims = model.meshes[0].primitives;
    ASSERT_EQ(prims.size(), 4u);
    const std::vector<std::string> names = {"litbake_baked_unlit", "red", "tex", "tga"};
    const std::vector<std::vector<int>> triangles = {{0}, {1, 3}, {2}, {4}};
    for (std::size_t p = 0; p < prims.size(); ++p) {
      SCOPED_TRACE(names[p]);
      EXPECT_EQ(prims[p].attributes, prims[0].attributes);
      const tinygltf::Material& mat = model.materials.at(std::size_t(prims[p].material));
      EXPECT_EQ(mat.name, names[p]);
      EXPECT_TRUE(mat.extensions.count("KHR_materials_unlit"));
      EXPECT_EQ(mat.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{1, 1, 1, 1}));
      // Each triangle's first corner lies at x = k: the triangles of the material, in order.
      const std::vector<std::uint32_t> corners = accessor_data<std::uint32_t>(model, prims[p].indices, 1);
      const std::vector<float> pos = accessor_data<float>(model, prims[p].attributes.at("POSITION"), 3);
      ASSERT_EQ(corners.size(), 3 * triangles[p].size());
      for (std::size_t t = 0; t < triangles[p].size(); ++t) {
        EXPECT_EQ(pos[3 * corners[3 * t]], float(triangles[p][t]));
        EXPECT_EQ(pos[3 * corners[3 * t] + 1], 0.0f);
        EXPECT_EQ(pos[3 * corners[3 * t + 2] + 1], 1.0f);
      }
      EXPECT_EQ(mat.pbrMetallicRoughness.baseColorTexture.index >= 0, names[p] == "tex");
    }
    const tinygltf::Material& tex = model.materials.at(std::size_t(prims[2].material));
    const tinygltf::Texture& texture = model.textures.at(std::size_t(tex.pbrMetallicRoughness.baseColorTexture.index));
    EXPECT_EQ(tex.pbrMetallicRoughness.baseColorTexture.texCoord, 0);
    const tinygltf::Image& image = model.images.at(std::size_t(texture.source));
    EXPECT_EQ(image.mimeType, "image/png");
    ASSERT_GE(image.bufferView, 0);
    const tinygltf::BufferView& v = model.bufferViews.at(std::size_t(image.bufferView));
    const std::vector<unsigned char>& bin = model.buffers.at(std::size_t(v.buffer)).data;
    EXPECT_EQ(std::string(bin.begin() + std::ptrdiff_t(v.byteOffset), bin.begin() + std::ptrdiff_t(v.byteOffset + v.byteLength)),
              png_bytes);
    const tinygltf::Sampler& sampler = model.samplers.at(std::size_t(texture.sampler));
    EXPECT_EQ(sampler.wrapS, TINYGLTF_TEXTURE_WRAP_REPEAT);
    EXPECT_EQ(sampler.wrapT, TINYGLTF_TEXTURE_WRAP_REPEAT);
    EXPECT_EQ(sampler.magFilter, TINYGLTF_TEXTURE_FILTER_LINEAR);
    EXPECT_EQ(model.images.size(), 1u);
  }
  // --texture ignore: the materials without textures, and one warning for both.
  litbake::BakeOptions ignore;
  ignore.write.texture = litbake::TextureMode::ignore;
  litbake::BakeReport report;
  std::string failed;
  const std::string out = (d.path / "ignore.glb").string();
  ASSERT_TRUE(litbake::bake_file((d.path / "in.obj").string(), out, litbake::default_scene(), ignore, report, failed).ok);
  std::size_t warned = 0;
  for (const litbake::Warning& w : report.warnings)
    warned += w.message == "the diffuse textures of 'tex', 'tga' are neither kept (--texture ignore) nor baked "
                           "(--texture bake multiplies them into the vertex colours)";
  EXPECT_EQ(warned, 1u);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, out)) << err;
  EXPECT_EQ(model.meshes.at(0).primitives.size(), 4u);
  EXPECT_TRUE(model.textures.empty());
  EXPECT_TRUE(model.images.empty());
}

// An OBJ's objects are the glTF's nodes: a mesh per object (its `o` name),
// placed by a node of that name in scene 0, each with a primitive per
// material of its triangles; the materials shared between objects, written
// once. Without `o` lines its groups (`g`) are the nodes, a `g` without a
// name being OBJ's "default". Triangles before any are in "baked".
TEST(Gltf, AnObjsObjectsOrGroupsAreNodes) {
  const litbake::test::TestDir d("gltf-parts");
  std::ofstream(d.path / "m.mtl") << "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
  // Triangle k at x = k, each over vertices of its own.
  const auto write = [&](const std::string& name, const std::vector<std::string>& before) {
    std::ostringstream obj;
    obj << "mtllib m.mtl\n";
    for (std::size_t k = 0; k < before.size(); ++k) obj << "v " << k << " 0 0\nv " << k + 1 << " 0 0\nv " << k << " 1 0\n";
    for (std::size_t k = 0; k < before.size(); ++k) obj << before[k] << "f " << 3 * k + 1 << " " << 3 * k + 2 << " " << 3 * k + 3 << "\n";
    std::ofstream(d.path / name) << obj.str();
  };
  write("objects.obj", {"", "o wheel\ng rim\nusemtl red\n", "usemtl blue\n", "o body\nusemtl red\n", "o wheel\n"});
  write("groups.obj", {"g a\nusemtl red\n", "g\n", "g a\nusemtl blue\n"});
  const struct {
    const char* input;
    std::vector<std::string> nodes;
    std::vector<std::vector<std::vector<int>>> triangles;  // per node, per primitive: the triangles' k
    std::vector<std::vector<std::string>> materials;        // per node, per primitive
  } cases[] = {
      {"objects.obj",
       {"baked", "wheel", "body"},
       {{{0}}, {{1, 4}, {2}}, {{3}}},
       {{"litbake_baked_unlit"}, {"red", "blue"}, {"red"}}},
      {"groups.obj", {"a", "default"}, {{{0}, {2}}, {{1}}}, {{"red", "blue"}, {"red"}}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.input);
    const std::string out = (d.path / (std::string(c.input) + ".glb")).string();
    litbake::BakeReport report;
    std::string failed;
    ASSERT_TRUE(litbake::bake_file((d.path / c.input).string(), out, litbake::default_scene(), {}, report, failed).ok);
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, out)) << err;
    ASSERT_EQ(model.scenes.size(), 1u);
    ASSERT_EQ(model.nodes.size(), c.nodes.size());
    ASSERT_EQ(model.scenes[0].nodes.size(), c.nodes.size());
    std::set<int> materials;
    for (std::size_t n = 0; n < c.nodes.size(); ++n) {
      const tinygltf::Node& node = model.nodes[std::size_t(model.scenes[0].nodes[n])];
      EXPECT_EQ(node.name, c.nodes[n] == "baked" ? "" : c.nodes[n]);
      const tinygltf::Mesh& mesh = model.meshes.at(std::size_t(node.mesh));
      EXPECT_EQ(mesh.name, c.nodes[n]);
      ASSERT_EQ(mesh.primitives.size(), c.triangles[n].size()) << c.nodes[n];
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        const tinygltf::Primitive& prim = mesh.primitives[p];
        EXPECT_EQ(model.materials.at(std::size_t(prim.material)).name, c.materials[n][p]);
        materials.insert(prim.material);
        const std::vector<std::uint32_t> corners = accessor_data<std::uint32_t>(model, prim.indices, 1);
        const std::vector<float> pos = accessor_data<float>(model, prim.attributes.at("POSITION"), 3);
        ASSERT_EQ(corners.size(), 3 * c.triangles[n][p].size());
        for (std::size_t t = 0; t < c.triangles[n][p].size(); ++t)
          EXPECT_EQ(pos[3 * corners[3 * t]], float(c.triangles[n][p][t])) << c.nodes[n] << " " << p << " " << t;
      }
    }
    EXPECT_EQ(materials.size(), model.materials.size());  // each written once
  }
}

// A texture's transform (MTL map_Kd -o and -s) is written as
// KHR_texture_transform on the base colour texture, with the values the
// bake's texture sampling uses (MaterialTexture's offset, scale and
// rotation, glTF's convention), and litbake reads the GLB back with the
// same transform.
TEST(Gltf, ATexturesTransformIsWrittenAsKhrTextureTransform) {
  const litbake::test::TestDir d("gltf-transform");
  std::ofstream(d.path / "t.png", std::ios::binary) << litbake::test::gltf::one_texel_png();
  std::ofstream(d.path / "m.mtl") << "newmtl tex\nKd 1 1 1\nmap_Kd -o 0.5 0.25 0 -s 2 4 1 t.png\n";
  std::ofstream(d.path / "in.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                      "usemtl tex\nf 1/1 2/2 3/3\n";
  const std::string out = (d.path / "out.glb").string();
  litbake::BakeReport report;
  std::string failed;
  ASSERT_TRUE(litbake::bake_file((d.path / "in.obj").string(), out, litbake::default_scene(), {}, report, failed).ok);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, out)) << err;
  EXPECT_NE(std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_texture_transform"),
            model.extensionsUsed.end());
  const tinygltf::TextureInfo& info = model.materials.at(0).pbrMetallicRoughness.baseColorTexture;
  ASSERT_GE(info.index, 0);
  ASSERT_TRUE(info.extensions.count("KHR_texture_transform"));
  const tinygltf::Value& t = info.extensions.at("KHR_texture_transform");
  EXPECT_EQ(t.Get("offset").Get(0).GetNumberAsDouble(), 0.5);
  EXPECT_EQ(t.Get("offset").Get(1).GetNumberAsDouble(), 0.25);
  EXPECT_EQ(t.Get("scale").Get(0).GetNumberAsDouble(), 2.0);
  EXPECT_EQ(t.Get("scale").Get(1).GetNumberAsDouble(), 4.0);
  EXPECT_EQ(t.Get("rotation").GetNumberAsDouble(), 0.0);
  litbake::Mesh in, back;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::load_mesh((d.path / "in.obj").string(), in, w).ok);
  ASSERT_TRUE(litbake::load_mesh(out, back, w).ok);
  ASSERT_TRUE(in.materials.at(0).diffuse_texture && back.materials.at(0).diffuse_texture);
  const litbake::MaterialTexture &a = *in.materials[0].diffuse_texture, &b = *back.materials[0].diffuse_texture;
  EXPECT_EQ(a.offset, glm::vec2(0.5f, 0.25f));
  EXPECT_EQ(b.offset, a.offset);
  EXPECT_EQ(b.scale, a.scale);
  EXPECT_EQ(b.rotation, a.rotation);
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

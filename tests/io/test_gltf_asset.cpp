// A glTF asset through a bake (bake_file, glTF in and out): the output read
// back by tinygltf, independently of litbake's reader, against the input
// read by tinygltf too: every count and name kept (scenes, nodes, meshes,
// primitives, attributes, materials, textures, images, animations, skins),
// each triangle corner's POSITION and TEXCOORD_0 equal to the input's, only
// COLOR_0 (and _AO) added; a mesh placed by two nodes written once per node;
// the material unlit with baseColorFactor 1 and its texture kept, so that a
// viewer's COLOR_0 x baseColorFactor x texel is OpenGL's lit colour x texel
// (GL_MODULATE), with the lit colour worked out by hand; --texture ignore
// and bake; morph targets at their default weights; asset.minVersion;
// faces written per side marked single-sided; compressed input written
// decoded. Real assets: Debian's assimp
// test models (BoxTextured in its three forms, 2CylinderEngine, simple_skin,
// AnimatedMorphCube).
#include <gtest/gtest.h>
#include <litbake/bake.h>
#include <litbake/gltf.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/gltf_files.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;
using litbake::test::TestDir;
using namespace litbake::test::gltf;

const std::string kModels = "/usr/share/assimp/models/glTF2/";

bool no_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

tinygltf::Model read_model(const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&no_image, nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool ok = path.size() > 4 && path.substr(path.size() - 4) == ".glb"
                      ? loader.LoadBinaryFromFile(&m, &err, &warn, path)
                      : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  EXPECT_TRUE(ok) << path << ": " << err;
  return m;
}

// Element i of an accessor as bytes (byteStride and sparse substitution applied).
std::vector<unsigned char> element(const tinygltf::Model& m, int accessor, std::size_t i) {
  const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
  const std::size_t size = std::size_t(tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType)) *
                                       tinygltf::GetNumComponentsInType(std::uint32_t(a.type)));
  std::vector<unsigned char> out(size, 0);
  if (a.bufferView >= 0) {
    const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
    const std::size_t stride = v.byteStride ? v.byteStride : size;
    std::memcpy(out.data(), &m.buffers[std::size_t(v.buffer)].data[v.byteOffset + a.byteOffset + stride * i], size);
  }
  if (a.sparse.isSparse) {
    const auto& si = a.sparse.indices;
    const auto& sv = a.sparse.values;
    const tinygltf::BufferView& iv = m.bufferViews[std::size_t(si.bufferView)];
    const tinygltf::BufferView& vv = m.bufferViews[std::size_t(sv.bufferView)];
    const std::size_t isize = std::size_t(tinygltf::GetComponentSizeInBytes(std::uint32_t(si.componentType)));
    for (int j = 0; j < a.sparse.count; ++j) {
      std::uint32_t e = 0;
      std::memcpy(&e, &m.buffers[std::size_t(iv.buffer)].data[iv.byteOffset + std::size_t(si.byteOffset) + isize * std::size_t(j)],
                  isize);
      if (e == i)
        std::memcpy(out.data(), &m.buffers[std::size_t(vv.buffer)].data[vv.byteOffset + std::size_t(sv.byteOffset) + size * std::size_t(j)],
                    size);
    }
  }
  return out;
}

std::vector<std::uint32_t> corners(const tinygltf::Model& m, const tinygltf::Primitive& p) {
  std::vector<std::uint32_t> c;
  const std::size_t n = p.indices >= 0 ? m.accessors[std::size_t(p.indices)].count
                                       : m.accessors[std::size_t(p.attributes.at("POSITION"))].count;
  for (std::size_t i = 0; i < n; ++i) {
    if (p.indices < 0) {
      c.push_back(std::uint32_t(i));
      continue;
    }
    const std::vector<unsigned char> e = element(m, p.indices, i);
    std::uint32_t v = 0;
    std::memcpy(&v, e.data(), e.size());
    c.push_back(v);
  }
  return c;
}

// Checks every count and name, and per primitive the attributes and each
// triangle corner's values of every input attribute (the default bake keeps
// the triangles in order, each corner's vertex its input vertex).
void expect_kept(const tinygltf::Model& in, const tinygltf::Model& out, std::size_t extra_meshes) {
  EXPECT_EQ(out.scenes.size(), in.scenes.size());
  EXPECT_EQ(out.nodes.size(), in.nodes.size());
  EXPECT_EQ(out.meshes.size(), in.meshes.size() + extra_meshes);
  EXPECT_EQ(out.textures.size(), in.textures.size());
  EXPECT_EQ(out.images.size(), in.images.size());
  EXPECT_EQ(out.samplers.size(), in.samplers.size());
  EXPECT_EQ(out.animations.size(), in.animations.size());
  EXPECT_EQ(out.skins.size(), in.skins.size());
  EXPECT_EQ(out.cameras.size(), in.cameras.size());
  ASSERT_GE(out.materials.size(), in.materials.size());
  for (std::size_t i = 0; i < in.materials.size(); ++i) EXPECT_EQ(out.materials[i].name, in.materials[i].name);
  for (std::size_t i = 0; i < in.nodes.size(); ++i) {
    const tinygltf::Node &a = in.nodes[i], &b = out.nodes[i];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.children, a.children);
    EXPECT_EQ(b.matrix, a.matrix);
    EXPECT_EQ(b.translation, a.translation);
    EXPECT_EQ(b.rotation, a.rotation);
    EXPECT_EQ(b.scale, a.scale);
    EXPECT_EQ(b.skin, a.skin);
    ASSERT_EQ(b.mesh >= 0, a.mesh >= 0);
    if (a.mesh < 0) continue;
    const tinygltf::Mesh &ma = in.meshes[std::size_t(a.mesh)], &mb = out.meshes[std::size_t(b.mesh)];
    EXPECT_EQ(mb.name, ma.name);
    EXPECT_EQ(mb.weights, ma.weights);
    ASSERT_EQ(mb.primitives.size(), ma.primitives.size());
    for (std::size_t k = 0; k < ma.primitives.size(); ++k) {
      const tinygltf::Primitive &pa = ma.primitives[k], &pb = mb.primitives[k];
      std::set<std::string> want{"COLOR_0"}, got;
      for (const auto& [name, ai] : pa.attributes) want.insert(name);
      for (const auto& [name, ai] : pb.attributes) got.insert(name);
      EXPECT_EQ(got, want) << "node " << i << " primitive " << k;
      EXPECT_EQ(pb.targets.size(), pa.targets.size());
      if (pa.material >= 0) EXPECT_EQ(pb.material, pa.material);
      else EXPECT_EQ(out.materials[std::size_t(pb.material)].name, "litbake_baked_unlit");
      const std::vector<std::uint32_t> ca = corners(in, pa), cb = corners(out, pb);
      ASSERT_EQ(cb.size(), ca.size());
      for (const auto& [name, ai] : pa.attributes) {
        if (name == "COLOR_0") continue;
        std::size_t differ = 0;
        for (std::size_t c = 0; c < ca.size(); ++c)
          differ += element(in, ai, ca[c]) != element(out, pb.attributes.at(name), cb[c]);
        EXPECT_EQ(differ, 0u) << "node " << i << " primitive " << k << " " << name;
      }
      for (std::size_t t = 0; t < pa.targets.size(); ++t)
        for (const auto& [name, ai] : pa.targets[t]) {
          std::size_t differ = 0;
          for (std::size_t c = 0; c < ca.size(); ++c)
            differ += element(in, ai, ca[c]) != element(out, pb.targets[t].at(name), cb[c]);
          EXPECT_EQ(differ, 0u) << "target " << t << " " << name;
        }
    }
  }
}

litbake::Status bake(const std::string& in, const std::string& out, litbake::BakeReport& report,
                     litbake::BakeOptions opt = {}, const litbake::Scene& scene = {}) {
  std::string failed;
  return litbake::bake_file(in, out, scene, opt, report, failed);
}

// How many more meshes the output has: a mesh placed by k nodes of the
// default scene gets k - 1 copies (the placements counted here from the
// input's scene, walking its trees).
std::size_t extra_meshes(const tinygltf::Model& m) {
  std::map<int, std::size_t> placed;
  std::vector<int> stack = m.scenes[std::size_t(std::max(m.defaultScene, 0))].nodes;
  while (!stack.empty()) {
    const tinygltf::Node& n = m.nodes[std::size_t(stack.back())];
    stack.pop_back();
    if (n.mesh >= 0) ++placed[n.mesh];
    stack.insert(stack.end(), n.children.begin(), n.children.end());
  }
  std::size_t extra = 0;
  for (const auto& [mesh, k] : placed) extra += k - 1;
  return extra;
}

struct Asset {
  const char* file;
  std::size_t extra_meshes;  // extra_meshes() of the asset, from its JSON by hand
};

class AssetRoundTrip : public ::testing::TestWithParam<Asset> {};

TEST_P(AssetRoundTrip, KeepsEveryCountNameAndAttribute) {
  const std::string input = kModels + GetParam().file;
  if (!fs::exists(input)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << input;
  TestDir d("gltf-asset");
  const tinygltf::Model in = read_model(input);
  for (const char* name : {"out.glb", "out.gltf"}) {
    litbake::BakeReport report;
    const litbake::Status s = bake(input, d / name, report);
    ASSERT_TRUE(s.ok) << s.message;
    const tinygltf::Model out = read_model(d / name);
    SCOPED_TRACE(name);
    EXPECT_EQ(extra_meshes(in), GetParam().extra_meshes);
    expect_kept(in, out, GetParam().extra_meshes);
    EXPECT_NE(std::find(out.extensionsUsed.begin(), out.extensionsUsed.end(), "KHR_materials_unlit"),
              out.extensionsUsed.end());
  }
}

INSTANTIATE_TEST_SUITE_P(
    Assets, AssetRoundTrip,
    ::testing::Values(Asset{"BoxTextured-glTF-Binary/BoxTextured.glb", 0}, Asset{"BoxTextured-glTF/BoxTextured.gltf", 0},
                      Asset{"BoxTextured-glTF-Embedded/BoxTextured.gltf", 0},
                      // 14 meshes placed by 2 to 20 nodes (counted from its JSON with Python)
                      Asset{"2CylinderEngine-glTF-Binary/2CylinderEngine.glb", 38},
                      Asset{"simple_skin/simple_skin.gltf", 0},
                      Asset{"glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf", 0}));

// A GLB's one image: the PNG `bytes` in a buffer view, with its mimeType.
void expect_one_embedded_image(const tinygltf::Model& m, const std::string& bytes) {
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_TRUE(m.images[0].uri.empty());
  EXPECT_EQ(m.images[0].mimeType, "image/png");
  ASSERT_GE(m.images[0].bufferView, 0);
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(m.images[0].bufferView)];
  const std::vector<unsigned char>& bin = m.buffers[std::size_t(v.buffer)].data;
  ASSERT_LE(v.byteOffset + v.byteLength, bin.size());
  EXPECT_EQ(std::string(bin.begin() + std::ptrdiff_t(v.byteOffset), bin.begin() + std::ptrdiff_t(v.byteOffset + v.byteLength)),
            bytes);
}

// The .gltf output beside its copied image; the .glb output embeds it.
TEST(GltfAsset, ImagesCopiedBesideGltfAndEmbeddedInGlb) {
  const std::string input = kModels + "BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(input)) GTEST_SKIP() << "no " << input;
  TestDir d("gltf-asset");
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "box.gltf", report).ok);
  const tinygltf::Model g = read_model(d / "box.gltf");
  ASSERT_EQ(g.images.size(), 1u);
  EXPECT_EQ(g.images[0].uri, "box_CesiumLogoFlat.png");
  EXPECT_EQ(litbake::test::slurp(d / "box_CesiumLogoFlat.png"),
            litbake::test::slurp(kModels + "BoxTextured-glTF/CesiumLogoFlat.png"));
  const std::string png = litbake::test::slurp(kModels + "BoxTextured-glTF/CesiumLogoFlat.png");  // 2,433 bytes
  ASSERT_TRUE(bake(input, d / "box.glb", report).ok);
  expect_one_embedded_image(read_model(d / "box.glb"), png);
  // The same image in a data URI: kept as it is in a .gltf, embedded in a .glb.
  const std::string embedded = kModels + "BoxTextured-glTF-Embedded/BoxTextured.gltf";
  if (!fs::exists(embedded)) GTEST_SKIP() << "no " << embedded;
  ASSERT_TRUE(bake(embedded, d / "embedded.gltf", report).ok);
  const json eg = json::parse(litbake::test::slurp(d / "embedded.gltf"));  // tinygltf keeps no data URI
  ASSERT_EQ(eg["images"].size(), 1u);
  EXPECT_EQ(eg["images"][0]["uri"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
  ASSERT_TRUE(bake(embedded, d / "embedded.glb", report).ok);
  expect_one_embedded_image(read_model(d / "embedded.glb"), png);
}

// One textured triangle facing +z, base colour factor `factor` (linear),
// texture a data-URI PNG.
void textured_triangle(Builder& b, double factor) {
  const std::size_t pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::size_t nrm = b.positions({0, 0, 1, 0, 0, 1, 0, 0, 1});
  const std::size_t uv = b.data(std::vector<float>{0, 0, 1, 0, 0, 1}, kFloat, "VEC2", 2);
  b.j["meshes"] = json::array({{{"primitives", json::array({{{"attributes",
                                                              {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
                                                             {"material", 0}}})}}});
  b.j["materials"] = json::array({{{"name", "tex"},
                                   {"pbrMetallicRoughness",
                                    {{"baseColorFactor", {factor, factor, factor, 1.0}},
                                     {"baseColorTexture", {{"index", 0}}}}}}});
  b.j["textures"] = json::array({{{"source", 0}}});
  b.j["images"] = json::array({{{"uri", "data:image/png;base64," + base64(one_texel_png())}}});
}

// The builder's file, with its mesh in node 0 of scene 0 unless it has nodes.
std::string write_gltf(Builder& b, const TestDir& d, const std::string& name) {
  if (!b.j.contains("nodes")) {
    b.node(json{{"mesh", 0}});
    b.scene({0});
  }
  write_file(d / name, b.gltf_text());
  return d / name;
}

// The scene of the modulation tests: light 0 along +z with diffuse 0.5,
// the light model's ambient 0.2, no specular: a face facing +z is lit
// 0.2 a + 0.5 d (OpenGL 2.1 equation 2.1), a = d = the base colour.
litbake::Scene dim_scene() {
  litbake::Scene s;
  litbake::Light l;
  l.position = glm::vec4(0, 0, 1, 0);
  l.diffuse = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
  s.lights = {l};
  return s;
}

double srgb_to_linear_by_hand(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double linear_to_srgb_by_hand(double l) {
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

// The textured triangle of base colour 0.5 as d/tri.gltf, and float colours.
std::string textured_input(const TestDir& d, litbake::BakeOptions& opt) {
  Builder b;
  textured_triangle(b, 0.5);
  opt.write.colors = litbake::ColorType::float32;
  return write_gltf(b, d, "tri.gltf");
}

TEST(GltfAsset, KeptTextureModulatesTheLitColourOnce) {
  TestDir d("gltf-asset");
  litbake::BakeOptions opt;
  const std::string input = textured_input(d, opt);
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "out.gltf", report, opt, dim_scene()).ok);
  const tinygltf::Model out = read_model(d / "out.gltf");
  const tinygltf::Material& mat = out.materials[0];
  EXPECT_EQ(mat.pbrMetallicRoughness.baseColorFactor, (std::vector<double>{1, 1, 1, 1}));
  EXPECT_EQ(mat.pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_TRUE(mat.extensions.count("KHR_materials_unlit"));
  // d = display(0.5 linear); lit = 0.7 d; COLOR_0 = linear(lit): the viewer
  // shows display(COLOR_0 x 1 x linear(texel)).
  const double dcol = linear_to_srgb_by_hand(0.5), lit = 0.2 * dcol + 0.5 * dcol;
  const tinygltf::Primitive& p = out.meshes[0].primitives[0];
  for (std::size_t v = 0; v < 3; ++v) {
    float c[4];
    std::memcpy(c, element(out, p.attributes.at("COLOR_0"), v).data(), 16);
    EXPECT_NEAR(c[0], srgb_to_linear_by_hand(lit), 2e-6);
    EXPECT_NEAR(c[3], 1.0, 0.0);
  }
}

TEST(GltfAsset, TextureIgnoreAndBake) {
  TestDir d("gltf-asset");
  litbake::BakeOptions opt;
  const std::string input = textured_input(d, opt);
  litbake::BakeReport report;
  opt.write.texture = litbake::TextureMode::ignore;
  ASSERT_TRUE(bake(input, d / "ignore.glb", report, opt, dim_scene()).ok);
  EXPECT_EQ(read_model(d / "ignore.glb").materials[0].pbrMetallicRoughness.baseColorTexture.index, -1);
  opt.write.texture = litbake::TextureMode::bake;
  ASSERT_TRUE(bake(input, d / "bake.glb", report, opt, dim_scene()).ok);
  const tinygltf::Model out = read_model(d / "bake.glb");
  EXPECT_EQ(out.materials[0].pbrMetallicRoughness.baseColorTexture.index, -1);
  // GL_MODULATE on display values: lit x texel/255 (texel 255, 128, 64).
  const double dcol = linear_to_srgb_by_hand(0.5), lit = 0.7 * dcol;
  float c[4];
  std::memcpy(c, element(out, out.meshes[0].primitives[0].attributes.at("COLOR_0"), 0).data(), 16);
  EXPECT_NEAR(c[0], srgb_to_linear_by_hand(lit * 255 / 255.0), 2e-6);
  EXPECT_NEAR(c[1], srgb_to_linear_by_hand(lit * 128 / 255.0), 2e-6);
  EXPECT_NEAR(c[2], srgb_to_linear_by_hand(lit * 64 / 255.0), 2e-6);
  // A PLY output keeps no texture: the bake says so.
  opt.write.texture = litbake::TextureMode::keep;
  ASSERT_TRUE(bake(input, d / "out.ply", report, opt, dim_scene()).ok);
  std::string all;
  for (const litbake::Warning& w : report.warnings) all += w.message + "\n";
  EXPECT_NE(all.find("PLY output does not keep from the input: the node hierarchy"), std::string::npos) << all;
  EXPECT_NE(all.find("the diffuse textures of 'tex' are neither kept (PLY output has none)"), std::string::npos) << all;
}

// A mesh placed by two nodes, one light at a point: each placement lit
// where it stands, each node naming its own mesh.
TEST(GltfAsset, MeshPlacedTwiceIsWrittenPerNode) {
  TestDir d("gltf-asset");
  Builder b;
  textured_triangle(b, 1.0);
  b.j["nodes"] = json::array({{{"mesh", 0}, {"name", "left"}, {"translation", {-2, 0, 0}}},
                              {{"mesh", 0}, {"name", "right"}, {"translation", {2, 0, 0}}}});
  b.j["scenes"] = json::array({{{"nodes", {0, 1}}}});
  b.j["scene"] = 0;
  const std::string input = write_gltf(b, d, "two.gltf");
  litbake::Scene scene = dim_scene();
  scene.lights[0].position = glm::vec4(-2, 0, 1, 1);  // above the left copy
  litbake::BakeReport report;
  litbake::BakeOptions opt;
  opt.write.colors = litbake::ColorType::float32;
  ASSERT_TRUE(bake(input, d / "out.gltf", report, opt, scene).ok);
  const tinygltf::Model out = read_model(d / "out.gltf");
  ASSERT_EQ(out.meshes.size(), 2u);
  EXPECT_EQ(out.nodes[0].mesh, 0);
  EXPECT_EQ(out.nodes[1].mesh, 1);
  float left[4], right[4];
  std::memcpy(left, element(out, out.meshes[0].primitives[0].attributes.at("COLOR_0"), 0).data(), 16);
  std::memcpy(right, element(out, out.meshes[1].primitives[0].attributes.at("COLOR_0"), 0).data(), 16);
  // Vertex 0 of the left copy is at (-2, 0, 0), 1 below the light: n.l = 1;
  // of the right copy at (2, 0, 0): n.l = 1 / sqrt(17).
  EXPECT_NEAR(left[0], srgb_to_linear_by_hand(0.2 + 0.5), 2e-6);
  EXPECT_NEAR(right[0], srgb_to_linear_by_hand(0.2 + 0.5 / std::sqrt(17.0)), 2e-6);
  bool said = false;
  for (const litbake::Warning& w : report.warnings) said |= w.message.find("meshes[0] by 2") != std::string::npos;
  EXPECT_TRUE(said);
}

// glTF 2.0 spec, "Morph Targets": the mesh's default weights move the
// vertices; the bake lights the moved positions, the output keeps the
// base and the targets.
TEST(GltfAsset, MorphTargetsAtDefaultWeightsAreApplied) {
  TestDir d("gltf-asset");
  Builder b;
  const std::size_t pos = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::size_t dx = b.positions({0, 0, 0, 1, 0, 0, 0, 0, 0});
  b.j["meshes"] = json::array(
      {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"targets", json::array({{{"POSITION", dx}}})}}})},
        {"weights", {1.0}}}});
  const std::string input = write_gltf(b, d, "morph.gltf");
  litbake::Mesh m;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::load_mesh(input, m, w).ok);
  EXPECT_EQ(m.positions[3], 2.0f);  // x of vertex 1: 1 + 1 x 1
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "out.glb", report).ok);
  const tinygltf::Model out = read_model(d / "out.glb");
  ASSERT_EQ(out.meshes[0].primitives[0].targets.size(), 1u);
  EXPECT_EQ(out.meshes[0].weights, std::vector<double>{1.0});
}

// A primitive whose triangles first use its vertices in another order than
// its own (2, 3, 0, 1) and split none: the output keeps its vertex order,
// so its POSITION accessor serves as it is and the indices are the input's,
// and each vertex's COLOR_0 is that vertex's lit colour, worked out by hand:
// a quad in z = 0 (normals +z) under a positional light at (0.2, 0.1, 1),
// diffuse 1: 0.2 x 0.2 + 0.8 (n . VP) (OpenGL 2.1 equation 2.1, the default
// material and light model), written linear (srgb_to_linear) as floats.
TEST(GltfAsset, UnsplitVerticesKeepThePrimitivesOrderAndAccessors) {
  TestDir d("gltf-asset");
  Builder b;
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const std::size_t pos = b.positions(p);
  const std::vector<std::uint32_t> tri = {2, 3, 0, 2, 0, 1};
  const std::size_t idx = b.indices32(tri);
  b.j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}}});
  const std::string input = write_gltf(b, d, "quad.gltf");
  litbake::Scene scene;
  litbake::Light l = litbake::Light::light0();
  l.position = glm::vec4(0.2f, 0.1f, 1.0f, 1.0f);
  scene.lights = {l};
  litbake::BakeOptions opt;
  opt.write.colors = litbake::ColorType::float32;
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "out.glb", report, opt, scene).ok);
  const tinygltf::Model out = read_model(d / "out.glb");
  const tinygltf::Primitive& prim = out.meshes[0].primitives[0];
  EXPECT_EQ(prim.attributes.at("POSITION"), int(pos));
  EXPECT_EQ(corners(out, prim), tri);
  const int color = prim.attributes.at("COLOR_0");
  ASSERT_EQ(out.accessors[std::size_t(color)].count, 4u);
  for (std::size_t v = 0; v < 4; ++v) {
    const double dx = 0.2 - p[3 * v], dy = 0.1 - p[3 * v + 1], dz = 1.0;
    const double display = 0.04 + 0.8 * dz / std::sqrt(dx * dx + dy * dy + dz * dz);
    const std::vector<unsigned char> e = element(out, color, v);
    float rgba[4];
    std::memcpy(rgba, e.data(), sizeof rgba);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgba[c], srgb_to_linear_by_hand(display), 2e-6) << "vertex " << v;
    EXPECT_EQ(rgba[3], 1.0f);
  }
}

TEST(GltfAsset, MinVersionAbove20IsRefused) {
  TestDir d("gltf-asset");
  Builder b;
  textured_triangle(b, 1.0);
  b.j["asset"]["minVersion"] = "2.1";
  const std::string input = write_gltf(b, d, "future.gltf");
  litbake::Mesh m;
  litbake::Warnings w;
  const litbake::Status s = litbake::load_mesh(input, m, w);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "asset.minVersion 2.1: the file needs a glTF version litbake does not read (it reads 2.0)");
}

// Two-sided lighting without a viewer writes every face twice: the output's
// material is single-sided, so a viewer culls the copy facing away.
TEST(GltfAsset, FacesPerSideAreSingleSided) {
  TestDir d("gltf-asset");
  Builder b;
  textured_triangle(b, 1.0);
  const std::string input = write_gltf(b, d, "tri.gltf");
  litbake::Scene scene;
  scene.light_model.two_side = true;
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "out.glb", report, {}, scene).ok);
  const tinygltf::Model out = read_model(d / "out.glb");
  EXPECT_FALSE(out.materials[0].doubleSided);
  const tinygltf::Primitive& p = out.meshes[0].primitives[0];
  EXPECT_EQ(out.accessors[std::size_t(p.indices)].count, 6u);  // the triangle and its back copy
  const std::vector<std::uint32_t> c = corners(out, p);
  // The back copy winds the other way.
  EXPECT_EQ(std::set<std::uint32_t>(c.begin(), c.begin() + 3).size(), 3u);
  ASSERT_TRUE(bake(input, d / "one.glb", report).ok);
  EXPECT_TRUE(read_model(d / "one.glb").materials[0].doubleSided);  // one-sided lighting: OpenGL culls nothing
}

// A compressed input (tests/io/compressed/README.md) is written decoded: no
// compression extension left, every primitive's vertices and triangles as
// litbake's reader decoded them from the input (corner by corner: the
// output's accessors hold the decoded bytes), and every float accessor's
// min/max the bounds of the values it holds (gltfpack's EXPONENTIAL filter
// in morph-cc.glb decodes past the max the file declares).
TEST(GltfAsset, CompressedInputIsWrittenDecoded) {
  TestDir d("gltf-asset");
  for (const char* name : {"box-c.glb", "box-draco-sequential.glb", "box-draco-edgebreaker.glb", "morph-cc.glb"}) {
    SCOPED_TRACE(name);
    const std::string input = litbake::test::project_path(std::string("tests/io/compressed/") + name);
    litbake::BakeReport report;
    ASSERT_TRUE(bake(input, d / "out.glb", report).ok);
    const tinygltf::Model out = read_model(d / "out.glb");
    for (const std::string& e : out.extensionsUsed)
      EXPECT_TRUE(e != "KHR_draco_mesh_compression" && e != "EXT_meshopt_compression") << e;
    for (const tinygltf::BufferView& v : out.bufferViews) EXPECT_TRUE(v.extensions.empty());
    for (const tinygltf::Mesh& m : out.meshes)
      for (const tinygltf::Primitive& p : m.primitives) EXPECT_TRUE(p.extensions.empty());
    std::size_t outside = 0, bounded = 0;
    for (std::size_t ai = 0; ai < out.accessors.size(); ++ai) {
      const tinygltf::Accessor& a = out.accessors[ai];
      if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.maxValues.empty()) continue;
      ++bounded;
      for (std::size_t i = 0; i < a.count; ++i) {
        const std::vector<unsigned char> e = element(out, int(ai), i);
        for (std::size_t k = 0; k < a.maxValues.size(); ++k) {
          float v;
          std::memcpy(&v, e.data() + 4 * k, 4);
          outside += v > a.maxValues[k] || v < a.minValues[k];
        }
      }
    }
    if (std::string(name) != "box-c.glb") {  // box-c.glb: quantized, no float accessors
      EXPECT_GT(bounded, 0u);
    }
    EXPECT_EQ(outside, 0u);
    litbake::Mesh a, b;
    litbake::Warnings w;
    ASSERT_TRUE(litbake::load_gltf(input, a, w).ok);
    ASSERT_TRUE(litbake::load_gltf(d / "out.glb", b, w).ok);
    ASSERT_EQ(b.triangles.size(), a.triangles.size());
    ASSERT_EQ(b.texcoords.empty(), a.texcoords.empty());
    std::size_t differ = 0;
    for (std::size_t c = 0; c < a.triangles.size(); ++c) {
      const std::uint32_t va = a.triangles[c], vb = b.triangles[c];
      for (int k = 0; k < 3; ++k) differ += a.positions[3 * va + k] != b.positions[3 * vb + k];
      for (int k = 0; k < 2 && !a.texcoords.empty(); ++k) differ += a.texcoords[2 * va + k] != b.texcoords[2 * vb + k];
    }
    EXPECT_EQ(differ, 0u);
  }
}

// Which accessors and buffer views of a model something names, walked from
// the glTF 2.0 spec's references: primitives' attributes, indices and morph
// targets, skins' inverseBindMatrices and animation samplers' input and
// output; accessors' buffer views and their sparse ones, images' buffer views.
struct Named {
  std::vector<char> accessors, views;
};
Named named_in(const tinygltf::Model& m) {
  Named n{std::vector<char>(m.accessors.size(), 0), std::vector<char>(m.bufferViews.size(), 0)};
  const auto accessor = [&](int i) {
    if (i >= 0 && std::size_t(i) < n.accessors.size()) n.accessors[std::size_t(i)] = 1;
  };
  const auto view = [&](int i) {
    if (i >= 0 && std::size_t(i) < n.views.size()) n.views[std::size_t(i)] = 1;
  };
  for (const tinygltf::Mesh& mesh : m.meshes)
    for (const tinygltf::Primitive& p : mesh.primitives) {
      for (const auto& [name, a] : p.attributes) accessor(a);
      accessor(p.indices);
      for (const auto& target : p.targets)
        for (const auto& [name, a] : target) accessor(a);
    }
  for (const tinygltf::Skin& skin : m.skins) accessor(skin.inverseBindMatrices);
  for (const tinygltf::Animation& a : m.animations)
    for (const tinygltf::AnimationSampler& s : a.samplers) accessor(s.input), accessor(s.output);
  for (const tinygltf::Accessor& a : m.accessors) {
    view(a.bufferView);
    if (a.sparse.isSparse) view(a.sparse.indices.bufferView), view(a.sparse.values.bufferView);
  }
  for (const tinygltf::Image& image : m.images) view(image.bufferView);
  return n;
}

std::size_t unnamed(const std::vector<char>& named) { return std::size_t(std::count(named.begin(), named.end(), 0)); }

// The bytes the buffer views cover, counted with up to 3 bytes of padding
// before each (views 4-byte aligned): a bound on a buffer that holds only them.
std::size_t view_bytes(const tinygltf::Model& m) {
  std::size_t n = 0;
  for (const tinygltf::BufferView& v : m.bufferViews) n += v.byteLength + 3;
  return n;
}

struct Rebake {
  const char* file;  // under kModels, or the project's tests/io/compressed
  litbake::Shading shading;
};

class GltfRebake : public ::testing::TestWithParam<Rebake> {};

// A bake replaces the lit primitives' COLOR_0 and indices (and, where flat
// shading splits vertices, gathers their attributes into new accessors):
// the output names every accessor and buffer view it holds, and its one
// buffer holds only what they cover, so that baking the baked file again
// writes the same counts and the same buffer length.
TEST_P(GltfRebake, ABakeLeavesOutWhatItReplaced) {
  const std::string file = GetParam().file;
  const bool compressed = file.rfind("compressed/", 0) == 0;  // tinygltf here does not decode it
  const std::string input = compressed ? litbake::test::project_path("tests/io/" + file) : kModels + file;
  if (!fs::exists(input)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << input;
  TestDir d("gltf-rebake");
  litbake::BakeOptions opt;
  opt.shading = GetParam().shading;
  if (!compressed) {
    EXPECT_EQ(unnamed(named_in(read_model(input)).accessors), 0u) << "the input names all its own";
  }
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "once.glb", report, opt).ok);
  ASSERT_TRUE(bake(d / "once.glb", d / "twice.glb", report, opt).ok);
  const tinygltf::Model once = read_model(d / "once.glb"), twice = read_model(d / "twice.glb");
  for (const tinygltf::Model* m : {&once, &twice}) {
    SCOPED_TRACE(m == &once ? "baked once" : "baked twice");
    const Named n = named_in(*m);
    EXPECT_EQ(unnamed(n.accessors), 0u);
    EXPECT_EQ(unnamed(n.views), 0u);  // a decoded Draco bitstream's view too
    ASSERT_EQ(m->buffers.size(), 1u);
    EXPECT_LE(m->buffers[0].data.size(), view_bytes(*m));
  }
  EXPECT_EQ(twice.accessors.size(), once.accessors.size());
  EXPECT_EQ(twice.bufferViews.size(), once.bufferViews.size());
  EXPECT_EQ(twice.buffers[0].data.size(), once.buffers[0].data.size());
}

INSTANTIATE_TEST_SUITE_P(
    Assets, GltfRebake,
    ::testing::Values(Rebake{"BoxTextured-glTF-Binary/BoxTextured.glb", litbake::Shading::smooth},
                      Rebake{"BoxTextured-glTF/BoxTextured.gltf", litbake::Shading::flat},
                      Rebake{"2CylinderEngine-glTF-Binary/2CylinderEngine.glb", litbake::Shading::smooth},
                      Rebake{"2CylinderEngine-glTF-Binary/2CylinderEngine.glb", litbake::Shading::flat},
                      Rebake{"simple_skin/simple_skin.gltf", litbake::Shading::flat},
                      Rebake{"glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf", litbake::Shading::flat},
                      Rebake{"compressed/box-draco-sequential.glb", litbake::Shading::smooth},
                      Rebake{"compressed/box-meshopt-gt.glb", litbake::Shading::smooth}),
    [](const ::testing::TestParamInfo<Rebake>& info) {
      std::string name = fs::path(info.param.file).stem().string();
      name += info.param.shading == litbake::Shading::flat ? "_flat" : "_smooth";
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

// What the input itself leaves unnamed stays, and a document using an
// extension the writer does not know is written with nothing left out (its
// objects may name accessors where the writer does not look): a quad with
// COLOR_0, an accessor nothing names, and then the same with
// EXT_litbake_test_unknown in extensionsUsed.
TEST(GltfAsset, OnlyWhatTheBakeReplacedIsLeftOut) {
  for (const bool unknown : {false, true}) {
    SCOPED_TRACE(unknown ? "an unknown extension" : "known extensions only");
    TestDir d("gltf-asset");
    Builder b;
    const std::size_t pos = b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
    const std::size_t color = b.data(std::vector<float>(16, 0.5f), kFloat, "VEC4", 4);
    const std::size_t idx = b.indices32({0, 1, 2, 0, 2, 3});
    const std::size_t spare = b.data(std::vector<float>{7, 8, 9}, kFloat, "SCALAR", 1);
    b.j["accessors"][spare]["name"] = "spare";
    b.j["meshes"] = json::array(
        {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"COLOR_0", color}}}, {"indices", idx}}})}}});
    if (unknown) b.j["extensionsUsed"] = json::array({"EXT_litbake_test_unknown"});
    const std::string input = write_gltf(b, d, "quad.gltf");
    litbake::BakeReport report;
    ASSERT_TRUE(bake(input, d / "out.glb", report).ok);
    const tinygltf::Model out = read_model(d / "out.glb");
    // 4 accessors in; COLOR_0 and the indices written anew: 6 with the old
    // ones kept, 4 without them.
    ASSERT_EQ(out.accessors.size(), unknown ? 6u : 4u);
    EXPECT_EQ(out.bufferViews.size(), unknown ? 6u : 4u);
    std::size_t spares = 0;
    for (const tinygltf::Accessor& a : out.accessors) spares += a.name == "spare";
    EXPECT_EQ(spares, 1u);
    EXPECT_EQ(unnamed(named_in(out).accessors), unknown ? 3u : 1u);
    // The spare accessor's values, read through its view after the move.
    for (const tinygltf::Accessor& a : out.accessors)
      if (a.name == "spare")
        for (std::size_t i = 0; i < 3; ++i) {
          float v;
          const std::vector<unsigned char> e = element(out, int(&a - out.accessors.data()), i);
          std::memcpy(&v, e.data(), 4);
          EXPECT_EQ(v, float(7 + i));
        }
  }
}

}  // namespace

namespace {

// Element i of a float accessor as doubles.
std::vector<double> floats_at(const tinygltf::Model& m, int accessor, std::size_t i) {
  const std::vector<unsigned char> e = element(m, accessor, i);
  std::vector<double> out(e.size() / 4);
  for (std::size_t k = 0; k < out.size(); ++k) {
    float f;
    std::memcpy(&f, &e[4 * k], 4);
    out[k] = f;
  }
  return out;
}

}  // namespace

// A glTF refined (--max-error) keeps its asset: the nodes (names, the
// transform) and the mesh, whose primitive gets the refined triangles over
// its vertices and the midpoints, each attribute at a midpoint made from its
// edge's ends. Here every attribute is linear in the local position (or
// constant), so at every output vertex it is that function of the vertex's
// POSITION: TEXCOORD_0 (float), COLOR_1 (normalized unsigned bytes: the
// corners' bytes interpolated, rounded once), NORMAL and TANGENT constant
// (renormalized, w kept), and a morph target's displacement. No warning.
TEST(GltfAsset, ARefinedMeshKeepsItsAssetWithEveryAttributeAtTheMidpoints) {
  TestDir d("gltf-refined");
  Builder b;
  const std::vector<float> quad = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  std::vector<float> uv, dz, nrm, tan;
  std::vector<std::uint8_t> col;
  const auto u = [](double x, double y) { return 0.25 * x + 0.5; };
  const auto v = [](double x, double y) { return 0.5 - 0.125 * y + 0.0625 * x; };
  const auto g = [](double x, double y) { return 0.5 + 0.25 * x - 0.125 * y; };
  for (int i = 0; i < 4; ++i) {
    const double x = quad[std::size_t(3 * i)], y = quad[std::size_t(3 * i + 1)];
    uv.insert(uv.end(), {float(u(x, y)), float(v(x, y))});
    dz.insert(dz.end(), {0.0f, 0.0f, float(0.1 * x)});
    nrm.insert(nrm.end(), {0.0f, 0.0f, 1.0f});
    tan.insert(tan.end(), {1.0f, 0.0f, 0.0f, -1.0f});
    const std::uint8_t c = std::uint8_t(std::lround(255.0 * g(x, y)));
    col.insert(col.end(), {c, c, c, 255});
  }
  const std::size_t pos = b.positions(quad);
  b.j["accessors"][pos]["min"] = {-1, -1, 0};
  b.j["accessors"][pos]["max"] = {1, 1, 0};
  const std::size_t a_uv = b.data(uv, kFloat, "VEC2", 2), a_dz = b.positions(dz), a_n = b.positions(nrm);
  const std::size_t a_t = b.data(tan, kFloat, "VEC4", 4), a_c = b.data(col, kUnsignedByte, "VEC4", 4, true);
  const std::size_t idx = b.indices16({0, 1, 2, 0, 2, 3});
  b.j["meshes"] = json::array({{{"name", "quad"},
                                {"primitives", json::array({{{"attributes",
                                                              {{"POSITION", pos}, {"TEXCOORD_0", a_uv}, {"NORMAL", a_n},
                                                               {"TANGENT", a_t}, {"COLOR_1", a_c}}},
                                                             {"indices", idx},
                                                             {"targets", json::array({{{"POSITION", a_dz}}})}}})},
                                {"weights", {0.0}}}});
  b.node(json{{"name", "root"}, {"children", {1}}, {"translation", {0.5, 0, 0}}});
  b.node(json{{"name", "quad node"}, {"mesh", 0}, {"scale", {2, 2, 2}}});
  b.scene({0});
  const std::string input = write_gltf(b, d, "quad.gltf");

  litbake::Scene scene;
  ASSERT_TRUE(litbake::load_scene(litbake::test::project_path("scenes/shiny.json"), scene));
  litbake::BakeOptions opt;
  opt.max_error = 0.05;
  opt.max_vertices = 60;
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "out.glb", report, opt, scene).ok);
  ASSERT_TRUE(report.refine.has_value());
  ASSERT_GT(report.refine->vertices_added, 0u);
  for (const litbake::Warning& w : report.warnings)
    EXPECT_EQ(w.message.find("mesh of its own"), std::string::npos) << w.message;

  const tinygltf::Model out = read_model(d / "out.glb");
  ASSERT_EQ(out.nodes.size(), 2u);
  EXPECT_EQ(out.nodes[0].name, "root");
  EXPECT_EQ(out.nodes[1].name, "quad node");
  EXPECT_EQ(out.nodes[1].scale, (std::vector<double>{2, 2, 2}));
  ASSERT_EQ(out.meshes.size(), 1u);
  EXPECT_EQ(out.meshes[0].name, "quad");
  ASSERT_EQ(out.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& p = out.meshes[0].primitives[0];
  const int P = p.attributes.at("POSITION");
  const std::size_t n = out.accessors[std::size_t(P)].count;
  EXPECT_EQ(n, report.counts.output_vertices);
  EXPECT_GT(n, 4u);
  EXPECT_EQ(corners(out, p).size(), 3 * report.counts.output_faces);
  ASSERT_EQ(p.targets.size(), 1u);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double> q = floats_at(out, P, i);
    const double x = q[0], y = q[1];
    EXPECT_EQ(q[2], 0.0) << i;
    inside += std::fabs(x) < 1 && std::fabs(y) < 1;
    const std::vector<double> t = floats_at(out, p.attributes.at("TEXCOORD_0"), i);
    EXPECT_NEAR(t[0], u(x, y), 1e-6) << i;
    EXPECT_NEAR(t[1], v(x, y), 1e-6) << i;
    EXPECT_EQ(floats_at(out, p.attributes.at("NORMAL"), i), (std::vector<double>{0, 0, 1})) << i;
    EXPECT_EQ(floats_at(out, p.attributes.at("TANGENT"), i), (std::vector<double>{1, 0, 0, -1})) << i;
    // The corners' bytes interpolated over the input triangle (0 1 2) or
    // (0 2 3) that holds the vertex, rounded once.
    const std::vector<unsigned char> c = element(out, p.attributes.at("COLOR_1"), i);
    const double c0 = col[0], c1 = col[4], c2 = col[8], c3 = col[12];
    const double s = (x + 1) / 2, r = (y + 1) / 2;  // the quad's own coordinates
    const double bytes = s >= r ? c0 + s * (c1 - c0) + r * (c2 - c1) : c0 + r * (c3 - c0) + s * (c2 - c3);
    EXPECT_NEAR(c[0], bytes, 0.5 + 1e-9) << i;
    EXPECT_EQ(c[3], 255) << i;
    const std::vector<double> delta = floats_at(out, p.targets[0].at("POSITION"), i);
    EXPECT_NEAR(delta[2], 0.1 * x, 1e-6) << i;
  }
  EXPECT_GT(inside, 0u);  // vertices inside the quad: midpoints of midpoints, not only of its edges
  // POSITION's bounds are its elements' (the validator requires them).
  EXPECT_EQ(out.accessors[std::size_t(P)].minValues, (std::vector<double>{-1, -1, 0}));
  EXPECT_EQ(out.accessors[std::size_t(P)].maxValues, (std::vector<double>{1, 1, 0}));
}

// A glTF baked to OBJ names each placed node's triangles with an `o` line:
// its name, else "node N"; the triangles follow in the placements' order.
TEST(GltfAsset, AnObjOutputHasAnObjectPerPlacedNode) {
  TestDir d("gltf-objects");
  Builder b;
  const std::size_t tri = b.positions({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const std::size_t quad = b.positions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const std::size_t idx = b.indices16({0, 1, 2, 0, 2, 3});
  b.j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", tri}}}}})}},
                               {{"primitives", json::array({{{"attributes", {{"POSITION", quad}}}, {"indices", idx}}})}}});
  b.node(json{{"name", "left wing"}, {"mesh", 0}});
  b.node(json{{"mesh", 1}, {"translation", {2, 0, 0}}});
  b.scene({0, 1});
  const std::string input = write_gltf(b, d, "two.gltf");
  litbake::BakeReport report;
  ASSERT_TRUE(bake(input, d / "two.obj", report).ok);
  std::vector<std::string> objects;
  std::vector<std::size_t> faces;
  std::istringstream in(litbake::test::slurp(d / "two.obj"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("o ", 0) == 0) {
      objects.push_back(line);
      faces.push_back(0);
    }
    if (line.rfind("f ", 0) == 0) {
      ASSERT_FALSE(faces.empty()) << "a face before the first object";
      ++faces.back();
    }
  }
  EXPECT_EQ(objects, (std::vector<std::string>{"o left wing", "o node 1"}));
  EXPECT_EQ(faces, (std::vector<std::size_t>{1, 2}));
}

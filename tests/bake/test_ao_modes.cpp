// What ambient occlusion scales and where it is written: AoMode::ambient and
// AoMode::full against closed-form colours (kernel and bake), the AO factor
// as vertex alpha, the glTF `_AO` attribute against the PLY `ao` property,
// OBJ without either, and the warning when AO can have no visible effect.
#include "support/test_support.h"

#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/lighting.h>
#include <litbake/mesh.h>
#include <litbake/options.h>
#include <litbake/scene.h>

#include <tiny_gltf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

fs::path tmp_dir() {
  const fs::path d = fs::temp_directory_path() / ("litbake-ao-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// One vertex at the origin with normal +z under `scene`, shaded with AO `ao`.
glm::vec4 shade_one(const Scene& scene, float ao, AoMode mode, KernelVariant variant) {
  PreparedLighting lighting;
  EXPECT_TRUE(prepare_lighting(scene, lighting).ok);
  const float p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  VertexArrays in;
  in.positions = p;
  in.normals = n;
  in.count = 1;
  in.ambient_occlusion = &ao;
  ShadeOptions so;
  so.ao_mode = mode;
  so.variant = variant;
  float out[4];
  shade_vertices(lighting, scene.material, scene.back(), in, so, out);
  return {out[0], out[1], out[2], out[3]};
}

float tolerance(KernelVariant v) { return v == KernelVariant::fast_float ? 3e-3f : 1e-6f; }

constexpr KernelVariant kVariants[] = {KernelVariant::exact_float, KernelVariant::double_precision,
                                       KernelVariant::fast_float, KernelVariant::scalar_float};

}  // namespace

// OpenGL's default state with light 0 (directional along +z, white diffuse,
// black ambient), the default material (ambient 0.2, diffuse 0.8), the light
// model's ambient 0.2; normal +z, so n . L = 1:
//   c = a_cm a_cs + d_cm d_cl (n . L) = 0.2 * 0.2 + 0.8 = 0.84.
// AO 0.5, ambient mode: 0.5 * 0.04 + 0.8 = 0.82; full mode: 0.5 * 0.84 = 0.42.
// With emission 1 the colour is 1.84 before the clamp: full mode scales it
// first, 0.92, where scaling the clamped 1 would give 0.5.
// With separate specular (s_cm = s_cl = 1, shininess 0: the secondary is 1),
// the colour sum is clamp(clamp(0.42) + clamp(0.5)) = 0.92 in full mode.
TEST(AoModes, KernelClosedForm) {
  for (KernelVariant v : kVariants) {
    const float tol = tolerance(v);
    Scene s = default_scene();
    EXPECT_NEAR(shade_one(s, 1.0f, AoMode::ambient, v).r, 0.84f, tol);
    EXPECT_NEAR(shade_one(s, 1.0f, AoMode::full, v).r, 0.84f, tol);
    EXPECT_NEAR(shade_one(s, 0.5f, AoMode::ambient, v).g, 0.82f, tol);
    const glm::vec4 full = shade_one(s, 0.5f, AoMode::full, v);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(full[c], 0.42f, tol) << kernel_variant_name(v);
    EXPECT_EQ(full.a, 1.0f) << "alpha is never scaled";
    EXPECT_NEAR(shade_one(s, 0.25f, AoMode::full, v).b, 0.21f, tol);
    EXPECT_EQ(shade_one(s, 0.0f, AoMode::full, v).r, 0.0f);

    Scene bright = default_scene();
    bright.material.emission = glm::vec4(1, 1, 1, 1);
    EXPECT_NEAR(shade_one(bright, 0.5f, AoMode::full, v).r, 0.92f, tol) << kernel_variant_name(v);
    EXPECT_EQ(shade_one(bright, 0.5f, AoMode::ambient, v).r, 1.0f);

    Scene separate = default_scene();
    separate.light_model.color_control = ColorControl::separate_specular_color;
    separate.material.specular = glm::vec4(1, 1, 1, 1);
    EXPECT_NEAR(shade_one(separate, 0.5f, AoMode::full, v).r, 0.92f, tol) << kernel_variant_name(v);
    EXPECT_EQ(shade_one(separate, 0.5f, AoMode::ambient, v).r, 1.0f);
  }
}

namespace {

struct TorusBakes {
  BakeResult plain, ambient, full, alpha;
};

// The torus under the default scene: without AO, and with 16 AO rays in
// both modes and as alpha (float colours, so nothing is quantized).
TorusBakes bake_torus() {
  const Mesh m = make_torus(48, 24);
  const Scene s = default_scene();
  BakeOptions o;
  o.write.colors = ColorType::float32;
  o.rays.ao_distance = kInf;  // the whole torus occludes
  TorusBakes b;
  EXPECT_TRUE(bake_mesh(m, s, o, b.plain).ok);
  o.rays.ao_samples = 16;
  o.write_ao = true;
  EXPECT_TRUE(bake_mesh(m, s, o, b.ambient).ok);
  o.ao_mode = AoMode::full;
  EXPECT_TRUE(bake_mesh(m, s, o, b.full).ok);
  o.ao_mode = AoMode::ambient;
  o.ao_to_alpha = true;
  EXPECT_TRUE(bake_mesh(m, s, o, b.alpha).ok);
  return b;
}

}  // namespace

// Full mode is the colour without AO times the AO factor; ambient mode takes
// (1 - ao) of the ambient term a_cm a_cs = 0.04 away (light 0 has no ambient).
TEST(AoModes, BakeFullIsPointColourTimesAo) {
  const TorusBakes b = bake_torus();
  const std::size_t nv = b.plain.mesh.vertex_count();
  ASSERT_EQ(b.full.mesh.ao.size(), nv);
  ASSERT_EQ(b.ambient.mesh.ao, b.full.mesh.ao);  // the same rays
  const auto& ao = b.full.mesh.ao;
  EXPECT_LT(*std::min_element(ao.begin(), ao.end()), 0.7f) << "the inside of the torus is occluded";
  EXPECT_EQ(*std::max_element(ao.begin(), ao.end()), 1.0f);
  for (std::size_t v = 0; v < nv; ++v) {
    for (int c = 0; c < 3; ++c) {
      const float point = b.plain.mesh.colors[4 * v + c];
      ASSERT_NEAR(b.full.mesh.colors[4 * v + c], point * ao[v], 1e-6f) << "vertex " << v;
      ASSERT_NEAR(b.ambient.mesh.colors[4 * v + c], point - 0.04f * (1.0f - ao[v]), 1e-6f) << "vertex " << v;
    }
    ASSERT_EQ(b.full.mesh.colors[4 * v + 3], 1.0f);
  }
}

TEST(AoModes, AoToAlphaWritesTheFactorAsAlpha) {
  const TorusBakes b = bake_torus();
  const std::size_t nv = b.plain.mesh.vertex_count();
  ASSERT_EQ(b.alpha.mesh.ao.size(), nv);
  for (std::size_t v = 0; v < nv; ++v) {
    ASSERT_EQ(b.alpha.mesh.colors[4 * v + 3], b.alpha.mesh.ao[v]) << "vertex " << v;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(b.alpha.mesh.colors[4 * v + c], b.ambient.mesh.colors[4 * v + c]);
  }
  BakeOptions o;
  o.ao_to_alpha = true;  // and no AO rays
  BakeResult r;
  const Status s = bake_mesh(make_torus(8, 6), default_scene(), o, r);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("ao_to_alpha: needs ao > 0"), std::string::npos) << s.message;
}

// A plane inside a closed box sees no sky: AO exactly 0 (rays.h), so full
// mode is black, and ambient mode keeps the diffuse term d_cm d_cl (n . L) = 0.8.
TEST(AoModes, ClosedBoxFullModeIsBlack) {
  Mesh box;  // the cube [-1, 1]^3, closed, around the plane
  const auto add_quad = [&box](glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3, glm::vec3 n) {
    const auto first = std::uint32_t(box.vertex_count());
    for (const glm::vec3& p : {p0, p1, p2, p3}) {
      box.positions.insert(box.positions.end(), {p.x, p.y, p.z});
      box.normals.insert(box.normals.end(), {n.x, n.y, n.z});
    }
    for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) box.triangles.push_back(first + i);
  };
  add_quad({-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}, {0, 0, -1});
  add_quad({-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, {0, 0, 1});
  add_quad({-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, {0, -1, 0});
  add_quad({-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {0, 1, 0});
  add_quad({-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, 0, 0});
  add_quad({1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}, {1, 0, 0});
  const Mesh plane = make_plane(4, 0.5f);
  const auto base = std::uint32_t(box.vertex_count());
  box.positions.insert(box.positions.end(), plane.positions.begin(), plane.positions.end());
  box.normals.insert(box.normals.end(), plane.normals.begin(), plane.normals.end());
  for (std::uint32_t i : plane.triangles) box.triangles.push_back(base + i);
  BakeOptions o;
  o.write.colors = ColorType::float32;
  o.rays.ao_samples = 32;
  o.rays.ao_distance = kInf;
  o.write_ao = true;
  o.normals = NormalSource::file;
  for (AoMode mode : {AoMode::ambient, AoMode::full}) {
    o.ao_mode = mode;
    BakeResult r;
    ASSERT_TRUE(bake_mesh(box, default_scene(), o, r).ok);
    for (std::size_t v = base; v < r.mesh.vertex_count(); ++v) {
      ASSERT_EQ(r.mesh.ao[v], 0.0f) << "vertex " << v;
      EXPECT_NEAR(r.mesh.colors[4 * v], mode == AoMode::full ? 0.0f : 0.8f, 1e-6f) << "vertex " << v;
    }
  }
}

namespace {

bool warns_no_visible_effect(const BakeReport& r) {
  return std::any_of(r.warnings.begin(), r.warnings.end(), [](const Warning& w) {
    return w.message.find("ambient occlusion has no visible effect") != std::string::npos;
  });
}

// AO rays of unbounded length, so that the torus's inner side is occluded.
BakeReport bake_report(const Mesh& m, const Scene& s, int ao, AoMode mode = AoMode::ambient) {
  BakeOptions o;
  o.rays.ao_samples = ao;
  o.rays.ao_distance = kInf;
  o.ao_mode = mode;
  BakeResult r;
  EXPECT_TRUE(bake_mesh(m, s, o, r).ok);
  return r.report;
}

}  // namespace

// The ambient terms are a_cm (a_cs + sum a_cli) per channel (OpenGL 2.1
// equation 2.1): black when either factor is black on every channel, and
// then AO changes nothing.
TEST(AoModes, WarnsWhenEveryAmbientTermIsBlack) {
  const Mesh torus = make_torus(12, 8);
  Scene s = default_scene();
  EXPECT_FALSE(warns_no_visible_effect(bake_report(torus, s, 4)));
  EXPECT_FALSE(warns_no_visible_effect(bake_report(torus, s, 0)));  // no AO at all

  Scene dark = s;
  dark.light_model.ambient = glm::vec4(0, 0, 0, 1);
  EXPECT_TRUE(warns_no_visible_effect(bake_report(torus, dark, 4)));
  EXPECT_FALSE(warns_no_visible_effect(bake_report(torus, dark, 4, AoMode::full)));
  dark.lights[0].ambient = glm::vec4(0, 0.1f, 0, 1);  // a light's ambient counts
  EXPECT_FALSE(warns_no_visible_effect(bake_report(torus, dark, 4)));

  // Material ambient 0 (MTL Ka 0) on every material the mesh uses.
  Mesh mtl = torus;
  mtl.materials = {NamedMaterial{"ka0", Material{}, {}}, NamedMaterial{"unused", Material{}, {}}};
  mtl.materials[0].material.ambient = glm::vec4(0, 0, 0, 1);
  mtl.triangle_material.assign(mtl.triangle_count(), 0);
  EXPECT_TRUE(warns_no_visible_effect(bake_report(mtl, s, 4)));
  // One triangle on the inner side (its corners nearest the axis, so occluded)
  // with the scene's material (ambient 0.2).
  std::size_t inner = 0;
  float nearest = kInf;
  for (std::size_t t = 0; t < mtl.triangle_count(); ++t) {
    float r = 0.0f;
    for (int c = 0; c < 3; ++c) {
      const float* p = &mtl.positions[3 * std::size_t(mtl.triangles[3 * t + c])];
      r += std::hypot(p[0], p[1], p[2]);
    }
    if (r < nearest) nearest = r, inner = t;
  }
  mtl.triangle_material[inner] = -1;
  EXPECT_FALSE(warns_no_visible_effect(bake_report(mtl, s, 4)));
  // Colour material on the ambient takes the vertex (or current, white) colour instead.
  mtl.triangle_material[inner] = 0;
  Scene tracked = s;
  tracked.color_material = ColorMaterial::ambient_and_diffuse;
  EXPECT_FALSE(warns_no_visible_effect(bake_report(mtl, tracked, 4)));
}

namespace {

// The largest change AO makes to an R, G or B (float colours) between two
// bakes of `m`, with the options as given and with AO off.
float ao_change(const Mesh& m, const Scene& s, BakeOptions o, BakeReport& with_report) {
  o.write.colors = ColorType::float32;
  BakeResult with, without;
  EXPECT_TRUE(bake_mesh(m, s, o, with).ok);
  o.rays.ao_samples = 0;
  o.ao_to_alpha = false;
  EXPECT_TRUE(bake_mesh(m, s, o, without).ok);
  float change = 0.0f;
  for (std::size_t i = 0; i < with.mesh.colors.size(); ++i)
    if (i % 4 != 3) change = std::max(change, std::abs(with.mesh.colors[i] - without.mesh.colors[i]));
  with_report = with.report;
  return change;
}

std::string unseen_warning(const BakeReport& r) {
  for (const Warning& w : r.warnings)
    if (w.message.rfind("ambient occlusion has no visible effect", 0) == 0) return w.message;
  return "";
}

}  // namespace

// AO that changes no colour by a full 8-bit step is said to have no visible
// effect, with the largest change the two bakes (with and without AO) show.
TEST(AoModes, WarnsWhereAoChangesLessThanAStep) {
  const Mesh torus = make_torus(12, 8);
  BakeOptions o;
  o.rays.ao_samples = 4;
  o.rays.ao_distance = kInf;
  o.ao_mode = AoMode::ambient;
  // A dim ambient: the light model's 0.015 times the material's 0.2 is 0.003,
  // less than a step (1/255 = 0.0039) however occluded a vertex is.
  Scene dim = default_scene();
  dim.light_model.ambient = glm::vec4(0.015f, 0.015f, 0.015f, 1.0f);
  BakeReport report;
  const float change = ao_change(torus, dim, o, report);
  ASSERT_GT(change, 0.0f);
  ASSERT_LT(change * 255.0f, 1.0f);
  char amount[32];
  std::snprintf(amount, sizeof amount, "%.2f", double(change) * 255.0);
  EXPECT_EQ(unseen_warning(report),
            "ambient occlusion has no visible effect: it changes no colour by a full 8-bit step (at most " +
                std::string(amount) + " of one); it scales only the ambient terms, which are dim here (the light "
                "model's and the lights' ambient times the materials' ambient, MTL Ka); AO mode full "
                "(--ao-mode full) scales the whole colour");
  // AO rays of the default length (10% of the box's diagonal) never reach
  // the other side of this torus: nothing changes, in either mode.
  o.rays.ao_distance = 0.0f;
  EXPECT_EQ(ao_change(torus, default_scene(), o, report), 0.0f);
  EXPECT_EQ(unseen_warning(report).rfind("ambient occlusion has no visible effect: it changes no colour at all; it "
                                         "scales only the ambient terms, which are dim here",
                                         0),
            0u)
      << unseen_warning(report);
  o.ao_mode = AoMode::full;
  EXPECT_EQ(ao_change(torus, default_scene(), o, report), 0.0f);
  EXPECT_EQ(unseen_warning(report),
            "ambient occlusion has no visible effect: it changes no colour at all; every vertex whose colour is not "
            "black sees the sky almost unoccluded within the AO distance (--ao-distance)");
  // With the AO factor as alpha the AO is in the colours: no warning.
  o.ao_to_alpha = true;
  BakeResult alpha;
  ASSERT_TRUE(bake_mesh(torus, default_scene(), o, alpha).ok);
  EXPECT_EQ(unseen_warning(alpha.report), "");
}

// AoMode::automatic, the default: the whole colour under a light rig (its
// lights have no ambient for AO to scale), the ambient terms otherwise.
TEST(AoModes, AutomaticIsFullUnderALightRig) {
  BakeOptions o;
  EXPECT_EQ(o.ao_mode, AoMode::automatic);
  EXPECT_EQ(ao_mode_for(o, default_scene()), AoMode::ambient);
  Scene rigged = default_scene();
  rigged.rig = LightRig{};
  EXPECT_EQ(ao_mode_for(o, rigged), AoMode::full);
  o.lights = LightSource::automatic;
  EXPECT_EQ(ao_mode_for(o, default_scene()), AoMode::full);
  o.ao_mode = AoMode::ambient;
  EXPECT_EQ(ao_mode_for(o, default_scene()), AoMode::ambient);

  // The bakes: automatic gives what the mode it stands for gives, byte for byte.
  const Mesh torus = make_torus(12, 8);
  const auto colours = [&](LightSource lights, AoMode mode, const Scene& s) {
    BakeOptions b;
    b.lights = lights;
    b.ao_mode = mode;
    b.rays.ao_samples = 8;
    b.rays.ao_distance = kInf;
    b.write.colors = ColorType::float32;
    BakeResult r;
    EXPECT_TRUE(bake_mesh(torus, s, b, r).ok);
    return r.mesh.colors;
  };
  const Scene s = default_scene();
  EXPECT_EQ(colours(LightSource::automatic, AoMode::automatic, s), colours(LightSource::automatic, AoMode::full, s));
  EXPECT_NE(colours(LightSource::automatic, AoMode::automatic, s),
            colours(LightSource::automatic, AoMode::ambient, s));
  EXPECT_EQ(colours(LightSource::scene, AoMode::automatic, rigged), colours(LightSource::scene, AoMode::full, rigged));
  EXPECT_EQ(colours(LightSource::scene, AoMode::automatic, s), colours(LightSource::scene, AoMode::ambient, s));
  EXPECT_NE(colours(LightSource::scene, AoMode::automatic, s), colours(LightSource::scene, AoMode::full, s));
}

TEST(AoModes, SharedConferenceWarns) {
  LITBAKE_REQUIRE_SHARED(path, "mcguire/conference/conference.obj");
  Mesh m;
  Warnings w;
  ASSERT_TRUE(load_mesh(path, m, w).ok);
  BakeOptions o;
  o.rays.ao_samples = 1;
  o.rays.ao_distance = 1.0f;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(std::move(m), default_scene(), o, r).ok);
  EXPECT_TRUE(warns_no_visible_effect(r.report));
}

namespace {

template <class T>
std::vector<T> accessor_values(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors.at(std::size_t(index));
  const tinygltf::BufferView& v = m.bufferViews.at(std::size_t(a.bufferView));
  const auto& buf = m.buffers.at(std::size_t(v.buffer)).data;
  const std::size_t comps = a.type == TINYGLTF_TYPE_SCALAR ? 1 : 4;
  std::vector<T> out(a.count * comps);
  EXPECT_LE(v.byteOffset + a.byteOffset + out.size() * sizeof(T), buf.size());
  std::memcpy(out.data(), buf.data() + v.byteOffset + a.byteOffset, out.size() * sizeof(T));
  return out;
}

// The last value of each vertex line of an ASCII PLY whose last vertex property is `float ao`.
std::vector<float> ply_ascii_ao(const std::string& path, std::size_t nv) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line) && line != "end_header") {
  }
  std::vector<float> ao;
  for (std::size_t v = 0; v < nv && std::getline(f, line); ++v) {
    const std::string last = line.substr(line.rfind(' ') + 1);
    float x = 0;
    std::from_chars(last.data(), last.data() + last.size(), x);
    ao.push_back(x);
  }
  return ao;
}

}  // namespace

TEST(AoModes, GltfAoAttributeMatchesPlyProperty) {
  const TorusBakes b = bake_torus();
  const BakedMesh& m = b.alpha.mesh;
  const fs::path d = tmp_dir();
  WriteOptions wo;
  wo.colors = ColorType::float32;
  wo.ascii = true;
  ASSERT_TRUE(write_mesh((d / "t.ply").string(), m, wo).ok);
  for (const char* name : {"t.gltf", "t.glb"}) {
    ASSERT_TRUE(write_mesh((d / name).string(), m, wo).ok);
    tinygltf::Model model;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    const bool ok = std::string(name).ends_with(".glb")
                        ? loader.LoadBinaryFromFile(&model, &err, &warn, (d / name).string())
                        : loader.LoadASCIIFromFile(&model, &err, &warn, (d / name).string());
    ASSERT_TRUE(ok) << err;
    const tinygltf::Primitive& prim = model.meshes.at(0).primitives.at(0);
    ASSERT_EQ(prim.attributes.count("_AO"), 1u) << name;
    const tinygltf::Accessor& a = model.accessors.at(std::size_t(prim.attributes.at("_AO")));
    EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    EXPECT_EQ(a.type, TINYGLTF_TYPE_SCALAR);
    ASSERT_EQ(a.count, m.vertex_count());
    const std::vector<float> gltf_ao = accessor_values<float>(model, prim.attributes.at("_AO"));
    const std::vector<float> ply_ao = ply_ascii_ao((d / "t.ply").string(), m.vertex_count());
    EXPECT_EQ(gltf_ao, m.ao);
    EXPECT_EQ(ply_ao, m.ao);
    ASSERT_EQ(a.minValues.size(), 1u);
    ASSERT_EQ(a.maxValues.size(), 1u);
    EXPECT_EQ(a.minValues[0], double(*std::min_element(m.ao.begin(), m.ao.end())));
    EXPECT_EQ(a.maxValues[0], double(*std::max_element(m.ao.begin(), m.ao.end())));
    // --ao-to-alpha: COLOR_0's alpha (passed through, not converted) is the AO factor.
    const std::vector<float> rgba = accessor_values<float>(model, prim.attributes.at("COLOR_0"));
    for (std::size_t v = 0; v < m.vertex_count(); ++v) ASSERT_EQ(rgba[4 * v + 3], m.ao[v]) << name << " vertex " << v;
  }
  // Without an AO array there is no _AO attribute.
  ASSERT_TRUE(write_mesh((d / "plain.gltf").string(), b.plain.mesh, wo).ok);
  EXPECT_EQ(test::slurp((d / "plain.gltf").string()).find("_AO"), std::string::npos);
  fs::remove_all(d);
}

// OBJ has no place for alpha or AO: the file of an AO-as-alpha bake with an
// AO array is the file of the same colours without either.
TEST(AoModes, ObjCarriesNeitherAlphaNorAo) {
  const TorusBakes b = bake_torus();
  BakedMesh without = b.alpha.mesh;
  without.ao.clear();
  for (std::size_t v = 0; v < without.vertex_count(); ++v) without.colors[4 * v + 3] = 1.0f;
  const fs::path d = tmp_dir();
  ASSERT_TRUE(write_mesh((d / "with.obj").string(), b.alpha.mesh, {}).ok);
  ASSERT_TRUE(write_mesh((d / "without.obj").string(), without, {}).ok);
  EXPECT_EQ(test::slurp((d / "with.obj").string()), test::slurp((d / "without.obj").string()));
  fs::remove_all(d);
}

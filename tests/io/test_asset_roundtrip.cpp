// A bake keeps the input's asset: OBJ in, OBJ out keeps vt, vn, g, o, s,
// usemtl and the materials (an MTL beside the output, texture names made to
// name the same images from the output's folder); PLY in, PLY out keeps
// every vertex and face property it does not write itself, in its type, and
// the comments. Each test reads input and output independently (line
// counts, litbake's reader, a PLY text reader written here) and finds
// everything equal but the colours the bake adds.
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include "io/gltf_files.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace litbake;
namespace fs = std::filesystem;

namespace {

Mesh load_ok(const std::string& path, bool outside = false, Warnings* warnings = nullptr) {
  Mesh m;
  Warnings w;
  LoadLimits limits;
  limits.read_outside_folder = outside;
  const Status s = load_mesh(path, m, w, limits);
  EXPECT_TRUE(s.ok) << path << ": " << s.message;
  if (warnings) *warnings = w;
  return m;
}

// An output in another folder names its textures outside that folder: the
// side-file rule (docs/robustness.md) reads them only with
// read_outside_folder; without it each is named in a warning.
Mesh load_output(const std::string& path, std::size_t textures_outside) {
  Warnings w;
  const Mesh refused = load_ok(path, false, &w);
  std::size_t warned = 0, kept = 0;
  for (const Warning& x : w) warned += x.message.find("is outside the mesh file's folder") != std::string::npos;
  for (const NamedMaterial& m : refused.materials) kept += bool(m.diffuse_texture);
  EXPECT_EQ(warned, textures_outside);
  EXPECT_EQ(kept, 0u);
  return load_ok(path, true);
}

void bake_ok(const std::string& in, const std::string& out, const BakeOptions& opt = {}, const Scene& scene = default_scene()) {
  BakeReport report;
  std::string failed;
  const Status s = bake_file(in, out, scene, opt, report, failed);
  ASSERT_TRUE(s.ok) << failed << ": " << s.message;
}

// The lines of a text file (line ends "\r\n", "\r" or "\n"), leading blanks
// removed.
std::vector<std::string> lines_of(const std::string& path) {
  std::string text = test::slurp(path);
  std::vector<std::string> out;
  std::string line;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n' || text[i] == '\r') {
      if (i < text.size() && text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      const std::size_t b = line.find_first_not_of(" \t");
      out.push_back(b == std::string::npos ? std::string() : line.substr(b));
      line.clear();
    } else {
      line += text[i];
    }
  }
  return out;
}

// The statements of an OBJ with keyword `k`, as written.
std::vector<std::string> statements(const std::string& path, const std::string& k) {
  std::vector<std::string> out;
  for (const std::string& l : lines_of(path))
    if (l.size() >= k.size() && l.compare(0, k.size(), k) == 0 && (l.size() == k.size() || l[k.size()] == ' ' || l[k.size()] == '\t'))
      out.push_back(l);
  return out;
}

glm::vec3 corner_position(const Mesh& m, std::size_t corner) {
  const std::uint32_t v = m.triangles[corner];
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}

glm::vec2 corner_texcoord(const Mesh& m, std::size_t corner) {
  const std::uint32_t r = m.corner_texcoords[corner];
  if (r == kNoNormal) return {-1.0f, -1.0f};
  return {m.texcoords[2 * r], m.texcoords[2 * r + 1]};
}

std::string material_name(const Mesh& m, std::size_t t) {
  if (m.triangle_material.empty() || m.triangle_material[t] < 0) return "";
  return m.materials[std::size_t(m.triangle_material[t])].name;
}

// Input and output the same mesh, triangle by triangle: positions, texture
// coordinates and materials of every corner; the output has colours.
void expect_same_obj_mesh(const Mesh& in, const Mesh& out) {
  ASSERT_EQ(out.triangle_count(), in.triangle_count());
  ASSERT_EQ(out.corner_texcoords.size(), in.corner_texcoords.size());
  ASSERT_EQ(out.materials.size(), in.materials.size());
  for (std::size_t i = 0; i < in.materials.size(); ++i) EXPECT_EQ(out.materials[i].name, in.materials[i].name);
  std::size_t differ = 0;
  for (std::size_t c = 0; c < in.triangles.size(); ++c) {
    differ += corner_position(out, c) != corner_position(in, c);
    if (!in.corner_texcoords.empty()) differ += corner_texcoord(out, c) != corner_texcoord(in, c);
  }
  for (std::size_t t = 0; t < in.triangle_count(); ++t) differ += material_name(out, t) != material_name(in, t);
  EXPECT_EQ(differ, 0u);
  EXPECT_TRUE(out.has_colors());
}

// Every statement the OBJ writer keeps, counted and compared line by line.
void expect_same_statements(const std::string& in, const std::string& out) {
  for (const char* k : {"vt", "vn", "g", "o", "s", "usemtl"}) {
    SCOPED_TRACE(k);
    if (std::string(k) == "vt" || std::string(k) == "vn") {
      EXPECT_EQ(statements(out, k).size(), statements(in, k).size());
    } else {
      EXPECT_EQ(statements(out, k), statements(in, k));
    }
  }
  EXPECT_EQ(statements(out, "mtllib").size(), 1u);
  EXPECT_EQ(statements(out, "v").size(), load_ok(out).vertex_count());
}

}  // namespace

// Issue 21's example: regr01.obj's 688 vt, 111 groups and 38 usemtl, and
// its material library.
TEST(AssetRoundTrip, Regr01KeepsItsTextureCoordinatesGroupsAndMaterials) {
  LITBAKE_REQUIRE_SHARED(in, "assimp/OBJ/regr01.obj");
  test::TestDir d("asset-regr01");
  const std::string out = d / "out.obj";
  bake_ok(in, out);
  EXPECT_EQ(statements(out, "vt").size(), 688u);
  EXPECT_EQ(statements(out, "usemtl").size(), 38u);
  EXPECT_EQ(statements(out, "g").size(), 111u);
  expect_same_statements(in, out);
  EXPECT_EQ(statements(out, "mtllib"), (std::vector<std::string>{"mtllib out.mtl"}));
  ASSERT_TRUE(fs::exists(d / "out.mtl"));
  // The library's statements, all of them, in order (comments aside).
  const auto stripped = [](const std::string& path) {
    std::vector<std::string> l;
    for (const std::string& s : lines_of(path))
      if (!s.empty() && s[0] != '#') l.push_back(s);
    return l;
  };
  EXPECT_EQ(stripped(d / "out.mtl"), stripped(fs::path(in).replace_extension(".mtl").string()));
  expect_same_obj_mesh(load_ok(in), load_ok(out));
}

// McGuire's holodeck: vt, vn, smoothing groups, 17 usemtl and map_Kd
// textures; the output in another folder names the same images.
TEST(AssetRoundTrip, HolodeckKeepsItsNormalsAndTexturesFromAnotherFolder) {
  LITBAKE_REQUIRE_SHARED(in, "mcguire/holodeck/holodeck.obj");
  test::TestDir d("asset-holodeck");
  const std::string out = d / "baked.obj";
  bake_ok(in, out);
  expect_same_statements(in, out);
  const Mesh a = load_ok(in);
  std::size_t textured = 0;
  for (const NamedMaterial& m : a.materials) textured += bool(m.diffuse_texture);
  const Mesh b = load_output(out, textured);
  expect_same_obj_mesh(a, b);
  // The file's normal records, each corner's.
  ASSERT_EQ(b.corner_normals.size(), a.corner_normals.size());
  std::size_t differ = 0;
  for (std::size_t c = 0; c < a.corner_normals.size(); ++c) {
    const std::uint32_t na = a.corner_normals[c], nb = b.corner_normals[c];
    differ += (na == kNoNormal) != (nb == kNoNormal);
    if (na != kNoNormal && nb != kNoNormal)
      for (int k = 0; k < 3; ++k) differ += a.normals[3 * na + k] != b.normals[3 * nb + k];
  }
  EXPECT_EQ(differ, 0u);
  std::size_t textures = 0;
  for (std::size_t i = 0; i < a.materials.size(); ++i) {
    ASSERT_EQ(b.materials[i].diffuse_texture.has_value(), a.materials[i].diffuse_texture.has_value());
    if (!a.materials[i].diffuse_texture) continue;
    ++textures;
    EXPECT_EQ(fs::weakly_canonical(b.materials[i].diffuse_texture->image),
              fs::weakly_canonical(a.materials[i].diffuse_texture->image));
    EXPECT_TRUE(fs::exists(b.materials[i].diffuse_texture->image)) << b.materials[i].diffuse_texture->image;
  }
  EXPECT_GT(textures, 0u);
}

// Written on Windows: ".\SpiderTex.jpg" names SpiderTex.jpg beside the MTL,
// and the output's library names it as a relative path with '/'.
TEST(AssetRoundTrip, BackslashesInTextureNamesAreFolderSeparators) {
  // Debian's assimp-testmodels has the images (../shared/meshes's copy not).
  const std::string in = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels is absent";
  const Mesh a = load_ok(in);
  std::size_t found = 0;
  for (const NamedMaterial& m : a.materials)
    if (m.diffuse_texture && fs::path(m.diffuse_texture->image).filename() == "SpiderTex.jpg") {
      ++found;
      EXPECT_TRUE(fs::exists(m.diffuse_texture->image)) << m.diffuse_texture->image;
    }
  EXPECT_EQ(found, 1u);
  test::TestDir d("asset-spider");
  bake_ok(in, d / "spider.obj");
  expect_same_statements(in, d / "spider.obj");
  const Mesh b = load_ok(d / "spider.obj");
  for (const NamedMaterial& m : b.materials) {
    if (m.diffuse_texture) {
      EXPECT_TRUE(fs::exists(m.diffuse_texture->image)) << m.diffuse_texture->image;
    }
  }
  const std::string mtl = test::slurp(d / "spider.mtl");
  EXPECT_EQ(mtl.find('\\'), std::string::npos);
}

// An output named without a folder ("spider.obj", in the working folder)
// names the textures from that folder too.
TEST(AssetRoundTrip, TextureNamesFromAnOutputGivenWithoutAFolder) {
  const std::string in = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels is absent";
  test::TestDir d("asset-spider-here");
  const fs::path was = fs::current_path();
  fs::current_path(d.path);
  bake_ok(in, "spider.obj");
  fs::current_path(was);
  const std::vector<std::string> maps = statements(d / "spider.mtl", "map_Kd");
  ASSERT_EQ(maps.size(), 5u);
  for (const std::string& line : maps) {
    const std::string name = line.substr(std::string("map_Kd ").size());
    EXPECT_EQ(name.find('\\'), std::string::npos) << line;
    EXPECT_EQ(fs::weakly_canonical(d.path / name),
              fs::weakly_canonical(fs::path("/usr/share/assimp/models/OBJ") / fs::path(name).filename()))
        << line;
  }
}

// The MTL beside an OBJ output keeps `map_Kd` only with --texture keep:
// with bake the vertex colours hold the texel already (a viewer's multiply
// would apply it twice), with ignore the output shows no texture. Every
// other statement stays.
TEST(AssetRoundTrip, TheDiffuseTextureIsKeptOnlyWhenAskedTo) {
  const std::string in = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!fs::exists(in)) GTEST_SKIP() << "assimp-testmodels is absent";
  test::TestDir d("asset-texture-mode");
  const std::size_t input_maps = statements("/usr/share/assimp/models/OBJ/spider.mtl", "map_Kd").size();
  ASSERT_EQ(input_maps, 5u);
  std::vector<float> colors[3];
  const TextureMode modes[] = {TextureMode::keep, TextureMode::ignore, TextureMode::bake};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    BakeOptions opt;
    opt.write.texture = modes[i];
    const std::string out = d / ("spider" + std::to_string(i) + ".obj");
    bake_ok(in, out, opt);
    const std::string mtl = d / ("spider" + std::to_string(i) + ".mtl");
    EXPECT_EQ(statements(mtl, "map_Kd").size(), modes[i] == TextureMode::keep ? input_maps : 0u);
    EXPECT_EQ(statements(mtl, "newmtl").size(), statements("/usr/share/assimp/models/OBJ/spider.mtl", "newmtl").size());
    EXPECT_EQ(statements(mtl, "Kd").size(), statements("/usr/share/assimp/models/OBJ/spider.mtl", "Kd").size());
    const Mesh b = load_output(out, modes[i] == TextureMode::keep ? 5 : 0);
    std::size_t textured = 0;
    for (const NamedMaterial& m : b.materials) textured += bool(m.diffuse_texture);
    EXPECT_EQ(textured, modes[i] == TextureMode::keep ? 5u : 0u);
    colors[i] = b.colors;
  }
  EXPECT_EQ(colors[0], colors[1]);  // keep and ignore: the lit colour alone
  ASSERT_EQ(colors[2].size(), colors[0].size());
  EXPECT_NE(colors[2], colors[0]);  // bake: lit colour x texel
}

// Two-sided lighting without a viewer writes every face twice: the back
// copy right after its front, in its group and material, with no file
// normal (it faces the other way).
TEST(AssetRoundTrip, BothSidesOfAFaceStayInItsGroup) {
  test::TestDir d("asset-two-sided");
  std::ofstream(d / "m.mtl") << "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
  std::ofstream(d / "in.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 1\nvn 0 0 1\n"
                                 "g first\nusemtl red\nf 1/1/1 2/1/1 3/2/1\ng second\nusemtl blue\nf 2/2/1 4/2/1 3/1/1\n";
  Scene scene = default_scene();
  scene.light_model.two_side = true;
  bake_ok(d / "in.obj", d / "out.obj", BakeOptions{}, scene);
  std::vector<std::string> body;
  for (const std::string& l : lines_of(d / "out.obj"))
    if (!l.empty() && (l[0] == 'f' || l[0] == 'g' || l.rfind("usemtl", 0) == 0)) body.push_back(l);
  ASSERT_EQ(body.size(), 8u) << ::testing::PrintToString(body);
  EXPECT_EQ(body[0], "g first");
  EXPECT_EQ(body[1], "usemtl red");
  EXPECT_EQ(body[4], "g second");
  EXPECT_EQ(body[5], "usemtl blue");
  for (std::size_t i : {2u, 6u}) EXPECT_NE(body[i].find("/1"), std::string::npos) << body[i];  // front: vn 1
  for (std::size_t i : {3u, 7u}) EXPECT_EQ(std::count(body[i].begin(), body[i].end(), '/'), 3) << body[i];  // back: v/vt only
}

// A refined mesh (--max-error) is not the mesh the input's asset was read
// with. Where the asset cannot follow the refinement, the output is written
// as a mesh of its own, every refined triangle in it, and a warning says what
// of the input it does not keep: a skinned glTF (a midpoint has no skin
// weights that would move it with its edge) and a PLY with a face list
// property (per-corner texture coordinates of the whole face, as MeshLab
// writes them, which no piece of the face has).
TEST(AssetRoundTrip, ARefinedMeshIsWrittenAsAMeshOfItsOwnWithAWarning) {
  Scene scene;
  ASSERT_TRUE(load_scene(test::project_path("scenes/shiny.json"), scene));
  BakeOptions opt;
  opt.max_error = 0.05;
  test::TestDir d("asset-refined");
  struct Case {
    std::string input, output, words;
  };
  std::vector<Case> cases;
  const std::string skin = "/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf";
  if (fs::exists(skin)) cases.push_back({skin, d / "skin.glb", "glTF file holds beyond the mesh (the node hierarchy ("});
  {
    std::ofstream ply(d / "quad.ply");
    ply << "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
           "property list uchar float texcoord\nend_header\n"
           "-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0 0 1 1 0 1\n";
  }
  cases.push_back({d / "quad.ply", d / "quad-out.ply", "PLY file holds beyond the mesh (the face properties texcoord"});
  for (const Case& c : cases) {
    const Mesh input = load_ok(c.input, true);
    opt.max_vertices = input.vertex_count() + 300;  // room for 300 more
    BakeReport report;
    std::string failed;
    const Status s = bake_file(c.input, c.output, scene, opt, report, failed);
    ASSERT_TRUE(s.ok) << c.input << ": " << failed << ": " << s.message;
    ASSERT_TRUE(report.refine.has_value());
    ASSERT_GT(report.refine->vertices_added, 0u) << c.input;
    std::size_t warned = 0;
    std::vector<std::string> texts;
    for (const Warning& w : report.warnings) texts.push_back(w.message);
    for (const std::string& w : texts)
      warned += w.find("refinement added " + std::to_string(report.refine->vertices_added) +
                       " vertices, so the output is a mesh of its own: it does not keep what the input's " + c.words) !=
                std::string::npos;
    EXPECT_EQ(warned, 1u) << c.input << ": " << ::testing::PrintToString(texts);
    const Mesh out = load_ok(c.output);
    EXPECT_EQ(out.triangle_count(), report.counts.output_faces) << c.output;
    EXPECT_EQ(out.vertex_count(), report.counts.output_vertices) << c.output;
    EXPECT_GT(out.triangle_count(), input.triangle_count()) << c.output;
  }
}

namespace {

// A refined bake (--max-error) of `in` to `out` under scenes/shiny.json
// that adds vertices and keeps the asset: no "mesh of its own" warning.
void bake_refined_keeping_the_asset(const std::string& in, const std::string& out, const BakeOptions& opt,
                                    BakeReport& report) {
  Scene scene;
  ASSERT_TRUE(load_scene(test::project_path("scenes/shiny.json"), scene));
  std::string failed;
  ASSERT_TRUE(bake_file(in, out, scene, opt, report, failed).ok) << failed;
  ASSERT_TRUE(report.refine.has_value());
  ASSERT_GT(report.refine->vertices_added, 0u);
  for (const Warning& w : report.warnings) EXPECT_EQ(w.message.find("mesh of its own"), std::string::npos) << w.message;
}

// A plane of n x n cells on [-1, 1]^2 as an OBJ, grouped: the cells with
// x < 0 in "g left", "usemtl red", "s 1"; the others in "g right",
// "usemtl blue", "s off"; each material with a map_Kd (red.png, blue.png,
// one texel each). Texture coordinates per corner: u = (x + 1) / 2, plus 2
// on the right (a seam down x = 0: its vertices have a record per side),
// v = (y + 1) / 2; one vn.
void write_grouped_plane(const test::TestDir& d, int n) {
  {
    std::ofstream mtl(d / "plane.mtl");
    mtl << "newmtl red\nKd 1 0.2 0.2\nmap_Kd red.png\n\nnewmtl blue\nKd 0.2 0.2 1\nmap_Kd blue.png\n";
  }
  for (const char* name : {"red.png", "blue.png"}) std::ofstream(d / name, std::ios::binary) << test::gltf::one_texel_png();
  std::ofstream obj(d / "plane.obj");
  obj << "mtllib plane.mtl\n";
  const auto at = [&](int i) { return -1.0 + 2.0 * i / n; };
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) obj << "v " << at(j) << " " << at(i) << " 0\n";
  obj << "vn 0 0 1\n";
  std::size_t vt = 0;
  for (const bool right : {false, true}) {
    obj << (right ? "g right\nusemtl blue\ns off\n" : "g left\nusemtl red\ns 1\n");
    for (int i = 0; i < n; ++i)
      for (int j = right ? n / 2 : 0; j < (right ? n : n / 2); ++j) {
        const int corners[4][2] = {{i, j}, {i, j + 1}, {i + 1, j + 1}, {i + 1, j}};
        for (const int* c : corners)
          obj << "vt " << (at(c[1]) + 1.0) / 2.0 + (right ? 2.0 : 0.0) << " " << (at(c[0]) + 1.0) / 2.0 << "\n";
        obj << "f";
        for (int k = 0; k < 4; ++k) obj << " " << corners[k][0] * (n + 1) + corners[k][1] + 1 << "/" << vt + std::size_t(k) + 1 << "/1";
        obj << "\n";
        vt += 4;
      }
  }
}

// The mtllib, g, usemtl and s statements of an OBJ's lines, in order.
std::vector<std::string> grouping(const std::vector<std::string>& lines) {
  std::vector<std::string> out;
  for (const std::string& l : lines)
    if (l.rfind("g ", 0) == 0 || l.rfind("usemtl ", 0) == 0 || l.rfind("s ", 0) == 0 || l.rfind("mtllib ", 0) == 0)
      out.push_back(l);
  return out;
}

}  // namespace

// An OBJ refined (--max-error) keeps its asset: the refinement's pieces of
// a triangle are in its place, so its g, usemtl and s lines are written
// before the first piece of the triangle they came before, the material
// library beside the output keeps the textures, and each corner's vt is the
// input's texture coordinates interpolated at its position (checked here
// against the plane's u, v, seam included, from the output's own lines). No
// warning: nothing of the input is left out. The same bake to GLB has a
// primitive per material with its texture, and texture coordinates.
TEST(AssetRoundTrip, ARefinedObjKeepsItsGroupsMaterialsAndTextures) {
  test::TestDir d("asset-refined-obj");
  write_grouped_plane(d, 4);
  BakeOptions opt;
  opt.max_error = 0.05;
  opt.max_vertices = 25 + 200;
  BakeReport report;
  ASSERT_NO_FATAL_FAILURE(bake_refined_keeping_the_asset(d / "plane.obj", d / "out.obj", opt, report));

  const std::vector<std::string> in_lines = lines_of(d / "plane.obj"), out_lines = lines_of(d / "out.obj");
  std::vector<std::string> want = grouping(in_lines);
  want[0] = "mtllib out.mtl";
  EXPECT_EQ(grouping(out_lines), want);
  const std::string mtl = test::slurp(d / "out.mtl");
  for (const char* part : {"newmtl red", "newmtl blue", "map_Kd red.png", "map_Kd blue.png"})
    EXPECT_NE(mtl.find(part), std::string::npos) << part << " in\n" << mtl;

  // The output's own records: v, vt, and each face's corners under the
  // group and material in force.
  std::vector<glm::dvec2> v, vt;
  std::string group, material;
  std::size_t faces = 0, seam_left = 0, seam_right = 0;
  for (const std::string& l : out_lines) {
    std::istringstream in(l);
    std::string word;
    in >> word;
    if (word == "v") {
      double x, y;
      in >> x >> y;
      v.push_back({x, y});
    } else if (word == "vt") {
      double a, b;
      in >> a >> b;
      vt.push_back({a, b});
    } else if (word == "g") {
      in >> group;
    } else if (word == "usemtl") {
      in >> material;
    } else if (word == "f") {
      ++faces;
      std::string corner;
      glm::dvec2 centroid(0.0);
      std::vector<std::pair<std::size_t, std::size_t>> refs;
      while (in >> corner) {
        const std::size_t a = std::stoul(corner), b = std::stoul(corner.substr(corner.find('/') + 1));
        ASSERT_LE(a, v.size());
        ASSERT_LE(b, vt.size()) << l;
        refs.push_back({a - 1, b - 1});
        centroid += v[a - 1] / 3.0;
      }
      ASSERT_EQ(refs.size(), 3u) << l;
      const bool right = centroid.x > 0.0;
      EXPECT_EQ(group, right ? "right" : "left") << l;
      EXPECT_EQ(material, right ? "blue" : "red") << l;
      for (const auto& [p, t] : refs) {
        EXPECT_NEAR(vt[t].x, (v[p].x + 1.0) / 2.0 + (right ? 2.0 : 0.0), 1e-6) << l;
        EXPECT_NEAR(vt[t].y, (v[p].y + 1.0) / 2.0, 1e-6) << l;
        if (v[p].x == 0.0) ++(right ? seam_right : seam_left);
      }
    }
  }
  EXPECT_EQ(faces, report.counts.output_faces);
  EXPECT_GT(faces, 32u);
  EXPECT_GT(seam_left, 0u);
  EXPECT_GT(seam_right, 0u);

  Scene scene;
  ASSERT_TRUE(load_scene(test::project_path("scenes/shiny.json"), scene));
  std::string failed;
  ASSERT_TRUE(bake_file(d / "plane.obj", d / "out.glb", scene, opt, report, failed).ok) << failed;
  for (const Warning& w : report.warnings) EXPECT_EQ(w.message.find("diffuse textures of"), std::string::npos) << w.message;
  const Mesh glb = load_ok(d / "out.glb");
  ASSERT_EQ(glb.materials.size(), 2u);
  ASSERT_EQ(glb.texcoords.size(), 2 * glb.vertex_count());
  EXPECT_EQ(glb.triangle_count(), faces);
  for (std::size_t t = 0; t < glb.triangle_count(); ++t) {
    const NamedMaterial& m = glb.materials[std::size_t(glb.triangle_material[t])];
    EXPECT_TRUE(m.diffuse_texture.has_value()) << m.name;
    double cx = 0.0;
    for (int c = 0; c < 3; ++c) cx += corner_position(glb, 3 * t + std::size_t(c)).x / 3.0;
    EXPECT_EQ(m.name, cx > 0.0 ? "blue" : "red") << t;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t p = glb.triangles[3 * t + std::size_t(c)];
      EXPECT_NEAR(glb.texcoords[2 * p], (glb.positions[3 * p] + 1.0) / 2.0 + (cx > 0.0 ? 2.0 : 0.0), 1e-6) << t;
      // glTF's v runs down from the top row; the reader gives OpenGL's.
      EXPECT_NEAR(glb.texcoords[2 * p + 1], (glb.positions[3 * p + 1] + 1.0) / 2.0, 1e-6) << t;
    }
  }
}

// A mesh of its own with materials (a glTF input) written as OBJ gets a
// library of its own: per material its OpenGL terms and its diffuse texture,
// an embedded image copied beside the output, a usemtl before the faces.
// Read back by litbake's OBJ reader (tinyobjloader's MTL parser), the
// materials, the texture (its bytes, wrap and transform) and every corner's
// texture coordinates are the input's. A texture whose sampler MTL cannot
// express (mirrored repeat) is left out, with a warning.
TEST(AssetRoundTrip, AnObjOfAMeshWithMaterialsHasALibraryOfItsOwn) {
  const std::string glb = "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb";
  const std::string gltf = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(glb) || !fs::exists(gltf)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << glb;
  test::TestDir d("asset-own-library");
  const Mesh in = load_ok(glb);
  ASSERT_EQ(in.materials.size(), 1u);
  ASSERT_TRUE(in.materials[0].diffuse_texture && in.materials[0].diffuse_texture->embedded);
  BakeReport report;
  std::string failed;
  ASSERT_TRUE(bake_file(glb, d / "box.obj", default_scene(), BakeOptions{}, report, failed).ok) << failed;
  for (const Warning& w : report.warnings) EXPECT_EQ(w.message.find("diffuse textures of"), std::string::npos) << w.message;
  EXPECT_EQ(statements(d / "box.obj", "usemtl"), std::vector<std::string>{"usemtl Texture"});
  EXPECT_EQ(test::slurp(d / "box-texture-0.png"),
            std::string(in.materials[0].diffuse_texture->embedded->begin(), in.materials[0].diffuse_texture->embedded->end()));
  const Mesh out = load_ok(d / "box.obj");
  ASSERT_EQ(out.materials.size(), 1u);
  EXPECT_EQ(out.materials[0].name, "Texture");
  for (auto term : {&Material::ambient, &Material::diffuse, &Material::specular, &Material::emission})
    EXPECT_EQ(out.materials[0].material.*term, in.materials[0].material.*term);
  EXPECT_EQ(out.materials[0].material.shininess, in.materials[0].material.shininess);
  ASSERT_TRUE(out.materials[0].diffuse_texture.has_value());
  EXPECT_EQ(fs::canonical(out.materials[0].diffuse_texture->image), fs::canonical(d / "box-texture-0.png"));
  EXPECT_EQ(out.materials[0].diffuse_texture->wrap_s, in.materials[0].diffuse_texture->wrap_s);
  EXPECT_EQ(out.materials[0].diffuse_texture->wrap_t, in.materials[0].diffuse_texture->wrap_t);
  ASSERT_EQ(out.triangle_count(), in.triangle_count());
  for (std::size_t c = 0; c < 3 * in.triangle_count(); ++c) {
    EXPECT_EQ(corner_position(out, c), corner_position(in, c)) << c;
    const std::uint32_t v = in.triangles[c];
    EXPECT_EQ(corner_texcoord(out, c), glm::vec2(in.texcoords[2 * v], in.texcoords[2 * v + 1])) << c;
  }

  // The .gltf's sampler: wrapS MIRRORED_REPEAT, wrapT CLAMP_TO_EDGE.
  ASSERT_TRUE(bake_file(gltf, d / "mirrored.obj", default_scene(), BakeOptions{}, report, failed).ok) << failed;
  std::size_t warned = 0;
  for (const Warning& w : report.warnings)
    warned += w.message == "the diffuse textures of 'Texture' are neither kept (OBJ output has no mirrored or per-axis "
                           "wrap (MTL's -clamp only)) nor baked (--texture bake multiplies them into the vertex colours)";
  EXPECT_EQ(warned, 1u);
  EXPECT_EQ(test::slurp(d / "mirrored.mtl").find("map_Kd"), std::string::npos);
}

// A texture's clamp and transform (MTL -clamp, -o, -s) survive a library of
// its own: a plane with a material whose texture is an image file, written
// from memory, read back.
TEST(AssetRoundTrip, ALibraryOfItsOwnKeepsTheTexturesClampAndTransform) {
  test::TestDir d("asset-own-transform");
  std::ofstream(d / "t.png", std::ios::binary) << test::gltf::one_texel_png();
  Mesh m = make_plane(1);
  for (std::size_t v = 0; v < m.vertex_count(); ++v) m.texcoords.insert(m.texcoords.end(), {float(v) / 4.0f, 0.5f});
  NamedMaterial mat;
  mat.name = "with a transform";
  mat.material.diffuse = glm::vec4(0.25f, 0.5f, 0.75f, 0.5f);
  mat.material.shininess = 12.5f;
  mat.diffuse_texture = MaterialTexture{};
  mat.diffuse_texture->image = d / "t.png";
  mat.diffuse_texture->wrap_s = mat.diffuse_texture->wrap_t = TextureWrap::clamp_to_edge;
  mat.diffuse_texture->offset = glm::vec2(0.25f, -0.5f);
  mat.diffuse_texture->scale = glm::vec2(2.0f, 3.0f);
  m.materials = {mat};
  m.triangle_material = {0, -1};
  BakeResult r;
  ASSERT_TRUE(bake_mesh(m, default_scene(), BakeOptions{}, r).ok);
  ASSERT_TRUE(write_mesh(d / "plane.obj", r.mesh, WriteOptions{}).ok);
  // usemtl names are one word: the blanks become '_'.
  EXPECT_EQ(statements(d / "plane.obj", "usemtl"),
            (std::vector<std::string>{"usemtl with_a_transform", "usemtl litbake_none"}));
  const Mesh out = load_ok(d / "plane.obj");
  ASSERT_EQ(out.materials.size(), 2u);
  EXPECT_EQ(out.materials[0].name, "with_a_transform");
  EXPECT_EQ(out.materials[0].material.diffuse, mat.material.diffuse);
  EXPECT_EQ(out.materials[0].material.shininess, 12.5f);
  EXPECT_EQ(out.materials[1].name, "litbake_none");
  EXPECT_EQ(out.materials[1].material.diffuse, Material{}.diffuse);
  EXPECT_FALSE(out.materials[1].diffuse_texture.has_value());
  EXPECT_EQ(out.triangle_material, (std::vector<std::int32_t>{0, 1}));
  ASSERT_TRUE(out.materials[0].diffuse_texture.has_value());
  const MaterialTexture& t = *out.materials[0].diffuse_texture;
  EXPECT_EQ(fs::canonical(t.image), fs::canonical(d / "t.png"));
  EXPECT_EQ(t.wrap_s, TextureWrap::clamp_to_edge);
  EXPECT_EQ(t.wrap_t, TextureWrap::clamp_to_edge);
  EXPECT_EQ(t.offset, glm::vec2(0.25f, -0.5f));
  EXPECT_EQ(t.scale, glm::vec2(2.0f, 3.0f));
}

namespace {

// `m` with one vertex and one triangle more: a copy of vertex 0 moved by
// (0, 0, 0.5), and a triangle over the first two corners of triangle 0 and
// it; every per-vertex and per-corner array grown to match (the new vertex
// and corners take vertex 0's and triangle 0's records).
void add_a_triangle(Mesh& m) {
  const std::size_t nv = m.vertex_count();
  const auto grow = [&](auto& v, std::size_t per) {
    if (v.size() == per * nv) v.insert(v.end(), v.begin(), v.begin() + std::ptrdiff_t(per));
  };
  const bool vertex_normals = m.corner_normals.empty(), vertex_texcoords = m.corner_texcoords.empty();
  m.positions.insert(m.positions.end(), {m.positions[0], m.positions[1], m.positions[2] + 0.5f});
  grow(m.colors, 4);
  if (vertex_normals) grow(m.normals, 3);
  if (vertex_texcoords) grow(m.texcoords, 2);
  m.triangles.insert(m.triangles.end(), {m.triangles[0], m.triangles[1], std::uint32_t(nv)});
  for (std::vector<std::uint32_t>* corners : {&m.corner_normals, &m.corner_texcoords})
    if (!corners->empty()) corners->insert(corners->end(), corners->begin(), corners->begin() + 3);
  if (!m.triangle_source.empty()) m.triangle_source.push_back(m.triangle_source[0]);
  if (!m.triangle_material.empty()) m.triangle_material.push_back(m.triangle_material[0]);
}

}  // namespace

// An asset describes the mesh its reader made: a mesh edited since its load
// (one vertex and one triangle more, through the library) is written as a
// mesh of its own, with every triangle (the new one too), and a warning
// says so, in PLY, OBJ and glTF; an OBJ's materials are written in a library
// of its own.
TEST(AssetRoundTrip, AnEditedMeshIsWrittenAsAMeshOfItsOwnWithAWarning) {
  test::TestDir d("asset-edited");
  std::ofstream(d / "in.ply") << "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
                                 "property float x\nproperty float y\nproperty float z\nproperty float quality\n"
                                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                 "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n";
  std::ofstream(d / "m.mtl") << "newmtl x\nKd 1 0 0\n";
  std::ofstream(d / "in.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                 "g a\nusemtl x\nf 1/1 2/2 3/3\n";
  struct Case {
    std::string input, output, format;
  };
  std::vector<Case> cases = {{d / "in.ply", d / "out.ply", "PLY"}, {d / "in.obj", d / "out.obj", "OBJ"}};
  const std::string box = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  if (fs::exists(box)) cases.push_back({box, d / "box.glb", "glTF"});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.input);
    Mesh m = load_ok(c.input);
    ASSERT_TRUE(m.asset);
    const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
    const float z = m.positions[2] + 0.5f;  // the new vertex's
    add_a_triangle(m);
    BakeReport report;
    std::string failed;
    const Status s = bake_file(std::move(m), c.output, default_scene(), BakeOptions{}, report, failed);
    ASSERT_TRUE(s.ok) << failed << ": " << s.message;
    std::vector<std::string> texts;
    for (const Warning& w : report.warnings) texts.push_back(w.message);
    const std::string want = "the mesh has " + std::to_string(nv + 1) + " vertices and " + std::to_string(nt + 1) +
                             " triangles, not the " + std::to_string(nv) + " vertices and " + std::to_string(nt) +
                             (nt == 1 ? " triangle" : " triangles") +
                             " it was read with, so the output is a mesh of its own: it does not keep what the input's " +
                             c.format + " file holds beyond the mesh";
    std::size_t warned = 0;
    for (const std::string& t : texts) warned += t.rfind(want, 0) == 0;
    EXPECT_EQ(warned, 1u) << ::testing::PrintToString(texts);
    const Mesh out = load_ok(c.output);
    EXPECT_EQ(out.triangle_count(), nt + 1);
    EXPECT_FLOAT_EQ(out.positions[3 * out.triangles[3 * nt + 2] + 2], z) << "the new triangle's new vertex";
    if (c.format == "OBJ") {
      // Its groups are gone; its materials are in a library of its own
      // (the new triangle has triangle 0's), read back as they were.
      EXPECT_TRUE(statements(c.output, "g").empty());
      EXPECT_EQ(statements(c.output, "usemtl"), std::vector<std::string>{"usemtl x"});
      EXPECT_EQ(statements(c.output, "mtllib"), std::vector<std::string>{"mtllib out.mtl"});
      ASSERT_EQ(out.materials.size(), 1u);
      EXPECT_EQ(out.materials[0].name, "x");
      EXPECT_EQ(out.materials[0].material.diffuse, glm::vec4(1, 0, 0, 1));
      const Mesh input = load_ok(c.input);
      ASSERT_EQ(input.materials.size(), 1u);
      const Material& read = input.materials[0].material;
      for (auto term : {&Material::ambient, &Material::diffuse, &Material::specular, &Material::emission})
        EXPECT_EQ(out.materials[0].material.*term, read.*term);
      EXPECT_EQ(out.materials[0].material.shininess, read.shininess);
      EXPECT_EQ(out.triangle_material, std::vector<std::int32_t>(nt + 1, 0));
    }
  }
}

// The glTF writer keeps the asset only for a mesh it describes: a baked
// mesh whose triangle 0 is moved onto vertices of another primitive (same
// counts, so no warning at the bake) is written as a mesh of its own, every
// triangle in it.
TEST(AssetRoundTrip, TheGltfWriterWritesAMeshItsAssetDoesNotDescribeAsAMeshOfItsOwn) {
  const std::string engine = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  if (!fs::exists(engine)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << engine;
  test::TestDir d("asset-gltf-other");
  BakeResult r;
  ASSERT_TRUE(bake_mesh(load_ok(engine), default_scene(), BakeOptions{}, r).ok);
  const std::size_t last = r.mesh.triangle_count() - 1;
  for (int k = 0; k < 3; ++k) r.mesh.triangles[std::size_t(k)] = r.mesh.triangles[3 * last + std::size_t(k)];
  const Status s = write_mesh(d / "out.glb", r.mesh, WriteOptions{});
  ASSERT_TRUE(s.ok) << s.message;
  const Mesh out = load_ok(d / "out.glb");
  EXPECT_EQ(out.triangle_count(), r.mesh.triangle_count());
  EXPECT_EQ(out.vertex_count(), r.mesh.vertex_count());
  const std::string json = test::slurp(d / "out.glb");
  EXPECT_NE(json.find("\"name\":\"baked\""), std::string::npos) << "the plain writer's one mesh";
}

// An output of another format names what it does not keep of the input's
// asset, in one warning: a PLY's other properties and comments, an OBJ's g,
// o, s and usemtl lines and its library (glTF keeps the objects as nodes, and
// the materials' names and textures); texture coordinates where the writer
// writes none (OFF, STL, .om), as OBJ, PLY and glTF write them.
TEST(AssetRoundTrip, AnotherFormatSaysWhatItDoesNotKeep) {
  test::TestDir d("asset-other-format");
  std::ofstream(d / "in.ply") << "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
                                 "property float x\nproperty float y\nproperty float z\nproperty float quality\n"
                                 "property float s\nproperty float t\nelement face 1\n"
                                 "property list uchar int vertex_indices\nproperty uchar flags\nend_header\n"
                                 "0 0 0 1 0 0\n1 0 0 2 1 0\n0 1 0 3 0 1\n3 0 1 2 7\n";
  std::ofstream(d / "m.mtl") << "newmtl x\nKd 1 0 0\n";
  std::ofstream(d / "in.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                 "g a\no b\ns 1\nusemtl x\nf 1/1 2/2 3/3\n";
  const auto warnings = [&](const std::string& in, const std::string& out) {
    BakeReport report;
    std::string failed;
    const Status s = bake_file(d / in, d / out, default_scene(), BakeOptions{}, report, failed);
    EXPECT_TRUE(s.ok) << failed << ": " << s.message;
    std::vector<std::string> texts;
    for (const Warning& w : report.warnings) texts.push_back(w.message);
    return texts;
  };
  const std::string ply = "the vertex properties quality", faces = ", the face properties flags and 1 comment";
  const std::string obj = "2 g and o lines (groups, objects), 1 s line (a smoothing group), 1 usemtl line (a material "
                          "use)";
  const struct {
    const char *in, *out, *format;
    std::string lost;  // "": no warning
  } cases[] = {
      {"in.ply", "a.obj", "OBJ", ply + faces},
      {"in.ply", "a.glb", "GLB", ply + faces},
      {"in.ply", "a.om", ".om", ply + " s t" + faces},
      {"in.ply", "b.ply", "PLY", ""},
      {"in.obj", "c.ply", "PLY", obj + " and the material library m.mtl"},
      // A node per object (o b): the group within it is not kept.
      {"in.obj", "c.glb", "GLB",
       "1 g line (a group within an object), 1 s line (a smoothing group) and the material library m.mtl beyond "
       "each material's name and diffuse texture"},
      {"in.obj", "c.om", ".om", obj + ", the material library m.mtl and 3 vt records (texture coordinates)"},
      {"in.obj", "d.obj", "OBJ", ""},
  };
  for (const auto& c : cases) {
    const std::vector<std::string> want =
        c.lost.empty() ? std::vector<std::string>{}
                       : std::vector<std::string>{std::string(c.format) + " output does not keep from the input: " + c.lost};
    EXPECT_EQ(warnings(c.in, c.out), want) << c.in << " -> " << c.out;
  }
}

// The library beside the output never replaces one the bake reads.
TEST(AssetRoundTrip, TheLibraryBesideTheOutputNeverReplacesAnInput) {
  test::TestDir d("asset-mtl-input");
  std::ofstream(d / "out.mtl") << "newmtl red\nKd 1 0 0\n";
  std::ofstream(d / "in.obj") << "mtllib out.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
  BakeReport report;
  std::string failed;
  // bake_file refuses before the write (written_files lists the library)...
  Status s = bake_file(d / "in.obj", d / "out.obj", default_scene(), BakeOptions{}, report, failed);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "refusing to overwrite a file that the input " + (d / "in.obj") + " reads (use --force)");
  EXPECT_EQ(failed, d / "out.mtl");
  // ...and so does the writer itself, even with --force, for any caller.
  BakeOptions force;
  force.force = true;
  s = bake_file(d / "in.obj", d / "out.obj", default_scene(), force, report, failed);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "the material library written beside the output, " + (d / "out.mtl") +
                           ", would replace a file the bake reads (choose another output name)");
  EXPECT_EQ(test::slurp(d / "out.mtl"), "newmtl red\nKd 1 0 0\n");
  EXPECT_FALSE(fs::exists(d / "out.obj"));
}

// ---- PLY --------------------------------------------------------------------

namespace {

// A PLY's header and records read as text (an ascii PLY), independently of
// litbake's reader: the comments, each element's properties ("type name" or
// "list count item name") and each record's values.
struct PlyText {
  std::vector<std::string> comments;
  std::map<std::string, std::vector<std::string>> properties;
  std::map<std::string, std::vector<std::vector<std::string>>> records;
};

PlyText read_ply_text(const std::string& path) {
  std::istringstream in(test::slurp(path));
  PlyText p;
  std::string line, element;
  std::vector<std::pair<std::string, std::size_t>> elements;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "comment" || key == "obj_info") p.comments.push_back(line);
    if (key == "element") {
      std::size_t n = 0;
      ls >> element >> n;
      elements.emplace_back(element, n);
    }
    if (key == "property") p.properties[element].push_back(line.substr(9));
  }
  for (const auto& [name, n] : elements)
    for (std::size_t i = 0; i < n && std::getline(in, line); ++i) {
      std::istringstream ls(line);
      std::vector<std::string> values;
      for (std::string v; ls >> v;) values.push_back(v);
      p.records[name].push_back(values);
    }
  return p;
}

// The values of record `r` after the first `skip` (the writer's own).
std::vector<std::string> tail(const std::vector<std::string>& r, std::size_t skip) {
  return std::vector<std::string>(r.begin() + std::ptrdiff_t(skip), r.end());
}

const char* kPlyIn =
    "ply\nformat ascii 1.0\ncomment written by hand for litbake's tests\nobj_info scanner 7\n"
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\n"
    "property int flags\nproperty double weight\nproperty uchar quality\nproperty list uchar short ids\n"
    "element face 2\nproperty uchar intensity\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
    "end_header\n"
    "0 0 0 0 0 -3 0.125 200 0\n"
    "1 0 0 1 0 5 0.25 201 2 -7 8\n"
    "1 1 0 1 1 70000 1e-300 202 1 32767\n"
    "0 1 0 0 1 -2147483648 -2.5 203 0\n"
    "7 4 0 1 2 3 8 0 0 1 0 1 1 0 1\n"
    "9 3 0 2 3 6 0.5 0.5 0.5 0.5 0.5 0.5\n";

}  // namespace

// A PLY refined (--max-error) keeps its asset: the comments, every face
// property (each piece of a face has its face's record) and every vertex
// property, a new vertex's float and double values the mean of its edge's
// ends (so values linear in the position stay that function, checked here
// at every output vertex), its integers and lists an end's. Read back as
// text, independently of litbake's reader. No warning.
TEST(AssetRoundTrip, ARefinedPlyKeepsItsPropertiesAndComments) {
  test::TestDir d("asset-refined-ply");
  // quality = 2x + 3y, weight = x - y; label and ids per vertex; part per face.
  std::ofstream(d / "in.ply")
      << "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 4\nproperty float x\nproperty float y\n"
         "property float z\nproperty float quality\nproperty int label\nproperty double weight\n"
         "property list uchar short ids\nelement face 2\nproperty list uchar int vertex_indices\nproperty int part\n"
         "end_header\n-1 -1 0 -5 1 0 1 10\n1 -1 0 -1 2 2 2 20 21\n1 1 0 5 3 0 0\n-1 1 0 1 4 -2 1 40\n"
         "3 0 1 2 7\n3 0 2 3 8\n";
  BakeOptions opt;
  opt.max_error = 0.05;
  opt.max_vertices = 40;
  opt.write.ascii = true;
  BakeReport report;
  ASSERT_NO_FATAL_FAILURE(bake_refined_keeping_the_asset(d / "in.ply", d / "out.ply", opt, report));

  const PlyText in = read_ply_text(d / "in.ply"), out = read_ply_text(d / "out.ply");
  EXPECT_EQ(out.comments, (std::vector<std::string>{"comment made by litbake 1.0.0", "comment made by hand"}));
  EXPECT_EQ(out.properties.at("vertex"),
            (std::vector<std::string>{"float x", "float y", "float z", "uchar red", "uchar green", "uchar blue",
                                      "uchar alpha", "float quality", "int label", "double weight",
                                      "list uchar short ids"}));
  EXPECT_EQ(out.properties.at("face"), (std::vector<std::string>{"list uchar uint vertex_indices", "int part"}));
  const auto& vin = in.records.at("vertex");
  const auto& vout = out.records.at("vertex");
  ASSERT_EQ(vout.size(), report.counts.output_vertices);
  EXPECT_GT(vout.size(), 4u);
  // The input triangles (0 1 2), (0 2 3) that hold point (x, y); a vertex's
  // label and ids are those of one of their corners.
  const int tris[2][3] = {{0, 1, 2}, {0, 2, 3}};
  const auto holds = [&](int t, double x, double y) {
    const auto p = [&](int c) { return glm::dvec2(std::stod(vin[std::size_t(tris[t][c])][0]), std::stod(vin[std::size_t(tris[t][c])][1])); };
    const auto cross = [](glm::dvec2 a, glm::dvec2 b, glm::dvec2 q) { return (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x); };
    const glm::dvec2 q(x, y);
    return cross(p(0), p(1), q) >= -1e-9 && cross(p(1), p(2), q) >= -1e-9 && cross(p(2), p(0), q) >= -1e-9;
  };
  for (const std::vector<std::string>& r : vout) {
    ASSERT_GE(r.size(), 11u);
    const double x = std::stod(r[0]), y = std::stod(r[1]);
    EXPECT_NEAR(std::stod(r[7]), 2 * x + 3 * y, 1e-5) << x << " " << y;
    EXPECT_NEAR(std::stod(r[9]), x - y, 1e-12) << x << " " << y;
    bool from_a_corner = false;
    for (int t = 0; t < 2; ++t)
      if (holds(t, x, y))
        for (int c : tris[t])
          from_a_corner |= std::vector<std::string>(r.begin() + 8, r.begin() + 9) ==
                               std::vector<std::string>{vin[std::size_t(c)][4]} &&
                           tail(r, 10) == tail(vin[std::size_t(c)], 6);
    EXPECT_TRUE(from_a_corner) << x << " " << y << ": label " << r[8];
  }
  const auto& fout = out.records.at("face");
  ASSERT_EQ(fout.size(), report.counts.output_faces);
  for (const std::vector<std::string>& f : fout) {
    ASSERT_EQ(f.size(), 5u);
    double cx = 0.0, cy = 0.0;
    for (int c = 1; c <= 3; ++c) {
      cx += std::stod(vout.at(std::stoul(f[std::size_t(c)]))[0]) / 3.0;
      cy += std::stod(vout.at(std::stoul(f[std::size_t(c)]))[1]) / 3.0;
    }
    EXPECT_EQ(f[4], holds(0, cx, cy) ? "7" : "8") << cx << " " << cy;
  }
}

// Every vertex and face property and every comment of the input, in its
// type, after the writer's own (x y z and the colours): per output vertex
// from its input vertex, per output triangle from its face (a quad's two
// triangles both get the quad's).
TEST(AssetRoundTrip, PlyKeepsEveryPropertyAndComment) {
  test::TestDir d("asset-ply");
  std::ofstream(d / "in.ply") << kPlyIn;
  BakeOptions ascii;
  ascii.write.ascii = true;
  bake_ok(d / "in.ply", d / "out.ply", ascii);
  const PlyText in = read_ply_text(d / "in.ply"), out = read_ply_text(d / "out.ply");
  ASSERT_EQ(out.comments.size(), 3u);
  EXPECT_EQ(out.comments[1], in.comments[0]);
  EXPECT_EQ(out.comments[2], in.comments[1]);
  const std::vector<std::string> own = {"float x", "float y", "float z", "uchar red", "uchar green", "uchar blue", "uchar alpha"};
  std::vector<std::string> want = own;
  want.insert(want.end(), in.properties.at("vertex").begin() + 3, in.properties.at("vertex").end());
  EXPECT_EQ(out.properties.at("vertex"), want);
  EXPECT_EQ(out.properties.at("face"),
            (std::vector<std::string>{"list uchar uint vertex_indices", "uchar intensity", "list uchar float texcoord"}));
  ASSERT_EQ(out.records.at("vertex").size(), 4u);
  for (std::size_t v = 0; v < 4; ++v) {
    const auto& r = out.records.at("vertex")[v];
    const auto& i = in.records.at("vertex")[v];
    EXPECT_EQ(std::vector<std::string>(r.begin(), r.begin() + 3), std::vector<std::string>(i.begin(), i.begin() + 3));
    EXPECT_EQ(tail(r, 7), tail(i, 3)) << "vertex " << v;
  }
  const auto& faces = out.records.at("face");
  ASSERT_EQ(faces.size(), 3u);
  const std::vector<std::string> quad_rest = {"7", "8", "0", "0", "1", "0", "1", "1", "0", "1"};
  EXPECT_EQ(tail(faces[0], 4), quad_rest);
  EXPECT_EQ(tail(faces[1], 4), quad_rest);
  EXPECT_EQ(tail(faces[2], 4), (std::vector<std::string>{"9", "6", "0.5", "0.5", "0.5", "0.5", "0.5", "0.5"}));
  // The texture coordinates are read as such too.
  const Mesh m = load_ok(d / "in.ply");
  EXPECT_EQ(m.texcoords, (std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1}));
}

// Binary out and back: the same values as the ascii input, the colours
// aside.
TEST(AssetRoundTrip, PlyPropertiesSurviveBinary) {
  test::TestDir d("asset-ply-binary");
  std::ofstream(d / "in.ply") << kPlyIn;
  BakeOptions ascii;
  ascii.write.ascii = true;
  bake_ok(d / "in.ply", d / "direct.ply", ascii);
  bake_ok(d / "in.ply", d / "le.ply");
  bake_ok(d / "le.ply", d / "back.ply", ascii);
  const PlyText direct = read_ply_text(d / "direct.ply"), back = read_ply_text(d / "back.ply");
  EXPECT_EQ(back.comments, direct.comments);
  EXPECT_EQ(back.properties, direct.properties);
  ASSERT_EQ(back.records.at("vertex").size(), direct.records.at("vertex").size());
  for (std::size_t v = 0; v < direct.records.at("vertex").size(); ++v)
    EXPECT_EQ(tail(back.records.at("vertex")[v], 7), tail(direct.records.at("vertex")[v], 7));
  EXPECT_EQ(back.records.at("face"), direct.records.at("face"));
}

namespace {

template <class T>
void put_be(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

}  // namespace

// A big-endian input's properties in the host's order, then in the output.
TEST(AssetRoundTrip, BigEndianPropertiesAreSwapped) {
  test::TestDir d("asset-ply-be");
  std::string ply =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property short label\nproperty double w\nelement face 1\nproperty uchar intensity\n"
      "property list uchar int vertex_indices\nend_header\n";
  const float xyz[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (int v = 0; v < 3; ++v) {
    for (float c : xyz[v]) put_be(ply, c);
    put_be(ply, std::int16_t(-300 + v));
    put_be(ply, 0.1 * (v + 1));
  }
  ply += char(42);
  ply += char(3);
  for (std::int32_t i : {0, 1, 2}) put_be(ply, i);
  std::ofstream(d / "in.ply", std::ios::binary) << ply;
  BakeOptions ascii;
  ascii.write.ascii = true;
  bake_ok(d / "in.ply", d / "out.ply", ascii);
  const PlyText out = read_ply_text(d / "out.ply");
  ASSERT_EQ(out.records.at("vertex").size(), 3u);
  EXPECT_EQ(tail(out.records.at("vertex")[0], 7), (std::vector<std::string>{"-300", "0.1"}));
  EXPECT_EQ(tail(out.records.at("vertex")[1], 7), (std::vector<std::string>{"-299", "0.2"}));
  EXPECT_EQ(tail(out.records.at("vertex")[2], 7), (std::vector<std::string>{"-298", "0.30000000000000004"}));
  EXPECT_EQ(out.records.at("face")[0], (std::vector<std::string>{"3", "0", "1", "2", "42"}));
}

// The input's normals are the writer's own property: not written back
// (they need not be the normals the bake lit with), and with
// --write-normals replaced by the bake's.
TEST(AssetRoundTrip, PlyNormalsAreTheBakesOrNone) {
  test::TestDir d("asset-ply-normals");
  std::ofstream(d / "in.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                 "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                                 "property int label\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                 "0 0 0 0 0.6 0.8 7\n1 0 0 0 0.6 0.8 8\n0 1 0 0 0.6 0.8 9\n3 0 1 2\n";
  BakeOptions opt;
  opt.write.ascii = true;
  opt.normals = NormalSource::computed;
  bake_ok(d / "in.ply", d / "plain.ply", opt);
  const PlyText plain = read_ply_text(d / "plain.ply");
  EXPECT_EQ(plain.properties.at("vertex"), (std::vector<std::string>{"float x", "float y", "float z", "uchar red",
                                                                     "uchar green", "uchar blue", "uchar alpha",
                                                                     "int label"}));
  EXPECT_EQ(tail(plain.records.at("vertex")[0], 7), (std::vector<std::string>{"7"}));
  opt.write.normals = true;
  bake_ok(d / "in.ply", d / "baked.ply", opt);
  const PlyText baked = read_ply_text(d / "baked.ply");
  EXPECT_EQ(baked.properties.at("vertex"), (std::vector<std::string>{"float x", "float y", "float z", "float nx",
                                                                     "float ny", "float nz", "uchar red", "uchar green",
                                                                     "uchar blue", "uchar alpha", "int label"}));
  const auto& r = baked.records.at("vertex")[0];
  EXPECT_EQ(std::vector<std::string>(r.begin() + 3, r.begin() + 6), (std::vector<std::string>{"0", "0", "1"}));
  EXPECT_EQ(tail(r, 10), (std::vector<std::string>{"7"}));
}

// The side-file rule (src/base/side_file.h; docs/robustness.md, "Side
// files") as every reader applies it: a glTF file's buffers and an OBJ's MTL
// libraries are read only by relative paths, from the mesh file's folder and
// below, as written and after every symbolic link is followed, unless
// LoadLimits::read_outside_folder, which allows relative paths and links
// that lead outside but never absolute paths, URL schemes or a '/' encoded
// as %2F. And what a load read (Mesh::read_files) and would read
// (files_read), the lists no output may overwrite.
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/mesh.h>

#include <glm/glm.hpp>

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using litbake::LoadLimits;
using litbake::Mesh;
using litbake::Status;
using litbake::Warnings;

namespace {

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string floats(std::initializer_list<float> v) {
  std::string s;
  for (float x : v) s.append(reinterpret_cast<const char*>(&x), 4);
  return s;
}

// The triangle (0,0,0) (1,0,0) (0,1,0): 36 bytes.
const std::string kTriangle = floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
// A triangle 5 apart, so a load that used it is told apart.
const std::string kOtherTriangle = floats({5, 5, 5, 6, 5, 5, 5, 6, 5});

std::string real(const std::string& p) { return fs::canonical(p).string(); }

// dir/mesh/ holds the meshes; dir/outside.* lies outside their folder.
class SideFiles : public ::testing::Test {
 protected:
  litbake::test::TestDir dir{"side-files"};
  std::string mesh = dir / "mesh";

  void SetUp() override {
    fs::create_directories(mesh + "/sub");
    write_file(dir / "outside.bin", kOtherTriangle);
    write_file(mesh + "/inside.bin", kTriangle);
    write_file(mesh + "/sub/inside.bin", kTriangle);
    fs::create_symlink("../outside.bin", mesh + "/link-out.bin");
    fs::create_symlink("../inside.bin", mesh + "/sub/link-in.bin");
    fs::create_directory_symlink("..", mesh + "/dir-out");
    write_file(dir / "outside.mtl", "newmtl a\nKd 0 0 1\n");
    write_file(mesh + "/in.mtl", "newmtl a\nKd 1 0 0\n");
    fs::create_symlink("../outside.mtl", mesh + "/link-out.mtl");
  }

  // mesh/x.gltf: one triangle whose buffer is `uri`.
  std::string gltf(const std::string& uri) {
    const nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
        {"buffers", {{{"byteLength", 36}, {"uri", uri}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}},
           {"max", {6, 6, 5}}}}}};
    write_file(mesh + "/x.gltf", j.dump());
    return mesh + "/x.gltf";
  }

  // mesh/x.obj: one triangle of material a from `mtllib`.
  std::string obj(const std::string& mtllib) {
    write_file(mesh + "/x.obj", "mtllib " + mtllib + "\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    return mesh + "/x.obj";
  }

  static Status load(const std::string& path, Mesh& m, Warnings& w, bool outside = false) {
    LoadLimits limits;
    limits.read_outside_folder = outside;
    return litbake::load_mesh(path, m, w, limits);
  }
  static std::string error_of(const std::string& path, bool outside = false) {
    Mesh m;
    Warnings w;
    const Status s = load(path, m, w, outside);
    return s.ok ? "loaded" : s.message;
  }
};

constexpr const char* kOutside =
    "is outside the mesh file's folder (litbake reads side files from that folder and below; "
    "--read-outside-folder allows relative paths outside it)";
constexpr const char* kLinkOutside =
    "leads outside the mesh file's folder through a symbolic link (litbake reads side files from that folder "
    "and below; --read-outside-folder allows it)";
constexpr const char* kNotRelative =
    "is not a relative path (litbake reads side files only by relative paths, from the mesh file's folder)";

TEST_F(SideFiles, GltfBuffersInTheFolderAndBelowAreRead) {
  const std::pair<std::string, std::string> cases[] = {
      {"inside.bin", "/inside.bin"},          {"sub/inside.bin", "/sub/inside.bin"},
      {"sub/../inside.bin", "/inside.bin"},   {"./inside.bin", "/inside.bin"},
      {"sub/link-in.bin", "/inside.bin"},     {"inside%2ebin", "/inside.bin"},
      {"%73ub/inside.bin", "/sub/inside.bin"},  // %73 is 's'
  };
  for (const auto& [uri, file] : cases) {
    SCOPED_TRACE(uri);
    Mesh m;
    Warnings w;
    const std::string path = gltf(uri);
    const Status s = load(path, m, w);
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
    ASSERT_EQ(m.read_files.size(), 2u);
    EXPECT_EQ(m.read_files[0], path);
    EXPECT_EQ(real(m.read_files[1]), real(mesh + file));
    // files_read finds the same files before any load.
    const std::vector<std::string> listed = litbake::files_read(path);
    ASSERT_EQ(listed.size(), 2u);
    EXPECT_EQ(listed[0], path);
    EXPECT_EQ(real(listed[1]), real(mesh + file));
  }
}

TEST_F(SideFiles, GltfBuffersOutsideTheFolderAreRefused) {
  const std::pair<std::string, std::string> cases[] = {
      {"../outside.bin", kOutside},
      {"sub/../../outside.bin", kOutside},
      {"%2E%2E/outside.bin", kOutside},  // RFC 3986 2.3: %2E is '.'
      {"..%2Foutside.bin", "has a '/' percent-encoded as %2F, which no file name holds"},
      {"sub%2Finside.bin", "has a '/' percent-encoded as %2F, which no file name holds"},
      {"link-out.bin", kLinkOutside},
      {"dir-out/outside.bin", kLinkOutside},
      {"/etc/passwd", kNotRelative},
      {"file:///etc/passwd", kNotRelative},
      {"http://example.com/x.bin", kNotRelative},
      {"C:/x.bin", kNotRelative},
  };
  for (const auto& [uri, reason] : cases) {
    EXPECT_EQ(error_of(gltf(uri)), "buffers[0].uri '" + uri + "': " + reason) << uri;
    // Nothing outside is listed as read either.
    EXPECT_EQ(litbake::files_read(gltf(uri)), std::vector<std::string>{mesh + "/x.gltf"}) << uri;
  }
}

TEST_F(SideFiles, ReadOutsideFolderAllowsRelativePathsAndLinksOnly) {
  for (const char* uri : {"../outside.bin", "link-out.bin", "dir-out/outside.bin", "%2E%2E/outside.bin"}) {
    SCOPED_TRACE(uri);
    Mesh m;
    Warnings w;
    const Status s = load(gltf(uri), m, w, true);
    ASSERT_TRUE(s.ok) << s.message;
    EXPECT_EQ(m.positions, (std::vector<float>{5, 5, 5, 6, 5, 5, 5, 6, 5}));  // the outside buffer's
    ASSERT_EQ(m.read_files.size(), 2u);
    EXPECT_EQ(real(m.read_files[1]), real(dir / "outside.bin"));
    LoadLimits outside;
    outside.read_outside_folder = true;
    const std::vector<std::string> listed = litbake::files_read(gltf(uri), outside);
    ASSERT_EQ(listed.size(), 2u);
    EXPECT_EQ(real(listed[1]), real(dir / "outside.bin"));
  }
  for (const std::pair<std::string, std::string>& c :
       std::vector<std::pair<std::string, std::string>>{
           {"..%2Foutside.bin", "has a '/' percent-encoded as %2F, which no file name holds"},
           {"/etc/passwd", kNotRelative},
           {"file:///etc/passwd", kNotRelative}})
    EXPECT_EQ(error_of(gltf(c.first), true), "buffers[0].uri '" + c.first + "': " + c.second);
}

// A mesh named relative to the working directory: its folder is ".".
TEST_F(SideFiles, AMeshInTheWorkingDirectory) {
  gltf("inside.bin");
  const fs::path cwd = fs::current_path();
  fs::current_path(mesh);
  Mesh m;
  Warnings w;
  const Status in = load("x.gltf", m, w);
  const std::vector<std::string> read = m.read_files;
  gltf("../outside.bin");
  const std::string out = error_of("x.gltf");
  fs::current_path(cwd);
  EXPECT_TRUE(in.ok) << in.message;
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(real((fs::path(mesh) / read[1]).string()), real(mesh + "/inside.bin"));  // read[1] may be absolute
  EXPECT_EQ(out, std::string("buffers[0].uri '../outside.bin': ") + kOutside);
}

TEST_F(SideFiles, ObjMaterialLibraries) {
  {
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load(obj("in.mtl"), m, w).ok);
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_EQ(m.materials[0].material.diffuse, glm::vec4(1, 0, 0, 1));
    EXPECT_EQ(m.read_files, (std::vector<std::string>{mesh + "/x.obj", real(mesh + "/in.mtl")}));
    EXPECT_EQ(litbake::files_read(mesh + "/x.obj"), m.read_files);
    EXPECT_TRUE(w.empty());
  }
  const std::pair<std::string, std::string> refused[] = {
      {"../outside.mtl", kOutside}, {"link-out.mtl", kLinkOutside}, {"/nonexistent/outside.mtl", kNotRelative}};
  for (const auto& [name, reason] : refused) {
    SCOPED_TRACE(name);
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load(obj(name), m, w).ok);
    EXPECT_TRUE(m.materials.empty());  // the default material: the library was not read
    EXPECT_EQ(m.read_files, std::vector<std::string>{mesh + "/x.obj"});
    EXPECT_EQ(litbake::files_read(mesh + "/x.obj"), std::vector<std::string>{mesh + "/x.obj"});
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0].message, "material library " + name + " " + reason + ": 'a' uses the default material");
  }
  for (const char* name : {"../outside.mtl", "link-out.mtl"}) {
    SCOPED_TRACE(name);
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load(obj(name), m, w, true).ok);
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_EQ(m.materials[0].material.diffuse, glm::vec4(0, 0, 1, 1));  // the outside library's Kd
    ASSERT_EQ(m.read_files.size(), 2u);
    EXPECT_EQ(real(m.read_files[1]), real(dir / "outside.mtl"));
  }
}

// files_read lists every name of an mtllib line (tinyobjloader tries each
// until one loads), escaped spaces included; missing files are not listed.
TEST_F(SideFiles, ObjListerReadsEveryMtllibLine) {
  write_file(mesh + "/two words.mtl", "newmtl b\n");
  write_file(mesh + "/x.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n  mtllib missing.mtl in.mtl\r\nf 1 2 3\n"
                              "\tmtllib two\\ words.mtl\nmtllibx in.mtl\n# mtllib sub/inside.bin\n");
  EXPECT_EQ(litbake::files_read(mesh + "/x.obj"),
            (std::vector<std::string>{mesh + "/x.obj", real(mesh + "/in.mtl"), real(mesh + "/two words.mtl")}));
}

// Every reader lists the file it read; formats without side files list nothing else.
TEST_F(SideFiles, EveryReaderFillsReadFiles) {
  const std::pair<std::string, std::string> files[] = {
      {"t.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"t.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"t.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                "endfacet\nendsolid t\n"},
      {"t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"},
  };
  for (const auto& [name, text] : files) {
    SCOPED_TRACE(name);
    write_file(mesh + "/" + name, text);
    Mesh m;
    Warnings w;
    ASSERT_TRUE(load(mesh + "/" + name, m, w).ok);
    EXPECT_EQ(m.read_files, std::vector<std::string>{mesh + "/" + name});
    EXPECT_EQ(litbake::files_read(mesh + "/" + name), std::vector<std::string>{mesh + "/" + name});
  }
  // A file litbake cannot read lists itself alone.
  EXPECT_EQ(litbake::files_read(mesh + "/missing.gltf"), std::vector<std::string>{mesh + "/missing.gltf"});
  write_file(mesh + "/bad.gltf", "{");
  EXPECT_EQ(litbake::files_read(mesh + "/bad.gltf"), std::vector<std::string>{mesh + "/bad.gltf"});
}

namespace {

// The bake of the mesh file at `path`, with the default scene and options.
litbake::BakeResult baked(const std::string& path) {
  Mesh m;
  Warnings w;
  litbake::BakeResult r;
  EXPECT_TRUE(litbake::load_mesh(path, m, w).ok) << path;
  EXPECT_TRUE(litbake::bake_mesh(m, litbake::default_scene(), litbake::BakeOptions{}, r).ok) << path;
  return r;
}

}  // namespace

TEST(WrittenFiles, TheOutputFirstThenWhatItsWriterWritesBesideIt) {
  // By the name alone, no writer is known to write anything beside it.
  for (const char* out : {"a/b.ply", "b.obj", "b.gltf", "b.glb", "b.om", "b.unknown"})
    EXPECT_EQ(litbake::written_files(out), std::vector<std::string>{out});
  // For a baked mesh: an OBJ's material library beside an OBJ output, a
  // glTF's image copies beside a .gltf output (a GLB holds them), nothing
  // for another format or a mesh its asset does not describe.
  litbake::test::TestDir dir("written-files");
  const std::string mesh = dir.path.string();
  write_file(mesh + "/in.obj", "mtllib in.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
  write_file(mesh + "/in.mtl", "newmtl red\nKd 1 0 0\n");
  const litbake::BakeResult obj = baked(mesh + "/in.obj");
  EXPECT_EQ(litbake::written_files("o/x.obj", &obj.mesh), (std::vector<std::string>{"o/x.obj", "o/x.mtl"}));
  EXPECT_EQ(litbake::written_files("o/x.ply", &obj.mesh), std::vector<std::string>{"o/x.ply"});
  const std::string box = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(box)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << box;
  litbake::BakeResult gltf = baked(box);
  EXPECT_EQ(litbake::written_files("o/y.gltf", &gltf.mesh),
            (std::vector<std::string>{"o/y.gltf", "o/y_CesiumLogoFlat.png"}));
  EXPECT_EQ(litbake::written_files("o/y.glb", &gltf.mesh), std::vector<std::string>{"o/y.glb"});
  // An OBJ output of a mesh with materials gets a library of its own; an
  // embedded image is copied beside it.
  EXPECT_EQ(litbake::written_files("o/z.obj", &gltf.mesh), (std::vector<std::string>{"o/z.obj", "o/z.mtl"}));
  gltf.mesh.asset.reset();
  EXPECT_EQ(litbake::written_files("o/y.gltf", &gltf.mesh), std::vector<std::string>{"o/y.gltf"});
  const std::string glb = "/usr/share/assimp/models/glTF2/BoxTextured-glTF-Binary/BoxTextured.glb";
  if (!fs::exists(glb)) return;
  const litbake::BakeResult embedded = baked(glb);
  EXPECT_EQ(litbake::written_files("o/w.obj", &embedded.mesh),
            (std::vector<std::string>{"o/w.obj", "o/w.mtl", "o/w-texture-0.png"}));
}

// A file the writer writes beside the output that would replace a file the
// bake reads is refused by bake_file before the write, with the check's own
// message: the library out.mtl that in.obj reads; the copy
// box_CesiumLogoFlat.png of image CesiumLogoFlat.png beside a .gltf output
// named box.gltf, where the input's second image is that file.
TEST(WrittenFiles, ASideFileThatWouldReplaceAnInputIsRefusedBeforeTheWrite) {
  litbake::test::TestDir dir("written-replace");
  const std::string d = dir.path.string();
  write_file(d + "/in.obj", "mtllib out.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
  write_file(d + "/out.mtl", "newmtl red\nKd 1 0 0\n");
  litbake::BakeReport report;
  std::string failed;
  litbake::Status s =
      litbake::bake_file(d + "/in.obj", d + "/out.obj", litbake::default_scene(), litbake::BakeOptions{}, report, failed);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "refusing to overwrite a file that the input " + d + "/in.obj reads (use --force)");
  EXPECT_EQ(failed, d + "/out.mtl");
  EXPECT_FALSE(fs::exists(d + "/out.obj"));
  const std::string box = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/";
  if (!fs::exists(box)) GTEST_SKIP() << "Debian's assimp test models are not installed: " << box;
  fs::copy_file(box + "BoxTextured0.bin", d + "/BoxTextured0.bin");
  fs::copy_file(box + "CesiumLogoFlat.png", d + "/CesiumLogoFlat.png");
  fs::copy_file(box + "CesiumLogoFlat.png", d + "/box_CesiumLogoFlat.png");
  nlohmann::json doc = nlohmann::json::parse(litbake::test::slurp(box + "BoxTextured.gltf"));
  ASSERT_EQ(doc["images"].size(), 1u);
  doc["images"].push_back({{"uri", "box_CesiumLogoFlat.png"}});
  write_file(d + "/in.gltf", doc.dump());
  s = litbake::bake_file(d + "/in.gltf", d + "/box.gltf", litbake::default_scene(), litbake::BakeOptions{}, report,
                         failed);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "refusing to overwrite a file that the input " + d + "/in.gltf reads (use --force)");
  EXPECT_EQ(failed, d + "/box_CesiumLogoFlat.png");
  EXPECT_FALSE(fs::exists(d + "/box.gltf"));
}

}  // namespace

// No output replaces a file the run reads (docs/robustness.md, "No output
// replaces an input"): every file a command writes (the mesh, --stats, a
// picture, a report's files, each output of a batch) is checked before any
// work against every file it reads: the meshes, their side files (a glTF
// file's buffers, an OBJ's MTL libraries), the scene and the other inputs
// of a batch, by device and inode, so through symbolic and hard links too.
// A refused run exits 1 with one line naming the output and leaves every
// file as it was; --force allows it for -o. bake_file, the library's
// driver, holds the same rule for the files its load read.
#include <litbake/bake.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using litbake::test::ChildResult;
using litbake::test::slurp;
using litbake::test::TestDir;

namespace {

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string triangle_bytes() {
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  return std::string(reinterpret_cast<const char*>(v), sizeof v);
}

// A glTF triangle whose buffer is the file `uri`.
std::string gltf_text(const std::string& uri) {
  return "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
         "\"buffers\":[{\"byteLength\":36,\"uri\":\"" +
         uri +
         "\"}],\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"accessors\":[{\"bufferView\":0,"
         "\"componentType\":5126,\"count\":3,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,0]}]}";
}

const std::string kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// Every regular file under the folder, with its bytes (what a refused run must leave).
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> c;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "stdout.txt" && e.path().filename() != "stderr.txt")
      c[fs::relative(e.path(), dir).string()] = slurp(e.path().string());
  return c;
}

class ReadFiles : public ::testing::Test {
 protected:
  TestDir d{"read-files"};
  std::string at(const std::string& name) const { return d / name; }

  // Runs the CLI and expects the refusal: exit 1, the one line, nothing changed.
  void expect_refused(const std::vector<std::string>& args, const std::string& line) {
    const auto before = contents(d.path);
    const ChildResult r = litbake::test::run_cli(d, args);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(r.err, "litbake: error: " + line + "\n");
    EXPECT_EQ(contents(d.path), before) << "a refused run changed a file";
  }
};

}  // namespace

TEST_F(ReadFiles, BakeOntoAGltfBuffer) {
  write_file(at("b.ply"), triangle_bytes());
  write_file(at("x.gltf"), gltf_text("b.ply"));
  expect_refused({"bake", at("x.gltf"), "-o", at("b.ply")},
                 at("b.ply") + ": -o: refusing to overwrite a file that the input " + at("x.gltf") +
                     " reads (use --force)");
  // --stats onto the buffer, with any -o.
  expect_refused({"bake", at("x.gltf"), "-o", at("o.ply"), "--stats", at("b.ply")},
                 at("b.ply") + ": --stats: refusing to overwrite a file that the input " + at("x.gltf") +
                     " reads (use --force)");
  // --force allows -o to replace it (the buffer was read first).
  const ChildResult r = litbake::test::run_cli(d, {"bake", at("x.gltf"), "-o", at("b.ply"), "--force", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(slurp(at("b.ply")).rfind("ply\n", 0), 0u);
}

TEST_F(ReadFiles, BakeOntoAnObjsMaterialLibrary) {
  write_file(at("out.obj"), "newmtl a\nKd 1 0 0\n");
  write_file(at("x.obj"), "mtllib out.obj\nusemtl a\n" + kTriangleObj);
  expect_refused({"bake", at("x.obj"), "-o", at("out.obj")},
                 at("out.obj") + ": -o: refusing to overwrite a file that the input " + at("x.obj") +
                     " reads (use --force)");
}

// The same file through a symbolic link and through a hard link.
TEST_F(ReadFiles, ThroughLinks) {
  write_file(at("buf.ply"), triangle_bytes());
  write_file(at("x.gltf"), gltf_text("buf.ply"));
  fs::create_symlink("buf.ply", at("soft.ply"));
  fs::create_hard_link(at("buf.ply"), at("hard.ply"));
  for (const char* out : {"soft.ply", "hard.ply"})
    expect_refused({"bake", at("x.gltf"), "-o", at(out)},
                   at(out) + ": -o: refusing to overwrite a file that the input " + at("x.gltf") +
                       " reads (use --force)");
  // And a glTF that reads its buffer through a link in its folder.
  write_file(at("y.gltf"), gltf_text("soft.ply"));
  expect_refused({"bake", at("y.gltf"), "-o", at("hard.ply")},
                 at("hard.ply") + ": -o: refusing to overwrite a file that the input " + at("y.gltf") +
                     " reads (use --force)");
}

TEST_F(ReadFiles, RenderAndCompareOntoABuffer) {
  write_file(at("b.png"), triangle_bytes());
  write_file(at("x.gltf"), gltf_text("b.png"));
  expect_refused({"render", at("x.gltf"), "-o", at("b.png"), "--size", "8x6"},
                 at("b.png") + ": -o: refusing to overwrite a file that the input " + at("x.gltf") +
                     " reads (use --force)");
  fs::create_directory(at("report"));
  write_file(at("report/sheet.png"), triangle_bytes());
  write_file(at("y.gltf"), gltf_text("report/sheet.png"));
  expect_refused({"compare", at("y.gltf"), "-o", at("report"), "-q", "--size", "8x6", "--samples", "1"},
                 at("report/sheet.png") + ": -o: refusing to overwrite a file that the input " + at("y.gltf") +
                     " reads (use --force)");
}

// A batch: no output may replace another input's side file, found before
// any file of the batch is baked.
TEST_F(ReadFiles, BatchOutputOntoAnotherInputsSideFile) {
  fs::create_directory(at("out"));
  write_file(at("a.obj"), kTriangleObj);
  write_file(at("out/a.ply"), triangle_bytes());
  write_file(at("x.gltf"), gltf_text("out/a.ply"));
  expect_refused({"bake", at("a.obj"), at("x.gltf"), "--output-dir", at("out")},
                 at("out/a.ply") + ": --output-dir: refusing to overwrite a file that the input " + at("x.gltf") +
                     " reads (use --force)");
  EXPECT_FALSE(fs::exists(at("out/x.ply")));
  // An OBJ's material library, with --format obj.
  write_file(at("out/a.obj"), "newmtl a\nKd 1 0 0\n");
  write_file(at("b.obj"), "mtllib out/a.obj\nusemtl a\n" + kTriangleObj);
  expect_refused({"bake", at("a.obj"), at("b.obj"), "--output-dir", at("out"), "--format", "obj"},
                 at("out/a.obj") + ": --output-dir: refusing to overwrite a file that the input " + at("b.obj") +
                     " reads (use --force)");
  // And another input itself.
  write_file(at("out/c.obj"), kTriangleObj);
  write_file(at("c.obj"), kTriangleObj);
  expect_refused({"bake", at("c.obj"), at("out/c.obj"), "--output-dir", at("out"), "--format", "obj"},
                 at("out/c.obj") + ": --output-dir: refusing to overwrite the input file " + at("out/c.obj") +
                     " (use --force)");
}

// A gen: input reads no file; a batch of generated and file inputs, one
// bad, bakes the others and says how many.
TEST_F(ReadFiles, BatchWithGeneratedInputsAndABadOne) {
  write_file(at("bad.obj"), "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  write_file(at("a.obj"), kTriangleObj);
  const ChildResult r = litbake::test::run_cli(
      d, {"bake", "gen:icosphere:1", at("bad.obj"), at("a.obj"), "--output-dir", at("out"), "-q"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "litbake: error: " + at("bad.obj") + ": line 2: vertex 2 has a non-finite coordinate ('nan')\n" +
                       "litbake: baked 2 of 3 files\n");
  EXPECT_TRUE(fs::exists(at("out/icosphere-1.ply")));
  EXPECT_TRUE(fs::exists(at("out/a.ply")));
  EXPECT_FALSE(fs::exists(at("out/bad.ply")));
}

// The library's own check: bake_file refuses to write over a file its load
// read, naming the output, whatever its caller checked.
TEST_F(ReadFiles, BakeFileRefusesWhatItsLoadRead) {
  write_file(at("b.ply"), triangle_bytes());
  write_file(at("x.gltf"), gltf_text("b.ply"));
  const std::string before = slurp(at("b.ply"));
  litbake::BakeReport report;
  std::string failed;
  const litbake::Status s =
      litbake::bake_file(at("x.gltf"), at("b.ply"), litbake::default_scene(), litbake::BakeOptions{}, report, failed);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "refusing to overwrite a file that the input " + at("x.gltf") + " reads (use --force)");
  EXPECT_EQ(failed, at("b.ply"));
  EXPECT_EQ(slurp(at("b.ply")), before);
  // A mesh loaded first and baked from memory keeps its read_files: the same.
  litbake::Mesh mesh;
  litbake::Warnings w;
  ASSERT_TRUE(litbake::load_mesh(at("x.gltf"), mesh, w).ok);
  const litbake::Status m =
      litbake::bake_file(std::move(mesh), at("b.ply"), litbake::default_scene(), litbake::BakeOptions{}, report, failed);
  EXPECT_FALSE(m.ok);
  EXPECT_EQ(failed, at("b.ply"));
  EXPECT_EQ(slurp(at("b.ply")), before);
  // The input itself, through a hard link.
  fs::create_hard_link(at("x.gltf"), at("same.gltf"));
  const litbake::Status i = litbake::bake_file(at("x.gltf"), at("same.gltf"), litbake::default_scene(),
                                               litbake::BakeOptions{}, report, failed);
  EXPECT_EQ(i.message, "refusing to overwrite the input file (use --force)");
  EXPECT_EQ(failed, at("same.gltf"));
}

// bake/test_bake_api.cpp: the functions of bake.h not covered by the
// pipeline's own tests: the list of stages (bake_stages, stage_info),
// scene_for_bake (camera, automatic lights, up, a scene's rig, by hand from
// rig.h's directions), and bake_file on a file and on a mesh in memory
// (against bake_mesh + write_mesh byte for byte, its checks before any work).
#include <litbake/bake.h>
#include <litbake/export.h>
#include <litbake/generate.h>
#include <litbake/mesh.h>
#include <litbake/scene.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace litbake;
namespace fs = std::filesystem;

TEST(BakeStagesList, NamesAndOrder) {
  const std::vector<std::string> names = {"load", "normals", "rays", "shade", "fit", "fit_solve",
                                          "error", "refine", "write"};
  ASSERT_EQ(bake_stages().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(bake_stages()[i].name, names[i]);
  EXPECT_STREQ(stage_info(Stage::fit_solve).label, "fit solve");
  EXPECT_STREQ(stage_info(Stage::write).name, "write");
  EXPECT_EQ(stage_info(Stage::rays).stage, Stage::rays);
  // Each stage's seconds are its own member of BakeStages.
  BakeStages s;
  s.fit_solve = 1.5;
  s.refine = 2.5;
  EXPECT_EQ(s.*stage_info(Stage::fit_solve).seconds, 1.5);
  EXPECT_EQ(s.*stage_info(Stage::refine).seconds, 2.5);
  EXPECT_FALSE((s.*stage_info(Stage::load).seconds).has_value());
}

// A unit cube's corners, centred on the origin.
std::vector<float> cube_corners() {
  std::vector<float> p;
  for (int i = 0; i < 8; ++i) p.insert(p.end(), {i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f});
  return p;
}

TEST(SceneForBake, WithoutOptionsTheSceneAsGiven) {
  const Scene scene = default_scene();
  Scene out;
  ASSERT_TRUE(scene_for_bake(scene, BakeOptions{}, cube_corners(), out));
  EXPECT_EQ(out.modelview, scene.modelview);
  EXPECT_FALSE(out.viewer);
  ASSERT_EQ(out.lights.size(), scene.lights.size());
  EXPECT_EQ(out.lights[0].position, scene.lights[0].position);
  EXPECT_FALSE(out.rig.has_value());
}

// A camera at (0, 0, 5) looking at the origin with y up: the modelview moves
// the scene 5 along -z, and it places a viewer.
TEST(SceneForBake, CameraIsTheModelviewAndAViewer) {
  BakeOptions o;
  o.camera = Camera{{0, 0, 5}, {0, 0, 0}, {0, 1, 0}};
  Scene out;
  ASSERT_TRUE(scene_for_bake(default_scene(), o, cube_corners(), out));
  EXPECT_TRUE(out.viewer);
  EXPECT_FLOAT_EQ(out.modelview[3][2], -5.0f);
  EXPECT_FLOAT_EQ(out.modelview[0][0], 1.0f);
  EXPECT_FLOAT_EQ(out.modelview[1][1], 1.0f);
}

// LightSource::automatic: the rig's three directional lights replace the
// scene's. From that camera the right, up and back axes are x, y and z, so
// the key light comes from 0.5 R + 0.7071 U + 0.5 B and the rim light from
// 0.7071 U - 0.7071 B (rig.h), with intensities 0.8, 0.4 and 0.5.
TEST(SceneForBake, AutomaticLightsAreTheRigFromTheCamera) {
  BakeOptions o;
  o.camera = Camera{{0, 0, 5}, {0, 0, 0}, {0, 1, 0}};
  o.lights = LightSource::automatic;
  Scene scene = default_scene();
  scene.light_model.ambient = {0.1f, 0.2f, 0.3f, 1.0f};
  Scene out;
  ASSERT_TRUE(scene_for_bake(scene, o, cube_corners(), out));
  ASSERT_EQ(out.lights.size(), 3u);
  const float h = std::sqrt(0.5f);
  const glm::vec4 key = out.lights[0].position, rim = out.lights[2].position;
  EXPECT_NEAR(key.x, 0.5f, 1e-6f);
  EXPECT_NEAR(key.y, h, 1e-6f);
  EXPECT_NEAR(key.z, 0.5f, 1e-6f);
  EXPECT_EQ(key.w, 0.0f);
  EXPECT_NEAR(rim.x, 0.0f, 1e-6f);
  EXPECT_NEAR(rim.y, h, 1e-6f);
  EXPECT_NEAR(rim.z, -h, 1e-6f);
  EXPECT_FLOAT_EQ(out.lights[0].diffuse.r, 0.8f);
  EXPECT_FLOAT_EQ(out.lights[1].diffuse.r, 0.4f);
  EXPECT_FLOAT_EQ(out.lights[2].diffuse.r, 0.5f);
  EXPECT_EQ(out.light_model.ambient, scene.light_model.ambient);  // the light model stays
  EXPECT_FALSE(out.rig.has_value());                              // applied
}

// Without a camera the rig frames the mesh (rig_camera): with up z the view
// looks along +y from the back axis -y, so the modelview takes +z (the
// mesh's up) to eye-space +y, and the eye is beyond the cube's bounding sphere.
TEST(SceneForBake, UpAxisOfTheRig) {
  BakeOptions o;
  o.lights = LightSource::automatic;
  o.up = glm::vec3(0, 0, 1);
  Scene out;
  ASSERT_TRUE(scene_for_bake(default_scene(), o, cube_corners(), out));
  const glm::vec4 up_in_eye = out.modelview * glm::vec4(0, 0, 1, 0);
  EXPECT_NEAR(up_in_eye.y, 1.0f, 1e-6f);
  const glm::vec4 origin = out.modelview * glm::vec4(0, 0, 0, 1);
  EXPECT_LT(origin.z, -std::sqrt(0.75f));  // the centre lies in front of the eye, farther than the corners' radius
  // A scene that asks for a rig itself gets the same lights.
  Scene rigged = default_scene();
  rigged.rig = LightRig{};
  BakeOptions up_only;
  up_only.up = glm::vec3(0, 0, 1);
  Scene again;
  ASSERT_TRUE(scene_for_bake(rigged, up_only, cube_corners(), again));
  ASSERT_EQ(again.lights.size(), rigged.lights.size() + 3);
  EXPECT_EQ(again.lights.back().position, out.lights.back().position);
}

struct Dir : test::TestDir {
  Dir() : TestDir("bake-api") {}
};

// bake_file on a file gives bake_mesh's output written by write_mesh, with
// its load and write stages timed.
TEST(BakeFile, FileIsLoadBakeWrite) {
  Dir d;
  const std::string torus = test::project_path("meshes/torus.ply");
  BakeOptions o;
  o.write.normals = true;
  BakeReport report;
  std::string failed;
  ASSERT_TRUE(bake_file(torus, d / "a.ply", default_scene(), o, report, failed)) << failed;
  EXPECT_TRUE(failed.empty());
  Mesh mesh;
  Warnings w;
  ASSERT_TRUE(load_mesh(torus, mesh, w));
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, default_scene(), o, r));
  ASSERT_TRUE(write_mesh(d / "b.ply", r.mesh, o.write));
  EXPECT_TRUE(test::slurp(d / "a.ply") == test::slurp(d / "b.ply"));
  EXPECT_TRUE(report.stages.load.has_value());
  EXPECT_TRUE(report.stages.write.has_value());
  EXPECT_EQ(report.counts.input_triangles, mesh.triangle_count());
}

// bake_file on a mesh in memory: the same bytes as the file bake of that mesh.
TEST(BakeFile, MeshInMemoryIsBakedAndWritten) {
  Dir d;
  const Mesh mesh = make_torus(12, 8);
  BakeOptions o;
  o.shading = Shading::flat;
  BakeReport report;
  std::string failed;
  Mesh moved = mesh;
  ASSERT_TRUE(bake_file(std::move(moved), d / "a.glb", default_scene(), o, report, failed)) << failed;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(mesh, default_scene(), o, r));
  ASSERT_TRUE(write_mesh(d / "b.glb", r.mesh, o.write));
  EXPECT_TRUE(test::slurp(d / "a.glb") == test::slurp(d / "b.glb"));
  EXPECT_EQ(report.counts.output_vertices, 3 * mesh.triangle_count());
  EXPECT_TRUE(report.stages.write.has_value());
}

// The checks come before any work: an unknown format, an option the output
// cannot take, the input as the output.
TEST(BakeFile, ChecksBeforeAnyWork) {
  Dir d;
  BakeReport report;
  std::string failed;
  Status s = bake_file(make_torus(6, 4), d / "a.stl", default_scene(), BakeOptions{}, report, failed);
  EXPECT_EQ(s.message, "unknown output format (expected .obj, .ply, .gltf, .glb or .om)");
  EXPECT_EQ(failed, d / "a.stl");
  BakeOptions hdr;
  hdr.clamp = false;  // HDR values need float colours
  s = bake_file(make_torus(6, 4), d / "a.ply", default_scene(), hdr, report, failed);
  EXPECT_EQ(s.message, "hdr: keeps values outside [0, 1], which needs colors float");
  EXPECT_EQ(d.entries(), std::vector<std::string>{});
  ASSERT_TRUE(fs::copy_file(test::project_path("meshes/torus.ply"), d / "t.ply"));
  s = bake_file(d / "t.ply", d / "t.ply", default_scene(), BakeOptions{}, report, failed);
  EXPECT_EQ(s.message, "refusing to overwrite the input file (use --force)");
  EXPECT_EQ(failed, d / "t.ply");
  BakeOptions force;
  force.force = true;
  EXPECT_TRUE(bake_file(d / "t.ply", d / "t.ply", default_scene(), force, report, failed));
}

}  // namespace

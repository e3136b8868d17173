// Two-sided lighting in the bake (OpenGL 2.1 section 2.14.1): the side a face
// shows follows its winding for the scene's viewer (perspective: against the
// vector to the eye; orthographic: against +z), vertices whose faces show
// different sides split, and without a viewer every face is written twice.
//
// The scenes light with two white directional lights, +z and -z, no ambient
// and no specular, so a vertex whose lit normal is +-z shows exactly its
// side's diffuse colour: front (0.9, 0.8, 0.2), back (0.2, 0.4, 0.9).
#include <litbake/bake.h>
#include <litbake/generate.h>

#include <gtest/gtest.h>

#include <string>

using namespace litbake;

namespace {

const char* kMaterials = R"(
  "light_model": { "ambient": [0, 0, 0, 1], "two_side": true },
  "material": { "ambient": [0, 0, 0, 1], "diffuse": [0.9, 0.8, 0.2, 1] },
  "back_material": { "ambient": [0, 0, 0, 1], "diffuse": [0.2, 0.4, 0.9, 1] })";

Scene scene_with(const std::string& extra, const std::string& lights =
                     R"("lights": [ { "position": [0, 0, 1, 0], "diffuse": [1, 1, 1, 1], "specular": [0, 0, 0, 1] },
                                    { "position": [0, 0, -1, 0], "diffuse": [1, 1, 1, 1] } ])") {
  Scene s;
  const std::string text = std::string("{") + kMaterials + ", " + lights + (extra.empty() ? "" : ", " + extra) + "}";
  const Status st = parse_scene(text, s);
  EXPECT_TRUE(st.ok) << st.message;
  return s;
}

// A mesh of the given corners (one triangle per 3), every normal +z.
Mesh triangles(const std::vector<float>& positions, const std::vector<std::uint32_t>& tris) {
  Mesh m;
  m.positions = positions;
  m.triangles = tris;
  m.normals.clear();
  for (std::size_t i = 0; i < positions.size() / 3; ++i) m.normals.insert(m.normals.end(), {0.0f, 0.0f, 1.0f});
  return m;
}

void expect_rgb(const BakedMesh& m, std::size_t v, float r, float g, float b) {
  EXPECT_NEAR(m.colors[4 * v + 0], r, 1e-6f) << "vertex " << v;
  EXPECT_NEAR(m.colors[4 * v + 1], g, 1e-6f) << "vertex " << v;
  EXPECT_NEAR(m.colors[4 * v + 2], b, 1e-6f) << "vertex " << v;
}

BakedMesh bake_ok(const Mesh& mesh, const Scene& scene, BakeReport* report = nullptr) {
  BakeResult r;
  const Status st = bake_mesh(mesh, scene, BakeOptions{}, r);
  EXPECT_TRUE(st.ok) << st.message;
  if (report) *report = r.report;
  return r.mesh;
}

const char* kEyeAtOrigin = R"("camera": { "eye": [0, 0, 0], "target": [0, 0, -1] })";

}  // namespace

// Counter-clockwise seen from the eye at the origin: front, lit normal +z.
TEST(TwoSide, PerspectiveTriangleFacingTheEyeShowsTheFront) {
  const Mesh m = triangles({-1, -1, -5, 1, -1, -5, 0, 1, -5}, {0, 1, 2});
  const BakedMesh out = bake_ok(m, scene_with(kEyeAtOrigin));
  ASSERT_EQ(out.vertex_count(), 3u);
  for (std::size_t v = 0; v < 3; ++v) expect_rgb(out, v, 0.9f, 0.8f, 0.2f);
}

// A mirroring modelview (x -> -x) reverses the eye-space winding, so the
// counter-clockwise triangle is back facing, as OpenGL draws it (its
// window-coordinate area changes sign): back material, lit normal -z. The
// inverse transpose keeps the normal at +z, so a rule from the normal alone
// would show the front.
TEST(TwoSide, MirroringModelviewSwapsTheSides) {
  const Mesh m = triangles({-1, -1, -5, 1, -1, -5, 0, 1, -5}, {0, 1, 2});
  const std::string mirror = R"("modelview": [-1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1])";
  for (const char* projection : {"perspective", "orthographic"}) {
    const BakedMesh out = bake_ok(m, scene_with(mirror + R"(, "projection": ")" + projection + "\""));
    ASSERT_EQ(out.vertex_count(), 3u);
    for (std::size_t v = 0; v < 3; ++v) {
      expect_rgb(out, v, 0.2f, 0.4f, 0.9f);
      EXPECT_EQ(out.normals[3 * v + 2], -1.0f) << projection;
    }
  }
}

// The same triangle wound clockwise: back facing, back material, lit normal -z
// (the -z light gives it its full diffuse); the written normal is the lit one.
TEST(TwoSide, PerspectiveTriangleFacingAwayShowsTheBack) {
  const Mesh m = triangles({-1, -1, -5, 1, -1, -5, 0, 1, -5}, {0, 2, 1});
  const BakedMesh out = bake_ok(m, scene_with(kEyeAtOrigin));
  ASSERT_EQ(out.vertex_count(), 3u);
  for (std::size_t v = 0; v < 3; ++v) {
    expect_rgb(out, v, 0.2f, 0.4f, 0.9f);
    EXPECT_EQ(out.normals[3 * v + 2], -1.0f);
  }
}

// A slanted triangle right of the eye, face normal (-5, 0, -1) (cross product
// of its edges): n . (eye - p0) = -(-5 * 2 + -1 * -5) = 5 > 0, front under the
// perspective projection; n . (0, 0, 1) = -1 < 0, back under the orthographic one.
TEST(TwoSide, ProjectionDecidesASlantedTriangle) {
  const Mesh m = triangles({2, 0, -5, 2, 1, -5, 3, 0, -10}, {0, 1, 2});
  const BakedMesh persp = bake_ok(m, scene_with(std::string(kEyeAtOrigin) + R"(, "projection": "perspective")"));
  for (std::size_t v = 0; v < 3; ++v) expect_rgb(persp, v, 0.9f, 0.8f, 0.2f);
  const BakedMesh ortho = bake_ok(m, scene_with(std::string(kEyeAtOrigin) + R"(, "projection": "orthographic")"));
  for (std::size_t v = 0; v < 3; ++v) expect_rgb(ortho, v, 0.2f, 0.4f, 0.9f);
}

// An open sheet (z = 0, wound toward +z) seen from either side.
TEST(TwoSide, OpenSheetSeenFromBothSides) {
  const Mesh plane = make_plane(2);  // 9 vertices, 8 triangles
  BakeReport rep;
  const BakedMesh above = bake_ok(plane, scene_with(R"("camera": { "eye": [0, 0, 3], "target": [0, 0, 0] })"), &rep);
  ASSERT_EQ(above.vertex_count(), 9u);
  for (std::size_t v = 0; v < 9; ++v) expect_rgb(above, v, 0.9f, 0.8f, 0.2f);
  const BakedMesh below = bake_ok(plane, scene_with(R"("camera": { "eye": [0, 0, -3], "target": [0, 0, 0] })"));
  ASSERT_EQ(below.vertex_count(), 9u);
  for (std::size_t v = 0; v < 9; ++v) expect_rgb(below, v, 0.2f, 0.4f, 0.9f);
}

// Two triangles sharing the edge (0, -1, -5)-(0, 1, -5): the left one faces
// the eye (face normal (0, 0, 2)), the right one, wound the same way round
// the shared edge, faces away ((0, 0, -2)). The edge's two vertices split:
// 4 mesh vertices, 6 output vertices.
TEST(TwoSide, VerticesSplitWhereFacesShowDifferentSides) {
  const Mesh m = triangles({-1, 0, -5, 0, -1, -5, 0, 1, -5, 1, 0, -5}, {0, 1, 2, 3, 1, 2});
  BakeReport rep;
  const BakedMesh out = bake_ok(m, scene_with(kEyeAtOrigin), &rep);
  ASSERT_EQ(out.vertex_count(), 6u);
  EXPECT_EQ(rep.counts.output_vertices, 6u);
  EXPECT_EQ(rep.counts.duplicated_vertices, 2u);
  for (std::size_t c = 0; c < 3; ++c) expect_rgb(out, out.triangles[c], 0.9f, 0.8f, 0.2f);
  for (std::size_t c = 3; c < 6; ++c) expect_rgb(out, out.triangles[c], 0.2f, 0.4f, 0.9f);
  EXPECT_FALSE(out.faces_per_side);
}

// Without a viewer: every face twice, the back copy reversed and lit with the
// back material and the negated normal; a warning says so.
TEST(TwoSide, WithoutAViewerEveryFaceIsWrittenPerSide) {
  const Mesh m = triangles({-1, -1, -5, 1, -1, -5, 0, 1, -5}, {0, 1, 2});
  BakeReport rep;
  const BakedMesh out = bake_ok(m, scene_with(""), &rep);
  ASSERT_EQ(out.vertex_count(), 6u);
  ASSERT_EQ(out.triangle_count(), 2u);
  EXPECT_TRUE(out.faces_per_side);
  EXPECT_EQ((std::vector<std::uint32_t>(out.triangles.begin() + 3, out.triangles.end())),
            (std::vector<std::uint32_t>{3, 5, 4}));
  for (std::size_t v = 0; v < 3; ++v) expect_rgb(out, v, 0.9f, 0.8f, 0.2f);
  for (std::size_t v = 3; v < 6; ++v) {
    expect_rgb(out, v, 0.2f, 0.4f, 0.9f);
    EXPECT_EQ(out.normals[3 * v + 2], -1.0f);
  }
  ASSERT_EQ(rep.warnings.size(), 1u);
  EXPECT_NE(rep.warnings[0].message.find("written twice"), std::string::npos);
  EXPECT_EQ(rep.warnings[0].message.rfind("two_side without a viewer (no \"camera\" or \"modelview\" in the scene): "
                                          "every face is written twice",
                                          0),
            0u)
      << rep.warnings[0].message;
  // What PLY and OBJ viewers show of the copies.
  EXPECT_NE(rep.warnings[0].message.find("PLY and OBJ cannot: viewers that draw back faces"), std::string::npos);
}

// --lights auto places its lights from a framing camera, which becomes the
// modelview but is no viewer: the faces are still written twice, and the
// warning names the framing camera instead of saying there is no modelview.
TEST(TwoSide, LightRigsFramingCameraIsNoViewer) {
  const Mesh m = triangles({-1, -1, -5, 1, -1, -5, 0, 1, -5}, {0, 1, 2});
  BakeOptions o;
  o.lights = LightSource::automatic;
  BakeResult r;
  ASSERT_TRUE(bake_mesh(m, scene_with(""), o, r).ok);
  EXPECT_TRUE(r.mesh.faces_per_side);
  ASSERT_EQ(r.report.warnings.size(), 1u);
  EXPECT_EQ(r.report.warnings[0].message.rfind(
                "two_side without a viewer (the modelview, --lights auto's framing camera, places the lights but is "
                "no viewer; --camera, or a \"camera\" or \"modelview\" in the scene, is one): every face is written "
                "twice",
                0),
            0u)
      << r.report.warnings[0].message;
  // With --camera the rig's camera is a viewer: no copies, no warning.
  o.camera = Camera{{0, 0, 0}, {0, 0, -5}, {0, 1, 0}};
  BakeResult viewed;
  ASSERT_TRUE(bake_mesh(m, scene_with(""), o, viewed).ok);
  EXPECT_FALSE(viewed.mesh.faces_per_side);
  for (const Warning& w : viewed.report.warnings) ADD_FAILURE() << w.message;
}

// A UV sphere lit from +y: every upward vertex (n.y > 0) has diffuse n.y > 0,
// so none of the front copies is black, on the z < 0 half as on the other.
// The per-vertex rule without a viewer (Side::facing, eye-space n.z < 0 shows
// the back) blackened the upward vertices of the z < 0 half.
TEST(TwoSide, UvSphereHasNoBlackBandOnItsFarHalf) {
  const Mesh sphere = make_uv_sphere(16, 32);
  const Scene scene = scene_with("", R"("lights": [ { "position": [0, 1, 0, 0], "diffuse": [1, 1, 1, 1] } ])");
  const BakedMesh out = bake_ok(sphere, scene);
  const std::size_t nv = sphere.vertex_count();
  ASSERT_EQ(out.vertex_count(), 2 * nv);
  std::size_t black_far = 0, up_far = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    if (sphere.normals[3 * v + 1] <= 1e-3f || sphere.positions[3 * v + 2] >= -1e-3f) continue;
    ++up_far;
    black_far += out.colors[4 * v] == 0 && out.colors[4 * v + 1] == 0 && out.colors[4 * v + 2] == 0;
  }
  EXPECT_GT(up_far, 0u);
  EXPECT_EQ(black_far, 0u);

  PreparedLighting lighting;
  ASSERT_TRUE(prepare_lighting(scene, lighting).ok);
  std::vector<float> rgba(4 * nv);
  shade_vertices(lighting, scene.material, scene.back(),
                 VertexArrays{sphere.positions.data(), sphere.normals.data(), nullptr, nv}, ShadeOptions{}, rgba.data());
  std::size_t black_before = 0;
  for (std::size_t v = 0; v < nv; ++v)
    if (sphere.normals[3 * v + 1] > 1e-3f && sphere.positions[3 * v + 2] < -1e-3f)
      black_before += rgba[4 * v] == 0 && rgba[4 * v + 1] == 0 && rgba[4 * v + 2] == 0;
  EXPECT_EQ(black_before, up_far);
}

// Without two_side nothing splits or doubles.
TEST(TwoSide, OneSidedScenesAreUnchanged) {
  Scene s = scene_with(kEyeAtOrigin);
  s.light_model.two_side = false;
  const Mesh m = triangles({-1, 0, -5, 0, -1, -5, 0, 1, -5, 1, 0, -5}, {0, 1, 2, 3, 1, 2});
  const BakedMesh out = bake_ok(m, s);
  EXPECT_EQ(out.vertex_count(), 4u);
  EXPECT_EQ(out.triangle_count(), 2u);
}

TEST(TwoSide, SceneProjectionKey) {
  Scene s;
  Status st = parse_scene(R"({"projection": "fisheye"})", s);
  ASSERT_FALSE(st.ok);
  EXPECT_EQ(st.message, "projection: must be one of perspective, orthographic, got \"fisheye\"");
  st = parse_scene(R"({"projection": 3})", s);
  ASSERT_FALSE(st.ok);
  ASSERT_TRUE(parse_scene(R"({"projection": "orthographic"})", s).ok);
  EXPECT_EQ(s.projection, ViewProjection::orthographic);
  EXPECT_FALSE(s.viewer);
  Scene back;
  ASSERT_TRUE(parse_scene(scene_to_json(s), back).ok);
  EXPECT_EQ(back.projection, ViewProjection::orthographic);
  EXPECT_FALSE(back.viewer);
  ASSERT_TRUE(parse_scene(R"({"camera": {"eye": [0, 0, 3]}})", s).ok);
  EXPECT_TRUE(s.viewer);
  ASSERT_TRUE(parse_scene(scene_to_json(s), back).ok);
  EXPECT_TRUE(back.viewer);
}

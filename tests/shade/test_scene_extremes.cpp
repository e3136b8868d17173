// Valid scenes and meshes at the ends of float's range (docs/robustness.md,
// "Coordinates"; docs/limits.md): the light rig frames a tetrahedron of size
// 1e30 or 1e-30 and lights it as it lights the same tetrahedron of size 1
// (the rig's lights are directions, so the colours cannot depend on the
// scale); look_at gives an orthonormal frame there; the rig refuses, naming
// float's range, only a mesh whose framing camera would stand beyond it. And
// the scene's area-light checks: a size that float turns into 0 says so, and
// huge or tiny perpendicular rectangle edges are not "parallel".
#include <litbake/bake.h>
#include <litbake/rig.h>
#include <litbake/scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using litbake::Status;

// The tetrahedron (0,0,0), (s,0,0), (0,s,0), (0,0,s), outward faces.
litbake::Mesh tetrahedron(float s) {
  litbake::Mesh m;
  m.positions = {0, 0, 0, s, 0, 0, 0, s, 0, 0, 0, s};
  m.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  return m;
}

litbake::BakedMesh bake_with_rig(float s) {
  litbake::BakeOptions opt;
  opt.lights = litbake::LightSource::automatic;
  opt.shading = litbake::Shading::flat;
  litbake::BakeResult r;
  const Status st = litbake::bake_mesh(tetrahedron(s), litbake::default_scene(), opt, r);
  EXPECT_TRUE(st.ok) << "size " << s << ": " << st.message;
  return r.mesh;
}

// The upper 3x3 of `v` is orthonormal to float rounding.
void expect_orthonormal(const glm::mat4& v) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const float d = v[0][i] * v[0][j] + v[1][i] * v[1][j] + v[2][i] * v[2][j];
      EXPECT_NEAR(d, i == j ? 1.0f : 0.0f, 1e-6f) << "rows " << i << ", " << j;
    }
}

TEST(SceneExtremes, RigLightsHugeAndTinyMeshesAsItLightsSizeOne) {
  const litbake::BakedMesh one = bake_with_rig(1.0f);
  ASSERT_EQ(one.colors.size(), 4 * one.vertex_count());
  for (const float s : {1e30f, 1e-30f, 1e37f, 1e-37f}) {
    const litbake::BakedMesh m = bake_with_rig(s);
    ASSERT_EQ(m.colors.size(), one.colors.size()) << s;
    for (std::size_t i = 0; i < m.colors.size(); ++i) {
      ASSERT_TRUE(std::isfinite(m.colors[i])) << s;
      EXPECT_NEAR(m.colors[i], one.colors[i], 1.0f / 255.0f) << "size " << s << ", colour " << i;
    }
  }
}

// Box [0, s]^3: centre c = s/2 (1, 1, 1), half diagonal r = s sqrt(3) / 2,
// eye at c + (0, 0, r / sin 20 deg) for up +y.
TEST(SceneExtremes, RigCameraFramesHugeAndTinyBoxes) {
  for (const double s : {1e30, 1e-30, 1e37}) {
    const std::vector<float> box = {0, 0, 0, float(s), float(s), float(s)};
    glm::mat4 v;
    const Status st = litbake::rig_camera(box, {0, 1, 0}, v);
    ASSERT_TRUE(st.ok) << s << ": " << st.message;
    expect_orthonormal(v);
    const double d = s * std::sqrt(3.0) / 2.0 / std::sin(20.0 * M_PI / 180.0);
    const glm::vec4 centre = v * glm::vec4(float(s / 2), float(s / 2), float(s / 2), 1.0f);
    EXPECT_NEAR(centre.x / s, 0.0, 1e-6) << s;
    EXPECT_NEAR(centre.y / s, 0.0, 1e-6) << s;
    EXPECT_NEAR(centre.z / d, -1.0, 1e-6) << s;
  }
}

TEST(SceneExtremes, RigRefusesOnlyACameraBeyondFloat) {
  // Box [0, 3e38]^3: d = 3e38 * 0.866 / 0.342 = 7.6e38 beyond FLT_MAX (3.4e38).
  const std::vector<float> box = {0, 0, 0, 3e38f, 3e38f, 3e38f};
  glm::mat4 v;
  const Status st = litbake::rig_camera(box, {0, 1, 0}, v);
  ASSERT_FALSE(st.ok);
  EXPECT_NE(st.message.find("beyond float's range (3.4e+38)"), std::string::npos) << st.message;
  EXPECT_EQ(st.message.find("modelview"), std::string::npos) << st.message;
}

TEST(SceneExtremes, LookAtIsOrthonormalFarAndNear) {
  for (const float s : {1e30f, 1e-30f, 1e38f, 1e-38f}) {
    const glm::mat4 v = litbake::look_at({0, 0, s}, {0, 0, 0}, {0, 1, 0});
    expect_orthonormal(v);
    // The eye maps to the origin, the target to (0, 0, -s).
    const glm::vec4 target = v * glm::vec4(0, 0, 0, 1);
    EXPECT_FLOAT_EQ(target.z / s, -1.0f) << s;
    const glm::vec4 eye = v * glm::vec4(0, 0, s, 1);
    EXPECT_EQ(eye.z, 0.0f) << s;
  }
}

std::string scene_error(const std::string& json) {
  litbake::Scene s;
  const Status st = litbake::parse_scene(json, s);
  EXPECT_FALSE(st.ok) << json;
  return st.message;
}

TEST(SceneExtremes, AnAreaSizeThatFloatMakesZeroSaysSo) {
  EXPECT_EQ(scene_error(R"({"lights": [{"position": [0,0,1,1], "area": {"shape": "sphere", "radius": 1e-46}}]})"),
            "lights[0].area.radius: must be > 0, got 1e-46, which is 0 as a float (the smallest positive float is "
            "1.4e-45)");
  // 0 itself and negative sizes keep the plain message.
  EXPECT_EQ(scene_error(R"({"lights": [{"position": [0,0,1,1], "area": {"shape": "sphere", "radius": 0}}]})"),
            "lights[0].area.radius: must be > 0, got 0");
  EXPECT_EQ(scene_error(R"({"lights": [{"position": [0,0,1,1], "area": {"shape": "sphere", "radius": -2}}]})"),
            "lights[0].area.radius: must be > 0, got -2");
}

TEST(SceneExtremes, PerpendicularRectangleEdgesOfAnySizeAreNotParallel) {
  for (const char* e : {"1e30", "1e-30", "3e38", "1e-44"}) {
    const std::string j = std::string(R"({"lights": [{"position": [0,0,1,1], "area": {"shape": "rectangle", "u": [)") +
                          e + ",0,0], \"v\": [0," + e + ",0]}}]}";
    litbake::Scene s;
    const Status st = litbake::parse_scene(j, s);
    EXPECT_TRUE(st.ok) << e << ": " << st.message;
  }
  // Parallel edges stay refused, at any size.
  for (const char* e : {"1", "1e30", "1e-30"}) {
    const std::string j = std::string(R"({"lights": [{"position": [0,0,1,1], "area": {"shape": "rectangle", "u": [)") +
                          e + ",0,0], \"v\": [" + e + ",0,0]}}]}";
    EXPECT_EQ(scene_error(j), "lights[0].area.v: must not be parallel to u") << e;
  }
}

}  // namespace

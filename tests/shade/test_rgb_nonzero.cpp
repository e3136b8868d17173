// tests/shade/test_rgb_nonzero.cpp: rgb_nonzero (litbake/scene.h), the rule
// by which a colour term contributes to the lit colour: its red, green or
// blue is not zero (alpha is not lit). The ray tracer skips the shadow rays
// of a light whose diffuse and specular both fail it.
#include <litbake/bake.h>
#include <litbake/generate.h>
#include <litbake/scene.h>

#include <gtest/gtest.h>

#include <limits>

namespace {

using namespace litbake;

}  // namespace

TEST(RgbNonzero, RedGreenOrBlueNotZero) {
  const float tiny = std::numeric_limits<float>::denorm_min();
  EXPECT_FALSE(rgb_nonzero(glm::vec4(0, 0, 0, 0)));
  EXPECT_FALSE(rgb_nonzero(glm::vec4(0, 0, 0, 1)));  // alpha is not lit
  EXPECT_FALSE(rgb_nonzero(glm::vec4(-0.0f, -0.0f, -0.0f, 1)));
  EXPECT_TRUE(rgb_nonzero(glm::vec4(1, 0, 0, 0)));
  EXPECT_TRUE(rgb_nonzero(glm::vec4(0, 1, 0, 1)));
  EXPECT_TRUE(rgb_nonzero(glm::vec4(0, 0, 1, 1)));
  EXPECT_TRUE(rgb_nonzero(glm::vec4(0, 0, tiny, 1)));
  EXPECT_TRUE(rgb_nonzero(glm::vec4(-0.5f, 0, 0, 1)));  // a negative term subtracts: it contributes
  EXPECT_TRUE(rgb_nonzero(glm::vec4(0.2f, 0.2f, 0.2f, 1)));
}

TEST(RgbNonzero, ALightWithBlackDiffuseAndSpecularCastsNoShadowRays) {
  // A plane facing GL_LIGHT0's direction (+z): every vertex casts one
  // shadow ray toward a light that can light it.
  const Mesh plane = make_plane(3);
  BakeOptions o;
  o.rays.shadows = true;
  const auto shadow_rays = [&](const glm::vec4& diffuse, const glm::vec4& specular) {
    Scene s = default_scene();
    s.lights[0].diffuse = diffuse;
    s.lights[0].specular = specular;
    BakeResult r;
    const Status st = bake_mesh(plane, s, o, r);
    EXPECT_TRUE(st.ok) << st.message;
    return r.report.counts.shadow_rays.value_or(~std::uint64_t(0));
  };
  const glm::vec4 black(0, 0, 0, 1);
  EXPECT_EQ(shadow_rays(glm::vec4(1), glm::vec4(1)), plane.vertex_count());
  EXPECT_EQ(shadow_rays(black, black), 0u);
  EXPECT_EQ(shadow_rays(glm::vec4(0, 0, 0, 0.5f), glm::vec4(0, 0, 0, 1)), 0u);
  EXPECT_EQ(shadow_rays(glm::vec4(0, 0, std::numeric_limits<float>::denorm_min(), 0), black), plane.vertex_count());
  EXPECT_EQ(shadow_rays(black, glm::vec4(0, 0.25f, 0, 1)), plane.vertex_count());
}

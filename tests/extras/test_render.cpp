// render_mesh: known pixels of a known mesh (render.h), and PNG round trips.
#include "support/test_support.h"

#include <litbake/image.h>
#include <litbake/render.h>

#include <glm/gtc/matrix_transform.hpp>

#include <atomic>
#include <filesystem>
#include <vector>

namespace {

// The square [-1, 1]^2 at z = 0 as two triangles with their own vertices:
// lower right (A B C) red, upper left (A C D) green.
litbake::BakedMesh two_triangles() {
  litbake::BakedMesh m;
  m.positions = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, -1, 0, 1, 1, 0, -1, 1, 0};
  m.colors = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
  m.triangles = {0, 1, 2, 3, 4, 5};
  return m;
}

std::array<int, 4> px(const litbake::Image& im, int x, int y) {
  const std::uint8_t* p = im.at(x, y);
  return {p[0], p[1], p[2], p[3]};
}

TEST(Render, TwoTrianglesOrthographicKnownPixels) {
  const litbake::BakedMesh m = two_triangles();
  litbake::RenderOptions ro;
  ro.width = 80;
  ro.height = 40;
  ro.margin = 0.0f;  // the window is exactly [-2, 2] x [-1, 1]: 20 pixels per unit
  ro.background = {0, 0, 1, 1};
  litbake::View v;
  // Identity modelview: the mesh is at z = 0, not in front of the eye, so the view is orthographic.
  ASSERT_TRUE(litbake::fit_view(m.positions, glm::mat4(1.0f), ro, v));
  EXPECT_FALSE(v.perspective);
  EXPECT_FLOAT_EQ(v.left, -2.0f);
  EXPECT_FLOAT_EQ(v.right, 2.0f);
  EXPECT_FLOAT_EQ(v.bottom, -1.0f);
  EXPECT_FLOAT_EQ(v.top, 1.0f);
  litbake::Image im;
  ASSERT_TRUE(litbake::render_mesh(m, v, ro, im));
  ASSERT_EQ(im.width, 80);
  ASSERT_EQ(im.height, 40);
  using P = std::array<int, 4>;
  EXPECT_EQ(px(im, 5, 20), (P{0, 0, 255, 255}));    // x = -1.75: background
  EXPECT_EQ(px(im, 75, 5), (P{0, 0, 255, 255}));
  EXPECT_EQ(px(im, 50, 30), (P{255, 0, 0, 255}));   // (0.525, -0.525): lower right, red
  EXPECT_EQ(px(im, 30, 10), (P{0, 255, 0, 255}));   // (-0.475, 0.475): upper left, green
  EXPECT_EQ(px(im, 38, 38), (P{255, 0, 0, 255}));   // near corners of the square, inside
  EXPECT_EQ(px(im, 21, 1), (P{0, 255, 0, 255}));
  // The pixel the diagonal y = x cuts in half: 6 of its 16 samples lie above
  // it (green), 6 below (red), 4 on the line (hit by one triangle or the other).
  // Pixel (40, 19) covers [0, 0.05]^2.
  const P d = px(im, 40, 19);
  EXPECT_GE(d[0], 95);
  EXPECT_GE(d[1], 95);
  EXPECT_NEAR(d[0] + d[1], 255, 1);
  EXPECT_EQ(d[2], 0);
  // The left edge x = -1 runs along the pixel boundary between columns 19 and 20.
  EXPECT_EQ(px(im, 19, 30), (P{0, 0, 255, 255}));
  EXPECT_EQ(px(im, 20, 30)[1], 255);
}

// RenderOptions::progress: rows finished, never decreasing, reported one
// call at a time, ending with every row; the picture is the one drawn
// without it.
TEST(Render, ProgressCountsRowsToTheLast) {
  const litbake::BakedMesh m = two_triangles();
  for (int threads : {1, 2}) {
    litbake::RenderOptions ro;
    ro.width = 64;
    ro.height = 257;  // not a multiple of the 4-row tasks
    ro.threads = threads;
    litbake::View v;
    ASSERT_TRUE(litbake::fit_view(m.positions, glm::mat4(1.0f), ro, v));
    litbake::Image plain;
    ASSERT_TRUE(litbake::render_mesh(m, v, ro, plain));
    std::vector<litbake::RenderProgress> calls;
    std::atomic<int> inside{0};
    bool overlapped = false;
    ro.progress = [&](const litbake::RenderProgress& r) {
      if (inside.fetch_add(1) != 0) overlapped = true;
      calls.push_back(r);
      inside.fetch_sub(1);
    };
    litbake::Image im;
    ASSERT_TRUE(litbake::render_mesh(m, v, ro, im));
    EXPECT_EQ(im.rgba, plain.rgba);
    EXPECT_FALSE(overlapped);
    ASSERT_FALSE(calls.empty());
    for (std::size_t i = 0; i < calls.size(); ++i) {
      EXPECT_EQ(calls[i].rows_total, 257);
      if (i == 0) continue;
      EXPECT_GE(calls[i].rows_done, calls[i - 1].rows_done);
      EXPECT_GE(calls[i].elapsed_s, calls[i - 1].elapsed_s);
    }
    EXPECT_EQ(calls.back().rows_done, 257);
  }
}

TEST(Render, InterpolatesVertexColoursBarycentrically) {
  litbake::BakedMesh m;
  m.positions = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  m.colors = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
  m.triangles = {0, 1, 2};
  litbake::RenderOptions ro;
  ro.width = ro.height = 21;
  ro.margin = 0.0f;
  ro.samples = 1;
  litbake::View v;
  ASSERT_TRUE(litbake::fit_view(m.positions, glm::mat4(1.0f), ro, v));
  litbake::Image im;
  ASSERT_TRUE(litbake::render_mesh(m, v, ro, im));
  // Pixel (10, 10) is the point (0, 0): barycentrics (1/4, 1/4, 1/2).
  const auto c = px(im, 10, 10);
  EXPECT_NEAR(c[0], 255 * 0.25, 1.0);
  EXPECT_NEAR(c[1], 255 * 0.25, 1.0);
  EXPECT_NEAR(c[2], 255 * 0.5, 1.0);
}

TEST(Render, PerspectiveCameraSeesTheSquareAndAlphaBackground) {
  const litbake::BakedMesh m = two_triangles();
  litbake::RenderOptions ro;
  ro.width = ro.height = 64;
  ro.background = {0, 0, 0, 0};
  litbake::View v;
  const glm::mat4 cam = glm::lookAt(glm::vec3(0, 0, 4), glm::vec3(0), glm::vec3(0, 1, 0));
  ASSERT_TRUE(litbake::fit_view(m.positions, cam, ro, v));
  EXPECT_TRUE(v.perspective);
  litbake::Image im;
  ASSERT_TRUE(litbake::render_mesh(m, v, ro, im));
  EXPECT_EQ(px(im, 40, 50), (std::array<int, 4>{255, 0, 0, 255}));
  EXPECT_EQ(px(im, 20, 12), (std::array<int, 4>{0, 255, 0, 255}));
  // The margin is transparent background.
  EXPECT_EQ(px(im, 0, 0)[3], 0);
  // With the mesh partly behind the eye, perspective is clipped at a near
  // plane, 1e-4 of the bounding-box diagonal 2 sqrt(2), with a 60 degree view.
  ro.projection = litbake::Projection::perspective;
  ASSERT_TRUE(litbake::fit_view(m.positions, glm::mat4(1.0f), ro, v));
  EXPECT_TRUE(v.perspective);
  EXPECT_NEAR(v.near, 2.8284e-4f, 1e-7f);
  EXPECT_NEAR(v.top, 0.57735f, 1e-5f);  // tan(30 deg)
  EXPECT_NEAR(v.right, 0.57735f, 1e-5f);
}

// The cube [-1, 1]^3, each face two triangles with its own vertices and colour.
litbake::BakedMesh colored_cube() {
  litbake::BakedMesh m;
  const float colors[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};
  for (int f = 0; f < 6; ++f) {
    const int axis = f / 2;
    const float side = f % 2 ? 1.0f : -1.0f;  // faces: -x, +x, -y, +y, -z, +z
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const float corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    const std::uint32_t base = std::uint32_t(m.positions.size() / 3);
    for (const auto& c : corner) {
      float p[3];
      p[axis] = side;
      p[a] = c[0];
      p[b] = c[1];
      m.positions.insert(m.positions.end(), p, p + 3);
      m.colors.insert(m.colors.end(), {colors[f][0], colors[f][1], colors[f][2], 1.0f});
    }
    m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

// A camera at the cube's centre sees its inside: with a 60 degree view the
// wall one unit ahead spans tan(30 deg) = 0.577 < 1 each way, so every pixel
// is that face's colour.
TEST(Render, CameraInsideACubeSeesTheInsideFaces) {
  const litbake::BakedMesh m = colored_cube();
  litbake::RenderOptions ro;
  ro.width = ro.height = 32;
  ro.samples = 2;
  ro.explicit_camera = true;  // automatic projection: the near plane, not orthographic
  using P = std::array<int, 4>;
  const struct {
    glm::vec3 target, up;
    P color;
  } looks[] = {{{0, 0, -1}, {0, 1, 0}, {0, 255, 255, 255}},   // -z face
               {{0, 0, 1}, {0, 1, 0}, {255, 0, 255, 255}},    // +z
               {{1, 0, 0}, {0, 1, 0}, {0, 255, 0, 255}},      // +x
               {{-1, 0, 0}, {0, 1, 0}, {255, 0, 0, 255}},     // -x
               {{0, 1, 0}, {0, 0, 1}, {255, 255, 0, 255}},    // +y
               {{0, -1, 0}, {0, 0, 1}, {0, 0, 255, 255}}};    // -y
  for (const auto& l : looks) {
    litbake::View v;
    ASSERT_TRUE(litbake::fit_view(m.positions, glm::lookAt(glm::vec3(0), l.target, l.up), ro, v));
    EXPECT_TRUE(v.perspective);
    litbake::Image im;
    ASSERT_TRUE(litbake::render_mesh(m, v, ro, im));
    for (int y = 0; y < 32; y += 7)
      for (int x = 0; x < 32; x += 7) EXPECT_EQ(px(im, x, y), l.color) << x << "," << y;
  }
  // Without a chosen camera, automatic stays orthographic for an eye inside.
  ro.explicit_camera = false;
  litbake::View v;
  ASSERT_TRUE(litbake::fit_view(m.positions, glm::mat4(1.0f), ro, v));
  EXPECT_FALSE(v.perspective);
}

TEST(Render, PngRoundTripRgbAndRgba) {
  const litbake::test::TestDir scratch("png");
  const std::filesystem::path& dir = scratch.path;
  for (std::uint32_t alpha : {255u, 128u}) {
    litbake::Image im(7, 5, 0x10203000u | alpha);
    im.at(3, 2)[0] = 250;
    const std::string path = (dir / ("t" + std::to_string(alpha) + ".png")).string();
    ASSERT_TRUE(litbake::write_png(path, im));
    litbake::Image back;
    ASSERT_TRUE(litbake::read_png(path, back));
    EXPECT_EQ(back.width, 7);
    EXPECT_EQ(back.height, 5);
    EXPECT_EQ(back.rgba, im.rgba);
  }
  EXPECT_FALSE(litbake::write_png((dir / "no-such-dir" / "x.png").string(), litbake::Image(2, 2)));
}

TEST(Render, TextIsDrawnInsideItsBox) {
  litbake::Image im(100, 20, 0xffffffffu);
  const int w = litbake::draw_text(im, 2, 2, "FLAT 30", 2, 0x000000ffu);
  EXPECT_EQ(w, litbake::text_width("FLAT 30", 2));
  int ink = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.at(x, y)[0] == 0) {
        ++ink;
        EXPECT_LT(x, 2 + w);
        EXPECT_LT(y, 2 + 14);
      }
  EXPECT_GT(ink, 50);
}

}  // namespace

// tests/normals/test_degenerate.cpp: the rules of normals.h that decide
// what cannot be lit: degenerate_triangle (zero area in double precision, or
// not finite), count_degenerate_triangles (the same rule, in parallel) and
// usable_normal (finite and not zero). Every case's answer is worked out by
// hand from the coordinates.
#include <litbake/normals.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace {

using namespace litbake;

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::nanf("");

// degenerate_triangle on one triangle's three points.
bool degenerate(const std::vector<float>& p) { return degenerate_triangle(p.data(), 0, 1, 2); }

}  // namespace

TEST(DegenerateTriangle, ZeroAreaInDoublePrecision) {
  EXPECT_FALSE(degenerate({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_FALSE(degenerate({0, 0, 0, 0, 1, 0, 1, 0, 0}));  // either winding
  // Three points on a line, exactly.
  EXPECT_TRUE(degenerate({0, 0, 0, 1, 1, 1, 2, 2, 2}));
  EXPECT_TRUE(degenerate({-1, 5, 3, 0, 5, 3, 7, 5, 3}));
  // Two equal points, or all three.
  EXPECT_TRUE(degenerate({1, 2, 3, 1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(degenerate({4, 4, 4, 4, 4, 4, 4, 4, 4}));
  // Nearly on a line: (0,0), (1,1), (2, 2 + 2^-22) has twice its area
  // 2^-22 in z, exact in double, so it is not degenerate.
  EXPECT_FALSE(degenerate({0, 0, 0, 1, 1, 0, 2, 2 + std::ldexp(1.0f, -22), 0}));
  // Tiny and huge triangles: their cross products are far from underflow
  // and overflow in double (|e|^2 between 2e-90 and 5e77).
  const float tiny = std::numeric_limits<float>::denorm_min();
  EXPECT_FALSE(degenerate({0, 0, 0, tiny, 0, 0, 0, tiny, 0}));
  EXPECT_FALSE(degenerate({0, 0, 0, 1e-30f, 0, 0, 0, 1e-30f, 0}));
  const float huge = std::numeric_limits<float>::max();
  EXPECT_FALSE(degenerate({-huge, -huge, 0, huge, -huge, 0, -huge, huge, 0}));
  EXPECT_FALSE(degenerate({1e6f, 1e6f, 1e6f, 1e6f + 0.125f, 1e6f, 1e6f, 1e6f, 1e6f + 0.125f, 1e6f}));
}

TEST(DegenerateTriangle, NonFiniteIsDegenerate) {
  EXPECT_TRUE(degenerate({kNaN, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_TRUE(degenerate({0, 0, 0, 1, kNaN, 0, 0, 1, 0}));
  EXPECT_TRUE(degenerate({0, 0, 0, 1, 0, 0, 0, 1, kNaN}));
  EXPECT_TRUE(degenerate({kInf, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_TRUE(degenerate({0, 0, 0, -kInf, 0, 0, 0, 1, 0}));
  EXPECT_TRUE(degenerate({0, 0, 0, 1, 0, 0, 0, kInf, 0}));
}

TEST(DegenerateTriangle, IndicesPickThePoints) {
  // Vertices 0..3: a unit right triangle's corners and a point on the line
  // through 0 and 1.
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 3, 0, 0};
  EXPECT_FALSE(degenerate_triangle(p.data(), 0, 1, 2));
  EXPECT_FALSE(degenerate_triangle(p.data(), 2, 1, 0));
  EXPECT_FALSE(degenerate_triangle(p.data(), 3, 2, 1));
  EXPECT_TRUE(degenerate_triangle(p.data(), 0, 1, 3));
  EXPECT_TRUE(degenerate_triangle(p.data(), 3, 0, 1));
  EXPECT_TRUE(degenerate_triangle(p.data(), 2, 2, 1));
  EXPECT_TRUE(degenerate_triangle(p.data(), 1, 1, 1));
}

TEST(CountDegenerateTriangles, CountsTheSameRule) {
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 3, 0, 0, kNaN, 0, 0};
  EXPECT_EQ(count_degenerate_triangles(p, {}), 0u);
  EXPECT_EQ(count_degenerate_triangles(p, {0, 1, 2}), 0u);
  EXPECT_EQ(count_degenerate_triangles(p, {0, 1, 3}), 1u);
  // fine, collinear, repeated, NaN, fine
  EXPECT_EQ(count_degenerate_triangles(p, {0, 1, 2, 0, 1, 3, 2, 2, 0, 4, 1, 2, 3, 2, 1}), 3u);
}

TEST(CountDegenerateTriangles, ManyTrianglesInParallel) {
  // 100003 triangles over four points (far beyond one parallel block):
  // triangle t is degenerate where t % 5 is 0 (collinear) or 3 (repeated
  // index): 20001 + 20000 of them.
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0};
  std::vector<std::uint32_t> tris;
  const std::size_t n = 100003;
  std::size_t expected = 0;
  for (std::size_t t = 0; t < n; ++t) {
    switch (t % 5) {
      case 0: tris.insert(tris.end(), {0, 1, 3}); ++expected; break;
      case 3: tris.insert(tris.end(), {2, 0, 2}); ++expected; break;
      default: tris.insert(tris.end(), {0, 1, 2}); break;
    }
  }
  ASSERT_EQ(expected, 40001u);
  EXPECT_EQ(count_degenerate_triangles(p, tris), expected);
}

TEST(UsableNormal, FiniteAndNotZero) {
  const auto usable = [](float x, float y, float z) {
    const float n[3] = {x, y, z};
    return usable_normal(n);
  };
  EXPECT_TRUE(usable(0, 0, 1));
  EXPECT_TRUE(usable(-1, 0, 0));
  EXPECT_TRUE(usable(3, 4, 12));  // need not be unit
  EXPECT_TRUE(usable(std::numeric_limits<float>::denorm_min(), 0, 0));
  EXPECT_TRUE(usable(std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), 0));
  EXPECT_FALSE(usable(0, 0, 0));
  EXPECT_FALSE(usable(-0.0f, 0.0f, -0.0f));  // -0 is zero
  EXPECT_FALSE(usable(kNaN, 0, 1));
  EXPECT_FALSE(usable(0, kNaN, 0));
  EXPECT_FALSE(usable(0, 1, kNaN));
  EXPECT_FALSE(usable(kInf, 0, 0));
  EXPECT_FALSE(usable(0, -kInf, 0));
  EXPECT_FALSE(usable(1, 1, kInf));
}

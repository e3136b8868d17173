// tests/openmesh/test_openmesh_conversions.cpp: the conversions
// bake_openmesh makes between OpenMesh's types and litbake's arrays
// (litbake/openmesh.h, openmesh_detail): color_to_rgba, rgba_to_color and
// float3_array, for each kind of OpenMesh colour and point, with values
// worked out by hand (c / 255 for a byte, round(255 c) for a float).
#include <litbake/openmesh.h>

#include <OpenMesh/Core/Geometry/VectorT.hh>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace {

using namespace litbake;
using namespace litbake::openmesh_detail;

std::vector<float> rgba_of(const float* p) { return {p[0], p[1], p[2], p[3]}; }

}  // namespace

TEST(OpenMeshConversions, ByteColoursToRgba) {
  float rgba[4] = {-1, -1, -1, -1};
  color_to_rgba(OpenMesh::Vec3uc(0, 51, 255), rgba);
  EXPECT_EQ(rgba_of(rgba), (std::vector<float>{0.0f, 0.2f, 1.0f, 1.0f}));  // 3 channels: opaque
  color_to_rgba(OpenMesh::Vec4uc(255, 204, 0, 51), rgba);
  EXPECT_EQ(rgba_of(rgba), (std::vector<float>{1.0f, 0.8f, 0.0f, 0.2f}));
  // 128 / 255, the float nearest to it.
  color_to_rgba(OpenMesh::Vec4uc(128, 128, 128, 128), rgba);
  EXPECT_EQ(rgba[0], float(128.0 / 255.0));
  EXPECT_EQ(rgba[3], float(128.0 / 255.0));
}

TEST(OpenMeshConversions, FloatColoursToRgbaAsTheyAre) {
  float rgba[4] = {-1, -1, -1, -1};
  color_to_rgba(OpenMesh::Vec3f(0.25f, 1.5f, -0.125f), rgba);  // beyond [0, 1]: kept
  EXPECT_EQ(rgba_of(rgba), (std::vector<float>{0.25f, 1.5f, -0.125f, 1.0f}));
  color_to_rgba(OpenMesh::Vec4f(0.1f, 0.2f, 0.3f, 0.4f), rgba);
  EXPECT_EQ(rgba_of(rgba), (std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}));
  // Doubles are rounded to the nearest float.
  color_to_rgba(OpenMesh::Vec4d(0.1, 1.0 / 3.0, 0.0, 1.0), rgba);
  EXPECT_EQ(rgba_of(rgba), (std::vector<float>{0.1f, 1.0f / 3.0f, 0.0f, 1.0f}));
}

TEST(OpenMeshConversions, RgbaToByteColoursQuantizes) {
  // round(255 c) after clamping to [0, 1], halves up; NaN is 0.
  const float rgba[4] = {0.5f, 0.2f, 1.0f, 0.75f};
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec3uc>(rgba), OpenMesh::Vec3uc(128, 51, 255));  // alpha dropped
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec4uc>(rgba), OpenMesh::Vec4uc(128, 51, 255, 191));
  const float out_of_range[4] = {-0.5f, 2.0f, std::nanf(""), std::numeric_limits<float>::infinity()};
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec4uc>(out_of_range), OpenMesh::Vec4uc(0, 255, 0, 255));
  const float steps[4] = {1.0f / 255.0f, 254.0f / 255.0f, 0.499f / 255.0f, 0.501f / 255.0f};
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec4uc>(steps), OpenMesh::Vec4uc(1, 254, 0, 1));
}

TEST(OpenMeshConversions, RgbaToFloatColoursAsTheyAre) {
  const float rgba[4] = {0.1f, 1.5f, -0.25f, 0.5f};
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec3f>(rgba), OpenMesh::Vec3f(0.1f, 1.5f, -0.25f));
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec4f>(rgba), OpenMesh::Vec4f(0.1f, 1.5f, -0.25f, 0.5f));
  EXPECT_EQ(rgba_to_color<OpenMesh::Vec4d>(rgba), OpenMesh::Vec4d(double(0.1f), 1.5, -0.25, 0.5));
}

TEST(OpenMeshConversions, ByteColoursRoundTrip) {
  // Every byte read as a float and quantized again is itself.
  for (int c = 0; c < 256; ++c) {
    const auto b = static_cast<unsigned char>(c);
    float rgba[4];
    color_to_rgba(OpenMesh::Vec4uc(b, b, b, b), rgba);
    EXPECT_EQ(rgba_to_color<OpenMesh::Vec4uc>(rgba), OpenMesh::Vec4uc(b, b, b, b)) << c;
  }
}

TEST(OpenMeshConversions, Float3ArrayBorrowsVec3fAndConvertsTheRest) {
  const std::vector<OpenMesh::Vec3f> points = {{1, 2, 3}, {-4.5f, 5, 6}};
  std::vector<float> copy = {42.0f};
  const float* p = float3_array(points.data(), points.size(), copy);
  EXPECT_EQ(static_cast<const void*>(p), static_cast<const void*>(points.data()));  // borrowed, nothing copied
  EXPECT_EQ(copy, std::vector<float>{42.0f});
  EXPECT_EQ(std::vector<float>(p, p + 6), (std::vector<float>{1, 2, 3, -4.5f, 5, 6}));

  const std::vector<OpenMesh::Vec3d> doubles = {{0.1, 1e30, -2.0}, {1.0 / 3.0, 0.0, 7.0}};
  const float* q = float3_array(doubles.data(), doubles.size(), copy);
  EXPECT_EQ(q, copy.data());
  ASSERT_EQ(copy.size(), 6u);
  // Each double rounded to the nearest float.
  EXPECT_EQ(copy, (std::vector<float>{0.1f, 1e30f, -2.0f, 1.0f / 3.0f, 0.0f, 7.0f}));

  const std::vector<OpenMesh::Vec3i> ints = {{1, -2, 16777217}};
  float3_array(ints.data(), ints.size(), copy);
  EXPECT_EQ(copy, (std::vector<float>{1.0f, -2.0f, 16777216.0f}));  // 2^24 + 1 rounds to even

  EXPECT_EQ(float3_array(doubles.data(), 0, copy), copy.data());
  EXPECT_TRUE(copy.empty());
}

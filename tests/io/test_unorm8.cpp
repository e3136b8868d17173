// tests/io/test_unorm8.cpp: unorm8_to_float (litbake/mesh.h), the one way an
// 8-bit colour channel becomes a float. For every byte c the float is the
// one nearest to c / 255 (checked exactly: 255 times a float is exact in
// double), and the PLY reader gives those floats for a file's 8-bit colours.
#include <litbake/lighting.h>
#include <litbake/mesh.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

namespace {

using namespace litbake;

// |255 f - c|: the distance of f from c / 255, times 255, exact in double
// (a float has 24 significant bits, 255 eight).
double error255(float f, int c) { return std::fabs(255.0 * double(f) - double(c)); }

}  // namespace

TEST(Unorm8ToFloat, EveryByteIsTheNearestFloatToItsFraction) {
  const float inf = std::numeric_limits<float>::infinity();
  for (int c = 0; c < 256; ++c) {
    const float f = unorm8_to_float(static_cast<unsigned char>(c));
    EXPECT_LT(error255(f, c), error255(std::nextafter(f, inf), c)) << c;
    EXPECT_LT(error255(f, c), error255(std::nextafter(f, -inf), c)) << c;
  }
  EXPECT_EQ(unorm8_to_float(0), 0.0f);
  EXPECT_EQ(unorm8_to_float(255), 1.0f);
  EXPECT_EQ(unorm8_to_float(51), 0.2f);   // 51 / 255 = 1 / 5
  EXPECT_EQ(unorm8_to_float(85), 1.0f / 3.0f);
  EXPECT_EQ(unorm8_to_float(170), 2.0f / 3.0f);
  EXPECT_EQ(unorm8_to_float(204), 0.8f);
}

TEST(Unorm8ToFloat, EveryByteQuantizesBackToItself) {
  // What an 8-bit writer writes (quantize_unorm8, lighting.h) for a colour
  // read from 8 bits is the byte read.
  for (int c = 0; c < 256; ++c)
    EXPECT_EQ(quantize_unorm8(unorm8_to_float(static_cast<unsigned char>(c))), c) << c;
}

TEST(Unorm8ToFloat, ThePlyReaderReadsEightBitColoursSo) {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 256\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int c = 0; c < 256; ++c)
    ply += std::to_string(c) + " " + std::to_string(c % 2) + " 0 " + std::to_string(c) + " " +
           std::to_string(255 - c) + " " + std::to_string((c * 7) % 256) + " " + std::to_string(c) + "\n";
  ply += "3 0 1 2\n";
  litbake::test::TestDir d("unorm8-ply");
  {
    std::ofstream f(d / "ramp.ply", std::ios::binary);
    f << ply;
  }
  Mesh m;
  Warnings w;
  const Status s = load_mesh(d / "ramp.ply", m, w);
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_EQ(m.colors.size(), 4u * 256u);
  for (int c = 0; c < 256; ++c) {
    const float* rgba = &m.colors[4 * std::size_t(c)];
    EXPECT_EQ(rgba[0], unorm8_to_float(static_cast<unsigned char>(c))) << c;
    EXPECT_EQ(rgba[1], unorm8_to_float(static_cast<unsigned char>(255 - c))) << c;
    EXPECT_EQ(rgba[2], unorm8_to_float(static_cast<unsigned char>((c * 7) % 256))) << c;
    EXPECT_EQ(rgba[3], unorm8_to_float(static_cast<unsigned char>(c))) << c;
  }
}

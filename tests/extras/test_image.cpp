// tests/extras/test_image.cpp: encode_png and blit (litbake/image.h).
// encode_png's bytes are read back two ways: their chunks by hand (PNG
// specification, ISO/IEC 15948: the signature, IHDR's fields, an sRGB chunk
// before the image data, IEND last, every chunk's CRC-32 computed here) and
// their pixels by libpng, through read_png. blit's results are worked out
// pixel by pixel.
#include <litbake/image.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace litbake;

std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

// CRC-32 of the PNG specification (ISO 3309, polynomial 0xEDB88320 reflected),
// over a chunk's type and data.
std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xffffffffu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

struct Chunk {
  std::string type;
  std::vector<std::uint8_t> data;
};

// The chunks after the signature; fails the test where the structure or a
// CRC is wrong.
std::vector<Chunk> chunks(const std::vector<std::uint8_t>& png) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<Chunk> out;
  EXPECT_GE(png.size(), 8u);
  if (png.size() < 8 || !std::equal(kSignature, kSignature + 8, png.begin())) {
    ADD_FAILURE() << "no PNG signature";
    return out;
  }
  std::size_t at = 8;
  while (at + 12 <= png.size()) {
    const std::uint32_t length = be32(&png[at]);
    if (at + 12 + length > png.size()) break;
    Chunk c;
    c.type.assign(reinterpret_cast<const char*>(&png[at + 4]), 4);
    c.data.assign(png.begin() + std::ptrdiff_t(at + 8), png.begin() + std::ptrdiff_t(at + 8 + length));
    EXPECT_EQ(be32(&png[at + 8 + length]), crc32(&png[at + 4], 4 + length)) << "CRC of " << c.type;
    out.push_back(std::move(c));
    at += 12 + length;
  }
  EXPECT_EQ(at, png.size()) << "bytes after the last chunk";
  return out;
}

// The PNG's pixels as libpng reads them (read_png, from a file).
Image decode(const std::vector<std::uint8_t>& png, const litbake::test::TestDir& d) {
  const std::string path = d / "decoded.png";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  }
  Image img;
  const Status s = read_png(path, img);
  EXPECT_TRUE(s.ok) << s.message;
  return img;
}

// A 5 x 3 image whose every pixel differs, with the alpha given.
Image gradient(std::uint8_t alpha_of_last) {
  Image img(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = std::uint8_t(50 * x + y);
      p[1] = std::uint8_t(80 * y + x);
      p[2] = std::uint8_t(255 - 17 * (x + 5 * y));
      p[3] = 255;
    }
  img.at(4, 2)[3] = alpha_of_last;
  return img;
}

void expect_header(const std::vector<Chunk>& c, int width, int height, int color_type) {
  ASSERT_GE(c.size(), 3u);
  ASSERT_EQ(c.front().type, "IHDR");
  ASSERT_EQ(c.front().data.size(), 13u);
  const std::uint8_t* h = c.front().data.data();
  EXPECT_EQ(be32(h), std::uint32_t(width));
  EXPECT_EQ(be32(h + 4), std::uint32_t(height));
  EXPECT_EQ(h[8], 8);           // bit depth
  EXPECT_EQ(h[9], color_type);  // 2: RGB, 6: RGBA
  EXPECT_EQ(h[10], 0);          // deflate
  EXPECT_EQ(h[11], 0);          // adaptive filtering
  EXPECT_EQ(h[12], 0);          // not interlaced
  EXPECT_EQ(c.back().type, "IEND");
  EXPECT_TRUE(c.back().data.empty());
  // sRGB (rendering intent 0, perceptual) before the first IDAT.
  std::size_t srgb = c.size(), idat = c.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].type == "sRGB" && srgb == c.size()) srgb = i;
    if (c[i].type == "IDAT" && idat == c.size()) idat = i;
  }
  ASSERT_LT(srgb, c.size()) << "no sRGB chunk";
  ASSERT_LT(idat, c.size()) << "no IDAT chunk";
  EXPECT_LT(srgb, idat);
  ASSERT_EQ(c[srgb].data.size(), 1u);
  EXPECT_EQ(c[srgb].data[0], 0);
}

}  // namespace

TEST(EncodePng, TranslucentImageIsRgbaWithEveryPixel) {
  litbake::test::TestDir d("encode-png-rgba");
  const Image img = gradient(128);
  std::vector<std::uint8_t> png = {1, 2, 3};  // replaced, not appended to
  const Status s = encode_png(img, png);
  ASSERT_TRUE(s.ok) << s.message;
  expect_header(chunks(png), 5, 3, 6);
  const Image back = decode(png, d);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.rgba, img.rgba);
}

TEST(EncodePng, OpaqueImageIsRgbWithEveryPixel) {
  litbake::test::TestDir d("encode-png-rgb");
  const Image img = gradient(255);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(encode_png(img, png).ok);
  expect_header(chunks(png), 5, 3, 2);
  EXPECT_EQ(decode(png, d).rgba, img.rgba);  // alpha 255 again where the file has none
  // A fully transparent pixel keeps its colour.
  Image clear = gradient(0);
  ASSERT_TRUE(encode_png(clear, png).ok);
  expect_header(chunks(png), 5, 3, 6);
  EXPECT_EQ(decode(png, d).rgba, clear.rgba);
}

TEST(EncodePng, OnePixelAndAWideRow) {
  litbake::test::TestDir d("encode-png-sizes");
  Image dot(1, 1, 0x0a141e28u);  // R 10, G 20, B 30, A 40
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(encode_png(dot, png).ok);
  expect_header(chunks(png), 1, 1, 6);
  EXPECT_EQ(decode(png, d).rgba, (std::vector<std::uint8_t>{10, 20, 30, 40}));
  Image row(1000, 1, 0xff8000ffu);
  row.at(999, 0)[2] = 7;
  ASSERT_TRUE(encode_png(row, png).ok);
  expect_header(chunks(png), 1000, 1, 2);
  EXPECT_EQ(decode(png, d).rgba, row.rgba);
}

TEST(EncodePng, TheBytesWritePngWrites) {
  litbake::test::TestDir d("encode-png-file");
  const Image img = gradient(200);
  std::vector<std::uint8_t> png;
  ASSERT_TRUE(encode_png(img, png).ok);
  ASSERT_TRUE(write_png(d / "w.png", img).ok);
  const std::string file = litbake::test::slurp(d / "w.png");
  EXPECT_EQ(file, std::string(png.begin(), png.end()));
}

TEST(EncodePng, ImagesWithoutPixelsOrWithTheWrongSizeAreRefused) {
  std::vector<std::uint8_t> png = {1, 2, 3};
  Status s = encode_png(Image{}, png);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.message, "internal: bad image size");
  EXPECT_TRUE(png.empty());
  Image wrong(4, 4);
  wrong.rgba.pop_back();
  EXPECT_FALSE(encode_png(wrong, png).ok);
  Image zero_wide(0, 3);
  EXPECT_FALSE(encode_png(zero_wide, png).ok);
  Image negative;
  negative.width = -2;
  negative.height = -2;
  negative.rgba.resize(16);
  EXPECT_FALSE(encode_png(negative, png).ok);
}

// ---------------------------------------------------------------------------
// blit

namespace {

// A w x h image whose pixel (x, y) is (base + x, base + 10 y, base, alpha).
Image numbered(int w, int h, int base, std::uint8_t alpha = 255) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = std::uint8_t(base + x);
      p[1] = std::uint8_t(base + 10 * y);
      p[2] = std::uint8_t(base);
      p[3] = alpha;
    }
  return img;
}

std::array<std::uint8_t, 4> px(const Image& img, int x, int y) {
  const std::uint8_t* p = img.at(x, y);
  return {p[0], p[1], p[2], p[3]};
}

}  // namespace

TEST(Blit, CopiesInsideTheDestination) {
  const Image src = numbered(2, 2, 100, 7);  // alpha 7 is copied, not blended
  Image dst = numbered(4, 3, 0);
  const Image before = dst;
  blit(src, dst, 1, 1);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const bool covered = x >= 1 && x <= 2 && y >= 1 && y <= 2;
      const std::array<std::uint8_t, 4> want = covered ? px(src, x - 1, y - 1) : px(before, x, y);
      EXPECT_EQ(px(dst, x, y), want) << x << "," << y;
    }
  EXPECT_EQ(px(dst, 1, 1), (std::array<std::uint8_t, 4>{100, 100, 100, 7}));
  EXPECT_EQ(px(dst, 2, 2), (std::array<std::uint8_t, 4>{101, 110, 100, 7}));
}

TEST(Blit, ClipsAtEverySide) {
  const Image src = numbered(3, 3, 100);
  // Top-left: only src (1..2, 1..2) lands, at dst (0..1, 0..1).
  Image dst = numbered(4, 4, 0);
  Image before = dst;
  blit(src, dst, -1, -1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(px(dst, x, y), x <= 1 && y <= 1 ? px(src, x + 1, y + 1) : px(before, x, y)) << x << "," << y;
  // Bottom-right: src (0, 0) only, at dst (3, 3).
  dst = before;
  blit(src, dst, 3, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      EXPECT_EQ(px(dst, x, y), x == 3 && y == 3 ? px(src, 0, 0) : px(before, x, y)) << x << "," << y;
  // Entirely outside, on each side: nothing changes.
  const std::pair<int, int> outside[] = {{4, 0}, {0, 4}, {-3, 0}, {0, -3}, {100, -100}};
  for (const auto& [x0, y0] : outside) {
    dst = before;
    blit(src, dst, x0, y0);
    EXPECT_EQ(dst.rgba, before.rgba) << x0 << "," << y0;
  }
  // A source larger than the destination covers it with its middle.
  const Image big = numbered(10, 10, 50);
  dst = before;
  blit(big, dst, -3, -5);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_EQ(px(dst, x, y), px(big, x + 3, y + 5)) << x << "," << y;
  // An empty source or destination: nothing to copy.
  Image empty;
  dst = before;
  blit(empty, dst, 0, 0);
  EXPECT_EQ(dst.rgba, before.rgba);
  blit(src, empty, 0, 0);
  EXPECT_TRUE(empty.rgba.empty());
}

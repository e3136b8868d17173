// The texture sampler (texture.h): images decoded from hand-made PNG bytes
// (support/handmade_png.h) and libjpeg-encoded JPEGs, hostile images, glTF's
// sampler rules on a 2x2 image with texels computed by hand, the
// KHR_texture_transform matrix against the extension's README example and
// the Khronos TextureTransformTest asset's markers, and sample_textures on
// small meshes.
#include <litbake/gltf.h>
#include <litbake/texture.h>

#include "support/handmade_png.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <jpeglib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

namespace {

using litbake::BakedMesh;
using litbake::MaterialTexture;
using litbake::NamedMaterial;
using litbake::TextureImage;
using litbake::TextureLimits;
using litbake::TextureWrap;
using litbake::Warnings;
using litbake::test::handmade_png;
using litbake::test::PngChunk;
using litbake::test::TestDir;
using Bytes = std::vector<std::uint8_t>;

// IEC 61966-2-1, written out here rather than taken from gltf.h.
double srgb_decode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double srgb_encode(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }

// The 2x2 image of the sampling tests, top row first:
//   top:    A red (255, 0, 0, 255)    B green (0, 255, 0, 255)
//   bottom: C blue (0, 0, 255, 255)   D white, transparent (255, 255, 255, 0)
// so that in OpenGL's coordinates C is at (0.25, 0.25) and B at (0.75, 0.75).
const Bytes kQuad = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 0};

TextureImage quad_image() {
  TextureImage im;
  EXPECT_TRUE(litbake::decode_image(handmade_png(2, 2, 6, 8, kQuad), im));
  return im;
}

MaterialTexture sampler(TextureWrap wrap, bool nearest = false) {
  MaterialTexture t;
  t.wrap_s = t.wrap_t = wrap;
  t.nearest = nearest;
  return t;
}

// Texel k of kQuad (0 A, 1 B, 2 C, 3 D) in [0, 1].
glm::dvec4 texel(int k) {
  return glm::dvec4(kQuad[4 * k], kQuad[4 * k + 1], kQuad[4 * k + 2], kQuad[4 * k + 3]) / 255.0;
}

// Bilinear by hand: RGB decoded, weighted, encoded; alpha weighted.
glm::dvec4 blend(const std::vector<std::pair<int, double>>& weights) {
  glm::dvec4 sum(0.0);
  for (const auto& [k, w] : weights) {
    const glm::dvec4 t = texel(k);
    sum += w * glm::dvec4(srgb_decode(t.r), srgb_decode(t.g), srgb_decode(t.b), t.a);
  }
  return {srgb_encode(sum.r), srgb_encode(sum.g), srgb_encode(sum.b), sum.a};
}

// The float results carry the float rounding of the sRGB formulas (about
// 1e-7); 1e-6 is far below an 8-bit step (0.0039).
void expect_rgba(const glm::vec4& got, const glm::dvec4& want, const char* what) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1e-6) << what << ", channel " << c;
}

// ---------------------------------------------------------------------------
// Decoding.

TEST(TextureDecode, PngRgbaKeepsTheTexelsTopRowFirst) {
  TextureImage im;
  ASSERT_TRUE(litbake::decode_image(handmade_png(2, 2, 6, 8, kQuad), im));
  EXPECT_EQ(im.width, 2);
  EXPECT_EQ(im.height, 2);
  EXPECT_EQ(im.bits, 8);
  EXPECT_EQ(im.texels8, kQuad);
  EXPECT_FLOAT_EQ(im.channel(1, 1, 3), 0.0f);
  EXPECT_FLOAT_EQ(im.channel(0, 1, 2), 1.0f);
}

TEST(TextureDecode, EveryPngColourTypeBecomesRgba) {
  TextureImage im;
  // Grey 8-bit: (g, g, g, 255).
  ASSERT_TRUE(litbake::decode_image(handmade_png(2, 1, 0, 8, {10, 200}), im));
  EXPECT_EQ(im.texels8, (Bytes{10, 10, 10, 255, 200, 200, 200, 255}));
  // Grey + alpha.
  ASSERT_TRUE(litbake::decode_image(handmade_png(1, 1, 4, 8, {77, 33}), im));
  EXPECT_EQ(im.texels8, (Bytes{77, 77, 77, 33}));
  // RGB: alpha 255.
  ASSERT_TRUE(litbake::decode_image(handmade_png(1, 1, 2, 8, {1, 2, 3}), im));
  EXPECT_EQ(im.texels8, (Bytes{1, 2, 3, 255}));
  // Palette, 4 bits an index, with tRNS giving entry 1 alpha 128.
  const std::vector<PngChunk> plte = {{"PLTE", {9, 8, 7, 100, 150, 200}}, {"tRNS", {255, 128}}};
  ASSERT_TRUE(litbake::decode_image(handmade_png(2, 1, 3, 4, {0x01}, plte), im));  // indices 0, 1
  EXPECT_EQ(im.texels8, (Bytes{9, 8, 7, 255, 100, 150, 200, 128}));
  // Grey, 1 bit: 0 -> 0, 1 -> 255 (bits 1 0 1 from the top bit).
  ASSERT_TRUE(litbake::decode_image(handmade_png(3, 1, 0, 1, {0xa0}), im));
  EXPECT_EQ(im.texels8, (Bytes{255, 255, 255, 255, 0, 0, 0, 255, 255, 255, 255, 255}));
}

TEST(TextureDecode, InterlacedPng) {
  // Adam7 on 2x2 (PNG specification section 8.2): pass 1 holds (0, 0),
  // pass 6 (1, 0), pass 7 the second row; passes 2 to 5 are empty. Each
  // pass's scanlines start with their filter byte.
  Bytes raw = {0, 255, 0, 0, 255,                     // pass 1: A
               0, 0, 255, 0, 255,                     // pass 6: B
               0, 0, 0, 255, 255, 255, 255, 255, 0};  // pass 7: C D
  TextureImage im;
  ASSERT_TRUE(litbake::decode_image(litbake::test::handmade_png_filtered(2, 2, 6, 8, 1, raw), im));
  EXPECT_EQ(im.texels8, kQuad);
}

TEST(TextureDecode, SixteenBitPngKeepsSixteenBits) {
  TextureImage im;
  // RGB 16-bit, big endian in the file: 0x0102 0x8000 0xffff.
  ASSERT_TRUE(litbake::decode_image(handmade_png(1, 1, 2, 16, {0x01, 0x02, 0x80, 0x00, 0xff, 0xff}), im));
  EXPECT_EQ(im.bits, 16);
  EXPECT_TRUE(im.texels8.empty());
  EXPECT_EQ(im.texels16, (std::vector<std::uint16_t>{0x0102, 0x8000, 0xffff, 0xffff}));
  EXPECT_FLOAT_EQ(im.channel(0, 0, 1), float(0x8000) / 65535.0f);
}

TEST(TextureDecode, ColourSpaceChunksAreIgnored) {
  // gAMA 1.0 (100000) and an sRGB chunk: glTF 2.0 section 3.8.2 says such
  // information must be ignored; the texels stay as stored.
  const std::vector<PngChunk> chunks = {{"gAMA", {0x00, 0x01, 0x86, 0xa0}}};
  TextureImage im;
  ASSERT_TRUE(litbake::decode_image(handmade_png(1, 1, 2, 8, {128, 64, 32}, chunks), im));
  EXPECT_EQ(im.texels8, (Bytes{128, 64, 32, 255}));
}

// A JPEG of `w` x `h` with `components` (1 or 3) from libjpeg's encoder.
Bytes encode_jpeg(int w, int h, int components, const Bytes& samples, int quality, bool progressive) {
  jpeg_compress_struct c{};
  jpeg_error_mgr err{};
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  unsigned char* out = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&c, &out, &size);
  c.image_width = JDIMENSION(w);
  c.image_height = JDIMENSION(h);
  c.input_components = components;
  c.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_set_quality(&c, quality, TRUE);
  if (progressive) jpeg_simple_progression(&c);
  jpeg_start_compress(&c, TRUE);
  while (c.next_scanline < c.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(&samples[std::size_t(c.next_scanline) * std::size_t(w * components)]);
    jpeg_write_scanlines(&c, &row, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  Bytes bytes(out, out + size);
  std::free(out);
  return bytes;
}

TEST(TextureDecode, JpegDecodesToRgba) {
  // A uniform 16x16 colour at quality 100: JPEG's DC terms carry it to
  // within 2 steps (colour conversion and quantization rounding).
  Bytes rgb;
  for (int i = 0; i < 256; ++i) rgb.insert(rgb.end(), {200, 100, 50});
  TextureImage im;
  ASSERT_TRUE(litbake::decode_image(encode_jpeg(16, 16, 3, rgb, 100, false), im));
  ASSERT_EQ(im.width, 16);
  ASSERT_EQ(im.height, 16);
  EXPECT_EQ(im.bits, 8);
  for (int i = 0; i < 256; ++i) {
    EXPECT_NEAR(im.texels8[4 * i], 200, 2);
    EXPECT_NEAR(im.texels8[4 * i + 1], 100, 2);
    EXPECT_NEAR(im.texels8[4 * i + 2], 50, 2);
    EXPECT_EQ(im.texels8[4 * i + 3], 255);
  }
  // Greyscale: R = G = B exactly.
  const Bytes grey(64, 90);
  ASSERT_TRUE(litbake::decode_image(encode_jpeg(8, 8, 1, grey, 100, true), im));
  for (int i = 0; i < 64; ++i) {
    EXPECT_NEAR(im.texels8[4 * i], 90, 1);
    EXPECT_EQ(im.texels8[4 * i], im.texels8[4 * i + 1]);
    EXPECT_EQ(im.texels8[4 * i], im.texels8[4 * i + 2]);
  }
}

// ---------------------------------------------------------------------------
// Hostile images: one line each, nothing decoded.

std::string decode_error(const Bytes& bytes, const TextureLimits& limits = {}) {
  TextureImage im;
  const litbake::Status s = litbake::decode_image(bytes, im, limits);
  EXPECT_FALSE(s);
  EXPECT_EQ(im.width, 0);
  EXPECT_TRUE(im.texels8.empty() && im.texels16.empty());
  EXPECT_EQ(s.message.find('\n'), std::string::npos) << s.message;
  return s.message;
}

TEST(TextureDecode, WrongMagicNamesTheFirstBytes) {
  EXPECT_EQ(decode_error({'G', 'I', 'F', '8', '9', 'a'}), "not a PNG or JPEG image (it starts with 47 49 46 38)");
  EXPECT_EQ(decode_error({}), "not a PNG or JPEG image (it is empty)");
}

TEST(TextureDecode, TruncatedPngAndJpegFailAtEveryLength) {
  const Bytes png = handmade_png(4, 4, 6, 8, Bytes(64, 7));
  for (std::size_t n = 8; n < png.size() - 12; ++n) {  // the last 12 bytes are IEND, which libpng does not read
    const std::string m = decode_error(Bytes(png.begin(), png.begin() + std::ptrdiff_t(n)));
    EXPECT_EQ(m.rfind("PNG: ", 0), 0u) << n << ": " << m;
  }
  Bytes rgb(3 * 16 * 16, 0);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = std::uint8_t(i * 37);
  const Bytes jpeg = encode_jpeg(16, 16, 3, rgb, 90, false);
  for (std::size_t n = 3; n + 2 < jpeg.size(); n += 7) {  // the last two bytes are EOI
    const std::string m = decode_error(Bytes(jpeg.begin(), jpeg.begin() + std::ptrdiff_t(n)));
    EXPECT_EQ(m.rfind("JPEG: ", 0), 0u) << n << ": " << m;
  }
  EXPECT_EQ(decode_error(Bytes(jpeg.begin(), jpeg.end() - 40)), "JPEG: Premature end of JPEG file");
}

TEST(TextureDecode, DamagedPngCrcFails) {
  Bytes png = handmade_png(2, 2, 6, 8, kQuad);
  png[png.size() - 20] ^= 0x55;  // inside IDAT's data
  EXPECT_EQ(decode_error(png).rfind("PNG: ", 0), 0u);
}

TEST(TextureDecode, HugeDimensionsAreRefusedBeforeDecoding) {
  // 40000 x 40000 in a 100-byte file: refused from the header, nothing allocated.
  using litbake::test::handmade_png_header;
  EXPECT_EQ(decode_error(handmade_png_header(40000, 40000, 6, 8)),
            "PNG: 40000 x 40000 texels exceed the limit of 32768 a side");
  // Within the side limit, beyond the bytes: 20000 x 20000 x 4 bytes = 1525.9 MiB.
  EXPECT_EQ(decode_error(handmade_png_header(20000, 20000, 2, 8)),
            "PNG: 20000 x 20000 texels need 1525 MiB decoded, beyond the limit of 1024 MiB");
  // A 16-bit image counts 8 bytes a texel: 3 x 3 of them are 72 bytes.
  TextureLimits small;
  small.max_bytes = 64;
  EXPECT_EQ(decode_error(handmade_png(3, 3, 2, 16, {}), small),
            "PNG: 3 x 3 texels need 72 bytes decoded, beyond the limit of 64 bytes");
  EXPECT_EQ(decode_error(handmade_png_header(0, 5, 2, 8)).rfind("PNG: ", 0), 0u);  // libpng refuses width 0
  // A JPEG's header: 16x16 with its SOF0 height and width patched to 65000.
  Bytes rgb(3 * 16 * 16, 128);
  Bytes jpeg = encode_jpeg(16, 16, 3, rgb, 90, false);
  for (std::size_t i = 0; i + 8 < jpeg.size(); ++i)
    if (jpeg[i] == 0xff && jpeg[i + 1] == 0xc0) {  // SOF0: length(2) precision(1) height(2) width(2)
      jpeg[i + 5] = jpeg[i + 7] = 0xfd;
      jpeg[i + 6] = jpeg[i + 8] = 0xe8;
      break;
    }
  EXPECT_EQ(decode_error(jpeg), "JPEG: 65000 x 65000 texels exceed the limit of 32768 a side");
}

TEST(TextureDecode, ProgressiveScansAreBounded) {
  Bytes rgb(3 * 8 * 8, 60);
  const Bytes jpeg = encode_jpeg(8, 8, 3, rgb, 90, true);  // jpeg_simple_progression: 10 scans for colour
  TextureImage im;
  ASSERT_TRUE(litbake::decode_image(jpeg, im));
  TextureLimits limits;
  limits.max_jpeg_scans = 3;
  EXPECT_EQ(decode_error(jpeg, limits), "JPEG: more than 3 progressive scans");
}

TEST(TextureDecode, DecodeTextureNamesTheImage) {
  TestDir d("texture");
  MaterialTexture t;
  t.image = d / "missing.png";
  TextureImage im;
  litbake::Status s = litbake::decode_texture(t, im);
  EXPECT_FALSE(s);
  EXPECT_EQ(s.message.rfind("texture " + t.image + ": ", 0), 0u) << s.message;
  t.image = d.path.string();
  s = litbake::decode_texture(t, im);
  EXPECT_EQ(s.message, "texture " + t.image + ": is a directory");
  {
    std::ofstream(d / "bad.png", std::ios::binary) << "GIF89a";
  }
  t.image = d / "bad.png";
  s = litbake::decode_texture(t, im);
  EXPECT_EQ(s.message, "texture " + t.image + ": not a PNG or JPEG image (it starts with 47 49 46 38)");
  t.image.clear();
  t.embedded = std::make_shared<const Bytes>(Bytes{1, 2});
  t.mime = "image/png";
  s = litbake::decode_texture(t, im);
  EXPECT_EQ(s.message, "embedded texture (image/png, 2 bytes): not a PNG or JPEG image (it starts with 01 02)");
  t.embedded = std::make_shared<const Bytes>(handmade_png(2, 2, 6, 8, kQuad));
  ASSERT_TRUE(litbake::decode_texture(t, im));
  EXPECT_EQ(im.texels8, kQuad);
}

// ---------------------------------------------------------------------------
// Sampling the 2x2 image.

TEST(TextureSample, NearestReadsTheTexelAtEachCentre) {
  const TextureImage im = quad_image();
  const MaterialTexture t = sampler(TextureWrap::repeat, true);
  // OpenGL's v = 0 is the bottom row: C and D.
  EXPECT_EQ(litbake::sample_texture(im, t, {0.25f, 0.75f}), glm::vec4(texel(0)));  // A
  EXPECT_EQ(litbake::sample_texture(im, t, {0.75f, 0.75f}), glm::vec4(texel(1)));  // B
  EXPECT_EQ(litbake::sample_texture(im, t, {0.25f, 0.25f}), glm::vec4(texel(2)));  // C
  EXPECT_EQ(litbake::sample_texture(im, t, {0.75f, 0.25f}), glm::vec4(texel(3)));  // D
  // Anywhere in a texel's square: (0.01, 0.49) is C's; (0.5, 0.5) starts B's.
  EXPECT_EQ(litbake::sample_texture(im, t, {0.01f, 0.49f}), glm::vec4(texel(2)));
  EXPECT_EQ(litbake::sample_texture(im, t, {0.5f, 0.5f}), glm::vec4(texel(1)));
}

TEST(TextureSample, LinearAtCentresIsTheTexel) {
  const TextureImage im = quad_image();
  for (TextureWrap w : {TextureWrap::repeat, TextureWrap::clamp_to_edge, TextureWrap::mirrored_repeat}) {
    const MaterialTexture t = sampler(w);
    expect_rgba(litbake::sample_texture(im, t, {0.25f, 0.75f}), texel(0), "A");
    expect_rgba(litbake::sample_texture(im, t, {0.75f, 0.25f}), texel(3), "D");
  }
}

TEST(TextureSample, LinearWeightsAreTheFractionsBetweenCentres) {
  const TextureImage im = quad_image();
  const MaterialTexture t = sampler(TextureWrap::clamp_to_edge);
  // (0.375, 0.375): 0.25 of the way from C's centre towards D (x) and 0.25
  // towards A (y): C 0.75 * 0.75, D 0.25 * 0.75, A 0.75 * 0.25, B 0.25 * 0.25.
  expect_rgba(litbake::sample_texture(im, t, {0.375f, 0.375f}),
              blend({{2, 0.5625}, {3, 0.1875}, {0, 0.1875}, {1, 0.0625}}), "(0.375, 0.375)");
  // The centre of the image: each texel a quarter.
  expect_rgba(litbake::sample_texture(im, t, {0.5f, 0.5f}), blend({{0, 0.25}, {1, 0.25}, {2, 0.25}, {3, 0.25}}),
              "centre");
}

TEST(TextureSample, LinearInterpolatesInLinearLight) {
  // Halfway between blue C (0, 0, 1) and white D (1, 1, 1): red and green are
  // encode(0.5) = 0.7354 (display byte 187.5), not the display midpoint 0.5;
  // alpha, which is linear, is 0.5.
  const TextureImage im = quad_image();
  const glm::vec4 c = litbake::sample_texture(im, sampler(TextureWrap::clamp_to_edge), {0.5f, 0.25f});
  EXPECT_NEAR(c.r, 0.735357, 1e-6);
  EXPECT_NEAR(c.g, 0.735357, 1e-6);
  EXPECT_NEAR(c.b, 1.0, 1e-6);
  EXPECT_NEAR(c.a, 0.5, 1e-6);
}

TEST(TextureSample, WrapModesAtTheEdgeAndBeyond) {
  const TextureImage im = quad_image();
  const auto at = [&](TextureWrap w, float u, float v) { return litbake::sample_texture(im, sampler(w), {u, v}); };
  // u = 0 on the bottom row: halfway between texel -1 and texel 0.
  expect_rgba(at(TextureWrap::repeat, 0.0f, 0.25f), blend({{3, 0.5}, {2, 0.5}}), "repeat: D and C");
  expect_rgba(at(TextureWrap::clamp_to_edge, 0.0f, 0.25f), texel(2), "clamp: C");
  expect_rgba(at(TextureWrap::mirrored_repeat, 0.0f, 0.25f), texel(2), "mirror: C twice");
  // u = 1.25 (a quarter beyond the right edge, on D's row).
  expect_rgba(at(TextureWrap::repeat, 1.25f, 0.25f), texel(2), "repeat: as u = 0.25");
  expect_rgba(at(TextureWrap::clamp_to_edge, 1.25f, 0.25f), texel(3), "clamp: the edge texel D");
  expect_rgba(at(TextureWrap::mirrored_repeat, 1.25f, 0.25f), texel(3), "mirror: as u = 0.75");
  // u = 1.5: repeat reads as 0.5 (C and D), mirror as 0.5 too, clamp D.
  expect_rgba(at(TextureWrap::mirrored_repeat, 1.5f, 0.25f), blend({{2, 0.5}, {3, 0.5}}), "mirror 1.5");
  // u = -0.75 in mirrored repeat: as 0.75 (D); in repeat as 0.25 (C).
  expect_rgba(at(TextureWrap::mirrored_repeat, -0.75f, 0.25f), texel(3), "mirror -0.75");
  expect_rgba(at(TextureWrap::repeat, -0.75f, 0.25f), texel(2), "repeat -0.75");
  // v beyond the top: 1.25 mirrors to 0.75 (A's row); clamp keeps the top row.
  expect_rgba(at(TextureWrap::mirrored_repeat, 0.25f, 1.25f), texel(0), "mirror v 1.25");
  expect_rgba(at(TextureWrap::clamp_to_edge, 0.25f, 7.0f), texel(0), "clamp v 7");
  expect_rgba(at(TextureWrap::repeat, 0.25f, 1000001.25f), texel(2), "repeat far away");
  // Each axis its own mode: s clamps, t repeats.
  MaterialTexture mixed = sampler(TextureWrap::clamp_to_edge);
  mixed.wrap_t = TextureWrap::repeat;
  expect_rgba(litbake::sample_texture(im, mixed, {-3.0f, 0.0f}), blend({{0, 0.5}, {2, 0.5}}), "clamp s, repeat t");
}

TEST(TextureSample, NotFiniteCoordinatesReadAsZero) {
  const TextureImage im = quad_image();
  const MaterialTexture t = sampler(TextureWrap::clamp_to_edge, true);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  // A non-finite u reads as 0 (the left column); v = 0.25 is the bottom row: C.
  EXPECT_EQ(litbake::sample_texture(im, t, {nan, 0.25f}), glm::vec4(texel(2)));
  EXPECT_EQ(litbake::sample_texture(im, t, {inf, 0.25f}), glm::vec4(texel(2)));
  const glm::vec4 c = litbake::sample_texture(im, sampler(TextureWrap::repeat), {-inf, nan});
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(c[k]));
}

TEST(TextureSample, SixteenBitTexels) {
  TextureImage im;
  // 2x1 grey 16-bit: 0x0000 and 0xffff; NEAREST gives 0 and 1, LINEAR at
  // the middle encode(0.5).
  ASSERT_TRUE(litbake::decode_image(handmade_png(2, 1, 0, 16, {0x00, 0x00, 0xff, 0xff}), im));
  EXPECT_EQ(litbake::sample_texture(im, sampler(TextureWrap::clamp_to_edge, true), {0.25f, 0.5f}), glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(litbake::sample_texture(im, sampler(TextureWrap::clamp_to_edge, true), {0.75f, 0.5f}), glm::vec4(1));
  const glm::vec4 mid = litbake::sample_texture(im, sampler(TextureWrap::clamp_to_edge), {0.5f, 0.5f});
  EXPECT_NEAR(mid.r, srgb_encode(0.5), 1e-6);
}

// ---------------------------------------------------------------------------
// KHR_texture_transform.

// A 4x4 image whose texel (x, y), y from the top, is (60 x, 60 y, 0, 255),
// sampled NEAREST at glTF coordinates (what gltf_to_texcoord hands over).
struct Grid {
  TextureImage image;
  Grid() {
    Bytes rgba;
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x) rgba.insert(rgba.end(), {std::uint8_t(60 * x), std::uint8_t(60 * y), 0, 255});
    EXPECT_TRUE(litbake::decode_image(handmade_png(4, 4, 6, 8, rgba), image));
  }
  // The texel (x, y) read at glTF coordinates `gltf`.
  glm::ivec2 at(const MaterialTexture& t, glm::vec2 gltf) const {
    const glm::vec4 c = litbake::sample_texture(image, t, litbake::gltf_to_texcoord(gltf));
    return {int(std::lround(c.r * 255.0f)) / 60, int(std::lround(c.g * 255.0f)) / 60};
  }
};

TEST(TextureTransform, GltfCoordinatesStartAtTheTopLeft) {
  const Grid g;
  const MaterialTexture t = sampler(TextureWrap::clamp_to_edge, true);
  EXPECT_EQ(g.at(t, {0.1f, 0.1f}), glm::ivec2(0, 0));  // glTF (0, 0) is the image's first (top) row
  EXPECT_EQ(g.at(t, {0.9f, 0.1f}), glm::ivec2(3, 0));
  EXPECT_EQ(g.at(t, {0.1f, 0.9f}), glm::ivec2(0, 3));
  EXPECT_EQ(litbake::gltf_to_texcoord({0.25f, 0.75f}), glm::vec2(0.25f, 0.25f));
}

TEST(TextureTransform, OffsetScaleAndTheReadmeExample) {
  const Grid g;
  MaterialTexture t = sampler(TextureWrap::clamp_to_edge, true);
  t.offset = {0.5f, 0.25f};
  EXPECT_EQ(g.at(t, {0.1f, 0.1f}), glm::ivec2(2, 1));  // (0.6, 0.35)
  t.offset = {0.0f, 0.0f};
  t.scale = {0.5f, 2.0f};
  EXPECT_EQ(g.at(t, {0.9f, 0.3f}), glm::ivec2(1, 2));  // (0.45, 0.6)
  // The README's example: offset (0, 1), rotation pi/2, scale 0.5 uses "only
  // the lower left quadrant of the source image, rotated clockwise 90 deg".
  // By hand: S (u, v) = (u/2, v/2); R(pi/2) (x, y) = (y, -x); T adds (0, 1):
  //   (0.125, 0.125) -> (0.0625, 0.9375): texel (0, 3)
  //   (0.875, 0.125) -> (0.0625, 0.5625): texel (0, 2)
  //   (0.125, 0.875) -> (0.4375, 0.9375): texel (1, 3)
  //   (0.875, 0.875) -> (0.4375, 0.5625): texel (1, 2)
  t.offset = {0.0f, 1.0f};
  t.rotation = 1.57079632679f;
  t.scale = {0.5f, 0.5f};
  EXPECT_EQ(g.at(t, {0.125f, 0.125f}), glm::ivec2(0, 3));
  EXPECT_EQ(g.at(t, {0.875f, 0.125f}), glm::ivec2(0, 2));
  EXPECT_EQ(g.at(t, {0.125f, 0.875f}), glm::ivec2(1, 3));
  EXPECT_EQ(g.at(t, {0.875f, 0.875f}), glm::ivec2(1, 2));
  // "Inverts the T axis, effectively defining a bottom-left origin":
  // offset (0, 1), scale (1, -1) reads glTF (u, v) as OpenGL's (u, v).
  t.rotation = 0.0f;
  t.scale = {1.0f, -1.0f};
  EXPECT_EQ(g.at(t, {0.1f, 0.1f}), glm::ivec2(0, 3));
}

TEST(TextureTransform, ScaleComesBeforeRotation) {
  // T R S: a non-uniform scale acts on the coordinates before they turn.
  // (0.2, 0.2) with scale (2, 1) -> (0.4, 0.2); rotated by pi/2 -> (0.2, -0.4);
  // offset (0, 1) -> (0.2, 0.6): texel (0, 2). S R would give (0.2, 0.8): (0, 3).
  const Grid g;
  MaterialTexture t = sampler(TextureWrap::clamp_to_edge, true);
  t.scale = {2.0f, 1.0f};
  t.rotation = 1.57079632679f;
  t.offset = {0.0f, 1.0f};
  EXPECT_EQ(g.at(t, {0.2f, 0.2f}), glm::ivec2(0, 2));
}

// The Khronos TextureTransformTest asset (Debian's assimp-testmodels): the
// arrow in Arrow.png runs from near the image's top-left corner, glTF's UV
// origin, along the diagonal to its tip at about (0.68, 0.66). Each
// transformed quad has a child "... - Correct" marker where the transformed
// arrow must point, "... - Not Supported" where the untransformed arrow
// points, and for the rotation "... - Error" where a rotation the wrong way
// points it. In a quad's UV mapping position (x, y) is glTF uv
// (x + 0.5, 0.5 - y) (its corners in the .bin), so a marker's node
// translation gives its uv. The test: 0.8 of the way from the origin to the
// Correct marker the transformed texture shows the arrow (black: darkness
// near 1); 0.8 of the way to the other markers it shows the white ground or
// the light grey border (224: darkness 0.12), below 0.5.
TEST(TextureTransform, KhronosTextureTransformTestMarkers) {
  const std::filesystem::path dir = "/usr/share/assimp/models/glTF2/textureTransform";
  if (!std::filesystem::exists(dir / "TextureTransformTest.gltf"))
    GTEST_SKIP() << dir << " is absent (Debian package assimp-testmodels)";
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "TextureTransformTest.gltf"));
  const auto node = [&](const std::string& name) -> const nlohmann::json& {
    for (const nlohmann::json& n : j["nodes"])
      if (n["name"] == name) return n;
    ADD_FAILURE() << "no node " << name;
    return j["nodes"][0];
  };
  const auto toward = [&](const std::string& name) {
    const nlohmann::json& t = node(name)["translation"];
    return 0.8f * glm::vec2(t[0].get<float>() + 0.5f, 0.5f - t[1].get<float>());
  };
  const auto transform_of = [&](const std::string& material) {
    MaterialTexture t = sampler(TextureWrap::clamp_to_edge);  // the asset's sampler: clamp, linear
    bool found = false;
    for (const nlohmann::json& m : j["materials"])
      if (m["name"] == material) {
        const nlohmann::json& x = m["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"];
        if (x.contains("offset")) t.offset = {x["offset"][0].get<float>(), x["offset"][1].get<float>()};
        if (x.contains("scale")) t.scale = {x["scale"][0].get<float>(), x["scale"][1].get<float>()};
        if (x.contains("rotation")) t.rotation = x["rotation"].get<float>();
        found = true;
      }
    EXPECT_TRUE(found) << material;
    return t;
  };
  MaterialTexture arrow_texture = sampler(TextureWrap::clamp_to_edge);
  arrow_texture.image = (dir / "Arrow.png").string();
  TextureImage arrow;
  ASSERT_TRUE(litbake::decode_texture(arrow_texture, arrow));
  const auto darkness = [&](const MaterialTexture& t, glm::vec2 gltf) {
    const glm::vec4 c = litbake::sample_texture(arrow, t, litbake::gltf_to_texcoord(gltf));
    return 1.0f - (c.r + c.g + c.b) / 3.0f;
  };
  // Untransformed, the arrow points at "Not Supported".
  ASSERT_GT(darkness(sampler(TextureWrap::clamp_to_edge), toward("Rotation - Not Supported")), 0.9f);
  for (const char* quad : {"Rotation", "Scale"}) {
    const MaterialTexture t = transform_of(quad);
    EXPECT_GT(darkness(t, toward(std::string(quad) + " - Correct")), 0.9f) << quad;
    EXPECT_LT(darkness(t, toward(std::string(quad) + " - Not Supported")), 0.5f) << quad;
  }
  EXPECT_LT(darkness(transform_of("Rotation"), toward("Rotation - Error")), 0.5f);
  EXPECT_GT(darkness(transform_of("All"), toward("All - Correct")), 0.9f);
  EXPECT_LT(darkness(transform_of("All"), toward("Rotation - Not Supported")), 0.5f);
}

// ---------------------------------------------------------------------------
// sample_textures over a mesh.

// Two triangles over a unit square's four vertices (0 bottom-left, 1
// bottom-right, 2 top-right, 3 top-left), texture coordinates equal to the
// positions; triangle 0 (0 1 2) and triangle 1 (0 2 3).
BakedMesh square() {
  BakedMesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  m.triangles = {0, 1, 2, 0, 2, 3};
  m.colors.assign(16, 1.0f);
  m.texcoords = {0.25f, 0.25f, 0.75f, 0.25f, 0.75f, 0.75f, 0.25f, 0.75f};
  return m;
}

NamedMaterial textured(const std::string& name, const TestDir& d, bool nearest = true) {
  NamedMaterial m;
  m.name = name;
  MaterialTexture t = sampler(TextureWrap::repeat, nearest);
  t.image = d / "quad.png";
  m.diffuse_texture = t;
  return m;
}

void write_quad(const TestDir& d) {
  const Bytes png = handmade_png(2, 2, 6, 8, kQuad);
  std::ofstream(d / "quad.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
}

TEST(SampleTextures, EachVertexGetsItsTexel) {
  TestDir d("texture");
  write_quad(d);
  const BakedMesh mesh = square();
  std::vector<float> scale;
  Warnings w;
  ASSERT_TRUE(litbake::sample_textures({textured("q", d)}, {0, 0}, mesh, scale, &w));
  EXPECT_TRUE(w.empty());
  ASSERT_EQ(scale.size(), 16u);
  const int want[4] = {2, 3, 1, 0};  // vertex 0 at C, 1 at D, 2 at B, 3 at A
  for (int v = 0; v < 4; ++v)
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(scale[4 * v + c], float(texel(want[v])[c])) << v << " " << c;
}

TEST(SampleTextures, WithoutTexturesEverythingIsOne) {
  const BakedMesh mesh = square();
  std::vector<float> scale = {5.0f};
  NamedMaterial plain;
  plain.name = "plain";
  ASSERT_TRUE(litbake::sample_textures({plain}, {0, 0}, mesh, scale));
  EXPECT_EQ(scale, std::vector<float>(16, 1.0f));
  ASSERT_TRUE(litbake::sample_textures({}, {}, mesh, scale));
  EXPECT_EQ(scale, std::vector<float>(16, 1.0f));
}

TEST(SampleTextures, UntexturedMaterialsAndFacesPerSide) {
  TestDir d("texture");
  write_quad(d);
  // Four vertices of triangle 0 (material 1: textured) and two more for
  // triangle 1 (material 0: plain); with faces_per_side the back copies
  // (triangles 2 and 3) reuse the materials of triangles 0 and 1.
  BakedMesh mesh = square();
  mesh.positions.insert(mesh.positions.end(), {0, 0, 0, 1, 1, 0});
  mesh.texcoords.insert(mesh.texcoords.end(), {0.25f, 0.25f, 0.75f, 0.75f});
  mesh.triangles = {0, 1, 2, 4, 5, 3, 2, 1, 0, 3, 5, 4};
  mesh.faces_per_side = true;
  NamedMaterial plain;
  plain.name = "plain";
  std::vector<float> scale;
  ASSERT_TRUE(litbake::sample_textures({plain, textured("q", d)}, {1, 0}, mesh, scale));
  EXPECT_FLOAT_EQ(scale[4 * 0 + 2], 1.0f);  // vertex 0: C (blue)
  EXPECT_FLOAT_EQ(scale[4 * 0 + 0], 0.0f);
  EXPECT_FLOAT_EQ(scale[4 * 1 + 3], 0.0f);  // vertex 1: D (alpha 0)
  for (int v : {3, 4, 5})
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(scale[4 * v + c], 1.0f) << v;
  // One material per output triangle, the copies' included, gives the same.
  std::vector<float> per_output;
  ASSERT_TRUE(litbake::sample_textures({plain, textured("q", d)}, {1, 0, 1, 0}, mesh, per_output));
  EXPECT_EQ(per_output, scale);
  // Each output triangle its own: triangle 1 (vertices 3, 4, 5) textured,
  // vertex 3 at (0.25, 0.75) reads A, 4 at (0.25, 0.25) C, 5 at (0.75, 0.75) B.
  ASSERT_TRUE(litbake::sample_textures({plain, textured("q", d)}, {0, 1, 0, 1}, mesh, per_output));
  for (int v : {0, 1, 2})
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(per_output[4 * v + c], 1.0f) << v;
  const int want[3] = {0, 2, 1};
  for (int v = 3; v < 6; ++v)
    for (int c = 0; c < 4; ++c) EXPECT_FLOAT_EQ(per_output[4 * v + c], float(texel(want[v - 3])[c])) << v << " " << c;
}

TEST(SampleTextures, MismatchedTriangleMaterialsFail) {
  TestDir d("texture");
  write_quad(d);
  std::vector<float> scale;
  litbake::Status s = litbake::sample_textures({textured("q", d)}, {0}, square(), scale);
  EXPECT_EQ(s.message, "textures: 1 triangle materials for 2 triangles");
  s = litbake::sample_textures({textured("q", d)}, {0, 3}, square(), scale);
  EXPECT_EQ(s.message, "textures: triangle 1 has material 3 of 1");
}

TEST(SampleTextures, WarnsAndLeavesOneWhereNothingCanBeSampled) {
  TestDir d("texture");
  write_quad(d);
  std::vector<float> scale;
  Warnings w;
  NamedMaterial second = textured("second", d);
  second.diffuse_texture->texcoord = 1;
  ASSERT_TRUE(litbake::sample_textures({second}, {0, 0}, square(), scale, &w));
  EXPECT_EQ(scale, std::vector<float>(16, 1.0f));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].message, "material 'second': its diffuse texture reads texture coordinate set 1, and only set 0 is "
                          "carried: the texture is not sampled");
  BakedMesh bare = square();
  bare.texcoords.clear();
  w.clear();
  ASSERT_TRUE(litbake::sample_textures({textured("q", d)}, {0, 0}, bare, scale, &w));
  EXPECT_EQ(scale, std::vector<float>(16, 1.0f));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].message, "4 vertices have a textured material but no texture coordinates: they are not textured");
}

TEST(SampleTextures, SharedVerticesTakeTheirFirstTrianglesTexture) {
  TestDir d("texture");
  write_quad(d);
  NamedMaterial plain = textured("plain", d), shifted = textured("shifted", d), same = plain;
  shifted.diffuse_texture->offset = {0.5f, 0.0f};  // reads D where `plain` reads C
  same.name = "same texture";
  std::vector<float> scale;
  Warnings w;
  // Triangle 0 (0 1 2) plain, triangle 1 (0 2 3) shifted: vertices 0 and 2
  // are shared, and take triangle 0's.
  ASSERT_TRUE(litbake::sample_textures({plain, shifted}, {0, 1}, square(), scale, &w));
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].message, "2 vertices are shared by triangles whose materials have different textures: each is "
                          "sampled with its first triangle's");
  EXPECT_FLOAT_EQ(scale[3], 1.0f);   // vertex 0: C (alpha 1), not D (alpha 0)
  EXPECT_FLOAT_EQ(scale[12], 0.0f);  // vertex 3 (triangle 1's only): A shifted by half the width, B
  EXPECT_FLOAT_EQ(scale[13], 1.0f);
  // Swapped, vertex 0 reads D.
  ASSERT_TRUE(litbake::sample_textures({shifted, plain}, {0, 1}, square(), scale, &w));
  EXPECT_FLOAT_EQ(scale[3], 0.0f);
  // Two materials with the same texture and sampler: nothing to say.
  w.clear();
  ASSERT_TRUE(litbake::sample_textures({plain, same}, {0, 1}, square(), scale, &w));
  EXPECT_TRUE(w.empty());
}

TEST(SampleTextures, AnImageThatCannotBeDecodedFailsNamingIt) {
  TestDir d("texture");
  std::vector<float> scale;
  const NamedMaterial m = textured("q", d);
  const litbake::Status s = litbake::sample_textures({m}, {0, 0}, square(), scale);
  EXPECT_FALSE(s);
  EXPECT_EQ(s.message.rfind("texture " + d / "quad.png" + ": ", 0), 0u) << s.message;
}

}  // namespace

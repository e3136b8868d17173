// PNG files written byte by byte for the tests (PNG specification, ISO/IEC
// 15948:2004): chunks with their CRC-32 (section 5.5, Annex D), the image
// data as a zlib stream of stored (uncompressed) deflate blocks (RFC 1950,
// RFC 1951 section 3.2.4) with its Adler-32, and every scanline with filter
// type 0 (None). Nothing of libpng is used, so what a decoder reads from
// them is checked against bytes the test chose itself.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace litbake::test {

inline std::uint32_t png_crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc = 0xffffffffu) {
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return crc;
}

inline void put_be32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(std::uint8_t(v >> s));
}

// Appends the chunk `type` (4 letters) with `data` and its CRC.
inline void png_chunk(std::vector<std::uint8_t>& out, const char* type, const std::vector<std::uint8_t>& data) {
  put_be32(out, std::uint32_t(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  put_be32(out, png_crc32(&out[start], out.size() - start) ^ 0xffffffffu);
}

// The zlib stream of `raw`: stored blocks of at most 65535 bytes.
inline std::vector<std::uint8_t> zlib_stored(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> z = {0x78, 0x01};  // deflate, 32K window; 0x7801 % 31 == 0
  std::size_t at = 0;
  do {
    const std::size_t n = std::min<std::size_t>(raw.size() - at, 65535);
    z.push_back(at + n == raw.size() ? 1 : 0);  // BFINAL, BTYPE 00
    z.push_back(std::uint8_t(n));
    z.push_back(std::uint8_t(n >> 8));
    z.push_back(std::uint8_t(~n));
    z.push_back(std::uint8_t(~n >> 8));
    z.insert(z.end(), raw.begin() + std::ptrdiff_t(at), raw.begin() + std::ptrdiff_t(at + n));
    at += n;
  } while (at < raw.size());
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521;
    b = (b + a) % 65521;
  }
  put_be32(z, (b << 16) | a);
  return z;
}

// The signature and the IHDR chunk (`interlace` 1: Adam7).
inline std::vector<std::uint8_t> png_start(std::uint32_t width, std::uint32_t height, int color, int depth,
                                           int interlace = 0) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, width);
  put_be32(ihdr, height);
  ihdr.insert(ihdr.end(), {std::uint8_t(depth), std::uint8_t(color), 0, 0, std::uint8_t(interlace)});
  png_chunk(out, "IHDR", ihdr);
  return out;
}

// A PNG whose image data is `filtered`, the scanlines as the file holds
// them (each with its filter byte; for Adam7, pass after pass).
inline std::vector<std::uint8_t> handmade_png_filtered(std::uint32_t width, std::uint32_t height, int color,
                                                       int depth, int interlace,
                                                       const std::vector<std::uint8_t>& filtered) {
  std::vector<std::uint8_t> out = png_start(width, height, color, depth, interlace);
  png_chunk(out, "IDAT", zlib_stored(filtered));
  png_chunk(out, "IEND", {});
  return out;
}

struct PngChunk {
  std::string type;
  std::vector<std::uint8_t> data;
};

// A PNG of `width` x `height` with colour type `color` (0 grey, 2 RGB,
// 3 palette, 4 grey + alpha, 6 RGBA) and `depth` bits a sample; `rows`
// holds the packed samples, top row first, without filter bytes (each row
// ceil(width * channels * depth / 8) bytes); `before_idat` chunks (PLTE,
// tRNS, gAMA) go between IHDR and IDAT.
inline std::vector<std::uint8_t> handmade_png(std::uint32_t width, std::uint32_t height, int color, int depth,
                                              const std::vector<std::uint8_t>& rows,
                                              const std::vector<PngChunk>& before_idat = {}) {
  std::vector<std::uint8_t> out = png_start(width, height, color, depth);
  for (const PngChunk& c : before_idat) png_chunk(out, c.type.c_str(), c.data);
  const int channels = color == 0 ? 1 : color == 2 ? 3 : color == 3 ? 1 : color == 4 ? 2 : 4;
  const std::size_t row_bytes = (std::size_t(width) * std::size_t(channels) * std::size_t(depth) + 7) / 8;
  std::vector<std::uint8_t> raw;
  for (std::uint32_t y = 0; y < height; ++y) {
    raw.push_back(0);  // filter None
    const std::size_t at = std::size_t(y) * row_bytes;
    for (std::size_t i = 0; i < row_bytes; ++i) raw.push_back(at + i < rows.size() ? rows[at + i] : 0);
  }
  png_chunk(out, "IDAT", zlib_stored(raw));
  png_chunk(out, "IEND", {});
  return out;
}

// The signature, IHDR, a one-byte IDAT and IEND: a header claiming any
// size in a few bytes, for the limits a decoder checks before it decodes.
inline std::vector<std::uint8_t> handmade_png_header(std::uint32_t width, std::uint32_t height, int color, int depth) {
  std::vector<std::uint8_t> out = png_start(width, height, color, depth);
  png_chunk(out, "IDAT", zlib_stored({0}));
  png_chunk(out, "IEND", {});
  return out;
}

}  // namespace litbake::test

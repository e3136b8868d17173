// extras/image.cpp: images: PNG through libpng (encode to memory, then the
// atomic writer), and a tiny built-in bitmap font for the labels of report sheets.
#include <litbake/image.h>
#include <litbake/version.h>

#include "base/atomic_file.h"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <utility>

namespace litbake {

Image::Image(int w, int h, std::uint32_t fill) : width(w), height(h), rgba(4 * std::size_t(w) * std::size_t(h)) {
  const std::uint8_t c[4] = {std::uint8_t(fill >> 24), std::uint8_t(fill >> 16), std::uint8_t(fill >> 8),
                             std::uint8_t(fill)};
  for (std::size_t i = 0; i < rgba.size(); i += 4) std::memcpy(&rgba[i], c, 4);
}

namespace {

void png_append(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void png_noflush(png_structp) {}

}  // namespace

Status encode_png(const Image& img, std::vector<std::uint8_t>& out) {
  out.clear();
  if (img.width <= 0 || img.height <= 0 || img.rgba.size() != 4 * std::size_t(img.width) * std::size_t(img.height))
    return Status::error("internal: bad image size");
  bool opaque = true;
  for (std::size_t i = 3; i < img.rgba.size() && opaque; i += 4) opaque = img.rgba[i] == 255;
  const int channels = opaque ? 3 : 4;
  std::vector<std::uint8_t> rows(std::size_t(channels) * std::size_t(img.width) * std::size_t(img.height));
  for (std::size_t p = 0, n = std::size_t(img.width) * std::size_t(img.height); p < n; ++p)
    std::memcpy(&rows[std::size_t(channels) * p], &img.rgba[4 * p], std::size_t(channels));

  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return Status::error("libpng: out of memory");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, info ? &info : nullptr);
    return Status::error("libpng could not encode the image");
  }
  png_set_write_fn(png, &out, png_append, png_noflush);
  png_set_IHDR(png, info, png_uint_32(img.width), png_uint_32(img.height), 8,
               opaque ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_text text;
  std::memset(&text, 0, sizeof text);
  text.compression = PNG_TEXT_COMPRESSION_NONE;
  text.key = const_cast<char*>("Software");
  text.text = const_cast<char*>("litbake " LITBAKE_VERSION_STRING);
  png_set_text(png, info, &text, 1);
  png_write_info(png, info);
  for (int y = 0; y < img.height; ++y)
    png_write_row(png, &rows[std::size_t(channels) * std::size_t(img.width) * std::size_t(y)]);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return Status::success();
}

Status write_png(const std::string& path, const Image& img) {
  std::vector<std::uint8_t> bytes;
  if (Status s = encode_png(img, bytes); !s) return s;
  return detail::write_atomically(path, [&](std::FILE* f) {
    return std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  });
}

Status read_png(const std::string& path, Image& out) {
  out = Image{};
  png_image im;  // libpng's simplified API does every conversion to RGBA8
  std::memset(&im, 0, sizeof im);
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str())) return Status::error(std::string("libpng: ") + im.message);
  im.format = PNG_FORMAT_RGBA;
  Image img;
  img.width = int(im.width);
  img.height = int(im.height);
  img.rgba.resize(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, img.rgba.data(), 0, nullptr)) {
    png_image_free(&im);
    return Status::error(std::string("libpng: ") + im.message);
  }
  out = std::move(img);
  return Status::success();
}

void blit(const Image& src, Image& dst, int x0, int y0) {
  for (int y = 0; y < src.height; ++y) {
    const int dy = y0 + y;
    if (dy < 0 || dy >= dst.height) continue;
    for (int x = 0; x < src.width; ++x) {
      const int dx = x0 + x;
      if (dx < 0 || dx >= dst.width) continue;
      std::memcpy(dst.at(dx, dy), src.at(x, y), 4);
    }
  }
}

namespace {

// 5x7 glyphs, one string of 7 rows x 5 columns ('#' = ink) per character.
struct Glyph {
  char c;
  const char* rows;
};
constexpr Glyph kFont[] = {
    {'A', " ### #   ##   #######   ##   ##   #"}, {'B', "#### #   ##   ##### #   ##   ##### "},
    {'C', " ### #   ##    #    #    #   # ### "}, {'D', "#### #   ##   ##   ##   ##   ##### "},
    {'E', "######    #    #### #    #    #####"}, {'F', "######    #    #### #    #    #    "},
    {'G', " ### #   ##    # ####   ##   # ####"}, {'H', "#   ##   ##   #######   ##   ##   #"},
    {'I', " ###   #    #    #    #    #   ### "}, {'J', "  ###   #    #    #    # #  #  ##  "},
    {'K', "#   ##  # # #  ##   # #  #  # #   #"}, {'L', "#    #    #    #    #    #    #####"},
    {'M', "#   ### ### # ##   ##   ##   ##   #"}, {'N', "#   ###  ## # ##  ###   ##   ##   #"},
    {'O', " ### #   ##   ##   ##   ##   # ### "}, {'P', "#### #   ##   ##### #    #    #    "},
    {'Q', " ### #   ##   ##   ## # ##  #  ## #"}, {'R', "#### #   ##   ##### # #  #  # #   #"},
    {'S', " #####    #     ###     #    ##### "}, {'T', "#####  #    #    #    #    #    #  "},
    {'U', "#   ##   ##   ##   ##   ##   # ### "}, {'V', "#   ##   ##   ##   ##   # # #   #  "},
    {'W', "#   ##   ##   ## # ## # ## # # # # "}, {'X', "#   ##   # # #   #   # # #   ##   #"},
    {'Y', "#   ##   # # #   #    #    #    #  "}, {'Z', "#####    #   #   #   #   #    #####"},
    {'0', " ### #   ##  ### # ###  ##   # ### "}, {'1', "  #   ##    #    #    #    #   ### "},
    {'2', " ### #   #    #   #   #   #   #####"}, {'3', "#####   #   #     #     ##   # ### "},
    {'4', "   #   ##  # # #  # #####   #    # "}, {'5', "######    ####     #    ##   # ### "},
    {'6', "  ##  #   #    #### #   ##   # ### "}, {'7', "#####    #   #   #   #    #    #   "},
    {'8', " ### #   ##   # ### #   ##   # ### "}, {'9', " ### #   ##   # ####    #   #  ##  "},
    {' ', "                                   "}, {'.', "                          ##   ##  "},
    {',', "                     ##   ##   #   "}, {'-', "               #####               "},
    {'_', "                              #####"}, {'(', "   #   #   #    #    #     #     # "},
    {')', " #     #     #    #    #   #   #   "}, {':', "      ##   ##        ##   ##       "},
    {'/', "    #    #   #   #   #   #    #    "}, {'%', "##   ##  #   #   #   #   #  ##   ##"},
    {'+', "       #    #  #####  #    #       "}, {'=', "          #####     #####          "},
    {'?', " ### #   #    #   #   #         #  "}, {'<', "   #   #   #   #     #     #     # "},
    {'>', " #     #     #     #   #   #   #   "}, {'x', "     #   # # #   #   # # #   #     "},
    {'\'', "  #    #   #                       "}, {'*', "       #  # # # ### # # #  #       "},
};

const char* glyph(char c) {
  if (c >= 'a' && c <= 'z' && c != 'x') c = char(c - 'a' + 'A');
  for (const Glyph& g : kFont)
    if (g.c == c) return g.rows;
  return glyph('?');
}

}  // namespace

int text_width(const std::string& text, int scale) { return text.empty() ? 0 : int(text.size()) * 6 * scale - scale; }

int draw_text(Image& dst, int x0, int y0, const std::string& text, int scale, std::uint32_t rgba) {
  const std::uint8_t c[4] = {std::uint8_t(rgba >> 24), std::uint8_t(rgba >> 16), std::uint8_t(rgba >> 8),
                             std::uint8_t(rgba)};
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char* rows = glyph(text[i]);
    const std::size_t len = std::strlen(rows);
    for (int gy = 0; gy < 7; ++gy)
      for (int gx = 0; gx < 5; ++gx) {
        const std::size_t k = std::size_t(gy * 5 + gx);
        if (k >= len || rows[k] != '#') continue;
        for (int sy = 0; sy < scale; ++sy)
          for (int sx = 0; sx < scale; ++sx) {
            const int x = x0 + int(i) * 6 * scale + gx * scale + sx, y = y0 + gy * scale + sy;
            if (x >= 0 && y >= 0 && x < dst.width && y < dst.height) std::memcpy(dst.at(x, y), c, 4);
          }
      }
  }
  return text_width(text, scale);
}

}  // namespace litbake

// io/texture_read.cpp: texture images in, PNG through libpng and JPEG
// through libjpeg-turbo (texture.h: decode_image, decode_texture), for the
// sampler (shade/texture.cpp).
//
// Both libraries report errors by longjmp (libpng's png_jmpbuf, libjpeg's
// error_exit, which must not return). The functions that call setjmp hold
// no object with a destructor (C++ leaves such a jump undefined where it
// skips one): whatever lives across a jump (the decoder's state, the output
// rows, the message) belongs to their caller, who frees it after they
// return, failed or not.
#include <litbake/texture.h>

#include "base/file_data.h"

#include <jpeglib.h>
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

namespace litbake {

namespace {

constexpr std::uint8_t kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// The first bytes of `bytes` in hex, for "not a PNG or JPEG image".
std::string leading_bytes(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return "it is empty";
  std::string s = "it starts with";
  char hex[4];
  for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 4); ++i) {
    std::snprintf(hex, sizeof hex, " %02x", unsigned(bytes[i]));
    s += hex;
  }
  return s;
}

// "72 bytes", "1525 MiB" (rounded down).
std::string bytes_text(double bytes) {
  if (bytes < 1048576.0) return std::to_string(std::uint64_t(bytes)) + " bytes";
  return std::to_string(std::uint64_t(bytes / 1048576.0)) + " MiB";
}

// The limits' check of a header's dimensions, before any texel is decoded:
// "" when they fit, else why not. `bits`: 8 or 16 a channel.
std::string check_size(std::uint64_t width, std::uint64_t height, int bits, const TextureLimits& limits) {
  const std::string size = std::to_string(width) + " x " + std::to_string(height) + " texels";
  if (width == 0 || height == 0) return "the image has no texels (" + size + ")";
  if (width > limits.max_side || height > limits.max_side)
    return size + " exceed the limit of " + std::to_string(limits.max_side) + " a side";
  const std::uint64_t texel_bytes = 4 * std::uint64_t(bits / 8);
  if (width * height > limits.max_bytes / texel_bytes)  // both sides below 2^32: no overflow
    return size + " need " + bytes_text(double(width) * double(height) * double(texel_bytes)) +
           " decoded, beyond the limit of " + bytes_text(double(limits.max_bytes));
  return {};
}

// ---------------------------------------------------------------------------
// PNG (libpng 1.6, read sequentially from memory).

struct PngRead {
  std::span<const std::uint8_t> bytes;
  std::size_t at = 0;
  char message[200] = {};
  png_structp png = nullptr;
  png_infop info = nullptr;
  png_uint_32 width = 0, height = 0;
  int bits = 8;
  std::vector<png_bytep> rows;
};

void png_read_bytes(png_structp png, png_bytep out, std::size_t count) {
  PngRead& r = *static_cast<PngRead*>(png_get_io_ptr(png));
  if (count > r.bytes.size() - r.at) png_error(png, "truncated (the data ends inside a chunk)");
  std::memcpy(out, r.bytes.data() + r.at, count);
  r.at += count;
}

[[noreturn]] void png_on_error(png_structp png, png_const_charp message) {
  PngRead& r = *static_cast<PngRead*>(png_get_error_ptr(png));
  std::snprintf(r.message, sizeof r.message, "%s", message);
  png_longjmp(png, 1);
}

void png_on_warning(png_structp, png_const_charp) {}  // ancillary trouble: nothing the texels depend on

// The header up to the first IDAT: false on error (r.message says why).
// libpng's own limit on the sides is PNG's (2^31 - 1), so that check_size
// gives the message; nothing the size of the image is allocated before it.
bool png_read_header(PngRead& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_set_user_limits(r.png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);
  png_set_read_fn(r.png, &r, png_read_bytes);
  png_read_info(r.png, r.info);
  r.width = png_get_image_width(r.png, r.info);
  r.height = png_get_image_height(r.png, r.info);
  r.bits = png_get_bit_depth(r.png, r.info) == 16 ? 16 : 8;
  return true;
}

// The transforms to 8- or 16-bit RGBA without any colour conversion (no
// gamma, no background), then libpng's row buffers for them.
bool png_expand_to_rgba(PngRead& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  const int color = png_get_color_type(r.png, r.info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
  if (color == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(r.png, r.info) < 8) png_set_expand_gray_1_2_4_to_8(r.png);
  if (png_get_valid(r.png, r.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(r.png);
  if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(r.png);
  png_set_add_alpha(r.png, 0xffff, PNG_FILLER_AFTER);  // only where there is no alpha; 8-bit takes 0xff
  png_set_swap(r.png);                                 // 16-bit samples in host order (little endian)
  png_set_interlace_handling(r.png);
  png_read_update_info(r.png, r.info);
  return true;
}

bool png_read_texels(PngRead& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_read_image(r.png, r.rows.data());
  return true;
}

// Rows of `image` (allocated here) for libpng to fill.
void png_point_rows(PngRead& r, TextureImage& image) {
  image.width = int(r.width);
  image.height = int(r.height);
  image.bits = r.bits;
  const std::size_t count = 4 * std::size_t(r.width) * std::size_t(r.height);
  std::uint8_t* base = nullptr;
  if (r.bits == 16) {
    image.texels16.assign(count, 0);
    base = reinterpret_cast<std::uint8_t*>(image.texels16.data());
  } else {
    image.texels8.assign(count, 0);
    base = image.texels8.data();
  }
  const std::size_t row_bytes = std::size_t(r.width) * 4 * std::size_t(r.bits / 8);
  r.rows.resize(r.height);
  for (png_uint_32 y = 0; y < r.height; ++y) r.rows[y] = base + std::size_t(y) * row_bytes;
}

Status decode_png(std::span<const std::uint8_t> bytes, TextureImage& out, const TextureLimits& limits) {
  PngRead r;
  r.bytes = bytes;
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, png_on_error, png_on_warning);
  if (r.png) r.info = png_create_info_struct(r.png);
  if (!r.png || !r.info) {
    png_destroy_read_struct(&r.png, nullptr, nullptr);
    return Status::error("PNG: out of memory");
  }
  const auto fail = [&r] { return Status::error(std::string("PNG: ") + r.message); };
  Status status = Status::success();
  if (!png_read_header(r)) {
    status = fail();
  } else if (const std::string why = check_size(r.width, r.height, r.bits, limits); !why.empty()) {
    status = Status::error("PNG: " + why);
  } else if (!png_expand_to_rgba(r)) {
    status = fail();
  } else if (png_get_rowbytes(r.png, r.info) != std::size_t(r.width) * 4 * std::size_t(r.bits / 8)) {
    status = Status::error("PNG: an unexpected row layout after expanding to RGBA");
  } else {
    png_point_rows(r, out);
    if (!png_read_texels(r)) status = fail();
  }
  png_destroy_read_struct(&r.png, &r.info, nullptr);
  return status;
}

// ---------------------------------------------------------------------------
// JPEG (libjpeg-turbo's libjpeg API, from memory).

struct JpegRead {
  jpeg_decompress_struct info{};
  jpeg_error_mgr errors{};
  jpeg_progress_mgr progress{};
  std::jmp_buf jump{};
  char message[JMSG_LENGTH_MAX] = {};
  int max_scans = 0;
  std::vector<std::uint8_t>* texels = nullptr;
};

JpegRead& jpeg_of(j_common_ptr c) { return *static_cast<JpegRead*>(c->client_data); }

[[noreturn]] void jpeg_on_error(j_common_ptr c) {
  JpegRead& r = jpeg_of(c);
  (*c->err->format_message)(c, r.message);
  std::longjmp(r.jump, 1);
}

// libjpeg's warnings (level -1) are about damaged data it decodes anyway,
// grey where the data ends: the decode fails instead. Trace messages are
// ignored; nothing is printed.
void jpeg_on_message(j_common_ptr c, int level) {
  if (level < 0) jpeg_on_error(c);
}

// A progressive JPEG can hold thousands of scans, each a pass over the
// whole image: more than the limit fail.
void jpeg_on_progress(j_common_ptr c) {
  JpegRead& r = jpeg_of(c);
  if (r.info.input_scan_number > r.max_scans) {
    std::snprintf(r.message, sizeof r.message, "more than %d progressive scans", r.max_scans);
    std::longjmp(r.jump, 1);
  }
}

bool jpeg_read_header_into(JpegRead& r, std::span<const std::uint8_t> bytes, const TextureLimits& limits) {
  if (setjmp(r.jump)) return false;
  jpeg_create_decompress(&r.info);
  r.info.client_data = &r;
  r.info.mem->max_memory_to_use = long(std::min<std::size_t>(limits.max_bytes * 2, 0x7fffffff));
  r.info.progress = &r.progress;
  jpeg_mem_src(&r.info, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&r.info, TRUE);
  r.info.out_color_space = JCS_EXT_RGBA;
  return true;
}

bool jpeg_read_texels(JpegRead& r) {
  if (setjmp(r.jump)) return false;
  jpeg_start_decompress(&r.info);
  const std::size_t row_bytes = 4 * std::size_t(r.info.output_width);
  while (r.info.output_scanline < r.info.output_height) {
    JSAMPROW row = r.texels->data() + std::size_t(r.info.output_scanline) * row_bytes;
    jpeg_read_scanlines(&r.info, &row, 1);
  }
  jpeg_finish_decompress(&r.info);
  return true;
}

Status decode_jpeg(std::span<const std::uint8_t> bytes, TextureImage& out, const TextureLimits& limits) {
  JpegRead r;
  r.info.err = jpeg_std_error(&r.errors);
  r.errors.error_exit = jpeg_on_error;
  r.errors.emit_message = jpeg_on_message;
  r.errors.output_message = [](j_common_ptr) {};  // the library never prints
  r.progress.progress_monitor = jpeg_on_progress;
  r.max_scans = limits.max_jpeg_scans;
  r.texels = &out.texels8;
  r.info.client_data = &r;  // the error handler's, before jpeg_create_decompress can fail
  Status status = Status::success();
  if (!jpeg_read_header_into(r, bytes, limits)) {
    status = Status::error(std::string("JPEG: ") + r.message);
  } else if (const std::string why = check_size(r.info.image_width, r.info.image_height, 8, limits); !why.empty()) {
    status = Status::error("JPEG: " + why);
  } else {
    out.width = int(r.info.image_width);
    out.height = int(r.info.image_height);
    out.bits = 8;
    out.texels8.assign(4 * std::size_t(out.width) * std::size_t(out.height), 0);
    if (!jpeg_read_texels(r)) status = Status::error(std::string("JPEG: ") + r.message);
  }
  jpeg_destroy_decompress(&r.info);
  return status;
}

}  // namespace

Status decode_image(std::span<const std::uint8_t> bytes, TextureImage& out, const TextureLimits& limits) {
  out = TextureImage{};
  Status s = Status::success();
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
    s = decode_png(bytes, out, limits);
  } else if (bytes.size() >= 3 && bytes[0] == 0xff && bytes[1] == 0xd8 && bytes[2] == 0xff) {
    s = decode_jpeg(bytes, out, limits);
  } else {
    s = Status::error("not a PNG or JPEG image (" + leading_bytes(bytes) + ")");
  }
  if (!s) out = TextureImage{};
  return s;
}

Status decode_texture(const MaterialTexture& texture, TextureImage& out, const TextureLimits& limits) {
  if (texture.embedded) {
    const std::vector<std::uint8_t>& bytes = *texture.embedded;
    const Status s = decode_image(bytes, out, limits);
    if (s) return s;
    const std::string kind = texture.mime.empty() ? std::string() : detail::printable(texture.mime) + ", ";
    return Status::error("embedded texture (" + kind + std::to_string(bytes.size()) + " bytes): " + s.message);
  }
  const std::string name = "texture " + detail::printable(texture.image);
  detail::FileData file;
  if (Status s = file.open(texture.image); !s) return Status::error(name + ": " + s.message);
  const std::string_view view = file.view();
  const Status s = decode_image({reinterpret_cast<const std::uint8_t*>(view.data()), view.size()}, out, limits);
  if (s) return s;
  return Status::error(name + ": " + s.message);
}

}  // namespace litbake

// libFuzzer target: texture images (io/texture_read.cpp: PNG through libpng,
// JPEG through libjpeg-turbo) and the sampler on what they decode
// (shade/texture.cpp). The input is the image's bytes; the limits are
// smaller than the defaults (1024 a side, 16 MiB decoded) so that a run
// spends its time in the decoders, not in allocating what a header claims.
// Decoded images are sampled under every wrap mode, both filters and a
// transform at points inside, on the edges and far outside [0, 1].
#include <litbake/texture.h>

#include "fuzz_support.h"

#include <cmath>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace litbake;
  TextureLimits limits;
  limits.max_side = 1024;
  limits.max_bytes = std::size_t(16) << 20;
  limits.max_jpeg_scans = 50;
  TextureImage image;
  const Status s = decode_image(std::span<const std::uint8_t>(data, size), image, limits);
  if (!s) {
    fuzz::check_message(s);
    LITBAKE_FUZZ_CHECK(image.width == 0 && image.texels8.empty() && image.texels16.empty());
    return 0;
  }
  LITBAKE_FUZZ_CHECK(image.width > 0 && image.height > 0);
  LITBAKE_FUZZ_CHECK(std::uint32_t(image.width) <= limits.max_side && std::uint32_t(image.height) <= limits.max_side);
  const std::size_t texels = 4 * std::size_t(image.width) * std::size_t(image.height);
  LITBAKE_FUZZ_CHECK(image.bits == 8 ? image.texels8.size() == texels && image.texels16.empty()
                                     : image.bits == 16 && image.texels16.size() == texels && image.texels8.empty());
  const glm::vec2 points[] = {{0.5f, 0.5f}, {0.0f, 0.0f}, {1.0f, 1.0f}, {-0.3f, 1.7f}, {1e9f, -1e9f}, {0.999f, 0.001f}};
  for (TextureWrap wrap : {TextureWrap::repeat, TextureWrap::clamp_to_edge, TextureWrap::mirrored_repeat})
    for (bool nearest : {false, true}) {
      MaterialTexture t;
      t.wrap_s = wrap;
      t.wrap_t = wrap == TextureWrap::repeat ? TextureWrap::mirrored_repeat : wrap;
      t.nearest = nearest;
      t.rotation = nearest ? 0.0f : 0.7f;
      t.scale = {nearest ? 1.0f : -3.0f, 2.0f};
      for (glm::vec2 p : points) {
        const glm::vec4 c = sample_texture(image, t, p);
        for (int k = 0; k < 4; ++k) LITBAKE_FUZZ_CHECK(std::isfinite(c[k]) && c[k] >= 0.0f && c[k] <= 1.0f);
      }
    }
  return 0;
}

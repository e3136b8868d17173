// The bake's memory estimate (bake/engine.h, check_memory; base/memory.h):
// what --error-density, the fit and refinement's --max-vertices ask for is
// counted before anything is allocated, by hand here, and a bake that asks
// for more than the process may use is refused naming the option and both
// numbers, in the front end's spelling.
#include <litbake/bake.h>
#include <litbake/options.h>

#include "bake/engine.h"
#include "base/memory.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace {

using litbake::BakeOptions;
using litbake::detail::BakeInput;
using litbake::detail::check_memory;

// The unit square as two equal triangles: each has the mean area, so at
// density D each gets a grid of k = ceil(sqrt(D)) (surface_samples) and
// 3 k^2 samples.
const std::vector<float> kSquare = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<std::uint32_t> kTriangles = {0, 1, 2, 0, 2, 3};

BakeInput square() { return BakeInput(kSquare.data(), 4, kTriangles); }

TEST(MemoryEstimate, NothingToEstimateWithoutSamples) {
  BakeOptions opt;
  EXPECT_FALSE(check_memory(square(), opt, 0));
}

// Density 4: k = 2, 12 samples a triangle, 24 in all, 36 bytes each = 864.
TEST(MemoryEstimate, ErrorSamplesAtTheBoundary) {
  BakeOptions opt;
  opt.measure_error = true;
  EXPECT_FALSE(check_memory(square(), opt, 864));
  const litbake::OptionError e = check_memory(square(), opt, 863);
  EXPECT_EQ(e.option, "error-density");
  opt.measure_error = false;
  opt.fit = litbake::ColorFit::least_squares;
  EXPECT_TRUE(check_memory(square(), opt, 863));
}

// Bounces: 4 vertices x 1e6 gather rays x 12 bytes = 48 MB, plus 24 bytes a
// vertex for its gather's emitted light: 48,000,096; flat shading counts a
// receiver per corner: 6 x 1e6 x 12 + 6 x 24 = 72,000,144.
TEST(MemoryEstimate, BounceGatherHitsAtTheBoundary) {
  BakeOptions opt;
  opt.rays.bounces = 2;
  opt.rays.bounce_samples = 1000000;
  EXPECT_FALSE(check_memory(square(), opt, 48000096));
  EXPECT_EQ(check_memory(square(), opt, 48000095).option, "bounce-samples");
  EXPECT_EQ(litbake::option_text(check_memory(square(), opt, 20000000), litbake::OptionStyle::cli),
            "--bounce-samples: 1000000: 4000000 gather rays on this mesh's 4 vertices ask for about 48 MB of memory, "
            "and 20 MB is available (lower --bounce-samples)");
  opt.shading = litbake::Shading::flat;
  EXPECT_FALSE(check_memory(square(), opt, 72000144));
  EXPECT_TRUE(check_memory(square(), opt, 72000143));
  opt.rays.bounces = 0;
  EXPECT_FALSE(check_memory(square(), opt, 0));
}

// The error tools hold the truth's own vertex gather and a block of samples
// with their gather rays: max(1024, 2^20 / M) samples of M rays, so 1024
// samples x 1e6 rays for M = 1e6: (2 x 4e6 + 1.024e9) x 12 = 12,384,000,000
// bytes, plus 24 per gather for its emitted light, (2 x 4 + 1024) x 24 =
// 24,768; refining to a budget of 10 vertices counts 10 receivers:
// (2 x 1e7 + 1.024e9) x 12 + (2 x 10 + 1024) x 24 = 12,528,025,056. With
// M = 64, a block of 16,384 samples, 2^20 rays: (2 x 256 + 1048576) x 12 +
// (8 + 16384) x 24 = 12,982,464. With a noise bound the block is sized by
// max-samples (1024: 1024 samples, 2^20 rays, held twice) and the bake's own
// gather counts it twice too: (2 x 4 x 1024 + 4 x 64 + 2 x 1048576) x 12 +
// (8 + 1024) x 24 = 25,291,968.
TEST(MemoryEstimate, BounceGatherOfTheErrorTools) {
  BakeOptions opt;
  opt.rays.bounces = 1;
  opt.rays.bounce_samples = 1000000;
  opt.measure_error = true;
  EXPECT_FALSE(check_memory(square(), opt, 12384024768ull));
  EXPECT_EQ(check_memory(square(), opt, 12384024767ull).option, "bounce-samples");
  opt.measure_error = false;
  opt.max_error = 1.0;
  opt.max_vertices = 10;
  EXPECT_FALSE(check_memory(square(), opt, 12528025056ull));
  EXPECT_EQ(check_memory(square(), opt, 12528025055ull).option, "bounce-samples");
  opt.max_error = 0.0;
  opt.measure_error = true;
  opt.rays.bounce_samples = 64;
  EXPECT_FALSE(check_memory(square(), opt, 12982464));
  EXPECT_EQ(check_memory(square(), opt, 12982463).option, "bounce-samples");
  opt.rays.noise = 1.0;
  EXPECT_FALSE(check_memory(square(), opt, 25291968));
  EXPECT_EQ(check_memory(square(), opt, 25291967).option, "max-samples");
}

// Density 1e6: k = 1000, 3e6 samples a triangle, 6e6 in all: 216 MB.
TEST(MemoryEstimate, TheMessageNamesTheOptionAndBothNumbers) {
  BakeOptions opt;
  opt.measure_error = true;
  opt.error_density = 1e6;
  const litbake::OptionError e = check_memory(square(), opt, 100000000);
  ASSERT_TRUE(e);
  EXPECT_EQ(litbake::option_text(e, litbake::OptionStyle::cli),
            "--error-density: 1000000: 6000000 surface samples on this mesh's 2 triangles asks for about 216 MB of "
            "memory, and 100 MB is available (lower --error-density)");
  EXPECT_EQ(litbake::option_text(e, litbake::OptionStyle::keyword).rfind("error_density: 1000000: ", 0), 0u);
}

// Refinement to 1e6 vertices: 2 + 2 (1e6 - 4) = 1999994 triangles. Every
// pass samples in the input's unit (the square's triangles, each of the mean
// area): the triangles' x_t = D area_t / unit sum to D t0 = 8, so their
// 3 ceil(sqrt(x_t))^2 samples are at most 3 (8 + 2 sqrt(8 * 1999994) +
// 1999994) = 6024005.964. Those at 36 bytes, 1e6 vertices at 150 and the
// triangles at 100: 216864214.70 + 150000000 + 199999400; plus the truth the
// passes keep (surface/truth_cache.h): two sets of keys of 21 words (k,
// material, sides, 3 x 6 for the corners' positions and normals) with a first
// sample (8) and a lookup entry (16), 2 * 1999994 * 108 = 431998704, the
// truth of a pass, 6024005.964 * 12 = 72288071.57, and a chunk of 2^20
// samples at 24 bytes, 25165824: in all 1096316214.27 bytes.
TEST(MemoryEstimate, RefinementCountsTheMeshTheBudgetAllows) {
  BakeOptions opt;
  opt.max_error = 1.0;
  EXPECT_FALSE(check_memory(square(), opt, 1096316215));
  const litbake::OptionError e = check_memory(square(), opt, 1096316214);
  ASSERT_TRUE(e);
  EXPECT_EQ(litbake::option_text(e, litbake::OptionStyle::cli),
            "--max-vertices: 1000000: refinement up to that many vertices (1999994 triangles, 6024006 surface "
            "samples at --error-density 4) asks for about 1.1 GB of memory, and 1.1 GB is available (lower "
            "--max-vertices or --error-density)");
}

TEST(MemoryEstimate, ABakeThatAsksForTooMuchIsRefusedBeforeAllocating) {
  litbake::Mesh m;
  m.positions = kSquare;
  m.triangles = kTriangles;
  BakeOptions opt;
  opt.max_error = 0.01;
  opt.max_vertices = std::size_t(1) << 31;  // validate's largest: 4.3e9 triangles, terabytes
  litbake::BakeResult r;
  const litbake::Status s = litbake::bake_mesh(m, litbake::default_scene(), opt, r);
  ASSERT_FALSE(s.ok);
  EXPECT_EQ(s.message.rfind("max_vertices: 2147483648: refinement up to that many vertices", 0), 0u) << s.message;
  EXPECT_NE(s.message.find(" is available (lower max_vertices or error_density)"), std::string::npos) << s.message;
}

TEST(MemoryEstimate, MemoryText) {
  using litbake::detail::memory_text;
  EXPECT_EQ(memory_text(512e6), "512 MB");
  EXPECT_EQ(memory_text(3.64e9), "3.6 GB");
  EXPECT_EQ(memory_text(115e9), "115 GB");
  EXPECT_EQ(memory_text(4.2e12), "4.2 TB");
  EXPECT_EQ(memory_text(3.1e15), "3100 TB");
}

TEST(MemoryEstimate, SomeMemoryIsAvailable) {
  const std::uint64_t a = litbake::detail::memory_available();
  EXPECT_GT(a, 0u);
}

}  // namespace

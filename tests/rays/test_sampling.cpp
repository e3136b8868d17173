// tests/rays/test_sampling.cpp: the sample points of the ray passes
// (rays/sampling.h) against the definitions they claim.
#include "rays/sampling.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>
#include <vector>

namespace {

using litbake::detail::Progressive;

// Sobol's second dimension and the base-2 radical inverse, first 8 points,
// by hand: the Pascal generator's columns are 1/2, 3/4 and 5/8 (binary .1,
// .11, .101), point k the XOR of the columns of k's set bits (in k's natural
// order, not Gray code's); van der Corput's are k's bits mirrored.
TEST(Sampling, SobolAndRadicalInverseStartAsByHand) {
  const float sobol[8] = {0.0f, 0.5f, 0.75f, 0.25f, 0.625f, 0.125f, 0.375f, 0.875f};
  const float vdc[8] = {0.0f, 0.5f, 0.25f, 0.75f, 0.125f, 0.625f, 0.375f, 0.875f};
  for (std::uint32_t k = 0; k < 8; ++k) {
    EXPECT_EQ(litbake::detail::unit_float(litbake::detail::sobol2_bits(k)), sobol[k]) << k;
    EXPECT_EQ(litbake::detail::radical_inverse2(k), vdc[k]) << k;
  }
}

// A (0, m, 2)-net in base 2: every elementary interval
// [i / 2^a, (i + 1) / 2^a) x [j / 2^(m-a), (j + 1) / 2^(m-a)) holds exactly
// one of the 2^m points, for every a in 0..m.
bool is_net(const std::vector<float>& u, const std::vector<float>& v, int m) {
  const std::size_t n = std::size_t(1) << m;
  for (int a = 0; a <= m; ++a) {
    std::vector<int> count(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = std::size_t(u[k] * float(1u << a)), j = std::size_t(v[k] * float(1u << (m - a)));
      if (i >= (std::size_t(1) << a) || j >= (std::size_t(1) << (m - a))) return false;
      if (++count[i * (std::size_t(1) << (m - a)) + j] > 1) return false;
    }
  }
  return true;
}

// Each block of 2^m points from a multiple of 2^m of the scrambled sequence
// is a (0, m, 2)-net, for any seed: what the adaptive passes' stops rely on.
TEST(Sampling, EveryDyadicBlockOfTheScrambledSequenceIsANet) {
  for (std::uint32_t seed : {0u, 1u, 12345u, 0xdeadbeefu}) {
    const Progressive seq(seed);
    for (int m = 0; m <= 10; ++m)
      for (std::uint32_t block = 0; block < 3; ++block) {
        const std::uint32_t n = 1u << m;
        std::vector<float> u(n), v(n);
        for (std::uint32_t k = 0; k < n; ++k) seq.at(block * n + k, u[k], v[k]);
        EXPECT_TRUE(is_net(u, v, m)) << "seed " << seed << " m " << m << " block " << block;
      }
  }
}

// The pairs (net_partners; the table net_pairs for 64 to 4096 points):
// under any scramble, point k and its partner lie in one box of 2^a x 2^b
// cells of the scrambled points (the cell from each coordinate's float, as a
// receiver's points are binned), the partner is another point, and
// partnership is mutual, for every n = 2^m from 64 to 16384 and both box
// shapes.
TEST(Sampling, NetPairsShareABoxUnderEveryScramble) {
  using litbake::detail::NetPairs;
  std::vector<std::uint32_t> found;
  std::vector<std::int32_t> first;
  for (std::uint32_t seed : {0u, 7u, 12345u, 0xdeadbeefu}) {
    const Progressive seq(seed);
    for (int m = NetPairs::kMinM; m <= NetPairs::kMaxM + 2; ++m) {
      const std::uint32_t n = 1u << m;
      const int a0 = (m - 1) / 2, a1 = m - 1 - a0;
      ASSERT_EQ(litbake::detail::net_shapes(m), a0 == a1 ? 1 : 2);
      for (int shape = 0; shape < litbake::detail::net_shapes(m); ++shape) {
        const int a = shape ? a1 : a0, b = m - 1 - a;
        const auto cell = [&](std::uint32_t k) {
          float u, v;
          seq.at(k, u, v);
          return std::pair(std::uint32_t(u * float(1u << a)), std::uint32_t(v * float(1u << b)));
        };
        litbake::detail::net_partners(m, shape, found, first);
        const std::vector<std::uint32_t>& partner =
            m <= NetPairs::kMaxM ? litbake::detail::net_pairs().partner[m][shape] : found;
        if (m <= NetPairs::kMaxM) ASSERT_EQ(partner, found);
        ASSERT_EQ(partner.size(), n);
        for (std::uint32_t k = 0; k < n; ++k) {
          ASSERT_NE(partner[k], k);
          ASSERT_EQ(partner[partner[k]], k);
          ASSERT_EQ(cell(k), cell(partner[k])) << "seed " << seed << " m " << m << " shape " << shape << " k " << k;
        }
      }
    }
  }
}

// The seed scrambles: the first point over 4000 seeds falls in each tenth of
// [0, 1) about 400 times in both coordinates (binomial sd 19; bound 5 sd).
TEST(Sampling, TheSeedMovesThePoints) {
  int bins_u[10] = {}, bins_v[10] = {};
  for (std::uint32_t s = 0; s < 4000; ++s) {
    const Progressive seq(litbake::detail::hash3(7u, s, 0xA0A0A0A0u));
    float u, v;
    seq.at(0, u, v);
    ++bins_u[int(u * 10.0f)];
    ++bins_v[int(v * 10.0f)];
  }
  for (int b = 0; b < 10; ++b) {
    EXPECT_NEAR(bins_u[b], 400, 95) << b;
    EXPECT_NEAR(bins_v[b], 400, 95) << b;
  }
}

}  // namespace

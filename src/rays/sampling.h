// rays/sampling.h: the sample points of the ray passes (rays/rays.cpp):
// integer hashes that decorrelate receivers, the fixed-count Hammersley
// pattern and the progressive Owen-scrambled Sobol sequence of the adaptive
// passes. Internal: not installed, not part of the public API.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace litbake::detail {

inline std::uint32_t mix32(std::uint32_t x) {  // "lowbias32" integer hash (C. Wellons)
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}
inline std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  return mix32(a ^ mix32(b ^ mix32(c + 0x9e3779b9u)));
}
inline float unit_float(std::uint32_t x) { return float(x >> 8) * 0x1p-24f; }  // [0, 1)

inline std::uint32_t reverse_bits(std::uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
  i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
  i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
  return ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
}

inline float radical_inverse2(std::uint32_t i) { return unit_float(reverse_bits(i)); }

// The second dimension of Sobol's sequence (its first is radical_inverse2),
// as 32 fraction bits: the generator matrix of the upper-triangular Pascal
// triangle mod 2 (Kollig & Keller 2002, "Efficient multidimensional
// sampling"). Any 2^m consecutive points from a multiple of 2^m of the pair
// are stratified in every elementary interval of area 2^-m (a
// (0, 2)-sequence).
inline std::uint32_t sobol2_bits(std::uint32_t i) {
  std::uint32_t r = 0;
  for (std::uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
    if (i & 1u) r ^= v;
  return r;
}

// Owen's nested uniform scramble of 32 fraction bits, by hashing (Burley
// 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)): each bit is
// flipped or not by a function of the bits above it only, so every
// elementary interval maps onto one of the same size and a (0, m, 2)-net
// stays one; the seed picks the scramble.
inline std::uint32_t owen_scramble(std::uint32_t bits, std::uint32_t seed) {
  std::uint32_t x = reverse_bits(bits);  // the permutation below mixes upward: high fraction bits first
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return reverse_bits(x);
}

struct Progressive {  // Sobol's (0, 2)-sequence, Owen-scrambled per receiver
  std::uint32_t su, sv;
  explicit Progressive(std::uint32_t hash) : su(hash), sv(mix32(hash)) {}
  void at(std::uint32_t k, float& u, float& v) const {
    u = unit_float(owen_scramble(reverse_bits(k), su));
    v = unit_float(owen_scramble(sobol2_bits(k), sv));
  }
};

// The stratum pairs of the first n = 2^m points of Progressive's sequence
// (m >= 1): those points form a (0, m, 2)-net, so they lie two to a box of
// 2^a x 2^b cells, a + b = m - 1, for a = floor((m - 1) / 2) (shape 0) and
// for its ceiling (shape 1; net_shapes(m) is 1 where both are equal);
// partner[k] is the other point in k's box. Owen's scramble maps each such
// box onto one of the same shape (a bit flips by the bits above it only), so
// the pairs are the same for every receiver's scramble: found from the
// unscrambled points. The paired-strata error estimates of the adaptive
// passes (rays/rays.cpp, paired_variance) read them.
inline int net_shapes(int m) { return (m - 1) / 2 == m - 1 - (m - 1) / 2 ? 1 : 2; }

inline void net_partners(int m, int shape, std::vector<std::uint32_t>& partner, std::vector<std::int32_t>& first) {
  const std::uint32_t n = 1u << m;
  const int a = shape ? m - 1 - (m - 1) / 2 : (m - 1) / 2, b = m - 1 - a;
  first.assign(n / 2, -1);  // per box: its first point
  partner.assign(n, 0);
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t u = a ? reverse_bits(k) >> (32 - a) : 0, v = b ? sobol2_bits(k) >> (32 - b) : 0;
    std::int32_t& f = first[(u << b) | v];
    if (f < 0) {
      f = std::int32_t(k);
      continue;
    }
    partner[k] = std::uint32_t(f);
    partner[std::size_t(f)] = k;
  }
}

// net_partners for 2^kMinM to 2^kMaxM points, found once.
struct NetPairs {
  static constexpr int kMinM = 6, kMaxM = 12;
  std::vector<std::uint32_t> partner[kMaxM + 1][2];
};

inline const NetPairs& net_pairs() {
  static const NetPairs table = [] {
    NetPairs t;
    std::vector<std::int32_t> first;
    for (int m = NetPairs::kMinM; m <= NetPairs::kMaxM; ++m)
      for (int shape = 0; shape < net_shapes(m); ++shape) net_partners(m, shape, t.partner[m][shape], first);
    return t;
  }();
  return table;
}

struct Pattern {  // N shifted Hammersley points
  float inv_n, sx, sy;
  Pattern(int n, std::uint32_t hash) : inv_n(1.0f / float(n)), sx(unit_float(hash)), sy(unit_float(mix32(hash))) {}
  void at(int k, float& u, float& v) const {
    u = (float(k) + 0.5f) * inv_n + sx;
    v = radical_inverse2(std::uint32_t(k)) + sy;
    if (u >= 1.0f) u -= 1.0f;
    if (v >= 1.0f) v -= 1.0f;
    u = std::min(u, 0x1.fffffep-1f);
    v = std::min(v, 0x1.fffffep-1f);
  }
};

}  // namespace litbake::detail

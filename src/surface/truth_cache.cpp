// surface/truth_cache.cpp: a refinement's truth kept from pass to pass
// (truth_cache.h): each triangle keyed by what its samples are lit from.
#include "surface/truth_cache.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace litbake {
namespace {

// The words of triangle t's key: its grid's k, its material and the side of
// its corners (where the surface has them), and per corner the bits of its
// position, its normal and (with colour material) its input colour.
std::size_t key_words(const BakedSurface& surf) { return 3 + 3 * (6 + (surf.input_colors ? 4 : 0)); }

void triangle_key(const BakedSurface& surf, const SurfaceSamples& samples, std::size_t t, std::uint32_t* key) {
  const std::uint32_t* tri = surf.triangles + 3 * t;
  const std::uint32_t front = front_copy(surf, std::uint32_t(t));
  *key++ = samples.k[t];
  *key++ = surf.triangle_material ? std::bit_cast<std::uint32_t>(surf.triangle_material[front]) : 0u;
  std::uint32_t sides = 0;
  if (surf.back)
    for (int c = 0; c < 3; ++c) sides |= std::uint32_t(surf.back[tri[c]] != 0) << c;
  *key++ = sides;
  for (int c = 0; c < 3; ++c) {
    const std::size_t v = tri[c];
    std::memcpy(key, surf.positions + 3 * v, 3 * sizeof(float));
    std::memcpy(key + 3, surf.normals + 3 * v, 3 * sizeof(float));
    key += 6;
    if (surf.input_colors) {
      std::memcpy(key, surf.input_colors + 4 * v, 4 * sizeof(float));
      key += 4;
    }
  }
}

std::uint64_t key_hash(const std::uint32_t* key, std::size_t words) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (std::size_t i = 0; i < words; ++i) {
    h = (h ^ key[i]) * 0xFF51AFD7ED558CCDull;
    h ^= h >> 29;
  }
  return h;
}

}  // namespace

Status TruthCache::light(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                         const SurfaceSamples& samples, std::vector<float>& truth, const SamplesLit& lit) {
  const std::size_t nt = surf.triangle_count, words = key_words(surf);
  if (words != key_words_) held_ = Held{};  // keys of another shape: nothing held applies
  key_words_ = words;
  Held next;
  next.keys.resize(nt * words);
  next.first.resize(nt + 1);
  next.first[0] = 0;
  for (std::size_t t = 0; t < nt; ++t) next.first[t + 1] = next.first[t] + 3 * std::uint64_t(samples.k[t]) * samples.k[t];
  // Each triangle's key, and the held triangle with the same one, if any.
  std::vector<std::int64_t> source(nt, -1);
  std::uint64_t kept = 0;
  next.by_hash.reserve(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    std::uint32_t* key = &next.keys[t * words];
    triangle_key(surf, samples, t, key);
    const std::uint64_t h = key_hash(key, words);
    next.by_hash.try_emplace(h, std::uint32_t(t));
    const auto it = held_.by_hash.find(h);
    if (it == held_.by_hash.end()) continue;
    const std::uint32_t u = it->second;
    if (!std::equal(key, key + words, &held_.keys[std::size_t(u) * words])) continue;  // a hash collision
    source[t] = u;
    kept += next.first[t + 1] - next.first[t];
  }
  // The samples of the triangles not held, lit as one set.
  SurfaceSamples fresh;
  for (std::size_t t = 0; t < nt; ++t) {
    if (source[t] >= 0) continue;
    for (std::uint64_t s = next.first[t]; s < next.first[t + 1]; ++s) {
      fresh.triangle.push_back(samples.triangle[s]);
      fresh.bary.insert(fresh.bary.end(), {samples.bary[2 * s], samples.bary[2 * s + 1]});
      fresh.weight.push_back(samples.weight[s]);
    }
  }
  if (lit) lit(kept);
  std::vector<float> fresh_truth;
  const SamplesLit fresh_lit = lit ? SamplesLit([&](std::uint64_t done) { lit(kept + done); }) : SamplesLit();
  if (Status s = surface_truth(surf, lighting, opt, fresh, fresh_truth, fresh_lit); !s) return s;
  truth.resize(3 * samples.triangle.size());
  std::size_t f = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::size_t n = 3 * std::size_t(next.first[t + 1] - next.first[t]);
    const float* from = source[t] >= 0 ? &held_.truth[3 * held_.first[std::size_t(source[t])]] : &fresh_truth[f];
    std::copy_n(from, n, &truth[3 * next.first[t]]);
    if (source[t] < 0) f += n;
  }
  counts_.kept += kept;
  counts_.lit += fresh.triangle.size();
  pending_ = std::move(next);
  return Status::success();
}

void TruthCache::keep(std::vector<float>&& truth) {
  held_ = std::move(pending_);
  held_.truth = std::move(truth);
  pending_ = Held{};
}

}  // namespace litbake

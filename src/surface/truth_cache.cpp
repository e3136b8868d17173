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

// Samples lit per surface_truth call: bounds the copy of their points.
constexpr std::size_t kChunk = std::size_t(1) << 20;

}  // namespace

double TruthCache::bytes(double triangles, double samples, bool colors) {
  // The held and the pending keys with their first samples and lookup, the
  // held truth (at most the pass's samples), and one chunk of sample points
  // (triangle and barycentrics) with their truth.
  const double per_triangle = 4.0 * double(3 + 3 * (6 + (colors ? 4 : 0))) + 8.0 + 16.0;
  return 2.0 * triangles * per_triangle + 12.0 * samples + double(kChunk) * (12.0 + 12.0);
}

Status TruthCache::light(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
                         const SurfaceSamples& samples, std::vector<float>& truth, const SamplesLit& lit) {
  if (opt.rays.bounces > 0) {  // see truth_cache.h: nothing to keep
    held_ = pending_ = Held{};
    if (Status s = surface_truth(surf, lighting, opt, samples, truth, lit); !s) return s;
    counts_.lit += samples.triangle.size();
    return Status::success();
  }
  const std::size_t nt = surf.triangle_count, words = key_words(surf);
  if (words != key_words_) held_ = Held{};  // keys of another shape: nothing held applies
  key_words_ = words;
  Held next;
  next.keys.resize(nt * words);
  next.first.resize(nt + 1);
  next.first[0] = 0;
  for (std::size_t t = 0; t < nt; ++t)
    next.first[t + 1] = next.first[t] + 3 * std::uint64_t(samples.k[t]) * samples.k[t];
  next.by_hash.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    std::uint32_t* key = &next.keys[t * words];
    triangle_key(surf, samples, t, key);
    next.by_hash[t] = {key_hash(key, words), std::uint32_t(t)};
  }
  // Each triangle's held twin (the held triangle with the same key), if any.
  std::vector<std::int64_t> source(nt, -1);
  std::uint64_t kept = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint64_t h = next.by_hash[t].first;
    const std::uint32_t* key = &next.keys[t * words];
    for (auto it = std::lower_bound(held_.by_hash.begin(), held_.by_hash.end(), std::make_pair(h, std::uint32_t(0)));
         it != held_.by_hash.end() && it->first == h; ++it) {
      if (!std::equal(key, key + words, &held_.keys[std::size_t(it->second) * words])) continue;  // a hash collision
      source[t] = it->second;
      kept += next.first[t + 1] - next.first[t];
      break;
    }
  }
  std::sort(next.by_hash.begin(), next.by_hash.end());
  truth.resize(3 * samples.triangle.size());
  for (std::size_t t = 0; t < nt; ++t)
    if (source[t] >= 0)
      std::copy_n(&held_.truth[3 * held_.first[std::size_t(source[t])]], 3 * (next.first[t + 1] - next.first[t]),
                  &truth[3 * next.first[t]]);
  if (lit) lit(kept);
  // The other triangles' samples, lit in chunks of whole triangles (at
  // least one) and put in place.
  std::uint64_t done = kept;
  SurfaceSamples chunk;
  std::vector<float> chunk_truth;
  for (std::size_t t = 0; t < nt;) {
    chunk.triangle.clear();
    chunk.bary.clear();
    const std::size_t t0 = t;
    for (; t < nt && (t == t0 || chunk.triangle.size() + (next.first[t + 1] - next.first[t]) <= kChunk); ++t) {
      if (source[t] >= 0) continue;
      for (std::uint64_t s = next.first[t]; s < next.first[t + 1]; ++s) {
        chunk.triangle.push_back(samples.triangle[s]);
        chunk.bary.insert(chunk.bary.end(), {samples.bary[2 * s], samples.bary[2 * s + 1]});
      }
    }
    if (chunk.triangle.empty()) continue;
    const SamplesLit chunk_lit = lit ? SamplesLit([&](std::uint64_t d) { lit(done + d); }) : SamplesLit();
    if (Status s = surface_truth(surf, lighting, opt, chunk, chunk_truth, chunk_lit); !s) return s;
    std::size_t f = 0;
    for (std::size_t u = t0; u < t; ++u) {
      if (source[u] >= 0) continue;
      const std::size_t n = 3 * std::size_t(next.first[u + 1] - next.first[u]);
      std::copy_n(&chunk_truth[f], n, &truth[3 * next.first[u]]);
      f += n;
    }
    done += chunk.triangle.size();
  }
  counts_.kept += kept;
  counts_.lit += samples.triangle.size() - kept;
  pending_ = std::move(next);
  return Status::success();
}

void TruthCache::keep(std::vector<float>&& truth) {
  held_ = std::move(pending_);
  if (!held_.first.empty()) held_.truth = std::move(truth);  // light() remembered a surface
  pending_ = Held{};
}

}  // namespace litbake

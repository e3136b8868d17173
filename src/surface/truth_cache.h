// surface/truth_cache.h: the per-pixel truth at a refinement's samples, kept
// from one pass to the next (surface/refine.h), so each pass lights only the
// samples of the triangles it changed. Internal.
//
// A sample's truth depends on the scene, the options, the surface the rays
// see, and on its own point: its triangle's corners (positions, normals,
// input colours), its triangle's material and side, and where the sample
// lies in its triangle, fixed by the triangle's grid k (surface_samples).
// Its rays are seeded by its position (rays/rays.cpp, point_seed), not by
// its index. Every pass samples in the input's unit area (refine.cpp), so
// a triangle that a pass did not split keeps its k, and its samples' truth
// bit for bit; the surface the rays see differs only by the rounding of the
// new midpoints, which lie on the split triangles.
//
// Not with bounces: the bounce light at a sample gathers the light leaving
// every vertex of the mesh (surface/surface_bounces.h), which every split
// changes, so with bounces each pass lights every sample.
#pragma once

#include <litbake/lighting.h>
#include <litbake/surface_error.h>

#include "surface/surface_truth.h"

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace litbake {

// The samples a cache has served: lit anew, or kept from an earlier pass.
struct TruthCacheCounts {
  std::uint64_t lit = 0, kept = 0;
};

class TruthCache {
 public:
  // The truth at `samples` of `surf` (3 per sample, as surface_truth gives
  // it): the samples of triangles the cache holds are copied, the others
  // lit (surface_truth, in sets of a bounded size; `lit` hears of all
  // samples' progress, the copied ones first). Remembers this surface's
  // triangles for keep(). With bounces every sample is lit and nothing is
  // remembered.
  Status light(const BakedSurface& surf, const PreparedLighting& lighting, const SurfaceErrorOptions& opt,
               const SurfaceSamples& samples, std::vector<float>& truth, const SamplesLit& lit = {});

  // Holds `truth`, the truth light() gave for its last surface, for the
  // next call (and drops what was held before); holds nothing where light()
  // remembered nothing.
  void keep(std::vector<float>&& truth);

  // The samples served so far.
  const TruthCacheCounts& counts() const { return counts_; }

  // The bytes a cache holds at most, beside the truth of the pass it serves,
  // for a mesh of `triangles` triangles and `samples` samples with (or
  // without) input colours: what the bake's memory estimate counts.
  static double bytes(double triangles, double samples, bool colors);

 private:
  struct Held {
    std::vector<std::uint32_t> keys;   // key_words_ per triangle
    std::vector<std::uint64_t> first;  // per triangle: its first sample
    // (hash of its key, triangle) per triangle, sorted: the lookup.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> by_hash;
    std::vector<float> truth;
  };
  Held held_, pending_;
  std::size_t key_words_ = 0;
  TruthCacheCounts counts_;
};

}  // namespace litbake

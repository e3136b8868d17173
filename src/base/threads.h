// base/threads.h: BakeOptions::threads as a TBB limit, shared by bake_mesh
// (bake/bake.cpp) and bake_polygons (openmesh/bake_polygons.cpp). Internal.
#pragma once

#include <tbb/global_control.h>

#include <memory>

namespace litbake::detail {

// A TBB limit of `threads` while the returned object lives; none for 0 (all cores).
inline std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

}  // namespace litbake::detail

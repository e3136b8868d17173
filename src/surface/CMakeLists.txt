# surface: the bake's error against per-pixel lighting over the surface,
# the least-squares fit of the vertex colours to it, and refinement to an
# error bound, whose passes keep the truth of the triangles they leave.
target_sources(litbake PRIVATE
  surface_error.cpp
  surface_bounces.cpp
  least_squares.cpp
  refine.cpp
  truth_cache.cpp)

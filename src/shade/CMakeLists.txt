# shade: the per-scene lighting plan and the OpenGL 2.1 lighting kernels
# (scalar, and SIMD through Highway), lighting vertices in groups, and the
# texture unit: diffuse textures sampled at the vertices (texture.cpp).
target_sources(litbake PRIVATE
  lighting.cpp
  lighting_simd.cpp
  shade_groups.cpp
  texture.cpp)
# Sanitizer and fuzz builds compile the SIMD kernel for the baseline target
# only: instrumenting every Highway target (SSE4, AVX2, AVX-512) multiplies the
# compile time of lighting_simd.cpp several times over, and CI has 90
# minutes. The shipped (Release) build keeps runtime dispatch.
if(LITBAKE_SANITIZE OR LITBAKE_FUZZ)
  target_compile_definitions(litbake PRIVATE HWY_COMPILE_ONLY_STATIC=1)
endif()

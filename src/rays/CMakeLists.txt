# rays: Embree scenes, ray sampling, light visibility, ambient occlusion and bounces.
target_sources(litbake PRIVATE
  embree_scene.cpp
  rays.cpp
  bounce.cpp)

# rays.cpp's math functions set no errno (the library never reads it), so the
# compiler can vectorize the loops that take square roots (hemisphere_rays);
# IEEE square roots are the same either way.
set_source_files_properties(rays.cpp TARGET_DIRECTORY litbake PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# rays: Embree scenes, ray sampling, light visibility, ambient occlusion and bounces.
target_sources(litbake PRIVATE
  embree_scene.cpp
  rays.cpp
  bounce.cpp)

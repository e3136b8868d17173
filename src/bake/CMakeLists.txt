# bake: the pipeline (load -> normals -> rays -> shade -> write) and its report.
target_sources(litbake PRIVATE
  bake.cpp
  options.cpp)

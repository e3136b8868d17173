# openmesh: litbake::openmesh, OpenMesh meshes baked in place (bake_openmesh,
# on bake_polygons). Optional: without OpenMesh (or with
# -DLITBAKE_WITH_OPENMESH=OFF) the target is not built, which the table of
# parts at the end of configure says. The core never depends on OpenMesh (it
# reads and writes .om files itself, src/io); this target depends on the core.
if(LITBAKE_WITH_OPENMESH STREQUAL "OFF" OR NOT TARGET OpenMeshCore)
  return()
endif()

add_library(litbake_openmesh bake_polygons.cpp)
add_library(litbake::openmesh ALIAS litbake_openmesh)
set_target_properties(litbake_openmesh PROPERTIES EXPORT_NAME openmesh
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
if(BUILD_SHARED_LIBS AND NOT LITBAKE_SANITIZE AND NOT LITBAKE_FUZZ)
  target_link_options(litbake_openmesh PRIVATE LINKER:--no-undefined)
endif()
# src/ for the core's internal headers bake_polygons.cpp uses: io/load_shared.h
# (the readers' face rule, triangulation) and bake/engine.h (the bake engine
# bake_polygons runs).
target_include_directories(litbake_openmesh PRIVATE ${PROJECT_SOURCE_DIR}/src)
# OpenMeshCore is public: <litbake/openmesh.h> templates on OpenMesh's meshes.
target_link_libraries(litbake_openmesh
  PUBLIC litbake OpenMeshCore
  PRIVATE $<BUILD_INTERFACE:litbake_warnings> TBB::tbb)

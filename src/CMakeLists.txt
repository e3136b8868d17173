# The library's parts, one folder each, in pipeline order. Each folder's
# CMakeLists.txt adds its sources to the target it belongs to:
#   litbake         the core: everything `bake` needs
#     base/         file mapping, atomic writes, path and weld rules, progress, timing
#     io/           the formats: readers, writers, triangulation
#     normals/      face, vertex and crease normals
#     scene/        the scene format (OpenGL's lighting state) and the light rig
#     shade/        the lighting plan, the scalar and SIMD kernels
#     rays/         Embree: shadows, soft shadows, ambient occlusion
#     surface/      the error over the surface, the least-squares fit, refinement and its driver
#     bake/         the engine (the pipeline), its drivers, its options and its report
#   litbake_extras  what only looking at a bake needs (PNG lives here;
#                   LITBAKE_BUILD_EXTRAS=OFF leaves it out)
#     extras/       render, images, compare, info, generated meshes
#   litbake_openmesh  OpenMesh meshes baked in place, .om files (only with OpenMesh)
#     openmesh/
#   litbake (program)
#     cli/          argument parsing and printing; no work of its own

add_library(litbake)
add_library(litbake::litbake ALIAS litbake)
target_include_directories(litbake PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# src/ on the private include path: internal headers are included as
# "part/header.h", and Highway's foreach_target.h re-includes
# shade/lighting_simd.cpp by that name.
target_include_directories(litbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(litbake
  PUBLIC glm::glm
  PRIVATE $<BUILD_INTERFACE:litbake_warnings> tinyobjloader::tinyobjloader nlohmann_json::nlohmann_json
          TBB::tbb embree hwy::hwy TinyGLTF::TinyGLTF draco::draco meshoptimizer::meshoptimizer PNG::PNG JPEG::JPEG
          $<BUILD_INTERFACE:Eigen3::Eigen> $<BUILD_INTERFACE:FastFloat::fast_float>)

set(_litbake_libraries litbake)
if(LITBAKE_BUILD_EXTRAS)
  add_library(litbake_extras)
  add_library(litbake::extras ALIAS litbake_extras)
  set_target_properties(litbake_extras PROPERTIES EXPORT_NAME extras)
  target_include_directories(litbake_extras PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(litbake_extras
    PUBLIC litbake
    PRIVATE $<BUILD_INTERFACE:litbake_warnings> nlohmann_json::nlohmann_json TBB::tbb embree PNG::PNG)
  list(APPEND _litbake_libraries litbake_extras)
endif()

# A shared litbake exports only its public API: everything is hidden except
# the declarations of include/litbake/ (their `#pragma GCC visibility`) and the
# few internal functions litbake's other libraries call (marked
# [[gnu::visibility("default")]] in src/; docs/library.md, Symbol visibility).
# --no-undefined makes a shared library's link fail on any symbol it uses but
# neither defines nor links (the sanitizers' runtime is resolved at run time).
set_target_properties(${_litbake_libraries} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Shared: liblitbake.so.MAJOR as the soname (the ABI follows the major version).
set_target_properties(${_litbake_libraries} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
if(BUILD_SHARED_LIBS AND NOT LITBAKE_SANITIZE AND NOT LITBAKE_FUZZ)
  foreach(_lib IN LISTS _litbake_libraries)
    target_link_options(${_lib} PRIVATE LINKER:--no-undefined)
  endforeach()
endif()

# Internal headers (src/<part>/*.h) for the tests and benchmarks that check
# internals directly, and the CLI's use of the header-only ones
# (base/file_identity.h); never installed.
add_library(litbake_internal INTERFACE)
target_include_directories(litbake_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(base)
add_subdirectory(io)
add_subdirectory(normals)
add_subdirectory(scene)
add_subdirectory(shade)
add_subdirectory(rays)
add_subdirectory(surface)
add_subdirectory(bake)
if(LITBAKE_BUILD_EXTRAS)
  add_subdirectory(extras)
endif()
add_subdirectory(openmesh)
if(LITBAKE_BUILD_CLI)
  add_subdirectory(cli)
endif()

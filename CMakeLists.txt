cmake_minimum_required(VERSION 3.25)
project(litbake VERSION 1.0.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The tests and benchmarks check internal functions, which a shared litbake
# does not export (docs/library.md, Symbol visibility): they need a static
# build, and are off by default in a shared one (-DBUILD_SHARED_LIBS=ON).
if(BUILD_SHARED_LIBS)
  set(_litbake_checks_default OFF)
else()
  set(_litbake_checks_default ON)
endif()
option(LITBAKE_BUILD_TESTS "Build the test suite (static builds only)" ${_litbake_checks_default})
option(LITBAKE_BUILD_BENCH "Build the benchmark programs (static builds only)" ${_litbake_checks_default})
option(LITBAKE_BUILD_CLI "Build the litbake program (OFF: only the libraries)" ON)
option(LITBAKE_BUILD_EXTRAS "Build litbake::extras (render, PNG pictures, compare, info, generated meshes)" ON)
option(LITBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh builds and runs them).
option(LITBAKE_FUZZ "Build the libFuzzer targets in fuzz/ (needs CMAKE_CXX_COMPILER=clang++)" OFF)
# The CLI's allocator: jemalloc with transparent huge pages (src/cli/allocator.cpp,
# docs/speed.md). Off under the sanitizers, which bring their own malloc.
option(LITBAKE_WITH_JEMALLOC "Link the litbake CLI with jemalloc (transparent huge pages)" ON)
# The optional parts: AUTO (built where their packages are found), ON or OFF
# (cmake/LitbakeParts.cmake). LITBAKE_BUILD_PYTHON is python/CMakeLists.txt's.
include(cmake/LitbakeParts.cmake)
litbake_auto_option(LITBAKE_WITH_OPENMESH "Build litbake::openmesh (OpenMesh meshes, .om files)")
litbake_auto_option(LITBAKE_WITH_OSMESA "Build the tests' Mesa (OSMesa) conformance oracle")

if(BUILD_SHARED_LIBS AND (LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH OR LITBAKE_FUZZ))
  message(FATAL_ERROR "The tests, benchmarks and fuzzers call internal functions, which a shared litbake "
                      "does not export: build them static, or configure the shared build with "
                      "-DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF")
endif()
if(NOT LITBAKE_BUILD_CLI AND (LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH))
  message(FATAL_ERROR "The tests and benchmarks run the litbake program: LITBAKE_BUILD_CLI=OFF needs "
                      "-DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF")
endif()
if(NOT LITBAKE_BUILD_EXTRAS AND (LITBAKE_BUILD_CLI OR LITBAKE_FUZZ))
  message(FATAL_ERROR "The litbake program and the fuzz targets use litbake::extras: LITBAKE_BUILD_EXTRAS=OFF "
                      "needs -DLITBAKE_BUILD_CLI=OFF -DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF")
endif()

# Packages, each looked for only where a target that is built needs it: a
# build of the core alone (-DLITBAKE_BUILD_CLI=OFF -DLITBAKE_BUILD_EXTRAS=OFF
# -DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF) needs none of CLI11,
# jemalloc, OpenMesh, pybind11, GoogleTest or OSMesa (the ctest
# package_core_only checks it).
# The core, litbake:
find_package(tinyobjloader REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(embree 3 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(hwy REQUIRED CONFIG)  # SIMD kernels with runtime dispatch (src/shade/lighting_simd.cpp)
find_package(TinyGLTF REQUIRED CONFIG)  # glTF output and input (src/io/gltf_read.cpp, gltf_write.cpp); Debian ships it as a shared library
find_package(draco 1.5 REQUIRED CONFIG)  # KHR_draco_mesh_compression in glTF input (src/io/gltf_decompress.cpp)
find_package(meshoptimizer REQUIRED CONFIG)  # EXT_meshopt_compression in glTF input (src/io/gltf_decompress.cpp)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # sparse conjugate gradients for the least-squares fit (src/surface/least_squares.cpp)
find_package(FastFloat REQUIRED CONFIG)  # exact number parsing of the OBJ reader (src/io/obj_parse.cpp), header-only
# Texture images (src/io/texture_read.cpp); PNG also litbake::extras'
# pictures (src/extras/image.cpp).
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# The program's command line (src/cli/), also in the fuzz targets' copy of it.
if(LITBAKE_BUILD_CLI OR LITBAKE_FUZZ)
  find_package(CLI11 REQUIRED CONFIG)
endif()
# OpenMesh: the tests' and benchmarks' independent reader, and what
# litbake::openmesh (src/openmesh/) is built on; the core never uses it.
# Debian's OpenMesh ships OpenMeshConfig.cmake but no version file, so no
# version is asked for.
if(LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH OR LITBAKE_WITH_OPENMESH STREQUAL "ON")
  find_package(OpenMesh REQUIRED CONFIG)
elseif(LITBAKE_WITH_OPENMESH STREQUAL "AUTO")
  find_package(OpenMesh CONFIG QUIET)
endif()
# jemalloc: src/cli/CMakeLists.txt; pybind11 and Python: python/CMakeLists.txt;
# GoogleTest and OSMesa: tests/CMakeLists.txt; the benchmarks' OSMesa: bench/.

# Warnings for litbake's own targets (build-only: not installed or exported).
add_library(litbake_warnings INTERFACE)
target_compile_options(litbake_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# The sanitized builds' debug information is line tables only (-g1, after
# the build type's -g, wins): a report names every frame's file and line,
# inlined frames too, and the objects are half the size of -g's, so these
# builds compile and link faster (docs/robustness.md, "Sanitizers").
if(LITBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LITBAKE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

# <litbake/version.h> from the project version above (the one definition of it).
configure_file(include/litbake/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/litbake/version.h @ONLY)

# The parts, in pipeline order: src/CMakeLists.txt builds the core library
# `litbake` (io, normals, shade, rays, bake), `litbake_extras` (render,
# pictures, compare, info, generated meshes) and the `litbake` program (cli).
add_subdirectory(src)

if(LITBAKE_BUILD_CLI)
  add_executable(litbake_genmesh tools/genmesh.cpp)
  target_link_libraries(litbake_genmesh PRIVATE litbake_extras litbake_warnings)
endif()
# The OpenMesh example (docs/library.md), built where litbake::openmesh is.
if(TARGET litbake_openmesh)
  add_executable(litbake_openmesh_bake examples/openmesh_bake.cpp)
  target_link_libraries(litbake_openmesh_bake PRIVATE litbake_openmesh litbake_warnings)
endif()

# The package: find_package(litbake CONFIG) from an installed prefix
# (cmake/litbakeConfig.cmake.in, docs/library.md; tests/package/ checks it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(_litbake_libraries litbake)
set(_litbake_header_exclude)
if(TARGET litbake_extras)
  list(APPEND _litbake_libraries litbake_extras)
  set(LITBAKE_INSTALL_EXTRAS TRUE)
else()
  # The public headers of litbake::extras (docs/library.md) go with it.
  foreach(h render.h image.h compare.h info.h generate.h)
    list(APPEND _litbake_header_exclude PATTERN ${h} EXCLUDE)
  endforeach()
  set(LITBAKE_INSTALL_EXTRAS FALSE)
endif()
install(TARGETS ${_litbake_libraries} EXPORT litbakeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LITBAKE_BUILD_CLI)
  install(TARGETS litbake_cli EXPORT litbakeTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
# litbake::openmesh in an export set of its own, so that the package config
# can leave it out where OpenMesh is missing.
if(TARGET litbake_openmesh)
  install(TARGETS litbake_openmesh EXPORT litbakeOpenMeshTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT litbakeOpenMeshTargets NAMESPACE litbake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)
else()
  list(APPEND _litbake_header_exclude PATTERN openmesh.h EXCLUDE)
endif()
install(DIRECTORY include/litbake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
  ${_litbake_header_exclude})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/litbake/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/litbake)
install(EXPORT litbakeTargets NAMESPACE litbake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/litbakeConfigVersion.cmake COMPATIBILITY SameMajorVersion)
# The config finds the private dependencies only for a static litbake, and
# PNG only where litbake::extras is installed.
get_target_property(_litbake_type litbake TYPE)
if(_litbake_type STREQUAL "STATIC_LIBRARY")
  set(LITBAKE_STATIC TRUE)
else()
  set(LITBAKE_STATIC FALSE)
endif()
configure_package_config_file(cmake/litbakeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)

# The optional parts, each recorded for the table printed at the end
# (cmake/LitbakeParts.cmake).
if(TARGET litbake_openmesh)
  litbake_part(openmesh ON built "OpenMesh (${OpenMesh_DIR})")
elseif(LITBAKE_WITH_OPENMESH STREQUAL "OFF")
  litbake_part(openmesh OFF off "LITBAKE_WITH_OPENMESH=OFF")
else()
  litbake_missing(_litbake_missing OpenMesh libopenmesh-dev)
  litbake_part(openmesh OFF missing "${_litbake_missing}")
endif()
if(LITBAKE_BUILD_TESTS)
  enable_testing()
  # The conformance oracle and the viewer checks: tests/CMakeLists.txt.
  add_subdirectory(tests)
else()
  foreach(_litbake_part_name conformance assimp three.js blender)
    litbake_part(${_litbake_part_name} OFF off "LITBAKE_BUILD_TESTS=OFF")
  endforeach()
endif()
if(LITBAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The Python module (option LITBAKE_BUILD_PYTHON; python/CMakeLists.txt) and
# its pytest suite.
add_subdirectory(python)
# The libFuzzer targets (LITBAKE_FUZZ), or in a test build their replay of
# the kept finds (fuzz/CMakeLists.txt).
if(LITBAKE_FUZZ OR LITBAKE_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()
if(LITBAKE_FUZZ)
  litbake_part(fuzz-replay OFF off "LITBAKE_FUZZ=ON builds the fuzzers themselves (scripts/fuzz.sh)")
elseif(LITBAKE_BUILD_TESTS)
  file(GLOB _litbake_finds ${PROJECT_SOURCE_DIR}/tests/regressions/fuzz_*-*)
  list(LENGTH _litbake_finds _litbake_find_count)
  litbake_part(fuzz-replay ON built "${_litbake_find_count} kept finds (tests/regressions/fuzz_*)")
else()
  litbake_part(fuzz-replay OFF off "LITBAKE_BUILD_TESTS=OFF")
endif()
litbake_write_parts(python openmesh conformance assimp three.js blender fuzz-replay)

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
option(LITBAKE_WITH_OPENMESH "Build litbake::openmesh (OpenMesh meshes, .om files) if OpenMesh is found" ON)
option(LITBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LITBAKE_WITH_OSMESA "Build the Mesa (OSMesa) oracle for tests and benchmarks" ON)
# The CLI's allocator: jemalloc with transparent huge pages (src/cli/allocator.cpp,
# docs/speed.md). Off under the sanitizers, which bring their own malloc.
option(LITBAKE_WITH_JEMALLOC "Link the litbake CLI with jemalloc (transparent huge pages)" ON)

find_package(tinyobjloader REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(embree 3 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(hwy REQUIRED CONFIG)  # SIMD kernels with runtime dispatch (src/shade/lighting_simd.cpp)
find_package(TinyGLTF REQUIRED CONFIG)  # glTF output and input (src/io/gltf_write.cpp, gltf_read.cpp); Debian ships it as a shared library
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # sparse conjugate gradients for the least-squares fit (src/surface/least_squares.cpp)
find_package(PNG REQUIRED)              # PNG pictures (src/extras/image.cpp, litbake_extras only)
# OpenMesh: the tests' and benchmarks' independent reader, and what
# litbake::openmesh (src/openmesh/, optional: skipped without OpenMesh) is
# for; the core never uses it. Debian's OpenMesh ships OpenMeshConfig.cmake
# but no version file, so no version is asked for.
if(LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH)
  find_package(OpenMesh REQUIRED CONFIG)
elseif(LITBAKE_WITH_OPENMESH)
  find_package(OpenMesh CONFIG QUIET)
endif()
if(BUILD_SHARED_LIBS AND (LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH OR LITBAKE_FUZZ))
  message(FATAL_ERROR "The tests, benchmarks and fuzzers call internal functions, which a shared litbake "
                      "does not export: build them static, or configure the shared build with "
                      "-DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF")
endif()
if(NOT LITBAKE_BUILD_CLI AND (LITBAKE_BUILD_TESTS OR LITBAKE_BUILD_BENCH))
  message(FATAL_ERROR "The tests and benchmarks run the litbake program: LITBAKE_BUILD_CLI=OFF needs "
                      "-DLITBAKE_BUILD_TESTS=OFF -DLITBAKE_BUILD_BENCH=OFF")
endif()

# Warnings for litbake's own targets (build-only: not installed or exported).
add_library(litbake_warnings INTERFACE)
target_compile_options(litbake_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

if(LITBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh builds and runs them).
option(LITBAKE_FUZZ "Build the libFuzzer targets in fuzz/ (needs CMAKE_CXX_COMPILER=clang++)" OFF)
if(LITBAKE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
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
install(TARGETS litbake litbake_extras EXPORT litbakeTargets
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
  set(_litbake_header_exclude)
else()
  set(_litbake_header_exclude PATTERN openmesh.h EXCLUDE)
endif()
install(DIRECTORY include/litbake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
  ${_litbake_header_exclude})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/litbake/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/litbake)
install(EXPORT litbakeTargets NAMESPACE litbake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/litbakeConfigVersion.cmake COMPATIBILITY SameMajorVersion)
# The config finds the private dependencies only for a static litbake.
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

if(LITBAKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LITBAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The Python module (option LITBAKE_BUILD_PYTHON, on when pybind11 and
# Python 3 with NumPy are found; python/CMakeLists.txt) and its pytest suite.
add_subdirectory(python)
# The libFuzzer targets (LITBAKE_FUZZ), or in a test build their replay of
# the kept finds (fuzz/CMakeLists.txt).
if(LITBAKE_FUZZ OR LITBAKE_BUILD_TESTS)
  add_subdirectory(fuzz)
endif()

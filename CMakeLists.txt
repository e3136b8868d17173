cmake_minimum_required(VERSION 3.25)
project(litbake VERSION 1.0.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(LITBAKE_BUILD_TESTS "Build the test suite" ON)
option(LITBAKE_BUILD_BENCH "Build the benchmark programs" ON)
option(LITBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LITBAKE_WITH_OSMESA "Build the Mesa (OSMesa) oracle for tests and benchmarks" ON)
# The CLI's allocator: jemalloc with transparent huge pages (src/cli/allocator.cpp,
# README "Speed"). Off under the sanitizers, which bring their own malloc.
option(LITBAKE_WITH_JEMALLOC "Link the litbake CLI with jemalloc (transparent huge pages)" ON)

# Debian's OpenMesh ships OpenMeshConfig.cmake but no version file, so no version is asked for.
find_package(OpenMesh REQUIRED CONFIG)
find_package(tinyobjloader REQUIRED CONFIG)
find_package(glm REQUIRED CONFIG)
find_package(embree 3 REQUIRED CONFIG)
find_package(TBB REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(Threads REQUIRED)
find_package(hwy REQUIRED CONFIG)  # SIMD kernels with runtime dispatch (src/lighting_simd.cpp)
find_package(TinyGLTF REQUIRED CONFIG)  # glTF output (src/export_gltf.cpp); Debian ships it as a shared library
find_package(PNG REQUIRED)              # PNG pictures (src/image.cpp)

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

add_library(litbake
  src/scene.cpp
  src/lighting.cpp
  src/lighting_simd.cpp
  src/mesh.cpp
  src/triangulate.cpp
  src/load_obj.cpp
  src/load_ply.cpp
  src/load_off.cpp
  src/load_stl.cpp
  src/normals.cpp
  src/export.cpp
  src/atomic_file.cpp
  src/bake.cpp
  src/info.cpp
  src/generate.cpp
  src/rays.cpp
  src/crease.cpp
  src/export_gltf.cpp
  src/image.cpp
  src/render.cpp
  src/compare.cpp
)
add_library(litbake::litbake ALIAS litbake)
target_include_directories(litbake PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(litbake
  PUBLIC glm::glm
  PRIVATE litbake_warnings OpenMeshCore OpenMeshTools tinyobjloader::tinyobjloader
          nlohmann_json::nlohmann_json TBB::tbb embree)
target_link_libraries(litbake PRIVATE hwy::hwy TinyGLTF::TinyGLTF PNG::PNG)
# Sanitizer and fuzz builds compile the SIMD kernel for the baseline target
# only: instrumenting every Highway target (SSE4, AVX2, AVX-512) multiplies the
# compile time of src/lighting_simd.cpp several times over, and CI has 90
# minutes. The shipped (Release) build keeps runtime dispatch.
if(LITBAKE_SANITIZE OR LITBAKE_FUZZ)
  target_compile_definitions(litbake PRIVATE HWY_COMPILE_ONLY_STATIC=1)
endif()
# src/ on the include path: Highway's foreach_target.h re-includes lighting_simd.cpp by name.
target_include_directories(litbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(litbake PRIVATE LITBAKE_VERSION="${PROJECT_VERSION}")

add_executable(litbake_cli src/cli/main.cpp src/cli/cmd_bake.cpp src/cli/cmd_info.cpp src/cli/cmd_render.cpp
  src/cli/cmd_compare.cpp)
set_target_properties(litbake_cli PROPERTIES OUTPUT_NAME litbake)
target_link_libraries(litbake_cli PRIVATE litbake litbake_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(litbake_cli PRIVATE LITBAKE_VERSION="${PROJECT_VERSION}")
if(LITBAKE_WITH_JEMALLOC AND NOT LITBAKE_SANITIZE AND NOT LITBAKE_FUZZ)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  target_sources(litbake_cli PRIVATE src/cli/allocator.cpp)
  target_link_libraries(litbake_cli PRIVATE PkgConfig::JEMALLOC)
  target_compile_definitions(litbake_cli PRIVATE LITBAKE_JEMALLOC=1)
endif()

add_executable(litbake_genmesh tools/genmesh.cpp)
target_link_libraries(litbake_genmesh PRIVATE litbake litbake_warnings)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS litbake litbake_cli EXPORT litbakeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS litbake_warnings EXPORT litbakeTargets)
install(DIRECTORY include/litbake DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT litbakeTargets NAMESPACE litbake:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/litbakeConfigVersion.cmake COMPATIBILITY SameMajorVersion)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfig.cmake
  "include(CMakeFindDependencyMacro)\nfind_dependency(glm CONFIG)\ninclude(\${CMAKE_CURRENT_LIST_DIR}/litbakeTargets.cmake)\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/litbakeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/litbake)

if(LITBAKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LITBAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(LITBAKE_FUZZ)
  add_subdirectory(fuzz)
endif()

find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Double-precision transcription of OpenGL 2.1 section 2.14.1: test-only.
add_library(litbake_reference STATIC reference/reference_lighting.cpp)
target_include_directories(litbake_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(litbake_reference PUBLIC litbake glm::glm PRIVATE litbake_warnings)

# The tests mirror the library's parts: tests/<part>/test_<subject>.cpp, with
# <part> one of io, normals, shade, rays, bake, extras, cli (support/: helpers
# the tests share). All of them go into one GoogleTest program.
file(GLOB LITBAKE_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/io/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/normals/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/shade/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/rays/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bake/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/extras/test_*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.cpp)
# litbake::openmesh's tests, where the target is built.
if(TARGET litbake_openmesh)
  file(GLOB LITBAKE_OPENMESH_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openmesh/test_*.cpp)
  list(APPEND LITBAKE_TEST_SOURCES ${LITBAKE_OPENMESH_TEST_SOURCES})
endif()
add_executable(litbake_tests ${LITBAKE_TEST_SOURCES})
target_link_libraries(litbake_tests PRIVATE litbake litbake_extras litbake_internal litbake_reference litbake_warnings
  GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json TBB::tbb OpenMeshCore)
target_link_libraries(litbake_tests PRIVATE TinyGLTF::TinyGLTF)  # io/test_gltf.cpp reads litbake's glTF with tinygltf itself
# io/test_gltf_compressed.cpp encodes its own Draco and meshopt data and reads Draco's quantization.
target_link_libraries(litbake_tests PRIVATE draco::draco meshoptimizer::meshoptimizer)
target_compile_definitions(litbake_tests PRIVATE
  LITBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LITBAKE_SHARED_MESHES="${PROJECT_SOURCE_DIR}/../shared/meshes"
  LITBAKE_CLI="$<TARGET_FILE:litbake_cli>")
if(TARGET litbake_openmesh)
  target_link_libraries(litbake_tests PRIVATE litbake_openmesh)
endif()
add_dependencies(litbake_tests litbake_cli)
gtest_discover_tests(litbake_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The CMake package as a consumer uses it (package/package_test.sh): the main
# build installed (static), a shared build of the libraries installed, and
# examples/downstream built against each, writing the CLI's bytes
# (package_consumer); the core alone configured and built with the packages
# of the program, the extras, the tests and the optional parts hidden, and
# the downstream built against it (package_core_only). The two share the
# shared build folder, and so run one at a time. Not in sanitizer or fuzzing
# builds, whose static libraries need those flags at the consumer's link too.
if(NOT LITBAKE_SANITIZE AND NOT LITBAKE_FUZZ)
  if(CMAKE_BUILD_TYPE)
    set(_litbake_package_config ${CMAKE_BUILD_TYPE})
  else()
    set(_litbake_package_config Release)
  endif()
  function(litbake_package_test name mode)
    add_test(NAME ${name}
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh ${mode}
        ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package
        $<TARGET_FILE:litbake_cli> ${CMAKE_COMMAND} ${_litbake_package_config} ${CMAKE_GENERATOR}
        ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}"
        ${PROJECT_SOURCE_DIR}/meshes/torus.ply)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK litbake_package_build)
  endfunction()
  litbake_package_test(package_consumer consumer)
  litbake_package_test(package_core_only core)
endif()

# examples/openmesh_bake.cpp (built at the top level) on a mesh with polygons.
if(TARGET litbake_openmesh_bake)
  add_test(NAME openmesh_example
    COMMAND litbake_openmesh_bake ${PROJECT_SOURCE_DIR}/meshes/ngons.obj ${CMAKE_CURRENT_BINARY_DIR}/openmesh_example.om)
endif()

# The conformance suite against Mesa (oracle/, LITBAKE_WITH_OSMESA: AUTO, ON or OFF).
if(LITBAKE_WITH_OSMESA STREQUAL "OFF")
  litbake_part(conformance OFF off "LITBAKE_WITH_OSMESA=OFF")
else()
  if(LITBAKE_WITH_OSMESA STREQUAL "ON")
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(LITBAKE_OSMESA REQUIRED osmesa)
  else()
    find_package(PkgConfig QUIET)
    if(PkgConfig_FOUND)
      pkg_check_modules(LITBAKE_OSMESA QUIET osmesa)
    endif()
  endif()
  if(LITBAKE_OSMESA_FOUND)
    add_subdirectory(oracle)
    litbake_part(conformance ON built "Mesa's OSMesa (osmesa.pc ${LITBAKE_OSMESA_VERSION})")
  else()
    if(PkgConfig_FOUND)
      litbake_missing(_litbake_missing osmesa libosmesa6-dev)
    else()
      litbake_missing(_litbake_missing PkgConfig pkg-config)
    endif()
    litbake_part(conformance OFF missing "${_litbake_missing}")
  endif()
endif()

# Independent readers (assimp, three.js in Chromium, Blender) on litbake's
# outputs. Each test skips where its reader is missing; the table of parts
# says which readers were found.
add_subdirectory(viewers)
if(TARGET litbake_assimp_check)
  litbake_part(assimp ON built "assimp (${assimp_DIR})")
else()
  litbake_missing(_litbake_missing assimp libassimp-dev)
  litbake_part(assimp OFF missing "${_litbake_missing}")
endif()
# What viewers/three/check.sh looks for when it runs: node and npm on PATH,
# Chromium at $CHROMIUM or /usr/bin/chromium.
find_program(LITBAKE_NODE node)
find_program(LITBAKE_NPM npm)
if(DEFINED ENV{CHROMIUM})
  set(_litbake_chromium $ENV{CHROMIUM})
else()
  set(_litbake_chromium /usr/bin/chromium)
endif()
if(LITBAKE_NODE AND LITBAKE_NPM AND EXISTS ${_litbake_chromium})
  litbake_part(three.js ON built "${LITBAKE_NODE}, ${LITBAKE_NPM}, ${_litbake_chromium}")
else()
  set(_litbake_missing)
  if(NOT LITBAKE_NODE)
    list(APPEND _litbake_missing node nodejs)
  endif()
  if(NOT LITBAKE_NPM)
    list(APPEND _litbake_missing npm npm)
  endif()
  if(NOT EXISTS ${_litbake_chromium})
    list(APPEND _litbake_missing ${_litbake_chromium} chromium)
  endif()
  litbake_missing(_litbake_missing ${_litbake_missing})
  litbake_part(three.js OFF missing "${_litbake_missing}")
endif()
if(LITBAKE_BLENDER)
  litbake_part(blender ON built "${LITBAKE_BLENDER}")
else()
  litbake_missing(_litbake_missing blender blender)
  litbake_part(blender OFF missing "${_litbake_missing}")
endif()
